"""Runs shared by the continuation tests: a short run and its halves, on the horizontal
well (stick-slip at the wall while it rotates; drilling with the mud motor and the
agitator)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drillsim import simulation
from drillsim.config.loader import load_plan
from tests.golden.cases import datasets

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"
HORIZONTAL = CONFIGS / "horizontal_well.yaml"
ROTARY = CONFIGS / "horizontal_well_rotary.yaml"

# as the golden cases: a 0.5 s start-up ramp, a sample every 0.1 s
SHORT = ["operation.ramp_time=0.5", "simulation.output.interval=0.1"]
TOTAL = 4.0  # s: the whole run; the halves are TOTAL / 2 each


def run_plan(plan: Path, overrides: list[str], output: Path, duration: float,
             initial_state: Path | None = None):
    loaded = load_plan(plan, SHORT + overrides)
    return simulation.run(loaded, output, overwrite=True, duration=duration,
                          initial_state=initial_state)


def histories(path: Path) -> dict:
    """The datasets of a run file that have a time axis, by path (not /state, /string/md)."""
    found = datasets(path)
    n = len(found["time"])
    return {k: v for k, v in found.items()
            if not k.startswith("state/") and v.ndim >= 1 and v.shape[0] == n
            and k != "string/md"}


def tail(values: np.ndarray, rows: int) -> np.ndarray:
    return values[values.shape[0] - rows:]


@pytest.fixture(scope="module")
def rotating(tmp_path_factory) -> dict:
    """The rotating horizontal well: TOTAL s in one run, TOTAL/2 s, and the half continued
    for TOTAL/2 s."""
    folder = tmp_path_factory.mktemp("rotating")
    whole = run_plan(HORIZONTAL, [], folder / "whole.h5", TOTAL)
    half = run_plan(HORIZONTAL, [], folder / "half.h5", TOTAL / 2)
    more = run_plan(HORIZONTAL, [], folder / "more.h5", TOTAL / 2, initial_state=half.path)
    return {"whole": whole.path, "half": half.path, "more": more.path, "folder": folder}
