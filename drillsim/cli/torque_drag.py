"""`drillsim torque-drag`: static soft-string torque and drag (drillsim.api.torque_drag)."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from drillsim.cli._app import SET_HELP, add_command, buckling_text, exit_codes, print_json

COMMAND_NAME = "torque-drag"


def torque_drag(
    plan: Path = typer.Argument(..., help="Well plan YAML."),
    set_: Optional[List[str]] = typer.Option(None, "--set", help=SET_HELP),
    wob: str = typer.Option("0", help=(
        "Weight on bit for the on-bottom case, e.g. '150 kN': the slack-off becomes "
        "sliding on bottom, checked for buckling and against the lock-up WOB.")),
    tob: str = typer.Option("0", help="Torque on bit, e.g. '3 kN*m'."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object on stdout."),
):
    """Static soft-string torque and drag: pick-up, slack-off, rotating hookload, torque.

    Also the axial force and torque along the string (--json).

    Example: drillsim torque-drag configs/horizontal_well.yaml --set wellbore.1.friction.kinetic=0.3
    """
    with exit_codes():
        from drillsim import api

        # --wob/--tob are read before the plan, so a bad one is named first
        data = api.torque_drag(plan, set_ or [], wob=wob, tob=tob)
    if as_json:
        print_json(data)
        return
    typer.echo(
        f"pick-up hookload     {data['pick_up_hookload'] / 1e3:9.1f} kN\n"
        f"slack-off hookload   {data['slack_off_hookload'] / 1e3:9.1f} kN\n"
        f"rotating hookload    {data['rotating_hookload'] / 1e3:9.1f} kN\n"
        f"off-bottom torque    {data['off_bottom_torque'] / 1e3:9.2f} kN m\n"
        + buckling_text(data["buckling"], "slack-off" if data["wob"] == 0 else
                        f"sliding, WOB {data['wob'] / 1e3:.1f} kN")
    )


def register(app: typer.Typer) -> None:
    """Add `torque-drag` to `app` (once)."""
    add_command(app, COMMAND_NAME, torque_drag)
