"""Friction-factor tuning on field data (MODEL.md 8), with the static soft-string model
(MODEL.md 2.1) as the forward model.

Observations
------------
Channels (per row of a field file, `drillsim.fielddata`), each against the bit depth:

| channel | model | kind |
|---|---|---|
| `pick_up_hookload` | T_top(pick-up, T_bit = 0) + B | broomstick |
| `slack_off_hookload` | T_top(slack-off, T_bit = 0) + B | broomstick |
| `rotating_hookload` | T_top(rotating, T_bit = 0) + B | broomstick |
| `off_bottom_torque` | mu_c A_c + mu_o A_o | broomstick |
| `hookload` (on bottom) | T_top(rotating, T_bit = -WOB) + B | drilling log |
| `surface_torque` (on bottom) | mu_c A_c(WOB) + mu_o A_o(WOB) + c_b WOB D_bit / 3 | drilling log |

where B is the block (travelling block + top drive) weight, A_c and A_o the integrals
of N r_c over the cased and the open segments of the rotating string (eq. 2.1-2.2; the
rotating normal force does not depend on mu, so torque is linear in mu), D_bit the bit
diameter (per row from a `bit_diameter` column, else the plan's bit) and c_b the bit
torque coefficient (TOB = c_b WOB D_bit / 3, a uniform-pressure flat-bottom bit with
a friction coefficient c_b). B and c_b are nuisance parameters: fitted and reported.

At each observed bit depth the string is the plan's string with pipe added or removed at
the top (`string_at_depth`): deeper than the plan, the top component is lengthened;
shallower, components are taken off the top, the first one kept cut to length. Each
depth's segment bundle is built once; the pick-up and slack-off tops are integrated per
evaluation by one numba kernel over all depths, with the same exact per-segment step as
`drillsim.torque_drag`.

Fit
---
`scipy.optimize.least_squares` (trf, bounded) on residuals normalised per channel by a
noise scale sigma_c: given (`--sigma`) or estimated from the residuals and re-fitted
until stable (robust scale 1.4826 median|r| with the Huber loss, RMS with the linear
loss). Standard errors come from the Jacobian of the normalised residuals at the
solution: cov = s^2 (J^T J)^-1 with s^2 = sum z^2 / (m - p) (linear), or Huber's
proposal-2 form K^2 [sum psi^2 / (m - p)] / [mean psi']^2 (J^T J)^-1 (Huber loss).
Residuals of real logs are correlated along depth, which these formulas ignore; the lag-1
autocorrelation rho of the residuals and the AR(1) inflation factor sqrt((1+rho)/(1-rho))
are reported with the standard errors multiplied by it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numba
import numpy as np

import drillsim.kernels  # noqa: F401  (first: it sets the numba cache folder)
from drillsim.errors import FieldDataError
from drillsim.fielddata import CANONICAL, FieldData
from drillsim.params import build_bundle, hole_depth, section_friction
from drillsim.segments import SegmentBundle
from drillsim.torque_drag import _normal_integral_linear_T, _segment_step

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
MU_START = 0.25  # every fit starts here (MODEL.md 8 default), not at the plan's values
MU_BOUNDS = (0.0, 2.0)
BIT_COEF_BOUNDS = (0.0, 20.0)
HUBER_SCALE = 1.5  # Huber threshold in units of sigma_c
NOT_IDENTIFIABLE_STDERR = 1.0  # a friction factor with a larger a-priori stderr is held
PARAM_UNITS = {"mu_cased": "", "mu_open": "", "mu": "", "block_weight": "N",
               "bit_torque_coefficient": "", "torque_offset": "N m"}
# a force, torque or bit diameter beyond these (about 100 000 t, 100 MN m, 10 m) is a data
# or unit error; the fit's squared residuals would overflow
PLAUSIBLE = {"force": (1e9, "N"), "torque": (1e8, "N m"), "length": (10.0, "m")}


# ------------------------------------------------------------------------ string at depth
def string_at_depth(plan, depth: float):
    """The plan with its string as it is with the bit at `depth` (m): pipe added or
    removed at the top. Raises ValueError when `depth` is not below the bit."""
    comps = list(plan.string)
    lengths = [float(c.length) for c in comps]
    if depth > sum(lengths[1:]) + 1e-9:
        return plan  # place_string lengthens or shortens the top component
    acc = 0.0
    for j in range(len(comps) - 1, -1, -1):
        if acc + lengths[j] >= depth - 1e-9:
            break
        acc += lengths[j]
    if j >= len(comps) - 1 or comps[j].type == "bit":
        raise ValueError(f"bit depth {depth:g} m leaves no pipe above the bit")
    return plan.model_copy(update={"string": comps[j:]})


def bundle_at_depth(plan, trajectory, depth: float, segment_length: float | None = None
                    ) -> SegmentBundle:
    return build_bundle(string_at_depth(plan, depth), trajectory, depth=depth,
                        segment_length=segment_length)


# ------------------------------------------------------------------------ batch kernels
@numba.njit(cache=True)
def _trip_tops(W, inc, dinc, dazi, cased, start, stop, T_bit, mu_c, mu_o, sign, out):
    """Axial force at the top for pick-up (sign +1) or slack-off (sign -1), N.

    Per depth k, bottom-up over its segments start[k] .. stop[k]-1 from T = T_bit[k]:
    the exact frozen-geometry step of drillsim.torque_drag (dT = W cos a +- mu N).
    """
    for k in range(start.shape[0]):
        T = T_bit[k]
        for i in range(stop[k] - 1, start[k] - 1, -1):
            mu = mu_c if cased[i] > 0.5 else mu_o
            T = _segment_step(T, W[i], inc[i], dinc[i], dazi[i], sign * mu)
        out[k] = T


@numba.njit(cache=True)
def _rotating_tops(W, inc, dinc, dazi, r_c, cased, start, stop, T_bit, T_top, A_c, A_o):
    """Rotating string: top axial force (N) and the friction-torque integrals
    A = sum N r_c (N m per unit mu) over the cased and the open segments.

    dT = W cos a;  N from eq. 2.1 with T linear over the segment (closed form, as in
    drillsim.torque_drag);  M = mu_c A_c + mu_o A_o.
    """
    for k in range(start.shape[0]):
        T = T_bit[k]
        ac = 0.0
        ao = 0.0
        for i in range(stop[k] - 1, start[k] - 1, -1):
            T_up = T + W[i] * math.cos(inc[i])
            N = _normal_integral_linear_T(T, T_up, W[i], inc[i], dinc[i], dazi[i])
            if cased[i] > 0.5:
                ac += N * r_c[i]
            else:
                ao += N * r_c[i]
            T = T_up
        T_top[k] = T
        A_c[k] = ac
        A_o[k] = ao


class DepthSet:
    """Segment bundles of the string at a set of bit depths, flattened for the kernels."""

    def __init__(self, plan, trajectory, depths, segment_length: float | None = None):
        self.depths = np.asarray(depths, dtype=float)
        bundles = [bundle_at_depth(plan, trajectory, float(d), segment_length)
                   for d in self.depths]
        self.bundles = bundles
        counts = np.array([b.n for b in bundles], dtype=np.int64)
        self.stop = np.cumsum(counts)
        self.start = self.stop - counts

        def cat(name):
            return np.ascontiguousarray(np.concatenate([getattr(b, name) for b in bundles]),
                                        dtype=np.float64)

        self.W = cat("weight_buoyed")
        self.inc = cat("inc_mean")
        self.dinc = cat("dinc")
        self.dazi = cat("dazi")
        self.r_c = cat("contact_radius")
        self.cased = cat("cased")
        self.bit_diameter = np.array([b.bit_diameter for b in bundles])
        self.string_length = np.array([b.md_bottom[-1] - b.md_top[0] for b in bundles])

    def trip(self, index, T_bit, mu_c: float, mu_o: float, sign: float) -> np.ndarray:
        idx = np.asarray(index, dtype=np.int64)
        out = np.empty(idx.size)
        _trip_tops(self.W, self.inc, self.dinc, self.dazi, self.cased,
                   self.start[idx], self.stop[idx],
                   np.ascontiguousarray(T_bit, dtype=np.float64), float(mu_c), float(mu_o),
                   float(sign), out)
        return out

    def rotating(self, index, T_bit) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        idx = np.asarray(index, dtype=np.int64)
        T_top = np.empty(idx.size)
        A_c = np.empty(idx.size)
        A_o = np.empty(idx.size)
        _rotating_tops(self.W, self.inc, self.dinc, self.dazi, self.r_c, self.cased,
                       self.start[idx], self.stop[idx],
                       np.ascontiguousarray(T_bit, dtype=np.float64), T_top, A_c, A_o)
        return T_top, A_c, A_o


# ------------------------------------------------------------------------ observations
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


# ------------------------------------------------------------------------ the model
class ForwardModel:
    """Predictions of every observation for given parameters (SI)."""

    def __init__(self, plan, trajectory, obs: Observations, segment_length=None):
        self.plan = plan
        self.obs = obs
        self.segment_length = segment_length
        depths, inverse = np.unique(np.round(obs.depth, 6), return_inverse=True)
        self.depth_set = DepthSet(plan, trajectory, depths, segment_length)
        self.index = inverse.astype(np.int64)
        ch = obs.channel
        self.masks = {c: ch == c for c in CHANNELS}
        plan_bit = self.depth_set.bit_diameter[self.index]
        self.bit_diameter = np.where(np.isfinite(obs.bit_diameter), obs.bit_diameter, plan_bit)
        # rotating channels: mu-independent tops and torque integrals, once
        rot = self.masks["rotating_hookload"] | self.masks["off_bottom_torque"] \
            | self.masks["hookload"] | self.masks["surface_torque"]
        self.T_rot = np.zeros(obs.n)
        self.A_c = np.zeros(obs.n)
        self.A_o = np.zeros(obs.n)
        if rot.any():
            T, ac, ao = self.depth_set.rotating(self.index[rot], -obs.wob[rot])
            self.T_rot[rot], self.A_c[rot], self.A_o[rot] = T, ac, ao
        self.pu = self.masks["pick_up_hookload"]
        self.so = self.masks["slack_off_hookload"]
        self.hook = np.zeros(obs.n, dtype=bool)
        for c in HOOKLOAD_CHANNELS:
            self.hook |= self.masks[c]
        self.bit_lever = np.where(self.masks["surface_torque"],
                                  obs.wob * self.bit_diameter / 3.0, 0.0)
        self.has_cased = bool(np.any(self.depth_set.cased > 0.5))
        self.has_open = bool(np.any(self.depth_set.cased < 0.5))

    def predict(self, mu_c: float, mu_o: float, block: float, c_bit: float,
                torque_offset: float = 0.0) -> np.ndarray:
        obs = self.obs
        y = np.zeros(obs.n)
        if self.pu.any():
            y[self.pu] = self.depth_set.trip(self.index[self.pu], -obs.wob[self.pu],
                                             mu_c, mu_o, +1.0)
        if self.so.any():
            y[self.so] = self.depth_set.trip(self.index[self.so], -obs.wob[self.so],
                                             mu_c, mu_o, -1.0)
        rot_hl = self.masks["rotating_hookload"] | self.masks["hookload"]
        y[rot_hl] = self.T_rot[rot_hl]
        y[self.hook] += block
        tq = self.masks["off_bottom_torque"] | self.masks["surface_torque"]
        y[tq] = (mu_c * self.A_c[tq] + mu_o * self.A_o[tq] + c_bit * self.bit_lever[tq]
                 + torque_offset)
        return y

    def friction_torque(self, mu_c: float, mu_o: float) -> np.ndarray:
        return mu_c * self.A_c + mu_o * self.A_o


# ------------------------------------------------------------------------ fit
def huber_kappa(c: float) -> float:
    """E[psi_c(Z)^2] for Z ~ N(0, 1), psi_c(z) = clip(z, -c, c):
    2 Phi(c) - 1 - 2 c phi(c) + 2 c^2 (1 - Phi(c))."""
    phi = math.exp(-0.5 * c * c) / math.sqrt(2 * math.pi)
    Phi = 0.5 * (1 + math.erf(c / math.sqrt(2)))
    return 2 * Phi - 1 - 2 * c * phi + 2 * c * c * (1 - Phi)


@dataclass
class FitOptions:
    mu_cased: str | float = "fit"  # "fit" | "same" (tied to mu_open) | value
    mu_open: str | float = "fit"  # "fit" | value
    block_weight: str | float = "fit"  # "fit" | value (N)
    bit_torque_coefficient: str | float = "fit"
    # N m, a constant surface-torque offset: "auto" fits it for drilling logs (on-bottom
    # torque) and holds it at 0 for broomstick data; "fit"; or a value to hold
    torque_offset: str | float = "auto"
    loss: str = "huber"  # "huber" | "linear"
    sigma: dict[str, float] = field(default_factory=dict)  # channel -> N or N m
    max_reweight: int = 6


@dataclass
class FitResult:
    names: list[str]  # fitted parameter names
    values: dict[str, float]  # every parameter (fitted or held)
    stderr: dict[str, float]  # fitted ones
    correlation: np.ndarray
    fixed: dict[str, float]  # held parameters and their values
    held_reason: dict[str, str]
    sigma: dict[str, float]
    residual: np.ndarray  # measured - model, SI, per observation
    prediction: np.ndarray
    stats: dict[str, dict]
    converged: bool
    message: str
    nfev: int
    cost: float
    serial_factor: float
    lag1: float
    wall_time: float
    warnings: list[str] = field(default_factory=list)

    @property
    def mu_cased(self) -> float | None:
        return self.values.get("mu_cased")

    @property
    def mu_open(self) -> float | None:
        return self.values.get("mu_open")


def _option_value(value, name: str) -> float | None:
    """None for 'fit', else the number."""
    if isinstance(value, str):
        v = value.strip().lower()
        if v in ("fit", ""):
            return None
        try:
            return float(v)
        except ValueError:
            raise FieldDataError(f"--{name.replace('_', '-')} {value!r}: expected 'fit' or a "
                                 "number") from None
    return float(value)


def _plan_mu(plan, kind: str) -> float:
    for section in plan.wellbore:
        if section.type == kind:
            return section_friction(section)[1]
    return MU_START


def channel_stats(obs: Observations, residual: np.ndarray, measured: np.ndarray) -> dict:
    out = {}
    for c in obs.channels():
        m = obs.channel == c
        r = residual[m]
        order = np.argsort(obs.depth[m], kind="stable")
        rs = r[order]
        lag1 = _lag1(rs)
        out[c] = {
            "n": int(m.sum()),
            "rms": float(np.sqrt(np.mean(r ** 2))),
            "mean": float(np.mean(r)),
            "std": float(np.std(r)),
            "max_abs": float(np.max(np.abs(r))),
            "robust_sigma": float(1.4826 * np.median(np.abs(r - np.median(r)))),
            "lag1_autocorrelation": lag1,
            "measured_mean": float(np.mean(measured[m])),
            "relative_rms": float(np.sqrt(np.mean(r ** 2)) / max(np.mean(np.abs(measured[m])),
                                                                 1e-300)),
        }
    return out


def _lag1(r: np.ndarray) -> float:
    if r.size < 3:
        return 0.0
    d = r - r.mean()
    den = float(np.dot(d, d))
    if den <= 0:
        return 0.0
    return float(np.dot(d[1:], d[:-1]) / den)


class Fitter:
    """Builds the parameter vector, runs the fit, computes the uncertainty."""

    def __init__(self, model: ForwardModel, options: FitOptions):
        self.model = model
        self.opt = options
        obs = model.obs
        self.warnings: list[str] = []
        self.held_reason: dict[str, str] = {}
        present = set(obs.channels())
        mu_c_opt = options.mu_cased
        tied = isinstance(mu_c_opt, str) and mu_c_opt.strip().lower() == "same"
        self.tied = tied
        self.fixed: dict[str, float] = {}
        names: list[str] = []
        mu_o_fixed = _option_value(options.mu_open, "mu_open")
        mu_c_fixed = None if tied else _option_value(mu_c_opt, "mu_cased")
        if not model.has_open and not tied:
            self.fixed["mu_open"] = mu_o_fixed if mu_o_fixed is not None else _plan_mu(model.plan, "open")
            self.held_reason["mu_open"] = "no open hole along the string at the observed depths"
            mu_o_fixed = self.fixed["mu_open"]
        if tied:
            if mu_o_fixed is None:
                names.append("mu")
            else:
                self.fixed["mu"] = mu_o_fixed
        else:
            if not model.has_cased:
                self.fixed["mu_cased"] = (mu_c_fixed if mu_c_fixed is not None
                                          else _plan_mu(model.plan, "cased"))
                self.held_reason["mu_cased"] = "no cased hole in the plan along the string"
            elif mu_c_fixed is None:
                names.append("mu_cased")
            else:
                self.fixed["mu_cased"] = mu_c_fixed
            if mu_o_fixed is None and "mu_open" not in self.fixed:
                names.append("mu_open")
            elif "mu_open" not in self.fixed:
                self.fixed["mu_open"] = mu_o_fixed
        has_hook = any(c in present for c in HOOKLOAD_CHANNELS)
        bw = _option_value(options.block_weight, "block_weight")
        if has_hook:
            if bw is None:
                names.append("block_weight")
            else:
                self.fixed["block_weight"] = bw
        else:
            self.fixed["block_weight"] = bw if bw is not None else 0.0
        cb = _option_value(options.bit_torque_coefficient, "bit_torque_coefficient")
        if "surface_torque" in present:
            if cb is None:
                names.append("bit_torque_coefficient")
            else:
                self.fixed["bit_torque_coefficient"] = cb
        else:
            self.fixed["bit_torque_coefficient"] = cb if cb is not None else 0.0
        to_opt = options.torque_offset
        if isinstance(to_opt, str) and to_opt.strip().lower() == "auto":
            to_opt = "fit" if "surface_torque" in present else 0.0
        to = _option_value(to_opt, "torque_offset")
        if to is None and present & set(TORQUE_CHANNELS):
            names.append("torque_offset")
        else:
            self.fixed["torque_offset"] = to if to is not None else 0.0
        self.names = names
        if not any(n.startswith("mu") for n in names):
            self.warnings.append("no friction factor is fitted (all held)")

    # parameters ------------------------------------------------------------
    def unpack(self, p) -> dict[str, float]:
        v = dict(self.fixed)
        v.update({n: float(x) for n, x in zip(self.names, p)})
        if "mu" in v:
            v["mu_cased"] = v["mu_open"] = v["mu"]
        return v

    def _args(self, v):
        return (v["mu_cased"], v["mu_open"], v["block_weight"], v["bit_torque_coefficient"],
                v["torque_offset"])

    def start(self) -> np.ndarray:
        model = self.model
        obs = model.obs
        v = self.unpack([MU_START if n.startswith("mu") else 0.0 for n in self.names])
        x = []
        for n in self.names:
            if n.startswith("mu"):
                x.append(MU_START)
            elif n == "block_weight":
                y0 = model.predict(*self._args({**v, "block_weight": 0.0}))
                x.append(float(np.median((obs.value - y0)[model.hook])))
            elif n == "torque_offset":
                x.append(0.0)
            elif n == "bit_torque_coefficient":
                m = model.masks["surface_torque"]
                rest = obs.value[m] - model.friction_torque(v["mu_cased"], v["mu_open"])[m]
                lever = model.bit_lever[m]
                c0 = float(np.dot(lever, rest) / max(np.dot(lever, lever), 1e-300))
                x.append(min(max(c0, 0.02), 5.0))
        return np.array(x, dtype=float)

    def bounds(self):
        lo, hi = [], []
        for n in self.names:
            if n.startswith("mu"):
                lo.append(MU_BOUNDS[0]), hi.append(MU_BOUNDS[1])
            elif n in ("block_weight", "torque_offset"):
                lo.append(-np.inf), hi.append(np.inf)
            else:
                lo.append(BIT_COEF_BOUNDS[0]), hi.append(BIT_COEF_BOUNDS[1])
        return np.array(lo), np.array(hi)

    def x_scale(self) -> np.ndarray:
        scale = {"block_weight": 1e4, "torque_offset": 1e3}
        return np.array([scale.get(n, 0.1) for n in self.names])

    # residuals -------------------------------------------------------------
    def raw_residual(self, p) -> np.ndarray:
        return self.model.obs.value - self.model.predict(*self._args(self.unpack(p)))

    def initial_sigma(self) -> dict[str, float]:
        obs = self.model.obs
        sig = {}
        for c in obs.channels():
            if c in self.opt.sigma:
                sig[c] = float(self.opt.sigma[c])
                continue
            y = np.abs(obs.value[obs.channel == c])
            floor = 1e3 if c in HOOKLOAD_CHANNELS else 10.0
            sig[c] = max(0.02 * float(np.median(y)), floor)
        return sig

    def _sigma_vector(self, sig: dict[str, float]) -> np.ndarray:
        obs = self.model.obs
        s = np.ones(obs.n)
        for c, v in sig.items():
            s[obs.channel == c] = v
        return s

    def _estimate_sigma(self, r: np.ndarray, old: dict[str, float]) -> dict[str, float]:
        """Noise scale per channel from the residuals: RMS with the linear loss; with the
        Huber loss Huber's proposal 2, the s solving sum psi(r/s)^2 = (n - p) kappa with
        kappa = E[psi(Z)^2] for a standard normal Z (robust to outliers, and unlike the
        MAD not collapsed by a cluster of exact zeros)."""
        obs = self.model.obs
        new = {}
        p_share = len(self.names) / max(len(old), 1)
        c = HUBER_SCALE
        kappa = huber_kappa(c)
        for ch in old:
            if ch in self.opt.sigma:
                new[ch] = old[ch]
                continue
            rc = r[obs.channel == ch]
            dof = max(rc.size - p_share, 1.0)
            s = float(np.sqrt(np.sum(rc ** 2) / dof))
            if self.opt.loss != "linear" and s > 0:
                for _ in range(50):
                    psi = np.clip(rc / s, -c, c)
                    s_new = s * math.sqrt(float(np.sum(psi ** 2)) / (dof * kappa))
                    if abs(s_new / s - 1.0) < 1e-6:
                        s = s_new
                        break
                    s = s_new
            scale = float(np.median(np.abs(obs.value[obs.channel == ch]))) or 1.0
            new[ch] = max(s, 1e-9 * scale, 1e-12)
        return new

    def _solve(self, x0, sigma_vec):
        from scipy.optimize import least_squares

        def fun(p):
            return self.raw_residual(p) / sigma_vec

        lo, hi = self.bounds()
        span = np.where(np.isfinite(hi - lo), hi - lo, 1.0)
        x0 = np.minimum(np.maximum(x0, lo + 1e-9 * span), hi - 1e-9 * span)
        loss = "linear" if self.opt.loss == "linear" else "huber"
        return least_squares(fun, x0, bounds=(lo, hi), method="trf", loss=loss,
                             f_scale=HUBER_SCALE if loss == "huber" else 1.0,
                             x_scale=self.x_scale(), ftol=1e-12, xtol=1e-12, gtol=1e-12,
                             max_nfev=2000)

    def jacobian(self, p, sigma_vec) -> np.ndarray:
        """Central differences of the normalised residuals, (m, n)."""
        J = np.empty((self.model.obs.n, len(p)))
        lo, hi = self.bounds()
        for j, n in enumerate(self.names):
            h = 1e-5 if n.startswith("mu") or n == "bit_torque_coefficient" else 1.0
            a = p.copy()
            b = p.copy()
            a[j] = min(p[j] + h, hi[j])
            b[j] = max(p[j] - h, lo[j])
            J[:, j] = (self.raw_residual(a) - self.raw_residual(b)) / (a[j] - b[j]) / sigma_vec
        return J

    def covariance(self, p, sigma_vec) -> np.ndarray:
        """Sandwich (heteroscedasticity-consistent) covariance of the M-estimate:
        cov = m/(m-p) A^-1 B A^-1,  A = J^T diag(psi'(z)) J,  B = J^T diag(psi(z)^2) J,
        with z the normalised residuals and psi(z) = z (linear) or clip(z, -c, c) (Huber).
        """
        z = self.raw_residual(p) / sigma_vec
        J = self.jacobian(p, sigma_vec)
        m, k = J.shape
        if self.opt.loss == "linear":
            psi, dpsi = z, np.ones_like(z)
        else:
            c = HUBER_SCALE
            psi = np.clip(z, -c, c)
            dpsi = (np.abs(z) <= c).astype(float)
        A = J.T @ (dpsi[:, None] * J)
        B = J.T @ ((psi ** 2)[:, None] * J)
        try:
            Ainv = np.linalg.inv(A)
        except np.linalg.LinAlgError:
            Ainv = np.linalg.pinv(A)
        return m / max(m - k, 1) * Ainv @ B @ Ainv

    # driver ----------------------------------------------------------------
    def run(self) -> FitResult:
        t0 = time.perf_counter()
        model = self.model
        obs = model.obs
        if not self.names:
            v = self.unpack([])
            pred = model.predict(*self._args(v))
            r = obs.value - pred
            return self._result(np.zeros(0), v, np.zeros((0, 0)), self.initial_sigma(), r,
                                pred, True, "nothing to fit", 0, 0.0, t0)
        self._hold_unidentifiable()
        if obs.n <= len(self.names):
            raise FieldDataError(
                f"{obs.n} observation(s) cannot determine {len(self.names)} parameters "
                f"({', '.join(self.names)}); give more rows or hold parameters (--mu-cased "
                "same, --block-weight VALUE, --bit-torque-coefficient VALUE)")
        sigma = self.initial_sigma()
        x = self.start()
        nfev = 0
        res = None
        for _ in range(max(1, self.opt.max_reweight)):
            res = self._solve(x, self._sigma_vector(sigma))
            nfev += int(res.nfev)
            x = res.x
            new = self._estimate_sigma(self.raw_residual(x), sigma)
            change = max(abs(new[c] / sigma[c] - 1.0) for c in sigma)
            sigma = new
            if change < 0.01:
                break
        res = self._solve(x, self._sigma_vector(sigma))
        nfev += int(res.nfev)
        x = res.x
        sv = self._sigma_vector(sigma)
        cov = self.covariance(x, sv)
        v = self.unpack(x)
        pred = model.predict(*self._args(v))
        r = obs.value - pred
        converged = bool(res.success) and bool(np.all(np.isfinite(x)))
        lo, hi = self.bounds()
        for j, n in enumerate(self.names):
            if n.startswith("mu") and (x[j] <= lo[j] + 1e-9 or x[j] >= hi[j] - 1e-9):
                self.warnings.append(f"{n} = {x[j]:.3g} is at its bound [{lo[j]:g}, {hi[j]:g}]; "
                                     "the data do not support a friction factor there")
        return self._result(x, v, cov, sigma, r, pred, converged, str(res.message), nfev,
                            float(res.cost), t0)

    def _hold_unidentifiable(self) -> None:
        """Hold a friction factor the observations cannot resolve (e.g. casing only in
        the vertical: no wall contact there) at the plan's value, with a warning."""
        x = self.start()
        sv = self._sigma_vector(self.initial_sigma())
        J = self.jacobian(x, sv)
        keep = []
        for j, n in enumerate(self.names):
            norm = float(np.linalg.norm(J[:, j]))
            if n.startswith("mu") and (norm == 0.0 or 1.0 / norm > NOT_IDENTIFIABLE_STDERR):
                kind = "cased" if n == "mu_cased" else "open"
                value = _plan_mu(self.model.plan, kind)
                self.fixed[n] = value
                self.held_reason[n] = ("the observations are insensitive to it (no wall contact "
                                       f"in the {kind} hole at the observed depths)")
                self.warnings.append(f"{n} cannot be resolved by these data; held at the "
                                     f"plan's {value:g}")
            else:
                keep.append(n)
        self.names = keep

    def _result(self, x, v, cov, sigma, r, pred, converged, message, nfev, cost, t0):
        obs = self.model.obs
        k = len(self.names)
        se = np.sqrt(np.maximum(np.diag(cov), 0.0)) if k else np.zeros(0)
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = cov / np.outer(se, se) if k else np.zeros((0, 0))
        corr = np.where(np.isfinite(corr), corr, 0.0)
        stats = channel_stats(obs, r, obs.value)
        # AR(1) inflation from the observation-weighted lag-1 autocorrelation
        n_tot = sum(s["n"] for s in stats.values())
        lag1 = sum(s["lag1_autocorrelation"] * s["n"] for s in stats.values()) / max(n_tot, 1)
        rho = min(max(lag1, 0.0), 0.99)
        factor = math.sqrt((1 + rho) / (1 - rho))
        stderr = {n: float(s) for n, s in zip(self.names, se)}
        values = dict(v)
        if "mu" in self.names:
            stderr["mu_cased"] = stderr["mu_open"] = stderr["mu"]
        return FitResult(
            names=list(self.names), values=values, stderr=stderr, correlation=corr,
            fixed=dict(self.fixed), held_reason=dict(self.held_reason), sigma=sigma,
            residual=r, prediction=pred, stats=stats, converged=converged, message=message,
            nfev=nfev, cost=cost, serial_factor=factor, lag1=lag1,
            wall_time=time.perf_counter() - t0, warnings=list(self.warnings))


# ------------------------------------------------------------------------ top level
@dataclass
class TuneOutcome:
    fit: FitResult
    model: ForwardModel
    obs: Observations
    fitter: Fitter
    plan: object
    trajectory: object
    validation: dict | None = None
    validation_model: ForwardModel | None = None
    notes: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)


def tune(plan, trajectory, data: FieldData, options: FitOptions | None = None, *,
         depth_range=None, validate_range=None, min_rpm: float = 10.0, min_wob: float = 0.0,
         stale_run: int = 5, channels=None, segment_length=None) -> TuneOutcome:
    """Select the observations, fit, and (with `validate_range`) predict held-out rows."""
    options = options or FitOptions()
    t0 = time.perf_counter()
    obs = select_observations(data, depth_range=depth_range, min_rpm=min_rpm, min_wob=min_wob,
                              stale_run=stale_run, channels=channels)
    check_depths(obs, plan, trajectory, data.path)
    t1 = time.perf_counter()
    model = ForwardModel(plan, trajectory, obs, segment_length)
    t2 = time.perf_counter()
    fitter = Fitter(model, options)
    fit = fitter.run()
    t3 = time.perf_counter()
    outcome = TuneOutcome(fit, model, obs, fitter, plan, trajectory,
                          timings={"read_select": t1 - t0, "bundles": t2 - t1, "fit": t3 - t2})
    outcome.notes += obs.selection.notes
    outcome.notes += _sanity_notes(data, plan, model, fit)
    if validate_range is not None:
        vobs = select_observations(data, depth_range=validate_range, min_rpm=min_rpm,
                                   min_wob=min_wob, stale_run=stale_run, channels=channels)
        check_depths(vobs, plan, trajectory, data.path)
        vmodel = ForwardModel(plan, trajectory, vobs, segment_length)
        v = fit.values
        pred = vmodel.predict(v["mu_cased"], v["mu_open"], v["block_weight"],
                              v["bit_torque_coefficient"], v["torque_offset"])
        r = vobs.value - pred
        outcome.validation = {
            "depth_range": list(validate_range),
            "n_points": vobs.n,
            "n_dropped": vobs.selection.n_dropped,
            "rms_residual": {c: s["rms"] for c, s in channel_stats(vobs, r, vobs.value).items()},
            "residuals": channel_stats(vobs, r, vobs.value),
            "prediction": pred,
            "residual": r,
        }
        outcome.validation_model = vmodel
    return outcome


def _sanity_notes(data: FieldData, plan, model: ForwardModel, fit: FitResult) -> list[str]:
    notes = []
    if data.has("mud_density"):
        rho = data.values["mud_density"]
        rho = rho[np.isfinite(rho)]
        if rho.size:
            med = float(np.median(rho))
            if abs(med / plan.fluid.density - 1.0) > 0.03:
                notes.append(f"the log's median mud density {med:.0f} kg/m3 differs from the "
                             f"plan's {plan.fluid.density:.0f} kg/m3 by more than 3 %")
    for c, s in fit.stats.items():
        if s["relative_rms"] > 0.5:
            notes.append(f"{c}: the RMS residual is {s['relative_rms']:.0%} of the measured "
                         "values; check the column's unit and the plan's string")
    return notes


# ------------------------------------------------------------------------ reporting
def yaml_snippet(plan, fit: FitResult) -> str:
    """Wellbore sections with the fitted kinetic friction (static keeps the plan's ratio
    to kinetic, 1.2 by default), ready to paste over the plan's `wellbore:`."""
    lines = ["wellbore:"]
    for section in plan.wellbore:
        mu_k = fit.values["mu_cased"] if section.type == "cased" else fit.values["mu_open"]
        s_plan, k_plan = section_friction(section)
        ratio = s_plan / k_plan if k_plan > 0 else 1.2
        size = (f"inner_diameter: {section.inner_diameter:.5g}" if section.type == "cased"
                else f"diameter: {section.diameter:.5g}")
        lines.append(
            f"  - {{type: {section.type}, bottom_md: {section.bottom_md:g}, {size}, "
            f"friction: {{static: {min(ratio * mu_k, 2.0):.3f}, kinetic: {mu_k:.3f}}}}}")
    return "\n".join(lines)


def set_overrides(plan, fit: FitResult) -> list[str]:
    out = []
    for i, section in enumerate(plan.wellbore):
        mu_k = fit.values["mu_cased"] if section.type == "cased" else fit.values["mu_open"]
        s_plan, k_plan = section_friction(section)
        ratio = s_plan / k_plan if k_plan > 0 else 1.2
        out.append(f"wellbore.{i}.friction={{static: {min(ratio * mu_k, 2.0):.3f}, "
                   f"kinetic: {mu_k:.3f}}}")
    return out


def result_dict(outcome: TuneOutcome) -> dict:
    """The JSON report (SI units)."""
    fit = outcome.fit
    obs = outcome.obs
    sel = obs.selection
    v = fit.values
    names = fit.names
    fitted_mu_c = "mu_cased" in names or "mu" in names
    fitted_mu_o = "mu_open" in names or "mu" in names
    d = {
        "mu_cased": v["mu_cased"] if (outcome.model.has_cased or fitted_mu_c) else None,
        "mu_open": v["mu_open"] if (outcome.model.has_open or fitted_mu_o) else None,
        "mu_cased_stderr": fit.stderr.get("mu_cased"),
        "mu_open_stderr": fit.stderr.get("mu_open"),
        "mu_tied": "mu" in names or "mu" in fit.fixed,
    }
    if "block_weight" in names:
        d["block_weight"] = v["block_weight"]
        d["block_weight_stderr"] = fit.stderr["block_weight"]
    if "bit_torque_coefficient" in names:
        d["bit_torque_coefficient"] = v["bit_torque_coefficient"]
        d["bit_torque_coefficient_stderr"] = fit.stderr["bit_torque_coefficient"]
    if "torque_offset" in names:
        d["torque_offset"] = v["torque_offset"]
        d["torque_offset_stderr"] = fit.stderr["torque_offset"]
    d.update({
        "fitted": names,
        "held": {k: val for k, val in fit.fixed.items() if k != "mu"},
        "held_reason": fit.held_reason,
        "correlation": {"parameters": names, "matrix": fit.correlation.tolist()},
        "stderr_serial_factor": fit.serial_factor,
        "residual_lag1_autocorrelation": fit.lag1,
        "stderr_serial": {k: s * fit.serial_factor for k, s in fit.stderr.items()},
        "rms_residual": {c: s["rms"] for c, s in fit.stats.items()},
        "residuals": fit.stats,
        "sigma": fit.sigma,
        "loss": outcome.fitter.opt.loss,
        "channels": obs.channels(),
        "kind": _kind(obs),
        "n_points": obs.n,
        "n_rows": sel.n_rows,
        "n_used_rows": sel.n_used_rows,
        "n_dropped": sel.n_dropped,
        "dropped": sel.dropped,
        "n_excluded": sel.n_excluded,
        "n_missing_values": sel.n_missing_values,
        "depth_min": float(obs.depth.min()),
        "depth_max": float(obs.depth.max()),
        "n_depths": int(outcome.model.depth_set.depths.size),
        "converged": fit.converged,
        "message": fit.message,
        "nfev": fit.nfev,
        "wall_time_s": fit.wall_time,
        "timings_s": outcome.timings,
        "warnings": fit.warnings,
        "notes": outcome.notes,
        "yaml_snippet": yaml_snippet(outcome.plan, fit),
        "set_overrides": set_overrides(outcome.plan, fit),
    })
    if outcome.validation is not None:
        val = {k: x for k, x in outcome.validation.items() if k not in ("prediction", "residual")}
        d["validation"] = val
    return d


def _kind(obs: Observations) -> str:
    chans = set(obs.channels())
    kinds = []
    if chans & set(BROOMSTICK_CHANNELS):
        kinds.append("broomstick")
    if chans & set(DRILLING_CHANNELS):
        kinds.append("drilling")
    return "+".join(kinds)


# ------------------------------------------------------------------------ plots
def plot(outcome: TuneOutcome, path: Path | str, fan=(0.1, 0.2, 0.3, 0.4, 0.5)) -> Path:
    """Broomstick (measured over model curves for a fan of friction factors, the fit
    highlighted) for tripping data; measured and fitted torque and hookload against depth
    for drilling logs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    obs = outcome.obs
    chans = obs.channels()
    broom = [c for c in chans if c in BROOMSTICK_CHANNELS]
    drill = [c for c in chans if c in DRILLING_CHANNELS]
    panels = []
    if broom:
        if any(c in HOOKLOAD_CHANNELS for c in broom):
            panels.append("broom_hook")
        if "off_bottom_torque" in broom:
            panels.append("broom_torque")
    if drill:
        if "surface_torque" in drill:
            panels.append("drill_torque")
        if "hookload" in drill:
            panels.append("drill_hook")
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 6.5), squeeze=False)
    axes = axes[0]
    v = outcome.fit.values
    for ax, panel in zip(axes, panels):
        if panel.startswith("broom"):
            _broom_panel(ax, outcome, panel, fan)
        else:
            _drill_panel(ax, outcome, panel)
    title = f"{outcome.plan.name}: mu_cased {_fmt_mu(outcome, 'mu_cased')}, " \
            f"mu_open {_fmt_mu(outcome, 'mu_open')}"
    if "block_weight" in outcome.fit.names:
        title += f", block {v['block_weight'] / 1e3:.1f} kN"
    if "bit_torque_coefficient" in outcome.fit.names:
        title += f", bit coef. {v['bit_torque_coefficient']:.3f}"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _fmt_mu(outcome, name):
    v = outcome.fit.values[name]
    se = outcome.fit.stderr.get(name)
    return f"{v:.3f} ± {se:.3f}" if se is not None else f"{v:.3f} (held)"


def _broom_panel(ax, outcome: TuneOutcome, panel: str, fan) -> None:
    obs = outcome.obs
    v = outcome.fit.values
    lo, hi = float(obs.depth.min()), float(obs.depth.max())
    grid = np.linspace(lo, hi, 60)
    ds = DepthSet(outcome.plan, outcome.trajectory, grid, outcome.model.segment_length)
    idx = np.arange(grid.size)
    zero = np.zeros(grid.size)
    T_rot, A_c, A_o = ds.rotating(idx, zero)
    bw = v["block_weight"]
    if panel == "broom_hook":
        for k, mu in enumerate(fan):
            pu = ds.trip(idx, zero, mu, mu, +1.0) + bw
            so = ds.trip(idx, zero, mu, mu, -1.0) + bw
            ax.plot(pu / 1e3, grid, color="0.7", lw=0.8)
            ax.plot(so / 1e3, grid, color="0.7", lw=0.8, ls="--")
            ax.annotate(f"{mu:g}", (pu[-1] / 1e3, grid[-1]), fontsize=7, color="0.4")
            ax.annotate(f"{mu:g}", (so[-1] / 1e3, grid[-1]), fontsize=7, color="0.4")
        pu = ds.trip(idx, zero, v["mu_cased"], v["mu_open"], +1.0) + bw
        so = ds.trip(idx, zero, v["mu_cased"], v["mu_open"], -1.0) + bw
        ax.plot(pu / 1e3, grid, color="C3", lw=2, label="fit: pick-up")
        ax.plot(so / 1e3, grid, color="C0", lw=2, label="fit: slack-off")
        ax.plot((T_rot + bw) / 1e3, grid, color="k", lw=1.2, label="rotating (no friction)")
        for c, marker, color in (("pick_up_hookload", "^", "C3"),
                                 ("slack_off_hookload", "v", "C0"),
                                 ("rotating_hookload", "o", "k")):
            m = obs.channel == c
            if m.any():
                ax.plot(obs.value[m] / 1e3, obs.depth[m], marker, ms=3, color=color,
                        mfc="none", alpha=0.7, label=f"measured {CHANNEL_LABEL[c]}")
        ax.set_xlabel("hookload, kN")
        ax.set_title("broomstick: hookload (grey: mu = " + ", ".join(f"{m:g}" for m in fan)
                     + ")", fontsize=9)
    else:
        for mu in fan:
            ax.plot(mu * (A_c + A_o) / 1e3, grid, color="0.7", lw=0.8)
            ax.annotate(f"{mu:g}", (mu * (A_c[-1] + A_o[-1]) / 1e3, grid[-1]), fontsize=7,
                        color="0.4")
        ax.plot((v["mu_cased"] * A_c + v["mu_open"] * A_o) / 1e3, grid, color="C2", lw=2,
                label="fit")
        m = obs.channel == "off_bottom_torque"
        ax.plot(obs.value[m] / 1e3, obs.depth[m], "o", ms=3, color="C2", mfc="none",
                alpha=0.7, label="measured")
        ax.set_xlabel("off-bottom torque, kN m")
        ax.set_title("broomstick: rotating off-bottom torque", fontsize=9)
    ax.set_ylabel("bit depth, m MD")
    ax.invert_yaxis()
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")


def _drill_panel(ax, outcome: TuneOutcome, panel: str) -> None:
    obs = outcome.obs
    fit = outcome.fit
    model = outcome.model
    v = fit.values
    chan = "surface_torque" if panel == "drill_torque" else "hookload"
    scale = 1e3
    m = obs.channel == chan
    order = np.argsort(obs.depth[m])
    d = obs.depth[m][order]
    ax.plot(obs.value[m][order] / scale, d, ".", ms=3, color="0.5", label="measured")
    ax.plot(fit.prediction[m][order] / scale, d, "-", lw=1.2, color="C3", label="fitted model")
    if chan == "surface_torque":
        fr = model.friction_torque(v["mu_cased"], v["mu_open"])[m][order]
        ax.plot(fr / scale, d, "-", lw=1.0, color="C2", label="of which string friction")
    val = outcome.validation
    if val is not None and outcome.validation_model is not None:
        vo = outcome.validation_model.obs
        vm = vo.channel == chan
        vord = np.argsort(vo.depth[vm])
        vd = vo.depth[vm][vord]
        ax.plot(vo.value[vm][vord] / scale, vd, ".", ms=3, color="0.75",
                label="held-out (validation)")
        ax.plot(val["prediction"][vm][vord] / scale, vd, "-", lw=1.2, color="C1",
                label=f"predicted, RMS {val['rms_residual'].get(chan, float('nan')) / scale:.2f}")
        if vd.size:
            ax.axhspan(vd.min(), vd.max(), color="C1", alpha=0.06)
    rms = fit.stats[chan]["rms"] / scale
    unit = "kN m" if chan == "surface_torque" else "kN"
    ax.set_xlabel(f"{CHANNEL_LABEL[chan]}, {unit}")
    ax.set_title(f"drilling log: {CHANNEL_LABEL[chan]} (fit RMS {rms:.2f} {unit})", fontsize=9)
    ax.set_ylabel("bit depth, m MD")
    ax.invert_yaxis()
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")


# ------------------------------------------------------------------------ --confirm
def confirm(outcome: TuneOutcome, n_depths: int = 3, duration: float = 40.0) -> list[dict]:
    """Re-run the dynamic model at a few depths with the fitted friction and compare its
    time-averaged hookload / surface torque (last half of the run) with the static
    soft-string prediction at the same friction.

    Trips (pick-up, slack-off) run without rotation at the plan's trip speed; rotating
    off bottom at the plan's surface rpm (the median logged rpm for drilling logs, whose
    channels are confirmed off bottom: the bit-rock model is not part of the fit).
    """
    from drillsim import layout as L
    from drillsim.model import build_model
    from drillsim.simulation import make_solver
    from drillsim.torque_drag import torque_drag

    plan = outcome.plan
    traj = outcome.trajectory
    v = outcome.fit.values
    obs = outcome.obs
    chans = obs.channels()
    modes = []
    if "pick_up_hookload" in chans:
        modes.append("pick_up")
    if "slack_off_hookload" in chans:
        modes.append("slack_off")
    if set(chans) & {"rotating_hookload", "off_bottom_torque", "hookload", "surface_torque"}:
        modes.append("rotating_off_bottom")
    hd = hole_depth(plan)
    qs = np.linspace(0.2, 1.0, n_depths) if n_depths > 1 else np.array([1.0])
    depths = np.unique(np.round(np.quantile(obs.depth, qs), 1))
    rpm = plan.operation.surface_rpm
    if np.isfinite(obs.rpm).any():
        rpm = float(np.nanmedian(obs.rpm))
    if rpm <= 0:
        rpm = 60.0
    wellbore = []
    for section in plan.wellbore:
        mu_k = v["mu_cased"] if section.type == "cased" else v["mu_open"]
        s_plan, k_plan = section_friction(section)
        ratio = s_plan / k_plan if k_plan > 0 else 1.2
        wellbore.append(section.model_copy(
            update={"friction": _friction(min(ratio * mu_k, 2.0), mu_k)}))
    out = []
    for depth in depths:
        depth = float(min(depth, hd - 5.0))
        for mode in modes:
            base = string_at_depth(plan, depth)
            op = base.operation.model_copy(update={
                "mode": mode, "bit_depth": depth,
                "surface_rpm": 0.0 if mode in ("pick_up", "slack_off") else rpm})
            sim = base.simulation.model_copy(update={"duration": duration})
            td_cfg = base.top_drive.model_copy(update={"model": "prescribed"})
            rig = base.rig.model_copy(update={"block_weight": max(v["block_weight"], 0.0)})
            p2 = base.model_copy(update={"operation": op, "simulation": sim, "wellbore": wellbore,
                                         "top_drive": td_cfg, "rig": rig})
            t0 = time.perf_counter()
            bundle = build_bundle(p2, traj, depth=depth)
            model = build_model(p2, traj, bundle)
            solver = make_solver(model)[0]
            solver.initial_sample()
            chunk = solver.run_chunk(int(round(duration / solver.sample_interval)))
            t = chunk.time
            w = t > 0.5 * duration
            hl = float(chunk.out[L.O_HOOKLOAD, w].mean())
            tq = float(chunk.out[L.O_SURF_TORQUE, w].mean())
            # static at the window's mean bit depth (the bit moves while tripping)
            t_mid = float(t[w].mean())
            speed = p2.operation.trip_speed
            shift = -speed * t_mid if mode == "pick_up" else (speed * t_mid if mode == "slack_off"
                                                              else 0.0)
            d_mid = min(depth + shift, hd)
            b_mid = bundle_at_depth(p2, traj, d_mid)
            st = torque_drag(b_mid, block_weight=rig.block_weight)
            static_hl = {"pick_up": st.pick_up_hookload, "slack_off": st.slack_off_hookload,
                         "rotating_off_bottom": st.rotating_hookload}[mode]
            row = {"depth": depth, "mode": mode, "dynamic_hookload": hl,
                   "static_hookload": float(static_hl),
                   "hookload_difference": hl - float(static_hl),
                   "hookload_relative_difference": (hl - float(static_hl)) / float(static_hl),
                   "wall_time_s": time.perf_counter() - t0}
            if mode == "rotating_off_bottom":
                omega = rpm * 2 * math.pi / 60
                viscous = p2.simulation.torsional_damping_per_length * float(
                    b_mid.md_bottom[-1] - b_mid.md_top[0]) * omega
                row.update({"dynamic_torque": tq, "static_torque": float(st.off_bottom_torque),
                            "viscous_torque": viscous,
                            "torque_difference": tq - float(st.off_bottom_torque),
                            "torque_difference_less_viscous":
                                tq - float(st.off_bottom_torque) - viscous,
                            "rpm": rpm})
            out.append(row)
    return out


def _friction(static, kinetic):
    from drillsim.config.schema import Friction

    return Friction(static=static, kinetic=kinetic)
