"""Observations: which rows and channels of a field file the fit uses, and why not the
others (MODEL.md 8). Each observation is one value of one channel at one bit depth, SI.

Channels: the broomstick (tripping) channels `pick_up_hookload`, `slack_off_hookload`,
`rotating_hookload`, `off_bottom_torque`, and the drilling-log channels `hookload` and
`surface_torque` (on bottom). What the forward model predicts for each is in
`drillsim.tuning` (package docstring) and `drillsim.tuning.forward`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from drillsim.errors import FieldDataError
from drillsim.fielddata import CANONICAL, FieldData
from drillsim.params import hole_depth

CHANNELS = ("pick_up_hookload", "slack_off_hookload", "rotating_hookload", "off_bottom_torque",
            "hookload", "surface_torque")
BROOMSTICK_CHANNELS = CHANNELS[:4]
DRILLING_CHANNELS = CHANNELS[4:]
HOOKLOAD_CHANNELS = ("pick_up_hookload", "slack_off_hookload", "rotating_hookload", "hookload")
TORQUE_CHANNELS = ("off_bottom_torque", "surface_torque")
CHANNEL_LABEL = {
    "pick_up_hookload": "pick-up hookload",
    "slack_off_hookload": "slack-off hookload",
    "rotating_hookload": "rotating off-bottom hookload",
    "off_bottom_torque": "off-bottom torque",
    "hookload": "on-bottom hookload",
    "surface_torque": "on-bottom surface torque",
}
# a force, torque or bit diameter beyond these (about 100 000 t, 100 MN m, 10 m) is a data
# or unit error; the fit's squared residuals would overflow
PLAUSIBLE = {"force": (1e9, "N"), "torque": (1e8, "N m"), "length": (10.0, "m")}


@dataclass
class Selection:
    """Which rows of a field file are used, and why the others are not."""

    n_rows: int
    n_used_rows: int
    n_dropped: int  # rows of the depth range that give no observation
    n_excluded: int  # rows outside --depth-range (not counted as dropped)
    dropped: dict[str, int]  # reason -> rows
    n_missing_values: int  # channel cells missing in rows that were otherwise kept
    notes: list[str] = field(default_factory=list)


@dataclass
class Observations:
    """Observations (channel, row) flattened; values SI."""

    channel: np.ndarray  # (m,) channel name per observation (object array of str)
    value: np.ndarray  # (m,) N or N m
    depth: np.ndarray  # (m,) bit depth, m
    wob: np.ndarray  # (m,) N (0 for broomstick channels)
    bit_diameter: np.ndarray  # (m,) m (nan: the plan's bit)
    line: np.ndarray  # (m,) file line
    rpm: np.ndarray  # (m,) rpm (nan when unknown)
    selection: Selection

    @property
    def n(self) -> int:
        return int(self.value.size)

    def channels(self) -> list[str]:
        present = set(self.channel.tolist())
        return [c for c in CHANNELS if c in present]

    def subset(self, mask) -> Observations:
        mask = np.asarray(mask, dtype=bool)
        return Observations(self.channel[mask], self.value[mask], self.depth[mask],
                            self.wob[mask], self.bit_diameter[mask], self.line[mask],
                            self.rpm[mask], self.selection)


def _stale_mask(values: np.ndarray, run: int) -> np.ndarray:
    """True where a value belongs to a run of >= `run` consecutive bit-identical values
    (a frozen logger channel: medians of live data differ in the last digit). Runs of
    exact zeros are not flagged: zero torque in a vertical hole or zero rpm while sliding
    are real readings."""
    n = values.size
    stale = np.zeros(n, dtype=bool)
    if run <= 1 or n == 0:
        return stale
    start = 0
    for i in range(1, n + 1):
        if i == n or not (values[i] == values[start]):
            if i - start >= run and np.isfinite(values[start]) and values[start] != 0.0:
                stale[start:i] = True
            start = i
    return stale


def parse_range(text: str | None, option: str) -> tuple[float, float] | None:
    """'LO:HI' in m (either side may be empty) -> (lo, hi)."""
    if text is None or text == "":
        return None
    if ":" not in text:
        raise FieldDataError(f"{option} {text!r}: expected LO:HI in m, e.g. {option} 491:900")
    lo_t, hi_t = text.split(":", 1)
    try:
        lo = float(lo_t) if lo_t.strip() else -math.inf
        hi = float(hi_t) if hi_t.strip() else math.inf
    except ValueError:
        raise FieldDataError(f"{option} {text!r}: LO and HI must be numbers (m)") from None
    if not lo < hi:
        raise FieldDataError(f"{option} {text!r}: LO must be smaller than HI")
    return lo, hi


def select_observations(data: FieldData, *, depth_range=None, min_rpm: float = 10.0,
                        min_wob: float = 0.0, stale_run: int = 5,
                        channels: list[str] | None = None) -> Observations:
    """Turn a field file into observations, dropping what cannot be used.

    Per row and channel: the value must be present (missing cells are dropped and
    counted). Drilling-log channels (on-bottom `hookload`, `surface_torque`) also need
    WOB > `min_wob` (on bottom) and, when a `surface_rpm` column exists, rpm >=
    `min_rpm` (the string rotates: sliding rows carry axial drag and no rotating torque).
    A channel (WOB and rpm included) frozen at one bit-identical value for `stale_run`
    or more consecutive rows is treated as missing there (0 disables the check).
    """
    depth = data.depth
    n = data.n_rows
    available = [c for c in CHANNELS if data.has(c)]
    if channels:
        unknown = [c for c in channels if c not in CHANNELS]
        if unknown:
            raise FieldDataError(f"--channels: unknown channel(s) {unknown}; channels are "
                                 + ", ".join(CHANNELS))
        missing = [c for c in channels if c not in available]
        if missing:
            raise FieldDataError(
                f"{data.path}: --channels asks for {missing}, which the file does not have; "
                f"it has {available or 'no channel'}")
        available = [c for c in available if c in channels]
    if not available:
        raise FieldDataError(
            f"{data.path}: no channel to fit. Columns found: {', '.join(data.headers)}. "
            "Expected a depth column (md_m or bit_depth_m) and at least one of "
            "pick_up_hookload_kN, slack_off_hookload_kN, rotating_hookload_kN, "
            "off_bottom_torque_kNm (tripping / broomstick data) or hookload_kN and "
            "surface_torque_kNm with wob_kN (drilling log); other units: _klbf, _lbf, _N, "
            "_Nm, _ftlbf; other headers: --column CANONICAL=HEADER[:UNIT]")
    drilling = [c for c in available if c in DRILLING_CHANNELS]
    if drilling and not data.has("wob"):
        raise FieldDataError(
            f"{data.path}: the drilling-log channel(s) {drilling} need the weight on bit: "
            f"expected a wob_kN (or wob_klbf, wob_lbf, wob_N) column; columns found: "
            f"{', '.join(data.headers)} (or map one with --column wob=HEADER:UNIT)")

    for name in available + (["wob"] if drilling else []) + (
            ["bit_diameter"] if drilling and data.has("bit_diameter") else []):
        limit, unit = PLAUSIBLE[CANONICAL[name]]
        bad = np.abs(data.values[name]) > limit
        if bad.any():
            r = int(np.flatnonzero(bad)[0])
            raise FieldDataError(
                f"{data.path} line {int(data.lines[r])}, column {data.describe(name)}: "
                f"{data.values[name][r]:.6g} {unit} is not a plausible {name.replace('_', ' ')} "
                f"(more than {limit:g} {unit}); check the value and the unit")

    def stale(name):
        if stale_run and data.has(name):
            return _stale_mask(data.values[name], stale_run)
        return np.zeros(n, dtype=bool)

    in_range = np.isfinite(depth)
    n_excluded = 0
    if depth_range is not None:
        lo, hi = depth_range
        inside = (depth >= lo) & (depth <= hi)
        n_excluded = int(np.sum(np.isfinite(depth) & ~inside))
        in_range &= inside
    missing_depth = ~np.isfinite(depth)

    wob = data.values.get("wob", np.zeros(n))
    rpm = data.values.get("surface_rpm", np.full(n, np.nan))
    wob_stale = stale("wob")
    rpm_stale = stale("surface_rpm")
    bit_d = data.values.get("bit_diameter", np.full(n, np.nan))

    used = np.zeros(n, dtype=bool)
    reason = np.full(n, "", dtype=object)
    reason[missing_depth] = "missing depth"
    n_missing_values = 0
    obs_rows = []
    obs_channel = []
    for name in available:
        v = data.values[name]
        ok = in_range.copy()
        is_stale = stale(name)
        mark = ok & np.isnan(v)
        _mark(reason, mark, "missing value")
        ok &= ~np.isnan(v)
        _mark(reason, ok & is_stale, f"stale {name}")
        ok &= ~is_stale
        if name in DRILLING_CHANNELS:
            bad = np.isnan(wob)
            _mark(reason, ok & bad, "missing value")
            ok &= ~bad
            _mark(reason, ok & wob_stale, "stale wob")
            ok &= ~wob_stale
            _mark(reason, ok & (wob <= min_wob), "off bottom (wob <= min)")
            ok &= wob > min_wob
            if data.has("surface_rpm"):
                _mark(reason, ok & np.isnan(rpm), "missing value")
                ok &= ~np.isnan(rpm)
                _mark(reason, ok & (rpm < min_rpm), "not rotating (rpm < min)")
                ok &= rpm >= min_rpm
                _mark(reason, ok & rpm_stale, "stale surface_rpm")
                ok &= ~rpm_stale
        rows = np.flatnonzero(ok)
        obs_rows.append(rows)
        obs_channel.append(np.full(rows.size, name, dtype=object))
        used |= ok
    for name in available:
        v = data.values[name]
        n_missing_values += int(np.sum(used & in_range & np.isnan(v)))
    considered = in_range | missing_depth
    dropped_rows = considered & ~used
    dropped: dict[str, int] = {}
    for r in np.flatnonzero(dropped_rows):
        key = reason[r] or "no channel value"
        dropped[key] = dropped.get(key, 0) + 1
    rows = np.concatenate(obs_rows) if obs_rows else np.zeros(0, dtype=np.int64)
    chan = np.concatenate(obs_channel) if obs_channel else np.zeros(0, dtype=object)
    is_drill = np.isin(chan, DRILLING_CHANNELS)
    selection = Selection(
        n_rows=n, n_used_rows=int(used.sum()), n_dropped=int(dropped_rows.sum()),
        n_excluded=n_excluded, dropped=dropped, n_missing_values=n_missing_values)
    if drilling and not data.has("surface_rpm"):
        selection.notes.append("no surface_rpm column: every on-bottom row is taken as rotating")
    obs = Observations(
        channel=chan, value=np.array([data.values[c][r] for c, r in zip(chan, rows)]),
        depth=depth[rows], wob=np.where(is_drill, wob[rows], 0.0),
        bit_diameter=bit_d[rows], line=data.lines[rows], rpm=rpm[rows], selection=selection)
    if obs.n == 0:
        detail = ", ".join(f"{k}: {v}" for k, v in dropped.items()) or "none"
        hint = ""
        if dropped.get("not rotating (rpm < min)"):
            hint = " Lower --min-rpm if the string does rotate."
        if any(k.startswith("stale") for k in dropped):
            hint += " Set --stale-run 0 if repeated values are real."
        if depth_range is not None and n_excluded == n:
            hint += f" No row lies in --depth-range {depth_range[0]:g}:{depth_range[1]:g} m."
        raise FieldDataError(
            f"{data.path}: no usable rows: {n} read, {n_excluded} outside the depth range, "
            f"{int(dropped_rows.sum())} dropped ({detail}).{hint}")
    return obs


def _mark(reason: np.ndarray, mask: np.ndarray, text: str) -> None:
    """Record the first reason a row lost a value."""
    sel = mask & (reason == "")
    reason[sel] = text


def check_depths(obs: Observations, plan, trajectory, path) -> None:
    """Every observed bit depth must lie in the hole, on the survey and below the bit."""
    hd = hole_depth(plan)
    survey_end = float(trajectory.hole_end_md)
    bit_len = float(plan.string[-1].length) if plan.string[-1].type == "bit" else 0.0
    order = np.argsort(-obs.depth, kind="stable")
    deepest = order[0]
    if obs.depth[deepest] > hd + 1e-6:
        k = deepest
        raise FieldDataError(
            f"{path} line {int(obs.line[k])}: bit depth {obs.depth[k]:.2f} m is below the hole "
            f"depth {hd:g} m of the plan (wellbore.{len(plan.wellbore) - 1}.bottom_md); "
            f"{int(np.sum(obs.depth > hd + 1e-6))} observation(s) are. Extend the plan's "
            f"wellbore and trajectory, or leave those rows out with --depth-range LO:{hd:g}")
    if obs.depth[deepest] > survey_end + 1e-6:
        k = deepest
        raise FieldDataError(
            f"{path} line {int(obs.line[k])}: bit depth {obs.depth[k]:.2f} m is beyond the end "
            f"of the trajectory ({survey_end:g} m MD); extend the survey or use --depth-range")
    shallow = np.flatnonzero(obs.depth <= bit_len + 1e-6)
    if shallow.size:
        k = shallow[0]
        raise FieldDataError(
            f"{path} line {int(obs.line[k])}: bit depth {obs.depth[k]:.2f} m is not below the "
            f"bit ({bit_len:g} m long); check the depth column and its unit")
