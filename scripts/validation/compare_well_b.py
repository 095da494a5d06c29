"""Compare a drillsim run of Well B with the Aarsnes & Shor (2018) peer model.

Reads the peer metrics (docs/validation/data/aarsnes_shor_well_b_peer.json, produced by
running the authors' Octave/Matlab code) and one or more drillsim HDF5 runs of
configs/validation/aarsnes_shor_well_b.yaml, computes the same limit-cycle metrics
from each drillsim run with the definitions below, and prints a table.

    python scripts/validation/compare_well_b.py /tmp/wb.h5 [--peer-run narrow_band_0.01]
        [--transient] [--cycles]

Metric definitions (the same code computed the peer numbers, from the peer's time
series sampled every 0.01 s):

* window        the last `window_s` seconds of the run (default 60 s), after the
                start-up transient; with --transient the peer's start-up window
                (10-70 s, metrics_transient in the JSON) on both sides, for runs that
                settle to steady rotation (the narrowed-band case).
* bit speed     drillsim: /bit/angular_velocity. Peer: angular velocity of the last
                collar cell (its centre 1.25 m above the free bit end), in rpm.
* surface torque  drillsim: /surface/torque, the string torque below the quill. Peer:
                the torque at the top of the pipe, J_p G_p times the strain of the first
                pipe cell. The peer's motor torque (its PI output, which also carries the
                top-drive inertia) is reported separately as motor_torque_*.
* period        the bit speed is cut at its mean m over the window with a hysteresis
                h = max(0.5 rpm, 0.05 (max - min)): a cycle starts each time the speed
                rises above m + h after having been below m - h (this follows a decaying
                oscillation as well as a stick-slip limit cycle). The period is the
                mean time between successive cycle starts (period_min_s/period_max_s
                give the spread, n_cycles how many intervals were averaged). No period
                (null) when the range is below 2 rpm or fewer than two starts are found.
* torque band   min and max of the surface torque over the window, kN m.
* bit speed range  min and max of the bit speed over the window, rpm.
* stuck fraction   share of the window's samples with |bit speed| < stuck_rpm (1 rpm).
* per-cycle     for each cycle (start to next start): its duration, the bit-speed peak
                and the surface-torque max and min, for cycle-by-cycle comparison.
* series        where the peer's time series covers the window (the narrowed-band
                start-up, 0-120 s), the bit-speed and torque differences sample by
                sample (drillsim interpolated to the peer's 0.05 s samples).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
HERE = Path(__file__).resolve().parent
DEFAULT_PEER_JSON = HERE.parents[1] / "docs/validation/data/aarsnes_shor_well_b_peer.json"

WINDOW_S = 60.0
STUCK_RPM = 1.0
HYSTERESIS = 0.05  # of the bit-speed range, around the mean level
HYSTERESIS_MIN_RPM = 0.5
MIN_RANGE_RPM = 2.0  # below this the bit rotates steadily: no cycle is counted


def cycle_starts(t: np.ndarray, signal: np.ndarray) -> np.ndarray:
    """Times at which `signal` rises above m + h after having been below m - h."""
    hi, lo = float(signal.max()), float(signal.min())
    if hi - lo < MIN_RANGE_RPM:
        return np.array([])
    mid = float(signal.mean())
    h = max(HYSTERESIS_MIN_RPM, HYSTERESIS * (hi - lo))
    starts = []
    armed = signal[0] < mid - h
    for k in range(1, signal.size):
        if armed and signal[k] > mid + h:
            # linear interpolation of the crossing of m + h
            a, b = signal[k - 1], signal[k]
            frac = (mid + h - a) / (b - a) if b != a else 0.0
            starts.append(t[k - 1] + frac * (t[k] - t[k - 1]))
            armed = False
        elif signal[k] < mid - h:
            armed = True
    return np.array(starts)


def limit_cycle_metrics(t: np.ndarray, bit_rpm: np.ndarray, surface_torque_nm: np.ndarray,
                        window_s: float = WINDOW_S, stuck_rpm: float = STUCK_RPM,
                        motor_torque_nm: np.ndarray | None = None,
                        t_from: float | None = None, t_to: float | None = None) -> dict:
    """The metrics of the module docstring over the last `window_s` seconds, or over
    [t_from, t_to] when given (a transient window, for runs that settle)."""
    t_to = float(t[-1]) if t_to is None else t_to
    t_from = t_to - window_s if t_from is None else t_from
    keep = (t >= t_from - 1e-9) & (t <= t_to + 1e-9)
    t, w, tq = t[keep], bit_rpm[keep], surface_torque_nm[keep] / 1e3
    starts = cycle_starts(t, w)
    periods = np.diff(starts)
    cycles = []
    for a, b in zip(starts[:-1], starts[1:]):
        m = (t >= a) & (t < b)
        cycles.append({"start_s": round(float(a), 4), "period_s": round(float(b - a), 4),
                       "bit_rpm_peak": round(float(w[m].max()), 3),
                       "surface_torque_max_kNm": round(float(tq[m].max()), 4),
                       "surface_torque_min_kNm": round(float(tq[m].min()), 4)})
    out = {
        "window_s": [round(float(t[0]), 4), round(float(t[-1]), 4)],
        "period_s": float(periods.mean()) if periods.size else None,
        "period_min_s": float(periods.min()) if periods.size else None,
        "period_max_s": float(periods.max()) if periods.size else None,
        "n_cycles": int(periods.size),
        "surface_torque_min_kNm": float(tq.min()),
        "surface_torque_max_kNm": float(tq.max()),
        "surface_torque_mean_kNm": float(tq.mean()),
        "surface_torque_range_kNm": float(tq.max() - tq.min()),
        "bit_rpm_min": float(w.min()),
        "bit_rpm_max": float(w.max()),
        "bit_rpm_mean": float(w.mean()),
        "stuck_fraction": float(np.mean(np.abs(w) < stuck_rpm)),
        "stuck_threshold_rpm": stuck_rpm,
        "cycles": cycles,
    }
    if motor_torque_nm is not None:
        mt = motor_torque_nm[keep] / 1e3
        out["motor_torque_min_kNm"] = float(mt.min())
        out["motor_torque_max_kNm"] = float(mt.max())
    return out


SERIES = {
    "shipped": DEFAULT_PEER_JSON.with_name("aarsnes_shor_well_b_peer_timeseries.csv"),
    "narrow_band_0.01": DEFAULT_PEER_JSON.with_name(
        "aarsnes_shor_well_b_peer_narrow_band_timeseries.csv"),
}


def series_difference(peer_csv: Path, path: Path, t_from: float, t_to: float) -> dict | None:
    """Bit-speed and surface-torque differences, drillsim minus peer, at the peer's
    samples within [t_from, t_to] (drillsim interpolated linearly); None if no overlap."""
    import h5py

    peer = np.genfromtxt(peer_csv, delimiter=",", names=True)
    with h5py.File(path, "r") as f:
        t = f["time"][:]
        bit_rpm = f["bit/angular_velocity"][:] * RPM_PER_RAD_S
        torque = f["surface/torque"][:] / 1e3
    m = (peer["time_s"] >= max(t_from, t[0])) & (peer["time_s"] <= min(t_to, t[-1]))
    if not m.any():
        return None
    tp = peer["time_s"][m]
    d_bit = np.interp(tp, t, bit_rpm) - peer["bit_rpm"][m]
    d_tq = np.interp(tp, t, torque) - peer["surface_torque_kNm"][m]
    return {
        "bit_rpm_rms": float(np.sqrt(np.mean(d_bit**2))),
        "bit_rpm_max": float(np.abs(d_bit).max()),
        "torque_kNm_mean": float(d_tq.mean()),
        "torque_kNm_rms_about_mean": float(np.std(d_tq)),
        "n": int(m.sum()),
    }


def drillsim_metrics(path: Path, window_s: float = WINDOW_S, t_from: float | None = None,
                     t_to: float | None = None) -> dict:
    import h5py

    with h5py.File(path, "r") as f:
        t = f["time"][:]
        bit_rpm = f["bit/angular_velocity"][:] * RPM_PER_RAD_S
        torque = f["surface/torque"][:]
    return limit_cycle_metrics(t, bit_rpm, torque, window_s, t_from=t_from, t_to=t_to)


ROWS = [
    ("period_s", "period (s)", "{:.2f}"),
    ("n_cycles", "cycles in window", "{:d}"),
    ("surface_torque_min_kNm", "surface torque min (kN m)", "{:.2f}"),
    ("surface_torque_max_kNm", "surface torque max (kN m)", "{:.2f}"),
    ("surface_torque_mean_kNm", "surface torque mean (kN m)", "{:.2f}"),
    ("surface_torque_range_kNm", "surface torque max - min (kN m)", "{:.2f}"),
    ("bit_rpm_min", "bit min (rpm)", "{:.1f}"),
    ("bit_rpm_max", "bit max (rpm)", "{:.1f}"),
    ("bit_rpm_mean", "bit mean (rpm)", "{:.1f}"),
    ("stuck_fraction", "stuck fraction (|bit| < 1 rpm)", "{:.3f}"),
]


def _fmt(fmt: str, value) -> str:
    return "-" if value is None else fmt.format(value)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", type=Path, help="drillsim HDF5 runs of Well B")
    ap.add_argument("--peer-json", type=Path, default=DEFAULT_PEER_JSON)
    ap.add_argument("--peer-run", default="narrow_band_0.01",
                    help="name of the peer run to compare with (see the JSON's runs)")
    ap.add_argument("--window", type=float, default=WINDOW_S, help="seconds at the end")
    ap.add_argument("--transient", action="store_true",
                    help="compare the peer's start-up window (metrics_transient, e.g. "
                         "10-70 s) over the same times of the drillsim run, instead of "
                         "the last `window` seconds of each: for runs that settle")
    ap.add_argument("--cycles", action="store_true", help="also print cycle by cycle")
    args = ap.parse_args()

    peer = json.loads(args.peer_json.read_text())
    runs = {r["name"]: r for r in peer["runs"]}
    if args.peer_run not in runs:
        raise SystemExit(f"no peer run {args.peer_run!r}; have: {', '.join(runs)}")
    if args.transient:
        ref = runs[args.peer_run]["metrics_transient"]
        t_from, t_to = ref["window_s"]
        ours = [(p.name, drillsim_metrics(p, t_from=t_from, t_to=t_to)) for p in args.runs]
    else:
        ref = runs[args.peer_run]["metrics"]
        ours = [(p.name, drillsim_metrics(p, args.window)) for p in args.runs]

    names = [f"peer:{args.peer_run}"] + [n for n, _ in ours]
    width = max(14, *(len(n) + 2 for n in names))
    print(f"{'metric':32s}" + "".join(f"{n:>{width}s}" for n in names))
    for key, label, fmt in ROWS:
        cells = [_fmt(fmt, ref.get(key))] + [_fmt(fmt, m.get(key)) for _, m in ours]
        print(f"{label:32s}" + "".join(f"{c:>{width}s}" for c in cells))
    series = SERIES.get(args.peer_run)
    if series is not None and series.exists():
        t_from, t_to = ref["window_s"]
        for name, path in zip([n for n, _ in ours], args.runs):
            diff = series_difference(series, path, t_from, t_to)
            if diff is None:
                continue
            print(f"\n{name} minus peer over {t_from:g}-{t_to:g} s ({diff['n']} samples): "
                  f"bit speed rms {diff['bit_rpm_rms']:.2f} rpm, max {diff['bit_rpm_max']:.2f} "
                  f"rpm; surface torque mean {diff['torque_kNm_mean']:+.3f} kN m, rms about that "
                  f"{diff['torque_kNm_rms_about_mean']:.3f} kN m")
    if args.cycles:
        for name, m in [(names[0], ref)] + ours:
            print(f"\n{name}: cycle start, period, bit peak rpm, torque max / min kN m")
            for c in m["cycles"]:
                print(f"  {c['start_s']:8.2f} {c['period_s']:6.2f} {c['bit_rpm_peak']:7.1f} "
                      f"{c['surface_torque_max_kNm']:7.2f} {c['surface_torque_min_kNm']:7.2f}")


if __name__ == "__main__":
    main()
