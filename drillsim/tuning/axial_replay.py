"""Axial replay of one trip of a rig time log (issue 17 part 4): the dynamic model driven
by the recorded block position, stroke by stroke, against the measured hookload.

A trip (`tuning.timelog.find_trips`) is a sequence of strokes: the string is lifted out
of the slips, moved one way (a single or a stand), and set back in the slips. The model
string has a fixed length and cannot be in slips, so each stroke is its own run:

1. **Strokes** (`split_strokes`): the rows between two in-slips hookload samples
   (hookload below the in-slips threshold of `find_trips`) in which the bit moves. A
   stroke starts at the last in-slips sample before the motion (the string at rest) and
   ends at the last row in which the bit moved; it is kept when its net bit travel is at
   least `min_travel` one way. Block motion in the slips (the empty elevator) is not a
   stroke: the bit does not move.
2. **Plan** (`stroke_plan`): the plan's string at the stroke's start time
   (`string_changes`, `tuning.trips.string_epochs`) with the bit at the stroke's start
   depth (`tuning.depths.string_at_depth`); every linear mass and the bit's mass scaled
   by the mass scale s; the kinetic friction of each section set to the fitted mu (the
   static factor keeps the plan's static/kinetic ratio, `tuning.report.fitted_friction`);
   the block weight B of the stroke (`find_trips`: the in-slips samples beside it); mode
   pick_up or slack_off; no rotation, no flow; a prescribed top drive.
3. **Replay log** (`write_stroke_log`): time from the stroke start, block position, rpm
   0, flow 0 and the recorded hookload; `operation.replay` moves the block through the
   recorded positions (drillsim.replay) and `drillsim.api.run` runs the stroke for its
   own duration.
4. **Prediction** at the moving samples of the trip (the samples the static fit uses):
   the run's hookload interpolated to the sample times, with the block weight of each
   sample (H_i = H_run(t_i) - B_run + B_i). The static soft-string prediction at the same
   friction and mass scale is H_i = B_i + s T_top(mu_c; d_i) (`tuning.trips.TripModel`).
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drillsim.errors import FieldDataError
from drillsim.tuning.timelog import PICK_UP, STROKE_MIN_STEP, TripSamples, bit_motion

MIN_TRAVEL = 3.0  # m, a shorter net bit motion between two in-slips samples is no stroke
REPLAY_MAX_GAP = 30.0  # s, the longest row step inside a stroke (the log's rows are 5 s)
OUTPUT_INTERVAL = 0.5  # s, samples of a stroke's run (the log's rows are 5 s apart)


@dataclass
class Stroke:
    """One stroke: rows `first`..`last` of the log (indices), direction +1 running in."""

    number: int  # from 1, in time order
    first: int  # row index: the last in-slips hookload sample before the motion
    last: int  # row index: the last row in which the bit moved
    direction: int  # +1 running in (bit deeper), -1 pulling out
    travel: float  # m, net bit motion (positive)
    start_time: float  # s
    end_time: float  # s

    @property
    def duration(self) -> float:
        return self.end_time - self.start_time


def split_strokes(t: np.ndarray, x: np.ndarray, hookload: np.ndarray, threshold: float,
                  min_travel: float = MIN_TRAVEL) -> list[Stroke]:
    """The strokes of a time log (module docstring, 1).

    t: time per row, s; x: bit position along the hole with tally resets removed, m
    (`tuning.timelog.bit_motion`); hookload: N, NaN where not sampled; threshold: N, the
    in-slips threshold. Motion before the first or after the last in-slips sample is
    not a stroke (its start or end is not seen)."""
    slips = np.flatnonzero(np.isfinite(hookload) & (hookload < threshold))
    step = np.abs(np.diff(x)) > STROKE_MIN_STEP  # step j moves the bit from row j to j + 1
    out: list[Stroke] = []
    for a, b in zip(slips[:-1], slips[1:]):
        moved = np.flatnonzero(step[a:b]) + a  # steps inside (a, b)
        if not moved.size:
            continue
        last = int(moved[-1]) + 1
        net = float(x[last] - x[a])
        if abs(net) < min_travel:
            continue
        out.append(Stroke(len(out) + 1, int(a), last, 1 if net > 0 else -1, abs(net),
                          float(t[a]), float(t[last])))
    return out


def trip_strokes(data, samples: TripSamples, trip: int,
                 min_travel: float = MIN_TRAVEL) -> tuple[list[Stroke], list[np.ndarray]]:
    """The strokes of trip `trip` (0-based index into samples.trips) that hold at least
    one of its moving samples, and per stroke the indices of those samples."""
    x, _ = bit_motion(data)
    t = data.values["time"]
    strokes = split_strokes(t, x, data.values["hookload"], samples.slips_threshold,
                            min_travel)
    tr = samples.trips[trip]
    want = -1 if tr.channel == PICK_UP else 1
    in_trip = np.flatnonzero(samples.trip == trip)
    kept, members = [], []
    for s in strokes:
        if s.direction != want:
            continue
        m = in_trip[(samples.time[in_trip] > s.start_time)
                    & (samples.time[in_trip] <= s.end_time)]
        if m.size:
            kept.append(s)
            members.append(m)
    return kept, members


# --------------------------------------------------------------------------- the plan
def _scaled_string(raw: list[dict], comps, depth: float, scale: float) -> list[dict]:
    """The raw string entries of `comps` (validated, SI) with the masses scaled by `scale`
    and the top component's length set so that the bit is at `depth`."""
    lower = list(raw)[-len(comps):]  # string_at_depth keeps the lower components
    out = []
    for entry, comp in zip(lower, comps):
        e = copy.deepcopy(entry)
        if getattr(comp, "linear_mass", None) is not None:
            e["linear_mass"] = float(comp.linear_mass) * scale  # kg/m
        if getattr(comp, "mass", None) is not None:
            e["mass"] = float(comp.mass) * scale  # kg
        e["length"] = float(comp.length)
        out.append(e)
    # the top component reaches the surface: L_top = d_bit - sum(L_below)
    below = sum(float(c.length) for c in comps[1:])
    out[0]["length"] = depth - below
    return out


def stroke_plan(loaded, epoch, epoch_index: int, depth: float, *, mu_cased: float,
                mu_open: float, mass_scale: float, block_weight: float, mode: str,
                duration: float, replay_file: Path, segment_length: float) -> str:
    """The YAML text of the plan of one stroke (module docstring, 2)."""
    import yaml

    from drillsim.tuning.depths import string_at_depth
    from drillsim.tuning.report import fitted_friction

    data = copy.deepcopy(loaded.data)
    raw = data["string"] if epoch_index == 0 else \
        data["string_changes"][epoch_index - 1]["string"]
    at_depth = string_at_depth(epoch.plan, depth)
    data["string"] = _scaled_string(raw, list(at_depth.string), depth, mass_scale)
    data.pop("string_changes", None)
    values = {"mu_cased": mu_cased, "mu_open": mu_open}
    for entry, section in zip(data["wellbore"], loaded.plan.wellbore):
        mu_s, mu_k = fitted_friction(section, values)
        entry["friction"] = {"static": float(mu_s), "kinetic": float(mu_k)}
    data["operation"] = {"mode": mode, "bit_depth": float(depth), "surface_rpm": 0.0,
                         "flow_rate": 0.0,
                         "replay": {"file": str(replay_file), "max_gap": REPLAY_MAX_GAP}}
    data["rig"] = {**data.get("rig", {}), "block_weight": float(block_weight)}
    data["top_drive"] = {**data.get("top_drive", {}), "model": "prescribed"}
    sim = dict(data.get("simulation", {}))
    sim.update({"duration": float(duration), "segment_length": float(segment_length)})
    sim["output"] = {**sim.get("output", {}), "interval": OUTPUT_INTERVAL}
    data["simulation"] = sim
    return yaml.safe_dump(data, sort_keys=False)


BLOCK_PATHS = ("pchip", "linear")
PCHIP_ROW = 1.0  # s, rows of a smoothed block path (the log's rows are 5 s apart)


def block_path(t: np.ndarray, block: np.ndarray, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """(time, block height) rows of the replay log of a stroke.

    'linear': the log's own rows; the replay moves the block at the mean velocity of each
    row interval, so the velocity steps at every row (every 5 s in the F-4 log).
    'pchip': rows every PCHIP_ROW s on the monotone cubic (PCHIP, Fritsch-Carlson)
    through the recorded positions: the same positions at the recorded times, no
    overshoot between them, and a velocity that is continuous at the rows (the drawworks
    does not change speed in steps)."""
    if kind == "linear":
        return t, block
    if kind != "pchip":
        raise FieldDataError(f"block path {kind!r}: use one of " + ", ".join(BLOCK_PATHS))
    from scipy.interpolate import PchipInterpolator

    n = max(int(np.floor((t[-1] - t[0]) / PCHIP_ROW)), 1)
    rows = np.unique(np.concatenate([t[0] + PCHIP_ROW * np.arange(n + 1), [t[-1]]]))
    rows = rows[rows <= t[-1]]
    return rows, PchipInterpolator(t, block)(rows)


def write_stroke_log(path: Path, t: np.ndarray, block: np.ndarray, hookload: np.ndarray,
                     kind: str = "pchip") -> int:
    """A replay log of one stroke (CSV): time from its start, block height (`block_path`),
    rpm 0, flow 0 and the recorded hookload (linear between its samples: a replay needs
    a value in every row; it is only stored beside the run). Returns the number of rows."""
    rows, height = block_path(t, block, kind)
    hook = np.asarray(hookload, dtype=float)
    have = np.isfinite(hook)
    if have.sum():
        hook = np.interp(rows, t[have], hook[have])
    else:
        hook = np.zeros(rows.size)
    with open(path, "w", encoding="utf-8") as out:
        out.write("# one stroke of a rig time log for drillsim's operation.replay "
                  f"(drillsim.tuning.axial_replay, block path {kind})\n")
        out.write("time_s,block_position_m,surface_rpm,flow_rate_m3_per_s,hookload_kN\n")
        for ti, bi, hi in zip(rows - rows[0], height, hook):
            out.write(f"{ti:.3f},{bi:.4f},0,0,{hi / 1e3:.3f}\n")
    return int(rows.size)


# --------------------------------------------------------------------------- the replay
@dataclass
class StrokeRun:
    stroke: Stroke
    samples: np.ndarray  # indices into TripSamples
    predicted: np.ndarray  # N, dynamic hookload at those samples
    predicted_mean: np.ndarray  # N, its mean over the sampling window before each sample
    wall_time: float  # s
    n_nodes: int
    block_weight: float  # N, of the run
    time: np.ndarray  # s, the run's samples in the log's time
    hookload: np.ndarray  # N, the run's hookload


@dataclass
class AxialReplay:
    trip: int  # trip number (from 1)
    direction: str
    mu_cased: float
    mu_open: float
    mass_scale: float
    friction_source: str  # "fitted to trips ..." or "given"
    block_path: str  # 'pchip' or 'linear'
    samples: TripSamples
    sample_index: np.ndarray  # the trip's moving samples replayed
    measured: np.ndarray  # N
    dynamic: np.ndarray  # N, at the sample times
    dynamic_mean: np.ndarray  # N, averaged over the hookload sampling window
    window: float  # s, the hookload sampling interval of the log
    static: np.ndarray  # N
    runs: list[StrokeRun]
    n_strokes_trip: int  # strokes of the trip holding moving samples
    segment_length: float
    wall_time: float
    notes: list[str] = field(default_factory=list)

    def stats(self, which: str) -> dict[str, float]:
        pred = {"dynamic": self.dynamic, "dynamic_mean": self.dynamic_mean,
                "static": self.static}[which]
        r = pred - self.measured
        # RMS = sqrt(mean(r^2)), mean = mean(r), scatter = sqrt(RMS^2 - mean^2) = std(r);
        # r = predicted - measured
        return {"rms": float(np.sqrt(np.mean(r ** 2))), "mean": float(np.mean(r)),
                "std": float(np.std(r))}


def replay_stroke(loaded, epochs, epoch_index: int, data, stroke: Stroke, members,
                  samples: TripSamples, *, mu_cased, mu_open, mass_scale, mode, folder,
                  segment_length, window: float, kind: str = "pchip") -> StrokeRun:
    """Run one stroke with operation.replay through drillsim.api.run and read the
    hookload at its moving samples: at the sample time, and averaged over the `window`
    (s) before it (a rig's hookload channel that averages between its samples)."""
    import h5py

    from drillsim import api
    from drillsim.config.loader import load_plan_text

    rows = slice(stroke.first, stroke.last + 1)
    t = data.values["time"][rows]
    log = folder / f"stroke_{stroke.number:03d}.csv"
    write_stroke_log(log, t, data.values["block_position"][rows],
                     data.values["hookload"][rows], kind)
    depth = float(data.values["bit_depth"][stroke.first])
    block = float(np.median(samples.slips_block_weight[members]))
    text = stroke_plan(loaded, epochs[epoch_index], epoch_index, depth, mu_cased=mu_cased,
                       mu_open=mu_open, mass_scale=mass_scale, block_weight=block,
                       mode=mode, duration=stroke.duration, replay_file=log,
                       segment_length=segment_length)
    plan = load_plan_text(text, loaded.base_dir, f"stroke_{stroke.number:03d}.yaml")
    out = folder / f"stroke_{stroke.number:03d}.h5"
    t0 = time.perf_counter()
    report = api.run(plan, out, overwrite=True)
    wall = time.perf_counter() - t0
    with h5py.File(out, "r") as f:
        t_run = f["time"][:]
        hook = f["surface/hookload"][:]
    ts = samples.time[members] - stroke.start_time
    shift = samples.slips_block_weight[members] - block
    # H_i = H_run(t_i - t_0) - B_run + B_i
    pred = np.interp(ts, t_run, hook) + shift
    # mean over the window: (1/w) int_{t_i - w}^{t_i} H_run dt (the run's samples in it)
    mean = np.array([hook[(t_run > ti - window) & (t_run <= ti)].mean() for ti in ts]) + shift
    return StrokeRun(stroke, members, pred, mean, wall, int(report.result.n_nodes), block,
                     t_run + stroke.start_time, hook)


def _sampling_interval(data, strokes: list[Stroke]) -> float:
    """s, the median step between the hookload samples inside the strokes."""
    t = data.values["time"]
    have = np.isfinite(data.values["hookload"])
    steps = [np.diff(t[s.first:s.last + 1][have[s.first:s.last + 1]]) for s in strokes]
    steps = np.concatenate(steps) if steps else np.zeros(0)
    return float(np.median(steps)) if steps.size else 0.0


def choose_trip(samples: TripSamples, among: list[int]) -> int:
    """The trip (0-based) with the most moving hookload samples among `among`."""
    return max(among, key=lambda k: (samples.trips[k].n_samples, -k))


def axial_replay(plan_path, log_path, *, trip: int | None = None,
                 fit_trips_text: str = "1,2,4,5", mu_cased: float | None = None,
                 mass_scale: float | None = None, segment_length: float = 30.0,
                 max_strokes: int | None = None, folder: Path | None = None,
                 columns=None, progress=None, block_path: str = "pchip",
                 overrides=None) -> AxialReplay:
    """The axial replay of one trip (module docstring). `trip`: its number (from 1);
    default the one with the most moving samples among `fit_trips_text`. mu_cased and the
    mass scale are fitted to the trips of `fit_trips_text` (block weight from the slips,
    as tune-friction) unless both are given. `max_strokes` replays only the first strokes
    of the trip (tests). `block_path`: 'pchip' or 'linear' (`block_path`). Runs go to
    `folder` (a temporary folder by default). `overrides`: ``PATH=VALUE`` of the plan."""
    import tempfile

    from drillsim import api
    from drillsim.fielddata import read_field_data
    from drillsim.trajectory import trajectory_from_config
    from drillsim.tuning.timelog import find_trips
    from drillsim.tuning.trips import (
        TripModel,
        _plan_open_mu,
        assign_epochs,
        fit_trips,
        string_epochs,
    )
    from drillsim.tuning.trips_workflow import parse_trips

    t_start = time.perf_counter()
    if block_path not in BLOCK_PATHS:
        raise FieldDataError(f"block path {block_path!r}: use one of " + ", ".join(BLOCK_PATHS))
    loaded = api.load(plan_path, overrides)
    plan = loaded.plan
    trajectory = trajectory_from_config(plan.trajectory, loaded.base_dir)
    data = read_field_data(log_path, list(columns or []))
    if not data.has("block_position"):
        raise FieldDataError(f"{data.path}: an axial replay needs the block position "
                             "(block_pos_m, or --column block_position=HEADER:UNIT)")
    samples = find_trips(data)
    among = parse_trips(fit_trips_text, len(samples.trips), data.path)
    among = among if among is not None else list(range(len(samples.trips)))
    if trip is None:
        k = choose_trip(samples, among)
    else:
        k = parse_trips(str(trip), len(samples.trips), data.path)[0]
    epoch = assign_epochs(samples, plan, trajectory, data.path)
    model = TripModel(plan, trajectory, samples, epoch, segment_length)
    mu_o = _plan_open_mu(plan)
    notes = []
    if mu_cased is None or mass_scale is None:
        fit = fit_trips(model, np.isin(samples.trip, among), block="slips",
                        label="trips " + ",".join(str(j + 1) for j in among),
                        mass_scale=mass_scale)
        mu_c = float(fit.values["mu_cased"]) if mu_cased is None else float(mu_cased)
        scale = float(fit.values["mass_scale"])
        mu_o = float(fit.values.get("mu_open", mu_o))
        source = (f"fitted to trips {','.join(str(j + 1) for j in among)} (block weight "
                  "from the slips), as tune-friction")
        if mu_cased is not None:
            source += "; mu_cased given"
        if mass_scale is not None:
            source += "; mass scale given"
    else:
        mu_c, scale = float(mu_cased), float(mass_scale)
        source = "given"
    strokes, members = trip_strokes(data, samples, k)
    n_trip = len(strokes)
    if max_strokes is not None:
        strokes, members = strokes[:max_strokes], members[:max_strokes]
    epochs = string_epochs(plan)
    starts = np.array([e.start for e in epochs])
    mode = "pick_up" if samples.trips[k].channel == PICK_UP else "slack_off"
    tmp = None
    if folder is None:
        tmp = tempfile.TemporaryDirectory(prefix="axial_replay_")
        folder = Path(tmp.name)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    window = _sampling_interval(data, strokes)
    runs = []
    try:
        for j, (s, m) in enumerate(zip(strokes, members)):
            e = int(np.searchsorted(starts, s.start_time, side="right") - 1)
            runs.append(replay_stroke(loaded, epochs, e, data, s, m, samples,
                                      mu_cased=mu_c, mu_open=mu_o, mass_scale=scale,
                                      mode=mode, folder=folder,
                                      segment_length=segment_length, window=window,
                                      kind=block_path))
            if progress is not None:
                progress(j + 1, len(strokes))
    finally:
        if tmp is not None:
            tmp.cleanup()
    idx = np.concatenate([r.samples for r in runs]) if runs else np.zeros(0, np.int64)
    dyn = np.concatenate([r.predicted for r in runs]) if runs else np.zeros(0)
    dyn_mean = np.concatenate([r.predicted_mean for r in runs]) if runs else np.zeros(0)
    # static: H_i = B_i + s T_top(mu_c, mu_o; d_i)
    static = samples.slips_block_weight[idx] + scale * model.tops(mu_c, mu_o)[idx]
    n_trip_samples = int(np.sum(samples.trip == k))
    if idx.size < n_trip_samples and max_strokes is None:
        notes.append(f"{n_trip_samples - idx.size} of the trip's {n_trip_samples} moving "
                     "samples lie in no stroke between two in-slips samples")
    return AxialReplay(
        trip=k + 1, direction=samples.trips[k].direction, mu_cased=mu_c, mu_open=mu_o,
        mass_scale=scale, friction_source=source, block_path=block_path, samples=samples,
        sample_index=idx, measured=samples.hookload[idx], dynamic=dyn,
        dynamic_mean=dyn_mean, window=window, static=static, runs=runs,
        n_strokes_trip=n_trip, segment_length=segment_length,
        wall_time=time.perf_counter() - t_start, notes=notes)
