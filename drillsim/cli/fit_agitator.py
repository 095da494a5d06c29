"""`drillsim fit-agitator`: the agitator flow laws from bench data (MODEL.md 7.2).

The work is drillsim.api.fit_agitator; the report text is drillsim.agitator_fit's.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from drillsim.cli._app import add_command, err, exit_codes, print_json

COMMAND_NAME = "fit-agitator"


def fit_agitator(
    test_file: Path = typer.Argument(..., metavar="TEST.csv",
                                     help="Bench data: flow_rate_gpm (or _L_per_min, _m3_per_s), "
                                          "frequency_Hz, force_amplitude_kN (or _N, _lbf), "
                                          "optional pressure_drop_kPa (or _psi)."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI) on stdout."),
    plot: Optional[Path] = typer.Option(None, "--plot", metavar="FIG.png",
                                        help="Write a figure of the data, the fitted laws "
                                             "and the residuals."),
    offset: bool = typer.Option(False, "--offset",
                                help="Also fit f = f_0 + c_f Q (a frequency offset)."),
    noise: str = typer.Option("relative", "--noise",
                              help="Error model: 'relative' (errors a fixed fraction of "
                                   "the value) or 'absolute' (equal errors)."),
):
    """Fit an agitator's flow laws f = c_f Q and F_a = c_F Q^2 to bench-test data.

    Also dp = c_p Q^2 when the file has a pressure drop. Prints the estimates with
    standard errors, the residuals and the YAML keys for the agitator component.

    Example: drillsim fit-agitator fielddata/agitator_bench_test.csv --plot fit.png
    """
    with exit_codes():
        from drillsim import api

        report = api.fit_agitator(test_file, offset=offset, noise=noise, plot=plot)
    for warning in report.fit.warnings:
        err(f"warning: {warning}")
    if as_json:
        print_json(report.as_dict())
    else:
        from drillsim.agitator_fit import format_report

        typer.echo(format_report(report.fit))
    if report.plot is not None:
        err(f"wrote {report.plot}")


def register(app: typer.Typer) -> None:
    """Add `fit-agitator` to `app` (once)."""
    add_command(app, COMMAND_NAME, fit_agitator)
