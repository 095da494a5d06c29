"""The on-disk numba cache can never serve a stale kernel (drillsim/kernels/__init__.py).

Numba validates a cached function by the timestamp of its own source file only. A
kernel that inlines a function of another file (the broomstick batch kernels
inline the torque-and-drag segment step of kernels/torque_drag.py; the step kernel inlines layout constants) would keep its
old machine code after an edit of that other file. drillsim keys the cache folder by a
hash of every .py file of the package, so any edit gets a fresh folder.

The proof runs in a temporary copy of the package (PYTHONPATH) with its own empty cache
(XDG_CACHE_HOME): compute, compute again (served from the cache: the check would be
empty otherwise), edit the inlined function in the other file, compute again and see the
new result.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# T_top of a rotating string (no friction term): T_bit + sum W cos(a) over the segments,
# by kernels.broomstick.trip_tops, which inlines kernels.torque_drag.segment_step
TRIP_TOPS = """
import json, math, sys
import numpy as np
import numba
import drillsim
from drillsim.kernels import broomstick
W = np.array([1000.0, 2000.0, 3000.0])
inc = np.array([0.0, 0.5, 1.0])
zero = np.zeros(3)
out = np.empty(1)
broomstick.trip_tops(W, inc, zero, zero, zero, np.array([0]), np.array([3]),
                     np.array([-500.0]), 0.2, 0.3, 0.0, out)
"""
SCRIPT = TRIP_TOPS + """
print(json.dumps({"file": drillsim.__file__, "cache_dir": numba.config.CACHE_DIR,
                  "top": float(out[0]),
                  "hits": sum(broomstick.trip_tops.stats.cache_hits.values()),
                  "misses": sum(broomstick.trip_tops.stats.cache_misses.values())}))
"""
W_COS = 1000.0 + 2000.0 * 0.8775825618903728 + 3000.0 * 0.5403023058681398

ORIGINAL = "    g = W * math.cos(inc_mean)\n"
EDITED = "    g = 2.0 * W * math.cos(inc_mean)\n"


def _compute(copy: Path, cache: Path) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT")}
    env.update(PYTHONPATH=str(copy), XDG_CACHE_HOME=str(cache))
    done = subprocess.run([sys.executable, "-c", SCRIPT], env=env, cwd=copy,
                          capture_output=True, text=True, timeout=600, check=False)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_an_edit_of_an_inlined_function_in_another_file_recompiles(tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(ROOT / "drillsim", copy / "drillsim",
                    ignore=shutil.ignore_patterns("__pycache__"))
    cache = tmp_path / "cache"

    first = _compute(copy, cache)
    assert Path(first["file"]).resolve().parent == (copy / "drillsim").resolve()
    assert Path(first["cache_dir"]).resolve().is_relative_to(cache.resolve())
    assert first["misses"] >= 1 and first["hits"] == 0  # an empty cache: compiled
    assert first["top"] == pytest.approx(-500.0 + W_COS, rel=1e-12)

    again = _compute(copy, cache)
    assert again["hits"] >= 1 and again["misses"] == 0, again  # served from the cache
    assert again["top"] == first["top"]

    # edit only kernels/torque_drag.py: broomstick.py (the file numba checks) keeps its
    # timestamp
    caller = copy / "drillsim" / "kernels" / "broomstick.py"
    tuning_stat = caller.stat().st_mtime_ns
    source = copy / "drillsim" / "kernels" / "torque_drag.py"
    text = source.read_text()
    assert text.count(ORIGINAL) == 1, "test bug: the line to edit has moved"
    source.write_text(text.replace(ORIGINAL, EDITED))
    assert caller.stat().st_mtime_ns == tuning_stat

    edited = _compute(copy, cache)
    assert edited["top"] == pytest.approx(-500.0 + 2.0 * W_COS, rel=1e-12), edited
    assert edited["cache_dir"] != first["cache_dir"]


def _numba_modules() -> list[str]:
    """Every module of the package whose source jits a function."""
    package = ROOT / "drillsim"
    names = []
    for path in sorted(package.rglob("*.py")):
        text = path.read_text()
        if "njit" in text or "@kernel" in text or "@exact_kernel" in text:
            names.append(".".join(path.relative_to(ROOT).with_suffix("").parts))
    return names


def test_every_jitted_function_caches_in_the_keyed_folder(tmp_path):
    """Imported first, in a fresh interpreter, each module that jits functions puts
    their cache in the keyed folder (not numba's default __pycache__)."""
    modules = _numba_modules()
    assert "drillsim.kernels.torque_drag" in modules and "drillsim.kernels.step" in modules
    script = """
import importlib, json, sys
from numba.core.registry import CPUDispatcher
module = importlib.import_module(sys.argv[1])
import numba
found = {name: str(f._cache._cache_path) for name, f in vars(module).items()
         if isinstance(f, CPUDispatcher) and f.__module__ == module.__name__}
print(json.dumps({"cache_dir": numba.config.CACHE_DIR, "functions": found}))
"""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    jitted = 0
    for name in modules:
        done = subprocess.run([sys.executable, "-c", script, name], env=env,
                              capture_output=True, text=True, timeout=300, check=False)
        assert done.returncode == 0, done.stderr
        data = json.loads(done.stdout.strip().splitlines()[-1])
        assert data["cache_dir"].startswith(str(tmp_path)), (name, data["cache_dir"])
        for function, path in data["functions"].items():
            assert path.startswith(data["cache_dir"]), (name, function, path)
            jitted += 1
    assert jitted > 20  # the simulation, torque-and-drag and broomstick kernels


# A kernel served from the cache, then a new function compiled in the same process
# (drillsim.kernels.jit._without_refresh): numba's load would refresh its context first,
# importing every lowering registry (numba.typed, numba.np.linalg, ...); drillsim's load
# leaves that to the compiler, which refreshes the context itself before it compiles.
LOAD_THEN_COMPILE = TRIP_TOPS + """
loaded_without_registries = "numba.typed.typeddict" not in sys.modules

@numba.njit
def fresh(n):
    a = np.zeros(n)
    for i in range(n):
        a[i] = math.sqrt(i)
    return a.sum()

print(json.dumps({"top": float(out[0]),
                  "hits": sum(broomstick.trip_tops.stats.cache_hits.values()),
                  "misses": sum(broomstick.trip_tops.stats.cache_misses.values()),
                  "loaded_without_registries": loaded_without_registries,
                  "fresh": fresh(5)}))
"""


def test_a_cached_kernel_loads_without_the_registries_and_compiling_still_works(tmp_path):
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT")}
    env.update(XDG_CACHE_HOME=str(tmp_path / "cache"))

    def once() -> dict:
        done = subprocess.run([sys.executable, "-c", LOAD_THEN_COMPILE], env=env, cwd=ROOT,
                              capture_output=True, text=True, timeout=600, check=False)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout.strip().splitlines()[-1])

    first = once()  # an empty cache: trip_tops compiled (the compiler refreshes)
    assert first["misses"] >= 1 and first["hits"] == 0
    again = once()
    assert again["hits"] >= 1 and again["misses"] == 0, again
    assert again["loaded_without_registries"], "the cache load refreshed numba's context"
    assert again["top"] == first["top"] == pytest.approx(-500.0 + W_COS, rel=1e-12)
    # the new function compiled after the refresh-free load: 0 + 1 + sqrt 2 + sqrt 3 + 2
    assert again["fresh"] == pytest.approx(3.0 + math.sqrt(2.0) + math.sqrt(3.0), rel=1e-15)
