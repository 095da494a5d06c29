"""Where a run's output chunks end changes no result (time comes from the global step
count), so a sweep case may use long chunks; and it asks for them through
simulation.run's keyword, leaving the module default alone."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drillsim import simulation
from drillsim.config.loader import load_plan
from tests.golden.cases import datasets

HORIZONTAL = Path(__file__).resolve().parents[2] / "configs" / "horizontal_well.yaml"

SHORT = ["operation.mode=drilling", "operation.ramp_time=0.2", "simulation.duration=1.0",
         "simulation.output.interval=0.01"]


def test_chunk_boundaries_change_no_dataset(tmp_path):
    loaded = load_plan(HORIZONTAL, SHORT)
    one = simulation.run(loaded, tmp_path / "one.h5", chunk_wall_target=1e-9)  # 1 sample
    long = simulation.run(loaded, tmp_path / "long.h5", chunk_wall_target=float("inf"))
    assert one.complete and long.complete
    a, b = datasets(one.path), datasets(long.path)
    assert sorted(a) == sorted(b)
    for key in a:
        assert np.array_equal(a[key], b[key], equal_nan=a[key].dtype.kind == "f"), key


def test_a_sweep_case_leaves_the_module_default_alone(tmp_path):
    from drillsim.sweep import STATUS_OK, run_case

    before = simulation.CHUNK_WALL_TARGET
    spec = {"name": "case", "text": HORIZONTAL.read_text(), "base_dir": str(HORIZONTAL.parent),
            "source": str(HORIZONTAL), "overrides": ["simulation.duration=0.3"],
            "override_map": {"simulation.duration": 0.3}, "output": str(tmp_path / "c.h5"),
            "hash": "0"}
    result = run_case(spec)
    assert result["status"] == STATUS_OK, result
    assert simulation.CHUNK_WALL_TARGET == before
