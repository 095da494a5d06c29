"""`drillsim tune-friction`: fit friction factors to field data (MODEL.md 8).

The work is drillsim.api.tune_friction (readers in drillsim.fielddata; model, fit,
report and plot in drillsim.tuning); here are the options and the readable report.
"""

from __future__ import annotations

import math
import sys
from contextlib import contextmanager
from pathlib import Path

import typer

from drillsim.cli._app import add_command, err, exit_codes, print_json, stderr_console

COMMAND_NAME = "tune-friction"

SET_HELP = ("Override a plan field: PATH=VALUE, e.g. --set fluid.density='1.2 sg' "
            "(repeatable).")


def tune_friction(
    plan: Path = typer.Argument(..., metavar="WELL.yaml", help="Well plan YAML."),
    field_file: Path = typer.Argument(..., metavar="FIELD.csv",
                                      help="Field data: CSV or LAS (.las)."),
    column: list[str] | None = typer.Option(
        None, "--column", metavar="CANONICAL=HEADER[:UNIT]",
        help="Map a column to a channel, e.g. --column hookload=HKLD:klbf (repeatable). "
             "Channels: bit_depth, md, hookload, wob, surface_torque, surface_rpm, rop, "
             "pick_up_hookload, slack_off_hookload, rotating_hookload, off_bottom_torque, "
             "bit_diameter, mud_density."),
    set_: list[str] | None = typer.Option(None, "--set", help=SET_HELP),
    mu_cased: str = typer.Option("fit", "--mu-cased",
                                 help="'fit', 'same' (one factor for cased and open hole) "
                                      "or a value to hold."),
    mu_open: str = typer.Option("fit", "--mu-open", help="'fit' or a value to hold."),
    block_weight: str = typer.Option(
        "auto", "--block-weight",
        help="'fit' or a value to hold, e.g. '350 kN'; time logs also 'slips' (from the "
             "in-slips samples beside each pull; what 'auto' means for them), 'fit' is "
             "then one block weight per trip. 'auto': 'fit' for other data."),
    bit_torque_coefficient: str = typer.Option(
        "fit", "--bit-torque-coefficient",
        help="Drilling logs: TOB = c WOB D_bit / 3; 'fit' or a value to hold."),
    torque_offset: str = typer.Option(
        "auto", "--torque-offset",
        help="A constant surface-torque offset not from wall friction or WOB (mud drag on "
             "the string, stabilisers, bit torque at zero WOB): 'auto' (fitted for drilling "
             "logs, 0 for broomstick data), 'fit', or a value to hold, e.g. '1.5 kN*m'."),
    depth_range: str | None = typer.Option(None, "--depth-range", metavar="LO:HI",
                                              help="Fit only rows with bit depth in [LO, HI] m."),
    validate_range: str | None = typer.Option(
        None, "--validate-range", metavar="LO:HI",
        help="Cross-validation: predict the rows in [LO, HI] m with the fit and report the "
             "RMS error next to the in-sample RMS."),
    channels: str | None = typer.Option(None, "--channels",
                                           help="Comma-separated subset of channels to fit."),
    min_rpm: float = typer.Option(10.0, "--min-rpm",
                                  help="Drilling logs: rows below this surface rpm are not "
                                       "rotating (sliding) and are dropped."),
    min_wob: str = typer.Option("0", "--min-wob",
                                help="Drilling logs: rows with WOB at or below this are off "
                                     "bottom and are dropped."),
    stale_run: int = typer.Option(5, "--stale-run",
                                  help="Drop values frozen at one bit-identical value for this "
                                       "many consecutive rows (0: keep them)."),
    loss: str = typer.Option("huber", "--loss", help="'huber' (robust) or 'linear'."),
    sigma: list[str] | None = typer.Option(
        None, "--sigma", metavar="CHANNEL=VALUE",
        help="Noise of a channel, e.g. --sigma pick_up_hookload='5 kN' (default: estimated "
             "from the residuals)."),
    segment_length: float | None = typer.Option(
        None, "--segment-length", help="Segment length of the string model, m "
                                       "(default: the plan's)."),
    confirm: bool = typer.Option(False, "--confirm",
                                 help="Re-run the dynamic model at a few depths with the "
                                      "fitted friction and report the difference."),
    confirm_depths: int = typer.Option(3, "--confirm-depths", help="Depths for --confirm."),
    trips: str | None = typer.Option(
        None, "--trips", metavar="LIST",
        help="Time logs: fit only these of the trips found, by number, e.g. 1,2,4,5."),
    min_trip_span: float | None = typer.Option(
        None, "--min-trip-span", help="Time logs: the shortest trip kept, m of bit depth "
                                      "(default 100)."),
    plot: Path | None = typer.Option(None, "--plot", metavar="FIG.png",
                                        help="Write the broomstick / drilling-log figure."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI) on stdout."),
):
    """Fit the friction factors (cased and open hole) and the nuisance parameters (block
    weight; bit torque coefficient for drilling logs) to field data with the static
    soft-string model; report the fit, its uncertainty and residuals, and a YAML snippet.

    Tripping data (broomstick): bit_depth_m with pick_up_hookload_kN, slack_off_hookload_kN, rotating_hookload_kN, off_bottom_torque_kNm.

    Drilling logs: md_m with hookload_kN, wob_kN, surface_torque_kNm, surface_rpm.

    Rig time logs (tripping): time_utc (ISO 8601) or time_s with bit_depth_m, hookload_kN, and block_position_m, flow_rate_L_per_min, surface_rpm; the trips are found in the log, the string at each sample comes from the plan's string_changes.

    Other units: _klbf, _lbf, _N, _Nm, _ftlbf, _ft. Method and results: docs/friction_tuning.md.

    Example: drillsim tune-friction configs/twin_well.yaml fielddata/twin_broomstick.csv --plot broomstick.png
    """
    with exit_codes(), _depth_progress() as progress:
        from drillsim import api

        report = api.tune_friction(
            plan, field_file, list(set_ or []), columns=list(column or []),
            mu_cased=mu_cased, mu_open=mu_open, block_weight=block_weight,
            bit_torque_coefficient=bit_torque_coefficient, torque_offset=torque_offset,
            depth_range=depth_range, validate_range=validate_range, channels=channels,
            min_rpm=min_rpm, min_wob=min_wob, stale_run=stale_run, loss=loss,
            sigma=list(sigma or []), segment_length=segment_length, confirm=confirm,
            confirm_depths=confirm_depths, plot=plot, trips=trips,
            min_trip_span=min_trip_span, progress=progress)
    for warning in report["warnings"]:
        err(f"warning: {warning}")
    for note in report["notes"]:
        err(f"note: {note}")
    if not report["converged"]:
        err(f"warning: the fit did not converge: {report['message']}")
    if as_json:
        print_json(report)
    elif report.get("kind") == "time log":
        from drillsim.tuning import format_time_log_report

        typer.echo(format_time_log_report(report))
    else:
        typer.echo(format_report(report))
    if report["plot"] is not None:
        err(f"wrote {report['plot']}")


def _num(x, scale=1.0, digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x * scale:.{digits}f}"


def format_report(d: dict) -> str:
    """The readable table of a tune-friction report."""
    from drillsim.tuning import CHANNEL_LABEL, HOOKLOAD_CHANNELS

    lines = [f"friction fit: {d['kind']} data, {d['n_points']} points at {d['n_depths']} "
             f"depths ({d['depth_min']:.1f}-{d['depth_max']:.1f} m), loss {d['loss']}"]
    lines.append(f"  rows: {d['n_rows']} read, {d['n_used_rows']} used, {d['n_dropped']} dropped"
                 + (f" ({', '.join(f'{k}: {v}' for k, v in d['dropped'].items())})"
                    if d["dropped"] else "")
                 + (f", {d['n_excluded']} outside the depth range" if d["n_excluded"] else "")
                 + (f", {d['n_missing_values']} missing values skipped"
                    if d["n_missing_values"] else ""))
    lines.append("")
    lines.append(f"  {'parameter':<26}{'value':>12}{'stderr':>11}{'x serial':>11}")
    serial = d["stderr_serial"]

    def row(label, key, scale=1.0, unit="", digits=3):
        value = d.get(key)
        if value is None:
            value = d["held"].get(key)
            if value is None:
                return
            se_text = "held"
            ser_text = ""
        else:
            se = d.get(f"{key}_stderr")
            se_text = _num(se, scale, digits)
            ser_text = _num(serial.get(key), scale, digits)
        lines.append(f"  {label + unit:<26}{_num(value, scale, digits):>12}{se_text:>11}"
                     f"{ser_text:>11}")

    row("mu_cased", "mu_cased", digits=4)
    row("mu_open", "mu_open", digits=4)
    if "block_weight" in d or "block_weight" in d["held"]:
        row("block weight", "block_weight", 1e-3, ", kN", 1)
    if "bit_torque_coefficient" in d or d["held"].get("bit_torque_coefficient"):
        row("bit torque coefficient", "bit_torque_coefficient")
    if "torque_offset" in d or d["held"].get("torque_offset"):
        row("torque offset", "torque_offset", 1e-3, ", kN m")
    if d["mu_tied"]:
        lines.append("  (one friction factor for cased and open hole: --mu-cased same)")
    for k, why in d["held_reason"].items():
        lines.append(f"  {k} held: {why}")
    names = d["correlation"]["parameters"]
    if len(names) > 1:
        lines.append("")
        lines.append("  correlation   " + "".join(f"{n[:12]:>13}" for n in names))
        for n, r in zip(names, d["correlation"]["matrix"]):
            lines.append(f"  {n[:12]:<14}" + "".join(f"{x:>13.3f}" for x in r))
    lines.append("")
    lines.append(f"  {'channel':<36}{'n':>6}{'RMS':>10}{'bias':>10}{'lag-1 r':>9}")
    for c, s in d["residuals"].items():
        unit = "kN" if c in HOOKLOAD_CHANNELS else "kN m"
        digits = 1 if c in HOOKLOAD_CHANNELS else 3
        lines.append(f"  {CHANNEL_LABEL[c] + ', ' + unit:<36}{s['n']:>6}"
                     f"{s['rms'] / 1e3:>10.{digits}f}{s['mean'] / 1e3:>10.{digits}f}"
                     f"{s['lag1_autocorrelation']:>9.2f}")
    val = d.get("validation")
    if val:
        lines.append("")
        lo, hi = val["depth_range"]
        lines.append(f"  validation on {lo:g}-{hi:g} m ({val['n_points']} points): RMS "
                     "predicted (in-sample fit RMS)")
        for c, rms in val["rms_residual"].items():
            unit = "kN" if c in HOOKLOAD_CHANNELS else "kN m"
            digits = 1 if c in HOOKLOAD_CHANNELS else 3
            ins = d["rms_residual"].get(c)
            lines.append(f"    {CHANNEL_LABEL[c]:<28}{rms / 1e3:>10.{digits}f} {unit}  "
                         f"({_num(ins, 1e-3, digits)} {unit})")
    conf = d.get("confirm")
    if conf:
        lines.append("")
        lines.append("  --confirm: dynamic model (mean of the last half) vs static, fitted friction")
        for r in conf:
            text = (f"    {r['mode']:<20} {r['depth']:7.1f} m  hookload "
                    f"{r['dynamic_hookload'] / 1e3:8.1f} vs {r['static_hookload'] / 1e3:8.1f} kN "
                    f"({100 * r['hookload_relative_difference']:+.2f} %)")
            if "dynamic_torque" in r:
                text += (f"; torque {r['dynamic_torque'] / 1e3:.2f} vs "
                         f"{r['static_torque'] / 1e3:.2f} kN m (mud damping "
                         f"{r['viscous_torque'] / 1e3:.2f})")
            lines.append(text)
    lines.append("")
    lines.append("  fitted friction for the plan (static keeps the plan's static/kinetic ratio):")
    lines += ["    " + s for s in d["yaml_snippet"].splitlines()]
    lines.append("  or: " + " ".join(f"--set '{s}'" for s in d["set_overrides"]))
    if not d["converged"]:
        lines.append(f"  NOT CONVERGED: {d['message']}")
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    """Add `tune-friction` to `app` (once)."""
    add_command(app, COMMAND_NAME, tune_friction)


# a bar for the string at each observed depth: shown from this many depths (about 1 ms each)
PROGRESS_FROM_DEPTHS = 2000


@contextmanager
def _depth_progress():
    """A progress callback for api.tune_friction: on a terminal (stderr) a rich bar that
    pulses while the file is read and selected, then counts the depths at which the
    string is built once they are many; elsewhere nothing."""
    if not sys.stderr.isatty():
        yield None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, \
        TimeRemainingColumn

    bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                   TimeRemainingColumn(), transient=True, console=stderr_console())
    working = bar.add_task("reading the field file", total=None)
    depths = None

    def update(done: int, total: int) -> None:
        nonlocal depths
        if total < PROGRESS_FROM_DEPTHS:
            return
        if depths is None:
            bar.update(working, visible=False)
            depths = bar.add_task("string at each depth", total=total)
        bar.update(depths, completed=done, total=total)

    bar.start()
    try:
        yield update
    finally:
        bar.stop()
