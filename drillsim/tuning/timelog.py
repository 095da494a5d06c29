"""Trips in a time-indexed rig log: which hookload samples are pick-up or slack-off
observations of a string moving through the hole, and the block weight under each.

A rig time log (`time`, `bit_depth`, `hookload`, and optionally `block_position`,
`flow_rate`, `surface_rpm`) records everything a rig does. A friction fit can use only
the samples taken while the string moves steadily one way, off the slips, without
rotation or circulation. `find_trips` picks them and says, with counts, why every other
hookload sample is not used:

1. Time must increase strictly (else FieldDataError with the line).
2. Bit motion is the step of `bit_depth` between rows with the **tally resets** removed:
   a step is a reset when |d_bit| > 8 m (1.6 m/s over a 5 s row: faster than any
   trip), or, with a block position, when |d_bit| > 3 m and the block did not follow,
   |d_bit + d_block| > 3 m (the block rises when the bit rises, so a real step has
   d_block = -d_bit). Steps over more than 20 s are not motion (coarse idle rows).
3. The bit speed of a row is the central difference of that motion over its two
   neighbours (v = (x_{i+1} - x_{i-1}) / (t_{i+1} - t_{i-1}), positive running in). A
   sample is moving when |v| >= `min_speed` and the bit also moved in that direction in
   the two rows before and the two rows after it (a string that is stopping or setting
   down in the slips is not moving steadily).
4. The **in-slips level** is the median of the lowest quarter of all hookload samples
   (the block, top drive and handling tools alone); a sample within `slips_margin` of
   it (default max(50 kN, 10 % of the level)) is in slips.
5. A **stroke** is a run of rows in which the bit keeps moving one way (one single or
   stand). Samples within `breakover_travel` (3 m) of a stroke's start are still
   loading off the slips (**break-over**: the string stretches about 2 m under the
   weight of 2 km of tubing before the lower end moves) and are dropped.
6. A **trip** is a run of rows whose net bit motion over a centred `trip_window`
   (20 min) exceeds `trip_net_motion` (10 m) in one direction: singles or stands
   pulled or run one after the other; a change of direction, or a rest longer than
   `max_pause` (30 min), ends it.
   Moving samples against the trip's direction, with rotation (rpm > `max_rpm`) or
   with circulation (flow > `max_flow`) are dropped. A trip is kept when its moving
   samples span at least `min_trip_span` (100 m) of bit depth and number at least
   `min_trip_samples` (10), and when at most 10 % of them rotate or circulate.
7. **Block weight**: for each stroke, the median of the in-slips samples in the
   `slips_window` (10 min) before its start and after its end; a stroke with none
   takes the median of its trip's in-slips samples.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drillsim.errors import FieldDataError
from drillsim.fielddata import FieldData

RESET_STEP = 8.0  # m, a 5 s step larger than this is a tally entry
RESET_UNFOLLOWED = 3.0  # m, with a block position: a step the block did not follow
MAX_STEP_TIME = 20.0  # s, longer row steps carry no motion (idle rows of the log)
STROKE_MIN_STEP = 0.01  # m, a smaller step is no motion
DIRTY_FRACTION = 0.10  # a trip with more rotating or circulating moving samples is dropped
PICK_UP, SLACK_OFF = "pick_up_hookload", "slack_off_hookload"


@dataclass
class TripOptions:
    min_speed: float = 0.1  # m/s
    breakover_travel: float = 3.0  # m, about the stretch of 2 km of tubing under its weight
    slips_margin: float | None = None  # N; None: max(50 kN, 10 % of the in-slips level)
    max_rpm: float = 5.0  # rpm
    max_flow: float = 100.0 / 60000.0  # m3/s (100 L/min)
    trip_window: float = 1200.0  # s, centred window of the net bit motion
    trip_net_motion: float = 10.0  # m, net motion over the window that makes a trip
    max_pause: float = 1800.0  # s, a shorter rest between two runs the same way joins them
    min_trip_span: float = 100.0  # m
    min_trip_samples: int = 10
    slips_window: float = 600.0  # s
    min_depth: float = 30.0  # m, samples shallower are near the surface


@dataclass
class Trip:
    number: int  # 1, 2, ... in time order among the kept trips
    channel: str  # PICK_UP (pulling out) or SLACK_OFF (running in)
    start_time: float
    end_time: float
    start_line: int
    end_line: int
    depth_from: float
    depth_to: float
    n_strokes: int
    n_samples: int
    median_speed: float  # m/s, |v| of its samples
    block_weight: float  # N, median of the per-stroke in-slips values
    n_slips_samples: int

    @property
    def direction(self) -> str:
        return "pull out (pick-up)" if self.channel == PICK_UP else "run in (slack-off)"


@dataclass
class TripSamples:
    """The kept samples (SI), in time order, and why the other hookload samples were not
    kept."""

    time: np.ndarray  # s
    line: np.ndarray  # file line
    depth: np.ndarray  # m, bit depth (the tally)
    hookload: np.ndarray  # N
    speed: np.ndarray  # m/s, positive running in
    slips_block_weight: np.ndarray  # N, from the in-slips samples beside the stroke
    trip: np.ndarray  # index into `trips`
    channel: np.ndarray  # PICK_UP or SLACK_OFF (object array)
    trips: list[Trip]
    counts: dict[str, int]  # reason -> hookload samples
    n_rows: int
    n_hookload_samples: int
    n_tally_resets: int
    slips_level: float  # N
    slips_threshold: float  # N
    rejected_trips: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def n(self) -> int:
        return int(self.time.size)


def is_time_log(data: FieldData) -> bool:
    """A field file is a rig time log when it has a `time` and a `bit_depth` column and
    is not indexed by measured depth: no `md` column, or a LAS file whose index curve is
    the time. (A depth-indexed drilling log with a time curve stays a drilling log.)"""
    if not (data.has("time") and data.has("bit_depth")):
        return False
    if not data.has("md"):
        return True
    return data.format == "las" and data.columns["time"].header == data.headers[0]


def check_time(data: FieldData) -> None:
    """Time must be present and increase strictly from row to row."""
    t = data.values["time"]
    lines = data.lines
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise FieldDataError(f"{data.path} line {int(lines[bad[0]])}, column "
                             f"{data.describe('time')}: the time is missing; every row of a "
                             "time log needs one")
    step = np.diff(t)
    bad = np.flatnonzero(~(step > 0))
    if bad.size:
        r = int(bad[0]) + 1
        raise FieldDataError(
            f"{data.path} line {int(lines[r])}, column {data.describe('time')}: time not "
            f"increasing ({t[r] - t[r - 1]:+g} s after line {int(lines[r - 1])}); a time log "
            f"must be in time order without repeated stamps ({bad.size} such row(s))")


def bit_motion(data: FieldData) -> tuple[np.ndarray, np.ndarray]:
    """(x, reset): the bit position along the hole with tally resets removed (m, the
    cumulative sum of the kept steps; x[0] = bit_depth[0]) and, per step, whether it is a
    reset."""
    bit = data.values["bit_depth"]
    t = data.values["time"]
    step = np.diff(bit)
    dt = np.diff(t)
    reset = np.abs(step) > RESET_STEP
    if data.has("block_position"):
        block_step = np.diff(data.values["block_position"])
        # the block did not follow: |d_bit + d_block| > 3 m (a real step has d_block = -d_bit)
        unfollowed = (np.abs(step) > RESET_UNFOLLOWED) & (np.abs(step + block_step)
                                                           > RESET_UNFOLLOWED)
        reset |= np.where(np.isfinite(block_step), unfollowed, False)
    reset &= np.isfinite(step)
    kept = np.where(reset | ~np.isfinite(step) | (dt > MAX_STEP_TIME), 0.0, step)
    x = np.concatenate([[0.0], np.cumsum(kept)])
    first = bit[np.isfinite(bit)]
    return x + (first[0] if first.size else 0.0), reset


def _strokes(x: np.ndarray) -> np.ndarray:
    """Stroke id per row (-1 when the bit rests): runs of steps moving one way."""
    n = x.size
    step = np.diff(x)
    sign = np.where(step > STROKE_MIN_STEP, 1, np.where(step < -STROKE_MIN_STEP, -1, 0))
    stroke = np.full(n, -1, dtype=np.int64)
    current = -1
    previous = 0
    for i in range(n - 1):
        s = sign[i]
        if s == 0:
            previous = 0
            continue
        if s != previous:
            current += 1
            stroke[i] = current  # the row the stroke starts from
        stroke[i + 1] = current
        previous = s
    return stroke


def _central_speed(x: np.ndarray, t: np.ndarray, steady: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """(v, steady_sign): central-difference speed per row (NaN at the ends and across
    gaps) and the direction the bit kept over `steady` rows on each side (0 if not)."""
    n = x.size
    v = np.full(n, np.nan)
    keep = np.zeros(n, dtype=np.int64)
    if n < 2 * steady + 1:
        return v, keep
    i = np.arange(1, n - 1)
    span = t[i + 1] - t[i - 1]
    ok = span <= 2 * MAX_STEP_TIME
    v[i] = np.where(ok, (x[i + 1] - x[i - 1]) / span, np.nan)
    j = np.arange(steady, n - steady)
    before = x[j] - x[j - steady]
    after = x[j + steady] - x[j]
    near = (t[j + steady] - t[j - steady]) <= 2 * steady * MAX_STEP_TIME
    keep[j] = np.where(near & (before > 0) & (after > 0), 1,
                       np.where(near & (before < 0) & (after < 0), -1, 0))
    return v, keep


def find_trips(data: FieldData, options: TripOptions | None = None) -> TripSamples:
    """The moving samples of the clean trips of a time log (module docstring)."""
    opt = options or TripOptions()
    if not data.has("bit_depth"):
        raise FieldDataError(f"{data.path}: a time log needs the bit depth of the pipe tally "
                             "(bit_depth_m, or --column bit_depth=HEADER:UNIT)")
    if not data.has("hookload"):
        raise FieldDataError(f"{data.path}: a time log needs a hookload column (hookload_kN, "
                             "or --column hookload=HEADER:UNIT)")
    check_time(data)
    t = data.values["time"]
    bit = data.values["bit_depth"]
    hook = data.values["hookload"]
    n = data.n_rows
    x, reset = bit_motion(data)
    v, steady = _central_speed(x, t)
    stroke = _strokes(x)
    has_hook = np.isfinite(hook)
    n_hook = int(has_hook.sum())
    if n_hook == 0:
        raise FieldDataError(f"{data.path}: the hookload column {data.describe('hookload')} "
                             "has no values")
    level = float(np.median(np.sort(hook[has_hook])[: max(1, n_hook // 4)]))
    margin = opt.slips_margin if opt.slips_margin is not None else max(50e3, 0.1 * abs(level))
    threshold = level + margin
    rpm = data.values.get("surface_rpm", np.full(n, np.nan))
    flow = data.values.get("flow_rate", np.full(n, np.nan))

    # per stroke: start row, the x at its start, its sign and net travel
    n_strokes = int(stroke.max()) + 1 if stroke.size and stroke.max() >= 0 else 0
    s_start = np.full(n_strokes, n, dtype=np.int64)
    s_end = np.full(n_strokes, -1, dtype=np.int64)
    for i in np.flatnonzero(stroke >= 0):
        s = stroke[i]
        s_start[s] = min(s_start[s], i)
        s_end[s] = max(s_end[s], i)

    # why each hookload sample is not a trip observation (first reason wins)
    reason = np.full(n, "", dtype=object)
    in_slips = has_hook & (hook < threshold)
    reason[has_hook & in_slips] = "in slips (block weight)"

    def mark(mask, text):
        sel = has_hook & mask & (reason == "")
        reason[sel] = text

    mark(bit < opt.min_depth, "near the surface")
    moving = np.isfinite(v) & (np.abs(v) >= opt.min_speed) & (np.sign(v) == steady) \
        & (steady != 0)
    mark(~moving, "not moving steadily")
    # travel since the start of the sample's stroke, m
    start_x = x[s_start[np.maximum(stroke, 0)]] if n_strokes else x
    travel = np.where(stroke >= 0, np.abs(x - start_x), 0.0)
    mark(travel < opt.breakover_travel, "break-over (loading off the slips)")
    rotating = np.isfinite(rpm) & (rpm > opt.max_rpm)
    circulating = np.isfinite(flow) & (flow > opt.max_flow)
    dirty = has_hook & (reason == "") & (rotating | circulating)
    mark(rotating, "rotating")
    mark(circulating, "circulating")
    candidate = has_hook & ((reason == "") | dirty)

    # trips: runs of rows whose net bit motion over a centred window keeps one sign
    net = np.interp(t + opt.trip_window / 2, t, x) - np.interp(t - opt.trip_window / 2, t, x)
    direction = np.where(net > opt.trip_net_motion, 1, np.where(net < -opt.trip_net_motion,
                                                                 -1, 0))
    sample_trip = np.full(n, -1, dtype=np.int64)
    trips_span: list[tuple[int, int, int]] = []  # (first row, last row, sign)
    i = 0
    while i < n:
        if direction[i] == 0:
            i += 1
            continue
        j = i
        while j + 1 < n and direction[j + 1] == direction[i]:
            j += 1
        if trips_span and trips_span[-1][2] == direction[i] \
                and t[i] - t[trips_span[-1][1]] <= opt.max_pause:
            i0 = trips_span.pop()[0]  # a short rest between two runs the same way
            sample_trip[i0:i] = len(trips_span)
        else:
            i0 = i
        sample_trip[i:j + 1] = len(trips_span)
        trips_span.append((i0, j, int(direction[i])))
        i = j + 1
    against = has_hook & (sample_trip >= 0) & (np.sign(v) != direction) & (reason == "")
    mark(sample_trip < 0, "not in a trip (no net motion)")
    mark(against, "moving against the trip")
    candidate &= (sample_trip >= 0) & ~against
    trip_strokes = [np.unique(stroke[a:b + 1][stroke[a:b + 1] >= 0]) for a, b, _ in trips_span]

    # per stroke: block weight from the in-slips samples beside it
    slips_rows = np.flatnonzero(in_slips)
    slips_t = t[slips_rows]

    def slips_near(s):
        a, b = t[s_start[s]], t[s_end[s]]
        lo = np.searchsorted(slips_t, a - opt.slips_window)
        hi = np.searchsorted(slips_t, a)
        before = slips_rows[lo:hi][-6:]
        lo2 = np.searchsorted(slips_t, b)
        hi2 = np.searchsorted(slips_t, b + opt.slips_window)
        after = slips_rows[lo2:hi2][:6]
        return np.concatenate([before, after])

    kept_trips: list[Trip] = []
    rejected: list[dict] = []
    obs_rows: list[np.ndarray] = []
    obs_trip: list[np.ndarray] = []
    obs_block: list[np.ndarray] = []
    counts_extra: dict[str, int] = {}
    for k, (first, last, sign) in enumerate(trips_span):
        strokes_k = [int(q) for q in trip_strokes[k]]
        rows_all = np.flatnonzero(candidate & (sample_trip == k))
        rows = rows_all[~dirty[rows_all]]
        channel = SLACK_OFF if sign > 0 else PICK_UP
        span = float(np.ptp(bit[rows])) if rows.size else 0.0
        why = None
        if rows_all.size and (rows_all.size - rows.size) > DIRTY_FRACTION * rows_all.size:
            why = (f"{rows_all.size - rows.size} of its {rows_all.size} moving samples rotate "
                   "or circulate")
        elif rows.size < opt.min_trip_samples:
            why = f"{rows.size} moving sample(s), fewer than {opt.min_trip_samples}"
        elif span < opt.min_trip_span:
            why = f"spans {span:.0f} m of bit depth, less than {opt.min_trip_span:g} m"
        if why is not None:
            if rows.size or rows_all.size:
                rejected.append({
                    "direction": "pull out" if channel == PICK_UP else "run in",
                    "start_line": int(data.lines[first]), "end_line": int(data.lines[last]),
                    "depth_from": float(bit[first]), "depth_to": float(bit[last]),
                    "n_samples": int(rows.size), "reason": why})
            key = "short or unclean trip"
            counts_extra[key] = counts_extra.get(key, 0) + int(rows_all.size)
            reason[rows_all] = key
            continue
        reason[rows_all[dirty[rows_all]]] = np.where(
            rotating[rows_all[dirty[rows_all]]], "rotating", "circulating")
        block = np.empty(rows.size)
        trip_slips: list[np.ndarray] = []
        per_stroke: dict[int, float] = {}
        for s in strokes_k:
            near = slips_near(s)
            trip_slips.append(near)
            per_stroke[s] = float(np.median(hook[near])) if near.size else np.nan
        all_slips = np.unique(np.concatenate(trip_slips)) if trip_slips else np.zeros(0, int)
        trip_median = float(np.median(hook[all_slips])) if all_slips.size else level
        for j, r in enumerate(rows):
            b = per_stroke.get(int(stroke[r]), np.nan)
            block[j] = b if np.isfinite(b) else trip_median
        number = len(kept_trips)
        kept_trips.append(Trip(
            number=number + 1, channel=channel,
            start_time=float(t[first]), end_time=float(t[last]),
            start_line=int(data.lines[first]), end_line=int(data.lines[last]),
            depth_from=float(bit[first]), depth_to=float(bit[last]),
            n_strokes=len(strokes_k), n_samples=int(rows.size),
            median_speed=float(np.median(np.abs(v[rows]))),
            block_weight=float(np.median(block)), n_slips_samples=int(all_slips.size)))
        reason[rows] = "used"
        obs_rows.append(rows)
        obs_trip.append(np.full(rows.size, number, dtype=np.int64))
        obs_block.append(block)

    rows = np.concatenate(obs_rows) if obs_rows else np.zeros(0, dtype=np.int64)
    order = np.argsort(rows, kind="stable")
    rows = rows[order]
    trip_idx = (np.concatenate(obs_trip) if obs_trip else np.zeros(0, dtype=np.int64))[order]
    block = (np.concatenate(obs_block) if obs_block else np.zeros(0))[order]
    counts: dict[str, int] = {}
    for r in np.flatnonzero(has_hook):
        key = reason[r] or "not moving steadily"
        counts[key] = counts.get(key, 0) + 1
    samples = TripSamples(
        time=t[rows], line=data.lines[rows], depth=bit[rows], hookload=hook[rows],
        speed=v[rows], slips_block_weight=block, trip=trip_idx,
        channel=np.array([kept_trips[k].channel for k in trip_idx], dtype=object),
        trips=kept_trips, counts=counts, n_rows=n, n_hookload_samples=n_hook,
        n_tally_resets=int(reset.sum()), slips_level=level, slips_threshold=threshold,
        rejected_trips=rejected)
    if not kept_trips:
        raise FieldDataError(
            f"{data.path}: no trips found in {n} rows ({n_hook} hookload samples). Looked for "
            f"the bit moving one way (|speed| >= {opt.min_speed:g} m/s, tally resets "
            f"removed) with no rotation (rpm <= {opt.max_rpm:g}) and no flow (<= "
            f"{opt.max_flow * 60000:g} L/min), the hookload above the in-slips level "
            f"({threshold / 1e3:.0f} kN), spanning at least {opt.min_trip_span:g} m with "
            f"{opt.min_trip_samples} samples or more. Samples: "
            + ", ".join(f"{k}: {c}" for k, c in counts.items())
            + ("; candidate trips rejected: "
               + "; ".join(f"lines {r['start_line']}-{r['end_line']} ({r['reason']})"
                           for r in rejected[:5]) if rejected else "")
            + ". Lower --min-trip-span, or map the columns with --column")
    return samples
