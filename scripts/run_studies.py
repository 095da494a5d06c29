#!/usr/bin/env python
"""Run the studies of configs/studies/ and write their figure and table to docs/studies/.

    python scripts/run_studies.py agitator_sliding     # paper section 8
    python scripts/run_studies.py stick_slip_map       # the 2012 stick-slip finding
    python scripts/run_studies.py all [--workers 2]

Each study runs through `drillsim sweep` (drillsim.sweep: resumable, so a rerun only
re-plots), then this script reads its summary.csv and writes
docs/studies/<study>.png and docs/studies/<study>.md.
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "configs" / "studies"
DOCS = ROOT / "docs" / "studies"


def _num(text: str) -> float:
    from drillsim.units import to_plan_unit

    try:
        return float(text)
    except ValueError:
        return to_plan_unit(text, "force")


def read_rows(summary: Path) -> list[dict]:
    with open(summary, newline="") as fh:
        rows = list(csv.DictReader(fh))
    bad = [r for r in rows if r.get("status") not in ("ok", "skipped", "done", "complete")]
    if bad:
        print(f"warning: {len(bad)} case(s) did not finish: {[r.get('error') for r in bad][:3]}")
    return [r for r in rows if r not in bad]


def value(row: dict, key: str) -> float:
    text = row.get(key, "")
    return float(text) if text not in ("", "None", "nan") else math.nan


def run(name: str, workers: int | None) -> Path:
    from drillsim.sweep import load_study, run_study

    study = load_study(STUDIES / f"{name}.yaml")
    return Path(run_study(study, workers=workers))


# --------------------------------------------------------------------------- agitator
def agitator_report(summary: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_rows(summary)
    fkey, akey, pkey = ("string.agitator.frequency", "string.agitator.force_amplitude",
                        "string.4.length")
    table = {}
    for r in rows:
        f = float(r[fkey])
        amp = _num(r[akey])
        place = float(r[pkey]) + 18 + 8 + 0.3  # pipe below the agitator + BHA = distance to bit
        table[(place, amp, f)] = r
    places = sorted({k[0] for k in table})
    amps = sorted({k[1] for k in table})
    freqs = sorted({k[2] for k in table})
    fig, axes = plt.subplots(1, len(places), figsize=(4.2 * len(places), 3.8), sharey=True,
                             constrained_layout=True)
    axes = list(axes) if len(places) > 1 else [axes]
    for ax, place in zip(axes, places):
        for amp in amps:
            ys = [value(table[(place, amp, f)], "weight_transfer_ratio") for f in freqs]
            ax.plot(freqs, ys, "o-", label=f"{amp / 1e3:.0f} kN" if amp else "no agitator")
        ax.set_title(f"agitator {place:.0f} m behind the bit")
        ax.set_xlabel("agitator frequency (Hz)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("weight transfer ratio (downhole / surface WOB)")
    axes[-1].legend()
    fig.suptitle("Slide drilling the horizontal well at 60 kN surface WOB (last 20 s of 40 s)")
    DOCS.mkdir(parents=True, exist_ok=True)
    fig.savefig(DOCS / "agitator_sliding.png", dpi=110)
    plt.close(fig)

    lines = ["# Agitator study while sliding (paper section 8)", "",
             "Produced by `python scripts/run_studies.py agitator_sliding` from "
             "`configs/studies/agitator_sliding.yaml`: the shipped horizontal well slide "
             "drilling (top drive locked, mud motor turning the bit) with the autodriller "
             "holding 60 kN of surface WOB; means over the last 20 s of 40 s.", "",
             "![weight transfer](agitator_sliding.png)", ""]
    for place in places:
        base = next(value(table[(place, 0.0, f)], "weight_transfer_ratio") for f in freqs)
        lines += [f"## Agitator {place:.0f} m behind the bit", "",
                  "| amplitude | frequency (Hz) | downhole WOB (kN) | surface WOB (kN) | "
                  "weight transfer ratio | gain over no agitator | ROP (m/h) |",
                  "|---|---|---|---|---|---|---|"]
        for amp in amps:
            for f in freqs:
                r = table[(place, amp, f)]
                wtr = value(r, "weight_transfer_ratio")
                lines.append(
                    f"| {amp / 1e3:.0f} kN | {f:g} | {value(r, 'wob_mean') / 1e3:.1f} | "
                    f"{value(r, 'surface_wob_mean') / 1e3:.1f} | {wtr:.3f} | {wtr / base:.2f}x | "
                    f"{value(r, 'rop_mean') * 3600:.2f} |")
                if amp == 0.0:
                    break  # without the tool the frequency does not matter
        lines.append("")
    # equal-energy comparison: F_a^2 f constant
    lines += ["## Equal pulse power (F_a² f constant)", "",
              "| placement | 40 kN at 5 Hz | 20 kN at 20 Hz |", "|---|---|---|"]
    for place in places:
        try:
            low = value(table[(place, 40e3, 5.0)], "weight_transfer_ratio")
            high = value(table[(place, 20e3, 20.0)], "weight_transfer_ratio")
            lines.append(f"| {place:.0f} m | {low:.3f} | {high:.3f} |")
        except KeyError:
            pass
    (DOCS / "agitator_sliding.md").write_text("\n".join(lines) + "\n")


# --------------------------------------------------------------------------- stick-slip
def stick_slip_report(summary: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    rows = read_rows(summary)
    ckey, rkey, wkey = "top_drive.control", "operation.surface_rpm", "operation.wob_setpoint"
    controls = sorted({r[ckey] for r in rows}, key=lambda c: ["pi", "soft_torque"].index(c))
    rpms = sorted({float(r[rkey]) for r in rows})
    wobs = sorted({_num(r[wkey]) for r in rows})
    grid = {(r[ckey], float(r[rkey]), _num(r[wkey])): r for r in rows}
    fig, axes = plt.subplots(1, len(controls), figsize=(5.2 * len(controls), 4.2),
                             constrained_layout=True)
    axes = list(axes) if len(controls) > 1 else [axes]
    for ax, control in zip(axes, controls):
        sev = np.array([[value(grid[(control, rpm, w)], "stick_slip_severity") for rpm in rpms]
                        for w in wobs])
        im = ax.imshow(sev, origin="lower", aspect="auto", cmap="magma_r", vmin=0, vmax=2,
                       extent=[rpms[0] - 10, rpms[-1] + 10, wobs[0] / 1e3 - 10, wobs[-1] / 1e3 + 10])
        for i, w in enumerate(wobs):
            for j, rpm in enumerate(rpms):
                ax.text(rpm, w / 1e3, f"{sev[i, j]:.2f}", ha="center", va="center", fontsize=8,
                        color="white" if sev[i, j] > 1 else "black")
        ax.set_title(f"top drive control: {control}")
        ax.set_xlabel("surface speed (rpm)")
        ax.set_ylabel("WOB set point (kN)")
    fig.colorbar(im, ax=axes, label="stick-slip severity (max - min) / (2 mean) of bit speed")
    DOCS.mkdir(parents=True, exist_ok=True)
    fig.savefig(DOCS / "stick_slip_map.png", dpi=110)
    plt.close(fig)
    lines = ["# Stick-slip map: surface rpm x WOB, PDC bit, rotary (the 2012 finding)", "",
             "Produced by `python scripts/run_studies.py stick_slip_map` from "
             "`configs/studies/stick_slip_map.yaml`: the horizontal well drilled rotary "
             "without a mud motor; Yigit bit-rock law with the velocity-weakening torque of "
             "MODEL.md 4; means over the last 20 s of 40 s.", "",
             "![stick-slip map](stick_slip_map.png)", "",
             "| control | rpm | WOB set point (kN) | severity | bit stuck fraction | "
             "bit rpm min-max | mean WOB (kN) | ROP (m/h) |", "|---|---|---|---|---|---|---|---|"]
    for control in controls:
        for w in wobs:
            for rpm in rpms:
                r = grid[(control, rpm, w)]
                lines.append(
                    f"| {control} | {rpm:g} | {w / 1e3:.0f} | {value(r, 'stick_slip_severity'):.2f} | "
                    f"{value(r, 'bit_stuck_fraction'):.2f} | {value(r, 'bit_rpm_min'):.0f}-"
                    f"{value(r, 'bit_rpm_max'):.0f} | {value(r, 'wob_mean') / 1e3:.1f} | "
                    f"{value(r, 'rop_mean') * 3600:.1f} |")
    if len(controls) == 2:
        a, b = controls
        pairs = [(value(grid[(a, rpm, w)], "stick_slip_severity"),
                  value(grid[(b, rpm, w)], "stick_slip_severity")) for rpm in rpms for w in wobs]
        lower = sum(1 for x, y in pairs if y < x)
        lines += ["", f"Mean severity over the map: {a} {np.mean([p[0] for p in pairs]):.2f}, "
                      f"{b} {np.mean([p[1] for p in pairs]):.2f}; {b} is lower at {lower} of "
                      f"{len(pairs)} set points."]
    (DOCS / "stick_slip_map.md").write_text("\n".join(lines) + "\n")


REPORTS = {"agitator_sliding": agitator_report, "stick_slip_map": stick_slip_report}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", choices=[*REPORTS, "all"])
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    names = list(REPORTS) if args.study == "all" else [args.study]
    for name in names:
        summary = run(name, args.workers)
        REPORTS[name](summary)
        print(f"wrote {DOCS / (name + '.md')} and {DOCS / (name + '.png')}")


if __name__ == "__main__":
    main()
