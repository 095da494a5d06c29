#!/usr/bin/env python
"""Accuracy and speed of `simulation.integrator.method: implicit` against the fixed step.

The shipped horizontal well (configs/horizontal_well.yaml: motor, agitator, PDC bit)
with simulation.segment_length chosen for about 1000 and 3000 nodes, rotating off
bottom and drilling. For each case and method: mean and standard deviation of the bit
speed and the WOB, the mean hookload and surface torque over the window after the
start-up, their differences implicit - fixed (relative to the fixed value; the
standard deviations relative to the fixed standard deviation), the energy-audit
residual, and the real-time factor (simulated s per wall s of `simulation.run`, the
figure scripts/bench.py reports; best of --repeats, one core: each run in its own
process with NUMBA_NUM_THREADS=1, one run at a time).

The step scan (`--scan DT,DT,...`): the drilling cases again with method implicit at
each given simulation.integrator.dt (one run each), against the fixed results of the
main measurement (or of `--fixed-from FILE`, a --json file of an earlier measurement
with the same duration and window, so that the fixed runs are not repeated).

Usage:  python scripts/implicit_accuracy.py [--duration 30] [--window 10] [--repeats 3]
            [--json FILE] [--markdown] [--scan 0.0025,0.005 [--fixed-from FILE]]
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
PLAN = ROOT / "configs" / "horizontal_well.yaml"
sys.path.insert(0, str(ROOT / "scripts"))
from bench import machine  # noqa: E402

# segment lengths for about 1000 and 3000 nodes of the 2870 m string
SEGMENTS = {"1000": "2.87", "3000": "0.957"}
MODES = ("rotating_off_bottom", "drilling")
METHODS = ("fixed", "implicit")

RUN_CASE = r"""
import json, sys
from pathlib import Path
import h5py
import numpy as np
from drillsim import simulation
from drillsim.config.loader import load_plan
plan, seg, mode, method, duration, window, out = sys.argv[1:8]
# unlumped, as docs/verification/implicit.md was measured (lumped is the default since)
overrides = [f"simulation.segment_length={seg}", f"operation.mode={mode}",
             f"simulation.integrator.method={method}",
             "simulation.lump_short_components=false"] + sys.argv[8:]
# compile (or load from the cache) with a tiny run first
simulation.run(load_plan(plan, overrides + ["simulation.duration=0.02"]), Path(out),
               overwrite=True)
result = simulation.run(load_plan(plan, overrides + [f"simulation.duration={duration}"]),
                        Path(out), overwrite=True)
with h5py.File(out, "r") as f:
    t = f["time"][:]
    keep = t > float(window)
    omega = f["bit/angular_velocity"][:][keep]
    wob = f["bit/weight_on_bit"][:][keep]
    hookload = f["surface/hookload"][:][keep]
    torque = f["surface/torque"][:][keep]
print(json.dumps({
    "nodes": result.n_nodes, "dt": result.dt, "realtime_factor": result.realtime_factor,
    "bit_speed_mean": float(omega.mean()), "bit_speed_std": float(omega.std()),
    "wob_mean": float(wob.mean()), "wob_std": float(wob.std()),
    "hookload_mean": float(hookload.mean()), "surface_torque_mean": float(torque.mean()),
    "energy_relative_residual": result.energy["relative_residual"],
    "complete": bool(result.complete)}))
"""

STATS = ("bit_speed_mean", "bit_speed_std", "wob_mean", "wob_std", "hookload_mean",
         "surface_torque_mean")


def run_case(seg: str, mode: str, method: str, duration: float, window: float,
             out: str, env: dict, *extra: str) -> dict:
    proc = subprocess.run([sys.executable, "-c", RUN_CASE, str(PLAN), seg, mode, method,
                           str(duration), str(window), out, *extra], capture_output=True,
                          text=True, env=env, check=False)
    if proc.returncode != 0:
        raise SystemExit(f"{method} {mode} {seg} m failed:\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def differences(fixed: dict, implicit: dict) -> dict:
    """implicit - fixed relative to |fixed| (a std relative to the fixed std)."""
    diff = {}
    for key in STATS:
        ref = fixed[key]
        diff[key] = (implicit[key] - ref) / abs(ref) if ref != 0 else float("nan")
    return diff


def measure(duration: float, window: float, repeats: int) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    results: dict = {"machine": machine(), "duration": duration, "window": window,
                     "repeats": repeats, "cases": []}
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "case.h5")
        for label, seg in SEGMENTS.items():
            for mode in MODES:
                row = {"nodes_target": label, "segment_length": float(seg), "mode": mode}
                for method in METHODS:
                    best = None
                    for _ in range(repeats):
                        r = run_case(seg, mode, method, duration, window, out, env)
                        if best is None:
                            best = r
                        else:  # the statistics repeat to the bit; the speed varies
                            best["realtime_factor"] = max(best["realtime_factor"],
                                                          r["realtime_factor"])
                    row[method] = best
                row["relative_difference"] = differences(row["fixed"], row["implicit"])
                row["speedup"] = (row["implicit"]["realtime_factor"]
                                  / row["fixed"]["realtime_factor"])
                results["cases"].append(row)
                print(json.dumps(row), file=sys.stderr, flush=True)
    return results


def scan(results: dict, steps: list[float]) -> list[dict]:
    """Method implicit at each step in `steps` on the drilling cases, against the fixed
    run of `results`."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "scan.h5")
        for case in results["cases"]:
            if case["mode"] != "drilling":
                continue
            seg = str(case["segment_length"])
            for dt in steps:
                r = run_case(seg, "drilling", "implicit", results["duration"],
                             results["window"], out, env, f"simulation.integrator.dt={dt}")
                rows.append({"nodes": r["nodes"], "dt": r["dt"], "implicit": r,
                             "relative_difference": differences(case["fixed"], r),
                             "speedup": r["realtime_factor"] / case["fixed"]["realtime_factor"]})
                print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    return rows


def scan_markdown(rows: list[dict]) -> str:
    lines = ["| nodes | dt ms | RT x | bit speed mean | bit speed std | WOB mean | WOB std "
             "| hookload mean | surface torque mean | energy residual |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        d, r = row["relative_difference"], row["implicit"]
        lines.append(
            f"| {row['nodes']} | {1e3 * row['dt']:.3f} | {r['realtime_factor']:.1f} "
            f"| {100 * d['bit_speed_mean']:+.2f} % | {100 * d['bit_speed_std']:+.1f} % "
            f"| {100 * d['wob_mean']:+.2f} % | {100 * d['wob_std']:+.1f} % "
            f"| {100 * d['hookload_mean']:+.3f} % | {100 * d['surface_torque_mean']:+.2f} % "
            f"| {r['energy_relative_residual']:.1e} |")
    return "\n".join(lines)


def markdown(results: dict) -> str:
    lines = [f"Machine: {results['machine']}; {results['duration']:g} s simulated, statistics "
             f"over t > {results['window']:g} s; real-time factor best of "
             f"{results['repeats']}, one core.", "",
             "| nodes | mode | method | dt ms | RT x | bit speed mean rad/s | bit speed std "
             "| WOB mean kN | WOB std kN | hookload mean kN | surface torque mean kN m "
             "| energy residual |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in results["cases"]:
        for method in METHODS:
            r = row[method]
            lines.append(
                f"| {r['nodes']} | {row['mode']} | {method} | {1e3 * r['dt']:.4f} "
                f"| {r['realtime_factor']:.1f} | {r['bit_speed_mean']:.4f} "
                f"| {r['bit_speed_std']:.4f} | {r['wob_mean'] / 1e3:.3f} "
                f"| {r['wob_std'] / 1e3:.3f} | {r['hookload_mean'] / 1e3:.2f} "
                f"| {r['surface_torque_mean'] / 1e3:.4f} "
                f"| {r['energy_relative_residual']:.1e} |")
        d = row["relative_difference"]
        lines.append(
            f"| | | implicit - fixed | | x {row['speedup']:.1f} "
            f"| {100 * d['bit_speed_mean']:+.2f} % | {100 * d['bit_speed_std']:+.1f} % "
            f"| {100 * d['wob_mean']:+.2f} % | {100 * d['wob_std']:+.1f} % "
            f"| {100 * d['hookload_mean']:+.3f} % | {100 * d['surface_torque_mean']:+.2f} % | |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0, help="simulated s per run")
    parser.add_argument("--window", type=float, default=10.0,
                        help="statistics over t > WINDOW s (after the start-up)")
    parser.add_argument("--repeats", type=int, default=3, help="runs per case (best speed)")
    parser.add_argument("--json", type=Path, help="also write the results to this file")
    parser.add_argument("--markdown", action="store_true", help="print a markdown table")
    parser.add_argument("--scan", help="comma-separated steps (s) for the step scan")
    parser.add_argument("--fixed-from", type=Path,
                        help="with --scan: the fixed results of this --json file")
    args = parser.parse_args()
    if args.scan and args.fixed_from:
        results = json.loads(args.fixed_from.read_text())
    else:
        results = measure(args.duration, args.window, args.repeats)
        if args.json:
            args.json.write_text(json.dumps(results, indent=2))
        print(markdown(results) if args.markdown else json.dumps(results, indent=2))
    if args.scan:
        rows = scan(results, [float(v) for v in args.scan.split(",")])
        print(scan_markdown(rows) if args.markdown else json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
