"""The drill-off test of configs/programs/drill_off_test.yaml, shortened: three WOB steps
(20, 60, 100 kN) of 12 s instead of seven of 60 s. The ROP of each phase's second half
rises with the WOB, and `summary --phase NAME` gives the same window as the per-phase
list of `summary --json`."""

from __future__ import annotations

import json

from drillsim.config.loader import load_plan
from drillsim.simulation import run
from tests.cli_runner import invoke_cli

from .plans import CONFIGS

STEPS = [f"operation.program.{k}.duration=12" for k in range(7)] + [
    "operation.program.1.wob_setpoint=60e3", "operation.program.2.wob_setpoint=100e3",
    "simulation.duration=36"]


def test_rop_rises_with_wob(tmp_path):
    out = tmp_path / "drill_off.h5"
    run(load_plan(CONFIGS / "programs" / "drill_off_test.yaml", STEPS), out)
    data = json.loads(invoke_cli(["summary", out, "--json"]).stdout)
    phases = data["phases"][:3]
    assert [p["name"] for p in phases] == ["wob_20", "wob_40", "wob_60"]
    wob = [p["metrics"]["wob_mean"] for p in phases]
    rop = [p["metrics"]["rop_mean"] for p in phases]
    assert wob[0] < wob[1] < wob[2]
    assert 0.0 < rop[0] < rop[1] < rop[2]
    one = json.loads(invoke_cli(["summary", out, "--json", "--phase", "wob_40"]).stdout)
    assert one["phase"]["number"] == 2
    assert (one["from"], one["to"]) == (18.0, 24.0)
    assert one["rop_mean"] == phases[1]["metrics"]["rop_mean"]
    invoke_cli(["summary", out, "--phase", "9"], code=2)
