"""The `drillsim` command line (typer): one module per command, all of them thin calls
into drillsim.api; `_app` holds the app and what the commands share (messages, --json,
exit codes 0 ok / 2 invalid input / 3 simulation failed / 130 interrupted, SIGTERM).

Imports go one way: this package imports the command modules, each command module
imports `_app`, and nothing imports this package but the console script
(``drillsim = "drillsim.cli:app"``) and the tests.
"""

from __future__ import annotations

from drillsim.cli import (
    fit_agitator,
    init,
    plot,
    run,
    summary,
    sweep,
    torque_drag,
    tune_friction,
    validate,
)
from drillsim.cli._app import app

# the order of `drillsim --help`
COMMANDS = (init, validate, torque_drag, run, summary, plot, tune_friction, sweep, fit_agitator)

for _command in COMMANDS:
    _command.register(app)

__all__ = ["app", "COMMANDS"]
