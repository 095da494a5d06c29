#!/usr/bin/env python
"""Cost of an operation program against one mode of the same duration (issue 13).

Runs configs/programs/drill_off_test.yaml with its seven phases shortened to 20 s
(140 s), and the same plan as one drilling mode for 140 s, alternately, `--repeats`
times each in this process (kernels compiled first), and prints the CPU time of each
run (time.process_time: the machine may be shared) and the ratio of the best times.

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
    times: dict[str, list[float]] = {"program": [], "one mode": []}
    with tempfile.TemporaryDirectory() as tmp:
        run(one_mode, Path(tmp) / "warm.h5")  # compile (or load) the kernels
        for _ in range(args.repeats):
            for name, loaded in (("program", program), ("one mode", one_mode)):
                start = time.process_time()
                run(loaded, Path(tmp) / "run.h5", overwrite=True)
                times[name].append(time.process_time() - start)
    for name, values in times.items():
        print(f"{name:>9}: " + " ".join(f"{v:.2f}" for v in values) + " s CPU")
    ratio = min(times["program"]) / min(times["one mode"])
    print(f"program / one mode (best of {args.repeats}): {ratio:.3f}")


if __name__ == "__main__":
    main()
