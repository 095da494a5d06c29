"""`drillsim fit-agitator`: the agitator flow laws from bench data (MODEL.md 7.2).

cli.py calls `register(app)`; registering twice is a no-op.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

COMMAND_NAME = "fit-agitator"


def fit_agitator_cmd(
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
    from drillsim.cli import _err, _fail, _print_json

    try:
        from drillsim.agitator_fit import NOISE_MODELS, fit_agitator, plot_fit, read_bench
        from drillsim.errors import FieldDataError, OutputError

        if noise not in NOISE_MODELS:
            raise FieldDataError(f"--noise {noise!r}: use one of {', '.join(NOISE_MODELS)}")
        if plot is not None:
            parent = plot.parent if str(plot.parent) else Path(".")
            if not parent.is_dir():
                raise OutputError(f"--plot {plot}: folder {parent} does not exist")
        fit = fit_agitator(read_bench(test_file), offset=offset, noise=noise)
        written = plot_fit(fit, plot) if plot is not None else None
    except BaseException as exc:  # noqa: BLE001 - mapped to exit codes
        if isinstance(exc, typer.Exit):
            raise
        _fail(exc)
    for warning in fit.warnings:
        _err(f"warning: {warning}")
    if as_json:
        data = fit.as_dict()
        data["plot"] = None if written is None else str(written)
        _print_json(data)
    else:
        from drillsim.agitator_fit import format_report

        typer.echo(format_report(fit))
    if written is not None:
        _err(f"wrote {written}")


def register(app: typer.Typer) -> None:
    """Add `fit-agitator` to `app` (once)."""
    if any(c.name == COMMAND_NAME for c in app.registered_commands):
        return
    app.command(COMMAND_NAME)(fit_agitator_cmd)
