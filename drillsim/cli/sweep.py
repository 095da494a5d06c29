"""`drillsim sweep`: run a batch study from the command line (drillsim.api.sweep).

Exit codes as for `drillsim run`: 0 every case ok, 2 invalid input (nothing ran), 3 one
or more cases failed (the others ran; see summary.csv), 130 interrupted (finished cases
are kept).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

from drillsim.cli._app import (
    add_command,
    err,
    exit_codes,
    print_json,
    sigterm_as_interrupt,
    stderr_console,
)
from drillsim.errors import EXIT_INTERRUPTED, EXIT_SIMULATION_FAILED

COMMAND_NAME = "sweep"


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
    with sigterm_as_interrupt(), exit_codes():
        from drillsim import api
        from drillsim.sweep import STATUS_OK, format_duration

        if not quiet and not as_json and sys.stderr.isatty():
            bar = _CaseBar()
            try:
                outcome = api.sweep(study, workers=workers, scheduler=scheduler,
                                    output=output, progress=bar.update)
            finally:
                bar.close()
        else:
            def line(done, total, row):
                if quiet or row is None:
                    return
                what = "reused" if row.reused else row.status
                tail = f": {row.error}" if row.status != STATUS_OK else ""
                err(f"[{done}/{total}] {row.case.name} {what}{tail}")

            outcome = api.sweep(study, workers=workers, scheduler=scheduler, output=output,
                                progress=line)
    rows = outcome.rows
    failed = outcome.failed
    report = outcome.report
    if as_json:
        print_json(outcome.as_dict())
    if not quiet:
        err(f"{len(rows)} case(s): {len(report.ran)} ran, {len(report.reused)} reused, "
            f"{len(failed)} failed in {format_duration(outcome.wall_time)}; "
            f"summary {report.summary}")
        for r in failed[:10]:
            err(f"  failed: {r.case.name}: {r.error}")
        if len(failed) > 10:
            err(f"  ... and {len(failed) - 10} more (see {report.summary})")
    if outcome.interrupted:
        err("drillsim: interrupted; finished cases are kept, rerun the same command to "
            "resume")
        raise typer.Exit(EXIT_INTERRUPTED)
    if failed:
        raise typer.Exit(EXIT_SIMULATION_FAILED)


class _CaseBar:
    """The progress bar of a sweep on a terminal, shown once the study is read.

    No refresh thread (auto_refresh=False): the local pool forks its workers while the
    bar is up, and a fork must not copy a thread that may hold the console's locks.
    """

    def __init__(self):
        self.bar = None
        self.task = None

    def update(self, done: int, total: int, row) -> None:
        from drillsim.sweep import STATUS_OK

        if self.bar is None:
            self._start(total)
        if row is None:
            return
        mark = "" if row.status == STATUS_OK else f" {row.status.upper()}"
        self.bar.update(self.task, completed=done, total=total,
                        description=f"{row.case.name}{mark}")
        self.bar.refresh()

    def _start(self, total: int) -> None:
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.bar = Progress(TextColumn("cases"), BarColumn(), MofNCompleteColumn(),
                            TimeElapsedColumn(), TimeRemainingColumn(),
                            TextColumn("{task.description}"), transient=True,
                            auto_refresh=False, console=stderr_console())
        self.bar.start()
        self.task = self.bar.add_task("", total=total)
        self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def register(app: typer.Typer) -> None:
    """Add `sweep` to `app` (once: a second call does nothing)."""
    add_command(app, COMMAND_NAME, sweep)
