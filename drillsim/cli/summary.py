"""`drillsim summary`: key metrics of a run file (drillsim.api.summary)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from drillsim.cli._app import add_command, exit_codes, print_json, summary_text

COMMAND_NAME = "summary"


def summary(
    run_file: Path = typer.Argument(..., help="HDF5 file written by drillsim run."),
    start: Optional[str] = typer.Option(
        None, "--from", help="Start of the window: s, or a time with units ('30 s', "
        "'0.5 min'); default: half the run."),
    end: Optional[str] = typer.Option(
        None, "--to", help="End of the window, as --from; default: the end of the run."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object on stdout."),
    phase: Optional[str] = typer.Option(
        None, "--phase", help="Second half of this phase of a program: its number (from 1) "
        "or its name."),
):
    """Key metrics of a run over a time window, by its operating mode.

    Example: drillsim summary run.h5 --from "30 s" --to "1 min" --json;
    drillsim summary run.h5 --phase drill
    """
    with exit_codes():
        from drillsim import api

        data = api.summary(run_file, start, end, phase=phase)
    if as_json:
        print_json(data)
    else:
        typer.echo(summary_text(data))


def register(app: typer.Typer) -> None:
    """Add `summary` to `app` (once)."""
    add_command(app, COMMAND_NAME, summary)
