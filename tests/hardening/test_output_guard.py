"""Issue 18.2, 18.3, 18.4, 18.6: one writer per output file, readers welcome, a file
replaced under the run detected, --overwrite only of regular files, no write through a
planted symlink (drillsim/output_guard.py).

The concurrent cases are real `drillsim run` processes of the horizontal example asked
for far more simulated time than a test waits for; each waits on events of the file
(tests.run_probe), never on the clock, and ends the run with SIGINT.
"""

from __future__ import annotations

import hashlib
import os
import signal
import stat
import subprocess
import sys

import h5py
import numpy as np
import pytest

from tests.cli_runner import invoke_cli
from tests.hardening.conftest import HORIZONTAL
from tests.run_probe import WAIT_LIMIT, samples_in, wait_for_samples

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX locks and signals")

FOREVER = "36000"  # s simulated: never reached while a test waits


def _start(exe, out, *extra) -> subprocess.Popen:
    return subprocess.Popen([str(exe), "run", str(HORIZONTAL), "-o", str(out), "--duration",
                             FOREVER, "-q", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _interrupt(proc: subprocess.Popen) -> tuple[int, str]:
    try:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=WAIT_LIMIT)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc.returncode, err


def _short_run(exe, out, *extra) -> subprocess.CompletedProcess:
    return subprocess.run([str(exe), "run", str(HORIZONTAL), "-o", str(out), "--duration",
                           "0.05", "-q", *extra], capture_output=True, text=True,
                          timeout=WAIT_LIMIT, check=False)


# --------------------------------------------------------------------------- 18.2
@pytest.mark.parametrize("overwrite", [True, False])
def test_a_second_run_on_the_same_output_is_refused(tmp_path, drillsim_exe, overwrite):
    out = tmp_path / "shared.h5"
    first = _start(drillsim_exe, out, "--set", "operation.surface_rpm=60")
    try:
        wait_for_samples(out, first, at_least=2)
        second = _short_run(drillsim_exe, out, "--set", "operation.surface_rpm=120",
                            *(["--overwrite"] if overwrite else []))
    finally:
        code, err = _interrupt(first)
    assert second.returncode == 2, second.stderr
    assert "being written by another drillsim run" in second.stderr
    assert f"pid {first.pid}" in second.stderr
    assert "Traceback" not in second.stderr
    assert code == 130, err
    with h5py.File(out, "r") as f:  # the first run's file, whole and alone
        # 60 rpm = 6.28 rad/s at the quill: nothing of the refused 120 rpm run
        assert np.max(f["surface/top_drive_angular_velocity"][...]) < 7.0
        t = f["time"][...]
        assert np.all(np.diff(t) > 0)
        assert bool(f.attrs["complete"]) is False


def test_the_lock_of_a_killed_run_does_not_block_the_next(tmp_path, drillsim_exe):
    out = tmp_path / "killed.h5"
    first = _start(drillsim_exe, out)
    try:
        wait_for_samples(out, first, at_least=2)
        first.send_signal(signal.SIGKILL)
        first.communicate(timeout=WAIT_LIMIT)
    finally:
        if first.poll() is None:
            first.kill()
            first.communicate()
    again = _short_run(drillsim_exe, out, "--overwrite")
    assert again.returncode == 0, again.stderr
    assert not (tmp_path / ".killed.h5.lock").exists()  # removed by the run that ended


def test_a_file_replaced_under_the_run_ends_it_and_is_left_alone(tmp_path, drillsim_exe):
    out = tmp_path / "replaced.h5"
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["data"] = np.arange(10.0)
    digest = hashlib.sha256(foreign.read_bytes()).hexdigest()
    proc = _start(drillsim_exe, out)
    try:
        wait_for_samples(out, proc, at_least=2)
        os.replace(foreign, out)
        _, err = proc.communicate(timeout=WAIT_LIMIT)
        code = proc.returncode
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert code == 3, err
    assert "replaced during the run" in err and "Traceback" not in err
    assert hashlib.sha256(out.read_bytes()).hexdigest() == digest  # not one byte appended


# --------------------------------------------------------------------------- 18.3
def test_a_reader_holding_the_file_open_does_not_stop_the_run(tmp_path, drillsim_exe):
    """A second process opens the file with plain h5py.File(path) (HDF5 file locking on)
    and keeps it open for 3 s; the run goes on writing meanwhile and after."""
    out = tmp_path / "watched.h5"
    reader = ("import sys, time, h5py\n"
              "f = h5py.File(sys.argv[1])\n"
              "print(f['time'].shape[0], flush=True)\n"
              "time.sleep(3)\n"
              "f.close()\n")
    proc = _start(drillsim_exe, out)
    try:
        wait_for_samples(out, proc, at_least=2)
        done = subprocess.run([sys.executable, "-c", reader, str(out)], capture_output=True,
                              text=True, timeout=WAIT_LIMIT, check=False)
        assert done.returncode == 0, done.stderr
        seen = int(done.stdout.split()[0])
        assert proc.poll() is None, proc.communicate()[1]  # still running
        wait_for_samples(out, proc, at_least=seen + 100)  # and still writing
    finally:
        code, err = _interrupt(proc)
    assert code == 130, err  # interrupted by the test, not ended by the reader (3)
    with h5py.File(out, "r") as f:
        assert "interrupted" in str(f.attrs["error"])
    assert samples_in(out) > seen


# --------------------------------------------------------------------------- 18.4
def _special_files(tmp_path):
    fifo = tmp_path / "pipe.h5"
    os.mkfifo(fifo)
    folder = tmp_path / "folder.h5"
    folder.mkdir()
    found = [fifo, folder]
    device = tmp_path / "mynull.h5"
    try:
        os.mknod(device, stat.S_IFCHR | 0o666, os.makedev(1, 3))  # as /dev/null
        found.append(device)
    except (PermissionError, OSError):
        pass  # no CAP_MKNOD here: the FIFO and the folder stand in
    return found


def test_overwrite_replaces_only_regular_files(tmp_path):
    for target in _special_files(tmp_path):
        kind = stat.S_IFMT(os.lstat(target).st_mode)
        result = invoke_cli(["run", HORIZONTAL, "-o", target, "--overwrite", "--duration",
                             "0.05", "-q"], code=2)
        assert "not a regular file" in result.stderr, result.stderr
        assert stat.S_IFMT(os.lstat(target).st_mode) == kind  # untouched


def test_overwrite_refuses_a_symlink_output(tmp_path):
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    link = tmp_path / "link.h5"
    link.symlink_to(target)
    result = invoke_cli(["run", HORIZONTAL, "-o", link, "--overwrite", "--duration", "0.05",
                         "-q"], code=2)
    assert "symbolic link" in result.stderr
    assert link.is_symlink() and target.read_text() == "keep me"


# --------------------------------------------------------------------------- 18.6
def test_a_planted_probe_symlink_is_not_followed(tmp_path):
    target = tmp_path / "target.txt"
    target.write_text("precious")
    (tmp_path / ".victim.h5.probe").symlink_to(target)
    (tmp_path / f".victim.h5.{os.getpid()}.part").symlink_to(target)
    out = tmp_path / "victim.h5"
    invoke_cli(["run", HORIZONTAL, "-o", out, "--duration", "0.05", "-q"])
    assert target.read_text() == "precious"
    with h5py.File(out, "r") as f:
        assert bool(f.attrs["complete"]) is True
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == sorted([".victim.h5.probe", f".victim.h5.{os.getpid()}.part",
                           "target.txt", "victim.h5"]), left


def test_a_planted_lock_symlink_is_refused(tmp_path):
    target = tmp_path / "target.txt"
    target.write_text("precious")
    (tmp_path / ".victim.h5.lock").symlink_to(target)
    result = invoke_cli(["run", HORIZONTAL, "-o", tmp_path / "victim.h5", "--duration",
                         "0.05", "-q"], code=2)
    assert "symbolic link" in result.stderr
    assert target.read_text() == "precious"
