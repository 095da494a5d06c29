"""Session set-up shared by every test: a warm numba cache before the first test.

A kernel compiled fresh inside a process can differ in the last bit from the same kernel
loaded from the on-disk cache (measured: energy/damping_dissipation of 4 golden cases,
max 3e-14, at the base commit too, with an empty XDG_CACHE_HOME). The golden outputs
were written with cached kernels, and the cache folder is keyed by the package's
sources (drillsim/kernels/__init__.py), so the first test run after any edit starts
cold. Before the first test, one subprocess therefore runs every golden case for a few
steps: it compiles and caches every kernel specialisation the suite uses, and the test
process then loads them all from the cache. A marker in the keyed folder skips this
when the folder is warm already.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

WARM_UP = """
import sys, tempfile
from pathlib import Path
from tests.golden.cases import CASES, NEEDS_SHARED, run_case
import tests.golden.cases as cases
from tests.shared_data import shared_fielddata
have_shared = (shared_fielddata() / "volve_F9A_survey.csv").is_file()
with tempfile.TemporaryDirectory() as tmp:
    for name, (plan, overrides, duration) in sorted(CASES.items()):
        if name in NEEDS_SHARED and not have_shared:
            continue
        cases.CASES[name] = (plan, overrides, 0.2)
        run_case(name, Path(tmp) / "warm.h5")
"""


def _cache_folder() -> Path | None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    from drillsim.kernels import _cache_dir

    return _cache_dir()


def pytest_sessionstart(session: pytest.Session) -> None:
    folder = _cache_folder()
    marker = folder / ".warm" if folder is not None else None
    if marker is not None and marker.exists():
        return
    done = subprocess.run([sys.executable, "-c", WARM_UP], cwd=ROOT, capture_output=True,
                          text=True, check=False)
    if done.returncode != 0:
        # the tests themselves will report what is broken; compile in-process then
        print(f"numba cache warm-up failed:\n{done.stderr[-2000:]}", file=sys.stderr)
        return
    if marker is not None:
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text("every golden case ran from this cache folder\n")
