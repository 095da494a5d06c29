"""Issue 18.12: a long field file (1e6 rows) took 1 ms a row in tune-friction with no
progress: a segment bundle was built for every distinct bit depth (measured: 200,000 rows
of a drilling log in 170 s, 0.85 ms a row). Past MAX_EXACT_DEPTHS distinct depths the
string is modelled at a grid of depths (drillsim/tuning/forward.py), said in a note; the
CLI shows a bar while the bundles are built. Logs with fewer depths are unchanged.
"""

from __future__ import annotations

import numpy as np

from drillsim import api
from drillsim.tuning.forward import DEPTH_GRID_STEPS, MAX_EXACT_DEPTHS, depth_grid
from tests.hardening.conftest import CONFIGS, FIELDDATA

TWIN = CONFIGS / "twin_well.yaml"
DRILL = FIELDDATA / "twin_drilling_log.csv"


def test_few_depths_keep_their_own_string():
    depths = np.linspace(1500.0, 2000.0, MAX_EXACT_DEPTHS)
    assert depth_grid(depths) is None


def test_many_depths_go_to_the_finest_grid_that_is_small_enough():
    # 20,000 distinct depths over 500 m: a 0.1 m grid gives 5001 cells, 0.2 m 2501
    depths = np.linspace(1500.0, 2000.0, 20_000)
    step = depth_grid(depths)
    assert step == 0.2
    assert np.unique(np.round(depths / step)).size <= MAX_EXACT_DEPTHS
    finer = DEPTH_GRID_STEPS[DEPTH_GRID_STEPS.index(step) - 1]
    assert np.unique(np.round(depths / finer)).size > MAX_EXACT_DEPTHS


def _long_log(tmp_path, rows: int):
    """The twin drilling log repeated at finely spaced depths."""
    lines = DRILL.read_text().splitlines()
    data = lines[1:]
    out = [lines[0]]
    for i in range(rows):
        cells = data[i % len(data)].split(",")
        cells[0] = f"{1500.0 + i * 0.05:.3f}"
        out.append(",".join(cells))
    path = tmp_path / "long.csv"
    path.write_text("\n".join(out) + "\n")
    return path


def test_a_long_log_is_gridded_with_a_note_and_reports_progress(tmp_path):
    path = _long_log(tmp_path, 6_000)  # 6000 depths over 300 m: a 0.1 m grid
    calls = []
    report = api.tune_friction(TWIN, path, progress=lambda done, total: calls.append(
        (done, total)))
    assert any("nearest multiple of 0.1 m" in note for note in report["notes"])
    # at most 3001 cells of 0.1 m over 300 m (fewer: rows the selection drops)
    assert calls and calls[-1][0] == calls[-1][1] and 2500 < calls[-1][1] <= 3001
    assert all(a[0] < b[0] for a, b in zip(calls, calls[1:]))
    assert report["converged"]
    # the grid moves each depth by at most 5 cm: the fit stays where the exact one is
    exact = api.tune_friction(TWIN, _long_log(tmp_path, MAX_EXACT_DEPTHS))
    assert abs(report["mu_cased"] - exact["mu_cased"]) < 0.01
