"""`drillsim sweep`: run a batch study (drillsim.sweep) from the command line.

`register(app)` adds the command to a typer app (drillsim.cli calls it). Exit codes as
for `drillsim run`: 0 every case ok, 2 invalid input (nothing ran), 3 one or more cases
failed (the others ran; see summary.csv), 130 interrupted (finished cases are kept).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Optional

import typer

from drillsim.errors import EXIT_INTERRUPTED, EXIT_SIMULATION_FAILED


def sweep(
    study: Path = typer.Argument(..., help="Study file (YAML): base plan, grid/cases, output."),
    workers: Optional[int] = typer.Option(
        None, "--workers", "-j",
        help="Local worker processes (default: the number of cores this process may use)."),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler",
        help="Run the cases on a Dask distributed cluster, e.g. tcp://host:8786 "
             "(needs Dask: the 'cluster' extra of drillsim)."),
    output: Optional[Path] = typer.Option(
        None, "-o", "--output", help="Output folder (default: the study's output:)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress, no closing line."),
    as_json: bool = typer.Option(False, "--json", help="Print the outcome as JSON on stdout."),
):
    """Run every case of a study, on local cores or a Dask cluster: one HDF5 file per
    case and summary.csv (one row per case). Rerunning skips the cases already done.

    Example: drillsim sweep configs/studies/agitator_sweep_demo.yaml --workers 2
    """
    from drillsim.cli import _err, _print_json, _restore_sigterm, _sigterm_as_interrupt, exit_codes

    previous = _sigterm_as_interrupt()
    t0 = time.perf_counter()
    try:
        with exit_codes():
            from drillsim import sweep as sw
            from drillsim.errors import ConfigError, Problem

            if workers is not None and scheduler:
                raise ConfigError([Problem("--workers", "--workers is for local runs; with "
                                           "--scheduler the cluster's workers run the cases")])
            loaded = sw.load_study(study, output=output)
            if not quiet and not as_json and sys.stderr.isatty():
                report = _with_bar(sw, loaded, workers, scheduler)
            else:
                def line(done, total, row):
                    if quiet:
                        return
                    what = "reused" if row.reused else row.status
                    tail = f": {row.error}" if row.status != sw.STATUS_OK else ""
                    _err(f"[{done}/{total}] {row.case.name} {what}{tail}")

                report = sw.execute_study(loaded, workers=workers, scheduler=scheduler,
                                          progress=line)
    finally:
        _restore_sigterm(previous)
    wall = time.perf_counter() - t0
    rows = report.rows
    failed = report.failed
    if as_json:
        _print_json({
            "study": str(loaded.path),
            "output": str(loaded.output),
            "summary": str(report.summary),
            "parquet": str(report.parquet) if report.parquet else None,
            "n_cases": len(rows),
            "ran": len(report.ran),
            "reused": len(report.reused),
            "failed": len(failed),
            "interrupted": report.interrupted,
            "wall_time_s": wall,
            "cases": [{"case": r.case.name, "status": r.status, "error": r.error,
                       "reused": r.reused, "output": str(r.path)} for r in rows],
        })
    if not quiet:
        _err(f"{len(rows)} case(s): {len(report.ran)} ran, {len(report.reused)} reused, "
             f"{len(failed)} failed in {sw.format_duration(wall)}; summary {report.summary}")
        for r in failed[:10]:
            _err(f"  failed: {r.case.name}: {r.error}")
        if len(failed) > 10:
            _err(f"  ... and {len(failed) - 10} more (see {report.summary})")
    if report.interrupted:
        _err("drillsim: interrupted; finished cases are kept, rerun the same command to "
             "resume")
        raise typer.Exit(EXIT_INTERRUPTED)
    if failed:
        raise typer.Exit(EXIT_SIMULATION_FAILED)


def _with_bar(sw, study, workers, scheduler):
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    # no refresh thread (auto_refresh=False): the local pool forks its workers while the
    # bar is up, and a fork must not copy a thread that may hold the console's locks
    with Progress(TextColumn("cases"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), TimeRemainingColumn(),
                  TextColumn("{task.description}"), transient=True, auto_refresh=False,
                  console=Console(stderr=True)) as bar:
        task = bar.add_task("", total=len(study.cases))
        bar.refresh()

        def update(done, total, row):
            mark = "" if row.status == sw.STATUS_OK else f" {row.status.upper()}"
            bar.update(task, completed=done, total=total, description=f"{row.case.name}{mark}")
            bar.refresh()

        return sw.execute_study(study, workers=workers, scheduler=scheduler, progress=update)


def register(app: typer.Typer) -> None:
    """Add `sweep` to `app` (once: a second call does nothing)."""
    for info in app.registered_commands:
        name = info.name or (info.callback.__name__.replace("_", "-") if info.callback else "")
        if name == "sweep":
            return
    app.command("sweep")(sweep)
