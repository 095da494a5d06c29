"""Faults (issue 7.2): a run killed at any moment leaves an HDF5 file that h5py opens,
with complete = false and every time history cut at the same sample; SIGINT ends it
with exit code 130 the same way; a full disk, a vanished output folder or a deleted
output file end it with exit code 3 and a clear message, never a traceback.

The runs are real `drillsim run` processes of the horizontal example. They ask for
3600 s, never reached while a test waits (the test checks that each kill met a running
process); each file is deleted once checked (they grow by tens of MB a second). The
numba cache is warmed first; two runs go at a time. Every kill is anchored on an event
(the file appeared, or it holds chunks of the run loop), then comes at a random moment
after it, so what the test asserts never depends on the machine's speed.
"""

from __future__ import annotations

import json
import random
import shutil
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import h5py
import numpy as np
import pytest

from tests.run_probe import WAIT_LIMIT, wait_for_file, wait_for_samples

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"

N_KILLS = 20
DURATION = "3600"  # s simulated: never reached while a test waits
N_INTERRUPTS = 3
PARALLEL = 2
SEED = 20240607  # the kill moments are random but the same on every CI run

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")


def _start(exe: Path, out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [str(exe), "run", str(HORIZONTAL), "-o", str(out), "--duration", DURATION, "-q",
         *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_file(path: Path, proc: subprocess.Popen) -> None:
    wait_for_file(path, proc)


def _stop(proc: subprocess.Popen) -> tuple[str, str]:
    try:
        return proc.communicate(timeout=WAIT_LIMIT)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


def check_readable(path: Path) -> int:
    """Open the file, read every dataset, check that every time history has the same
    number of samples, increasing times, and complete = false. Returns the samples."""
    with h5py.File(path, "r") as f:
        assert bool(f.attrs["complete"]) is False
        names: list[str] = []
        f.visititems(lambda name, obj: names.append(name)
                     if isinstance(obj, h5py.Dataset) else None)
        assert "time" in names and "string/md" in names and len(names) > 20, names
        nt = f["time"].shape[0]
        # the along-string histories have their own, coarser time (string/time)
        n_string = f["string/time"].shape[0]
        for name in names:
            data = f[name][...]  # every byte readable
            # /state holds the solver state of one sample (drillsim.continuation), not a
            # time history
            if name.startswith("state/"):
                continue
            if name.startswith("string/") and name != "string/md":
                assert data.shape[0] == n_string, (
                    f"{name}: {data.shape[0]} samples, string/time has {n_string}")
            elif name != "string/md":
                assert data.shape[0] == nt, f"{name}: {data.shape[0]} samples, time has {nt}"
        t = f["time"][...]
        assert np.all(np.diff(t) > 0), "time is not increasing"
        if "state" in f:  # the state of a sample the file holds
            assert float(f["state"].attrs["time"]) in t
        # cut at the same sample: every `every`-th sample has its along-string sample
        settings = json.loads(f.attrs["integrator"])
        every = round(settings["string_output_interval"] / settings["output_interval"])
        assert n_string == (nt - 1) // every + 1, (n_string, nt, every)
        np.testing.assert_array_equal(f["string/time"][...], t[::every])
        return nt


@pytest.fixture(scope="module")
def warm(drillsim_exe, tmp_path_factory) -> Path:
    """One short run, so that the kernels are compiled and cached before the kills."""
    out = tmp_path_factory.mktemp("warm") / "warm.h5"
    done = subprocess.run([str(drillsim_exe), "run", str(HORIZONTAL), "-o", str(out),
                           "--duration", "0.2", "-q"], capture_output=True, text=True,
                          timeout=600, check=False)
    assert done.returncode == 0, done.stderr
    return drillsim_exe


# --------------------------------------------------------------------------- SIGKILL
def _kill_at(exe: Path, out: Path, delay: float, in_loop: bool) -> dict:
    """Start a run, wait for its file (and, if `in_loop`, for a second sample: a chunk of
    the run loop is on disk), SIGKILL it `delay` s later, then check the file and delete
    it (they are large)."""
    proc = _start(exe, out)
    seen = 0
    try:
        if in_loop:
            seen = wait_for_samples(out, proc, at_least=2)
        else:
            _wait_for_file(out, proc)
        time.sleep(delay)  # a random moment after the event
        alive = proc.poll() is None
        proc.send_signal(signal.SIGKILL)
        _stop(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    run = {"file": out.name, "delay": round(delay, 3), "in_loop": in_loop, "seen": seen,
           "killed": alive and proc.returncode == -signal.SIGKILL}
    try:
        run["samples"] = check_readable(out)
    except Exception as exc:  # noqa: BLE001 - reported with the others below
        run["broken"] = f"{type(exc).__name__}: {exc}"
    out.unlink(missing_ok=True)
    return run


def test_sigkill_at_random_moments_leaves_readable_files(warm, tmp_path):
    rng = random.Random(SEED)
    # half the kills after the file appears, half after the run loop has written
    plans = [(rng.uniform(0.0, 2.0), k % 2 == 1) for k in range(N_KILLS)]
    with ThreadPoolExecutor(PARALLEL) as pool:
        runs = list(pool.map(
            lambda a: _kill_at(warm, tmp_path / f"kill{a[0]:02d}.h5", *a[1]),
            enumerate(plans)))
    assert all(r["killed"] for r in runs), [r for r in runs if not r["killed"]]
    broken = [r for r in runs if "broken" in r]
    assert not broken, f"{len(broken)} of {N_KILLS} files unreadable: {broken}"
    assert len([r for r in runs if "samples" in r]) == N_KILLS
    # every kill came after the file appeared, so after its layout was renamed into place
    assert not list(tmp_path.glob(".*.part"))
    # a kill loses nothing already written: each file holds at least what was seen in it
    assert all(r["samples"] >= r["seen"] for r in runs), runs
    in_loop = [r for r in runs if r["in_loop"]]
    assert len(in_loop) == N_KILLS // 2 and all(r["samples"] > 1 for r in in_loop), runs


# --------------------------------------------------------------------------- SIGINT
def _interrupt_at(exe: Path, out: Path, delay: float) -> tuple[Path, int, str, str]:
    proc = _start(exe, out)
    _wait_for_file(out, proc)
    time.sleep(delay)  # a random moment after the file appeared
    proc.send_signal(signal.SIGINT)
    stdout, stderr = _stop(proc)
    return out, proc.returncode, stdout, stderr


def test_sigint_at_random_moments_exits_130_and_keeps_the_file(warm, tmp_path):
    rng = random.Random(SEED + 1)
    delays = [rng.uniform(0.0, 2.0) for _ in range(N_INTERRUPTS)]
    with ThreadPoolExecutor(PARALLEL) as pool:
        runs = list(pool.map(lambda a: _interrupt_at(warm, tmp_path / f"int{a[0]}.h5", a[1]),
                             enumerate(delays)))
    for out, code, stdout, stderr in runs:
        assert code == 130, stderr
        assert "interrupted (SIGINT)" in stderr, stderr
        assert "Traceback" not in stderr and "Exception ignored" not in stderr, stderr
        assert stdout == ""
        check_readable(out)
        with h5py.File(out, "r") as f:
            assert "interrupted" in f.attrs["error"]
        out.unlink()


# --------------------------------------------------------------------------- I/O faults
@pytest.fixture
def tiny_disk(tmp_path):
    """A 2 MB tmpfs (needs root and mount); skipped where it cannot be mounted."""
    folder = tmp_path / "tiny"
    folder.mkdir()
    if shutil.which("mount") is None:
        pytest.skip("no mount command")
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(folder)],
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs to fill ({done.stderr.strip() or done.returncode})")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], capture_output=True, check=False)


def test_full_disk_exits_3_with_a_clear_message(warm, tiny_disk):
    out = tiny_disk / "run.h5"
    done = subprocess.run([str(warm), "run", str(HORIZONTAL), "-o", str(out), "--duration",
                           DURATION, "-q"], capture_output=True, text=True, timeout=120,
                          check=False)
    assert done.returncode == 3, done.stderr
    assert "No space left on device" in done.stderr and str(out) in done.stderr, done.stderr
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr
    assert done.stderr.count("\n") <= 2, done.stderr  # one message, not a cascade
    nt = check_readable(out)
    assert nt >= 1
    with h5py.File(out, "r") as f:
        assert "No space left on device" in f.attrs["error"]


def _run_and_then(exe: Path, out: Path, action) -> subprocess.CompletedProcess:
    proc = _start(exe, out)
    wait_for_samples(out, proc, at_least=10)  # into the run loop
    assert proc.poll() is None, "the run ended before the fault"
    action()
    stdout, stderr = _stop(proc)
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


def test_output_folder_vanishes_exits_3(warm, tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()

    def vanish():  # at once (a rename), then for good
        gone = tmp_path / "gone"
        folder.rename(gone)
        shutil.rmtree(gone)

    done = _run_and_then(warm, folder / "run.h5", vanish)
    assert done.returncode == 3, done.stderr
    assert done.stderr.startswith(f"drillsim: writing {folder / 'run.h5'} failed"), done.stderr
    # the writer's own check, or (should the folder go between that check and the open)
    # HDF5's message
    assert ("the output folder no longer exists" in done.stderr
            or "No such file or directory" in done.stderr), done.stderr
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr


def test_output_file_deleted_exits_3(warm, tmp_path):
    out = tmp_path / "run.h5"
    done = _run_and_then(warm, out, out.unlink)
    assert done.returncode == 3, done.stderr
    assert done.stderr.startswith(f"drillsim: writing {out} failed"), done.stderr
    assert ("deleted during the run" in done.stderr
            or "No such file or directory" in done.stderr), done.stderr
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr
    assert not out.exists()  # not silently created anew
