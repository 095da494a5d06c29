"""Wait on events of a running `drillsim run`, not on the clock: the output file appears,
then holds at least N samples (so the run loop has written chunks).

The writer never modifies the file in place: each write (a few times a second of wall
time) goes to a copy renamed over the file (drillsim/output.py). The probe reads the
sample count in a separate process, without HDF5 file locking, so it never blocks a
write; a read that fails for any reason only costs that probe: it answers -1 and the
wait polls again.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

PROBE = """
import sys, h5py
with h5py.File(sys.argv[1], "r", locking=False) as f:
    print(f["time"].shape[0])
"""

WAIT_LIMIT = 300.0  # s: generous, for a loaded two-core machine and a cold numba cache


def samples_in(path: Path) -> int:
    """Samples in the run's file now, or -1 if it cannot be read at this moment."""
    done = subprocess.run([sys.executable, "-c", PROBE, str(path)], capture_output=True,
                          text=True, timeout=120, check=False)
    try:
        return int(done.stdout.strip()) if done.returncode == 0 else -1
    except ValueError:
        return -1


def _ended_early(proc: subprocess.Popen, what: str) -> str:
    _, err = proc.communicate()
    return f"drillsim ended ({proc.returncode}) before {what}: {err}"


def wait_for_file(path: Path, proc: subprocess.Popen, timeout: float = WAIT_LIMIT) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        if proc.poll() is not None:
            raise AssertionError(_ended_early(proc, f"writing {path}"))
        if time.monotonic() > deadline:
            proc.kill()
            proc.communicate()
            raise AssertionError(f"drillsim did not create {path} within {timeout:.0f} s")
        time.sleep(0.01)


def wait_for_samples(path: Path, proc: subprocess.Popen, at_least: int,
                     timeout: float = WAIT_LIMIT) -> int:
    """Wait until the file holds at least `at_least` samples; returns the count seen."""
    wait_for_file(path, proc, timeout)
    deadline = time.monotonic() + timeout
    while True:
        seen = samples_in(path)
        if seen >= at_least:
            return seen
        if proc.poll() is not None:
            raise AssertionError(_ended_early(proc, f"{path} held {at_least} samples"))
        if time.monotonic() > deadline:
            proc.kill()
            proc.communicate()
            raise AssertionError(f"{path} held {seen} samples after {timeout:.0f} s, "
                                 f"expected at least {at_least}")
        time.sleep(0.05)
