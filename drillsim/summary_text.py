"""The readable summary of a run (`drillsim run` and `drillsim summary`), by mode.

What a driller reads differs with the operation: on bottom the weight on bit, ROP and
mechanical specific energy; on a trip the hookload, its drag against the static model
and whether the pipe moves; rotating off bottom the torque and the stick-slip of the
bit. Rows that would mislead in a mode are left out (a pick-up has no surface WOB, and
a bit that does not rotate is not "stuck"). An incomplete run says so in its first line.
The metrics come from drillsim.summary.summarize, SI; the text shows drilling units.
"""

from __future__ import annotations

import math

MODE_TITLES = {
    "drilling": "drilling (rotary, autodriller on surface WOB)",
    "sliding": "sliding (motor drilling, top drive locked)",
    "pick_up": "pick-up (tripping out)",
    "slack_off": "slack-off (tripping in)",
    "rotating_off_bottom": "rotating off bottom",
}


def _fmt(d: dict, key: str, scale: float, unit: str, digits: int = 1) -> str:
    value = d.get(key)
    if value is None or math.isnan(value):  # missing or NaN
        return "n/a"
    return f"{round(value * scale, digits) + 0.0:.{digits}f} {unit}"


def _percent(d: dict, key: str) -> str:
    value = d.get(key)
    return "n/a" if value is None else f"{value:.0%}"


def _speed_rows(d: dict) -> list[tuple[str, str]]:
    severity = d.get("stick_slip_severity")
    return [
        ("bit speed mean (min-max)", (f"{d['bit_rpm_mean']:.1f} rpm "
                                     f"({d['bit_rpm_min']:.1f}-{d['bit_rpm_max']:.1f})")),
        ("stick-slip severity", "n/a" if severity is None else f"{severity:.2f}"),
    ]


def _rotates(d: dict) -> bool:
    """The bit turns in the window (a trip without rotation or motor does not)."""
    return max(abs(d.get("bit_rpm_max", 0.0)), abs(d.get("bit_rpm_min", 0.0))) > 1.0


def _drilling_rows(d: dict) -> list[tuple[str, str]]:
    return [
        ("WOB mean / std", f"{_fmt(d, 'wob_mean', 1e-3, 'kN')} / {_fmt(d, 'wob_std', 1e-3, 'kN')}"),
        ("surface WOB mean", _fmt(d, "surface_wob_mean", 1e-3, "kN")),
        ("weight transfer (bit/surface)", _fmt(d, "weight_transfer_ratio", 1.0, "", 2).strip()),
        ("TOB mean", _fmt(d, "tob_mean", 1e-3, "kN m", 2)),
        ("ROP mean", _fmt(d, "rop_mean", 3600.0, "m/h")),
        ("MSE at the bit", _fmt(d, "mse", 1e-6, "MPa")),
        ("hookload mean", _fmt(d, "hookload_mean", 1e-3, "kN")),
        ("surface torque mean", _fmt(d, "surface_torque_mean", 1e-3, "kN m", 2)),
        *_speed_rows(d),
        ("bit stuck / bouncing", (f"{_percent(d, 'bit_stuck_fraction')} / "
                                 f"{_percent(d, 'bounce_fraction')} of the window")),
    ]


def _bit_trip_speed(d: dict) -> str:
    """The bit's speed along the hole, with its direction (the MD rate is negative
    pulling out)."""
    speed = d.get("bit_axial_speed_mean")
    if speed is None:
        return "n/a"
    return f"{abs(speed):.3f} m/s {'out' if speed < 0 else 'in'}"


def _trip_rows(d: dict) -> list[tuple[str, str]]:
    rows = [
        ("hookload mean", (f"{_fmt(d, 'hookload_mean', 1e-3, 'kN')} (static model "
                          f"{_fmt(d, 'static_trip_hookload', 1e-3, 'kN')})")),
        ("free hookload (static, mu=0)", _fmt(d, "static_free_hookload", 1e-3, "kN")),
        ("drag", (f"{_fmt(d, 'trip_drag', 1e-3, 'kN')} (static model "
                 f"{_fmt(d, 'static_trip_drag', 1e-3, 'kN')}, ratio "
                 f"{_fmt(d, 'drag_ratio', 1.0, '', 2).strip()})")),
        ("trip speed set / at the bit", (f"{_fmt(d, 'trip_speed', 1.0, 'm/s', 3)} / "
                                        f"{_bit_trip_speed(d)}")),
        ("bit hanging (axially stuck)", (f"{_percent(d, 'bit_axial_stuck_fraction')} of the "
                                        f"window")),
        ("surface torque mean", _fmt(d, "surface_torque_mean", 1e-3, "kN m", 2)),
    ]
    if _rotates(d):
        rows += _speed_rows(d)
        rows.append(("bit stuck (rotation)", (f"{_percent(d, 'bit_stuck_fraction')} of the "
                                             f"window")))
    else:
        rows.append(("bit rotation", "none (not rotating)"))
    return rows


def _off_bottom_rows(d: dict) -> list[tuple[str, str]]:
    return [
        ("WOB mean / std", (f"{_fmt(d, 'wob_mean', 1e-3, 'kN')} / "
                           f"{_fmt(d, 'wob_std', 1e-3, 'kN')} (off bottom)")),
        ("hookload mean", _fmt(d, "hookload_mean", 1e-3, "kN")),
        ("surface torque mean", (f"{_fmt(d, 'surface_torque_mean', 1e-3, 'kN m', 2)} (static "
                                f"model {_fmt(d, 'static_off_bottom_torque', 1e-3, 'kN m', 2)})")),
        *_speed_rows(d),
        ("bit stuck", f"{_percent(d, 'bit_stuck_fraction')} of the window"),
    ]


def summary_text(d: dict) -> str:
    """The table of a summary dict (drillsim.summary.summarize), by its mode."""
    mode = d.get("mode")
    rows = []
    if not d.get("complete", True):
        reason = d.get("error") or "the run stopped early"
        rows.append(("INCOMPLETE", f"the run ended at {d['to']:.2f} s: {reason}"))
    if mode in MODE_TITLES:
        rows.append(("mode", MODE_TITLES[mode]))
    rows.append(("window", f"{d['from']:.2f} - {d['to']:.2f} s"))
    if mode in ("pick_up", "slack_off"):
        rows += _trip_rows(d)
    elif mode == "rotating_off_bottom":
        rows += _off_bottom_rows(d)
    else:  # drilling, sliding, and a file that names no mode
        rows += _drilling_rows(d)
    text = "\n".join(f"  {k:<29} {v}" for k, v in rows)
    for w in d.get("warnings", []):
        text += f"\n  warning: {w}"
    return text
