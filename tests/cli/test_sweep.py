"""`drillsim sweep` (issue 6): study files, case names, the local process pool, the summary
table, resuming, failed and interrupted cases, bad input (exit 2 before any case runs),
a Dask cluster on loopback, and the SLURM-style array job of docs/batch.md.

Cases are short (0.5-3 s simulated) so the file stays fast."""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import h5py
import pytest
import yaml

from drillsim import sweep as sw
from drillsim.cli import app
from drillsim.cli.sweep import register
from tests.cli_runner import invoke_cli

register(app)  # a no-op: drillsim.cli registers it itself

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"
DEMO = ROOT / "configs" / "studies" / "agitator_sweep_demo.yaml"
VENV_BIN = Path(sys.executable).parent
# the sweep command in a fresh process, whether or not drillsim.cli registers it already
CLI = ("from drillsim.cli import app; from drillsim.cli.sweep import register; "
       "register(app); app()")

GRID = {  # 3 s: more than one output chunk, still a few hundredths of a second of work
    "operation.mode": ["drilling"],
    "simulation.duration": [3.0],
    "string.agitator.frequency": ["8 Hz", "16 Hz"],
    "string.agitator.force_amplitude": ["10 kN", "30 kN"],
}
NAMES = [
    "frequency=8Hz__force_amplitude=10kN", "frequency=8Hz__force_amplitude=30kN",
    "frequency=16Hz__force_amplitude=10kN", "frequency=16Hz__force_amplitude=30kN",
]


def invoke(*args, code: int = 0):
    """Run `drillsim ARGS` in-process (tests/cli_runner.py)."""
    return invoke_cli(args, code)


def run_cli(*args, code: int = 0, env: dict | None = None, timeout: float = 180):
    """The sweep command in a fresh process (Dask's client threads stay out of this one,
    which forks local pools)."""
    try:
        proc = subprocess.run([sys.executable, "-c", CLI, *(str(a) for a in args)],
                              capture_output=True, text=True, env=env, timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        pytest.fail(f"drillsim {' '.join(map(str, args))} did not end within {timeout} s: "
                    f"{exc.stderr}")
    assert proc.returncode == code, (
        f"{args}: exit {proc.returncode}, expected {code}\nstdout: {proc.stdout}\n"
        f"stderr: {proc.stderr}")
    assert "Traceback" not in proc.stderr
    return proc


def write_study(folder: Path, name: str = "study.yaml", **content) -> Path:
    data = {"base": str(HORIZONTAL), "grid": GRID, "output": "out"}
    data.update(content)
    data = {k: v for k, v in data.items() if v is not None}
    path = folder / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def values(rows, skip=sw.TIMING_METRICS):
    return [{k: v for k, v in r.items() if k not in skip} for r in rows]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """One 4-case study run with two workers, shared by the output and resume tests."""
    folder = tmp_path_factory.mktemp("sweep")
    study = write_study(folder)
    result = invoke("sweep", study, "--workers", "2", "--json")
    return study, folder / "out", json.loads(result.stdout), None


# --------------------------------------------------------------------------- study file
def test_load_study_grid_cases_and_both(tmp_path):
    s = sw.load_study(write_study(tmp_path))
    assert s.base == HORIZONTAL.resolve()
    assert s.output == (tmp_path / "out").resolve()
    assert [c.name for c in s.cases] == NAMES  # the last grid key varies fastest
    assert s.cases[0].overrides == {"operation.mode": "drilling", "simulation.duration": 3.0,
                                    "string.agitator.frequency": "8 Hz",
                                    "string.agitator.force_amplitude": "10 kN"}
    # cases only: named by what differs, list items kept apart by their index
    s = sw.load_study(write_study(tmp_path, grid=None, cases=[
        {"operation.surface_rpm": 100},
        {"wellbore.0.friction.kinetic": 0.2, "wellbore.1.friction.kinetic": 0.3}]))
    assert [c.name for c in s.cases] == [
        "surface_rpm=100", "0.friction.kinetic=0.2__1.friction.kinetic=0.3"]
    assert s.columns == ["operation.surface_rpm", "wellbore.0.friction.kinetic",
                         "wellbore.1.friction.kinetic"]
    # both: every case at every point of the grid
    s = sw.load_study(write_study(tmp_path, grid={"simulation.duration": [0.5],
                                                  "operation.wob_setpoint": ["40 kN", "80 kN"]},
                                  cases=[{"operation.surface_rpm": 40},
                                         {"operation.surface_rpm": 80}]))
    assert [c.name for c in s.cases] == [
        "wob_setpoint=40kN__surface_rpm=40", "wob_setpoint=80kN__surface_rpm=40",
        "wob_setpoint=40kN__surface_rpm=80", "wob_setpoint=80kN__surface_rpm=80"]
    assert s.columns == ["simulation.duration", "operation.wob_setpoint",
                         "operation.surface_rpm"]
    assert all(c.overrides["simulation.duration"] == 0.5 for c in s.cases)


def test_case_names_safe_deterministic_and_unique():
    maps = [{"operation.surface_rpm": 40, "operation.wob_setpoint": "40 kN"},
            {"operation.surface_rpm": 40, "operation.wob_setpoint": "80 kN"}]
    keys = ["operation.surface_rpm", "operation.wob_setpoint"]
    assert sw.case_names(maps, keys) == ["wob_setpoint=40kN", "wob_setpoint=80kN"]
    maps[1]["operation.surface_rpm"] = 80
    assert sw.case_names(maps, keys) == ["surface_rpm=40__wob_setpoint=40kN",
                                         "surface_rpm=80__wob_setpoint=80kN"]
    # unsafe characters, long names, names that would collide
    odd = [{"a.x": "10 deg/30m", "a.y": "x" * 300}, {"a.x": "10deg/30m", "a.y": "x" * 300}]
    names = sw.case_names(odd, ["a.x", "a.y"])
    assert names == sw.case_names(odd, ["a.x", "a.y"])
    assert len(set(names)) == 2
    for name in names:
        assert re.fullmatch(r"[A-Za-z0-9._+=-]+", name), name
        assert len(name) <= sw.MAX_NAME + 9
    assert sw.case_names([{}], []) == ["base"]


def test_demo_study_has_six_agitator_cases():
    s = sw.load_study(DEMO)
    assert len(s.cases) == 6
    assert {c.overrides["string.agitator.frequency"] for c in s.cases} == {
        "8 Hz", "12 Hz", "16 Hz"}
    assert s.base == HORIZONTAL.resolve()


# --------------------------------------------------------------------------- a sweep
def test_sweep_writes_one_file_per_case_and_the_summary(finished):
    study, out, data, _ = finished
    assert data["n_cases"] == 4 and data["ran"] == 4 and data["failed"] == 0
    rows = sw.read_summary(out / "summary.csv")
    header = list(rows[0])
    assert header == ["case", *GRID, *sw.METRICS, "status", "error"]
    assert [r["case"] for r in rows] == NAMES  # case order, whatever the completion order
    assert [r["string.agitator.frequency"] for r in rows] == ["8 Hz", "8 Hz", "16 Hz", "16 Hz"]
    for r in rows:
        assert r["status"] == "ok" and r["error"] == ""
        assert float(r["hookload_mean"]) > 1e5
        path = out / f"{r['case']}.h5"
        with h5py.File(path, "r") as f:
            assert bool(f.attrs["complete"])
            assert f.attrs["study_case"] == r["case"]
            assert len(f.attrs["study_case_hash"]) == 16
            assert f["time"][-1] == pytest.approx(3.0)
        # the row is the file's summary, written with every digit
        from drillsim.summary import summarize

        metrics = summarize(path)
        assert r["wob_std"] == repr(metrics["wob_std"])
    # each case ran with its own agitator
    assert len({r["wob_std"] for r in rows}) == 4


def test_parquet_summary(finished):
    """summary.parquet (docs/batch.md): the same rows with typed columns; pyarrow is in
    the test extra, so this always runs."""
    import pyarrow.parquet as pq

    _, out, data, _ = finished
    assert Path(data["parquet"]).resolve() == (out / "summary.parquet").resolve()
    table = pq.read_table(out / "summary.parquet").to_pylist()
    rows = sw.read_summary(out / "summary.csv")
    assert [t["case"] for t in table] == [r["case"] for r in rows]
    assert [repr(t["wob_mean"]) for t in table] == [r["wob_mean"] for r in rows]


def _must_not_run(spec):
    raise AssertionError(f"case {spec['name']} was run again")


def test_rerun_recomputes_nothing(finished, monkeypatch):
    """Every case is reused: no case function is called, no file touched. (The wall
    time of this rerun is a figure of scripts/bench.py, not a test.)"""
    study, out, _, _ = finished
    monkeypatch.setattr(sw, "run_case", _must_not_run)  # forked workers would inherit it
    before = {p.name: p.stat().st_mtime_ns for p in out.glob("*.h5")}
    summary = (out / "summary.csv").read_text()
    data = json.loads(invoke("sweep", study, "--json").stdout)
    assert data["ran"] == 0 and data["reused"] == 4 and data["failed"] == 0
    assert all(c["reused"] for c in data["cases"])
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("*.h5")} == before
    assert (out / "summary.csv").read_text() == summary


def test_changed_or_incomplete_cases_run_again(finished, tmp_path):
    study, out, _, _ = finished
    work = tmp_path / "out"
    shutil.copytree(out, work)
    with h5py.File(work / f"{NAMES[0]}.h5", "r+") as f:  # as if cut short
        f.attrs["complete"] = False
    grid = dict(GRID, **{"string.agitator.force_amplitude": ["10 kN", "20 kN"]})
    changed = write_study(tmp_path, grid=grid)
    data = json.loads(invoke("sweep", changed, "--workers", "1", "--json").stdout)
    ran = {c["case"] for c in data["cases"] if not c["reused"]}
    assert ran == {NAMES[0], "frequency=8Hz__force_amplitude=20kN",
                   "frequency=16Hz__force_amplitude=20kN"}
    assert data["reused"] == 1


def test_failed_case_is_recorded_and_the_others_run(tmp_path):
    bad_table = tmp_path / "empty_table.csv"
    bad_table.write_text("time_s,force_kN\n")  # exists (valid plan), but has no rows
    study = write_study(tmp_path, grid={"simulation.duration": [0.5]},
                        cases=[{"operation.surface_rpm": 50},
                               {"string.agitator.force_table": str(bad_table)},
                               {"operation.surface_rpm": 70}])
    result = invoke("sweep", study, "--workers", "2", code=3)
    assert "failed: force_table=" in result.stderr
    rows = sw.read_summary(tmp_path / "out" / "summary.csv")
    assert [r["status"] for r in rows] == ["ok", "failed", "ok"]
    assert "has no rows" in rows[1]["error"]
    assert rows[1]["wob_mean"] == ""


def _crash_or_run(spec):
    """run_case, except that the case at 60 rpm kills its worker process."""
    if spec["name"] == "surface_rpm=60":
        os.kill(os.getpid(), signal.SIGKILL)
    return _RUN_CASE(spec)


_RUN_CASE = sw.run_case


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs fork (Linux)")
def test_a_case_that_kills_its_worker_fails_alone(tmp_path, monkeypatch):
    import drillsim.sweep.case

    # forked workers inherit it; the pool looks it up in drillsim.sweep.case per case
    monkeypatch.setattr(drillsim.sweep.case, "run_case", _crash_or_run)
    grid = {"simulation.duration": [0.5], "operation.surface_rpm": [50, 60, 70, 80]}
    result = invoke("sweep", write_study(tmp_path, grid=grid), "--workers", "2", code=3)
    assert "the worker process running this case died" in result.stderr
    rows = sw.read_summary(tmp_path / "out" / "summary.csv")
    assert [r["status"] for r in rows] == ["ok", "failed", "ok", "ok"]


def test_spawned_workers(tmp_path):
    """The start method off Linux: workers that import and compile for themselves."""
    grid = {"simulation.duration": [0.5], "operation.surface_rpm": [50, 70]}
    study = write_study(tmp_path, grid=grid)
    proc = subprocess.run([sys.executable, "-c", CLI, "sweep", str(study), "--workers", "2",
                           "--json"], env=dict(os.environ, DRILLSIM_SWEEP_SPAWN="1"),
                          capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["ran"] == 2
    assert [r["status"] for r in sw.read_summary(tmp_path / "out" / "summary.csv")] == [
        "ok", "ok"]


# --------------------------------------------------------------------------- bad input
def _no_case_ran(folder: Path) -> None:
    assert not list(folder.rglob("*.h5"))


def test_grid_key_not_a_plan_path(tmp_path):
    study = write_study(tmp_path, grid={"operation.surface_rmp": [40, 80]})
    result = invoke("sweep", study, code=2)
    assert "grid.operation.surface_rmp (line" in result.stderr
    assert "did you mean operation.surface_rpm" in result.stderr
    _no_case_ran(tmp_path)


def test_value_of_the_wrong_unit(tmp_path):
    study = write_study(tmp_path, grid={"simulation.duration": [0.5],
                                        "operation.wob_setpoint": ["40 kN", "40 kg"]})
    result = invoke("sweep", study, code=2)
    assert "grid.operation.wob_setpoint" in result.stderr
    assert "'40 kg' has the wrong dimension for a force" in result.stderr
    assert result.stderr.count("wrong dimension") == 1  # once, not once per case
    _no_case_ran(tmp_path)


@pytest.mark.parametrize("content, message", [
    ({"grid": {}}, "the grid is empty"),
    ({"grid": {"operation.surface_rpm": []}}, "the list of values is empty"),
    ({"grid": {"operation.surface_rpm": 40}}, "expected a list of values"),
    ({"grid": None}, "the study has no cases"),
    ({"grid": {"operation.surface_rpm": [40, 40]}}, "repeats value 1"),
    ({"grid": None, "cases": [{"operation.surface_rpm": 4}, {"operation.surface_rpm": 4}]},
     "case 2 repeats case 1"),
    ({"cases": [{"simulation.duration": 1}]}, "is also a grid key"),
    ({"bsae": "x"}, "did you mean 'base'"),
])
def test_bad_study_files(tmp_path, content, message):
    result = invoke("sweep", write_study(tmp_path, **content), code=2)
    assert message in result.stderr
    _no_case_ran(tmp_path)


def test_missing_study_and_base(tmp_path):
    assert "study file not found" in invoke("sweep", tmp_path / "none.yaml", code=2).stderr
    study = write_study(tmp_path, base="missing.yaml")
    assert "well plan not found" in invoke("sweep", study, code=2).stderr


def test_output_folder_that_cannot_be_written(tmp_path):
    (tmp_path / "a_file").write_text("not a folder")
    study = write_study(tmp_path, output="a_file/out")
    result = invoke("sweep", study, code=2)
    assert "cannot write the study output folder" in result.stderr
    _no_case_ran(tmp_path)


def test_bad_workers(tmp_path):
    result = invoke("sweep", write_study(tmp_path), "--workers", "0", code=2)
    assert "--workers" in result.stderr
    _no_case_ran(tmp_path)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler(tmp_path):
    """Exit 2 with the address named, before any case runs. (How long the connection
    attempt takes is a figure of scripts/bench.py; run_cli bounds it generously.)"""
    address = f"tcp://127.0.0.1:{_free_port()}"
    result = run_cli("sweep", write_study(tmp_path), "--scheduler", address, code=2)
    assert f"cannot reach the Dask scheduler at {address}" in result.stderr
    _no_case_ran(tmp_path)


def test_register_is_idempotent():
    import typer

    fresh = typer.Typer()
    register(fresh)
    register(fresh)
    register(app)
    assert sum(1 for c in fresh.registered_commands if c.name == "sweep") == 1
    assert sum(1 for c in app.registered_commands
               if (c.name or c.callback.__name__) == "sweep") == 1


# --------------------------------------------------------------------------- interruption
def _default_sigint():
    # a shell's background job (and so maybe this test run) ignores SIGINT; Ctrl-C does not
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_interrupt_keeps_finished_cases_and_rerun_resumes(tmp_path, signum):
    grid = {"simulation.duration": [60], "operation.surface_rpm": [50, 60, 70, 80]}
    study = write_study(tmp_path, grid=grid)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-c", CLI, "sweep", str(study), "--workers", "1"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)
    try:
        deadline = time.monotonic() + 300  # generous: a loaded machine, a cold cache
        while time.monotonic() < deadline and proc.poll() is None:
            if "[1/4]" in "".join(_read_available(proc)):
                break
            time.sleep(0.05)
        else:
            pytest.fail("the first case did not finish within 300 s (or the sweep ended): "
                        + "".join(_read_available(proc)))
        proc.send_signal(signum)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, stderr
    rows = sw.read_summary(out / "summary.csv")
    assert rows[0]["status"] == "ok"
    assert "interrupted" in [r["status"] for r in rows]
    for r in rows:  # every finished case is complete
        if r["status"] == "ok":
            with h5py.File(out / f"{r['case']}.h5", "r") as f:
                assert bool(f.attrs["complete"])
    done = sum(r["status"] == "ok" for r in rows)
    data = json.loads(invoke("sweep", study, "--json", "--workers", "2").stdout)
    assert data["reused"] == done and data["ran"] == 4 - done


_BUFFERS: dict[int, list[str]] = {}


def _read_available(proc) -> list[str]:
    """What the process has written to stderr so far (non-blocking)."""
    import selectors

    buf = _BUFFERS.setdefault(proc.pid, [])
    sel = selectors.DefaultSelector()
    sel.register(proc.stderr, selectors.EVENT_READ)
    while sel.select(timeout=0):
        line = proc.stderr.readline()
        if not line:
            break
        buf.append(line)
    sel.close()
    return buf


# --------------------------------------------------------------------------- Dask
def _stop(procs) -> None:
    for p in procs:
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def test_dask_cluster_gives_the_same_summary_as_local(finished, tmp_path):
    # the cluster extra is part of the test set-up (pip install -e ".[test,cluster]")
    dask = shutil.which("dask", path=str(VENV_BIN)) or shutil.which("dask")
    assert dask is not None, "the dask command of the cluster extra is not on the PATH"
    study, local_out, _, _ = finished
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp_path / "logs"
    logs.mkdir()
    scheduler = subprocess.Popen(
        [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
        stdout=subprocess.DEVNULL, stderr=open(logs / "scheduler.log", "w"))
    workers = []
    try:
        for i in range(2):
            workers.append(subprocess.Popen(
                [dask, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                 "--host", "127.0.0.1"],
                stdout=subprocess.DEVNULL, stderr=open(logs / f"worker{i}.log", "w")))
        subprocess.run([sys.executable, "-c",
                        "import sys; from distributed import Client; "
                        "c = Client(sys.argv[1], timeout=30); c.wait_for_workers(2, timeout=60); "
                        "c.close()", address], check=True, timeout=120, capture_output=True)
        out = tmp_path / "dask_out"
        data = json.loads(run_cli("sweep", study, "-o", out, "--scheduler", address,
                                  "--json").stdout)
        assert data["ran"] == 4
    finally:
        _stop(workers)
        _stop([scheduler])
    local = sw.read_summary(local_out / "summary.csv")
    remote = sw.read_summary(out / "summary.csv")
    assert list(remote[0]) == list(local[0])
    assert values(remote) == values(local)
    assert all(r["status"] == "ok" for r in remote)


# --------------------------------------------------------------------------- job arrays
def _array_script() -> str:
    text = (ROOT / "docs" / "batch.md").read_text()
    block = text.split("<!-- slurm-array-example:start -->")[1].split(
        "<!-- slurm-array-example:end -->")[0]
    return block.split("```bash\n", 1)[1].rsplit("```", 1)[0]


def test_documented_slurm_array_job_runs(tmp_path):
    script = tmp_path / "agitator_array.sh"
    script.write_text(_array_script())
    cases = tmp_path / "cases.tsv"
    cases.write_text("frequency_hz amplitude_kn\n8 10\n16 30\n")
    env = dict(os.environ, PLAN=str(HORIZONTAL), CASES=str(cases), OUT=str(tmp_path / "runs"),
               DURATION="0.5", PATH=f"{VENV_BIN}{os.pathsep}{os.environ.get('PATH', '')}")
    for task in (1, 2):
        proc = subprocess.run(["bash", str(script)], env=dict(env, SLURM_ARRAY_TASK_ID=str(task)),
                              capture_output=True, text=True, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
    first = tmp_path / "runs" / "frequency=8Hz__force_amplitude=10kN.json"
    second = tmp_path / "runs" / "frequency=16Hz__force_amplitude=30kN.json"
    a, b = json.loads(first.read_text()), json.loads(second.read_text())
    assert a["complete"] and b["complete"]
    assert b["wob_std"] != a["wob_std"]
    # the same task again: done already, nothing rerun
    mtime = first.stat().st_mtime_ns
    proc = subprocess.run(["bash", str(script)], env=dict(env, SLURM_ARRAY_TASK_ID="1"),
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0 and "done already" in proc.stderr
    assert first.stat().st_mtime_ns == mtime
    # a bad override: exit code 2 from drillsim run, no JSON left behind
    cases.write_text("frequency_hz amplitude_kn\n8 10\n8 x\n")
    proc = subprocess.run(["bash", str(script)], env=dict(env, SLURM_ARRAY_TASK_ID="2"),
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert not (tmp_path / "runs" / "frequency=8Hz__force_amplitude=xkN.json").exists()
