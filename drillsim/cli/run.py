"""`drillsim run`: simulate a plan, write HDF5, print a summary (drillsim.api.run)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

import typer

from drillsim.cli._app import (
    SET_HELP,
    add_command,
    err,
    exit_codes,
    load,
    print_json,
    sigterm_as_interrupt,
    stderr_console,
    summary_text,
)

COMMAND_NAME = "run"


def run(
    plan: Path = typer.Argument(..., help="Well plan YAML."),
    output: Optional[Path] = typer.Option(None, "-o", "--output",
                                          help="HDF5 file to write (default: PLAN-NAME.h5 here)."),
    set_: Optional[List[str]] = typer.Option(None, "--set", help=SET_HELP),
    duration: Optional[str] = typer.Option(None, help="Simulated time, overrides simulation.duration."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing output file."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar, no summary."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON on stdout."),
    initial_state: Optional[Path] = typer.Option(
        None, "--initial-state",
        help="Continue from the last sample of this run file (same string and "
             "discretisation); time goes on from there for the plan's duration."),
):
    """Simulate the well plan and write HDF5 time histories; print a short summary.

    Example: drillsim run configs/horizontal_well.yaml -o run.h5 --set operation.surface_rpm=80

    Continue a run: drillsim run configs/horizontal_well.yaml -o more.h5 --initial-state run.h5
    """
    with sigterm_as_interrupt(), exit_codes():
        from drillsim import api

        overrides = list(set_ or [])
        if duration is not None:
            overrides.append(f"simulation.duration={duration}")
        # loaded first: the bar needs the duration, and shows while the kernels compile
        loaded = load(plan, overrides)
        out = output if output is not None else Path(f"{plan.stem}.h5")
        if not quiet and not as_json and sys.stderr.isatty():
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            with Progress(TextColumn("simulating"), BarColumn(),
                          TextColumn("{task.completed:.1f}/{task.total:.1f} s"),
                          TimeRemainingColumn(), transient=True,
                          console=stderr_console()) as bar:
                task = bar.add_task("run", total=loaded.plan.simulation.duration)
                report = api.run(loaded, out, overwrite=overwrite,
                                 progress=lambda t, T: bar.update(task, completed=t),
                                 initial_state=initial_state)
        else:
            report = api.run(loaded, out, overwrite=overwrite, initial_state=initial_state)
    result = report.result
    if as_json:
        print_json(report.as_dict())
    elif not quiet:
        err(f"wrote {result.path} ({result.simulated_time:.2f} s simulated in "
            f"{result.wall_time:.2f} s wall, {_factor_text(result.realtime_factor)} real time, "
            f"{result.n_nodes} nodes, "
            + (f"dt {result.dt * 1e3:.3f} ms)" if result.dt else "LSODA)"))
        typer.echo(summary_text(report.as_dict()))


def _factor_text(factor: float) -> str:
    """'140x', '2.5x', '0.0031x': three digits where the factor is small, never '0x'."""
    if factor >= 100:
        return f"{factor:.0f}x"
    return f"{factor:.3g}x"


def register(app: typer.Typer) -> None:
    """Add `run` to `app` (once)."""
    add_command(app, COMMAND_NAME, run)
