"""Benchmark of `tune-friction`: a 500-depth broomstick fit (target: under 10 s).

    python scripts/bench_tune.py [--depths 500] [--repeat 3]

Makes a broomstick of the twin well (configs/twin_well.yaml) at N bit depths from 300 m
to the hole depth, with 2 % noise, in a temporary CSV, and times the whole fit as the
command runs it: read the file, build the string at every depth (pipe added or removed at
the top), fit mu_cased, mu_open and the block weight, and the covariance. The first run
also loads or compiles the numba kernels; the best of the repeats is reported with it.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drillsim import tuning
from drillsim.config.loader import load_plan
from drillsim.fielddata import read_field_data
from drillsim.torque_drag import torque_drag
from drillsim.trajectory import trajectory_from_config


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--depths", type=int, default=500)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    loaded = load_plan(ROOT / "configs" / "twin_well.yaml")
    plan = loaded.plan
    traj = trajectory_from_config(plan.trajectory, loaded.base_dir)
    depths = np.linspace(300.0, 2870.0, args.depths)
    rng = np.random.default_rng(1)
    lines = ["bit_depth_m,pick_up_hookload_kN,slack_off_hookload_kN,rotating_hookload_kN,"
             "off_bottom_torque_kNm"]
    for d in depths:
        td = torque_drag(tuning.bundle_at_depth(plan, traj, d), block_weight=300e3)
        y = np.array([td.pick_up_hookload, td.slack_off_hookload, td.rotating_hookload,
                      td.off_bottom_torque]) * (1 + 0.02 * rng.standard_normal(4))
        lines.append(f"{d:.2f}," + ",".join(f"{v / 1e3:.4f}" for v in y))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "broomstick.csv"
        path.write_text("\n".join(lines) + "\n")
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            out = tuning.tune(plan, traj, read_field_data(path))
            times.append(time.perf_counter() - t0)
    f = out.fit
    print(f"{args.depths}-depth broomstick ({out.obs.n} points): fit in {min(times):.2f} s "
          f"(first run {times[0]:.2f} s, numba cache included); bundles "
          f"{out.timings['bundles']:.2f} s, least squares {out.timings['fit']:.2f} s, "
          f"{f.nfev} evaluations")
    print(f"  mu_cased {f.values['mu_cased']:.4f} ± {f.stderr['mu_cased']:.4f}, "
          f"mu_open {f.values['mu_open']:.4f} ± {f.stderr['mu_open']:.4f} (truth 0.18 / 0.28)")
    return 0 if min(times) < 10.0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
