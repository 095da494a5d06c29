#!/usr/bin/env python
"""How many steps per agitator period the default dt needs (issue 16); writes
docs/verification/agitator_step.md.

The default step is capped at 1/STEPS_PER_AGITATOR_PERIOD of the agitator period
(drillsim.stability) where the structure would allow a longer one: the shipped
horizontal well with `lump_short_components: true` (fixed step) and every run of the
implicit scheme. This measures what that cap buys. The horizontal well (motor,
agitator at 12.8 Hz, autodriller) drilling and sliding, lumped 30 m mesh, fixed step,
runs 40 s at a fixed dt from 0.25 ms (312 steps per period, the reference) to 2.5 ms
(31 per period, the largest dt the stability default allows); mean and standard
deviation over the last 20 s of WOB, bit speed, hookload, surface torque and ROP,
against the reference.

The stick-slip dynamics are chaotic: a change in the last bit of any operation grows
into a different trajectory with the same statistics. The rounding floor row is the
reference dt run again with kernels compiled for the generic x86-64 CPU (no FMA): it
differs from the reference by rounding only, so its deviations are the noise any
comparison of these windows carries.

Usage:  python scripts/agitator_step_accuracy.py [--out docs/verification/agitator_step.md]
(about 2 minutes on one core)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"
DURATION = 40.0  # s simulated
WINDOW = 20.0  # s at the end the statistics are taken over
STEPS = (0.25e-3, 0.5e-3, 1.0e-3, 1.25e-3, 1.6666666666666667e-3, 2.0e-3, 2.5e-3)
CHANNELS = {
    "WOB (kN)": ("bit/weight_on_bit", 1e-3),
    "bit speed (rad/s)": ("bit/angular_velocity", 1.0),
    "hookload (kN)": ("surface/hookload", 1e-3),
    "surface torque (kN m)": ("surface/torque", 1e-3),
    "ROP (m/h)": ("bit/rate_of_penetration", 3600.0),
}



def window_stats(path, duration: float, window: float, channels: dict) -> dict:
    """{channel: [mean, std]} over the last `window` s of a run of `duration` s, each
    channel (HDF5 dataset, scale) of `channels` scaled to its table unit."""
    import h5py
    import numpy as np

    with h5py.File(path, "r") as f:
        t = f["time"][()]
        sel = t >= duration - window
        return {name: [float(np.mean(f[key][()][sel]) * scale),
                       float(np.std(f[key][()][sel]) * scale)]
                for name, (key, scale) in channels.items()}


ONE_RUN = r"""
import json, sys
from pathlib import Path
sys.path.insert(0, "scripts")
from agitator_step_accuracy import window_stats
from drillsim import simulation
from drillsim.config.loader import load_plan
plan, mode, dt, out, duration, window = sys.argv[1:7]
channels = json.loads(sys.argv[7])
loaded = load_plan(plan, [f"operation.mode={mode}", "simulation.lump_short_components=true",
                          f"simulation.integrator.dt={dt}"])
result = simulation.run(loaded, Path(out), overwrite=True, duration=float(duration))
stats = window_stats(out, float(duration), float(window), channels)
print(json.dumps({"stats": stats, "wall": result.wall_time}))
"""


def deviation(value: float, reference: float) -> float:
    """value - reference in % of the reference (0 where the reference is 0)."""
    return 100.0 * (value - reference) / abs(reference) if reference else 0.0


def stats_table(rows: list, reference: dict) -> list[str]:
    """A markdown table, a row per (label, stats) of `rows`: each channel's mean and
    standard deviation (window_stats) with its deviation in % from `reference`."""
    lines = ["| dt | " + " | ".join(f"{c} mean | std" for c in CHANNELS) + " |",
             "|---|" + "---|---|" * len(CHANNELS)]
    for label, stats in rows:
        cells = []
        for name in CHANNELS:
            (mean, std), (mean0, std0) = stats[name], reference[name]
            cells += [f"{mean:.4g} ({deviation(mean, mean0):+.2f})",
                      f"{std:.4g} ({deviation(std, std0):+.1f})"]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def run(mode: str, dt: float, out: Path, generic: bool = False) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    if generic:
        env.update(NUMBA_CPU_NAME="generic", NUMBA_CPU_FEATURES="")
    done = subprocess.run(
        [sys.executable, "-c", ONE_RUN, str(HORIZONTAL), mode, repr(dt), str(out),
         str(DURATION), str(WINDOW), json.dumps(CHANNELS)],
        capture_output=True, text=True, env=env, cwd=ROOT, check=False)
    if done.returncode != 0:
        raise SystemExit(f"run {mode} dt={dt} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def agitator_period() -> float:
    sys.path.insert(0, str(ROOT))
    from drillsim import simulation
    from drillsim.config.loader import load_plan

    from drillsim import layout as L

    model = simulation.prepare(load_plan(HORIZONTAL, ["simulation.lump_short_components=true"]))
    return 1.0 / float(model.SP[L.SP_AG_FREQ])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "verification" / "agitator_step.md")
    args = parser.parse_args()
    period = agitator_period()
    rows: dict[str, list] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for mode in ("drilling", "sliding"):
            found = []
            for dt in STEPS:
                found.append((f"{dt * 1e3:.3g} ms ({period / dt:.0f} per period)",
                              run(mode, dt, Path(tmp) / "r.h5")))
            found.append(("rounding floor: 0.25 ms, generic CPU",
                          run(mode, STEPS[0], Path(tmp) / "r.h5", generic=True)))
            rows[mode] = found
            print(mode, "done", flush=True)
    lines = [
        "# Steps per agitator period of the default dt",
        "",
        "Issue 16. Written by `python scripts/agitator_step_accuracy.py` (the docstring says",
        "what it runs). The horizontal well, lumped 30 m mesh, fixed step, "
        f"agitator period {period * 1e3:.1f} ms ({1 / period:.2f} Hz); {DURATION:.0f} s "
        f"simulated, statistics over the last {WINDOW:.0f} s; deviations in % of the "
        "reference (0.25 ms). The stick-slip dynamics are chaotic, so the windows differ",
        "even by rounding: the last row of each table (the reference dt with kernels",
        "compiled for another CPU) is the noise floor of these comparisons.",
        "",
        "## Findings",
        "",
        "- **Drilling** is not chaotic here (the rounding floor is 0.0-0.2 %), and the",
        "  statistics drift with dt, roughly in proportion (first order: the explicit",
        "  damping and the local implicit elements are first-order in dt). At 47 steps per",
        "  period (1.67 ms, the dt the default cap of 40 gives) the standard deviations of",
        "  bit speed and hookload are 5.8 % low and 5.1 % high, the mean ROP 1.2 % low;",
        "  at 31 per period (2.5 ms) 8.2 %, 9.5 % and 1.8 %. WOB, hookload and torque means",
        "  stay within 0.3 % at every dt.",
        "- **Sliding** (stick-slip at about 12 kN WOB) is chaotic: the rounding floor alone",
        "  moves the WOB mean by 2.8 % and its std by 4.3 %, and no dt up to 2.5 ms moves",
        "  them by more than about twice that.",
        "- **Decision**: the cap stays at 40 steps per period. Relaxing it to 30 would let",
        "  the lumped 30 m mesh run at 2.5 ms (about 1.4x faster), at the price of the",
        "  drift above, which is larger than the default step's own (SAFETY = 0.5 moves the",
        "  standard deviations by up to 2.5 % where the limit sets the step, safety.md). A user who",
        "  accepts it sets `simulation.integrator.dt: 2.5 ms`. The spatial error of the",
        "  30 m mesh is larger still (standard deviations 30-64 % against a 3 m mesh,",
        "  lumping.md), so a coarse mesh gains more accuracy from finer segments than",
        "  from a finer step.",
        "",
        "Where the drift comes from, sub-model by sub-model, and how it compares with the",
        "error of the mesh: [step_drift.md](step_drift.md).",
        "",
    ]
    for mode, found in rows.items():
        lines += [f"## {mode}", ""]
        lines += stats_table([(label, res["stats"]) for label, res in found],
                             found[0][1]["stats"])
        lines.append("")
    args.out.write_text("\n".join(lines), encoding="utf-8")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
