"""The standard figure of a run (PRODUCT.md `drillsim plot`)."""

from __future__ import annotations

from pathlib import Path

from drillsim.summary import RunFileError, open_run, run_phases
from drillsim.units import RAD_S_TO_RPM


def plot_run(path: Path | str, output: Path | str) -> Path:
    """Bit speed, WOB, TOB, hookload, surface torque, ROP against time; axial force and
    torque along the string at the last sample. Writes a PNG (or any matplotlib format)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    f = open_run(path)
    with f:
        if "time" not in f or "string/md" not in f:
            raise RunFileError(f"{path} is not a drillsim run file (no /time or /string/md)")
        t = f["time"][:]
        if t.size == 0:
            raise RunFileError(f"{path} holds no samples")
        series = [
            ("bit/angular_velocity", RAD_S_TO_RPM, "bit speed (rpm)"),
            ("bit/weight_on_bit", 1e-3, "WOB (kN)"),
            ("bit/torque_on_bit", 1e-3, "TOB (kN m)"),
            ("surface/hookload", 1e-3, "hookload (kN)"),
            ("surface/torque", 1e-3, "surface torque (kN m)"),
            ("bit/rate_of_penetration", 3600.0, "ROP (m/h)"),
        ]
        md = f["string/md"][:]
        axial = f["string/axial_force"][-1, :] * 1e-3
        torque = f["string/torque"][-1, :] * 1e-3
        name = path.stem
        complete = bool(f.attrs.get("complete", False))
        data = [(f[s][:] * k, label) for s, k, label in series]
        phases = run_phases(f, float(t[-1])) if "operation/phase" in f else []
    fig = plt.figure(figsize=(12, 9), constrained_layout=True)
    grid = fig.add_gridspec(4, 2)
    for k, (values, label) in enumerate(data):
        ax = fig.add_subplot(grid[k // 2, k % 2])
        ax.plot(t, values, lw=0.8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if k >= 4:
            ax.set_xlabel("time (s)")
        _shade_phases(ax, phases, float(t[-1]), label=k < 2)
    ax = fig.add_subplot(grid[3, 0])
    ax.plot(md, axial, lw=1.0)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("measured depth (m)")
    ax.set_ylabel(f"axial force at t = {t[-1]:.2f} s (kN)")
    ax.grid(alpha=0.3)
    ax = fig.add_subplot(grid[3, 1])
    ax.plot(md, torque, lw=1.0, color="C1")
    ax.set_xlabel("measured depth (m)")
    ax.set_ylabel(f"torque at t = {t[-1]:.2f} s (kN m)")
    ax.grid(alpha=0.3)
    fig.suptitle(f"{name}" + ("" if complete else "  (incomplete run)"))
    output = Path(output)
    fig.savefig(output, dpi=110)
    plt.close(fig)
    return output


def _shade_phases(ax, phases: list[dict], t_end: float, label: bool) -> None:
    """Shade every other phase of a program and, on the top axes, name each phase."""
    for k, phase in enumerate(phases):
        start, end = float(phase["start"]), min(float(phase["end"]), t_end)
        if start >= t_end:
            break
        if k % 2 == 1:
            ax.axvspan(start, end, color="0.9", zorder=0, lw=0)
        if label:
            ax.text(0.5 * (start + end), 1.0, str(phase["name"]),
                    transform=ax.get_xaxis_transform(), ha="center", va="bottom", fontsize=7,
                    clip_on=False)
