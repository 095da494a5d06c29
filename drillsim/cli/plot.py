"""`drillsim plot`: the standard figure of a run (drillsim.api.plot)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from drillsim.cli._app import add_command, err, exit_codes

COMMAND_NAME = "plot"


def plot(
    run_file: Path = typer.Argument(..., help="HDF5 file written by drillsim run."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Figure file (default: RUN.png)."),
    start: Optional[str] = typer.Option(None, "--from", help="Start of the window, s or a "
                                        "time with units ('30 s', '0.5 min'; default 0)."),
    end: Optional[str] = typer.Option(None, "--to", help="End of the window (default: the "
                                      "end of the run)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing figure file."),
):
    """The standard figure of a run: bit and surface histories, along-string envelopes.

    Bit speed, WOB, TOB, hookload, surface torque and ROP against time, each with its
    running mean and set point; a channel that stays zero (WOB off bottom) is left out.
    Axial force and torque along the string: min-max over the window, mean, last sample.
    The title gives the well, the mode and the set points.

    Example: drillsim plot run.h5 -o run.png --from "10 s" --to 20
    """
    with exit_codes():
        from drillsim import api

        out = api.plot(run_file, output, start=start, end=end, overwrite=overwrite)
    err(f"wrote {out}")


def register(app: typer.Typer) -> None:
    """Add `plot` to `app` (once)."""
    add_command(app, COMMAND_NAME, plot)
