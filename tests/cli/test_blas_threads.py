"""The command line runs with one BLAS thread unless the user sets another number: the
thread pools of numpy's and scipy's OpenBLAS cost every command 0.3-0.4 s of CPU at
start-up (scripts/bench.py) and drillsim's linear algebra is small."""

from __future__ import annotations

import os
import subprocess
import sys

COUNT_THREADS = ("import os, drillsim.cli, numpy, scipy.linalg; "
                 "print(os.environ['OPENBLAS_NUM_THREADS'], len(os.listdir('/proc/self/task')))")


def _run(env_value: str | None) -> list[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS",
                                                              "OMP_NUM_THREADS",
                                                              "GOTO_NUM_THREADS")}
    if env_value is not None:
        env["OPENBLAS_NUM_THREADS"] = env_value
    out = subprocess.run([sys.executable, "-c", COUNT_THREADS], env=env, text=True,
                         capture_output=True, check=True)
    return out.stdout.split()


def test_the_cli_starts_no_blas_threads():
    setting, threads = _run(None)
    assert setting == "1"
    assert threads == "1"  # the main thread alone: no OpenBLAS pool was started


def test_a_users_setting_is_kept():
    setting, _ = _run("2")
    assert setting == "2"
