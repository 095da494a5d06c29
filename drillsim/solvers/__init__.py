"""Integrators as strategies: each produces chunks of output samples for the writer.

`fixed`: the jitted symplectic-Euler loop with local implicit contacts (default).
`implicit`: trapezoidal chains by tridiagonal solves, O(N) per step, for fine meshes.
`lsoda`: scipy's LSODA on the smooth right-hand side, banded Jacobian (verification).
"""

from fractions import Fraction

import numpy as np


def sample_times(first: int, count: int, interval: float) -> np.ndarray:
    """The times of output samples first .. first + count - 1 (global indices), s.

    t_k = k x interval, rounded once: an interval that is a ratio of whole numbers
    (10 ms = 1/100 s) gives (k x 1) / 100, the double nearest each decimal time, so the
    sample of 60 s is stored as 60.0 (as (k x steps per sample) x dt it could be
    60.00000000000001, which `t <= 60` and xarray's `.sel(time=60.0)` miss). Any other
    interval: k x interval. The steps themselves are not moved: the kernels take their
    time from the step count."""
    k = np.arange(first, first + count, dtype=np.float64)
    ratio = Fraction(interval).limit_denominator(1_000_000)
    if float(ratio) == interval and ratio.numerator * (first + count) < 2**53:
        # numerator x k is exact in float64 below 2^53: one rounding, the division
        return k * ratio.numerator / ratio.denominator
    return k * interval


def sample_time(k: int, interval: float) -> float:
    """The time of output sample k (sample_times of one sample), s."""
    return float(sample_times(k, 1, interval)[0])
