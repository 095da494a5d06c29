"""Well B against the Aarsnes & Shor (2018) peer model (docs/validation/aarsnes_shor_well_b.md).

Peer numbers: docs/validation/data/aarsnes_shor_well_b_peer.json, from running the
authors' Octave code (repository Open-Source-Drilling-Community/Aarsnes-and-Shor-
Torsional-Model, commit 67002405b46a8f70dec3f25c2211fcb9a9db23f8, files MAIN.m,
parameters_WellB.m, torsionalWaveStep.m) on its shipped Well B: mu 0.3, fRat 0.65,
oThres 1.5 rad/s, 40 rpm, metrics over 140-200 s of a 200 s run. drillsim runs
configs/validation/aarsnes_shor_well_b.yaml for 120 s (metrics over 60-120 s), with the
metric code of scripts/validation/compare_well_b.py on both sides.

Tolerances, each with the difference it has to absorb (numbers in the doc):
* period within 5 %: 10 m cells against their 2.5 m, one damping value per metre
  against their per-section rates, a 5 ms torque lag against their 0.01 s held PI.
* torque band ends within 1.0 kN m: the uniform damping adds about 0.4 kN m of viscous
  torque at 40 rpm; the peak also carries the cell size and the scheme's diffusion.
* bit maximum within 10 %: the slip-phase peak follows the released twist, which the
  same differences move by a few per cent.
* stuck fraction within 0.05 (absolute) and full stick-slip (bit minimum below 1 rpm).
"""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PLAN = ROOT / "configs/validation/aarsnes_shor_well_b.yaml"
PEER_JSON = ROOT / "docs/validation/data/aarsnes_shor_well_b_peer.json"
DRILLSIM_JSON = ROOT / "docs/validation/data/aarsnes_shor_well_b_drillsim.json"


def _script(name: str):
    path = ROOT / "scripts/validation" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"well_b_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(name: str, payload: dict) -> dict:
    return {r["name"]: r for r in payload["runs"]}[name]


@pytest.fixture(scope="module")
def shipped_metrics(tmp_path_factory) -> dict:
    from drillsim import api, simulation

    compare = _script("compare_well_b")
    path = tmp_path_factory.mktemp("well_b") / "shipped.h5"
    simulation.run(api.load(PLAN), path)
    return compare.drillsim_metrics(path)


def test_shipped_case_matches_the_peer_limit_cycle(shipped_metrics):
    peer = _run("shipped", json.loads(PEER_JSON.read_text()))["metrics"]
    ours = shipped_metrics
    assert ours["period_s"] is not None, "drillsim's shipped case must stay in stick-slip"
    assert ours["period_s"] == pytest.approx(peer["period_s"], rel=0.05)
    assert ours["surface_torque_min_kNm"] == pytest.approx(peer["surface_torque_min_kNm"],
                                                           abs=1.0)
    assert ours["surface_torque_max_kNm"] == pytest.approx(peer["surface_torque_max_kNm"],
                                                           abs=1.0)
    assert ours["bit_rpm_max"] == pytest.approx(peer["bit_rpm_max"], rel=0.10)
    assert ours["stuck_fraction"] == pytest.approx(peer["stuck_fraction"], abs=0.05)
    assert ours["bit_rpm_min"] < 1.0 and peer["bit_rpm_min"] < 1.0


def test_committed_drillsim_numbers_are_what_the_run_gives(shipped_metrics):
    committed = _run("shipped", json.loads(DRILLSIM_JSON.read_text()))["metrics"]
    for key, value in shipped_metrics.items():
        if key == "cycles":
            assert len(committed[key]) == len(value)
            continue
        if isinstance(value, float):
            assert math.isclose(committed[key], value, rel_tol=1e-6, abs_tol=1e-9), key
        else:
            assert committed[key] == value, key


def test_narrowed_band_settles_as_the_peer_does(tmp_path):
    """Their oThres 0.01 rad/s (every threshold_speed x 0.01/1.5): the peer settles to
    steady rotation (bit 39.8-40.1 rpm over 140-200 s). drillsim after 120 s: the bit
    speed over the last 20 s spans less than 3 rpm (1.2 rpm measured; the oscillation
    decays at the first-mode rate of their damping, so 3 rpm leaves margin)."""
    from drillsim import simulation

    run_well_b = _script("run_well_b")
    peer = _run("narrow_band_0.01", json.loads(PEER_JSON.read_text()))["metrics"]
    assert peer["bit_rpm_max"] - peer["bit_rpm_min"] < 3.0
    path = tmp_path / "band.h5"
    simulation.run(run_well_b.load_case(("band", 0.01)), path)
    assert run_well_b.settled_range_rpm(path) < 3.0
