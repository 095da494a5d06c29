#!/usr/bin/env python
"""Cost of an operation program against one mode of the same duration (issue 13).

Runs configs/programs/drill_off_test.yaml with its seven phases shortened to 20 s
(140 s), against two one-mode alternatives, alternately, `--repeats` times each in this
process (kernels compiled first), and prints the CPU time of each (time.process_time:
the machine may be shared) and the ratios of the best times:

- "one mode": the plan as one drilling mode at the first phase's set points for 140 s
  (the same duration, but not the same physics: the bit stays at 20 kN);
- "chained": the seven steps as seven one-mode runs of 20 s, each at its phase's WOB set
  point and continuing the last (`--initial-state`): the same physics without a program,
  so the ratio bounds what the program costs (each chained run pays its own start-up);
- "same set points" against "one mode": the program with every phase at 20 kN (seven
  phases, their boundaries, the /operation series; the physics of the one-mode run), so
  the ratio is the program's own overhead.

Usage:  python scripts/bench_program.py [--repeats 5] [--phase-duration 20]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drillsim.config.loader import load_plan  # noqa: E402
from drillsim.simulation import run  # noqa: E402

PLAN = ROOT / "configs" / "programs" / "drill_off_test.yaml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--phase-duration", type=float, default=20.0)
    args = parser.parse_args()
    d = args.phase_duration
    program = load_plan(PLAN, [f"operation.program.{k}.duration={d}" for k in range(7)])
    one_mode = load_plan(PLAN, ["operation.program=null", "operation.mode=drilling",
                                "operation.surface_rpm=120", "operation.wob_setpoint=20e3",
                                f"simulation.duration={7 * d}"])
    steps = [load_plan(PLAN, ["operation.program=null", "operation.mode=drilling",
                              "operation.surface_rpm=120", f"operation.wob_setpoint={wob}e3",
                              f"simulation.duration={d}"])
             for wob in (20, 40, 60, 80, 100, 120, 140)]
    flat = load_plan(PLAN, [f"operation.program.{k}.duration={d}" for k in range(7)]
                     + [f"operation.program.{k}.wob_setpoint=20e3" for k in range(7)])
    times: dict[str, list[float]] = {"program": [], "one mode": [], "chained": [],
                                     "same set points": []}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        run(one_mode, folder / "warm.h5")  # compile (or load) the kernels
        run(steps[1], folder / "warm2.h5", initial_state=folder / "warm.h5")
        for _ in range(args.repeats):
            for name, loaded in (("program", program), ("one mode", one_mode),
                                 ("same set points", flat)):
                start = time.process_time()
                run(loaded, folder / "run.h5", overwrite=True)
                times[name].append(time.process_time() - start)
            start = time.process_time()
            previous = None
            for k, loaded in enumerate(steps):
                out = folder / f"step{k}.h5"
                run(loaded, out, overwrite=True, initial_state=previous)
                previous = out
            times["chained"].append(time.process_time() - start)
    for name, values in times.items():
        print(f"{name:>15}: " + " ".join(f"{v:.2f}" for v in values) + " s CPU")
    best = {name: min(values) for name, values in times.items()}
    print(f"program / one mode (best of {args.repeats}): {best['program'] / best['one mode']:.3f}")
    print(f"program / chained  (best of {args.repeats}): {best['program'] / best['chained']:.3f}")
    print(f"same set points / one mode (best of {args.repeats}): "
          f"{best['same set points'] / best['one mode']:.3f}")


if __name__ == "__main__":
    main()
