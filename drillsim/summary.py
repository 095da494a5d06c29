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


def summarize(path: Path | str, start: float | None = None) -> dict:
    """Metrics over [start, end] (default: the last half of the run), SI units."""
    path = Path(path)
    f = open_run(path)
    with f:
        if "time" not in f or "bit/weight_on_bit" not in f:
            raise RunFileError(f"{path} is not a drillsim run file (no /time or /bit group)")
        t = f["time"][:]
        if t.size == 0:
            raise RunFileError(f"{path} holds no samples")
        t_end = float(t[-1])
        # the second half of the file's span (a continued run starts at its initial time)
        t0 = (float(t[0]) + 0.5 * (t_end - float(t[0]))) if start is None else float(start)
        sel = t >= t0 - 1e-12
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
            "to": t_end,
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
    return result
