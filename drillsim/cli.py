"""The `drillsim` command line (typer). Parses arguments, calls drillsim.api, and turns
exceptions into exit codes: 0 ok, 2 invalid input, 3 simulation failed, 130 interrupted.
--json output goes to stdout alone; every message goes to stderr."""

from __future__ import annotations

import json
import math
import os
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import List, Optional

import typer

from drillsim import __version__
from drillsim.errors import EXIT_INTERRUPTED, DrillsimError

app = typer.Typer(
    name="drillsim",
    help=(
        "Coupled axial-torsional dynamics of horizontal drillstrings with wellbore "
        "stick-slip friction (after Sarker, Rideout & Butt 2017).\n\n"
        "Example:  drillsim run configs/horizontal_well.yaml -o run.h5"
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

SET_HELP = ("Override a plan field: PATH=VALUE, e.g. --set operation.surface_rpm=80 "
            "--set string.agitator.frequency='12 Hz' (repeatable).")


def _err(message: str) -> None:
    typer.echo(message, err=True)


def _fail(exc: BaseException) -> None:
    if isinstance(exc, DrillsimError):
        _err(f"drillsim: {exc}")
        raise typer.Exit(exc.exit_code)
    if isinstance(exc, KeyboardInterrupt):
        _err("drillsim: interrupted")
        raise typer.Exit(EXIT_INTERRUPTED)
    if os.environ.get("DRILLSIM_DEBUG"):
        raise exc
    _err(f"drillsim: internal error: {type(exc).__name__}: {exc}\n"
         "(set DRILLSIM_DEBUG=1 for the traceback, and please report it)")
    raise typer.Exit(1)


@contextmanager
def exit_codes():
    """Turn any exception of the body into a message on stderr and its exit code."""
    try:
        yield
    except typer.Exit:
        raise
    except BaseException as exc:  # noqa: BLE001 - every failure maps to an exit code
        _fail(exc)


def _json_default(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def _print_json(data: dict) -> None:
    def clean(v):
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, list):
            return [clean(x) for x in v]
        return v

    sys.stdout.write(json.dumps(clean(data), indent=2) + "\n")


def _load(plan: Path, overrides: list[str] | None):
    from drillsim.config.loader import load_plan

    return load_plan(plan, overrides or [])


def _version_callback(value: bool):
    if value:
        typer.echo(f"drillsim {__version__}")
        raise typer.Exit()


@app.callback()
def main(version: bool = typer.Option(False, "--version", callback=_version_callback,
                                      is_eager=True, help="Print the version and exit.")):
    """drillsim command line."""


@app.command()
def validate(
    plan: Path = typer.Argument(..., help="Well plan YAML."),
    set_: Optional[List[str]] = typer.Option(None, "--set", help=SET_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object on stdout."),
):
    """Check a well plan and print derived quantities (depths, weights, modes, stable dt).

    Example: drillsim validate configs/horizontal_well.yaml --json
    """
    with exit_codes():
        from drillsim import api

        data = api.validate(_load(plan, set_))
    if as_json:
        _print_json(data)
        return
    freq_a = ", ".join(f"{x:.3f}" for x in data["natural_frequencies_axial"])
    freq_t = ", ".join(f"{x:.3f}" for x in data["natural_frequencies_torsional"])
    lines = [
        f"{data['name']}: valid",
        f"  hole depth          {data['hole_depth_md']:.1f} m MD, TVD {data['tvd_at_hole_depth']:.1f} m, "
        f"N {data['north_at_hole_depth']:.1f} m, E {data['east_at_hole_depth']:.1f} m",
        f"  max dogleg severity {data['max_dogleg_severity']:.2f} deg/30 m",
        f"  bit depth           {data['bit_depth']:.1f} m, {data['n_segments']} segments",
        f"  string weight       {data['string_weight_air'] / 1e3:.1f} kN in air, "
        f"{data['string_weight_buoyed'] / 1e3:.1f} kN buoyed",
        f"  static hookload     {data['static_hookload'] / 1e3:.1f} kN (rotating off bottom)",
        f"  axial modes         {freq_a} Hz",
        f"  torsional modes     {freq_t} Hz",
        f"  stable time step    {data['stable_time_step'] * 1e3:.3f} ms "
        f"(default dt {data['default_time_step'] * 1e3:.3f} ms)",
    ]
    typer.echo("\n".join(lines))


@app.command("torque-drag")
def torque_drag_cmd(
    plan: Path = typer.Argument(..., help="Well plan YAML."),
    set_: Optional[List[str]] = typer.Option(None, "--set", help=SET_HELP),
    wob: str = typer.Option("0", help="Weight on bit for the on-bottom case, e.g. '60 kN'."),
    tob: str = typer.Option("0", help="Torque on bit, e.g. '3 kN*m'."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object on stdout."),
):
    """Static soft-string torque and drag: pick-up, slack-off, rotating hookload, torque.

    Also the axial force and torque along the string (--json).

    Example: drillsim torque-drag configs/horizontal_well.yaml --set wellbore.1.friction.kinetic=0.3
    """
    with exit_codes():
        from drillsim import api
        from drillsim.errors import ConfigError, Problem
        from drillsim.units import UnitParseError, to_plan_unit

        try:
            wob_n = to_plan_unit(wob, "force")
            tob_nm = to_plan_unit(tob, "torque")
        except UnitParseError as exc:
            raise ConfigError([Problem("--wob/--tob", str(exc))]) from None
        data = api.torque_and_drag(_load(plan, set_), wob=wob_n, tob=tob_nm)
    if as_json:
        _print_json(data)
        return
    typer.echo(
        f"pick-up hookload     {data['pick_up_hookload'] / 1e3:9.1f} kN\n"
        f"slack-off hookload   {data['slack_off_hookload'] / 1e3:9.1f} kN\n"
        f"rotating hookload    {data['rotating_hookload'] / 1e3:9.1f} kN\n"
        f"off-bottom torque    {data['off_bottom_torque'] / 1e3:9.2f} kN m"
    )


@app.command()
def run(
    plan: Path = typer.Argument(..., help="Well plan YAML."),
    output: Optional[Path] = typer.Option(None, "-o", "--output",
                                          help="HDF5 file to write (default: PLAN-NAME.h5 here)."),
    set_: Optional[List[str]] = typer.Option(None, "--set", help=SET_HELP),
    duration: Optional[str] = typer.Option(None, help="Simulated time, overrides simulation.duration."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing output file."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar, no summary."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON on stdout."),
):
    """Simulate the well plan and write HDF5 time histories; print a short summary.

    Example: drillsim run configs/horizontal_well.yaml -o run.h5 --set operation.surface_rpm=80
    """
    previous_sigterm = _sigterm_as_interrupt()
    try:
        with exit_codes():
            from drillsim import simulation
            from drillsim.summary import summarize

            overrides = list(set_ or [])
            if duration is not None:
                overrides.append(f"simulation.duration={duration}")
            loaded = _load(plan, overrides)
            out = output if output is not None else Path(f"{plan.stem}.h5")
            show = not quiet and not as_json and sys.stderr.isatty()
            if show:
                from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

                with Progress(TextColumn("simulating"), BarColumn(),
                              TextColumn("{task.completed:.1f}/{task.total:.1f} s"),
                              TimeRemainingColumn(), transient=True,
                              console=_stderr_console()) as bar:
                    task = bar.add_task("run", total=loaded.plan.simulation.duration)
                    result = simulation.run(loaded, out, overwrite=overwrite,
                                            progress=lambda t, T: bar.update(task, completed=t))
            else:
                result = simulation.run(loaded, out, overwrite=overwrite)
            data = summarize(result.path)
    finally:
        _restore_sigterm(previous_sigterm)
    data["output"] = str(result.path)
    data["n_nodes"] = result.n_nodes
    data["dt"] = result.dt
    if as_json:
        _print_json(data)
    elif not quiet:
        _err(f"wrote {result.path} ({result.simulated_time:.2f} s simulated in "
             f"{result.wall_time:.2f} s wall, {result.realtime_factor:.0f}x real time, "
             f"{result.n_nodes} nodes, "
             + (f"dt {result.dt * 1e3:.3f} ms)" if result.dt else "LSODA)"))
        typer.echo(_summary_text(data))


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def _sigterm_as_interrupt():
    """SIGTERM while the plan loads (before simulation.run takes the signals over) ends
    the command with exit code 130 like SIGINT, not killed by the signal."""
    import signal

    try:
        return signal.signal(signal.SIGTERM, _raise_interrupt)
    except ValueError:  # not in the main thread
        return None


def _restore_sigterm(previous) -> None:
    import signal

    if previous is not None:
        signal.signal(signal.SIGTERM, previous)


def _stderr_console():
    from rich.console import Console

    return Console(stderr=True)


def _summary_text(d: dict) -> str:
    def fmt(key, scale, unit, digits=1):
        v = d.get(key)
        return "n/a" if v is None else f"{round(v * scale, digits) + 0.0:.{digits}f} {unit}"

    rows = [
        ("window", f"{d['from']:.2f} - {d['to']:.2f} s"),
        ("WOB mean / std", f"{fmt('wob_mean', 1e-3, 'kN')} / {fmt('wob_std', 1e-3, 'kN')}"),
        ("surface WOB mean", fmt("surface_wob_mean", 1e-3, "kN")),
        ("TOB mean", fmt("tob_mean", 1e-3, "kN m", 2)),
        ("ROP mean", fmt("rop_mean", 3600.0, "m/h")),
        ("hookload mean", fmt("hookload_mean", 1e-3, "kN")),
        ("surface torque mean", fmt("surface_torque_mean", 1e-3, "kN m", 2)),
        ("bit speed mean (min-max)", f"{d['bit_rpm_mean']:.1f} rpm ({d['bit_rpm_min']:.1f}-{d['bit_rpm_max']:.1f})"),
        ("stick-slip severity", "n/a" if d["stick_slip_severity"] is None else f"{d['stick_slip_severity']:.2f}"),
        ("bit stuck / bouncing", f"{d['bit_stuck_fraction']:.0%} / {d['bounce_fraction']:.0%} of the window"),
    ]
    text = "\n".join(f"  {k:<26} {v}" for k, v in rows)
    for w in d.get("warnings", []):
        text += f"\n  warning: {w}"
    return text


@app.command()
def summary(
    run_file: Path = typer.Argument(..., help="HDF5 file written by drillsim run."),
    start: Optional[float] = typer.Option(None, "--from", help="Start of the window, s (default: half the run)."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object on stdout."),
):
    """Key metrics of a run over a time window.

    Example: drillsim summary run.h5 --from 10 --json
    """
    with exit_codes():
        from drillsim.summary import summarize

        data = summarize(run_file, start)
    if as_json:
        _print_json(data)
    else:
        typer.echo(_summary_text(data))


@app.command()
def plot(
    run_file: Path = typer.Argument(..., help="HDF5 file written by drillsim run."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Figure file (default: RUN.png)."),
):
    """The standard figure of a run: bit and surface histories, along-string profiles.

    Bit speed, WOB, TOB, hookload, surface torque and ROP against time; axial force and
    torque along the string at the end.

    Example: drillsim plot run.h5 -o run.png
    """
    with exit_codes():
        from drillsim.plot import plot_run

        out = plot_run(run_file, output if output is not None else run_file.with_suffix(".png"))
    _err(f"wrote {out}")


def _register_commands() -> None:
    """Commands that live in their own modules."""
    from drillsim import cli_agitator, cli_sweep, cli_tune

    cli_tune.register(app)
    cli_sweep.register(app)
    cli_agitator.register(app)


_register_commands()


if __name__ == "__main__":
    app()
