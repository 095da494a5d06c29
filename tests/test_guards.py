"""Physical sanity guards (issue 7 item 4): a run that breaks one warns in the summary and
in the HDF5 attributes instead of passing silently."""

import json
from pathlib import Path

import h5py

from drillsim import simulation
from drillsim.config.loader import load_plan
from drillsim.summary import summarize

PLAN = Path(__file__).resolve().parents[1] / "configs" / "horizontal_well.yaml"


def _run(tmp_path, overrides):
    loaded = load_plan(PLAN, ["simulation.duration=2", *overrides])
    out = tmp_path / "run.h5"
    simulation.run(loaded, out, overwrite=True)
    return out


def test_bit_through_the_rock_face_warns(tmp_path):
    # a contact spring of 1e5 N/m carries 60 kN at 0.6 m of penetration: far past the
    # 1 cm the guard believes, so the run must say so
    out = _run(tmp_path, ["operation.mode=drilling", "bit_rock.contact_stiffness=1e5"])
    warnings = summarize(out)["warnings"]
    assert any("into the rock face" in w for w in warnings), warnings
    with h5py.File(out) as f:
        assert "into the rock face" in json.loads(f.attrs["warnings"])[0]


def test_default_drilling_run_has_no_warning(tmp_path):
    out = _run(tmp_path, ["operation.mode=drilling"])
    assert summarize(out)["warnings"] == []


def test_energy_residual_above_tolerance_warns():
    audit = {"relative_residual": 0.02}
    assert any("energy residual" in w for w in simulation._warnings(audit))
    assert simulation._warnings({"relative_residual": 1e-5}) == []
