#!/usr/bin/env python
"""Benchmark of `drillsim sweep` on local cores: --workers 2 against --workers 1.

The study is the 6-case agitator sweep of configs/studies/agitator_sweep_demo.yaml
(frequency x force amplitude on the shipped horizontal well, drilling) with a longer
simulated duration, so that each case is real work (the demo's 3 s cases take a few
hundredths of a second each and the time would be all process start-up). Each sweep is a
whole `drillsim sweep` command from a fresh process into an empty output folder (nothing
reused); the numba cache is warmed first. The wall time of each worker count is the
best of --repeat runs, alternating 1 and 2 workers (the least disturbed by whatever else
the machine runs; the medians are printed too); the ratio t(2)/t(1) is printed (target
<= 0.65 on a 2-core machine). A rerun of the finished study is timed too (target < 5 s,
nothing recomputed).

Why 300 s per case: a whole `drillsim sweep` command has about 2 s of work that does not
run in parallel (Python imports 0.9 s, checking every case 0.4 s, loading the compiled
kernels 0.3 s, the summary 0.3 s); each worker count pays it once. With W the work of the
cases on one core, the best ratio is (2 + W/2) / (2 + W): 0.65 needs W >= 4.5 s, i.e. 6
cases of about 150 s simulated at this machine's ~200x real time, and two workers on two
cores are not quite twice as fast as one (shared memory bandwidth and disk). 300 s
(W ~ 9 s) leaves a margin. The demo's own 3 s cases would be all overhead (ratio ~1).

Many short cases (`--many N`, issue 16: "a 200-case sweep runs in seconds"): a study of
N cases of --duration (default 5 s here) simulated, the lumped 30 m mesh drilling with
the agitator's frequency and force amplitude varied (a grid of 10 frequencies x N/10
amplitudes), run with `--workers 2` (best of --repeat); prints the wall time and the
wall time per case, which is then mostly the cost of a run around its kernel (building
the model, creating, writing and summarising the file).

Usage:  python scripts/bench_sweep.py [--duration 300] [--repeat 5] [--json]
        python scripts/bench_sweep.py --many 200 [--duration 5] [--repeat 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "configs" / "studies" / "agitator_sweep_demo.yaml"
PLAN = ROOT / "configs" / "horizontal_well.yaml"
TARGET = 0.65
# the sweep command whether or not drillsim.cli registers it already
CLI = ("from drillsim.cli import app; from drillsim.cli.sweep import register; "
       "register(app); app()")


def sweep(study: Path, out: Path, *args: str) -> tuple[float, dict]:
    """Wall time of one `drillsim sweep` command and its --json outcome."""
    cmd = [sys.executable, "-c", CLI, "sweep", str(study), "-o", str(out), "--quiet",
           "--json", *args]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed (exit {proc.returncode}):\n{proc.stderr}")
    return wall, json.loads(proc.stdout)


def study_with_warm_cache(tmp: Path, name: str, grid: dict) -> Path:
    """A study file `name` in tmp with the shipped plan as base and `grid`; the numba cache
    warmed first (a compile would land in the first timed sweep otherwise)."""
    study = tmp / name
    study.write_text(yaml.safe_dump({"base": str(PLAN), "grid": grid,
                                     "output": str(tmp / "unused")}, sort_keys=False))
    subprocess.run([sys.executable, "-m", "drillsim.cli", "run", str(PLAN), "-o",
                    str(tmp / "warm.h5"), "--duration", "0.05", "--quiet"],
                   check=False, capture_output=True)
    return study


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=None,
                        help="simulated seconds per case (default 300; 5 with --many)")
    parser.add_argument("--many", type=int, default=0, metavar="N",
                        help="time a sweep of N short cases with --workers 2 instead")
    parser.add_argument("--repeat", type=int, default=5, help="sweeps per worker count")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    if args.many:
        many_cases(args.many, 5.0 if args.duration is None else args.duration, args.repeat,
                   args.json)
        return
    args.duration = 300.0 if args.duration is None else args.duration

    demo = yaml.safe_load(DEMO.read_text())
    grid = dict(demo["grid"])
    grid["simulation.duration"] = [args.duration]
    with tempfile.TemporaryDirectory(prefix="drillsim-bench-sweep-") as tmp:
        tmp = Path(tmp)
        study = study_with_warm_cache(tmp, "agitator_bench.yaml", grid)
        times: dict[int, list[float]] = {1: [], 2: []}
        n = 0
        for _ in range(args.repeat):
            for workers in (1, 2):
                if n:
                    shutil.rmtree(tmp / f"out{n}")  # the case files add up
                n += 1
                wall, outcome = sweep(study, tmp / f"out{n}", "--workers", str(workers))
                if outcome["ran"] != len(outcome["cases"]):
                    raise SystemExit(f"not every case ran: {outcome}")
                times[workers].append(wall)
        rerun, again = sweep(study, tmp / f"out{n}", "--workers", "2")
        from drillsim.sweep import read_summary

        rows = read_summary(tmp / f"out{n}" / "summary.csv")
    t1, t2 = min(times[1]), min(times[2])
    m1, m2 = statistics.median(times[1]), statistics.median(times[2])
    result = {
        "cases": len(rows),
        "duration_per_case_s": args.duration,
        "cores": os.cpu_count(),
        "workers_1_s": times[1],
        "workers_2_s": times[2],
        "best_workers_1_s": t1,
        "best_workers_2_s": t2,
        "ratio": t2 / t1,
        "median_ratio": m2 / m1,
        "target": TARGET,
        "rerun_s": rerun,
        "rerun_recomputed": again["ran"],
        "all_ok": all(r["status"] == "ok" for r in rows),
    }
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(f"{len(rows)} cases of {args.duration:g} s simulated, {os.cpu_count()} cores")
        print(f"--workers 1: {t1:.2f} s  (runs: {', '.join(f'{t:.2f}' for t in times[1])})")
        print(f"--workers 2: {t2:.2f} s  (runs: {', '.join(f'{t:.2f}' for t in times[2])})")
        print(f"ratio of the best times {t2 / t1:.3f} (target <= {TARGET}): "
              f"{'ok' if t2 / t1 <= TARGET else 'ABOVE TARGET'}; of the medians {m2 / m1:.3f}")
        print(f"rerun of the finished study: {rerun:.2f} s, {again['ran']} case(s) recomputed "
              "(target < 5 s, none)")
    if not result["all_ok"]:
        raise SystemExit("some cases failed")


def many_cases(n_cases: int, duration: float, repeat: int, as_json: bool) -> None:
    """`--many`: a sweep of n_cases short cases, --workers 2, best of `repeat`."""
    amplitudes = max(1, -(-n_cases // 10))
    grid = {"operation.mode": ["drilling"], "simulation.duration": [duration],
            "simulation.lump_short_components": [True],
            "string.agitator.frequency": [f"{8 + k * 0.5:g} Hz" for k in range(10)],
            "string.agitator.force_amplitude": [f"{5 + 2 * k} kN" for k in range(amplitudes)]}
    with tempfile.TemporaryDirectory(prefix="drillsim-bench-sweep-") as tmp:
        tmp = Path(tmp)
        study = study_with_warm_cache(tmp, "many.yaml", grid)
        walls = []
        for k in range(repeat):
            if k:
                shutil.rmtree(tmp / f"out{k - 1}")
            wall, outcome = sweep(study, tmp / f"out{k}", "--workers", "2")
            if outcome["ran"] != len(outcome["cases"]):
                raise SystemExit(f"not every case ran: {outcome}")
            walls.append(wall)
        cases = len(outcome["cases"])
    best = min(walls)
    result = {"cases": cases, "duration_per_case_s": duration, "workers": 2,
              "walls_s": walls, "best_s": best, "per_case_s": best / cases}
    if as_json:
        print(json.dumps(result, indent=2))
        return
    print(f"{cases} cases of {duration:g} s simulated (lumped 30 m, drilling), --workers 2, "
          f"{os.cpu_count()} cores: best {best:.2f} s (runs: "
          f"{', '.join(f'{w:.2f}' for w in walls)}), {1e3 * best / cases:.0f} ms a case")


if __name__ == "__main__":
    main()
