"""scripts/bench.py measures what it says: its timed run simulates the duration it is
given (the README quotes its real-time factors; a run of the plan's own 20 s whatever
`--duration` said went unnoticed while the two agreed)."""

from __future__ import annotations

import importlib.util
import json
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("bench", ROOT / "scripts" / "bench.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_timed_run_simulates_the_duration_asked_for(tmp_path):
    bench = _bench()
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    result = json.loads(bench.run_py(bench.RUN_ONE, str(bench.PLAN), "30", "0.3",
                                     str(tmp_path / "b.h5"), "rotating_off_bottom", env=env))
    # 0.3 s, not the plan's 20 s; the figures per node-step follow from it
    assert abs(result["simulated"] - 0.3) < 1e-9
    steps = result["simulated"] / result["dt"]
    assert abs(result["ns_per_node_step"]
               - 1e9 * result["wall"] / (steps * result["nodes"])) < 1e-6


def test_the_kernel_time_is_measured_for_the_implicit_solver_too(tmp_path):
    # --against compares the kernels of two trees on the 1000-node implicit case: its
    # run_chunk must be timed (it is the implicit solver's own, not the fixed one's)
    bench = _bench()
    assert any(bench.IMPLICIT in extra for _, _, extra in bench.SIDE_CASES)
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    result = json.loads(bench.run_py(bench.RUN_ONE, str(bench.PLAN), "2.87", "0.2",
                                     str(tmp_path / "b.h5"), "drilling", bench.IMPLICIT,
                                     env=env))
    assert result["nodes"] == 1001 and abs(result["simulated"] - 0.2) < 1e-9
    assert 0.0 < result["kernel_ns_per_node_step"] <= result["ns_per_node_step"]
