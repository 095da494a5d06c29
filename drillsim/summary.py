"""Summary metrics of a run (PRODUCT.md "Summary metrics"), read from its HDF5 file.

`summarize(path, start, end)` computes them over one window [start, end] of the run (a
phase of a program is just another window). Besides the metrics of every run, each
operating mode adds what a driller reads for it (MODE_KEYS): a trip its hookload and drag
against the static soft-string model, drilling its WOB, ROP and mechanical specific
energy, off-bottom rotation its torque against the static model. `UNITS` gives the unit
of every key; the result carries it as its `units` map.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np

from drillsim.errors import ConfigError, DrillsimError, Problem
from drillsim.units import RPM_TO_RAD_S, UnitParseError, to_plan_unit

STUCK_SPEED = 0.05  # rad/s: stuck-speed threshold when the run file names none
# a tripping bit counts as hanging (axially stuck) below this fraction of the trip speed
AXIAL_STUCK_FRACTION_OF_TRIP = 0.1

TRIPS = ("pick_up", "slack_off")
ON_BOTTOM = ("drilling", "sliding")

# the unit of every key of the summary ("1" dimensionless, "-" not a number)
UNITS = {
    "from": "s", "to": "s", "mode": "-",
    "wob_mean": "N", "wob_std": "N", "tob_mean": "N m", "rop_mean": "m/s",
    "hookload_mean": "N", "surface_torque_mean": "N m",
    "bit_rpm_mean": "rpm", "bit_rpm_min": "rpm", "bit_rpm_max": "rpm",
    "stick_slip_severity": "1", "bit_stuck_fraction": "1", "bounce_fraction": "1",
    "surface_wob_mean": "N", "weight_transfer_ratio": "1",
    "wall_time_s": "s", "realtime_factor": "1", "complete": "-",
    "energy_relative_residual": "1", "warnings": "-", "error": "-",
    # drilling and sliding
    "mse": "Pa",
    # trips
    "trip_speed": "m/s", "bit_axial_speed_mean": "m/s", "bit_axial_stuck_fraction": "1",
    "static_trip_hookload": "N", "static_free_hookload": "N", "trip_drag": "N",
    "static_trip_drag": "N", "drag_ratio": "1",
    # off-bottom rotation
    "static_off_bottom_torque": "N m", "torque_ratio": "1",
    # programs and replays
    "phase": "-", "phases": "-",
    "hookload_residual_rms": "N", "hookload_residual_mean": "N",
    "surface_torque_residual_rms": "N m", "surface_torque_residual_mean": "N m",
}
MODE_KEYS = {
    "drilling": ("mse",),
    "sliding": ("mse",),
    "pick_up": ("trip_speed", "bit_axial_speed_mean", "bit_axial_stuck_fraction",
                "static_trip_hookload", "static_free_hookload", "trip_drag",
                "static_trip_drag", "drag_ratio"),
    "rotating_off_bottom": ("static_off_bottom_torque", "torque_ratio"),
}
MODE_KEYS["slack_off"] = MODE_KEYS["pick_up"]


def window_bound(value: float | str | None, option: str) -> float | None:
    """A window bound in s from a number or a time with units ("30 s", "0.5 min");
    ConfigError (exit 2) naming `option` otherwise."""
    if value is None:
        return None
    try:
        seconds = to_plan_unit(value, "time")
    except UnitParseError as exc:
        raise ConfigError([Problem(option, str(exc))]) from None
    if not math.isfinite(seconds):
        raise ConfigError([Problem(option, f"must be a finite time, got {value!r}")])
    return seconds


class RunFileError(DrillsimError):
    exit_code = 2


def open_run(path: Path) -> h5py.File:
    """Open a run file read-only; RunFileError (exit 2) naming the problem otherwise."""
    path = Path(path)
    if not path.exists():
        raise RunFileError(f"run file not found: {path}")
    if path.is_dir():
        raise RunFileError(f"{path} is a folder, not a drillsim run file")
    try:
        is_hdf5 = h5py.is_hdf5(path)
    except OSError:
        is_hdf5 = True  # let h5py.File below say what is wrong
    if not is_hdf5:
        raise RunFileError(f"{path} is not an HDF5 file (expected the output of drillsim run)")
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        raise RunFileError(f"cannot open {path} as a drillsim run: {exc}") from None


def _finite_or_none(x: float):
    return float(x) if np.isfinite(x) else None


def _ratio(a: float, b: float | None):
    return _finite_or_none(a / b) if b is not None and abs(b) > 1e-9 else None


def _trip_metrics(f, sel, t, hookload, params: dict) -> dict:
    """Pick-up and slack-off: the hookload and drag of the run against the static
    soft-string model at the same friction (drag = |hookload - free hookload|, the free
    hookload the static string hanging without friction), the bit's axial speed (MD
    rate, positive deeper) and the part of the window it hangs (under a tenth of the trip
    speed)."""
    static = params.get("static_torque_drag") or {}
    mode = params.get("mode")
    trip_speed = abs(float(params.get("scalars", {}).get("SP_BLOCK_SPEED", math.nan)))
    depth = f["bit/depth"][:].astype(float)
    speed = np.gradient(depth, t) if len(t) > 1 else np.zeros_like(depth)
    speed = speed[sel]
    moving = np.abs(speed) >= AXIAL_STUCK_FRACTION_OF_TRIP * trip_speed
    trip_static = static.get("pick_up_hookload" if mode == "pick_up" else "slack_off_hookload")
    free = static.get("rotating_hookload")
    hookload_mean = float(np.mean(hookload))
    drag = abs(hookload_mean - free) if free is not None else None
    static_drag = abs(trip_static - free) if None not in (trip_static, free) else None
    return {
        "trip_speed": _finite_or_none(trip_speed),
        "bit_axial_speed_mean": float(np.mean(speed)),
        "bit_axial_stuck_fraction": float(np.mean(~moving)) if math.isfinite(trip_speed)
        else None,
        "static_trip_hookload": trip_static,
        "static_free_hookload": free,
        "trip_drag": drag,
        "static_trip_drag": static_drag,
        "drag_ratio": _ratio(drag, static_drag) if drag is not None else None,
    }


def _drilling_metrics(wob, tob, omega, rop, params: dict) -> dict:
    """Mechanical specific energy at the bit (Teale 1965), from the window means:
    MSE = WOB / A + mean(TOB omega) / (A ROP), A the bit area."""
    radius = float(params.get("scalars", {}).get("SP_DT_A", math.nan))
    area = math.pi * radius**2
    rop_mean = float(np.mean(rop))
    if not (area > 0) or rop_mean <= 1e-12:
        return {"mse": None}
    # MSE = WOB / A + (TOB ω) / (A ROP)
    mse = float(np.mean(wob)) / area + float(np.mean(tob * omega)) / (area * rop_mean)
    return {"mse": _finite_or_none(mse)}


def _off_bottom_metrics(torque, params: dict) -> dict:
    """Rotating off bottom: the surface torque against the static model's."""
    static = (params.get("static_torque_drag") or {}).get("off_bottom_torque")
    return {"static_off_bottom_torque": static,
            "torque_ratio": _ratio(float(np.mean(torque)), static)}


def summarize(path: Path | str, start: float | str | None = None,
              end: float | str | None = None, phase: int | str | None = None) -> dict:
    """Metrics over [start, end] (default: the last half of the run), SI units; start
    and end in s or as times with units ("30 s"). The keys of PRODUCT.md, `mode`, the
    keys of the mode (MODE_KEYS), `error` and the `units` map of every key.

    `phase` (a number from 1, or a phase's name) takes the second half of that phase of
    an operation program instead, like the default window of a whole run, with the
    metrics of that phase's mode. A run of a program also lists the metrics of every
    phase under "phases"; a replay with recorded hookload or surface torque gives the
    residuals (simulated - recorded)."""
    path = Path(path)
    start = window_bound(start, "--from")
    end = window_bound(end, "--to")
    if start is not None and end is not None and end <= start:
        raise ConfigError([Problem("--to", f"{end:g} s must be after --from ({start:g} s)")])
    if phase is not None and (start is not None or end is not None):
        raise ConfigError([Problem("--phase", "give --phase or --from/--to, not both")])
    f = open_run(path)
    with f:
        if "time" not in f or "bit/weight_on_bit" not in f:
            raise RunFileError(f"{path} is not a drillsim run file (no /time or /bit group)")
        t = f["time"][:]
        if t.size == 0:
            raise RunFileError(f"{path} holds no samples")
        t_end = float(t[-1])
        params = json.loads(f.attrs.get("resolved_parameters", "{}"))
        phases = run_phases(f, params, float(t[0]), t_end)
        chosen = None
        if phase is not None:
            chosen = find_phase(phases, phase, path)
            t0, t1 = phase_window(chosen, t_end)
            result = _window(f, path, t, t0, t1, chosen.get("mode"), params)
            result["phase"] = chosen
        else:
            # the second half of the file's span (a continued run starts at its initial time)
            t0 = (float(t[0]) + 0.5 * (t_end - float(t[0]))) if start is None else float(start)
            result = _window(f, path, t, t0, end, params.get("mode"), params)
        if len(phases) > 1 or "operation/phase" in f:
            per_phase = []
            for entry in phases:
                a, b = phase_window(entry, t_end)
                if a > t_end:
                    break  # the run ended before this phase (interrupted)
                metrics = _window(f, path, t, a, b, entry.get("mode"), params)
                per_phase.append({**entry, "metrics": metrics})
            result["phases"] = per_phase
    keys = set(result) | {k for entry in result.get("phases", []) for k in entry["metrics"]}
    result["units"] = {key: UNITS[key] for key in sorted(keys, key=list(UNITS).index)}
    for entry in result.get("phases", []):
        entry["metrics"]["units"] = {key: UNITS[key] for key in entry["metrics"]}
    return result


def run_phases(f: h5py.File, params: dict, t_start: float, t_end: float) -> list[dict]:
    """The phases of the run as its file records them (one phase for a one-mode run)."""
    program = params.get("program")
    if program:
        return program
    return [{"number": 1, "name": params.get("mode", "run"), "mode": params.get("mode"),
             "start": t_start, "end": t_end}]

def find_phase(phases: list[dict], key: int | str, path: Path) -> dict:
    """The phase numbered `key` (from 1) or named `key`; RunFileError listing them."""
    names = ", ".join(f"{p['number']} ({p['name']})" for p in phases)
    text = str(key).strip()
    if text.isdigit():
        number = int(text)
        for entry in phases:
            if entry["number"] == number:
                return entry
        raise RunFileError(f"--phase {text}: {path} has phases {names}")
    for entry in phases:
        if entry["name"] == text:
            return entry
    raise RunFileError(f"--phase {text!r}: no phase of that name in {path}; its phases are "
                       f"{names}")


def phase_window(entry: dict, t_end: float) -> tuple[float, float]:
    """The second half of a phase, [start + (end - start) / 2, end], cut at the run's end."""
    a, b = float(entry["start"]), min(float(entry["end"]), t_end)
    return a + 0.5 * (b - a), b


def _residuals(f: h5py.File, sel: np.ndarray) -> dict:
    """RMS and mean of simulated - recorded for each replayed recording (/field/...)."""
    out = {}
    for name, simulated in (("hookload", "surface/hookload"),
                            ("surface_torque", "surface/torque")):
        if f"field/{name}" not in f:
            continue
        diff = (f[simulated][:][sel].astype(float)
                - f[f"field/{name}"][:][sel].astype(float))
        diff = diff[np.isfinite(diff)]
        out[f"{name}_residual_rms"] = float(np.sqrt(np.mean(diff ** 2))) if diff.size else None
        out[f"{name}_residual_mean"] = float(np.mean(diff)) if diff.size else None
    return out


def _window(f: h5py.File, path: Path, t: np.ndarray, t0: float, end: float | None,
            mode: str | None, params: dict) -> dict:
    """The metrics of the samples with t0 <= t <= end (end None: to the end of the run),
    with the metrics of `mode` (MODE_KEYS)."""
    t_end = float(t[-1])
    sel = t >= t0 - 1e-12
    if end is not None:
        sel &= t <= end + 1e-12
    if not sel.any():
        if t0 > t_end:
            raise RunFileError(f"--from {t0} is after the end of the run ({t_end:.3f} s)")
        raise RunFileError(f"no sample between --from {t0:g} s and --to {end:g} s "
                           f"(the run holds {float(t[0]):g} - {t_end:.3f} s)")

    def get(name):
        values = f[name][:]
        if values.shape[:1] != t.shape:  # a damaged file (a header bit flipped)
            raise RunFileError(f"{path}: {name} holds {values.shape[0]} samples but /time "
                               f"{t.size}: the file is damaged")
        return values[sel].astype(float)  # float32 files too, in float64

    wob = get("bit/weight_on_bit")
    tob = get("bit/torque_on_bit")
    omega = get("bit/angular_velocity")
    rop = get("bit/rate_of_penetration")
    contact = get("bit/in_contact")
    hookload = get("surface/hookload")
    torque = get("surface/torque")
    hl_zero = float(params.get("off_bottom_hookload", np.nan))
    on_bottom = params.get("bit_model", "off_bottom") != "off_bottom"
    surface_wob = hl_zero - hookload
    # the bit counts as stuck below the speed of its friction law's peak: on the
    # rising (static) branch (yigit: 1/sqrt(b3) = 0.43 rad/s)
    stuck_speed = float(params.get("bit_stuck_speed", STUCK_SPEED))
    mean_speed = float(np.mean(omega))
    severity = (float(np.max(omega) - np.min(omega)) / (2.0 * abs(mean_speed))
                if abs(mean_speed) > 1e-9 else math.inf)
    wob_mean = float(np.mean(wob))
    surface_wob_mean = float(np.mean(surface_wob))
    ratio = wob_mean / surface_wob_mean if abs(surface_wob_mean) > 1e-6 else math.nan
    audit = json.loads(f.attrs.get("energy_audit", "{}"))
    warnings = json.loads(f.attrs.get("warnings", "[]"))
    result = {
        "from": t0,
        "to": min(float(end), t_end) if end is not None else t_end,
        "mode": mode,
        "wob_mean": wob_mean,
        "wob_std": float(np.std(wob)),
        "tob_mean": float(np.mean(tob)),
        "rop_mean": float(np.mean(rop)),
        "hookload_mean": float(np.mean(hookload)),
        "surface_torque_mean": float(np.mean(torque)),
        "bit_rpm_mean": mean_speed / RPM_TO_RAD_S,
        "bit_rpm_min": float(np.min(omega)) / RPM_TO_RAD_S,
        "bit_rpm_max": float(np.max(omega)) / RPM_TO_RAD_S,
        "stick_slip_severity": _finite_or_none(severity),
        "bit_stuck_fraction": float(np.mean(np.abs(omega) < stuck_speed)),
        "bounce_fraction": float(np.mean(contact < 0.5)) if on_bottom else 0.0,
        "surface_wob_mean": surface_wob_mean,
        "weight_transfer_ratio": _finite_or_none(ratio),
        "wall_time_s": float(f.attrs.get("wall_time_s", math.nan)),
        "realtime_factor": float(f.attrs.get("realtime_factor", math.nan)),
        "complete": bool(f.attrs.get("complete", False)),
        "energy_relative_residual": audit.get("relative_residual"),
        "warnings": warnings,
        "error": f.attrs.get("error") or None,
    }
    if mode in TRIPS:
        result.update(_trip_metrics(f, sel, t, hookload, params))
    elif mode in ON_BOTTOM:
        result.update(_drilling_metrics(wob, tob, omega, rop, params))
    elif mode == "rotating_off_bottom":
        result.update(_off_bottom_metrics(torque, params))
    result.update(_residuals(f, sel))
    return result

