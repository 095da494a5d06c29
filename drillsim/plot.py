"""The standard figure of a run (PRODUCT.md `drillsim plot`)."""

from __future__ import annotations

from pathlib import Path

from drillsim.errors import OutputError
from drillsim.summary import RunFileError, open_run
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
    fig = plt.figure(figsize=(12, 9), constrained_layout=True)
    grid = fig.add_gridspec(4, 2)
    for k, (values, label) in enumerate(data):
        ax = fig.add_subplot(grid[k // 2, k % 2])
        ax.plot(t, values, lw=0.8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if k >= 4:
            ax.set_xlabel("time (s)")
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
    try:
        fig.savefig(output, dpi=110)
    except OSError as exc:  # a read-only folder, a full disk
        raise OutputError(f"cannot write {output}: {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
    return output
