"""The decorator every kernel uses: numba njit, cached on disk, fast math without
the no-NaN/no-Inf assumptions (the solver must still detect a non-finite state); and
`exact_kernel`, its IEEE twin for the static soft-string kernels."""

from numba import njit

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}


def kernel(fn):
    return njit(cache=True, fastmath=FASTMATH)(fn)


def exact_kernel(fn):
    """numba njit, cached on disk like `kernel`, but with IEEE arithmetic (no fast-math).

    For the static soft-string kernels (kernels/torque_drag.py, kernels/broomstick.py):
    they are the verified reference of the torque-and-drag checks (V3/V4 exact to
    rounding) and the forward model of the friction fit. Fast math moves their results
    by a few ulp only, but least squares carries that into the fitted values (about
    1e-11 relative), so the fit would no longer repeat its earlier results to the bit.
    """
    return njit(cache=True)(fn)
