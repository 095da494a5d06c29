"""`drillsim tune-friction`: fit friction factors to field data (MODEL.md 8).

cli.py calls `register(app)`; registering twice is a no-op. The work is in
drillsim.fielddata (readers) and drillsim.tuning (model, fit, report, plot).
"""

from __future__ import annotations

import math
from pathlib import Path

import typer

COMMAND_NAME = "tune-friction"

SET_HELP = ("Override a plan field: PATH=VALUE, e.g. --set fluid.density='1.2 sg' "
            "(repeatable).")


def _parse_sigma(items: list[str]) -> dict[str, float]:
    from drillsim.errors import FieldDataError
    from drillsim.tuning import CHANNELS, HOOKLOAD_CHANNELS
    from drillsim.units import UnitParseError, to_plan_unit

    out = {}
    for text in items:
        if "=" not in text:
            raise FieldDataError(f"--sigma {text!r}: expected CHANNEL=VALUE, e.g. "
                                 "--sigma pick_up_hookload='5 kN'")
        name, value = (t.strip() for t in text.split("=", 1))
        if name not in CHANNELS:
            raise FieldDataError(f"--sigma {text!r}: unknown channel {name!r}; channels are "
                                 + ", ".join(CHANNELS))
        kind = "force" if name in HOOKLOAD_CHANNELS else "torque"
        try:
            out[name] = to_plan_unit(value, kind)
        except UnitParseError as exc:
            raise FieldDataError(f"--sigma {text!r}: {exc}") from None
        if not out[name] > 0:
            raise FieldDataError(f"--sigma {text!r}: must be > 0")
    return out


def _force_option(value: str, name: str):
    """'fit' or a force with units (plain numbers in N)."""
    from drillsim.errors import FieldDataError
    from drillsim.units import UnitParseError, to_plan_unit

    if value.strip().lower() == "fit":
        return "fit"
    try:
        return to_plan_unit(value, "force")
    except UnitParseError as exc:
        raise FieldDataError(f"--{name} {value!r}: expected 'fit' or a force ({exc})") from None


def _mu_option(value: str, name: str, allow_same: bool):
    from drillsim.errors import FieldDataError

    v = value.strip().lower()
    if v == "fit" or (allow_same and v == "same"):
        return v
    try:
        x = float(v)
    except ValueError:
        extra = ", 'same' (one friction factor for cased and open hole)" if allow_same else ""
        raise FieldDataError(f"--{name} {value!r}: expected 'fit'{extra} or a number") from None
    if not (0.0 <= x <= 2.0):
        raise FieldDataError(f"--{name} {value!r}: a friction factor must be in [0, 2]")
    return x


def tune_friction_cmd(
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
    block_weight: str = typer.Option("fit", "--block-weight",
                                     help="'fit' or a value to hold, e.g. '350 kN'."),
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
    plot: Path | None = typer.Option(None, "--plot", metavar="FIG.png",
                                        help="Write the broomstick / drilling-log figure."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI) on stdout."),
):
    """Fit the friction factors (cased and open hole) and the nuisance parameters (block
    weight; bit torque coefficient for drilling logs) to field data with the static
    soft-string model; report the fit, its uncertainty and residuals, and a YAML snippet.

    Tripping data (broomstick): bit_depth_m with pick_up_hookload_kN, slack_off_hookload_kN, rotating_hookload_kN, off_bottom_torque_kNm.

    Drilling logs: md_m with hookload_kN, wob_kN, surface_torque_kNm, surface_rpm.

    Other units: _klbf, _lbf, _N, _Nm, _ftlbf, _ft. Method and results: docs/friction_tuning.md.

    Example: drillsim tune-friction configs/twin_well.yaml fielddata/twin_broomstick.csv --plot broomstick.png
    """
    from drillsim.cli import _err, _fail, _load, _print_json

    try:
        from drillsim import tuning
        from drillsim.errors import ConfigError, FieldDataError, OutputError, Problem
        from drillsim.fielddata import read_field_data
        from drillsim.trajectory import trajectory_from_config
        from drillsim.units import UnitParseError, to_plan_unit

        if loss not in ("huber", "linear"):
            raise FieldDataError(f"--loss {loss!r}: use 'huber' or 'linear'")
        if stale_run < 0:
            raise FieldDataError("--stale-run must be >= 0")
        if confirm_depths < 1:
            raise FieldDataError("--confirm-depths must be >= 1")
        if segment_length is not None and not segment_length > 0:
            raise FieldDataError("--segment-length must be > 0 m")
        try:
            min_wob_n = to_plan_unit(min_wob, "force")
        except UnitParseError as exc:
            raise FieldDataError(f"--min-wob {min_wob!r}: {exc}") from None
        if plot is not None:
            parent = plot.parent if str(plot.parent) else Path(".")
            if not parent.is_dir():
                raise OutputError(f"--plot {plot}: folder {parent} does not exist")
        options = tuning.FitOptions(
            mu_cased=_mu_option(mu_cased, "mu-cased", True),
            mu_open=_mu_option(mu_open, "mu-open", False),
            block_weight=_force_option(block_weight, "block-weight"),
            bit_torque_coefficient=_mu_option(bit_torque_coefficient,
                                              "bit-torque-coefficient", False)
            if bit_torque_coefficient.strip().lower() == "fit"
            else _coef(bit_torque_coefficient),
            torque_offset=_torque_option(torque_offset),
            loss=loss, sigma=_parse_sigma(list(sigma or [])))
        chans = [c.strip() for c in channels.split(",") if c.strip()] if channels else None
        loaded = _load(plan, set_)
        try:
            trajectory = trajectory_from_config(loaded.plan.trajectory, loaded.base_dir)
        except ValueError as exc:
            raise ConfigError([Problem("trajectory", str(exc))], str(loaded.path)) from None
        data = read_field_data(field_file, list(column or []))
        outcome = tuning.tune(
            loaded.plan, trajectory, data, options,
            depth_range=tuning.parse_range(depth_range, "--depth-range"),
            validate_range=tuning.parse_range(validate_range, "--validate-range"),
            min_rpm=min_rpm, min_wob=min_wob_n, stale_run=stale_run, channels=chans,
            segment_length=segment_length)
        report = tuning.result_dict(outcome)
        if confirm:
            report["confirm"] = tuning.confirm(outcome, confirm_depths)
        written = tuning.plot(outcome, plot) if plot is not None else None
        report["plot"] = None if written is None else str(written)
        report["plan"] = str(loaded.path)
        report["field_data"] = str(data.path)
        report["columns"] = {k: {"header": s.header, "unit": s.unit}
                             for k, s in data.columns.items()}
    except BaseException as exc:
        if isinstance(exc, typer.Exit):
            raise
        _fail(exc)
    for warning in report["warnings"]:
        _err(f"warning: {warning}")
    for note in report["notes"]:
        _err(f"note: {note}")
    if not report["converged"]:
        _err(f"warning: the fit did not converge: {report['message']}")
    if as_json:
        _print_json(report)
    else:
        typer.echo(format_report(report))
    if written is not None:
        _err(f"wrote {written}")


def _torque_option(value: str):
    from drillsim.errors import FieldDataError
    from drillsim.units import UnitParseError, to_plan_unit

    if value.strip().lower() in ("fit", "auto"):
        return value.strip().lower()
    try:
        return to_plan_unit(value, "torque")
    except UnitParseError as exc:
        raise FieldDataError(f"--torque-offset {value!r}: expected 'fit' or a torque "
                             f"({exc})") from None


def _coef(text: str) -> float:
    from drillsim.errors import FieldDataError

    try:
        x = float(text)
    except ValueError:
        raise FieldDataError(f"--bit-torque-coefficient {text!r}: expected 'fit' or a "
                             "number") from None
    if not x >= 0:
        raise FieldDataError("--bit-torque-coefficient must be >= 0")
    return x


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
    if any(c.name == COMMAND_NAME for c in app.registered_commands):
        return
    app.command(COMMAND_NAME)(tune_friction_cmd)
