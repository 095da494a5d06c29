"""Well trajectory: survey stations and the minimum-curvature method.

A trajectory is a list of survey stations (measured depth MD, inclination I, azimuth A).
Between two stations the minimum-curvature method assumes the well follows the
circular arc tangent to both station directions (Taylor & Mason 1972; Zaremba 1973).
All interval formulas here follow Sawaryn, S.J. & Thorogood, J.L. (2005), "A compendium
of directional calculations based on the minimum curvature method", SPE Drilling &
Completion 20(1), 24-36 (SPE-84246-PA), cited below as [ST05].

Conventions
-----------
* Units: SI inside (m, rad). The public API takes and returns survey angles in degrees
  (inclination from vertical-down, azimuth clockwise from north) and dogleg severity in
  deg/30 m (the vendor convention); `curvature` returns rad/m.
* Frame: north, east, down (TVD positive down). The unit tangent of a station is
  t = (sin I cos A, sin I sin A, cos I).
* Origin: the wellhead (MD 0) is the origin. The hole above the first station is taken as
  a straight line along the first station's tangent, so the first station sits at
  md[0] * t0: TVD = md[0], north = east = 0 when I0 = 0 (and everything 0 when md[0] = 0).
* Azimuth at a vertical station (I = 0) is undefined and has no effect on the geometry.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from drillsim.fieldfile import SURVEY_COLUMNS  # noqa: F401 (re-exported)
from drillsim.fieldfile import read_survey as read_survey_csv
from drillsim.paths import resolve_relative

MD_TOLERANCE = 1e-9  # m, how far outside [md[0], md[-1]] an MD may be and still be clamped
_VERTICAL_TOL_DEG = 1e-9  # deg, an inclination below this counts as vertical
_SMALL_DOGLEG = 1e-3  # rad, below this the ratio factor uses its Taylor series
_LINEAR_DOGLEG = 1e-7  # rad, below this the arc interpolation is linear
_MAX_DOGLEG = math.pi - 1e-6  # rad, an interval closer than this to a U-turn is refused
_DLS_LENGTH = 30.0  # m, the course length of the dogleg-severity and build-rate unit


# --------------------------------------------------------------------------- pure geometry
def unit_tangent_vector(inc_rad: np.ndarray, azi_rad: np.ndarray) -> np.ndarray:
    """Unit tangent of the well path in north/east/down components [ST05, eq. 1].

    t = (sin I cos A, sin I sin A, cos I)

    inc_rad: inclination I (rad), any shape; azi_rad: azimuth A (rad), same shape.
    Returns an array of shape inc_rad.shape + (3,).
    """
    inc = np.asarray(inc_rad, dtype=np.float64)
    azi = np.asarray(azi_rad, dtype=np.float64)
    sin_inc = np.sin(inc)
    # t = (sin I cos A, sin I sin A, cos I)
    return np.stack([sin_inc * np.cos(azi), sin_inc * np.sin(azi), np.cos(inc)], axis=-1)


def dogleg_between(t1: np.ndarray, t2: np.ndarray) -> np.ndarray:
    """Dogleg angle beta (rad) between unit tangents t1 and t2 [ST05, eq. 4].

    The textbook form is
        cos beta = cos(I2 - I1) - sin I1 sin I2 (1 - cos(A2 - A1)),
    which loses all precision for small beta (cos is flat at 0). The equivalent, robust form
    used here is the angle between the two tangents:
        beta = atan2(|t1 x t2|, t1 . t2)
    accurate to rounding for any beta in [0, pi], and independent of the azimuth of a
    vertical station and of the 0/360 deg wrap.

    t1, t2: unit tangents (-, north/east/down), shape (..., 3). Returns beta (rad), shape (...).
    """
    # beta = atan2(|t1 x t2|, t1 . t2)
    return np.arctan2(
        np.linalg.norm(np.cross(t1, t2), axis=-1), np.einsum("...k,...k->...", t1, t2)
    )


def ratio_factor(beta: np.ndarray | float) -> np.ndarray:
    """Minimum-curvature ratio factor RF(beta) [ST05, eq. 5].

    RF = (2 / beta) tan(beta / 2),  RF -> 1 as beta -> 0.
    For beta < 1e-3 rad the Taylor series
        RF = 1 + beta^2/12 + beta^4/120 + 17 beta^6/20160
    is used (truncation error below 1e-25), so a straight interval gets RF = 1 exactly.

    beta: dogleg angle (rad), scalar or array, 0 <= beta < pi. Returns RF (-), same shape.
    """
    b = np.asarray(beta, dtype=np.float64)
    small = b < _SMALL_DOGLEG
    b_safe = np.where(small, 1.0, b)
    b2 = b * b
    # RF = 1 + beta^2/12 + beta^4/120 + 17 beta^6/20160   (beta small)
    series = 1.0 + b2 * (1.0 / 12.0 + b2 * (1.0 / 120.0 + b2 * (17.0 / 20160.0)))
    # RF = (2 / beta) tan(beta / 2)
    exact = 2.0 / b_safe * np.tan(0.5 * b_safe)
    return np.where(small, series, exact)


def min_curvature_step(
    delta_md: np.ndarray, t1: np.ndarray, t2: np.ndarray, beta: np.ndarray
) -> np.ndarray:
    """Displacement along a minimum-curvature arc [ST05, eq. 6].

    dr = (dMD / 2) RF(beta) (t1 + t2)

    delta_md: course length dMD (m), shape (...); t1, t2: unit tangents at both ends (-),
    shape (..., 3); beta: dogleg between them (rad), shape (...).
    Returns the north/east/down displacement (m), shape (..., 3).
    """
    scale = 0.5 * np.asarray(delta_md, dtype=np.float64) * ratio_factor(beta)
    # dr = (dMD / 2) RF(beta) (t1 + t2)
    return scale[..., None] * (t1 + t2)


def arc_tangent(t1: np.ndarray, t2: np.ndarray, beta: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Unit tangent at fraction f of a circular arc from t1 to t2 [ST05, eq. 11].

    t(f) = [sin((1 - f) beta) t1 + sin(f beta) t2] / sin beta,  f = (s - s1)/(s2 - s1)
    and, when beta ~ 0 (below 1e-7 rad), the linear limit t(f) = (1 - f) t1 + f t2,
    renormalised.

    t1, t2: unit tangents (-), shape (..., 3); beta: dogleg of the arc (rad), shape (...);
    f: fraction of the arc length (-), shape (...), 0 <= f <= 1.
    Returns unit tangents (-), shape (..., 3).
    """
    beta = np.asarray(beta, dtype=np.float64)
    f = np.asarray(f, dtype=np.float64)
    linear = beta < _LINEAR_DOGLEG
    sin_beta = np.where(linear, 1.0, np.sin(beta))
    # t(f) = [sin((1 - f) beta) t1 + sin(f beta) t2] / sin beta
    w1 = np.where(linear, 1.0 - f, np.sin((1.0 - f) * beta) / sin_beta)
    w2 = np.where(linear, f, np.sin(f * beta) / sin_beta)
    t = w1[..., None] * t1 + w2[..., None] * t2
    return t / np.linalg.norm(t, axis=-1, keepdims=True)


def wrap_azimuth_deg(azi_deg: np.ndarray | float) -> np.ndarray:
    """Azimuth (deg) wrapped to [0, 360): A mod 360, with a rounded 360 mapped to 0."""
    a = np.mod(np.asarray(azi_deg, dtype=np.float64), 360.0)
    return np.where(a >= 360.0, 0.0, a)


def _signed_azimuth_change_deg(azi1_deg: np.ndarray, azi2_deg: np.ndarray) -> np.ndarray:
    """Shortest signed change from azi1 to azi2 (deg), in [-180, 180).

    dA = ((A2 - A1 + 180) mod 360) - 180
    """
    # dA = ((A2 - A1 + 180) mod 360) - 180
    return np.mod(np.asarray(azi2_deg) - np.asarray(azi1_deg) + 180.0, 360.0) - 180.0


def angles_from_tangent_deg(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inclination and azimuth (deg) of unit tangents t (north/east/down), shape (..., 3).

    I = atan2(sqrt(tN^2 + tE^2), tD),  A = atan2(tE, tN) mod 360

    Returns (inc_deg, azi_deg, horizontal) where horizontal = sqrt(tN^2 + tE^2) (-) tells
    where the azimuth is undefined (a vertical tangent).
    """
    horizontal = np.hypot(t[..., 0], t[..., 1])
    # I = atan2(sqrt(tN^2 + tE^2), tD)
    inc = np.degrees(np.arctan2(horizontal, t[..., 2]))
    # A = atan2(tE, tN) mod 360
    azi = wrap_azimuth_deg(np.degrees(np.arctan2(t[..., 1], t[..., 0])))
    return inc, azi, horizontal


# --------------------------------------------------------------------------- the trajectory
@dataclass(frozen=True)
class TrajectoryPoint:
    """The well path at one or more MDs (scalars for a scalar MD, else arrays).

    md (m), inc_deg (deg), azi_deg (deg, in [0, 360)), tvd (m, down), north (m), east (m),
    dls_deg_per_30m (deg/30 m, of the survey interval containing the point).
    """

    md: np.ndarray | float
    inc_deg: np.ndarray | float
    azi_deg: np.ndarray | float
    tvd: np.ndarray | float
    north: np.ndarray | float
    east: np.ndarray | float
    dls_deg_per_30m: np.ndarray | float


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.flags.writeable = False
    return a


def _as_station_array(values, name: str) -> np.ndarray:
    try:
        a = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"survey {name}: not a list of numbers ({exc})") from None
    if a.ndim != 1:
        raise ValueError(f"survey {name}: expected a 1-D list of stations, got shape {a.shape}")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise ValueError(f"survey {name}: non-finite value at station {int(bad[0])}")
    return a


class Trajectory:
    """A surveyed well path, interpolated by the minimum-curvature method [ST05].

    md: measured depths (m), strictly increasing, at least 2 stations;
    inc_deg: inclinations (deg), 0 <= I <= 180; azi_deg: azimuths (deg), any finite value
    (the 0/360 wrap is handled; the azimuth of a vertical station is ignored).
    Raises ValueError for invalid stations, or for an interval whose dogleg is (nearly)
    180 deg, where the minimum-curvature arc is undefined.

    Station positions (tvd, north, east in m) are measured from the wellhead; see the
    module docstring for the straight hole assumed above the first station.
    """

    def __init__(self, md, inc_deg, azi_deg):
        md_a = _as_station_array(md, "md")
        inc_a = _as_station_array(inc_deg, "inclination")
        azi_a = _as_station_array(azi_deg, "azimuth")
        if not (md_a.size == inc_a.size == azi_a.size):
            raise ValueError(
                f"survey: md, inclination and azimuth must have equal lengths, got "
                f"{md_a.size}, {inc_a.size} and {azi_a.size}"
            )
        if md_a.size < 2:
            raise ValueError(f"survey: at least 2 stations are needed, got {md_a.size}")
        step = np.diff(md_a)
        bad = np.flatnonzero(step <= 0.0)
        if bad.size:
            i = int(bad[0])
            raise ValueError(
                f"survey md must be strictly increasing: station {i + 1} "
                f"(md {md_a[i + 1]} m) does not follow station {i} (md {md_a[i]} m)"
            )
        bad = np.flatnonzero((inc_a < 0.0) | (inc_a > 180.0))
        if bad.size:
            i = int(bad[0])
            raise ValueError(
                f"survey inclination must be within [0, 180] deg: station {i} has {inc_a[i]}"
            )

        tangent = unit_tangent_vector(np.radians(inc_a), np.radians(azi_a))
        beta = dogleg_between(tangent[:-1], tangent[1:])
        bad = np.flatnonzero(beta > _MAX_DOGLEG)
        if bad.size:
            i = int(bad[0])
            raise ValueError(
                f"survey stations {i} and {i + 1} point in opposite directions (dogleg "
                f"{math.degrees(beta[i]):.6f} deg): minimum curvature is undefined"
            )
        # r0 = md0 t0   (straight hole from the wellhead to the first station)
        origin = md_a[0] * tangent[0]
        steps = min_curvature_step(step, tangent[:-1], tangent[1:], beta)
        position = origin + np.concatenate([np.zeros((1, 3)), np.cumsum(steps, axis=0)])
        # DLS = beta / dMD * 30 m   (deg/30 m, of the interval ending at the station)
        dls = np.concatenate([[0.0], np.degrees(beta / step) * _DLS_LENGTH])

        self._md = _readonly(md_a)
        self._inc = _readonly(inc_a)
        self._azi = _readonly(azi_a)
        self._tangent = tangent
        self._beta = _readonly(beta)
        self._position = position
        self._tvd = _readonly(position[:, 2])
        self._north = _readonly(position[:, 0])
        self._east = _readonly(position[:, 1])
        self._dls = _readonly(dls)

    # ---------------------------------------------------------------- station properties
    @property
    def md(self) -> np.ndarray:
        """Station measured depths (m)."""
        return self._md

    @property
    def inc_deg(self) -> np.ndarray:
        """Station inclinations (deg), as given."""
        return self._inc

    @property
    def azi_deg(self) -> np.ndarray:
        """Station azimuths (deg), as given (not wrapped)."""
        return self._azi

    @property
    def tvd(self) -> np.ndarray:
        """Station true vertical depths (m, positive down from the wellhead)."""
        return self._tvd

    @property
    def north(self) -> np.ndarray:
        """Station north displacements (m)."""
        return self._north

    @property
    def east(self) -> np.ndarray:
        """Station east displacements (m)."""
        return self._east

    @property
    def dls_deg_per_30m(self) -> np.ndarray:
        """Dogleg severity of the interval ending at each station (deg/30 m); 0 at the first.

        DLS_k = beta_k / (MD_k - MD_{k-1}) * 30 m
        """
        return self._dls

    @property
    def dogleg_rad(self) -> np.ndarray:
        """Dogleg angle beta of each of the n - 1 intervals (rad)."""
        return self._beta

    @property
    def hole_end_md(self) -> float:
        """MD of the last station (m)."""
        return float(self._md[-1])

    @property
    def n_stations(self) -> int:
        return int(self._md.size)

    def __repr__(self) -> str:
        return (
            f"Trajectory({self.n_stations} stations, md {self._md[0]:g}-{self._md[-1]:g} m, "
            f"max inclination {self._inc.max():g} deg)"
        )

    # ---------------------------------------------------------------- interpolation
    def _locate(self, md) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        """Interval index i, fraction f along it and the clamped MD for each queried MD.

        A point exactly at station k > 0 belongs to the interval ending there (k - 1),
        the same convention as `dls_deg_per_30m`; MD = md[0] belongs to interval 0.
        """
        x = np.asarray(md, dtype=np.float64)
        scalar = x.ndim == 0
        x = np.atleast_1d(x).ravel()
        if not np.all(np.isfinite(x)):
            raise ValueError("trajectory MD query contains a non-finite value")
        lo, hi = self._md[0], self._md[-1]
        outside = (x < lo - MD_TOLERANCE) | (x > hi + MD_TOLERANCE)
        if np.any(outside):
            bad = float(x[np.flatnonzero(outside)[0]])
            raise ValueError(
                f"MD {bad} m is outside the surveyed trajectory [{lo}, {hi}] m"
            )
        x = np.clip(x, lo, hi)
        i = np.clip(np.searchsorted(self._md, x, side="left") - 1, 0, self._md.size - 2)
        s1 = self._md[i]
        # f = (s - s1) / (s2 - s1)
        f = np.clip((x - s1) / (self._md[i + 1] - s1), 0.0, 1.0)
        return i, f, x, scalar

    def _tangent_at(self, i: np.ndarray, f: np.ndarray) -> np.ndarray:
        return arc_tangent(self._tangent[i], self._tangent[i + 1], self._beta[i], f)

    def at(self, md) -> TrajectoryPoint:
        """The well path at measured depth(s) md (m), scalar or array-like, by the partial arc.

        Along interval i (stations s1, s2, dogleg beta) at f = (s - s1)/(s2 - s1):
            t(f) = [sin((1 - f) beta) t1 + sin(f beta) t2] / sin beta          [ST05, eq. 11]
            r(s) = r1 + ((s - s1)/2) RF(f beta) (t1 + t(f))                    [ST05, eq. 6]
        exact on the minimum-curvature arc. Inclination and azimuth come from t(f); where t
        is vertical (azimuth undefined) the azimuth is the wrap-aware linear interpolation
        of the two station azimuths. MD must lie in [md[0], md[-1]] (within 1e-9 m), else
        ValueError.
        """
        i, f, x, scalar = self._locate(md)
        t1 = self._tangent[i]
        t = self._tangent_at(i, f)
        partial = f * self._beta[i]
        position = self._position[i] + min_curvature_step(x - self._md[i], t1, t, partial)
        inc, azi, horizontal = angles_from_tangent_deg(t)
        a1 = self._azi[i]
        # A = A1 + f wrap(A2 - A1)   (vertical tangent: azimuth undefined)
        azi_linear = wrap_azimuth_deg(a1 + f * _signed_azimuth_change_deg(a1, self._azi[i + 1]))
        azi = np.where(horizontal < 1e-12, azi_linear, azi)
        dls = self._dls[i + 1]
        fields = (x, inc, azi, position[:, 2], position[:, 0], position[:, 1], dls)
        if scalar:
            return TrajectoryPoint(*(float(v[0]) for v in fields))
        return TrajectoryPoint(*fields)

    def unit_tangent(self, md) -> np.ndarray:
        """Unit tangent (north, east, down) at md (m): shape (n, 3) for n MDs, (3,) for a scalar.

        t(f) = [sin((1 - f) beta) t1 + sin(f beta) t2] / sin beta   [ST05, eq. 11]
        """
        i, f, _, scalar = self._locate(md)
        t = self._tangent_at(i, f)
        return t[0] if scalar else t

    def curvature(self, md) -> np.ndarray | float:
        """Curvature of the interval containing md: kappa = beta / (s2 - s1) (rad/m).

        md: MD (m), scalar or array-like; same interval convention as `at`.
        """
        i, _, _, scalar = self._locate(md)
        # kappa = beta / (s2 - s1)
        kappa = self._beta[i] / (self._md[i + 1] - self._md[i])
        return float(kappa[0]) if scalar else kappa


# --------------------------------------------------------------------------- survey file
# read_survey_csv(path) -> (md m, inc deg, azi deg): the survey CSV (md_m, inc_deg, azi_deg
# columns), read by drillsim.fieldfile, the reader of every table drillsim is given.


# --------------------------------------------------------------------------- sections
_SECTION_KINDS = ("vertical", "hold", "build", "turn")
_BUILD_KEYS = ("rate", "to_inclination", "length", "azimuth")
_TURN_KEYS = ("rate", "to_azimuth", "length")


def _get(obj, name: str):
    """Attribute or mapping item `name` of obj, None when absent."""
    if isinstance(obj, Mapping):
        return obj.get(name)
    return getattr(obj, name, None)


def _number(value, where: str, name: str) -> float | None:
    if value is None:
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: {name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{where}: {name} must be finite, got {value!r}")
    return x


def _check_keys(obj, allowed: Sequence[str], where: str) -> None:
    if isinstance(obj, Mapping):
        unknown = sorted(set(obj) - set(allowed))
        if unknown:
            raise ValueError(f"{where}: unknown key(s) {unknown}; allowed {list(allowed)}")


MAX_ARC_STATIONS = 100_000  # 3000 km of build or turn at 30 m: beyond any well


def _arc_fractions(length: float, max_spacing: float, where: str = "section") -> np.ndarray:
    """Fractions (0, 1] of a section of `length` (m) at stations no more than max_spacing apart.

    n = ceil(L / max_spacing), f_k = k / n, k = 1..n
    """
    ratio = length / max_spacing
    if not ratio <= MAX_ARC_STATIONS:  # also when not finite
        raise ValueError(
            f"{where}: the section is {length:.6g} m long, more than any well "
            f"({MAX_ARC_STATIONS * max_spacing:.6g} m); check its rate and target or length")
    # n = ceil(L / max_spacing)
    n = max(1, math.ceil(ratio - 1e-9))
    return np.arange(1, n + 1, dtype=np.float64) / n


def _section_length(change: float, rate: float, where: str, what: str) -> float:
    """Course length to change an angle by `change` (deg) at `rate` (deg/30 m).

    L = change / rate * 30 m
    """
    if change == 0.0:
        raise ValueError(f"{where}: already at the target {what}; the section has no length")
    if change * rate < 0.0:
        raise ValueError(
            f"{where}: rate {rate} deg/30 m has the wrong sign to reach the target {what} "
            f"(a change of {change:+g} deg)"
        )
    # L = change / rate * 30 m
    return change / rate * _DLS_LENGTH


def _build_stations(spec, md, inc, azi, where, max_spacing):
    """Stations of a constant-rate build/drop in a vertical plane (circular arc).

    I(s) = I0 + rate (s - s0) / 30 m, A constant.
    """
    _check_keys(spec, _BUILD_KEYS, where)
    rate = _number(_get(spec, "rate"), where, "rate")
    target = _number(_get(spec, "to_inclination"), where, "to_inclination")
    length = _number(_get(spec, "length"), where, "length")
    plane = _number(_get(spec, "azimuth"), where, "azimuth")
    if rate is None or rate == 0.0:
        raise ValueError(f"{where}: build rate must be non-zero (deg/30 m), got {rate}")
    if (target is None) == (length is None):
        raise ValueError(f"{where}: give exactly one of to_inclination or length")
    if length is not None:
        if length <= 0.0:
            raise ValueError(f"{where}: length must be positive, got {length} m")
        # I_end = I0 + rate L / 30 m
        target = inc + rate * length / _DLS_LENGTH
    elif not 0.0 <= target <= 180.0:
        raise ValueError(f"{where}: to_inclination must be within [0, 180] deg, got {target}")
    else:
        length = _section_length(target - inc, rate, where, "inclination")
    if not -_VERTICAL_TOL_DEG <= target <= 180.0 + _VERTICAL_TOL_DEG:
        raise ValueError(
            f"{where}: the build ends at inclination {target:g} deg, outside [0, 180]"
        )
    if plane is not None:
        if inc > _VERTICAL_TOL_DEG and abs(_signed_azimuth_change_deg(azi, plane)) > 1e-9:
            raise ValueError(
                f"{where}: build azimuth {plane:g} deg differs from the current azimuth "
                f"{azi:g} deg at inclination {inc:g} deg; add a turn section first"
            )
        azi = plane
    f = _arc_fractions(length, max_spacing, where)
    # I(s) = I0 + rate (s - s0) / 30 m
    inc_k = inc + (target - inc) * f
    inc_k[-1] = target
    return md + length * f, np.clip(inc_k, 0.0, 180.0), np.full(f.size, azi)


def _turn_stations(spec, md, inc, azi, where, max_spacing):
    """Stations of a constant azimuth rate at constant inclination.

    A(s) = A0 + rate (s - s0) / 30 m, I constant.
    """
    _check_keys(spec, _TURN_KEYS, where)
    rate = _number(_get(spec, "rate"), where, "rate")
    target = _number(_get(spec, "to_azimuth"), where, "to_azimuth")
    length = _number(_get(spec, "length"), where, "length")
    if rate is None or rate == 0.0:
        raise ValueError(f"{where}: turn rate must be non-zero (deg/30 m), got {rate}")
    if (target is None) == (length is None):
        raise ValueError(f"{where}: give exactly one of to_azimuth or length")
    if inc <= _VERTICAL_TOL_DEG or inc >= 180.0 - _VERTICAL_TOL_DEG:
        raise ValueError(
            f"{where}: a turn needs a non-vertical hole, but the inclination is {inc:g} deg"
        )
    if length is not None:
        if length <= 0.0:
            raise ValueError(f"{where}: length must be positive, got {length} m")
        # dA = rate L / 30 m
        change = rate * length / _DLS_LENGTH
    else:
        # dA = (A_target - A0) mod 360, taken in the direction of the rate's sign
        ahead = float(wrap_azimuth_deg(target - azi))
        change = ahead if rate > 0.0 else (ahead - 360.0 if ahead > 0.0 else 0.0)
        length = _section_length(change, rate, where, "azimuth")
    f = _arc_fractions(length, max_spacing, where)
    # A(s) = A0 + rate (s - s0) / 30 m
    azi_k = wrap_azimuth_deg(azi + change * f)
    return md + length * f, np.full(f.size, inc), azi_k


def stations_from_sections(
    sections,
    start_md: float = 0.0,
    start_inc: float = 0.0,
    start_azi: float = 0.0,
    *,
    max_spacing: float = 30.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Survey stations (md in m, inc and azi in deg) of a well plan given as sections.

    sections: sequence of objects or dicts with exactly one of
      vertical: L (m) - straight down; the hole must be vertical there;
      hold: L (m) - straight at the current inclination and azimuth;
      build: {rate (deg/30 m, < 0 to drop), to_inclination (deg) | length (m),
              azimuth (deg, optional: the build plane; must match the current azimuth
              unless the hole is vertical)} - I(s) = I0 + rate (s - s0)/30 m;
      turn: {rate (deg/30 m, < 0 to turn left), to_azimuth (deg) | length (m)} -
              A(s) = A0 + rate (s - s0)/30 m at constant inclination, to the target
              azimuth in the direction of the rate's sign.
    A section to a target has length L = (target - start) / rate * 30 m. Builds and turns
    get a station at least every max_spacing (m, default 30); straight sections only their
    end station. start_md (m), start_inc (deg), start_azi (deg): the first station.
    Raises ValueError naming the section index for impossible input.
    """
    if max_spacing <= 0.0:
        raise ValueError(f"max_spacing must be positive, got {max_spacing}")
    md = _number(start_md, "start", "start_md")
    inc = _number(start_inc, "start", "start_inc")
    azi = _number(start_azi, "start", "start_azi")
    if not 0.0 <= inc <= 180.0:
        raise ValueError(f"start_inc must be within [0, 180] deg, got {inc}")
    mds, incs, azis = [np.array([md])], [np.array([inc])], [np.array([azi])]
    if sections is None or len(sections) == 0:
        raise ValueError("trajectory sections: at least one section is needed")
    for k, section in enumerate(sections):
        where = f"trajectory section {k}"
        _check_keys(section, _SECTION_KINDS, where)
        given = [name for name in _SECTION_KINDS if _get(section, name) is not None]
        if len(given) != 1:
            raise ValueError(
                f"{where}: give exactly one of {list(_SECTION_KINDS)}, got {given or 'none'}"
            )
        kind = given[0]
        spec = _get(section, kind)
        if kind in ("vertical", "hold"):
            length = _number(spec, where, kind)
            if length <= 0.0:
                raise ValueError(f"{where}: {kind} length must be positive, got {length} m")
            if kind == "vertical" and inc > _VERTICAL_TOL_DEG:
                raise ValueError(
                    f"{where}: a vertical section needs inclination 0, but it is {inc:g} deg "
                    f"here; use hold or a drop (build with a negative rate)"
                )
            new = (np.array([md + length]), np.array([0.0 if kind == "vertical" else inc]),
                   np.array([azi]))
        elif kind == "build":
            new = _build_stations(spec, md, inc, azi, where, max_spacing)
        else:
            new = _turn_stations(spec, md, inc, azi, where, max_spacing)
        mds.append(new[0])
        incs.append(new[1])
        azis.append(new[2])
        md, inc, azi = float(new[0][-1]), float(new[1][-1]), float(new[2][-1])
    return np.concatenate(mds), np.concatenate(incs), np.concatenate(azis)


# --------------------------------------------------------------------------- from the plan
def trajectory_from_config(trajectory_cfg, base_dir) -> Trajectory:
    """Build the Trajectory of a plan's `trajectory` block (drillsim.config.schema.Trajectory).

    Exactly one of: survey (lists md in m, inclination and azimuth in deg); survey_file
    (CSV path for `read_survey_csv`, a relative path resolved against base_dir); sections
    (see `stations_from_sections`). Plain dicts with the same keys are accepted.
    Raises ValueError otherwise.
    """
    survey = _get(trajectory_cfg, "survey")
    survey_file = _get(trajectory_cfg, "survey_file")
    sections = _get(trajectory_cfg, "sections")
    given = [n for n, v in (("survey", survey), ("survey_file", survey_file),
                            ("sections", sections)) if v is not None]
    if len(given) != 1:
        raise ValueError(
            f"trajectory: give exactly one of survey, survey_file or sections, got "
            f"{given or 'none'}"
        )
    if survey is not None:
        return Trajectory(_get(survey, "md"), _get(survey, "inclination"),
                          _get(survey, "azimuth"))
    if survey_file is not None:
        return Trajectory(*read_survey_csv(resolve_relative(survey_file, base_dir)))
    return Trajectory(*stations_from_sections(sections))
