"""The study: validate every case before anything runs, reuse finished case files, run
the rest on local cores or a Dask cluster, write the summary."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from drillsim.errors import ConfigError, OutputError, Problem, SimulationInterrupted
from drillsim.sweep.case import finished_metrics
from drillsim.sweep.executors import CONNECT_TIMEOUT, connect, run_dask, run_local, usable_cores
from drillsim.sweep.locking import Lock
from drillsim.sweep.naming import config_hash
from drillsim.sweep.study import Case, Study, override_text, study_problem
from drillsim.sweep.table import (
    STATUS_FAILED,
    STATUS_INTERRUPTED,
    STATUS_OK,
    CaseRow,
    write_summary,
)

Progress = Callable[[int, int, CaseRow], None]

SPIN_UP_FILE = "_base_spin_up.h5"  # in the output folder: the base run of base_spin_up


@dataclass
class Job:
    """One validated case, ready to run."""

    index: int
    case: Case
    path: Path  # the case's HDF5 file
    digest: str  # configuration hash
    spec: dict  # what a worker needs (picklable, no open files)


def _clean_override_message(message: str, text: str) -> str:
    message = message.replace(f"--set {text}: ", "").replace(f" (from --set {text})", "")
    return message.replace("--set ", "")


def _prepare_jobs(study: Study) -> list[Job]:
    """Load every case's plan with its overrides; ConfigError listing every problem (each
    once, at the study key that caused it, or in the base plan for the cases it hits)."""
    from drillsim.config.loader import load_plan_text

    source = study.source or str(study.path)
    try:
        text = study.base.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read the base plan {study.base}: {exc}", source) from None
    base_name = str(study.base)
    problems: dict[tuple, tuple[Problem, list[str]]] = {}
    jobs = []
    origins = study.case_origins or [None] * len(study.cases)
    for index, (case, origin) in enumerate(zip(study.cases, origins)):
        overrides = case.override_strings()
        try:
            loaded = load_plan_text(text, study.base.parent, base_name, overrides)
        except ConfigError as exc:
            for p in exc.problems:
                key = next((k for k in case.overrides
                            if p.path == k or p.path.startswith(k + ".")
                            or f"--set {k}=" in p.message), None)
                if key is not None:
                    where = (("grid", key) if key in study.grid_keys or origin is None
                             else ("cases", origin, key))
                    text_ = f"{key}={override_text(case.overrides[key])}"
                    msg = _clean_override_message(p.message, text_)
                    if p.path != key:
                        msg = f"{p.path}: {msg}"
                    if f"{case.overrides[key]!r}" not in msg and "unknown path" not in msg:
                        msg += f" (value {case.overrides[key]!r})"
                    prob = study_problem(study.positions, where, msg)
                else:
                    at = f" (line {p.line})" if p.line is not None else ""
                    prob = Problem(f"base {p.path}" if p.path else "base",
                                   f"{p.message}{at} in {study.base.name}")
                entry = problems.setdefault((prob.path, prob.message), (prob, []))
                entry[1].append(case.name)
            continue
        loaded.path = study.base
        jobs.append(Job(index, case, study.output / f"{case.name}.h5", config_hash(loaded), {
            "name": case.name,
            "text": text,
            "base_dir": str(study.base.parent),
            "source": base_name,
            "overrides": overrides,
            "override_map": case.overrides,
            "output": str(study.output / f"{case.name}.h5"),
        }))
        jobs[-1].spec["hash"] = jobs[-1].digest
    if problems:
        out = []
        for prob, names in problems.values():
            if prob.path.startswith("base"):
                more = f" and {len(names) - 1} more" if len(names) > 1 else ""
                prob.message += f" (case {names[0]}{more})"
            out.append(prob)
        out.sort(key=lambda p: (p.line is None, p.line or 0, p.path))
        raise ConfigError(out, source)
    return jobs


def _start_from_state(study: Study, jobs: list[Job]) -> None:
    """Point every case at the study's common initial state: `initial_state:`, or the
    base plan run for `base_spin_up:` seconds (once; its file is reused while it is
    complete and made from the same base). The state's hash joins each case's hash, so
    case files made from another state are run again. InitialStateError (exit 2) for a
    file without a usable state, before any case runs."""
    if study.initial_state is None and study.spin_up is None:
        return
    import hashlib

    from drillsim.continuation import read_state, state_digest

    path = study.initial_state if study.spin_up is None else _spin_up(study)
    _check_cases_match(study, jobs, read_state(path))
    digest = state_digest(path)
    for job in jobs:
        job.spec["initial_state"] = str(path)
        job.digest = hashlib.sha256(f"{job.digest}:{digest}".encode()).hexdigest()[:16]
        job.spec["hash"] = job.digest


def shared_overrides(study: Study) -> list[str]:
    """The overrides every case gives with the same value (a one-value grid list, say
    the output interval): part of the study's base, so of its spin-up too."""
    if not study.cases:
        return []
    first = study.cases[0].overrides
    keys = [k for k in first
            if all(k in c.overrides and override_text(c.overrides[k]) == override_text(first[k])
                   for c in study.cases)]
    return [f"{k}={override_text(first[k])}" for k in keys]


@dataclass
class _Discretisation:
    """What `continuation.identity` reads of a solver, without building one (LSODA's
    start-up probes the Jacobian pattern)."""

    name: str
    dt: float | None
    sample_interval: float


def _check_cases_match(study: Study, jobs: list[Job], saved) -> None:
    """ConfigError (exit 2) before any case runs when a case does not fit the common
    state (another string, segmentation, integrator or step, on/off bottom): each case
    with what differs, at the study's initial_state / base_spin_up key."""
    from drillsim import simulation
    from drillsim.config.loader import load_plan_text
    from drillsim.continuation import differences, identity

    key = ("initial_state",) if study.spin_up is None else ("base_spin_up",)
    problems = []
    for job in jobs:
        spec = job.spec
        loaded = load_plan_text(spec["text"], spec["base_dir"], spec["source"],
                                spec["overrides"])
        try:
            model = simulation.prepare(loaded)
            if loaded.plan.simulation.integrator.method == "lsoda":
                solver = _Discretisation("lsoda", None, loaded.plan.simulation.output.interval)
            else:
                solver, _ = simulation.make_solver(model)
        except (ConfigError, ValueError):
            continue  # the case fails in its row with the builders' message
        found = differences(saved.identity, identity(model, solver))
        if found:
            problems.append(study_problem(
                study.positions, key, f"case {job.case.name} does not fit the state of "
                f"{saved.path}: " + "; ".join(found)))
    if problems:
        raise ConfigError(problems, study.source or str(study.path))


def _spin_up(study: Study) -> Path:
    """Run the base plan, with the overrides every case shares, for study.spin_up seconds
    into the output folder, unless a complete run of the same is there already."""
    import h5py

    from drillsim import simulation
    from drillsim.config.loader import load_plan_text
    from drillsim.sweep.case import HASH_ATTR

    path = study.output / SPIN_UP_FILE
    text = study.base.read_text(encoding="utf-8")
    loaded = load_plan_text(text, study.base.parent, str(study.base),
                            shared_overrides(study) + [f"simulation.duration={study.spin_up!r}"])
    loaded.path = study.base
    digest = config_hash(loaded)
    try:
        with h5py.File(path, "r") as f:
            stored = f.attrs.get(HASH_ATTR)
            if bool(f.attrs.get("complete", False)) and (
                    stored.decode() if isinstance(stored, bytes) else stored) == digest:
                return path
    except OSError:  # none yet, or unreadable: run it
        pass
    simulation.run(loaded, path, overwrite=True, chunk_wall_target=math.inf)
    with h5py.File(path, "r+") as f:
        f.attrs[HASH_ATTR] = digest
    return path


def _check_output(folder: Path) -> None:
    """Create the output folder and prove that a file can be written there."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / f".drillsim-probe-{os.getpid()}"
        probe.write_bytes(b"x")
        probe.unlink()
    except OSError as exc:
        raise OutputError(f"cannot write the study output folder {folder}: "
                          f"{exc.strerror or exc}") from None


@dataclass
class StudyReport:
    summary: Path
    parquet: Path | None
    rows: list[CaseRow]
    interrupted: bool = False

    @property
    def failed(self) -> list[CaseRow]:
        return [r for r in self.rows if r.status == STATUS_FAILED]

    @property
    def reused(self) -> list[CaseRow]:
        return [r for r in self.rows if r.reused]

    @property
    def ran(self) -> list[CaseRow]:
        return [r for r in self.rows if not r.reused and r.status == STATUS_OK]


def execute_study(study: Study, workers: int | None = None, scheduler: str | None = None,
                  progress: Progress | None = None,
                  connect_timeout: float = CONNECT_TIMEOUT) -> StudyReport:
    """Validate, reuse what is finished, run the rest, write the summary.

    Raises ConfigError/OutputError/SchedulerError (exit code 2) before any case runs.
    A failed case is recorded in its row; an interrupted study still writes the summary
    of what finished (report.interrupted is then True).
    """
    if workers is not None and workers < 1:
        raise ConfigError([Problem("--workers", f"must be at least 1, got {workers}")])
    jobs = _prepare_jobs(study)
    _check_output(study.output)
    total = len(jobs)
    rows = {job.index: CaseRow(job.case, job.path) for job in jobs}
    reported: set[int] = set()  # rows already counted: an interrupted pool reports a
    # finished case again, which made the progress read "[10/6]"

    def done(row: CaseRow) -> None:
        reported.add(id(row))
        if progress is not None:
            progress(len(reported), total, row)

    interrupted = False
    with Lock(study.output):
        _start_from_state(study, jobs)
        todo = []
        for job in jobs:
            metrics = finished_metrics(job.path, job.digest)
            if metrics is None:
                todo.append(job)
                continue
            row = rows[job.index]
            row.status, row.error, row.metrics, row.reused = STATUS_OK, "", metrics, True
            done(row)
        try:
            if todo and scheduler:
                client = connect(scheduler, connect_timeout)
                try:
                    interrupted = run_dask(client, todo, rows, done)
                finally:
                    try:
                        client.close(timeout=5)
                    except Exception:  # noqa: BLE001
                        pass
            elif todo:
                n = workers if workers is not None else usable_cores()
                interrupted = run_local(todo, rows, n, done)
        except KeyboardInterrupt:
            interrupted = True
        ordered = [rows[job.index] for job in jobs]
        # a case stopped by a signal that reached the workers only counts too
        interrupted = interrupted or any(r.status == STATUS_INTERRUPTED for r in ordered)
        if interrupted:
            for job, row in zip(jobs, ordered):
                if row.status == STATUS_OK:
                    continue
                # a case that finished while the pool was stopped (its result lost with
                # the worker) is finished on disk: reported as such, not "not run"
                metrics = finished_metrics(job.path, job.digest)
                if metrics is not None:
                    row.status, row.error, row.metrics = STATUS_OK, "", metrics
                elif row.status == STATUS_INTERRUPTED and row.error == "not run":
                    row.error = "not run: the sweep was interrupted"
        csv_path, parquet_path = write_summary(study, ordered)
    return StudyReport(csv_path, parquet_path, ordered, interrupted)


def run_study(study: Study, workers: int | None = None, scheduler: str | None = None,
              progress: Progress | None = None) -> Path:
    """Run a study; returns the path of summary.csv.

    `workers`: local processes (default: the core count); `scheduler`: the address of a
    Dask distributed scheduler (``tcp://host:port``) to run the cases on instead;
    `progress(done, total, row)` is called as each case finishes (or is found finished).
    Raises SimulationInterrupted (exit code 130) after writing the summary when
    interrupted; failed cases are rows with status ``failed`` and their error.
    """
    report = execute_study(study, workers=workers, scheduler=scheduler, progress=progress)
    if report.interrupted:
        raise SimulationInterrupted(f"interrupted; finished cases kept, summary of what ran "
                                    f"in {report.summary}")
    return report.summary


def format_duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "n/a"
    return f"{seconds:.1f} s" if seconds < 120 else f"{seconds / 60:.1f} min"
