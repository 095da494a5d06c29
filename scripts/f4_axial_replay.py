#!/usr/bin/env python
"""Axial replay of one trip of the Volve F-4 rig time log (issue 17 part 4).

    python scripts/f4_axial_replay.py [--trip N] [--trips 1,2,4,5] [--block-path pchip,linear]
        [--mu-cased MU --mass-scale S] [--segment-length 30] [--max-strokes N]
        [--plot docs/f4_axial_replay.png] [--json] [--plan PLAN] [--log LOG]

Each stroke of the trip (the string moved one way between two in-slips samples) is run
by drillsim's own `operation.replay` with the recorded block position
(drillsim.tuning.axial_replay). mu_cased and the mass scale are fitted to --trips as
`drillsim tune-friction --trips 1,2,4,5` does (all-trips fit, block weight from the
slips) unless both are given. Prints a table of the RMS and mean of
(predicted - measured) over the trip's moving samples for the dynamic replay (at the
sample times, and averaged over the log's hookload sampling interval) and for the static
soft-string model at the same friction; --json prints the numbers (SI); --plot the
figure (measured dots, dynamic lines, static crosses; residuals below).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from drillsim.tuning.axial_replay import BLOCK_PATHS, axial_replay  # noqa: E402

PLAN = ROOT / "configs" / "volve_f4_trips.yaml"
LOG = ROOT.parent / "shared" / "fielddata" / "volve_F4_rig_time_2016.csv"
FIGURE = ROOT / "docs" / "f4_axial_replay.png"


def report(results: dict, wall: float) -> dict:
    """The --json object (SI): per block path the dynamic statistics, and the static."""
    first = next(iter(results.values()))
    out = {
        "trip": first.trip, "direction": first.direction,
        "mu_cased": first.mu_cased, "mu_open": first.mu_open, "mass_scale": first.mass_scale,
        "friction_source": first.friction_source, "segment_length": first.segment_length,
        "n_strokes_trip": first.n_strokes_trip, "n_strokes": len(first.runs),
        "n_samples": int(first.sample_index.size),
        "n_nodes": sorted({r.n_nodes for r in first.runs}),
        "hookload_sampling_interval_s": first.window,
        "static": first.stats("static"),
        "dynamic": {}, "notes": list(first.notes), "wall_time_s": wall,
    }
    for kind, res in results.items():
        out["dynamic"][kind] = {
            "at_samples": res.stats("dynamic"), "window_mean": res.stats("dynamic_mean"),
            "run_wall_time_s": float(sum(r.wall_time for r in res.runs)),
            "wall_time_s": res.wall_time}
    return out


def table(d: dict) -> str:
    kn = 1e-3
    lines = [f"axial replay of trip {d['trip']} ({d['direction']}): {d['n_strokes']} of "
             f"{d['n_strokes_trip']} strokes, {d['n_samples']} moving hookload samples, "
             f"{d['segment_length']:g} m segments ({min(d['n_nodes'])}-{max(d['n_nodes'])} nodes)",
             f"  mu_cased {d['mu_cased']:.4f}, mass scale {d['mass_scale']:.4f} "
             f"({d['friction_source']})",
             "",
             f"  {'prediction - measured':<46}{'RMS kN':>8}{'mean kN':>9}{'std kN':>8}"]
    for kind, v in d["dynamic"].items():
        lines.append(f"  {'dynamic, ' + kind + ' block path, at the samples':<46}"
                     f"{v['at_samples']['rms'] * kn:>8.1f}{v['at_samples']['mean'] * kn:>9.1f}"
                     f"{v['at_samples']['std'] * kn:>8.1f}")
        label = f"dynamic, {kind}, {d['hookload_sampling_interval_s']:g} s mean"
        lines.append(f"  {label:<46}{v['window_mean']['rms'] * kn:>8.1f}"
                     f"{v['window_mean']['mean'] * kn:>9.1f}{v['window_mean']['std'] * kn:>8.1f}")
    lines.append(f"  {'static soft string, same friction':<46}{d['static']['rms'] * kn:>8.1f}"
                 f"{d['static']['mean'] * kn:>9.1f}{d['static']['std'] * kn:>8.1f}")
    lines.append("")
    lines += [f"  note: {n}" for n in d["notes"]]
    lines.append(f"  wall time {d['wall_time_s']:.1f} s")
    return "\n".join(lines)


def plot(results: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first = next(iter(results.values()))
    smp = first.samples
    t0 = smp.trips[first.trip - 1].start_time
    minutes = 1.0 / 60.0
    kn = 1e-3
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(11, 7.5), sharex=True,
                                  gridspec_kw={"height_ratios": [2, 1]})
    colours = {"pchip": "tab:blue", "linear": "tab:orange"}
    for kind, res in reversed(list(results.items())):  # the first block path on top
        for j, run in enumerate(res.runs):
            ax.plot((run.time - t0) * minutes, run.hookload * kn, color=colours[kind],
                    lw=0.8 if kind == "pchip" else 0.5, alpha=0.9 if kind == "pchip" else 0.6,
                    label=f"dynamic replay ({kind} block path)" if j == 0 else None)
    ts = (smp.time[first.sample_index] - t0) * minutes
    ax.plot(ts, first.measured * kn, "k.", ms=6, label="measured (moving samples)", zorder=5)
    ax.plot(ts, first.static * kn, "x", color="tab:green", ms=5,
            label="static soft string, same friction", zorder=4)
    ax.set_ylabel("hookload [kN]")
    ax.set_title(f"Volve 15/9-F-4, trip {first.trip} ({first.direction}): mu_cased "
                 f"{first.mu_cased:.3f}, mass scale {first.mass_scale:.3f}, "
                 f"{len(first.runs)} strokes replayed")
    lo = min(first.measured.min(), first.static.min()) * kn
    hi = max(first.measured.max(), first.static.max()) * kn
    ax.set_ylim(lo - 0.3 * (hi - lo) - 50, hi + 0.3 * (hi - lo) + 50)
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    for kind, res in results.items():
        st = res.stats("dynamic")
        ax2.plot(ts, (res.dynamic - res.measured) * kn, "o", ms=3, color=colours[kind],
                 label=f"dynamic ({kind}): RMS {st['rms'] * kn:.1f} kN, mean "
                       f"{st['mean'] * kn:+.1f} kN")
    st = first.stats("static")
    ax2.plot(ts, (first.static - first.measured) * kn, "x", ms=4, color="tab:green",
             label=f"static: RMS {st['rms'] * kn:.1f} kN, mean {st['mean'] * kn:+.1f} kN")
    ax2.axhline(0.0, color="k", lw=0.6)
    ax2.set_ylabel("predicted - measured [kN]")
    ax2.set_xlabel("time from the start of the trip [min]")
    ax2.legend(loc="best", fontsize=8)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--plan", type=Path, default=PLAN)
    ap.add_argument("--log", type=Path, default=LOG)
    ap.add_argument("--trip", type=int, default=None,
                    help="trip number; default the one with the most moving samples of --trips")
    ap.add_argument("--trips", default="1,2,4,5", help="trips of the friction fit")
    ap.add_argument("--mu-cased", type=float, default=None)
    ap.add_argument("--mass-scale", type=float, default=None)
    ap.add_argument("--block-path", default="pchip,linear",
                    help="comma-separated, of " + ", ".join(BLOCK_PATHS))
    ap.add_argument("--segment-length", type=float, default=30.0)
    ap.add_argument("--max-strokes", type=int, default=None)
    ap.add_argument("--plot", type=Path, default=FIGURE, help="'' for none")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    kinds = [k.strip() for k in a.block_path.split(",") if k.strip()]
    results = {}
    mu, scale = a.mu_cased, a.mass_scale
    for kind in kinds:
        res = axial_replay(a.plan, a.log, trip=a.trip, fit_trips_text=a.trips, mu_cased=mu,
                           mass_scale=scale, segment_length=a.segment_length,
                           max_strokes=a.max_strokes, block_path=kind)
        if results:  # the next block path reuses the first one's friction and mass scale
            res.friction_source = next(iter(results.values())).friction_source
        mu, scale = res.mu_cased, res.mass_scale
        results[kind] = res
    d = report(results, time.perf_counter() - t0)
    if str(a.plot) not in ("", "."):
        d["plot"] = str(plot(results, a.plot))
    print(json.dumps(d, indent=2) if a.json else table(d))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
