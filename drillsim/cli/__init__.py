"""The `drillsim` command line (typer): one module per command, all of them thin calls
into drillsim.api; `_app` holds the app and what the commands share (messages, --json,
exit codes 0 ok / 2 invalid input / 3 simulation failed / 130 interrupted, SIGTERM).

Imports go one way: this package imports the command modules, each command module
imports `_app`, and nothing imports this package but the console script
(``drillsim = "drillsim.cli:app"``) and the tests.
"""

from __future__ import annotations

import os

# One BLAS thread, unless the user asks for more: drillsim's linear algebra is small (a
# tridiagonal eigenvalue problem at start-up, least squares on a few parameters), and
# OpenBLAS's thread pools (numpy's and scipy's, one thread per core each) cost a
# command 0.3-0.4 s of CPU at start-up, spinning beside the work (scripts/bench.py).
# Set before the commands import numpy; the environment a sweep's workers inherit.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from drillsim.cli import (  # noqa: E402  (after the BLAS setting)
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
