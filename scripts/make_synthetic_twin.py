"""Generate the synthetic twin field data in fielddata/ from configs/twin_well.yaml.

    python scripts/make_synthetic_twin.py            # writes fielddata/twin_*.csv
    python scripts/make_synthetic_twin.py --check    # regenerate in memory, compare

Truth: the plan's kinetic friction (0.18 cased, 0.28 open) and block weight (300 kN);
for the drilling log also a bit torque coefficient of 0.35 (TOB = c WOB D_bit / 3).
Model values are the static soft-string model (drillsim.torque_drag) on the string at
each bit depth with pipe added or removed at the top, with 10 m segments (the fit uses
the plan's 30 m, so the twin is not the fit's own discretisation). Noise: independent
Gaussian, standard deviation 2 % of each value, fixed seed; then values are rounded to
0.01 kN / 0.001 kN m (0.01 klbf / 0.001 kft lbf).

twin_broomstick.csv: bit depth 300-2870 m every 10 m; pick-up, slack-off and rotating
off-bottom hookload and off-bottom torque. As on a rig the torque was not read at every
depth: it is blank at every third depth, and 3 further cells per hookload channel are
blank (missing readings), which the fit drops and counts.

twin_drilling_log.csv: on-bottom drilling, bit depth 1500-2870 m every 2 m, WOB and rpm
varying along the section (WOB logged with 1 % noise, rpm with 0.3 rpm), in field units
(klbf, kft lbf, ft/h); a 40 m slide
(surface rpm 0, hookload carrying slack-off drag) that the fit must leave out.
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drillsim.config.loader import load_plan
from drillsim.torque_drag import torque_drag
from drillsim.trajectory import trajectory_from_config
from drillsim.tuning import bundle_at_depth

PLAN = ROOT / "configs" / "twin_well.yaml"
OUT = ROOT / "fielddata"
SEED = 20240917
NOISE = 0.02  # relative standard deviation
BIT_COEF = 0.35
SEGMENT = 10.0  # m
KLBF = 4448.221615260501  # N
KFTLBF = 1355.8179483314  # N m
FT = 0.3048


def _plan():
    loaded = load_plan(PLAN)
    traj = trajectory_from_config(loaded.plan.trajectory, loaded.base_dir)
    return loaded.plan, traj


def broomstick(rng) -> str:
    plan, traj = _plan()
    block = plan.rig.block_weight
    depths = np.arange(300.0, 2870.0 + 1e-9, 10.0)
    rows = []
    for d in depths:
        td = torque_drag(bundle_at_depth(plan, traj, d, SEGMENT), block_weight=block)
        rows.append([td.pick_up_hookload, td.slack_off_hookload, td.rotating_hookload,
                     td.off_bottom_torque])
    y = np.array(rows)
    y = y * (1.0 + NOISE * rng.standard_normal(y.shape))
    text = [[f"{d:.1f}", f"{a / 1e3:.2f}", f"{b / 1e3:.2f}", f"{c / 1e3:.2f}", f"{t / 1e3:.3f}"]
            for d, (a, b, c, t) in zip(depths, y)]
    for i in range(len(text)):
        if i % 3 == 1:
            text[i][4] = ""
    for col in (1, 2, 3):
        for i in rng.choice(len(text), 3, replace=False):
            text[i][col] = ""
    head = ["bit_depth_m", "pick_up_hookload_kN", "slack_off_hookload_kN",
            "rotating_hookload_kN", "off_bottom_torque_kNm"]
    return _csv(head, text)


def drilling_log(rng) -> str:
    plan, traj = _plan()
    block = plan.rig.block_weight
    bit_d = float(plan.string[-1].diameter)
    depths = np.arange(1500.0, 2870.0 + 1e-9, 2.0)
    n = depths.size
    s = (depths - depths[0]) / (depths[-1] - depths[0])
    wob = 1e3 * (80 + 30 * np.sin(2 * np.pi * 3.3 * s) + 12 * np.sin(2 * np.pi * 11.7 * s + 1))
    rpm = 110 + 25 * np.sin(2 * np.pi * 2.1 * s + 0.4)
    rop = 18 + 0.12 * (wob / 1e3 - 80) + 0.05 * (rpm - 110)  # m/h, for show only
    slide = (depths >= 2200) & (depths < 2240)
    hook = np.empty(n)
    torque = np.empty(n)
    for k, d in enumerate(depths):
        td = torque_drag(bundle_at_depth(plan, traj, d, SEGMENT), wob=wob[k],
                         tob=BIT_COEF * wob[k] * bit_d / 3.0, block_weight=block)
        if slide[k]:
            # sliding: no rotation, the hookload carries slack-off drag, reactive torque
            hook[k] = td.slack_off_hookload
            torque[k] = 0.3 * BIT_COEF * wob[k] * bit_d / 3.0
        else:
            hook[k] = td.rotating_hookload
            torque[k] = td.off_bottom_torque
    rpm = np.where(slide, 0.0, rpm)
    hook = hook * (1.0 + NOISE * rng.standard_normal(n))
    torque = torque * (1.0 + NOISE * rng.standard_normal(n))
    wob_meas = wob * (1.0 + 0.5 * NOISE * rng.standard_normal(n))
    rpm = np.where(slide, 0.0, rpm + 0.3 * rng.standard_normal(n))  # logged rpm jitters
    head = ["md_m", "hookload_klbf", "wob_klbf", "surface_torque_kftlbf", "surface_rpm",
            "rop_ft_per_h", "bit_diameter_in"]
    text = [[f"{d:.1f}", f"{h / KLBF:.2f}", f"{w / KLBF:.2f}", f"{t / KFTLBF:.3f}",
             f"{r:.1f}", f"{p / FT:.1f}", "8.75"]
            for d, h, w, t, r, p in zip(depths, hook, wob_meas, torque, rpm, rop)]
    return _csv(head, text)


def _csv(head, rows) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(head)
    w.writerows(rows)
    return buf.getvalue()


def generate() -> dict[str, str]:
    rng = np.random.default_rng(SEED)
    return {"twin_broomstick.csv": broomstick(rng), "twin_drilling_log.csv": drilling_log(rng)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="regenerate in memory and compare with the files in fielddata/")
    args = ap.parse_args(argv)
    files = generate()
    if args.check:
        bad = [n for n, t in files.items() if (OUT / n).read_text() != t]
        for n in bad:
            print(f"{OUT / n} differs from what the script generates", file=sys.stderr)
        return 1 if bad else 0
    OUT.mkdir(exist_ok=True)
    for name, text in files.items():
        (OUT / name).write_text(text)
        print(f"wrote {OUT / name} ({text.count(chr(10)) - 1} rows)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
