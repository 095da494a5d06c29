"""Where the cases run: a local process pool (fork on Linux, so the workers inherit the
compiled kernels) or a Dask distributed cluster. Both record each result in its summary
row and call `done(row)`; both return True when interrupted."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import signal
import sys
import time
import uuid
from collections.abc import Callable
from typing import TYPE_CHECKING

from drillsim.errors import EXIT_INVALID_INPUT, DrillsimError
from drillsim.sweep.case import WorkerState, warm_up, worker_init
from drillsim.sweep.table import STATUS_FAILED, CaseRow

if TYPE_CHECKING:
    from drillsim.sweep.runner import Job

CONNECT_TIMEOUT = 5.0  # s to reach a Dask scheduler


class SchedulerError(DrillsimError):
    """The Dask scheduler cannot be used (not installed, unreachable, bad address)."""

    exit_code = EXIT_INVALID_INPUT


def _case_runner() -> Callable[[dict], dict]:
    """`drillsim.sweep.case.run_case`, looked up when the cases are handed out, so that it
    can be replaced there (a test makes one case kill its worker this way)."""
    from drillsim.sweep import case

    return case.run_case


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


def run_local(jobs: list[Job], rows: dict[int, CaseRow], workers: int,
              done: Callable[[CaseRow], None]) -> bool:
    """Run the jobs in a process pool. Returns True when interrupted.

    A worker that dies (a crash, out of memory) breaks the pool; the cases left are then
    run one at a time in fresh pools until the one that kills its worker is identified
    and recorded as failed, and then in parallel again: the others still run."""
    # imported once here, inherited by forked workers
    import drillsim.simulation
    import drillsim.summary  # noqa: F401

    run_case = _case_runner()
    ctx = _pool_context()
    WorkerState.stop = False
    if ctx.get_start_method() == "fork":
        # compile once here: the forked workers inherit the compiled kernels
        warm_up(jobs[0].spec)
        if WorkerState.stop:
            raise KeyboardInterrupt
    queue = list(jobs)
    serial = False
    while queue:
        n = 1 if serial else max(1, min(workers, len(queue)))
        executor = cf.ProcessPoolExecutor(max_workers=n, mp_context=ctx,
                                          initializer=worker_init, initargs=(queue[0].spec,))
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


_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx", "inproc")


def check_address(address: str) -> None:
    """SchedulerError for a --scheduler address that cannot name a scheduler, before
    Dask tries it (a malformed one hangs for its timeout and ends in a traceback of
    Dask's threads): [SCHEME://]HOST:PORT with a port 1-65535."""
    import re

    if address.strip().lower().startswith("inproc://"):  # in-process: host/pid/count
        return
    match = re.fullmatch(r"(?:([A-Za-z][A-Za-z0-9+.-]*)://)?(\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+)"
                         r":([0-9]{1,5})/?", address.strip())
    scheme = match.group(1) if match else None
    if match is None or (scheme is not None and scheme.lower() not in _SCHEMES) \
            or not 0 < int(match.group(3)) < 65536:
        raise SchedulerError(
            f"--scheduler {address!r} is not a scheduler address; expected "
            "[SCHEME://]HOST:PORT with SCHEME one of " + ", ".join(_SCHEMES)
            + " and PORT 1-65535, e.g. tcp://10.0.0.5:8786")


def connect(address: str, timeout: float):
    check_address(address)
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


def run_dask(client, jobs: list[Job], rows: dict[int, CaseRow],
             done: Callable[[CaseRow], None]) -> bool:
    """Run the jobs as Dask tasks (one task per case). Returns True when interrupted."""
    from dask.distributed import as_completed

    run_case = _case_runner()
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
