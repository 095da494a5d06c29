"""Issue 18.10: a damaged on-disk kernel cache is detected, cleared and rebuilt with a
warning, never an error, and never blamed on the plan (drillsim.kernels.jit).

Before, an overwritten cache file broke every command that ran a kernel, reported as
"invalid input in base.yaml: 'utf-8' codec can't decode" (exit 2) or as an internal
error (exit 1). Each test fills a cache of its own (XDG_CACHE_HOME), damages its files,
and runs the command again.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from tests.hardening.conftest import HORIZONTAL


def _drillsim(exe, cache: Path, *args) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR",
                                                            "NUMBA_DISABLE_JIT")}
    env["XDG_CACHE_HOME"] = str(cache)
    return subprocess.run([str(exe), *map(str, args)], env=env, capture_output=True,
                          text=True, timeout=900, check=False)


def _damage(cache: Path, how: str) -> int:
    files = [p for p in cache.rglob("*") if p.is_file() and p.suffix in (".nbi", ".nbc")]
    for path in files:
        data = path.read_bytes()
        if how == "garbage":
            path.write_bytes(bytes((b * 7 + 13) % 256 for b in data[:200]))
        elif how == "empty":
            path.write_bytes(b"")
        else:  # cut in half, as by a full disk or a killed writer
            path.write_bytes(data[: len(data) // 2])
    return len(files)


@pytest.fixture(scope="module")
def filled(tmp_path_factory, drillsim_exe) -> tuple[Path, dict]:
    """A cache filled by one torque-drag (compiled once, copied for each test)."""
    cache = tmp_path_factory.mktemp("filled") / "cache"
    first = _drillsim(drillsim_exe, cache, "torque-drag", HORIZONTAL, "--json")
    assert first.returncode == 0, first.stderr
    return cache, json.loads(first.stdout)


@pytest.mark.parametrize("how", ["garbage", "empty", "half"])
def test_torque_drag_rebuilds_a_damaged_cache(tmp_path, drillsim_exe, filled, how):
    cache = tmp_path / "cache"
    shutil.copytree(filled[0], cache)
    assert _damage(cache, how) > 3
    damaged = _drillsim(drillsim_exe, cache, "torque-drag", HORIZONTAL, "--json")
    assert damaged.returncode == 0, damaged.stderr
    assert "compiled-kernel cache is damaged" in damaged.stderr
    assert "invalid input" not in damaged.stderr and "internal error" not in damaged.stderr
    assert json.loads(damaged.stdout) == filled[1]
    again = _drillsim(drillsim_exe, cache, "torque-drag", HORIZONTAL, "--json")
    assert again.returncode == 0 and "damaged" not in again.stderr  # rebuilt


def test_a_run_rebuilds_a_damaged_cache(tmp_path, drillsim_exe):
    cache = tmp_path / "cache"
    out = tmp_path / "run.h5"
    first = _drillsim(drillsim_exe, cache, "run", HORIZONTAL, "-o", out, "--duration",
                      "0.05", "-q")
    assert first.returncode == 0, first.stderr
    assert _damage(cache, "garbage") > 10
    damaged = _drillsim(drillsim_exe, cache, "run", HORIZONTAL, "-o", out, "--duration",
                        "0.05", "-q", "--overwrite")
    assert damaged.returncode == 0, damaged.stderr
    assert "compiled-kernel cache is damaged" in damaged.stderr
    assert "invalid input" not in damaged.stderr and "Traceback" not in damaged.stderr
