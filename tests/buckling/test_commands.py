"""Buckling at the command line: torque-drag --wob and its JSON, validate, bad input
(exit 2 naming the field and, for a plan key, the line), the HDF5 string/buckling code."""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from drillsim import api
from tests.cli_runner import invoke_cli

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"
BUCKLING_KEYS = {"md", "sinusoidal_critical_load", "helical_critical_load", "axial_force",
                 "sinusoidal_intervals", "helical_intervals", "lockup_wob"}


def test_torque_drag_json_buckling_object():
    result = invoke_cli(["torque-drag", str(HORIZONTAL), "--wob", "100 kN", "--json",
                         "--set", "simulation.buckling=helical_contact"])
    data = json.loads(result.stdout)
    b = data["buckling"]
    assert set(b) == BUCKLING_KEYS
    n = len(data["md"])
    assert b["md"] == data["md"]
    for key in ("sinusoidal_critical_load", "helical_critical_load", "axial_force"):
        assert len(b[key]) == n
    # compression negative: the bit carries -WOB
    assert b["axial_force"][-1] == pytest.approx(-100e3)
    assert b["axial_force"] == data["axial_force_slack_off"]
    # the 4-1/2 in pipe of the lateral: Dawson-Paslay 154.7 kN, Chen-Cheatham 218.7 kN
    assert b["sinusoidal_critical_load"][-30] == pytest.approx(154.7e3, rel=2e-3)
    assert b["helical_critical_load"][-30] == pytest.approx(218.7e3, rel=2e-3)
    assert all(top < bottom for top, bottom in b["helical_intervals"])
    assert b["lockup_wob"] == pytest.approx(122.9e3, rel=1e-3)


def test_torque_drag_text_lists_intervals_and_lockup():
    out = invoke_cli(["torque-drag", str(HORIZONTAL), "--wob", "60 kN"]).stdout
    assert "buckling (sliding, WOB 60.0 kN)" in out
    assert "helical" in out and "lock-up WOB" in out


def test_contact_force_lowers_the_lockup_wob():
    none = api.torque_drag(HORIZONTAL, ["simulation.buckling=none"])
    helix = api.torque_drag(HORIZONTAL, ["simulation.buckling=helical_contact"])
    assert helix["buckling"]["lockup_wob"] < 0.85 * none["buckling"]["lockup_wob"]
    # off bottom only the vertical pipe above the KOP is a helix: the contact force costs
    # 1.4 kN of slack-off hookload
    assert none["slack_off_hookload"] - helix["slack_off_hookload"] == pytest.approx(
        1.4e3, rel=0.1)


def test_negative_wob_exits_2():
    result = invoke_cli(["torque-drag", str(HORIZONTAL), "--wob=-5 kN"], code=2)
    assert "--wob" in result.stderr and ">= 0" in result.stderr


def test_wob_above_lockup_exits_2_with_the_lockup_value():
    result = invoke_cli(["torque-drag", str(HORIZONTAL), "--wob", "200 kN", "--set",
                         "simulation.buckling=helical_contact"], code=2)
    assert "--wob" in result.stderr
    assert "200.0 kN" in result.stderr and "lock" in result.stderr
    assert "122.9 kN" in result.stderr


def test_unknown_buckling_model_exits_2_with_field_and_line(tmp_path):
    text = HORIZONTAL.read_text().replace("  segment_length: 30",
                                          "  segment_length: 30\n  buckling: sinusoidal_drag")
    plan = tmp_path / "plan.yaml"
    plan.write_text(text)
    line = text.splitlines().index("  buckling: sinusoidal_drag") + 1
    result = invoke_cli(["validate", str(plan)], code=2)
    assert "simulation.buckling" in result.stderr
    assert f"line {line}" in result.stderr
    assert "helical_contact" in result.stderr


def test_validate_lists_the_operation_buckled_intervals():
    data = api.validate(HORIZONTAL, ["operation.mode=sliding", "operation.wob_setpoint=60 kN",
                                     "simulation.buckling=helical_contact"])
    b = data["buckling"]
    assert b["case"] == "sliding, WOB 60.0 kN"
    assert b["helical_intervals"] and b["helical_intervals"][-1][1] == pytest.approx(1100.0)
    out = invoke_cli(["validate", str(HORIZONTAL), "--set", "operation.mode=slack_off"]).stdout
    assert "buckling (slack_off)" in out and "helical" in out
    # rotating off bottom the string hangs in tension: nothing buckles
    assert api.validate(HORIZONTAL)["buckling"]["helical_intervals"] == []


def test_run_writes_the_buckling_code(tmp_path):
    out = tmp_path / "run.h5"
    invoke_cli(["run", str(HORIZONTAL), "-o", str(out), "--set", "simulation.duration=1",
                "--set", "operation.mode=slack_off", "--set",
                "simulation.buckling=helical_contact"])
    with h5py.File(out, "r") as f:
        ds = f["string/buckling"]
        assert ds.dtype == np.int8
        assert ds.shape == f["string/axial_force"].shape
        assert set(np.unique(ds[...])) <= {0, 1, 2}
        assert ds.attrs["units"] == "-"
        # tension never buckles (the run starts from the hanging equilibrium; the
        # helix of a steady slack-off: tests/buckling/test_dynamic.py)
        assert np.all(ds[...][f["string/axial_force"][...] > 0.0] == 0)
        assert not math.isnan(float(f["string/normal_force"][-1].sum()))
