"""Numba kernels: SI floats and flat float64 arrays only.

Nothing in this package imports pydantic, h5py, typer or a config object (a test checks
it). Layers (docs/architecture.md): one module per physical sub-model (`friction`,
`normal_force`, `bit_rock`, `mud_motor`, `top_drive`, `boundaries`); the force assembly
that binds them to the plan's SP / NP (`assembly`, `wall_contact`, `drive_law`, with
the mode codes of `enums`); the time schemes `step` (fixed step) and `rhs` (smooth
dy/dt for LSODA); `sampling` for the output channels of a state.

Compiled kernels are cached on disk (`cache=True`). Numba checks only the timestamp of
a function's own file, so a kernel that inlines a changed function from another file
(a kernel of another module, a layout constant, torque_drag's segment step in tuning)
would be served stale; the cache folder is therefore keyed by a hash of every .py file
of the drillsim package: any change anywhere gets a fresh folder and a recompile
(unless NUMBA_CACHE_DIR is set by the user). Modules outside this package that jit
functions import it first, so its folder applies to them too.
"""

import hashlib
import os
from pathlib import Path


def _cache_dir() -> Path:
    package = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for source in sorted(package.rglob("*.py")):
        digest.update(source.relative_to(package).as_posix().encode())
        digest.update(source.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return base / "drillsim" / "numba" / digest.hexdigest()[:16]


if not os.environ.get("NUMBA_CACHE_DIR"):
    import numba

    try:
        folder = _cache_dir()
        folder.mkdir(parents=True, exist_ok=True)
        numba.config.CACHE_DIR = str(folder)
    except OSError:  # read-only home: fall back to numba's default (__pycache__)
        pass
