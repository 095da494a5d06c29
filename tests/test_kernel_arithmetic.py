"""The kernels divide as IEEE does (drillsim/kernels/jit.py, ERROR_MODEL).

A zero divisor gives inf or nan, which the run loop detects as a non-finite state and
reports with the file kept (tests/cli/test_cli_faults.py), instead of numba's default
error model, which tests every divisor and raises ZeroDivisionError from inside the
kernel (a traceback, nothing kept). The check uses a real kernel: the friction element's
implicit velocity, m (u' - u)/h = P - k (q + h u') - ..., whose denominator
m + h (c + c_x) + h^2 (k + k_x) is zero for a massless, springless, undamped node.
"""

from __future__ import annotations

import math

from drillsim.kernels.friction import _implicit_velocity
from drillsim.kernels.jit import ERROR_MODEL


def test_the_kernels_use_the_ieee_error_model():
    assert ERROR_MODEL == "numpy"


def test_a_zero_divisor_in_a_kernel_gives_inf_or_nan_not_an_exception():
    # (m u + h (P - k q + c_x u)) / (m + h (c + c_x) + h^2 (k + k_x)) with m = c = k = 0
    pushed = _implicit_velocity(0.0, 1.0, 5.0, 1e-3, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert math.isinf(pushed) and pushed > 0.0
    at_rest = _implicit_velocity(0.0, 0.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert math.isnan(at_rest)
    # and an ordinary division is the plain IEEE quotient: (2 * 3 + 0) / 2 = 3
    assert _implicit_velocity(2.0, 3.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 0.0, 0.0) == 3.0
