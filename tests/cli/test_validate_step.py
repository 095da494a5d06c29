"""`drillsim validate` says which step `run` takes and why (issue 14 part 7: it printed
a default dt of 0.812 ms where run used 0.769 ms without a word)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.cli_runner import invoke_cli

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
HORIZONTAL = CONFIGS / "horizontal_well.yaml"


def validate_json(*extra):
    return json.loads(invoke_cli(["validate", HORIZONTAL, "--json", *extra]).stdout)


def test_the_default_step_is_rounded_down_to_divide_the_output_interval():
    data = validate_json()
    interval, every = data["output_interval"], data["steps_per_output_sample"]
    assert data["time_step_source"] == "default"
    assert data["time_step_target"] == data["default_time_step"]
    # the fewest whole steps per sample that are no longer than the default dt
    assert data["run_time_step"] == interval / every <= data["default_time_step"]
    assert interval / (every - 1) > data["default_time_step"]
    text = invoke_cli(["validate", HORIZONTAL]).stdout
    assert f"{data['run_time_step'] * 1e3:.3f} ms = 10 ms output interval / {every} steps" in text
    assert "divides simulation.output.interval" in text
    assert max(len(line) for line in text.splitlines()) <= 80


@pytest.mark.parametrize("extra, source", [
    (["--set", "string.agitator.frequency=40"], "agitator"),
    (["--set", "simulation.integrator.dt=3e-4"], "requested"),
])
def test_the_other_targets(extra, source):
    data = validate_json(*extra)
    assert data["time_step_source"] == source
    assert data["run_time_step"] <= data["time_step_target"]


def test_validate_gives_the_step_run_takes(tmp_path):
    data = validate_json()
    out = tmp_path / "r.h5"
    run = json.loads(invoke_cli(["run", HORIZONTAL, "-o", out, "--duration", "0.02",
                                 "--json"]).stdout)
    assert run["dt"] == data["run_time_step"]


def test_lsoda_has_no_fixed_step():
    data = validate_json("--set", "simulation.integrator.method=lsoda")
    assert data["run_time_step"] is None and data["time_step_source"] == "lsoda"
