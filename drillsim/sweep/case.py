"""One case, run in a worker process (a local pool worker or a Dask worker): its run,
the attributes that mark its HDF5 file finished, and the worker's set-up."""

from __future__ import annotations

import json
import math
import signal
import tempfile
from pathlib import Path

from drillsim.errors import DrillsimError, SimulationInterrupted
from drillsim.sweep.table import METRICS, STATUS_FAILED, STATUS_INTERRUPTED, STATUS_OK

HASH_ATTR = "study_case_hash"  # root attributes of a case's HDF5 file
NAME_ATTR = "study_case"
OVERRIDES_ATTR = "study_overrides"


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


class WorkerState:
    stop = False  # a signal arrived: start no more cases
    warm = False  # the kernels are compiled (loaded) in this process


def _idle_signal(signum, frame):
    """In a worker between cases: remember that the sweep is being stopped (a case that
    runs has simulation.run's own handler, which stops it between chunks)."""
    WorkerState.stop = True


def worker_init(warm: dict | None) -> None:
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

    if warm is not None and not WorkerState.warm:
        warm_up(warm)


def warm_up(spec: dict) -> None:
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
        WorkerState.warm = True
    except SimulationInterrupted:
        WorkerState.stop = True
    except Exception:  # noqa: BLE001 - the case itself will report any problem
        pass


def run_case(spec: dict) -> dict:
    """Run one case in this process (a pool worker or a Dask worker); never raises.

    Returns {"name", "status", "error", "metrics"}. The HDF5 file gets the case's name,
    overrides and configuration hash as root attributes once it is complete.
    """
    name = spec["name"]
    if WorkerState.stop:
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
        # A case reports no progress, so its output chunks may be long: one sample, then
        # 5000 at a time (an infinite wall-time target), the least Python work per
        # sample. Where the chunks end does not change the results (time comes from the
        # global step count), so a case gives the same numbers in any process.
        # a study's common initial state, when it names one (drillsim.continuation)
        simulation.run(loaded, out, overwrite=True, chunk_wall_target=math.inf,
                       initial_state=spec.get("initial_state"))
        with h5py.File(out, "r+") as f:
            f.attrs[NAME_ATTR] = name
            f.attrs[OVERRIDES_ATTR] = json.dumps(spec["override_map"], ensure_ascii=False)
            f.attrs[HASH_ATTR] = spec["hash"]
        return {"name": name, "status": STATUS_OK, "error": "",
                "metrics": _metrics(summarize(out))}
    except SimulationInterrupted as exc:
        WorkerState.stop = True
        return {"name": name, "status": STATUS_INTERRUPTED, "error": str(exc), "metrics": {}}
    except KeyboardInterrupt:
        WorkerState.stop = True
        return {"name": name, "status": STATUS_INTERRUPTED, "error": "interrupted",
                "metrics": {}}
    except DrillsimError as exc:
        return {"name": name, "status": STATUS_FAILED, "error": str(exc), "metrics": {}}
    except Exception as exc:  # noqa: BLE001 - recorded in the summary, the others go on
        return {"name": name, "status": STATUS_FAILED,
                "error": f"{type(exc).__name__}: {exc}", "metrics": {}}
