"""The one decorator every kernel uses: numba njit, cached on disk, fast math without
the no-NaN/no-Inf assumptions (the solver must still detect a non-finite state).

`exact_kernel` is its IEEE twin for the static soft-string kernels (below).

`@kernel` compiles a function of its own (a sub-model kernel, an integrator; LLVM may
still inline it into a caller). `@kernel(inline=True)` marks a piece of the force
assembly that numba splices into each caller before LLVM sees it (numba
`inline="always"`), as if its code were written out there.

Bit-for-bit results across a refactor. With `reassoc` and `contract`, LLVM orders the
factors of a product and fuses multiply-adds according to where each operand is
defined and to the code around it, so the same expressions in a differently shaped
function can round differently in the last bit (and the stick-slip dynamics amplify
it). The assembly pieces were therefore shaped so that each integrator compiles to the
code it had before they were shared: a piece that was inline code is `inline=True`, a
piece that was a call stays a called `@kernel`, SP is read where it was read, and the
branches are where they were. tests/golden checks the result; a step-by-step
comparison with the previous kernels finds the first differing state when it fails.
(Numba's in-process JIT and its cached object code also differ in the last bit on a
few energy accumulators; the golden files were written from cached kernels.)
"""

import warnings

from numba import njit

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}
# IEEE division: x / 0 gives inf or nan, which the run loop detects as a non-finite state
# (the file kept, marked incomplete), instead of numba's default (Python's model) test
# of every divisor for zero, which raised ZeroDivisionError. Without those branches LLVM
# schedules the arithmetic more freely: the implicit kernel 15-20 % faster, the fixed
# one 0-29 % (two measurements, CHANGELOG); results move by rounding only.
ERROR_MODEL = "numpy"


class KernelCacheWarning(UserWarning):
    """A damaged file of the on-disk kernel cache was found, cleared and rebuilt."""


_DAMAGE_REPORTED: list[str] = []  # the first damaged kernel of this process


def _without_refresh(cache):
    """numba's cache load without its context refresh, or None where this numba has not
    the pieces (then its own load_overload is used).

    numba's `load_overload` first refreshes the target context: it imports and installs
    every lowering registry (linalg, random, typed containers, jitclass, ...), about
    0.17 s of every command's start, which only a compilation needs; numba's compiler
    refreshes the context itself before it compiles (compiler.compile_extra), so a cache
    miss still finds the registries. Loading machine code needs the runtime (NRT) the
    code calls into, which is initialised here as the refresh would."""
    guard = getattr(cache, "_guard_against_spurious_io_errors", None)
    load = getattr(cache, "_load_overload", None)
    try:
        from numba.core.runtime import rtsys
    except ImportError:
        return None
    if guard is None or load is None or not hasattr(rtsys, "initialize"):
        return None

    def load_overload(sig, target_context):
        # the runtime the loaded code links against (CPUContext.load_additional_registries)
        rtsys.initialize(target_context)
        with guard():
            return load(sig, target_context)
        return None  # the guard swallowed a spurious I/O error: compile

    return load_overload


def _guard_cache(dispatcher):
    """Make a damaged cache entry of `dispatcher` (a truncated or overwritten .nbi/.nbc
    file: pickle, EOF or decoding errors) a warning and a recompile, never an error of
    the caller: numba would raise it from the first call, where drillsim would report it
    as a problem of the plan. The entry is cleared (numba's own flush writes an empty
    index) and the compiled kernel saved anew."""
    cache = getattr(dispatcher, "_cache", None)  # numba's per-function cache (private)
    original = getattr(cache, "load_overload", None)
    if original is None:
        return dispatcher
    load = _without_refresh(cache) or original

    def load_overload(sig, target_context):
        try:
            return load(sig, target_context)
        except Exception as exc:  # noqa: BLE001 - any damage means: rebuild
            if not _DAMAGE_REPORTED:  # once per process: one damaged folder, one word
                _DAMAGE_REPORTED.append(dispatcher.__name__)
                folder = getattr(cache, "_cache_path", "?")
                warnings.warn(KernelCacheWarning(
                    f"drillsim: the compiled-kernel cache is damaged ({dispatcher.__name__}: "
                    f"{type(exc).__name__}: {exc}); the damaged entries are cleared and the "
                    f"kernels compiled again (cache folder {folder})"), stacklevel=2)
            try:
                cache.flush()
            except Exception:  # noqa: BLE001 - an unwritable cache: compile uncached
                pass
            return None

    cache.load_overload = load_overload
    return dispatcher


def kernel(fn=None, *, inline: bool = False, nogil: bool = False):
    """`@kernel` or `@kernel(inline=True)` (see the module docstring).

    `nogil=True` releases the GIL while the kernel runs (the same machine code): the
    fixed-step loop runs in a worker thread so that the main thread stays free to take
    SIGINT/SIGTERM and raise the loop's stop flag (drillsim.solvers.fixed)."""
    if fn is None:
        return lambda f: kernel(f, inline=inline, nogil=nogil)
    return _guard_cache(njit(cache=True, fastmath=FASTMATH, error_model=ERROR_MODEL,
                             inline="always" if inline else "never", nogil=nogil)(fn))


def exact_kernel(fn):
    """numba njit, cached on disk like `kernel`, but with IEEE arithmetic (no fast-math).

    For the static soft-string kernels (kernels/torque_drag.py, kernels/broomstick.py):
    they are the verified reference of the torque-and-drag checks (V3/V4 exact to
    rounding) and the forward model of the friction fit. Fast math moves their results
    by a few ulp only, but least squares carries that into the fitted values (about
    1e-11 relative), so the fit would no longer repeat its earlier results to the bit.
    """
    return _guard_cache(njit(cache=True)(fn))
