#!/usr/bin/env python
"""Run the drillsim cases of the Well B validation and write its data, figure and table.

    python scripts/validation/run_well_b.py [--workers 2] [--no-rpm]

Cases (120 s; 200 s for those that settle, see SETTLING_CASES; configs/validation/aarsnes_shor_well_b.yaml changed in memory):

* shipped        the plan as committed (threshold law, the peer's 1.5 rad/s band).
* band_<w>       every threshold_speed scaled by w / 1.5 (w in rad/s: 0.01, 0.1, 0.2),
                 the peer's narrowed-band runs.
* element_law    the plan with `law` and `threshold_speed` removed: drillsim's element
                 law, i.e. the plan as drillsim ran it before the threshold law existed.
* ratio_<r>      each section's kinetic factor = r x its static factor (threshold law),
                 the peer's fRat sweep.
* rpm_<n>        surface_rpm = n (60, 80, 100), the peer's speed sweep.

Writes docs/validation/data/aarsnes_shor_well_b_drillsim.json (metrics with the
definitions and code of compare_well_b.py, over the last 60 s of each run; for
element_law and the narrowed band also over the peer's 10-70 s start-up window),
docs/validation/aarsnes_shor_well_b.png and the table between the markers
<!-- table:start --> / <!-- table:end --> of docs/validation/aarsnes_shor_well_b.md.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))

from compare_well_b import (  # noqa: E402
    DEFAULT_PEER_JSON,
    RPM_PER_RAD_S,
    SERIES,
    drillsim_metrics,
)

PLAN = ROOT / "configs/validation/aarsnes_shor_well_b.yaml"
OUT_JSON = ROOT / "docs/validation/data/aarsnes_shor_well_b_drillsim.json"
FIGURE = ROOT / "docs/validation/aarsnes_shor_well_b.png"
DOC = ROOT / "docs/validation/aarsnes_shor_well_b.md"
TABLE_START, TABLE_END = "<!-- table:start -->", "<!-- table:end -->"

PEER_BAND_RAD_S = 1.5  # their oThres, the band the shipped threshold_speeds stand for
BANDS_RAD_S = (0.01, 0.1, 0.2)
RATIOS = (0.5, 0.6, 0.65, 0.7, 0.75, 0.8, 0.9, 1.0)
RPMS = (60, 80, 100)
SETTLED_WINDOW_S = 20.0  # "settled": bit-speed range over the last 20 s
# Cases whose oscillation dies out run as long as the peer's runs (200 s), so that
# both are measured over 140-200 s; the limit cycles are measured over 60-120 s.
SETTLING_CASES = ("band_0.01", "band_0.1", "element_law", "ratio_1.0")
PEER_DURATION_S = 200.0


# --------------------------------------------------------------------------- cases
def _sections(plan: dict) -> list[dict]:
    return [s["friction"] for s in plan["wellbore"] if "friction" in s]


def _narrow_band(plan: dict, band_rad_s: float) -> None:
    for friction in _sections(plan):
        if "threshold_speed" in friction:
            friction["threshold_speed"] *= band_rad_s / PEER_BAND_RAD_S


def _element_law(plan: dict, _unused: None = None) -> None:
    for friction in _sections(plan):
        friction.pop("law", None)
        friction.pop("threshold_speed", None)


def _kinetic_ratio(plan: dict, ratio: float) -> None:
    for friction in _sections(plan):
        friction["kinetic"] = ratio * friction["static"]


def _rpm(plan: dict, rpm: float) -> None:
    plan["operation"]["surface_rpm"] = rpm


def case_list(with_rpm: bool = True) -> list[tuple[str, str, object]]:
    """(case name, peer run name, change to the plan dict or None for the file as is)."""
    cases: list[tuple[str, str, object]] = [("shipped", "shipped", None)]
    for w in BANDS_RAD_S:
        peer = "narrow_band_0.01" if w == 0.01 else f"band_{w:g}"
        cases.append((f"band_{w:g}", peer, ("band", w)))
    cases.append(("element_law", "shipped", ("element", None)))
    for r in RATIOS:
        cases.append((f"ratio_{r}", f"fRat_{r}", ("ratio", r)))
    if with_rpm:
        for n in RPMS:
            cases.append((f"rpm_{n}", f"rpm_{n}", ("rpm", n)))
    return cases


CHANGES = {"band": _narrow_band, "element": _element_law, "ratio": _kinetic_ratio,
           "rpm": _rpm}


def load_case(change, duration_s: float | None = None):
    """The LoadedPlan of a case: the file itself for the shipped case, else its YAML
    changed in memory (comments are lost, values are the file's); `duration_s`
    replaces simulation.duration."""
    from drillsim import api
    from drillsim.config.loader import load_plan_text

    overrides = [] if duration_s is None else [f"simulation.duration={duration_s}"]
    if change is None:
        return api.load(PLAN, overrides)
    kind, arg = change
    plan = yaml.safe_load(PLAN.read_text())
    CHANGES[kind](plan, arg)
    return load_plan_text(yaml.safe_dump(plan, sort_keys=False), PLAN.parent, str(PLAN),
                          overrides)


def settled_range_rpm(path: Path, window_s: float = SETTLED_WINDOW_S) -> float:
    """max - min of the bit speed (rpm) over the last `window_s` seconds."""
    import h5py

    with h5py.File(path, "r") as f:
        t = f["time"][:]
        w = f["bit/angular_velocity"][:] * RPM_PER_RAD_S
    keep = t >= t[-1] - window_s - 1e-9
    return float(w[keep].max() - w[keep].min())


def case_metrics(path: Path, transient_window: list[float] | None) -> dict:
    """The metrics of one drillsim run: last 60 s, settled range, optional transient."""
    out = {"metrics": drillsim_metrics(path),
           "bit_rpm_range_last_20s": settled_range_rpm(path)}
    if transient_window is not None:
        out["metrics_transient"] = drillsim_metrics(
            path, t_from=transient_window[0], t_to=transient_window[1])
    return out


def run_case(job: tuple[str, object, Path, list[float] | None]) -> tuple[str, dict]:
    from drillsim import simulation

    name, change, folder, transient_window = job
    path = folder / f"{name}.h5"
    duration = PEER_DURATION_S if name in SETTLING_CASES else None
    simulation.run(load_case(change, duration), path, overwrite=True)
    return name, case_metrics(path, transient_window)


# --------------------------------------------------------------------------- figure
def _first_start(metrics: dict) -> float:
    return metrics["cycles"][0]["start_s"] if metrics["cycles"] else metrics["window_s"][0]


def write_figure(shipped_h5: Path, results: dict, peer_runs: dict) -> None:
    import h5py
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    peer = np.genfromtxt(SERIES["shipped"], delimiter=",", names=True)
    with h5py.File(shipped_h5, "r") as f:
        t = f["time"][:]
        bit = f["bit/angular_velocity"][:] * RPM_PER_RAD_S
        torque = f["surface/torque"][:] / 1e3
    # Both series from their first cycle start in the last 60 s (the peer's 200 s run
    # and drillsim's 120 s run are at different times): 40 s from there.
    t0_peer = _first_start(peer_runs["shipped"]["metrics"])
    t0_ours = _first_start(results["shipped"]["metrics"])
    span = 40.0
    mp = (peer["time_s"] >= t0_peer - 2) & (peer["time_s"] <= t0_peer + span)
    mo = (t >= t0_ours - 2) & (t <= t0_ours + span)

    fig, axes = plt.subplots(3, 1, figsize=(8, 10))
    ax = axes[0]
    ax.plot(peer["time_s"][mp] - t0_peer, peer["bit_rpm"][mp], label="peer (Octave)")
    ax.plot(t[mo] - t0_ours, bit[mo], "--", label="drillsim")
    ax.set_ylabel("bit speed (rpm)")
    ax.set_title("(a) shipped case: bit speed, from the first cycle start of the last 60 s")
    ax.legend(loc="upper right")
    ax = axes[1]
    ax.plot(peer["time_s"][mp] - t0_peer, peer["surface_torque_kNm"][mp], label="peer")
    ax.plot(t[mo] - t0_ours, torque[mo], "--", label="drillsim")
    ax.set_ylabel("surface torque (kN m)")
    ax.set_xlabel("time from the cycle start (s)")
    ax.set_title("(b) shipped case: surface torque")
    ax = axes[2]
    ratios = list(RATIOS)
    ours_p = [results[f"ratio_{r}"]["metrics"]["period_s"] for r in ratios]
    peer_p = [peer_runs[f"fRat_{r}"]["metrics"]["period_s"] for r in ratios]
    ours_s = [results[f"ratio_{r}"]["metrics"]["stuck_fraction"] for r in ratios]
    peer_s = [peer_runs[f"fRat_{r}"]["metrics"]["stuck_fraction"] for r in ratios]
    nan = float("nan")
    ax.plot(ratios, [nan if p is None else p for p in peer_p], "o-", color="C0",
            label="period, peer")
    ax.plot(ratios, [nan if p is None else p for p in ours_p], "s--", color="C1",
            label="period, drillsim")
    ax.set_xlabel("kinetic / static friction ratio")
    ax.set_ylabel("stick-slip period (s)")
    ax.set_title("(c) ratio sweep (no period: the oscillation dies out)")
    ax2 = ax.twinx()
    ax2.plot(ratios, peer_s, "o:", color="C2", label="stuck fraction, peer")
    ax2.plot(ratios, ours_s, "s:", color="C3", label="stuck fraction, drillsim")
    ax2.set_ylabel("stuck fraction (|bit| < 1 rpm)")
    ax2.set_ylim(0, 0.6)
    lines = ax.get_lines() + ax2.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(FIGURE, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------- table
def _f(value, fmt: str) -> str:
    return "-" if value is None else fmt.format(value)


def _row(label: str, m: dict) -> str:
    return (f"| {label} | {_f(m['period_s'], '{:.2f}')} | "
            f"{m['surface_torque_min_kNm']:.2f}-{m['surface_torque_max_kNm']:.2f} | "
            f"{max(m['bit_rpm_min'], 0.0):.1f}-{m['bit_rpm_max']:.1f} | "
            f"{m['stuck_fraction']:.3f} |")


def table_markdown(results: dict, cases, peer_runs: dict) -> str:
    lines = ["Metrics over the last 60 s of each run: the peer's 140-200 s of 200 s; "
             "drillsim's 60-120 s of 120 s for the limit cycles and 140-200 s of 200 s for "
             f"{', '.join(SETTLING_CASES)}. Period '-': no cycle (the oscillation has died "
             "out).", "",
             "| case | model | period (s) | surface torque (kN m) | bit speed (rpm) | "
             "stuck fraction |", "|---|---|---|---|---|---|"]
    for name, peer_name, _ in cases:
        ours = results[name]["metrics"]
        peer = peer_runs[peer_name]["metrics"]
        label = name if name != "element_law" else "element_law (peer: shipped)"
        lines.append(_row(f"{label} | peer", peer))
        lines.append(_row(f"{label} | drillsim", ours))
    lines.append("")
    lines.append("Start-up window 10-70 s, against the peer's narrowed band (0.01 rad/s), "
                 "the like-for-like case of the element law:")
    lines.append("")
    lines.append("| case | model | period (s) | surface torque (kN m) | bit speed (rpm) | "
                 "stuck fraction |")
    lines.append("|---|---|---|---|---|---|")
    peer_tr = peer_runs["narrow_band_0.01"]["metrics_transient"]
    lines.append(_row("narrow_band_0.01 | peer", peer_tr))
    for name in ("band_0.01", "element_law"):
        lines.append(_row(f"{name} | drillsim", results[name]["metrics_transient"]))
    lines.append("")
    lines.append("Bit-speed range over the last 20 s of drillsim's runs (rpm): "
                 + ", ".join(f"{n} {results[n]['bit_rpm_range_last_20s']:.2f}"
                             for n, _, _ in cases) + ".")
    body = "\n".join(lines)
    return (f"{TABLE_START}\n<!-- written by scripts/validation/run_well_b.py from "
            f"docs/validation/data/*.json; do not edit by hand -->\n{body}\n{TABLE_END}")


def write_table(table: str) -> None:
    text = DOC.read_text()
    a, b = text.index(TABLE_START), text.index(TABLE_END) + len(TABLE_END)
    DOC.write_text(text[:a] + table + text[b:])


# --------------------------------------------------------------------------- main
def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--workers", type=int, default=2, help="parallel runs (at most 2)")
    ap.add_argument("--no-rpm", action="store_true", help="skip the rpm sweep")
    args = ap.parse_args()
    workers = max(1, min(2, args.workers))

    peer_runs = {r["name"]: r for r in json.loads(DEFAULT_PEER_JSON.read_text())["runs"]}
    transient = peer_runs["narrow_band_0.01"]["metrics_transient"]["window_s"]
    cases = case_list(with_rpm=not args.no_rpm)
    with tempfile.TemporaryDirectory(prefix="well_b_") as tmp:
        folder = Path(tmp)
        jobs = [(name, change, folder,
                 transient if name in ("band_0.01", "element_law") else None)
                for name, _, change in cases]
        with ProcessPoolExecutor(max_workers=workers) as pool:
            results = dict(pool.map(run_case, jobs))
        write_figure(folder / "shipped.h5", results, peer_runs)

    data = {
        "description": "drillsim runs of configs/validation/aarsnes_shor_well_b.yaml and its "
                       "variants, for comparison with aarsnes_shor_well_b_peer.json; written "
                       "by scripts/validation/run_well_b.py",
        "metric_definitions": "scripts/validation/compare_well_b.py (limit_cycle_metrics); "
                              "metrics: last 60 s of each run (120 s; 200 s for the cases that "
                              "settle, as the peer's); metrics_transient: the "
                              "peer's 10-70 s window; bit_rpm_range_last_20s: max - min of the "
                              "bit speed over the last 20 s",
        "plan": "configs/validation/aarsnes_shor_well_b.yaml",
        "runs": [{"name": name, "peer_run": peer_name,
                  "duration_s": PEER_DURATION_S if name in SETTLING_CASES else 120.0,
                  "change": None if change is None else {change[0]: change[1]},
                  **results[name]} for name, peer_name, change in cases],
    }
    OUT_JSON.write_text(json.dumps(data, indent=1) + "\n")
    write_table(table_markdown(results, cases, peer_runs))
    print(f"wrote {OUT_JSON.relative_to(ROOT)}, {FIGURE.relative_to(ROOT)}, "
          f"table of {DOC.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
