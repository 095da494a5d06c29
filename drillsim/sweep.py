"""Batch studies: many cases of one well plan, on local cores or a Dask cluster.

A study file (YAML) names a base well plan and the overrides of every case::

    description: agitator frequency x amplitude     # optional
    base: ../horizontal_well.yaml                   # relative to the study file, or absolute
    grid:                                           # the product of these value lists
      string.agitator.frequency: [8, 12, 16]
      string.agitator.force_amplitude: ["10 kN", "30 kN"]
    cases:                                          # and/or an explicit list of override maps
      - {operation.surface_rpm: 100, wellbore.1.friction.kinetic: 0.3}
    output: ../../runs/agitator_demo                # relative to the study file, or absolute

Keys are plan paths as for ``--set`` (list items by index, ``wellbore.0.friction.kinetic``,
or by component type, ``string.agitator.frequency``); values may carry units. The grid's
cases are every combination of its values (the last key varies fastest); with both
``grid:`` and ``cases:``, every case of ``cases:`` runs at every point of the grid (a
one-value grid list thus sets a value for all the cases).

`run_study` validates every case (its plan with its overrides) before anything runs,
reuses cases whose HDF5 file is complete and carries the case's configuration hash,
runs the rest in a process pool (each worker imports and compiles the kernels once) or
on a Dask distributed cluster, and writes one HDF5 file per case and ``summary.csv``
(and ``summary.parquet`` when pyarrow is installed), one row per case in case order.
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import difflib
import hashlib
import io
import itertools
import json
import math
import multiprocessing as mp
import os
import re
import signal
import sys
import tempfile
import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from drillsim.errors import (
    EXIT_INVALID_INPUT,
    ConfigError,
    DrillsimError,
    OutputError,
    Problem,
    SimulationInterrupted,
)

# PRODUCT.md "Summary metrics", in its order: the metric columns of summary.csv
METRICS = (
    "wob_mean", "wob_std", "tob_mean", "rop_mean", "hookload_mean", "surface_torque_mean",
    "bit_rpm_mean", "bit_rpm_min", "bit_rpm_max", "stick_slip_severity", "bit_stuck_fraction",
    "bounce_fraction", "surface_wob_mean", "weight_transfer_ratio", "wall_time_s",
    "realtime_factor",
)
TIMING_METRICS = ("wall_time_s", "realtime_factor")  # differ between runs of the same case
STUDY_KEYS = ("description", "base", "grid", "cases", "output")
SUMMARY_CSV = "summary.csv"
SUMMARY_PARQUET = "summary.parquet"
LOCK_NAME = ".drillsim-sweep.lock"
HASH_ATTR = "study_case_hash"  # root attributes of a case's HDF5 file
NAME_ATTR = "study_case"
OVERRIDES_ATTR = "study_overrides"
MAX_NAME = 120  # characters of a case name (the file name adds ".h5")
CONNECT_TIMEOUT = 5.0  # s to reach a Dask scheduler

STATUS_OK = "ok"
STATUS_FAILED = "failed"
STATUS_INTERRUPTED = "interrupted"


class SchedulerError(DrillsimError):
    """The Dask scheduler cannot be used (not installed, unreachable, bad address)."""

    exit_code = EXIT_INVALID_INPUT


@dataclass(frozen=True)
class Case:
    """One case of a study: its file-safe name and its overrides by plan path."""

    name: str
    overrides: dict[str, object]

    def override_strings(self) -> list[str]:
        """``PATH=VALUE`` strings for `load_plan` (values as JSON, which YAML reads back)."""
        return [f"{k}={_yaml_text(v)}" for k, v in self.overrides.items()]


@dataclass
class Study:
    path: Path  # the study file, absolute
    base: Path  # the base well plan, absolute
    cases: list[Case]
    output: Path  # the folder of the case files and the summary, absolute
    description: str = ""
    columns: list[str] = field(default_factory=list)  # override paths, in study order
    positions: object = field(default=None, repr=False)  # PositionMap of the study file
    grid_keys: list[str] = field(default_factory=list)
    source: str = ""  # the study file as named (error messages)
    case_origins: list = field(default_factory=list, repr=False)  # index in cases: or None


@dataclass
class CaseRow:
    """One row of the summary."""

    case: Case
    path: Path
    status: str = STATUS_INTERRUPTED
    error: str = "not run"
    metrics: dict = field(default_factory=dict)
    reused: bool = False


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


# =========================================================================== study file
_FLOAT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def _normalise(value: object) -> object:
    """PyYAML reads 1e-4 as text; a number is meant (as for --set)."""
    if isinstance(value, str) and _FLOAT.fullmatch(value.strip()):
        return float(value)
    if isinstance(value, list):
        return [_normalise(v) for v in value]
    if isinstance(value, dict):
        return {k: _normalise(v) for k, v in value.items()}
    return value


def _yaml_text(value: object) -> str:
    """A value as override text: JSON, which YAML reads back as the same value."""
    return json.dumps(value, ensure_ascii=False)


def _canonical(obj: object) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False,
                      default=str)


def _short_hash(obj: object, n: int = 8) -> str:
    return hashlib.sha256(_canonical(obj).encode()).hexdigest()[:n]


def _value_label(value: object) -> str:
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, float):
        text = repr(value)
    elif isinstance(value, str):
        text = value
    elif value is None:
        text = "null"
    elif isinstance(value, list):
        text = "-".join(_value_label(v) for v in value)
    else:
        text = json.dumps(value, separators=(",", ""), ensure_ascii=True)
    text = re.sub(r"\s+", "", text)
    text = re.sub(r"[^A-Za-z0-9._+-]+", "-", text)
    return re.sub(r"__+", "_", text) or "_"  # "__" separates the overrides


def _key_labels(keys: Sequence[str]) -> dict[str, str]:
    """The shortest dotted suffix of each key that no other key shares."""
    labels = {}
    for key in keys:
        parts = key.split(".")
        for n in range(1, len(parts) + 1):
            suffix = ".".join(parts[-n:])
            if not any(o != key and (o == suffix or o.endswith("." + suffix)) for o in keys):
                break
        labels[key] = re.sub(r"[^A-Za-z0-9._+-]+", "-", suffix)
    return labels


def case_names(override_maps: Sequence[dict], keys: Sequence[str]) -> list[str]:
    """File-safe, deterministic names: ``surface_rpm=40__wob_setpoint=40kN``.

    A name lists the overrides that differ between cases (all of them when none do;
    ``base`` for a case without overrides). A name longer than MAX_NAME is cut and gets
    a hash of its overrides; so do names that would otherwise collide.
    """
    varying = [k for k in keys
               if len({_canonical(m.get(k, "\0absent")) for m in override_maps}) > 1]
    labels = _key_labels(list(keys))
    names = []
    for m in override_maps:
        shown = [k for k in varying if k in m] or [k for k in keys if k in m]
        name = "__".join(f"{labels[k]}={_value_label(m[k])}" for k in shown) or "base"
        if len(name) > MAX_NAME:
            name = name[: MAX_NAME - 10].rstrip("_-.") + "_" + _short_hash(m)
        names.append(name)
    seen: dict[str, int] = {}
    for name in names:
        seen[name.lower()] = seen.get(name.lower(), 0) + 1
    return [f"{n}_{_short_hash(m)}" if seen[n.lower()] > 1 else n
            for n, m in zip(names, override_maps)]


def _study_problem(positions, where: tuple, message: str) -> Problem:
    found = positions.locate(where) if positions is not None else None
    return Problem(".".join(str(p) for p in where), message,
                   line=found[0] if found else None, column=found[1] if found else None)


def _resolve(value: str, folder: Path) -> Path:
    p = Path(value).expanduser()
    return (p if p.is_absolute() else folder / p).resolve()


def load_study(path: Path | str, output: Path | str | None = None) -> Study:
    """Read and check a study file; `output` (relative to the current folder) replaces
    the file's ``output:``. Raises ConfigError (exit code 2) listing every problem."""
    from drillsim.config.yamlpos import parse_yaml

    path = Path(path).expanduser()
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"study file not found: {path.resolve()}", source) from None
    except IsADirectoryError:
        raise ConfigError(f"{path.resolve()} is a folder, not a study file", source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read the study file: {exc}", source) from None
    data, positions, problems = parse_yaml(text, source)
    folder = path.resolve().parent
    if not isinstance(data, dict):
        raise ConfigError([Problem("", "a study file is a mapping with base:, grid: and/or "
                                   "cases:, and output:", line=1)], source)
    for key in data:
        if key not in STUDY_KEYS:
            guess = difflib.get_close_matches(str(key), STUDY_KEYS, n=1, cutoff=0.6)
            hint = f"did you mean '{guess[0]}'?" if guess else "allowed keys: " + ", ".join(
                STUDY_KEYS)
            problems.append(_study_problem(positions, (key,), f"unknown key '{key}'; {hint}"))

    base = data.get("base")
    base_path = None
    if base is None:
        problems.append(_study_problem(positions, (), "missing required key 'base' (the well "
                                       "plan the cases change, e.g. base: "
                                       "../horizontal_well.yaml)"))
    elif not isinstance(base, str) or not base.strip():
        problems.append(_study_problem(positions, ("base",),
                                       f"expected the path of a well plan, got {base!r}"))
    else:
        base_path = _resolve(base, folder)
        if not base_path.is_file():
            problems.append(_study_problem(positions, ("base",),
                                           f"well plan not found: {base_path}"))

    out = data.get("output")
    out_path = None
    if output is not None:
        out_path = Path(output).expanduser().resolve()
    elif out is None:
        problems.append(_study_problem(positions, (), "missing required key 'output' (the "
                                       "folder for the case files and summary.csv, e.g. "
                                       "output: ../../runs/my_study)"))
    elif not isinstance(out, str) or not out.strip():
        problems.append(_study_problem(positions, ("output",),
                                       f"expected a folder path, got {out!r}"))
    else:
        out_path = _resolve(out, folder)

    description = data.get("description") or ""
    if not isinstance(description, str):
        description = str(description)

    grid_keys: list[str] = []
    combos: list[dict] = []
    explicit: list[tuple[int, dict]] = []
    grid = data.get("grid")
    cases = data.get("cases")
    if grid is not None:
        if not isinstance(grid, dict):
            problems.append(_study_problem(positions, ("grid",), "expected a mapping of plan "
                                           "paths to lists of values, e.g. grid: "
                                           "{operation.surface_rpm: [40, 80]}"))
        elif not grid:
            problems.append(_study_problem(positions, ("grid",), "the grid is empty; give at "
                                           "least one plan path with a list of values"))
        else:
            lists = []
            for key, values in grid.items():
                key = str(key)
                if not isinstance(values, list):
                    problems.append(_study_problem(
                        positions, ("grid", key),
                        f"expected a list of values, e.g. {key}: [{_yaml_text(values)}]; "
                        f"got {values!r}"))
                    continue
                if not values:
                    problems.append(_study_problem(positions, ("grid", key),
                                                   "the list of values is empty"))
                    continue
                values = [_normalise(v) for v in values]
                texts = [_canonical(v) for v in values]
                for j, t in enumerate(texts):
                    if t in texts[:j]:
                        problems.append(_study_problem(
                            positions, ("grid", key, j),
                            f"value {values[j]!r} repeats value {texts.index(t) + 1} of the "
                            "list; the same case would run twice"))
                grid_keys.append(key)
                lists.append(values)
            if lists and len(lists) == len(grid):
                combos = [dict(zip(grid_keys, combo)) for combo in itertools.product(*lists)]
    if cases is not None:
        if not isinstance(cases, list):
            problems.append(_study_problem(positions, ("cases",), "expected a list of override "
                                           "maps, e.g. cases: [{operation.surface_rpm: 40}]"))
        elif not cases:
            problems.append(_study_problem(positions, ("cases",), "the list of cases is empty"))
        else:
            seen: dict[str, int] = {}
            for i, item in enumerate(cases):
                if not isinstance(item, dict) or not item:
                    problems.append(_study_problem(
                        positions, ("cases", i),
                        f"expected a mapping of plan paths to values, got {item!r}"))
                    continue
                m = {str(k): _normalise(v) for k, v in item.items()}
                for k in m:
                    if k in grid_keys:
                        problems.append(_study_problem(
                            positions, ("cases", i, k),
                            f"'{k}' is also a grid key; a case of cases: runs at every point "
                            "of the grid, so give each path in one of them"))
                text = _canonical(m)
                if text in seen:
                    problems.append(_study_problem(positions, ("cases", i),
                                                   f"case {i + 1} repeats case {seen[text] + 1}"))
                seen.setdefault(text, i)
                explicit.append((i, m))
    if grid is None and cases is None:
        problems.append(_study_problem(positions, (), "the study has no cases: give grid: "
                                       "(plan paths with lists of values) and/or cases: (a list "
                                       "of override maps)"))
    if problems:
        raise ConfigError(problems, source)
    keys = list(grid_keys)
    for _, m in explicit:
        keys += [k for k in m if k not in keys]
    # grid only, cases only, or every case of cases: at every point of the grid
    maps: list[dict] = []
    origins: list[int | None] = []
    for i, m in explicit or [(None, {})]:
        for combo in combos or [{}]:
            maps.append({**combo, **m})
            origins.append(i)
    names = case_names(maps, keys)
    return Study(
        path=path.resolve(), base=base_path, output=out_path, description=description,
        cases=[Case(name, m) for name, m in zip(names, maps)], columns=keys,
        positions=positions, case_origins=origins, grid_keys=grid_keys, source=source,
    )


# =========================================================================== validation
@dataclass
class _Job:
    index: int
    case: Case
    path: Path  # the case's HDF5 file
    digest: str  # configuration hash
    spec: dict  # what a worker needs (picklable, no open files)


def config_hash(loaded) -> str:
    """Hash of a case's configuration: the validated plan in SI (so '80 kN' and 80000
    agree, comments do not count) and the contents of the files it names."""
    from drillsim.config.checks import resolve_file

    h = hashlib.sha256()
    h.update(_canonical(loaded.plan.model_dump(mode="json")).encode())
    names = []
    if loaded.plan.trajectory.survey_file:
        names.append(loaded.plan.trajectory.survey_file)
    names += [c.force_table for c in loaded.plan.string if getattr(c, "force_table", None)]
    for name in names:
        h.update(b"\0" + str(name).encode() + b"\0")
        try:
            h.update(resolve_file(name, loaded.base_dir).read_bytes())
        except OSError:
            pass
    return h.hexdigest()[:16]


def _clean_override_message(message: str, text: str) -> str:
    message = message.replace(f"--set {text}: ", "").replace(f" (from --set {text})", "")
    return message.replace("--set ", "")


def _prepare_jobs(study: Study) -> list[_Job]:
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
                    text_ = f"{key}={_yaml_text(case.overrides[key])}"
                    msg = _clean_override_message(p.message, text_)
                    if p.path != key:
                        msg = f"{p.path}: {msg}"
                    if f"{case.overrides[key]!r}" not in msg and "unknown path" not in msg:
                        msg += f" (value {case.overrides[key]!r})"
                    prob = _study_problem(study.positions, where, msg)
                else:
                    at = f" (line {p.line})" if p.line is not None else ""
                    prob = Problem(f"base {p.path}" if p.path else "base",
                                   f"{p.message}{at} in {study.base.name}")
                entry = problems.setdefault((prob.path, prob.message), (prob, []))
                entry[1].append(case.name)
            continue
        loaded.path = study.base
        jobs.append(_Job(index, case, study.output / f"{case.name}.h5", config_hash(loaded), {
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


class _Lock:
    """One sweep at a time per output folder (a file holding the owner's pid)."""

    def __init__(self, folder: Path):
        self.path = folder / LOCK_NAME
        self.held = False

    def __enter__(self) -> _Lock:
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                try:
                    pid = int(self.path.read_text().strip() or "0")
                except (OSError, ValueError):
                    pid = 0
                if pid > 0 and pid != os.getpid() and _alive(pid):
                    raise OutputError(f"another drillsim sweep (pid {pid}) is writing to "
                                      f"{self.path.parent}; wait for it or remove "
                                      f"{self.path} if it is gone") from None
                self.path.unlink(missing_ok=True)  # stale: its owner is gone
                continue
            except OSError as exc:
                raise OutputError(f"cannot write the study output folder "
                                  f"{self.path.parent}: {exc.strerror or exc}") from None
            with os.fdopen(fd, "w") as fh:
                fh.write(str(os.getpid()))
            self.held = True
            return self
        raise OutputError(f"cannot take the lock {self.path}")

    def __exit__(self, *exc) -> None:
        if self.held:
            self.path.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)  # signal 0: a probe, nothing is sent
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


# =========================================================================== one case
def _metrics(summary: dict) -> dict:
    return {k: summary.get(k) for k in METRICS}


def finished_metrics(path: Path, digest: str) -> dict | None:
    """The metrics of a case file that is complete and was made from the configuration
    with hash `digest`; None when the case must be (re)computed."""
    import h5py

    from drillsim.summary import summarize

    try:
        if not path.is_file():
            return None
        with h5py.File(path, "r") as f:
            if not bool(f.attrs.get("complete", False)):
                return None
            stored = f.attrs.get(HASH_ATTR)
            if isinstance(stored, bytes):
                stored = stored.decode()
            if stored != digest:
                return None
        return _metrics(summarize(path))
    except Exception:  # noqa: BLE001 - unreadable or damaged: compute it again
        return None


class _WorkerState:
    stop = False  # a signal arrived: start no more cases
    warm = False  # the kernels are compiled (loaded) in this process


def _idle_signal(signum, frame):
    """In a worker between cases: remember that the sweep is being stopped (a case that
    runs has simulation.run's own handler, which stops it between chunks)."""
    _WorkerState.stop = True


def _worker_init(warm: dict | None) -> None:
    """Process-pool initializer: signals, imports, and one tiny run that compiles (or
    loads from the numba cache) the kernels, once per worker, not per case."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            if signal.getsignal(sig) is not signal.SIG_IGN:  # ignored in the parent: here too
                signal.signal(sig, _idle_signal)
        except ValueError:
            pass
    import drillsim.simulation
    import drillsim.summary  # noqa: F401

    if warm is not None and not _WorkerState.warm:
        _warm_up(warm)


def _warm_up(spec: dict) -> None:
    """Compile (or load from the numba cache) the kernels with a run of two samples of
    the case's plan. A plan that fails here fails in its case, with its message."""
    from drillsim import simulation
    from drillsim.config.loader import load_plan_text

    try:
        loaded = load_plan_text(spec["text"], spec["base_dir"], spec["source"],
                                spec["overrides"])
        short = loaded.plan.simulation.output.interval * 2
        loaded = load_plan_text(spec["text"], spec["base_dir"], spec["source"],
                                spec["overrides"] + [f"simulation.duration={short!r}"])
        with tempfile.TemporaryDirectory(prefix="drillsim-warm-") as tmp:
            simulation.run(loaded, Path(tmp) / "warm.h5", overwrite=True)
        _WorkerState.warm = True
    except SimulationInterrupted:
        _WorkerState.stop = True
    except Exception:  # noqa: BLE001 - the case itself will report any problem
        pass


def run_case(spec: dict) -> dict:
    """Run one case in this process (a pool worker or a Dask worker); never raises.

    Returns {"name", "status", "error", "metrics"}. The HDF5 file gets the case's name,
    overrides and configuration hash as root attributes once it is complete.
    """
    name = spec["name"]
    if _WorkerState.stop:
        return {"name": name, "status": STATUS_INTERRUPTED, "error": "interrupted before it "
                "started", "metrics": {}}
    out = Path(spec["output"])
    try:
        import h5py

        from drillsim import simulation
        from drillsim.config.loader import load_plan_text
        from drillsim.summary import summarize

        loaded = load_plan_text(spec["text"], spec["base_dir"], spec["source"],
                                spec["overrides"])
        loaded.path = Path(spec["source"])
        # The results of simulation.run depend (in the last digits, and chaotic cases far
        # more) on where its output chunks end, which it sizes from the measured wall
        # time. A fixed chunk schedule (200 samples, then 5000 at a time) makes a case
        # give the same numbers in every process: local pool, Dask worker, rerun.
        simulation.CHUNK_WALL_TARGET = math.inf
        simulation.run(loaded, out, overwrite=True)
        with h5py.File(out, "r+") as f:
            f.attrs[NAME_ATTR] = name
            f.attrs[OVERRIDES_ATTR] = json.dumps(spec["override_map"], ensure_ascii=False)
            f.attrs[HASH_ATTR] = spec["hash"]
        return {"name": name, "status": STATUS_OK, "error": "",
                "metrics": _metrics(summarize(out))}
    except SimulationInterrupted as exc:
        _WorkerState.stop = True
        return {"name": name, "status": STATUS_INTERRUPTED, "error": str(exc), "metrics": {}}
    except KeyboardInterrupt:
        _WorkerState.stop = True
        return {"name": name, "status": STATUS_INTERRUPTED, "error": "interrupted",
                "metrics": {}}
    except DrillsimError as exc:
        return {"name": name, "status": STATUS_FAILED, "error": str(exc), "metrics": {}}
    except Exception as exc:  # noqa: BLE001 - recorded in the summary, the others go on
        return {"name": name, "status": STATUS_FAILED,
                "error": f"{type(exc).__name__}: {exc}", "metrics": {}}


# =========================================================================== executors
Progress = Callable[[int, int, CaseRow], None]


def _apply(row: CaseRow, result: dict) -> None:
    row.status = result["status"]
    row.error = " ".join(str(result.get("error") or "").split())  # one line in the table
    row.metrics = result.get("metrics") or {}


def _pool_context():
    """fork on Linux (the workers inherit the imported modules and compiled kernels),
    spawn elsewhere; DRILLSIM_SWEEP_SPAWN=1 asks for spawn on Linux too (tests)."""
    if (sys.platform.startswith("linux") and "fork" in mp.get_all_start_methods()
            and not os.environ.get("DRILLSIM_SWEEP_SPAWN")):
        return mp.get_context("fork")
    return mp.get_context("spawn")


def _signal_workers(executor) -> None:
    for pid in list(getattr(executor, "_processes", {}) or {}):
        try:
            os.kill(pid, signal.SIGINT)
        except OSError:
            pass


def _terminate_workers(executor) -> None:
    for proc in list((getattr(executor, "_processes", {}) or {}).values()):
        try:
            proc.terminate()
        except Exception:  # noqa: BLE001
            pass


def usable_cores() -> int:
    """The cores this process may run on (a job scheduler's allocation, a container's
    CPU set), else the machine's core count."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _run_local(jobs: list[_Job], rows: dict[int, CaseRow], workers: int,
               done: Callable[[CaseRow], None]) -> bool:
    """Run the jobs in a process pool. Returns True when interrupted.

    A worker that dies (a crash, out of memory) breaks the pool; the cases left are then
    run one at a time in fresh pools until the one that kills its worker is identified
    and recorded as failed, and then in parallel again: the others still run."""
    # imported once here, inherited by forked workers
    import drillsim.simulation
    import drillsim.summary  # noqa: F401

    ctx = _pool_context()
    _WorkerState.stop = False
    if ctx.get_start_method() == "fork":
        # compile once here: the forked workers inherit the compiled kernels
        _warm_up(jobs[0].spec)
        if _WorkerState.stop:
            raise KeyboardInterrupt
    queue = list(jobs)
    serial = False
    while queue:
        n = 1 if serial else max(1, min(workers, len(queue)))
        executor = cf.ProcessPoolExecutor(max_workers=n, mp_context=ctx,
                                          initializer=_worker_init, initargs=(queue[0].spec,))
        batch = queue[:1] if serial else list(queue)
        futures = {executor.submit(run_case, job.spec): job for job in batch}
        broken = False
        try:
            for fut in cf.as_completed(futures):
                job = futures[fut]
                try:
                    result = fut.result()
                except cf.process.BrokenProcessPool:
                    broken = True
                    continue
                except Exception as exc:  # noqa: BLE001
                    result = {"status": STATUS_FAILED, "error": f"{type(exc).__name__}: {exc}"}
                _apply(rows[job.index], result)
                queue.remove(job)
                done(rows[job.index])
        except KeyboardInterrupt:
            _interrupt_pool(executor, futures, rows, done)
            return True
        executor.shutdown(wait=True)
        if broken:
            if serial:  # this one case killed its worker
                job = queue.pop(0)
                _apply(rows[job.index], {"status": STATUS_FAILED, "error": (
                    "the worker process running this case died (crash or out of memory)")})
                done(rows[job.index])
                serial = False
            else:
                serial = True
    return False


def _interrupt_pool(executor, futures, rows, done) -> None:
    """Stop a pool: running cases stop between chunks (their files are kept, marked
    incomplete), queued ones do not start; every finished case is kept."""
    for fut in futures:
        fut.cancel()  # those not yet handed to a worker
    _signal_workers(executor)
    executor.shutdown(wait=False, cancel_futures=True)
    # poll: as_completed is not told of a cancellation until the executor gets to it
    pending = [f for f in futures if not f.cancelled()]
    deadline = time.monotonic() + 60
    try:
        while pending and time.monotonic() < deadline:
            for fut in [f for f in pending if f.done()]:
                pending.remove(fut)
                if fut.cancelled():
                    continue
                try:
                    result = fut.result()
                except Exception:  # noqa: BLE001 - broken pool
                    continue
                job = futures[fut]
                _apply(rows[job.index], result)
                done(rows[job.index])
            time.sleep(0.02)
    except KeyboardInterrupt:
        pass
    if pending:
        _terminate_workers(executor)


def _connect(address: str, timeout: float):
    try:
        from dask.distributed import Client
    except ImportError:
        raise SchedulerError("--scheduler needs Dask distributed, which is not installed: "
                             "pip install 'drillsim[cluster]'") from None
    import logging

    quiet = [logging.getLogger(n) for n in ("distributed", "distributed.core",
                                            "distributed.client", "distributed.comm")]
    levels = [lg.level for lg in quiet]
    for lg in quiet:
        lg.setLevel(logging.CRITICAL)
    try:
        return Client(address, timeout=timeout, set_as_default=False)
    except Exception as exc:  # noqa: BLE001 - OSError/TimeoutError/ValueError from distributed
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise SchedulerError(f"cannot reach the Dask scheduler at {address} within "
                             f"{timeout:g} s: {detail}. Start one with `dask scheduler` and "
                             f"workers with `dask worker {address}`, or leave out "
                             "--scheduler to run on local cores") from None
    finally:
        for lg, level in zip(quiet, levels):
            lg.setLevel(level)


def _run_dask(client, jobs: list[_Job], rows: dict[int, CaseRow],
              done: Callable[[CaseRow], None]) -> bool:
    """Run the jobs as Dask tasks (one task per case). Returns True when interrupted."""
    from dask.distributed import as_completed

    tag = uuid.uuid4().hex[:8]
    futures = {client.submit(run_case, job.spec, key=f"drillsim-{job.case.name}-{tag}",
                             pure=False): job for job in jobs}
    try:
        for fut in as_completed(list(futures), loop=client.loop):
            job = futures[fut]
            try:
                result = fut.result()
            except Exception as exc:  # noqa: BLE001 - the task or its worker died
                result = {"status": STATUS_FAILED, "error": f"{type(exc).__name__}: {exc}"}
            _apply(rows[job.index], result)
            done(rows[job.index])
    except KeyboardInterrupt:
        try:
            client.cancel([f for f in futures if not f.done()])
        except Exception:  # noqa: BLE001
            pass
        return True
    return False


# =========================================================================== summary
def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (int, str)):
        return str(value)
    return json.dumps(value, ensure_ascii=False)


def summary_columns(study: Study) -> list[str]:
    return ["case", *study.columns, *METRICS, "status", "error"]


def _table(study: Study, rows: list[CaseRow]) -> list[list[object]]:
    table = []
    for row in rows:
        table.append([row.case.name, *(row.case.overrides.get(k) for k in study.columns),
                      *(row.metrics.get(k) for k in METRICS), row.status, row.error])
    return table


def _replace(path: Path, write: Callable[[Path], None]) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_summary(study: Study, rows: list[CaseRow]) -> tuple[Path, Path | None]:
    """summary.csv (and summary.parquet when pyarrow is installed), atomically."""
    columns = summary_columns(study)
    table = _table(study, rows)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for values in table:
        writer.writerow([_cell(v) for v in values])
    csv_path = study.output / SUMMARY_CSV
    _replace(csv_path, lambda p: p.write_text(buf.getvalue(), encoding="utf-8"))
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return csv_path, None
    arrays = {}
    for j, name in enumerate(columns):
        values = [r[j] for r in table]
        present = [v for v in values if v is not None]
        if name in METRICS:
            arrays[name] = pa.array([None if v is None else float(v) for v in values],
                                    pa.float64())
        elif present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
            arrays[name] = pa.array(values, pa.int64())
        elif present and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                             for v in present):
            arrays[name] = pa.array([None if v is None else float(v) for v in values],
                                    pa.float64())
        else:
            arrays[name] = pa.array([None if v is None else _cell(v) for v in values],
                                    pa.string())
    parquet_path = study.output / SUMMARY_PARQUET
    _replace(parquet_path, lambda p: pq.write_table(pa.table(arrays), p))
    return csv_path, parquet_path


def read_summary(path: Path | str) -> list[dict[str, str]]:
    """The rows of a summary.csv as dicts of text (tests, scripts)."""
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


# =========================================================================== the study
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
    count = 0

    def done(row: CaseRow) -> None:
        nonlocal count
        count += 1
        if progress is not None:
            progress(count, total, row)

    interrupted = False
    with _Lock(study.output):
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
                client = _connect(scheduler, connect_timeout)
                try:
                    interrupted = _run_dask(client, todo, rows, done)
                finally:
                    try:
                        client.close(timeout=5)
                    except Exception:  # noqa: BLE001
                        pass
            elif todo:
                n = workers if workers is not None else usable_cores()
                interrupted = _run_local(todo, rows, n, done)
        except KeyboardInterrupt:
            interrupted = True
        ordered = [rows[job.index] for job in jobs]
        # a case stopped by a signal that reached the workers only counts too
        interrupted = interrupted or any(r.status == STATUS_INTERRUPTED for r in ordered)
        if interrupted:
            for row in ordered:
                if row.status == STATUS_INTERRUPTED and row.error == "not run":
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


__all__ = [
    "Case", "Study", "CaseRow", "StudyReport", "SchedulerError", "METRICS", "TIMING_METRICS",
    "load_study", "run_study", "execute_study", "write_summary", "read_summary",
    "finished_metrics", "config_hash", "case_names", "run_case", "summary_columns",
    "format_duration",
]
