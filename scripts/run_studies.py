#!/usr/bin/env python
"""Run the studies of configs/studies/ and write their figure and table to docs/studies/.

    python scripts/run_studies.py agitator_sliding     # paper section 8
    python scripts/run_studies.py stick_slip_map       # the 2012 stick-slip finding
    python scripts/run_studies.py offbottom_stick_slip # threshold law, rotating off bottom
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
AGITATOR_KEYS = ("string.agitator.frequency", "string.agitator.force_amplitude",
                 "string.4.length")
AGITATOR_BELOW = 18 + 8 + 0.3  # m: MWD collar + motor + bit below the pipe string.4


def agitator_place(row: dict) -> float:
    """The agitator's distance to the bit, m: the pipe below it plus the BHA."""
    return float(row[AGITATOR_KEYS[2]]) + AGITATOR_BELOW


def agitator_line(amp: float, f: float, r: dict, base: float) -> str:
    """One row of the placement table (tests/studies/test_agitator_table.py reads these
    back); `base` is the weight transfer ratio without the tool at the same placement."""
    wtr = value(r, "weight_transfer_ratio")
    return (f"| {amp / 1e3:.0f} kN | {f:g} | {value(r, 'wob_mean') / 1e3:.1f} | "
            f"{value(r, 'surface_wob_mean') / 1e3:.1f} | {wtr:.3f} | {wtr / base:.2f}x | "
            f"{value(r, 'rop_mean') * 3600:.2f} |")


def static_slackoff_curve(buckling: str, points: int = 41) -> dict:
    """Static sliding of the shipped horizontal well: WOB at the bit against the surface
    WOB (the friction-free hanging hookload minus the sliding hookload, as the summary's
    surface_wob), from 0 to the lock-up WOB, N. Keys: wob, surface_wob, lockup_wob,
    lockup_surface_wob, helical_from (MD where the helix starts at lock-up, or nan)."""
    import numpy as np

    from drillsim import api

    plan = ROOT / "configs" / "horizontal_well.yaml"
    sets = [f"simulation.buckling={buckling}"]
    base = api.torque_drag(plan, sets)
    lockup = base["buckling"]["lockup_wob"]
    hanging = base["rotating_hookload"]
    wobs = np.linspace(0.0, lockup, points)
    surface = [hanging - api.torque_drag(plan, sets, wob=float(w))["slack_off_hookload"]
               for w in wobs]
    at_lockup = api.torque_drag(plan, sets, wob=float(lockup))
    return {"wob": wobs.tolist(), "surface_wob": surface, "lockup_wob": lockup,
            "lockup_surface_wob": surface[-1],
            "helix_at_lockup": at_lockup["buckling"]["helical_intervals"]}


LATERAL_TOP = 1370.0  # m MD, the landing point of the shipped horizontal well


def lateral_state(run_file: Path, start: float = 20.0) -> tuple[float, float]:
    """(stuck fraction of the lateral's contacts, mean number of helical lateral nodes)
    over the summary window (t >= start) of a run file."""
    import h5py
    import numpy as np

    with h5py.File(run_file, "r") as f:
        # the along-string histories have their own, coarser time axis
        times = f["string/time"][...] if "string/time" in f else f["time"][...]
        window = times >= start
        lateral = f["string/md"][...] > LATERAL_TOP
        stuck = f["string/stuck"][window][:, lateral]
        helical = f["string/buckling"][window][:, lateral] == 2
    return float(stuck.mean()), float(helical.sum(axis=1).mean())


def slackoff_rows(summary: Path) -> dict:
    """{(buckling, agitator amplitude N, surface WOB set point N): row} of the companion."""
    table = {}
    for r in read_rows(summary):
        key = (r["simulation.buckling"], _num(r["string.agitator.force_amplitude"]),
               _num(r["operation.wob_setpoint"]))
        r["lateral_stuck"], r["lateral_helical"] = lateral_state(
            summary.parent / f"{r['case']}.h5")
        table[key] = r
    return table


def _where(intervals: list) -> str:
    """'85-1100, 1398-1884' (m MD) or 'none'."""
    return ", ".join(f"{top:.0f}-{bottom:.0f}" for top, bottom in intervals) or "none"


def slackoff_section(summary: Path) -> list[str]:
    """Figure and tables of bit WOB against surface WOB, buckling on and off; every
    number in the text comes from the runs and the static model."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = slackoff_rows(summary)
    static = {b: static_slackoff_curve(b) for b in ("helical_contact", "none")}
    setpoints = sorted({k[2] for k in table})
    amps = sorted({k[1] for k in table})
    fig, ax = plt.subplots(figsize=(7.0, 4.6), constrained_layout=True)
    styles = {"helical_contact": "-", "none": "--"}
    for b, curve in static.items():
        ax.plot([x / 1e3 for x in curve["surface_wob"]], [w / 1e3 for w in curve["wob"]],
                styles[b], color="0.4", label=f"static, buckling {b}")
        ax.plot(curve["lockup_surface_wob"] / 1e3, curve["lockup_wob"] / 1e3, "kx", ms=9)
    for b in ("helical_contact", "none"):
        for amp in amps:
            xs = [value(table[(b, amp, s)], "surface_wob_mean") / 1e3 for s in setpoints]
            ys = [value(table[(b, amp, s)], "wob_mean") / 1e3 for s in setpoints]
            label = (f"dynamic, {'agitator 40 kN 5 Hz' if amp else 'no agitator'}, "
                     f"buckling {b}")
            ax.plot(xs, ys, "o" + styles[b], label=label, mfc="none" if b == "none" else None)
    ax.set_xlabel("surface WOB: hanging hookload minus hookload (kN)")
    ax.set_ylabel("WOB at the bit (kN)")
    ax.set_title("Sliding the horizontal well: weight to the bit (x: static lock-up)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.savefig(DOCS / "agitator_sliding_slackoff.png", dpi=110)
    plt.close(fig)

    hel, plain = static["helical_contact"], static["none"]
    lines = ["## Weight to the bit against surface slack-off, with buckling", "",
             "Companion study `configs/studies/agitator_sliding_slackoff.yaml` (the "
             "autodriller holding 40 to 200 kN of surface WOB, 40 s, means over the last "
             "20 s; agitator 246 m behind the bit) and the static model "
             "(`drillsim torque-drag --wob`, sliding on bottom), each with Mitchell's "
             "helical contact force (`simulation.buckling: helical_contact`, the "
             "default) and without it (`none`).", "",
             "![bit WOB against surface WOB](agitator_sliding_slackoff.png)", "",
             "### Static lock-up", "",
             "| buckling | lock-up WOB at the bit (kN) | surface WOB at lock-up (kN) | "
             "surface WOB at 0 kN on the bit (kN) | helical intervals at lock-up (m MD) |",
             "|---|---|---|---|---|"]
    for b, curve in static.items():
        where = ", ".join(f"{top:.0f}-{bottom:.0f}" for top, bottom in
                          curve["helix_at_lockup"]) or "none"
        lines.append(f"| {b} | {curve['lockup_wob'] / 1e3:.1f} | "
                     f"{curve['lockup_surface_wob'] / 1e3:.1f} | "
                     f"{curve['surface_wob'][0] / 1e3:.1f} | {where} |")
    lines += ["", "### Dynamic sliding", "",
              "| surface WOB set point (kN) | buckling | agitator | surface WOB (kN) | "
              "WOB at the bit (kN) | weight transfer ratio | ROP (m/h) | lateral stuck | "
              "helical lateral nodes |",
              "|---|---|---|---|---|---|---|---|---|"]
    for s in setpoints:
        for b in ("helical_contact", "none"):
            for amp in amps:
                r = table[(b, amp, s)]
                lines.append(
                    f"| {s / 1e3:.0f} | {b} | {'40 kN, 5 Hz' if amp else 'off'} | "
                    f"{value(r, 'surface_wob_mean') / 1e3:.1f} | "
                    f"{value(r, 'wob_mean') / 1e3:.1f} | "
                    f"{value(r, 'weight_transfer_ratio'):.3f} | "
                    f"{value(r, 'rop_mean') * 3600:.2f} | {r['lateral_stuck']:.2f} | "
                    f"{r['lateral_helical']:.2f} |")
    top = setpoints[-1]
    no_ag = {b: value(table[(b, 0.0, top)], "wob_mean") for b in ("helical_contact", "none")}
    ag = {b: value(table[(b, amps[-1], top)], "wob_mean") for b in ("helical_contact", "none")}
    pairs = [(value(table[("helical_contact", a, s)], "wob_mean"),
              value(table[("none", a, s)], "wob_mean")) for a in amps for s in setpoints]
    largest = max(abs(x - y) for x, y in pairs)
    stuck = [table[k]["lateral_stuck"] for k in table if k[1] == 0.0]
    stuck_ag = [table[k]["lateral_stuck"] for k in table if k[1] != 0.0]
    helical = max(table[k]["lateral_helical"] for k in table)
    lines += ["", "### Reading", "",
              f"- Static (the whole string sliding, kinetic friction everywhere): the "
              f"helical contact force lowers the lock-up WOB from "
              f"{plain['lockup_wob'] / 1e3:.1f} kN to {hel['lockup_wob'] / 1e3:.1f} kN "
              f"({(1 - hel['lockup_wob'] / plain['lockup_wob']) * 100:.0f} % less). At "
              f"lock-up the whole hookload is set down ({hel['lockup_surface_wob'] / 1e3:.0f}"
              f" kN of surface WOB); the helical intervals then are "
              f"{_where(hel['helix_at_lockup'])} m MD with the contact force and "
              f"{_where(plain['helix_at_lockup'])} m MD without it (the vertical pipe "
              f"above the kick-off at 1100 m has a small vertical limit). The soft string "
              f"alone over-states the reach.",
              f"- Dynamic: the autodriller runs start from the friction-free hanging "
              f"equilibrium and the lateral's contacts stick "
              f"{min(stuck) * 100:.0f}-{max(stuck) * 100:.0f} % of the window without the "
              f"agitator ({min(stuck_ag) * 100:.0f}-{max(stuck_ag) * 100:.0f} % with it), so "
              f"the friction they carry is below the sliding value and the points lie above "
              f"the static curve; at {top / 1e3:.0f} kN the string barely moves (ROP "
              f"{value(table[('helical_contact', 0.0, top)], 'rop_mean') * 3600:.2f} m/h) "
              f"and the bit keeps most of the weight it started with. These "
              f"are not lock-up results: the static curve is the sliding bound.",
              f"- Buckling in the dynamic runs: the lateral's compression stays below its "
              f"helical load (at most {helical:.2f} helical lateral nodes on average), so "
              f"Mitchell's force changes the WOB at the bit by at most {largest / 1e3:.1f} kN "
              f"between `helical_contact` and `none`; the agitator, not the contact force, "
              f"sets the transfer here (at {top / 1e3:.0f} kN: "
              f"{no_ag['helical_contact'] / 1e3:.1f} kN without it, "
              f"{ag['helical_contact'] / 1e3:.1f} kN with it).",
              ""]
    return lines


def agitator_report(summary: Path, slackoff_summary: Path | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_rows(summary)
    fkey, akey, _ = AGITATOR_KEYS
    table = {}
    for r in rows:
        table[(agitator_place(r), _num(r[akey]), float(r[fkey]))] = r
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
             "holding 60 kN of surface WOB; means over the last 20 s of 40 s, with "
             "Mitchell's helical contact force on (`simulation.buckling: "
             "helical_contact`, the default since issue 15).", "",
             "![weight transfer](agitator_sliding.png)", ""]
    for place in places:
        base = next(value(table[(place, 0.0, f)], "weight_transfer_ratio") for f in freqs)
        lines += [f"## Agitator {place:.0f} m behind the bit", "",
                  "| amplitude | frequency (Hz) | downhole WOB (kN) | surface WOB (kN) | "
                  "weight transfer ratio | gain over no agitator | ROP (m/h) |",
                  "|---|---|---|---|---|---|---|"]
        for amp in amps:
            for f in freqs:
                lines.append(agitator_line(amp, f, table[(place, amp, f)], base))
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
    if slackoff_summary is not None:
        lines += [""] + slackoff_section(slackoff_summary)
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


# --------------------------------------------------------------------------- off bottom
OFFBOTTOM_STATIC = (0.24, 0.30)  # static friction of the cased and open section (base plan)
OFFBOTTOM_KINETIC_KEYS = ("wellbore.0.friction.kinetic", "wellbore.1.friction.kinetic")
STICK_SLIP_SEVERITY = 0.5  # above it a case counts as stick-slipping (period reported)


def kinetic_static_ratio(row: dict) -> float:
    """kinetic / static of a case; the same in both sections by construction."""
    ratios = [float(row[key]) / static
              for key, static in zip(OFFBOTTOM_KINETIC_KEYS, OFFBOTTOM_STATIC)]
    if abs(ratios[0] - ratios[1]) > 1e-9:
        raise ValueError(f"case {row['case']}: the sections' ratios differ: {ratios}")
    return round(ratios[1], 6)


def stick_slip_period(run_file: Path) -> float:
    """Period of the bit-speed cycle over the summary window (the last half), s: the mean
    time between the upward crossings of the mid speed (min + max) / 2, a crossing
    counted only after the speed fell below the lower quarter of its range (hysteresis,
    so that ripple near the mid speed is not a cycle). NaN with fewer than two."""
    import h5py
    import numpy as np

    with h5py.File(run_file, "r") as f:
        t = f["time"][:]
        omega = f["bit/angular_velocity"][:]
    window = t >= 0.5 * t[-1] - 1e-12
    t, omega = t[window], omega[window]
    low, high = float(np.min(omega)), float(np.max(omega))
    mid, rearm = 0.5 * (low + high), low + 0.25 * (high - low)
    crossings, armed = [], False
    for time, speed in zip(t, omega):
        if speed < rearm:
            armed = True
        elif armed and speed > mid:
            crossings.append(float(time))
            armed = False
    if len(crossings) < 2:
        return math.nan
    return (crossings[-1] - crossings[0]) / (len(crossings) - 1)


def offbottom_rows(summary: Path) -> dict:
    """{(surface rpm, kinetic/static ratio): the row of summary.csv, with the period}."""
    grid = {}
    for r in read_rows(summary):
        r = dict(r)
        severity = value(r, "stick_slip_severity")
        r["period"] = (stick_slip_period(summary.parent / f"{r['case']}.h5")
                       if severity > STICK_SLIP_SEVERITY else math.nan)
        grid[(float(r["operation.surface_rpm"]), kinetic_static_ratio(r))] = r
    return grid


def offbottom_line(rpm: float, ratio: float, r: dict, law: str = "threshold") -> str:
    """One row of the markdown table (the test reads these back)."""
    period = "-" if math.isnan(r["period"]) else f"{r['period']:.2f}"
    return (f"| {law} | {rpm:g} | {ratio:.1f} | {value(r, 'stick_slip_severity'):.2f} | "
            f"{value(r, 'bit_stuck_fraction'):.2f} | {value(r, 'bit_rpm_min'):.1f}-"
            f"{value(r, 'bit_rpm_max'):.1f} | {period} | "
            f"{value(r, 'surface_torque_mean') / 1e3:.2f} |")


def offbottom_report(summary: Path, element_summary: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    grid = offbottom_rows(summary)
    element = offbottom_rows(element_summary)
    rpms = sorted({k[0] for k in grid})
    ratios = sorted({k[1] for k in grid})
    panels = [("stick_slip_severity", "stick-slip severity\n(max - min) / (2 mean) of bit speed",
               0.0, 3.0), ("bit_stuck_fraction", "fraction of time the bit is stuck", 0.0, 1.0)]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for ax, (key, label, vmin, vmax) in zip(axes, panels):
        cells = np.array([[value(grid[(rpm, q)], key) for rpm in rpms] for q in ratios])
        im = ax.imshow(cells, origin="lower", aspect="auto", cmap="magma_r", vmin=vmin,
                       vmax=vmax)
        for i in range(len(ratios)):
            for j in range(len(rpms)):
                ax.text(j, i, f"{cells[i, j]:.2f}", ha="center", va="center", fontsize=8,
                        color="white" if cells[i, j] > 0.55 * vmax else "black")
        ax.set_xticks(range(len(rpms)), [f"{rpm:g}" for rpm in rpms])
        ax.set_yticks(range(len(ratios)), [f"{q:.1f}" for q in ratios])
        ax.set_xlabel("surface speed (rpm)")
        ax.set_ylabel("kinetic / static friction")
        fig.colorbar(im, ax=ax, label=label)
    fig.suptitle("Rotating off bottom, threshold friction law (v_t = 0.12 m/s): "
                 "last 45 s of 90 s")
    DOCS.mkdir(parents=True, exist_ok=True)
    fig.savefig(DOCS / "offbottom_stick_slip.png", dpi=110)
    plt.close(fig)

    lines = [
        "# Off-bottom stick-slip map: surface rpm x kinetic/static friction, threshold law",
        "",
        "Produced by `python scripts/run_studies.py offbottom_stick_slip` from "
        "`configs/studies/offbottom_stick_slip.yaml` (and, for the element-law contrast, "
        "`offbottom_stick_slip_element.yaml`): the shipped rotary horizontal well "
        "(`configs/horizontal_well_rotary.yaml`, PDC bit, no motor) rotating off bottom "
        "(`operation.mode: rotating_off_bottom`, PI top drive), 90 s with a 5 s ramp, "
        "metrics over the last 45 s. Both wellbore sections use `friction.law: threshold` "
        "with `threshold_speed` 0.12 m/s: the 1.5 rad/s low-speed band of Aarsnes & Shor "
        "(2018) at the 6.25 in tool-joint contact radius (0.079 m), i.e. 14.4 rpm of the "
        "string. Static friction stays 0.24 cased / 0.30 open; kinetic = ratio x static in "
        "both sections.",
        "",
        "Columns: severity (max - min) / (2 mean) of the bit speed; bit stuck fraction: "
        "time share with the bit slower than the stuck speed of the Yigit bit law "
        "(0.54 rad/s, 5.2 rpm; the summary's `bit_stuck_fraction`); period: mean time "
        "between upward crossings of the mid bit speed, given where severity > {STICK_SLIP_SEVERITY}; "
        "surface torque: mean.",
        "",
        "![off-bottom stick-slip map](offbottom_stick_slip.png)",
        "",
        "| law | rpm | kinetic/static | severity | bit stuck fraction | bit rpm min-max | "
        "period (s) | surface torque (kN m) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for q in ratios:
        for rpm in rpms:
            lines.append(offbottom_line(rpm, q, grid[(rpm, q)]))
    for (rpm, q), r in sorted(element.items()):
        lines.append(offbottom_line(rpm, q, r, law="element"))
    lines += ["", "## Reading", "", *offbottom_reading(grid, element, rpms, ratios)]
    (DOCS / "offbottom_stick_slip.md").write_text("\n".join(lines) + "\n")


def offbottom_reading(grid: dict, element: dict, rpms: list, ratios: list) -> list[str]:
    """The reading of the map; every number in it comes from the runs."""
    band_edge_rpm = 0.12 / (0.5 * 6.25 * 0.0254) * 60 / (2 * math.pi)  # v_t at the joints

    def sticks(r):
        return value(r, "stick_slip_severity") > STICK_SLIP_SEVERITY

    def bit_sticks(r):
        return value(r, "bit_stuck_fraction") > 0.1

    highest = {q: max((rpm for rpm in rpms if sticks(grid[(rpm, q)])), default=None)
               for q in ratios}
    lowest_steady = min((rpm for rpm in rpms
                         if all(not sticks(grid[(x, q)]) for x in rpms if x >= rpm
                                for q in ratios)), default=None)
    steady_severity = max(value(grid[(rpm, q)], "stick_slip_severity")
                          for rpm in rpms if lowest_steady is not None and rpm >= lowest_steady
                          for q in ratios)
    reach = "; ".join(f"{q:.1f}: {'none' if highest[q] is None else f'up to {highest[q]:g} rpm'}"
                      for q in ratios)
    stuck_ratios = [q for q in ratios if any(bit_sticks(grid[(rpm, q)]) for rpm in rpms)]
    lines = [
        f"- Where: unsteady rotation (severity > {STICK_SLIP_SEVERITY}) by kinetic/static "
        f"ratio: {reach}. From {lowest_steady:g} rpm up every case rotates steadily "
        "after one break-off and a ring-down of the torsional wave (severity at most "
        f"{steady_severity:.2f}), as the element law does (below). The band edge v_t is "
        f"{band_edge_rpm:.1f} rpm of the string at the tool joints, so stick-slip off "
        f"bottom is confined to surface speeds below {lowest_steady:g} rpm, "
        f"{lowest_steady / band_edge_rpm:.1f} times the band edge: the "
        "string has to come back into the band to stick again, and the torsional "
        "overshoot after a slip reaches it only at low mean speed.",
        "- The bit sticks (stuck fraction > 0.1) at ratios "
        + ", ".join(f"{q:.1f}" for q in stuck_ratios)
        + "; at ratio 0.9 the 15 rpm case oscillates "
        f"({value(grid[(15.0, 0.9)], 'bit_rpm_min'):.1f}-"
        f"{value(grid[(15.0, 0.9)], 'bit_rpm_max'):.1f} rpm, period "
        f"{grid[(15.0, 0.9)]['period']:.2f} s) without the bit stopping; at ratio 1.0 "
        "(no drop from static to kinetic friction) nothing sticks after the break-off.",
    ]
    for rpm in rpms:
        cycling = [q for q in ratios if bit_sticks(grid[(rpm, q)])]
        if len(cycling) >= 2:
            lines.append(
                f"- Ratio trend at {rpm:g} rpm: as the ratio rises "
                + ", ".join(f"{q:.1f}" for q in cycling) + ", the peak bit speed falls "
                + ", ".join(f"{value(grid[(rpm, q)], 'bit_rpm_max'):.0f}" for q in cycling)
                + " rpm and the period shortens "
                + ", ".join(f"{grid[(rpm, q)]['period']:.1f}" for q in cycling) + " s.")
    for q in ratios:
        cycling = [rpm for rpm in rpms if bit_sticks(grid[(rpm, q)])]
        if len(cycling) >= 2:
            lines.append(
                f"- Speed trend at ratio {q:.1f}: at "
                + ", ".join(f"{rpm:g}" for rpm in cycling) + " rpm the period is "
                + ", ".join(f"{grid[(rpm, q)]['period']:.1f}" for rpm in cycling) + " s.")
            break
    for (rpm, q), r in sorted(element.items()):
        lines.append(
            f"- Element law at {rpm:g} rpm, ratio {q:.1f}: severity "
            f"{value(r, 'stick_slip_severity'):.2f}, bit stuck fraction "
            f"{value(r, 'bit_stuck_fraction'):.2f} (threshold law: "
            f"{value(grid[(rpm, q)], 'stick_slip_severity'):.2f}, "
            f"{value(grid[(rpm, q)], 'bit_stuck_fraction'):.2f}).")
    lines += [
        "- Against the peer (Aarsnes & Shor 2018: off-bottom stick-slip persists for any "
        "kinetic/static ratio below 1 with their wide low-speed band): the same switch "
        "reproduces it qualitatively, stick-slip needs a drop (ratio < 1) and deepens as "
        "the drop grows, but in this well only at the lowest surface speeds, and at ratio "
        "0.9 only as an oscillation without the bit stopping. The period grows as the "
        "surface speed falls and as the drop grows (a longer wind-up to break the larger "
        "static excess at a slower rate), and the slip's peak bit speed grows with the "
        "drop; we compared these directions only, not the peer's numbers.",
    ]
    return lines



REPORTS = {"agitator_sliding": agitator_report, "stick_slip_map": stick_slip_report,
           "offbottom_stick_slip": offbottom_report}
# studies run with a report's own study and handed to it after its summary
COMPANIONS = {"offbottom_stick_slip": ("offbottom_stick_slip_element",),
              "agitator_sliding": ("agitator_sliding_slackoff",)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", choices=[*REPORTS, "all"])
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    names = list(REPORTS) if args.study == "all" else [args.study]
    for name in names:
        summary = run(name, args.workers)
        companions = [run(other, args.workers) for other in COMPANIONS.get(name, ())]
        REPORTS[name](summary, *companions)
        print(f"wrote {DOCS / (name + '.md')} and {DOCS / (name + '.png')}")


if __name__ == "__main__":
    main()
