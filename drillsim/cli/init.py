"""`drillsim init`: write a commented starter plan with every field (drillsim.api.init)."""

from __future__ import annotations

from enum import Enum
from pathlib import Path

import typer

from drillsim.cli._app import add_command, err, exit_codes

COMMAND_NAME = "init"


class UnitSystem(str, Enum):
    si = "si"
    field = "field"


def init(
    path: Path = typer.Argument(..., help="Plan file to write, e.g. my_well.yaml."),
    units: UnitSystem = typer.Option(
        UnitSystem.si, "--units",
        help="si: plain numbers in SI (deg, rpm); field: ft, in, ppg, klbf, gpm, psi."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing file."),
):
    """Write a starter well plan: every field with its default, unit and source.

    The plan is generated from the schema, so it lists every field this version knows;
    it validates and runs as written (a horizontal well rotating off bottom). Edit the
    well, the string and the operation, then check it with drillsim validate.

    Example: drillsim init my_well.yaml --units field
    """
    with exit_codes():
        from drillsim import api

        out = api.init(path, units=units.value, overwrite=overwrite)
    err(f"wrote {out} (check it with: drillsim validate {out})")


def register(app: typer.Typer) -> None:
    """Add `init` to `app` (once)."""
    add_command(app, COMMAND_NAME, init)
