"""The one decorator every kernel uses: numba njit, cached on disk, fast math without
the no-NaN/no-Inf assumptions (the solver must still detect a non-finite state)."""

from numba import njit

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}


def kernel(fn):
    return njit(cache=True, fastmath=FASTMATH)(fn)
