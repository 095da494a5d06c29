"""The standard figure of a run (PRODUCT.md `drillsim plot`).

One figure: the bit and surface channels against time over a window, each drawn thin
with its running mean on top (an agitator or a stick-slip cycle no longer fills a panel
as a solid band) and its set point as a dashed line where the run has one; a channel
that is zero over the whole window (WOB, TOB, ROP of a run off bottom) gets no panel;
below them the axial force and torque along the string, as the envelope (min to max
over the window at each depth) with the mean and the last sample. The title names the
well, the mode and the set points, read from the run file.

`make_figure` builds it (the tests read its axes, titles and line labels);
`plot_run` writes it. `TIME_AXES_HOOKS` are called with the time panels and the window
after they are drawn: the place for decorations such as the phases of a program.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drillsim.errors import OutputError
from drillsim.summary import RunFileError, open_run, run_phases
from drillsim.units import RAD_S_TO_RPM

# (dataset, factor to the plotted unit, axis label, set point key of SetPoints)
TIME_CHANNELS = (
    ("bit/angular_velocity", RAD_S_TO_RPM, "bit speed (rpm)", "surface_rpm"),
    ("bit/weight_on_bit", 1e-3, "WOB (kN)", "wob_setpoint_kn"),
    ("bit/torque_on_bit", 1e-3, "TOB (kN m)", None),
    ("surface/hookload", 1e-3, "hookload (kN)", None),
    ("surface/torque", 1e-3, "surface torque (kN m)", None),
    ("bit/rate_of_penetration", 3600.0, "ROP (m/h)", None),
)
EMPTY = 1e-9  # a channel whose largest magnitude (plotted unit) is below this is empty
MEAN_SPAN = 1.0  # s: the running mean's window (mean_span)
GPM_PER_M3_S = 60.0 / 3.785411784e-3  # gpm per m3/s: 1 US gal = 3.785411784 L

# a decoration of the time panels: hook(axes, (t_start, t_end), run_file)
TimeAxesHook = Callable[[list, tuple[float, float], Path], None]


@dataclass
class SetPoints:
    """What the run was asked to do, from its resolved parameters (plan units)."""

    mode: str = "unknown mode"
    surface_rpm: float | None = None
    wob_setpoint_kn: float | None = None  # surface WOB the autodriller holds
    flow_gpm: float | None = None
    trip_speed: float | None = None  # m/s
    agitator_hz: float = 0.0  # the agitator's frequency, 0 without one

    def text(self) -> str:
        parts = [self.mode.replace("_", " ")]
        if self.surface_rpm is not None:
            parts.append(f"{self.surface_rpm:g} rpm")
        if self.wob_setpoint_kn is not None:
            parts.append(f"WOB set point {self.wob_setpoint_kn:g} kN")
        if self.trip_speed is not None:
            parts.append(f"trip speed {self.trip_speed:g} m/s")
        if self.flow_gpm:
            parts.append(f"flow {self.flow_gpm:.0f} gpm")
        return ", ".join(parts)


@dataclass
class RunWindow:
    """The samples of a run file in [start, end] that the figure draws."""

    path: Path
    well: str
    set_points: SetPoints
    complete: bool
    start: float
    end: float
    time: np.ndarray
    channels: list[tuple[str, np.ndarray, str | None]] = field(default_factory=list)
    md: np.ndarray | None = None
    string_time: np.ndarray | None = None
    axial_force: np.ndarray | None = None  # (samples in window, nodes), kN
    torque: np.ndarray | None = None  # kN m


def _set_points(f) -> SetPoints:
    try:
        resolved = json.loads(f.attrs.get("resolved_parameters", "{}"))
    except (TypeError, ValueError):
        return SetPoints()
    scalars = resolved.get("scalars", {})
    mode = str(resolved.get("mode", "unknown mode"))
    if resolved.get("program"):  # set points change by phase: named by the shading
        return SetPoints(mode=f"program of {len(resolved['program'])} phases")
    points = SetPoints(mode=mode)
    if "SP_OMEGA_SET" in scalars and mode != "sliding":
        points.surface_rpm = round(scalars["SP_OMEGA_SET"] * RAD_S_TO_RPM, 6)
    if mode in ("drilling", "sliding") and "SP_WOB_SET" in scalars:
        points.wob_setpoint_kn = round(scalars["SP_WOB_SET"] * 1e-3, 6)
    if mode in ("pick_up", "slack_off") and "SP_BLOCK_SPEED" in scalars:
        points.trip_speed = round(abs(scalars["SP_BLOCK_SPEED"]), 6)
    if "SP_FLOW" in scalars:
        points.flow_gpm = scalars["SP_FLOW"] * GPM_PER_M3_S
    if int(resolved.get("agitator_node", -1)) >= 0:
        points.agitator_hz = float(scalars.get("SP_AG_FREQ", 0.0))
    return points


def mean_span(window: float, agitator_hz: float) -> float:
    """The running mean's window, s: MEAN_SPAN, at most a tenth of the plotted window,
    and with an agitator a whole number of its periods (so its sine averages out)."""
    span = min(MEAN_SPAN, max(window, 1e-9) / 10.0)
    if agitator_hz > 0:
        span = max(1, round(span * agitator_hz)) / agitator_hz
    return span


def _well_name(f, path: Path) -> str:
    import yaml

    try:
        plan = yaml.safe_load(f.attrs.get("config_yaml", "")) or {}
        return str(plan.get("name") or path.stem)
    except Exception:  # noqa: BLE001 - a damaged attribute: the file name will do
        return path.stem


def _string_time(f, n_rows: int, time: np.ndarray) -> np.ndarray:
    """The times of the along-string rows: /string/time when the file has a coarser
    string axis, else the run's /time (one row per sample)."""
    for name in ("string/time", "string/string_time"):
        if name in f and f[name].shape == (n_rows,):
            return f[name][:]
    if n_rows == time.size:
        return time
    return np.linspace(time[0], time[-1], n_rows)


def read_window(path: Path | str, start: float | None = None,
                end: float | None = None) -> RunWindow:
    """The run's samples in [start, end] (default: the whole run). RunFileError (exit
    code 2) for a file that is not a run, or a window with no samples."""
    path = Path(path)
    f = open_run(path)
    with f:
        if "time" not in f or "string/md" not in f:
            raise RunFileError(f"{path} is not a drillsim run file (no /time or /string/md)")
        t = f["time"][:]
        if t.size == 0:
            raise RunFileError(f"{path} holds no samples")
        t0 = float(t[0]) if start is None else float(start)
        t1 = float(t[-1]) if end is None else float(end)
        if start is not None and t0 > t[-1]:
            raise RunFileError(f"--from {t0:g} s is after the end of the run ({t[-1]:g} s)")
        if t1 < t0:
            raise RunFileError(f"--from {t0:g} s is after --to {t1:g} s")
        sel = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
        if not sel.any():
            raise RunFileError(f"no samples between {t0:g} s and {t1:g} s: the run holds "
                               f"{t[0]:g} - {t[-1]:g} s")
        run = RunWindow(path, _well_name(f, path), _set_points(f),
                        bool(f.attrs.get("complete", False)), t0, t1, t[sel])
        for name, factor, label, key in TIME_CHANNELS:
            if name in f and f[name].shape == t.shape:
                run.channels.append((label, f[name][:][sel] * factor, key))
        run.md = f["string/md"][:]
        if "string/axial_force" in f and "string/torque" in f:
            rows = f["string/axial_force"].shape[0]
            ts = _string_time(f, rows, t)
            keep = np.flatnonzero((ts >= t0 - 1e-12) & (ts <= t1 + 1e-12))
            if keep.size == 0:  # a window shorter than the string interval: the nearest row
                keep = np.array([int(np.argmin(np.abs(ts - 0.5 * (t0 + t1))))])
            run.string_time = ts[keep]
            run.axial_force = f["string/axial_force"][keep[0]:keep[-1] + 1, :] * 1e-3
            run.torque = f["string/torque"][keep[0]:keep[-1] + 1, :] * 1e-3
    return run


def running_mean(t: np.ndarray, values: np.ndarray, span: float) -> np.ndarray:
    """Centred moving average over `span` seconds; NaN within half a span of the ends
    (unless no sample has a whole window: then the ends average fewer samples)."""
    if t.size < 3:
        return values.copy()
    dt = float(np.median(np.diff(t)))
    half = max(1, round(0.5 * span / dt)) if dt > 0 else 1
    # mean_i = (S_{i+h+1} - S_{i-h}) / (count), S the cumulative sum with S_0 = 0
    total = np.concatenate([[0.0], np.cumsum(values, dtype=float)])
    idx = np.arange(values.size)
    lo = np.clip(idx - half, 0, values.size)
    hi = np.clip(idx + half + 1, 0, values.size)
    mean = (total[hi] - total[lo]) / (hi - lo)
    whole = (idx - half >= 0) & (idx + half + 1 <= values.size)
    if whole.any():  # not drawn where the window is cut by the ends (it would wiggle)
        mean[~whole] = np.nan
    return mean


def is_empty(values: np.ndarray) -> bool:
    return not np.any(np.abs(values) > EMPTY)


def shade_phases(axes: list, window: tuple[float, float], run_file: Path) -> None:
    """The phases of a program (operation.program, operation.replay) behind the time
    panels: every other phase shaded, each named above the top row (a one-mode run has
    no /operation/phase and is left as it is)."""
    f = open_run(Path(run_file))
    with f:
        if "operation/phase" not in f:
            return
        params = json.loads(f.attrs.get("resolved_parameters", "{}"))
        t = f["time"]
        phases = run_phases(f, params, float(t[0]), float(t[-1]))
    t0, t1 = window
    for k, phase in enumerate(phases):
        start, end = max(float(phase["start"]), t0), min(float(phase["end"]), t1)
        if start >= end:
            continue
        for row, ax in enumerate(axes):
            if k % 2 == 1:
                ax.axvspan(start, end, color="0.9", zorder=0, lw=0)
            if row < 2:  # the top row names them
                ax.text(0.5 * (start + end), 1.0, str(phase["name"]),
                        transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                        fontsize=7, clip_on=False)


TIME_AXES_HOOKS: list[TimeAxesHook] = [shade_phases]


def make_figure(path: Path | str, start: float | None = None, end: float | None = None):
    """The standard figure of a run over [start, end] (s; default the whole run). A failed
    run's last samples may be non-finite: they are drawn as gaps, without a warning."""
    with np.errstate(invalid="ignore", over="ignore"):
        return _figure(read_window(path, start, end))


def _figure(run: RunWindow):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shown = [c for c in run.channels if not is_empty(c[1])]
    rows = math.ceil(len(shown) / 2)
    fig = plt.figure(figsize=(12, 2.4 * rows + 3.0), constrained_layout=True)
    grid = fig.add_gridspec(rows + 1, 2)
    span = mean_span(run.end - run.start, run.set_points.agitator_hz)
    time_axes = []
    for k, (label, values, key) in enumerate(shown):
        ax = fig.add_subplot(grid[k // 2, k % 2])
        ax.plot(run.time, values, lw=0.5, color="0.65", label="samples")
        ax.plot(run.time, running_mean(run.time, values, span), lw=1.3, color="C0",
                label=f"running mean ({span:.3g} s)")
        target = getattr(run.set_points, key) if key else None
        if target is not None:
            what = "surface set point" if key == "surface_rpm" else "surface WOB set point"
            unit = label.split("(")[-1].rstrip(")")
            ax.axhline(target, color="C3", ls="--", lw=1.0, label=f"{what} {target:g} {unit}")
        ax.set_ylabel(label)
        ax.set_xlim(run.start, run.end)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=7)
        if k >= len(shown) - 2:
            ax.set_xlabel("time (s)")
        time_axes.append(ax)
    for hook in TIME_AXES_HOOKS:
        hook(time_axes, (run.start, run.end), run.path)
    if run.axial_force is not None:
        when = (f"{run.string_time[0]:.2f} - {run.string_time[-1]:.2f} s"
                if run.string_time.size > 1 else f"t = {run.string_time[0]:.2f} s")
        for column, (values, label, color) in enumerate(
                ((run.axial_force, "axial force (kN, tension +)", "C0"),
                 (run.torque, "torque (kN m)", "C1"))):
            ax = fig.add_subplot(grid[rows, column])
            ax.fill_between(run.md, values.min(axis=0), values.max(axis=0), color=color,
                            alpha=0.25, lw=0, label=f"min - max, {when}")
            ax.plot(run.md, values.mean(axis=0), color=color, lw=1.2, label="mean")
            ax.plot(run.md, values[-1], color="k", lw=0.7, ls=":",
                    label=f"at t = {run.string_time[-1]:.2f} s")
            ax.axhline(0.0, color="k", lw=0.4)
            ax.set_xlabel("measured depth (m)")
            ax.set_ylabel(label)
            ax.set_title(f"along the string: {label.split(' (')[0]}", fontsize=9)
            ax.grid(alpha=0.3)
            ax.legend(loc="best", fontsize=7)
    flag = "" if run.complete else "  (INCOMPLETE run)"
    fig.suptitle(f"{run.well}: {run.set_points.text()}{flag}\n"
                 f"{run.path.name}, {run.start:.2f} - {run.end:.2f} s", fontsize=11)
    return fig


def plot_run(path: Path | str, output: Path | str, start: float | None = None,
             end: float | None = None) -> Path:
    """Write the standard figure of a run (PNG, or any matplotlib format)."""
    import matplotlib.pyplot as plt

    fig = make_figure(path, start, end)
    output = Path(output)
    try:
        fig.savefig(output, dpi=110)
    except OSError as exc:  # a read-only folder, a full disk
        raise OutputError(f"cannot write {output}: {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
    return output
