#!/usr/bin/env python
"""What the default step's fraction of the stability limit costs in accuracy (issue 16:
"justify the SAFETY factor with measurements, or change it"); writes
docs/verification/safety.md.

The fixed step's default dt is `simulation.integrator.safety` x the stability limit
(drillsim.stability), and at most 1/40 of the agitator period. For each plan and mesh
below, drilling (motor, agitator, autodriller where the plan has them), 40 s simulated,
mean and standard deviation over the last 20 s of WOB, bit speed, hookload, surface
torque and ROP: the default step at safety 0.5 (the default before) and 0.8 (the
default now) against a run at 0.25 ms (the reference), and the reference again with
kernels compiled for the generic x86-64 CPU (its deviations are the rounding floor of
these comparisons: a different last bit grows into a different trajectory).

Then the stick-slip of the Well B validation case (configs/validation/aarsnes_shor_well_b
.yaml, 10 m segments, threshold law) with its band narrowed to 0.2 rad/s, the case
scripts/validation/run_well_b.py runs as band_0.2, at safety 0.125 to 0.8: period,
bit-speed range and stuck fraction over its last 60 s (compare_well_b.py's metrics).

Usage:  python scripts/safety_accuracy.py [--out docs/verification/safety.md]
(about 5 minutes on one core)
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

from agitator_step_accuracy import CHANNELS, deviation, stats_table  # the same statistics

ROOT = Path(__file__).resolve().parents[1]
DURATION = 40.0  # s simulated
WINDOW = 20.0  # s at the end the statistics are taken over
REFERENCE_DT = 0.25e-3  # s
FRACTIONS = (0.5, 0.8)
CASES = {  # label: (plan, overrides)
    # unlumped: each component on segments of its own (the default when these were
    # measured; lumped is the default since)
    "horizontal well, 30 m": ("horizontal_well.yaml", ["simulation.segment_length=30",
                                                       "simulation.lump_short_components=false"]),
    "horizontal well, 30 m lumped": ("horizontal_well.yaml", [
        "simulation.segment_length=30", "simulation.lump_short_components=true"]),
    "horizontal well, 10 m": ("horizontal_well.yaml", ["simulation.segment_length=10",
                                                       "simulation.lump_short_components=false"]),
    "horizontal well, 10 m lumped": ("horizontal_well.yaml", [
        "simulation.segment_length=10", "simulation.lump_short_components=true"]),
    "build-and-hold well, 30 m": ("build_and_hold_well.yaml",
                                  ["simulation.lump_short_components=false"]),
}
ONE_RUN = r"""
import json, sys
from pathlib import Path
sys.path.insert(0, "scripts")
from agitator_step_accuracy import window_stats
from drillsim import simulation, stability
from drillsim.config.loader import load_plan
plan, out, duration, window = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
channels, overrides = json.loads(sys.argv[5]), json.loads(sys.argv[6])
loaded = load_plan(plan, ["operation.mode=drilling"] + overrides)
limit = stability.model_step_limit(simulation.prepare(loaded)).stable_time_step
result = simulation.run(loaded, Path(out), overwrite=True, duration=duration)
stats = window_stats(out, duration, window, channels)
print(json.dumps({"stats": stats, "dt": result.dt, "limit": limit}))
"""


def run(plan: str, overrides: list[str], out: Path, generic: bool = False) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    if generic:
        env.update(NUMBA_CPU_NAME="generic", NUMBA_CPU_FEATURES="")
    done = subprocess.run(
        [sys.executable, "-c", ONE_RUN, str(ROOT / "configs" / plan), str(out),
         str(DURATION), str(WINDOW), json.dumps(CHANNELS), json.dumps(overrides)],
        capture_output=True, text=True, env=env, cwd=ROOT, check=False)
    if done.returncode != 0:
        raise SystemExit(f"run {plan} {overrides} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


BAND_RAD_S = 0.2  # the Well B case's narrowed threshold band
BAND_FRACTIONS = (0.125, 0.25, 0.5, 0.65, 0.8)

BAND_RUN = r"""
import json, sys
from pathlib import Path
sys.path.insert(0, sys.argv[1])
import yaml
import run_well_b as R
from compare_well_b import drillsim_metrics
from drillsim import simulation
from drillsim.config.loader import load_plan_text
band, safety, out = float(sys.argv[2]), sys.argv[3], Path(sys.argv[4])
plan = yaml.safe_load(R.PLAN.read_text())
R._narrow_band(plan, band)
loaded = load_plan_text(yaml.safe_dump(plan, sort_keys=False), R.PLAN.parent, str(R.PLAN),
                        [f"simulation.integrator.safety={safety}"])
result = simulation.run(loaded, out, overwrite=True)
print(json.dumps({"dt": result.dt, "metrics": drillsim_metrics(out)}))
"""


def peer_band_metrics() -> dict:
    """The peer's metrics of the band_0.2 run (docs/validation/data/, its own code's)."""
    data = json.loads((ROOT / "docs" / "validation" / "data"
                       / "aarsnes_shor_well_b_peer.json").read_text())
    return next(r["metrics"] for r in data["runs"] if r["name"] == f"band_{BAND_RAD_S:g}")


def band_run(safety: float, out: Path) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", BAND_RUN, str(ROOT / "scripts" / "validation"),
         str(BAND_RAD_S), str(safety), str(out)],
        capture_output=True, text=True, cwd=ROOT, check=False,
        env=dict(os.environ, NUMBA_NUM_THREADS="1"))
    if done.returncode != 0:
        raise SystemExit(f"Well B band run at safety {safety} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path,
                        default=ROOT / "docs" / "verification" / "safety.md")
    args = parser.parse_args()
    tables = []
    worst = {fraction: (0.0, "") for fraction in FRACTIONS}
    ratios = []  # dt at 0.8 / dt at 0.5 where the limit sets the step
    capped = []  # (case, largest deviation) where the agitator rule sets both steps
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "r.h5"
        for label, (plan, overrides) in CASES.items():
            reference_dt = [f"simulation.integrator.dt={REFERENCE_DT}"]
            rows = [(f"{REFERENCE_DT * 1e3:g} ms (the reference)",
                     run(plan, overrides + reference_dt, out))]
            for fraction in FRACTIONS:
                found = run(plan, overrides + [f"simulation.integrator.safety={fraction}"], out)
                rows.append((f"safety {fraction}: {found['dt'] * 1e3:.3f} ms "
                             f"({found['dt'] / found['limit']:.2f} x the limit)", found))
            rows.append(("rounding floor: the reference, generic CPU",
                         run(plan, overrides + reference_dt, out, generic=True)))
            reference = rows[0][1]["stats"]
            steps = [found["dt"] for _, found in rows[1:1 + len(FRACTIONS)]]
            limited = steps[-1] <= steps[0] * (1 + 1e-9)  # the agitator rule sets both
            if not limited:
                ratios.append(steps[-1] / steps[0])
            else:
                capped.append((label, max(max(abs(deviation(rows[1][1]["stats"][c][k],
                                                            reference[c][k])) for k in (0, 1))
                                          for c in CHANNELS)))
            lines = [f"## {label}", "",
                     f"Stability limit {rows[0][1]['limit'] * 1e3:.3f} ms.", ""]
            lines += stats_table([(row_label, found["stats"]) for row_label, found in rows],
                                 reference)
            for fraction, (_, found) in zip(FRACTIONS, rows[1:1 + len(FRACTIONS)]):
                for name in CHANNELS:
                    biggest = max(abs(deviation(found["stats"][name][k], reference[name][k]))
                                  for k in (0, 1))
                    if not limited and biggest > worst[fraction][0]:
                        worst[fraction] = (biggest, f"{label}, {name}")
            tables += lines + [""]
            print(label, "done", flush=True)
        band = [(fraction, band_run(fraction, out)) for fraction in BAND_FRACTIONS]
        print("Well B band done", flush=True)
    peer = peer_band_metrics()
    tables += [f"## Well B, threshold band narrowed to {BAND_RAD_S:g} rad/s", "",
               "The validation case band_0.2 (docs/validation/aarsnes_shor_well_b.md; the "
               f"peer: period {peer['period_s']:.2f} s, stuck fraction "
               f"{peer['stuck_fraction']:.3f}), drillsim's default step at "
               "each fraction of the limit, metrics over the last 60 s.", "",
               "| safety | dt (ms) | period (s) | bit speed (rpm) | stuck fraction |",
               "|---|---|---|---|---|"]
    for fraction, found in band:
        m = found["metrics"]
        period = "-" if m.get("period_s") is None else f"{m['period_s']:.2f}"
        tables.append(f"| {fraction:g} | {found['dt'] * 1e3:.3f} | {period} | "
                      f"{m['bit_rpm_min']:.1f}-{m['bit_rpm_max']:.1f} | "
                      f"{m['stuck_fraction']:.3f} |")
    tables.append("")
    stuck = {fraction: found["metrics"]["stuck_fraction"] for fraction, found in band}
    below = [stuck[f] for f in BAND_FRACTIONS if f <= 0.5]
    spread = (min(below), max(below))
    machine = f"{platform.machine()}, Python {platform.python_version()}"
    head = [
        "# The default step's fraction of the stability limit",
        "",
        f"Issue 16. Written by `python scripts/safety_accuracy.py` ({machine}; the "
        "docstring says what it runs). Drilling, "
        f"{DURATION:.0f} s simulated, statistics over the last {WINDOW:.0f} s; "
        f"deviations in % of the reference ({REFERENCE_DT * 1e3:g} ms).",
        "",
        "## Findings",
        "",
        "- Where the stability limit sets the step, the largest deviation of a mean or "
        "standard deviation from the reference: "
        f"{worst[0.5][0]:.1f} % at safety 0.5 ({worst[0.5][1]}), "
        f"{worst[0.8][0]:.1f} % at safety 0.8 ({worst[0.8][1]}).",
        "- Where the agitator rule sets the step (40 steps per agitator period) the "
        "fraction does not matter, and that step's own drift is what the rule accepts: "
        + "; ".join(f"{case}: {dev:.1f} %" for case, dev in capped) + " (agitator_step.md).",
        "- Stability: the largest stable dt found by bisection is 0.98-1.13 x the "
        "estimated limit (lumping.md section 4), so 0.8 keeps a margin of at least 18 %.",
        "- Drilling statistics at 0.8 "
        + ("stay within the drift the agitator rule already accepts"
           if worst[0.8][0] <= max(dev for _, dev in capped) else
           "exceed the drift the agitator rule accepts "
           f"({worst[0.8][0]:.1f} against {max(dev for _, dev in capped):.1f} %)")
        + f", and the runs whose step the limit sets take {min(ratios):.2f}-"
        f"{max(ratios):.2f}x fewer steps than at 0.5.",
        f"- The stick-slip of a narrow threshold band (Well B, {BAND_RAD_S:g} rad/s) is "
        "not resolved at 0.8: its stuck fraction is "
        f"{spread[0]:.2f}-{spread[1]:.2f} from safety {BAND_FRACTIONS[0]:g} to 0.5 (the "
        f"scatter of a stick-slip limit cycle), {stuck[0.65]:.2f} at 0.65 and "
        f"{stuck[0.8]:.2f} at 0.8 (the peer: {peer['stuck_fraction']:.3f}). The likely cause: the law holds a "
        "contact whose speed ends a step inside its band, and a longer step can pass "
        "over a narrow band.",
        "- **Decision**: the default stays 0.5, and `simulation.integrator.safety` makes "
        "the fraction the user's choice: 0.8 for drilling studies with the "
        f"element or a wide band, where it is {min(ratios):.1f}-{max(ratios):.1f}x "
        "faster at the accuracy above.",
        "",
    ]
    args.out.write_text("\n".join(head + tables), encoding="utf-8")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
