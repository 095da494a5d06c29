"""Axial replay of a trip (drillsim.tuning.axial_replay, scripts/f4_axial_replay.py): the
stroke splitter on a hand-made log with known strokes, the PCHIP block path through the
recorded positions, and three strokes of the Volve F-4 trip 5 replayed by the dynamic
model against the measured hookload.

Bound of the F-4 test: the static soft-string fit of trips 1, 2, 4, 5 leaves an RMS
residual of 25 kN running in (45 kN pulling out; docs/friction_tuning.md). The dynamic
replay has the same friction, mass scale and block weights, so its error is the static
model's plus the string's axial vibration seen at the 15 s samples; over the whole of
trip 5 that vibration adds 2-3 kN with the PCHIP block path and 10 kN with the linear one
(21.4 and 28.9 kN against 18.9 kN static). 1.5 x 25 kN = 37.5 kN leaves room for that,
and fails for a wrong block weight, mass scale or friction direction (each moves the
hookload of a 2 km string by 60 kN or more) or for samples read at the wrong time of a
stroke (the string in the slips or being lifted out: 600 kN off).
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from tuning_helpers import CONFIGS

from drillsim.tuning.axial_replay import block_path, split_strokes
from tests.shared_data import shared_fielddata_or_skip

F4_PLAN = CONFIGS / "volve_f4_trips.yaml"
F4_LOG = "volve_F4_rig_time_2016.csv"
SLIPS, STRING = 300e3, 900e3  # N, hookload in slips and off the slips
THRESHOLD = 400e3  # N


def _log(moves):
    """(t, x, hookload) of 5 s rows: each move is ('slips', rows, block moves), or
    ('move', [bit step per row, ...]) off the slips; hookload on every third row."""
    t, x, hook = [], [], []
    bit = 2000.0
    for kind, arg in moves:
        if kind == "slips":
            for _ in range(arg):
                t.append(5.0 * len(t))
                x.append(bit)
                hook.append(SLIPS)
        else:
            for step in arg:
                t.append(5.0 * len(t))
                x.append(bit)
                hook.append(STRING)
                bit += step
            t.append(5.0 * len(t))  # the row the motion ends on, still off the slips
            x.append(bit)
            hook.append(STRING)
    hook = np.array(hook)
    hook[np.arange(hook.size) % 3 != 0] = np.nan
    return np.array(t), np.array(x), hook


def test_the_splitter_finds_each_stroke_between_in_slips_samples():
    pull = [-1.5] * 9  # 13.5 m out
    pause = [-1.5] * 4 + [0.0] * 4 + [-1.5] * 5  # 13.5 m out with a 20 s stop off the slips
    lift = [-0.25, -0.25, 0.25, 0.25]  # lifted 0.5 m and set back: no stroke
    run_in = [1.5] * 9
    t, x, hook = _log([("slips", 12), ("move", pull), ("slips", 12), ("move", pause),
                       ("slips", 12), ("move", lift), ("slips", 12), ("move", run_in),
                       ("slips", 12), ("move", pull)])  # the last: no in-slips sample after
    strokes = split_strokes(t, x, hook, THRESHOLD)
    assert [s.direction for s in strokes] == [-1, -1, 1]
    assert [s.number for s in strokes] == [1, 2, 3]
    assert np.allclose([s.travel for s in strokes], 13.5)
    in_slips = np.flatnonzero(np.isfinite(hook) & (hook < THRESHOLD))
    for s in strokes:
        # it starts on an in-slips sample, holds none, and ends on the last moving row
        assert s.first in in_slips
        assert not np.any((in_slips > s.first) & (in_slips <= s.last))
        assert x[s.last] != x[s.last - 1]
        assert s.last + 1 == x.size or x[s.last + 1] == x[s.last]
        assert s.duration == t[s.last] - t[s.first]
    # the first stroke: 12 rows in slips (last sample on row 9, rows 0, 3, 6, 9), 9 steps
    assert (strokes[0].first, strokes[0].last) == (9, 21)
    assert len(split_strokes(t, x, hook, THRESHOLD, min_travel=0.0)) == 4  # the lift too (net 0)


def test_the_pchip_block_path_goes_through_the_recorded_positions():
    t = np.arange(0.0, 50.0, 5.0)
    block = np.array([1.0, 1.0, 2.5, 5.0, 8.0, 11.0, 13.5, 14.0, 14.0, 14.0])
    rows, height = block_path(t, block, "pchip")
    assert rows[0] == 0.0 and rows[-1] == 45.0 and np.allclose(np.diff(rows), 1.0)
    assert np.allclose(np.interp(t, rows, height), block)
    assert np.all(np.diff(height) >= -1e-12)  # monotone data, monotone path: no overshoot
    same_t, same = block_path(t, block, "linear")
    assert same_t is t and same is block


@pytest.fixture(scope="module")
def f4_log():
    folder = shared_fielddata_or_skip()
    if not (folder / F4_LOG).is_file():
        pytest.skip(f"{F4_LOG} not in {folder}")
    return folder


def test_three_strokes_of_f4_trip_5_replayed_within_the_static_fit_bound(f4_log, tmp_path):
    from drillsim.tuning.axial_replay import axial_replay

    t0 = time.perf_counter()
    res = axial_replay(F4_PLAN, f4_log / F4_LOG, max_strokes=3, folder=tmp_path,
                       overrides=[f"trajectory.survey_file={f4_log / 'volve_F4_survey.csv'}"])
    wall = time.perf_counter() - t0
    assert res.trip == 5  # the most moving samples of trips 1, 2, 4, 5 (74)
    assert res.direction.startswith("run in")
    assert res.n_strokes_trip == 8 and len(res.runs) == 3
    assert all(r.samples.size >= 5 for r in res.runs)
    # the friction and mass scale are the tune-friction fit of trips 1, 2, 4, 5
    assert res.mu_cased == pytest.approx(0.271, abs=0.002)
    assert res.mass_scale == pytest.approx(0.903, abs=0.002)
    assert np.all(np.isfinite(res.dynamic))
    dynamic, static = res.stats("dynamic"), res.stats("static")
    print(f"3 strokes, {res.sample_index.size} samples: dynamic RMS {dynamic['rms'] / 1e3:.1f}"
          f" kN (mean {dynamic['mean'] / 1e3:+.1f}), static {static['rms'] / 1e3:.1f} kN "
          f"(mean {static['mean'] / 1e3:+.1f}); {wall:.1f} s")
    assert dynamic["rms"] < 1.5 * 25e3
    assert static["rms"] < 1.5 * 25e3
    # one replay log and one run file per stroke, the recorded hookload stored beside it
    assert len(list(tmp_path.glob("stroke_*.csv"))) == len(list(tmp_path.glob("stroke_*.h5"))) == 3
