"""Sample times are the decimal times of the output interval (drillsim.solvers.sample_times).

Computed as (k x steps per sample) x dt, a time such as 0.03 s was stored as
0.030000000000000002 whenever dt = interval / steps did not round back (the lumped
horizontal example: dt = 10 ms / 6, 42 % of its samples one ulp off), and `t <= 60`
or xarray's `.sel(time=60.0)` missed the sample of 60 s. Each integrator now stores
the double nearest k x interval; its steps are not moved (the kernels count steps).
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import h5py
import numpy as np
import pytest

from drillsim.config.loader import load_plan
from drillsim.simulation import run
from drillsim.solvers import sample_times

HORIZONTAL = Path(__file__).resolve().parents[2] / "configs" / "horizontal_well.yaml"


@pytest.mark.parametrize("interval", [0.01, 0.1, 0.002, 0.025, 1.0 / 3.0])
def test_each_time_is_the_nearest_double_to_k_intervals(interval):
    k = np.arange(0, 200_001)
    times = sample_times(0, k.size, interval)
    exact = Fraction(interval).limit_denominator(1_000_000)
    # the nearest double to k x (the interval as the ratio it stands for)
    expected = np.array([float(int(i) * exact) for i in k[::997]])
    assert np.array_equal(times[::997], expected)
    assert sample_times(1234, 3, interval)[0] == times[1234]


def test_an_interval_that_is_no_small_ratio_is_multiplied():
    interval = 0.0123456789123
    assert np.array_equal(sample_times(5, 3, interval), np.arange(5, 8) * interval)


@pytest.mark.parametrize("method", ["fixed", "implicit", "lsoda"])
def test_a_run_stores_the_decimal_times(tmp_path, method):
    duration = 0.2 if method == "lsoda" else 1.0
    loaded = load_plan(HORIZONTAL, [f"simulation.integrator.method={method}"])
    out = tmp_path / f"{method}.h5"
    run(loaded, out, overwrite=True, duration=duration)
    with h5py.File(out, "r") as f:
        t = f["time"][:]
        string_t = f["string/time"][:]
    k = np.arange(t.size)
    assert np.array_equal(t, k / 100.0)  # 10 ms: k / 100, correctly rounded
    assert t[-1] == duration
    assert np.array_equal(string_t, t[::10])  # the along-string samples, every 0.1 s
