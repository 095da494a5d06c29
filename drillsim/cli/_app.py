"""The typer app of `drillsim` and what every command shares.

Every command module imports this one and nothing else of drillsim.cli; the package's
__init__ imports the command modules and registers them. The helpers here are the
CLI's only jobs besides parsing arguments: print (messages on stderr, --json on stdout
alone), map exceptions to exit codes (0 ok, 2 invalid input, 3 simulation failed,
130 interrupted, 1 a bug), and treat SIGTERM like Ctrl-C. The work is in drillsim.api.
"""

from __future__ import annotations

import json
import math
import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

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
    add_completion=True,  # --install-completion / --show-completion (typer's)
    context_settings={"help_option_names": ["-h", "--help"]},  # every command inherits it
    pretty_exceptions_enable=False,
)

SET_HELP = ("Override a plan field: PATH=VALUE, e.g. --set operation.surface_rpm=80 "
            "--set string.agitator.frequency='12 Hz' (repeatable).")


def _version_callback(value: bool):
    if value:
        typer.echo(f"drillsim {__version__}")
        raise typer.Exit()


@app.callback()
def main(version: bool = typer.Option(False, "--version", callback=_version_callback,
                                      is_eager=True, help="Print the version and exit.")):
    """drillsim command line."""
    show_own_warnings_plainly()


def show_own_warnings_plainly() -> None:
    """drillsim's own warnings on stderr as one line, without Python's file:line and
    source line: a drillsim.units.UnitNotice (a mass read as a force...) as a 'note:',
    a damaged kernel cache or a physically absurd input ('drillsim: ...') as a
    'warning:'; every other warning keeps Python's handling."""
    import warnings

    from drillsim.api import UnitNotice

    warnings.simplefilter("default", UnitNotice)  # also resets "once per message"
    if getattr(warnings.showwarning, "_drillsim", False):
        return
    previous = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, UnitNotice):
            err(f"drillsim: note: {message}")
        elif str(message).startswith("drillsim: "):
            err(f"warning: {str(message).removeprefix('drillsim: ')}")
        else:
            previous(message, category, filename, lineno, file, line)

    show._drillsim = True
    warnings.showwarning = show


def add_command(target: typer.Typer, name: str, callback: Callable) -> None:
    """Register `callback` as command `name` of `target`, once (a second call does nothing)."""
    for info in target.registered_commands:
        registered = info.name or (info.callback.__name__.replace("_", "-")
                                   if info.callback else "")
        if registered == name:
            return
    target.command(name, short_help=short_help(callback))(callback)


def short_help(callback: Callable) -> str | None:
    """The first paragraph of a command's docstring as one line: the row of the command
    list in `drillsim --help`, which would otherwise keep the docstring's line breaks
    and wrap raggedly at 80 columns."""
    doc = (callback.__doc__ or "").strip()
    if not doc:
        return None
    return " ".join(doc.split("\n\n")[0].split())


# --------------------------------------------------------------------------- messages
def err(message: str) -> None:
    """A message for the user: always on stderr, so --json output stays clean."""
    typer.echo(message, err=True)


def fail(exc: BaseException) -> None:
    """Print what went wrong and leave with its exit code (typer.Exit)."""
    if isinstance(exc, DrillsimError):
        err(f"drillsim: {exc}")
        raise typer.Exit(exc.exit_code)
    if isinstance(exc, KeyboardInterrupt):
        err("drillsim: interrupted")
        raise typer.Exit(EXIT_INTERRUPTED)
    if os.environ.get("DRILLSIM_DEBUG"):
        raise exc
    err(f"drillsim: internal error: {type(exc).__name__}: {exc}\n"
        "(set DRILLSIM_DEBUG=1 for the traceback, and please report it)")
    raise typer.Exit(1)


@contextmanager
def exit_codes() -> Iterator[None]:
    """Turn any exception of the body into a message on stderr and its exit code."""
    try:
        yield
    except typer.Exit:
        raise
    except BaseException as exc:  # noqa: BLE001 - every failure maps to an exit code
        fail(exc)


def print_json(data: dict) -> None:
    """One JSON object on stdout; NaN and infinities become null (JSON has neither)."""

    def clean(v):
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, list):
            return [clean(x) for x in v]
        return v

    sys.stdout.write(json.dumps(clean(data), indent=2) + "\n")


def load(plan: Path, overrides: list[str] | None):
    """The plan with its --set overrides (drillsim.api.load)."""
    from drillsim import api

    return api.load(plan, overrides or [])


# --------------------------------------------------------------------------- signals
def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


@contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM while the plan loads (before drillsim.simulation takes the signals over)
    ends the command with exit code 130 like SIGINT, not killed by the signal. The
    previous handler is back when the block ends."""
    import signal

    try:
        previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    except ValueError:  # not in the main thread
        previous = None
    try:
        yield
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def stderr_console():
    """The rich console of progress bars: stderr, like every message."""
    from rich.console import Console

    return Console(stderr=True)


# --------------------------------------------------------------------------- text
def intervals_text(intervals: list) -> str:
    """'1367.8-1815.5 m, ...' or 'none'."""
    if not intervals:
        return "none"
    return ", ".join(f"{top:.1f}-{bottom:.1f} m" for top, bottom in intervals)


def buckling_text(buckling: dict, case: str) -> str:
    """The readable buckling lines of a torque-drag or validate result."""
    return (
        f"buckling ({case})\n"
        f"  sinusoidal         {intervals_text(buckling['sinusoidal_intervals'])}\n"
        f"  helical            {intervals_text(buckling['helical_intervals'])}\n"
        f"  lock-up WOB        {buckling['lockup_wob'] / 1e3:9.1f} kN"
    )


def summary_text(d: dict) -> str:
    """The readable table of a run's summary (`drillsim run` and `drillsim summary`),
    by the run's mode (drillsim.api.summary_text)."""
    from drillsim import api

    return api.summary_text(d)
