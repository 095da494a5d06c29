"""Bad input and faults (PRODUCT.md exit codes): 2 invalid input, 3 simulation failed,
130 interrupted. Every message names the problem; never a Python traceback on stderr.

Signals and terminal behaviour need a real process: those tests start the `drillsim`
console script with subprocess."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from drillsim.cli import app
from tests.run_probe import WAIT_LIMIT, wait_for_file, wait_for_samples

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"
HORIZONTAL = CONFIGS / "horizontal_well.yaml"
DRILLSIM = Path(sys.executable).with_name("drillsim")
if not DRILLSIM.exists():  # not run from the venv's python: the one on PATH
    DRILLSIM = Path(shutil.which("drillsim") or "drillsim")

# a dt far above the stable limit, forced: the state becomes non-finite within 3 s (at
# 2.02 s on the default mesh, short components lumped; within 2 s on the unlumped). With
# the helical contact force (the default since issue 15) the growing compression also
# raises the wall friction, which slows the divergence (non-finite at 3.3 s), so the
# fault runs keep the soft-string normal force of the time these tests were written.
UNSTABLE = ["--set", "simulation.integrator.dt=0.01", "--set", "simulation.integrator.force=true",
            "--set", "simulation.buckling=none"]


def invoke(*args, code: int):
    result = CliRunner().invoke(app, [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"{args}: {type(result.exception).__name__}: {result.exception}")
    assert result.exit_code == code, (
        f"{args}: exit {result.exit_code}, expected {code}\nstdout: {result.stdout}\n"
        f"stderr: {result.stderr}")
    assert "Traceback" not in result.stderr, result.stderr
    return result


def drillsim(*args, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([str(DRILLSIM), *map(str, args)], capture_output=True, text=True,
                          timeout=120, check=False, **kwargs)


def edited_plan(tmp_path: Path, *replacements: tuple[str, str]) -> tuple[Path, str]:
    text = HORIZONTAL.read_text()
    for old, new in replacements:
        assert old in text, f"test bug: {old!r} not in the plan"
        text = text.replace(old, new, 1)
    path = tmp_path / "plan.yaml"
    path.write_text(text)
    return path, text


def line_of(text: str, needle: str) -> int:
    return next(n for n, line in enumerate(text.splitlines(), 1) if needle in line)


def assert_incomplete_but_readable(path: Path, min_samples: int = 1) -> int:
    with h5py.File(path, "r") as f:
        assert bool(f.attrs["complete"]) is False
        nt = f["time"].shape[0]
        assert nt >= min_samples
        # every time history was cut at the same sample
        for name in ("bit/weight_on_bit", "surface/hookload", "bit/depth"):
            assert f[name].shape == (nt,), name
        # the along-string histories, every `every` samples, were cut with them
        every = round(json.loads(f.attrs["integrator"])["string_output_interval"]
                      / json.loads(f.attrs["integrator"])["output_interval"])
        n_string = f["string/time"].shape[0]
        assert n_string == (nt - 1) // every + 1
        for name in ("string/axial_force", "string/stuck"):
            assert f[name].shape[0] == n_string, name
        assert "error" in f.attrs
    return nt


# --------------------------------------------------------------------------- invalid plan
def test_a_safety_above_1_names_its_line_and_the_limit(tmp_path):
    plan, text = edited_plan(tmp_path, ("simulation:\n",
                                        "simulation:\n  integrator:\n    safety: 2\n"))
    result = invoke("validate", plan, code=2)
    line = line_of(text, "safety: 2")
    assert f"simulation.integrator.safety (line {line}): must be <= 1, got 2" in result.stderr


def test_unknown_key_names_path_and_line(tmp_path):
    plan, text = edited_plan(tmp_path, ("  surface_rpm: 60", "  surface_rpmm: 60"))
    for command in ("validate", "torque-drag", "run"):
        result = invoke(command, plan, code=2)
        line = line_of(text, "surface_rpmm")
        assert f"operation.surface_rpmm (line {line})" in result.stderr
        assert "did you mean 'surface_rpm'" in result.stderr
    assert not (tmp_path / "plan.h5").exists()


def test_bad_units_name_path_and_line(tmp_path):
    plan, text = edited_plan(tmp_path, ('density: "9.6 ppg"', 'density: "9.6 zorks"'),
                             ('{type: hwdp, length: 280, od: "4.5 in"',
                              '{type: hwdp, length: 280, od: "4.5 kg"'))
    result = invoke("validate", plan, "--json", code=2)
    assert result.stdout == ""
    err = result.stderr
    assert f"fluid.density (line {line_of(text, 'zorks')})" in err and "zorks" in err
    assert f"string.1.od (line {line_of(text, '4.5 kg')})" in err and "length" in err
    assert "2 problem(s)" in err  # every problem listed, not only the first


def test_bad_override_is_named():
    result = invoke("run", HORIZONTAL, "--set", "operation.surface_rpm=60 furlong", code=2)
    assert "operation.surface_rpm" in result.stderr
    assert "--set operation.surface_rpm=60 furlong" in result.stderr


def test_bad_duration():
    result = invoke("run", HORIZONTAL, "--duration", "abc", code=2)
    assert "simulation.duration" in result.stderr


def test_plan_not_found(tmp_path):
    result = invoke("run", tmp_path / "missing.yaml", code=2)
    assert "missing.yaml" in result.stderr and "not found" in result.stderr


def test_dt_above_stable_limit_is_refused_before_the_run(tmp_path):
    from drillsim import api
    from drillsim.config.loader import load_plan

    stable = api.validate(load_plan(HORIZONTAL))["stable_time_step"]
    out = tmp_path / "dt.h5"
    result = invoke("run", HORIZONTAL, "-o", out, "--duration", "1",
                    "--set", "simulation.integrator.dt=0.01", code=2)
    assert "simulation.integrator.dt" in result.stderr
    assert f"{stable:.3g}" in result.stderr  # the stable value, as a hint
    assert "force" in result.stderr
    assert not out.exists()


# --------------------------------------------------------------------------- output file
def test_output_folder_missing(tmp_path):
    out = tmp_path / "no" / "such" / "folder" / "r.h5"
    result = invoke("run", HORIZONTAL, "-o", out, "--duration", "0.5", code=2)
    assert "does not exist" in result.stderr and str(out.parent) in result.stderr
    assert not out.parent.exists()


def test_output_folder_is_a_file(tmp_path):
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    result = invoke("run", HORIZONTAL, "-o", blocker / "r.h5", "--duration", "0.5", code=2)
    assert "cannot write" in result.stderr and "afile" in result.stderr


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0,
                    reason="root writes into read-only folders")
def test_output_folder_not_writable(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        result = invoke("run", HORIZONTAL, "-o", folder / "r.h5", "--duration", "0.5", code=2)
        assert "cannot write" in result.stderr
        assert list(folder.iterdir()) == []
    finally:
        folder.chmod(0o755)


def test_existing_output_needs_overwrite(tmp_path):
    out = tmp_path / "r.h5"
    out.write_bytes(b"precious")
    stamp = out.stat().st_mtime_ns
    result = invoke("run", HORIZONTAL, "-o", out, "--duration", "0.5", code=2)
    assert "--overwrite" in result.stderr and str(out) in result.stderr
    assert out.read_bytes() == b"precious" and out.stat().st_mtime_ns == stamp

    invoke("run", HORIZONTAL, "-o", out, "--duration", "0.5", "--overwrite", "--quiet", code=0)
    with h5py.File(out, "r") as f:
        assert bool(f.attrs["complete"]) is True
        assert f["time"][-1] == pytest.approx(0.5)


# --------------------------------------------------------------------------- non-finite run
def test_non_finite_run_exits_3_and_keeps_the_file(tmp_path):
    out = tmp_path / "blowup.h5"
    result = invoke("run", HORIZONTAL, "-o", out, "--duration", "3", *UNSTABLE, code=3)
    err = result.stderr
    assert "non-finite" in err
    assert "t = " in err and " s" in err
    assert "node" in err and "MD" in err
    assert "Warning" not in err  # no numpy RuntimeWarning noise
    nt = assert_incomplete_but_readable(out)
    with h5py.File(out, "r") as f:
        assert "non-finite" in f.attrs["error"]
        t_end = float(f["time"][-1])
    assert nt < 301 and t_end < 3.0
    assert f"t = {t_end:.4f} s" in err


def test_non_finite_run_json_keeps_stdout_clean(tmp_path):
    out = tmp_path / "blowup.h5"
    result = invoke("run", HORIZONTAL, "-o", out, "--duration", "3", "--json", *UNSTABLE, code=3)
    assert result.stdout == ""


def test_incomplete_run_summary_and_plot(tmp_path):
    out = tmp_path / "blowup.h5"
    invoke("run", HORIZONTAL, "-o", out, "--duration", "3", "--quiet", *UNSTABLE, code=3)
    data = json.loads(invoke("summary", out, "--json", "--from", "0", code=0).stdout)
    assert data["complete"] is False
    invoke("plot", out, "-o", tmp_path / "blowup.png", code=0)
    assert (tmp_path / "blowup.png").stat().st_size > 0


# --------------------------------------------------------------------------- bad run files
def test_summary_missing_file(tmp_path):
    result = invoke("summary", tmp_path / "nothing.h5", "--json", code=2)
    assert result.stdout == ""
    assert "not found" in result.stderr and "nothing.h5" in result.stderr


def test_summary_not_hdf5(tmp_path):
    bogus = tmp_path / "bogus.h5"
    bogus.write_text("this is not HDF5\n")
    result = invoke("summary", bogus, code=2)
    assert "bogus.h5" in result.stderr and "not an HDF5 file" in result.stderr


def test_summary_hdf5_but_not_a_run(tmp_path):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = np.arange(3)
    result = invoke("summary", other, code=2)
    assert "not a drillsim run" in result.stderr


def test_summary_of_a_folder(tmp_path):
    result = invoke("summary", tmp_path, code=2)
    assert "folder" in result.stderr


def test_plot_missing_and_not_hdf5(tmp_path):
    result = invoke("plot", tmp_path / "nothing.h5", code=2)
    assert "not found" in result.stderr
    bogus = tmp_path / "bogus.h5"
    bogus.write_text("nope")
    result = invoke("plot", bogus, code=2)
    assert "not an HDF5 file" in result.stderr
    assert not (tmp_path / "bogus.png").exists()


# --------------------------------------------------------------------------- signals
def _start_long_run(out: Path) -> subprocess.Popen:
    # long enough never to finish by itself in these tests (at 100-200x real time); a
    # coarse output interval keeps the file small should the signal go unheeded
    return subprocess.Popen(
        [str(DRILLSIM), "run", str(HORIZONTAL), "-o", str(out), "--duration", "3600",
         "--set", "simulation.output.interval=0.05"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(path: Path, proc: subprocess.Popen) -> None:
    try:
        wait_for_file(path, proc)
    except AssertionError as exc:
        pytest.fail(str(exc))


def _communicate(proc: subprocess.Popen, what: str) -> tuple[str, str]:
    """Wait (generously) for the run to end after a signal; fail clearly if it does not.
    How fast it ends is a figure of scripts/bench.py, not a test."""
    try:
        return proc.communicate(timeout=WAIT_LIMIT)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        pytest.fail(f"drillsim did not end within {WAIT_LIMIT:.0f} s of {what}: {err}")


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_during_run_exits_130_and_keeps_the_file(tmp_path, signum):
    out = tmp_path / "long.h5"
    proc = _start_long_run(out)
    try:
        # well into the run loop: the initial sample and several chunks are on disk
        try:
            wait_for_samples(out, proc, at_least=10)
        except AssertionError as exc:
            pytest.fail(str(exc))
        assert proc.poll() is None, "the run ended before the signal"
        proc.send_signal(signum)
        stdout, stderr = _communicate(proc, f"{signal.Signals(signum).name}")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr and signal.Signals(signum).name in stderr
    assert "Traceback" not in stderr and "Exception ignored" not in stderr
    assert stdout == ""
    nt = assert_incomplete_but_readable(out, min_samples=2)
    with h5py.File(out, "r") as f:
        assert "interrupted" in f.attrs["error"]
        t = f["time"][:]
    assert np.all(np.diff(t) > 0) and t[-1] < 3600
    assert nt == len(t)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigterm_as_the_file_appears(tmp_path):
    """A signal between the creation of the file and the run loop: still 130, and the
    file (possibly with only the initial sample) is readable and incomplete."""
    out = tmp_path / "early.h5"
    proc = _start_long_run(out)
    try:
        _wait_for(out, proc)
        proc.send_signal(signal.SIGTERM)
        _, stderr = _communicate(proc, "SIGTERM")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    assert_incomplete_but_readable(out, min_samples=0)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
@pytest.mark.parametrize("count", [1, 2], ids=["one signal", "two signals"])
def test_signal_during_the_set_up(tmp_path, monkeypatch, count):
    """A signal while the model is built (before the output file exists): exit 130, no
    file. One signal stops at the next set-up step, a second one at once."""
    from drillsim import simulation

    # what the run must restore: Python's default handler, or SIG_IGN where the tests
    # were started with SIGINT ignored (a background job of a non-interactive shell)
    before = signal.getsignal(signal.SIGINT)
    real_prepare = simulation.prepare

    def prepare_and_get_interrupted(loaded):
        for _ in range(count):
            os.kill(os.getpid(), signal.SIGINT)  # the run's handler is installed
            time.sleep(0.01)
        return real_prepare(loaded)

    monkeypatch.setattr(simulation, "prepare", prepare_and_get_interrupted)
    out = tmp_path / "never.h5"
    result = invoke("run", HORIZONTAL, "-o", out, "--duration", "0.5", code=130)
    assert "interrupted (SIGINT) before the simulation started" in result.stderr
    assert not out.exists()
    assert signal.getsignal(signal.SIGINT) is before  # restored


# --------------------------------------------------------------------------- progress bar
def test_no_progress_bar_when_stderr_is_not_a_terminal(tmp_path):
    out = tmp_path / "r.h5"
    result = drillsim("run", HORIZONTAL, "-o", out, "--duration", "5")
    assert result.returncode == 0, result.stderr
    assert "simulating" not in result.stderr
    assert "\x1b[" not in result.stderr  # no terminal control codes
    assert "wrote" in result.stderr and "hookload mean" in result.stdout
    assert "Traceback" not in result.stderr


def test_quiet_subprocess_is_silent(tmp_path):
    result = drillsim("run", HORIZONTAL, "-o", tmp_path / "r.h5", "--duration", "0.5", "--quiet")
    assert result.returncode == 0, result.stderr
    assert result.stdout == "" and result.stderr == ""


def _run_on_a_terminal(args: list[str]) -> tuple[int, bytes]:
    """Run drillsim with stderr on a pseudo-terminal; return (exit code, what it wrote)."""
    import pty
    import select

    master, slave = pty.openpty()
    env = dict(os.environ, TERM="xterm-256color", COLUMNS="100")
    env.pop("NO_COLOR", None)
    proc = subprocess.Popen([str(DRILLSIM), *args], stdout=subprocess.DEVNULL, stderr=slave,
                            env=env)
    os.close(slave)
    data = b""
    try:
        while True:
            ready, _, _ = select.select([master], [], [], 0.2)
            if ready:
                try:
                    chunk = os.read(master, 65536)
                except OSError:  # EIO: the other side is closed
                    break
                if not chunk:
                    break
                data += chunk
            elif proc.poll() is not None:
                break
        proc.wait(timeout=60)
    finally:
        os.close(master)
        if proc.poll() is None:
            proc.kill()
    return proc.returncode, data


@pytest.mark.skipif(sys.platform == "win32", reason="needs a POSIX pseudo-terminal")
def test_progress_bar_on_a_terminal_unless_quiet(tmp_path):
    args = ["run", str(HORIZONTAL), "-o", str(tmp_path / "r.h5"), "--duration", "20"]
    code, data = _run_on_a_terminal(args)
    assert code == 0, data
    assert b"simulating" in data and b"/20.0 s" in data

    code, data = _run_on_a_terminal(args + ["--overwrite", "--quiet"])
    assert code == 0, data
    assert data == b""
