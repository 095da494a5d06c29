#!/usr/bin/env python
"""Where the fixed step's drift with dt comes from, and how it compares with the error
of the mesh (issue 16); writes docs/verification/step_drift.md.

docs/verification/agitator_step.md measured that the drilling statistics of the lumped
30 m horizontal well drift with dt (standard deviations of bit speed and hookload 5-6 %
at 1.67 ms against 0.25 ms). This script takes the plan apart to find which sub-model
carries that drift: the same runs (40 s, statistics over the last 20 s, fixed step at
a given dt, against 0.25 ms on the same mesh) with the wall friction, the agitator and
the mud motor switched off one by one, drilling and rotating off bottom. Then it puts
the drift beside the error of the mesh itself: the agitator's wave alone (off bottom,
no wall friction, no motor) on the lumped 30 m mesh at dt from 0.25 to 5 ms against a
3 m mesh at its default step, and the same with the damping made mesh-consistent
(`simulation.material_damping_length`); last, the full drilling case on the lumped 30 m
and 10 m meshes against a 3 m mesh, with either damping.

Usage:  python scripts/step_drift_sources.py [--out docs/verification/step_drift.md]
(about 5 minutes on one core)
"""

from __future__ import annotations

import argparse
import platform
import tempfile
from pathlib import Path

import h5py
import numpy as np

from agitator_step_accuracy import DURATION, HORIZONTAL, ROOT, WINDOW  # the same runs
from drillsim import simulation
from drillsim.config.loader import load_plan

REFERENCE_DT = 0.25e-3
STEPS = (1.0e-3, 1.6666666666666667e-3, 2.5e-3)
CHANNELS = {
    "WOB": "bit/weight_on_bit",
    "bit speed": "bit/angular_velocity",
    "hookload": "surface/hookload",
    "surface torque": "surface/torque",
}
NO_FRICTION = [f"wellbore.{k}.friction.{kind}=0" for k in (0, 1) for kind in ("static", "kinetic")]
NO_AGITATOR = ["string.3.force_amplitude=0"]
NO_MOTOR = ["string.6.type=collar"]  # the 8 m motor becomes a collar of the same size
VARIANTS = [
    ("drilling", "the shipped plan", []),
    ("drilling", "no wall friction", NO_FRICTION),
    ("drilling", "no agitator", NO_AGITATOR),
    ("drilling", "no agitator, no wall friction", NO_AGITATOR + NO_FRICTION),
    ("drilling", "no agitator, no wall friction, no motor",
     NO_AGITATOR + NO_FRICTION + NO_MOTOR),
    ("rotating_off_bottom", "no agitator, no wall friction", NO_AGITATOR + NO_FRICTION),
    ("rotating_off_bottom", "agitator only (no wall friction, no motor)",
     NO_FRICTION + NO_MOTOR),
]
L_REF = 30.0  # m: simulation.material_damping_length of the mesh-consistent rows
WAVE_STEPS = (0.25e-3, 1.0e-3, 1.6666666666666667e-3, 2.5e-3, 5.0e-3)
WAVE_CHANNELS = {"hookload": "surface/hookload", "bit speed": "bit/angular_velocity",
                 "surface torque": "surface/torque"}


# the unlumped mesh (each component its own segments) of the 3 m references
UNLUMPED = "simulation.lump_short_components=false"

def statistics(out: Path, overrides: list[str], channels: dict, duration: float,
               window: float) -> tuple[dict, float]:
    """Standard deviation of each channel over the last `window` s; the run's dt."""
    result = simulation.run(load_plan(HORIZONTAL, overrides), out, overwrite=True,
                            duration=duration)
    with h5py.File(out, "r") as f:
        keep = f["time"][()] > duration - window
        return {name: float(np.std(f[path][()][keep])) for name, path in channels.items()}, \
            result.dt


def drift_table(out: Path) -> list[str]:
    head = "| mode | switched off | " + " | ".join(
        f"{name} std at {dt * 1e3:.3g} ms" for dt in STEPS for name in CHANNELS) + " |"
    rows = [head, "|" + "---|" * (2 + len(STEPS) * len(CHANNELS))]
    for mode, label, extra in VARIANTS:
        base = [f"operation.mode={mode}", "simulation.lump_short_components=true"] + extra
        ref, _ = statistics(out, base + [f"simulation.integrator.dt={REFERENCE_DT}"],
                            CHANNELS, DURATION, WINDOW)
        cells = []
        for dt in STEPS:
            got, _ = statistics(out, base + [f"simulation.integrator.dt={dt}"], CHANNELS,
                                DURATION, WINDOW)
            for name in CHANNELS:
                cells.append(f"{100 * (got[name] / ref[name] - 1):+.1f} %"
                             if ref[name] > 1e-9 else "n/a")
        rows.append(f"| {mode} | {label} | " + " | ".join(cells) + " |")
        print(rows[-1], flush=True)
    return rows


def slow_mode(out: Path) -> str:
    """The bit-speed fluctuation of the motor case (drilling, no agitator, no wall
    friction) at the reference dt: its spectral peak, and the rotor's share."""
    overrides = ["operation.mode=drilling", "simulation.lump_short_components=true",
                 f"simulation.integrator.dt={REFERENCE_DT}"] + NO_AGITATOR + NO_FRICTION
    simulation.run(load_plan(HORIZONTAL, overrides), out, overwrite=True, duration=DURATION)
    with h5py.File(out, "r") as f:
        t = f["time"][()]
        keep = t > DURATION - WINDOW
        speed = f["bit/angular_velocity"][()][keep]
        relative = f["motor/rotor_relative_speed"][()][keep]
    spectrum = np.abs(np.fft.rfft(speed - speed.mean()))
    frequency = np.fft.rfftfreq(speed.size, t[1] - t[0])
    peak = frequency[1 + int(np.argmax(spectrum[1:]))]
    return (f"Drilling without agitator and wall friction, at {REFERENCE_DT * 1e3:.3g} ms: the "
            f"bit-speed spectrum peaks at {peak:.2g} Hz; bit-speed std {np.std(speed):.3g} "
            f"rad/s, of which the rotor's speed relative to the housing {np.std(relative):.2g} "
            "rad/s.")


def wave_table(out: Path, extra: tuple = ()) -> list[str]:
    base = ["operation.mode=rotating_off_bottom"] + NO_FRICTION + NO_MOTOR + list(extra)
    ref, ref_dt = statistics(out, base + ["simulation.segment_length=3", UNLUMPED],
                             WAVE_CHANNELS, 30.0, 20.0)
    rows = ["| mesh | dt (ms) | " + " | ".join(f"{n} std" for n in WAVE_CHANNELS) + " |",
            "|" + "---|" * (2 + len(WAVE_CHANNELS)),
            f"| 3 m (the reference) | {ref_dt * 1e3:.3g} | "
            + " | ".join(f"{ref[n]:.4g}" for n in WAVE_CHANNELS) + " |"]
    for dt in WAVE_STEPS:
        got, used = statistics(out, base + ["simulation.lump_short_components=true",
                                            f"simulation.integrator.dt={dt}"],
                               WAVE_CHANNELS, 30.0, 20.0)
        rows.append(f"| 30 m lumped | {used * 1e3:.3g} | " + " | ".join(
            f"{got[n]:.4g} ({100 * (got[n] / ref[n] - 1):+.1f} %)" for n in WAVE_CHANNELS)
            + " |")
        print(rows[-1], flush=True)
    return rows


FINDINGS = """\
## Findings

- **The drift is not the friction element's.** With the wall friction off, the
  drilling statistics drift as much (hookload std +6.9 % at 1.67 ms) as with it.
- **Bit speed: the mud motor with the bit.** Drilling without agitator and wall
  friction, the bit-speed standard deviation drifts +10.8 % at 1.67 ms and +17.5 % at
  2.5 ms, in proportion to dt (first order); with the motor replaced by a collar of the
  same size it drifts 0.2 %, and rotating off bottom (motor, no bit contact) 0.2 %. The
  fluctuation is the string's slow torsional motion (its spectrum peaks at about 0.25 Hz,
  the rotor's speed relative to the housing varies 17 times less: the line under the
  first table), driven through the motor by the
  bit torque that the autodriller's WOB (0.1 Hz) modulates: a slow, lightly damped
  loop whose amplitude the one-step lags of the explicit scheme (the housing explicit
  against the rotor, the rock face at the previous step's ROP) shift at first order.
  Making the housing implicit against the rotor, as the implicit scheme does, was
  tried (a patch of drillsim.kernels.step, not kept): the motor-only drift stayed at
  +10.3 %, so it is not that coupling alone.
- **Hookload: the agitator's wave.** With only the agitator on (off bottom, no wall
  friction, no motor) the hookload std drifts +5.6 % at 1.67 ms and +10.8 % at 2.5 ms.
  The 12.8 Hz wave sits near the string's 15th axial mode (the modes are 0.9 Hz
  apart); the step shifts the modes' frequencies (symplectic Euler raises a mode by about (omega h)^2 / 24) and the
  response near a lightly damped resonance follows.
- **The mesh, not the step, sets the accuracy of a coarse mesh.** Against the 3 m mesh
  the lumped 30 m mesh carries 13 % of the agitator's hookload fluctuation at any dt
  (-87 % at 0.25 ms, -83 % at 5 ms: a longer step is, if anything, closer to the fine
  mesh, time and space dispersion partly cancelling). The cause is the material
  damper, c = 2 zeta sqrt(k m) on each spring (MODEL.md 3.2): for a uniform chain that
  c does not depend on the segment length, so the viscosity it stands for, c L / A,
  grows with L, and the lowest modes get a damping ratio of about zeta pi L / (2 L_string)
  (5e-4 at 30 m for zeta = 0.03), not the 2-5 % on the lowest modes MODEL.md intends.
  A 30 m mesh damps the travelling wave ten times more than a 3 m mesh. No time step
  brings a 30 m mesh within the issue's 1 % of a fine mesh.
- **With the damping made mesh-consistent** (`simulation.material_damping_length`,
  opt-in: each damper scaled by L_ref / L) the two meshes carry the same viscosity and
  the 30 m mesh's hookload fluctuation comes within about 20 % of the 3 m mesh's at the
  default 1.67 ms (from -87 %), closer still at a longer step (time and space dispersion
  cancelling): what is left is the 30 m mesh's resolution of a 400 m wave (13 segments
  per wavelength). The lowest modes' damping ratio is then about 5e-4 on any mesh (the
  string's first axial mode, tests/verification/test_material_damping.py; the
  per-spring damper gives that on the 30 m mesh only), not the 2-5 % MODEL.md 3.2 has
  in mind: a calibration on field data would set zeta and L_ref.
  In the full drilling case (last table) the 10 m lumped mesh then comes within
  1.2-2.7 % of the 3 m mesh in every standard deviation (-10 to -21 % with the per-spring
  damper, the surface torque's -0.4 % aside) and the 30 m lumped mesh within 12-17 % (-31 to -64 %); the means are within
  0.4 % (ROP; 1.2 % at 30 m) either way.
  The default stays MODEL.md's per-spring damper (every result unchanged); making the
  mesh-consistent damping the default, and calibrating it, is a change of every result
  left for its own issue.
- **For the step cap** (`stability.STEPS_PER_AGITATOR_PERIOD = 40`) this means the cap
  holds the same-mesh drift to about 5 %; it does not buy accuracy against the fine
  mesh. It stays, so that results do not depend on a choice made for speed, until the
  damping is mesh-consistent.
"""


MESH_CHANNELS = {
    "WOB": "bit/weight_on_bit",
    "bit speed": "bit/angular_velocity",
    "hookload": "surface/hookload",
    "surface torque": "surface/torque",
    "ROP": "bit/rate_of_penetration",
}


def mesh_table(out: Path) -> list[str]:
    """Drilling (the shipped plan, full physics) at the default step: the lumped 30 m and
    10 m meshes against a 3 m mesh, with the per-spring damper and with the damping of
    30 m segments on every mesh; mean and std deviations in % of the 3 m mesh."""
    head = "| damping | mesh | " + " | ".join(f"{n} mean | std" for n in MESH_CHANNELS) + " |"
    rows = [head, "|---|---|" + "---|---|" * len(MESH_CHANNELS)]
    for label, extra in (("per spring (MODEL.md 3.2)", []),
                         (f"material_damping_length {L_REF:g} m",
                          [f"simulation.material_damping_length={L_REF}"])):
        def stats(overrides):
            result = simulation.run(load_plan(HORIZONTAL, ["operation.mode=drilling"]
                                              + overrides + extra), out, overwrite=True,
                                    duration=DURATION)
            with h5py.File(out, "r") as f:
                keep = f["time"][()] > DURATION - WINDOW
                return {n: (float(np.mean(f[c][()][keep])), float(np.std(f[c][()][keep])))
                        for n, c in MESH_CHANNELS.items()}, result.dt
        # the reference: every component on segments of its own (the mesh the committed
        # tables were measured on; lumped is the default since then)
        ref, ref_dt = stats(["simulation.segment_length=3", UNLUMPED])
        rows.append(f"| {label} | 3 m ({ref_dt * 1e3:.3g} ms) | " + " | ".join(
            f"{m:.4g} | {sd:.4g}" for m, sd in ref.values()) + " |")
        for seg in (30, 10):
            got, dt = stats([f"simulation.segment_length={seg}",
                             "simulation.lump_short_components=true"])
            rows.append(f"| {label} | {seg} m lumped ({dt * 1e3:.3g} ms) | " + " | ".join(
                f"{100 * (got[n][0] / ref[n][0] - 1):+.2f} % | "
                f"{100 * (got[n][1] / ref[n][1] - 1):+.1f} %" for n in MESH_CHANNELS) + " |")
            print(rows[-1], flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path,
                        default=ROOT / "docs" / "verification" / "step_drift.md")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "drift.h5"
        drift = drift_table(out)
        slow = slow_mode(out)
        wave = wave_table(out)
        consistent = wave_table(out, (f"simulation.material_damping_length={L_REF}",))
        meshes = mesh_table(out)
    machine = f"{platform.machine()}, Python {platform.python_version()}"
    text = "\n".join([
        "# Where the fixed step's drift with dt comes from",
        "",
        "Issue 16. Written by `python scripts/step_drift_sources.py` (its docstring says what "
        f"it runs; {machine}). The horizontal well, lumped 30 m mesh, fixed step; 40 s "
        "simulated, standard deviations over the last 20 s, in % of the same run at "
        "0.25 ms on the same mesh. Drilling is not chaotic here (agitator_step.md: the "
        "rounding floor is 0.0-0.2 %).",
        "",
        FINDINGS,
        "## Drift of the standard deviations with dt, sub-model by sub-model",
        "",
        *drift,
        "",
        slow,
        "",
        "## The agitator's wave: the step against the mesh",
        "",
        "Off bottom, no wall friction, the motor a collar; 30 s simulated, statistics over "
        "the last 20 s. Absolute standard deviations (N, rad/s, N m) and, in brackets, the "
        "deviation from the 3 m mesh.",
        "",
        *wave,
        "",
        f"The same with `simulation.material_damping_length: {L_REF:g} m` on both meshes "
        "(each damper scaled by L_ref / L, so both carry the damping of 30 m segments; "
        "tests/verification/test_material_damping.py):",
        "",
        *consistent,
        "",
        "## Drilling: coarse meshes against a 3 m mesh",
        "",
        "The shipped plan drilling (motor, agitator, wall friction, autodriller) at the "
        f"default step, {DURATION:g} s, statistics over the last {WINDOW:g} s; the 3 m row "
        "gives the reference values (N, rad/s, N, N m, m/s), the others their deviation.",
        "",
        *meshes,
        "",
    ])
    args.out.write_text(text)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
