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
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing figure file."),
):
    """The standard figure of a run: bit and surface histories, along-string profiles.

    Bit speed, WOB, TOB, hookload, surface torque and ROP against time; axial force and
    torque along the string at the end.

    Example: drillsim plot run.h5 -o run.png
    """
    with exit_codes():
        from drillsim import api

        out = api.plot(run_file, output, overwrite=overwrite)
    err(f"wrote {out}")


def register(app: typer.Typer) -> None:
    """Add `plot` to `app` (once)."""
    add_command(app, COMMAND_NAME, plot)
