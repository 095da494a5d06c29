"""Summary metrics of a run (PRODUCT.md "Summary metrics"), read from its HDF5 file."""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np

from drillsim.errors import DrillsimError
from drillsim.units import RPM_TO_RAD_S

STUCK_SPEED = 0.05  # rad/s: stuck-speed threshold when the run file names none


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


def summarize(path: Path | str, start: float | None = None, end: float | None = None,
              phase: int | str | None = None) -> dict:
    """Metrics over [start, end] (default: the last half of the run), SI units.

    `phase` (a number from 1, or a phase's name) takes the second half of that phase of
    an operation program instead, like the default window of a whole run. A run of a
    program also lists the metrics of every phase under "phases"; a replay with recorded
    hookload or surface torque gives the residuals (simulated - recorded)."""
    path = Path(path)
    f = open_run(path)
    with f:
        if "time" not in f or "bit/weight_on_bit" not in f:
            raise RunFileError(f"{path} is not a drillsim run file (no /time or /bit group)")
        t = f["time"][:]
        if t.size == 0:
            raise RunFileError(f"{path} holds no samples")
        t_end = float(t[-1])
        phases = run_phases(f, t_end)
        chosen = None
        if phase is not None:
            chosen = find_phase(phases, phase, path)
            t0, t1 = phase_window(chosen, t_end)
        else:
            t0 = 0.5 * t_end if start is None else float(start)
            t1 = t_end if end is None else float(end)
        result = _window(f, path, t, t0, t1)
        if chosen is not None:
            result["phase"] = chosen
        if len(phases) > 1 or "operation/phase" in f:
            per_phase = []
            for entry in phases:
                a, b = phase_window(entry, t_end)
                if a > t_end:
                    break  # the run ended before this phase (interrupted)
                metrics = _window(f, path, t, a, b)
                per_phase.append({**entry, "metrics": metrics})
            result["phases"] = per_phase
    return result


def run_phases(f: h5py.File, t_end: float) -> list[dict]:
    """The phases of the run as its file records them (one phase for a one-mode run)."""
    params = json.loads(f.attrs.get("resolved_parameters", "{}"))
    program = params.get("program")
    if program:
        return program
    return [{"number": 1, "name": params.get("mode", "run"), "mode": params.get("mode"),
             "start": 0.0, "end": t_end}]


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
        diff = f[simulated][:][sel] - f[f"field/{name}"][:][sel]
        diff = diff[np.isfinite(diff)]
        out[f"{name}_residual_rms"] = float(np.sqrt(np.mean(diff ** 2))) if diff.size else None
        out[f"{name}_residual_mean"] = float(np.mean(diff)) if diff.size else None
    return out


def _window(f: h5py.File, path: Path, t: np.ndarray, t0: float, t1: float) -> dict:
    """The metrics of the samples with t0 <= t <= t1."""
    t_end = float(t[-1])
    sel = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    if not sel.any():
        raise RunFileError(f"--from {t0} is after the end of the run ({t_end:.3f} s)")

    def get(name):
        return f[name][:][sel]

    wob = get("bit/weight_on_bit")
    tob = get("bit/torque_on_bit")
    omega = get("bit/angular_velocity")
    rop = get("bit/rate_of_penetration")
    contact = get("bit/in_contact")
    hookload = get("surface/hookload")
    torque = get("surface/torque")
    params = json.loads(f.attrs.get("resolved_parameters", "{}"))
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
        "to": min(t1, t_end),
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
    }
    result.update(_residuals(f, sel))
    return result
