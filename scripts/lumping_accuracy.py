#!/usr/bin/env python
"""Accuracy and step of `simulation.lump_short_components` (issue 16, part 1); writes
docs/verification/lumping.md.

1. Step: nodes, stable limit and the dt a run takes, unlumped and lumped, on the shipped
   plans at 30 m and 10 m segments.
2. Modes: the lowest 10 axial (hook on the drill line, free bit) and torsional (quill
   held, free bit) modes of the horizontal well, 30 m and 10 m unlumped and lumped,
   against the unlumped 2 m mesh.
3. Runs: the horizontal well drilling (motor, agitator, autodriller) and rotating off
   bottom: mean and standard deviation of bit speed, WOB, hookload and surface torque
   over a window after spin-up, 30 m and 10 m unlumped and lumped, against an unlumped
   3 m mesh.
4. SAFETY: the largest stable dt found by bisection on a few plans, against the limit
   drillsim.stability estimates; and the run statistics at dt = 0.9 x the limit against
   the default (SAFETY = 0.5).

Usage:  python scripts/lumping_accuracy.py [--quick] [--out docs/verification/lumping.md]
(--quick: shorter runs and a 6 m reference, for a look; the page is written from the
full run, about 10 minutes on one core.)
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drillsim import simulation  # noqa: E402
from drillsim.config.loader import load_plan  # noqa: E402
from drillsim.modes import chain_frequencies  # noqa: E402
from drillsim.params import bundle_from_loaded  # noqa: E402
from drillsim.solvers.fixed import FixedStepSolver  # noqa: E402
from drillsim.stability import SAFETY, choose_step, model_step_limit  # noqa: E402

HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"
PLANS = {
    "horizontal_well": HORIZONTAL,
    "build_and_hold_well": ROOT / "configs" / "build_and_hold_well.yaml",
    "vertical_well": ROOT / "configs" / "vertical_well.yaml",
}
CHANNELS = {
    "bit speed (rad/s)": "bit/angular_velocity",
    "WOB (kN)": "bit/weight_on_bit",
    "hookload (kN)": "surface/hookload",
    "surface torque (kN m)": "surface/torque",
}
SCALE = {"bit/angular_velocity": 1.0, "bit/weight_on_bit": 1e-3, "surface/hookload": 1e-3,
         "surface/torque": 1e-3}
N_MODES = 10


def lump_flag(lump: bool) -> str:
    return f"simulation.lump_short_components={'true' if lump else 'false'}"


def loaded_plan(path: Path, seg: float, lump: bool, *more: str):
    return load_plan(path, [f"simulation.segment_length={seg}", lump_flag(lump), *more])


def modes(seg: float, lump: bool) -> tuple[np.ndarray, np.ndarray]:
    """Lowest N_MODES axial and torsional frequencies (Hz) of the horizontal well: the
    axial chain hangs from the hook on the drill line (as in drillsim.stability), the
    torsional one from the held quill; the bit end is free."""
    loaded = loaded_plan(HORIZONTAL, seg, lump)
    bundle, _ = bundle_from_loaded(loaded)
    rig = loaded.plan.rig
    axial = chain_frequencies(np.concatenate([[rig.hook_mass], bundle.mass]),
                              np.concatenate([[rig.drill_line_stiffness], bundle.k_axial]),
                              N_MODES)
    torsional = chain_frequencies(bundle.inertia, bundle.k_torsion, N_MODES)
    return axial, torsional


def step_of(path: Path, seg: float, lump: bool, mode: str | None = None) -> dict:
    """Nodes, stable limit, default dt and the dt a run takes (agitator cap included)."""
    more = [f"operation.mode={mode}"] if mode else []
    loaded = loaded_plan(path, seg, lump, *more)
    model = simulation.prepare(loaded)
    solver, limit = simulation.make_solver(model)
    dt = solver.dt
    return {"nodes": model.n, "stable": limit.stable_time_step, "default": limit.default_dt,
            "dt": dt}


def run_statistics(mode: str, seg: float, lump: bool, duration: float, window: float,
                   *more: str) -> dict:
    """{dataset: (mean, std)} over the last `window` seconds of a run, and the run's dt."""
    loaded = loaded_plan(HORIZONTAL, seg, lump, f"operation.mode={mode}",
                         f"simulation.duration={duration}", *more)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run.h5"
        result = simulation.run(loaded, out, overwrite=True)
        with h5py.File(out, "r") as f:
            time = f["time"][:]
            keep = time > duration - window - 1e-9
            stats = {name: (float(np.mean(f[name][:][keep])), float(np.std(f[name][:][keep])))
                     for name in CHANNELS.values()}
    stats["dt"] = result.dt
    stats["nodes"] = result.n_nodes
    return stats


def is_stable(path: Path, seg: float, lump: bool, dt: float, duration: float) -> bool:
    """A run at exactly dt (one step per sample, force) stays finite for `duration` and
    its mechanical energy does not grow past 100 x its largest value in the first
    quarter (an unstable chain mode grows exponentially)."""
    loaded = loaded_plan(path, seg, lump, "operation.mode=drilling"
                         if path == HORIZONTAL else "operation.mode=rotating_off_bottom")
    model = simulation.prepare(loaded)
    solver = FixedStepSolver(model, dt, 1)
    n_total = int(duration / dt)
    chunk = max(1, n_total // 8)
    energies = []
    done = 0
    while done < n_total:
        result = solver.run_chunk(min(chunk, n_total - done))
        if result.status != 0:
            return False
        done += len(result.time)
        energies.append(float(np.max(np.abs(result.energy[:, -1]))))
    early = max(energies[:2])
    return math.isfinite(energies[-1]) and energies[-1] < 100.0 * max(early, 1.0)


def largest_stable_dt(path: Path, seg: float, lump: bool, duration: float,
                      iterations: int) -> tuple[float, float]:
    """(largest stable dt by bisection, the estimated limit), s."""
    limit = model_step_limit(simulation.prepare(loaded_plan(path, seg, lump))).stable_time_step
    lo, hi = 0.5 * limit, 2.0 * limit
    if not is_stable(path, seg, lump, lo, duration):
        return float("nan"), limit
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if is_stable(path, seg, lump, mid, duration):
            lo = mid
        else:
            hi = mid
    return lo, limit


def pct(a: float, b: float) -> str:
    return f"{100.0 * (a / b - 1.0):+.2f}" if b != 0 else "n/a"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "verification" / "lumping.md")
    args = parser.parse_args()
    duration, window = (20.0, 10.0) if args.quick else (40.0, 20.0)
    fine_modes_seg, fine_run_seg = (6.0, 6.0) if args.quick else (2.0, 3.0)
    lines: list[str] = []
    out = lines.append

    # ---- 1. step
    out("## 1. Step\n")
    out("| plan | segments | lumped | nodes | stable limit (ms) | SAFETY x limit (ms) "
        "| dt of a run (ms) |")
    out("|---|---|---|---|---|---|---|")
    for name, path in PLANS.items():
        for seg in (30.0, 10.0):
            for lump in (False, True):
                s = step_of(path, seg, lump)
                out(f"| {name} | {seg:g} m | {'yes' if lump else 'no'} | {s['nodes']} | "
                    f"{1e3 * s['stable']:.3f} | {1e3 * s['default']:.3f} | {1e3 * s['dt']:.3f} |")
        print(f"step: {name} done", flush=True)

    # ---- 2. modes
    ref_ax, ref_t = modes(fine_modes_seg, False)
    out(f"\n## 2. Lowest {N_MODES} modes of the horizontal well against the unlumped "
        f"{fine_modes_seg:g} m mesh\n")
    out(f"Reference (Hz): axial {', '.join(f'{f:.4f}' for f in ref_ax)}; "
        f"torsional {', '.join(f'{f:.4f}' for f in ref_t)}.\n")
    out("| mesh | axial: error of each mode (%) | max | torsional: error of each mode (%) "
        "| max |")
    out("|---|---|---|---|---|")
    mode_rows = {}
    for seg in (30.0, 10.0):
        for lump in (False, True):
            ax, t = modes(seg, lump)
            mode_rows[(seg, lump)] = (ax, t)
            e_ax = 100.0 * (ax / ref_ax - 1.0)
            e_t = 100.0 * (t / ref_t - 1.0)
            out(f"| {seg:g} m {'lumped' if lump else 'unlumped'} | "
                f"{' '.join(f'{e:+.3f}' for e in e_ax)} | {np.max(np.abs(e_ax)):.3f} | "
                f"{' '.join(f'{e:+.3f}' for e in e_t)} | {np.max(np.abs(e_t)):.3f} |")
    out("")
    for seg in (30.0, 10.0):
        (ax0, t0), (ax1, t1) = mode_rows[(seg, False)], mode_rows[(seg, True)]
        out(f"- {seg:g} m, lumped against unlumped (the cost of the lumping alone): axial "
            f"max {np.max(np.abs(100 * (ax1 / ax0 - 1))):.3f} %, torsional max "
            f"{np.max(np.abs(100 * (t1 / t0 - 1))):.3f} %.")
    print("modes done", flush=True)

    # ---- 3. runs
    out(f"\n## 3. Runs of the horizontal well against the unlumped {fine_run_seg:g} m mesh\n")
    out(f"{duration:g} s simulated; mean and standard deviation over the last {window:g} s "
        "(after the spin-up and the autodriller's approach). Deviation in % of the "
        "reference's value.\n")
    for mode in ("drilling", "rotating_off_bottom"):
        ref = run_statistics(mode, fine_run_seg, False, duration, window)
        out(f"### {mode}\n")
        out("| mesh | nodes | dt (ms) | " + " | ".join(
            f"{label} mean | std" for label in CHANNELS) + " |")
        out("|---|---|---|" + "---|---|" * len(CHANNELS))

        def row(label: str, s: dict, base: dict | None) -> str:
            cells = []
            for name in CHANNELS.values():
                mean, std = s[name]
                k = SCALE[name]
                if base is None:
                    cells.append(f"{k * mean:.4g} | {k * std:.4g}")
                else:
                    cells.append(f"{k * mean:.4g} ({pct(mean, base[name][0])}) | "
                                 f"{k * std:.4g} ({pct(std, base[name][1])})")
            return f"| {label} | {s['nodes']} | {1e3 * s['dt']:.3f} | " + " | ".join(cells) + " |"

        out(row(f"{fine_run_seg:g} m unlumped (reference)", ref, None))
        for seg in (30.0, 10.0):
            for lump in (False, True):
                s = run_statistics(mode, seg, lump, duration, window)
                out(row(f"{seg:g} m {'lumped' if lump else 'unlumped'}", s, ref))
        # the material damper c = 2 zeta sqrt(k m) of a segment does not depend on its
        # length, so the viscosity it stands for (c L / A) grows with L: the same
        # viscosity as the reference's needs zeta x L_ref / L
        zeta = loaded_plan(HORIZONTAL, 30.0, True).plan.simulation.material_damping_ratio
        for seg in (30.0, 10.0):
            scaled = zeta * fine_run_seg / seg
            s = run_statistics(mode, seg, True, duration, window,
                               f"simulation.material_damping_ratio={scaled}")
            out(row(f"{seg:g} m lumped, zeta = {scaled:.4g} (the reference's viscosity)",
                    s, ref))
        out("")
        print(f"runs: {mode} done", flush=True)

    # ---- 4. SAFETY
    out("## 4. SAFETY\n")
    out("Largest dt at which a run stays stable (bisection, 7 halvings from [0.5, 2] x the "
        "limit, 5 s simulated at exactly that dt), against the limit "
        "2/omega_max (sqrt(1 + zeta^2) - zeta) of drillsim.stability.\n")
    out("| plan | segments | lumped | estimated limit (ms) | largest stable dt (ms) | ratio |")
    out("|---|---|---|---|---|---|")
    for name, path in PLANS.items():
        for seg, lump in ((30.0, False), (30.0, True), (10.0, False)):
            found, limit = largest_stable_dt(path, seg, lump, 3.0 if args.quick else 5.0,
                                             5 if args.quick else 7)
            out(f"| {name} | {seg:g} m | {'yes' if lump else 'no'} | {1e3 * limit:.3f} | "
                f"{1e3 * found:.3f} | {found / limit:.3f} |")
        print(f"safety: {name} done", flush=True)
    out("\nAccuracy at a larger fraction of the limit: the horizontal well rotating off "
        "bottom at 30 m lumped, dt given (so without the agitator cap of the default step): "
        "0.9 x the limit and the SAFETY = 0.5 x the limit against 0.25 x the limit.\n")
    out("| dt / limit | dt (ms) | " + " | ".join(f"{label} mean | std" for label in CHANNELS)
        + " |")
    out("|---|---|" + "---|---|" * len(CHANNELS))
    limit = model_step_limit(simulation.prepare(loaded_plan(HORIZONTAL, 30.0, True)))
    base = None
    for fraction in (0.25, SAFETY, 0.9):
        s = run_statistics("rotating_off_bottom", 30.0, True, duration, window,
                           f"simulation.integrator.dt={fraction * limit.stable_time_step}",
                           f"simulation.output.interval={fraction * limit.stable_time_step * 4}")
        cells = []
        for name in CHANNELS.values():
            mean, std = s[name]
            k = SCALE[name]
            if base is None:
                cells.append(f"{k * mean:.4g} | {k * std:.4g}")
            else:
                cells.append(f"{k * mean:.4g} ({pct(mean, base[name][0])}) | "
                             f"{k * std:.4g} ({pct(std, base[name][1])})")
        out(f"| {fraction:g} | {1e3 * s['dt']:.3f} | " + " | ".join(cells) + " |")
        base = base or s
    print("safety accuracy done", flush=True)

    text = "\n".join(lines) + "\n"
    if args.quick:
        print(text)
        return
    page = args.out.read_text() if args.out.exists() else ""
    marker = "<!-- measured by scripts/lumping_accuracy.py -->"
    head = page.split(marker)[0] if marker in page else "# Lumped short components\n\n"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(head + marker + "\n\n" + text)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
