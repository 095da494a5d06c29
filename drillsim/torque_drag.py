"""Static soft-string torque and drag (MODEL.md 2.1).

The string is a cable lying on the low or high side of the hole: no bending stiffness,
continuous wall contact (Johancsik, Friesen & Dawson 1984, "Torque and drag in
directional wells - prediction and measurement", JPT, SPE-11380-PA; Sheppard, Wick &
Burgess 1987, "Designing well paths to reduce drag and torque", SPE Drilling Eng.). Per segment of buoyed weight W, mean inclination
ᾱ, inclination change Δα = α_lower − α_upper and azimuth change Δφ, with the
effective axial force T (tension positive):

    N  = sqrt( (T Δφ sin ᾱ)² + (T Δα − W sin ᾱ)² )              (2.1)
    ΔT = W cos ᾱ ± μ N        (going up; + pick-up, − slack-off, 0 rotating)
    ΔM = μ N r_c              (rotating)                          (2.2)

In a build (Δα > 0) under tension the curvature term T Δα and the weight term W sin ᾱ
subtract; under compression or in a drop they add (MODEL.md 2.1, sign convention).

Each segment is integrated exactly for its frozen geometry (exponential branches in 2-D,
RK4 in 3-D, a closed-form normal-force integral when rotating); the scheme and its
accuracy are described with the kernels, drillsim/kernels/torque_drag.py.

The numba kernels live in drillsim/kernels/torque_drag.py (in the kernels' source-hashed
cache); the functions here convert the bundle into flat float64 arrays and wrap the
results. `normal_force_scalar` and `_segment_step` are re-exported for the tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drillsim.buckling import (
    BUCKLING_MODELS,
    BucklingLimits,
    buckled_code,
    buckled_intervals,
    buckling_limits,
)
from drillsim.kernels.buckling import buckled_slack_off_profile
from drillsim.kernels.torque_drag import normal_force_scalar, torque_drag_profiles
from drillsim.kernels.torque_drag import segment_step as _segment_step  # noqa: F401 (tests)
from drillsim.segments import SegmentBundle

__all__ = [
    "BucklingProfile",
    "TorqueDragResult",
    "buckling_json",
    "buckling_for_operation",
    "lockup_wob",
    "friction_free_tension",
    "normal_force_scalar",
    "segment_normal_force",
    "torque_drag",
]


# ---------------------------------------------------------------------------------------
# normal force (MODEL.md 2.1, equation 2.1)
# ---------------------------------------------------------------------------------------


def segment_normal_force(T, W, inc_mean, dinc, dazi):
    """Soft-string wall contact force of a segment, N (vectorised; arrays broadcast).

    N = sqrt( (T Δφ sin ᾱ)² + (T Δα − W sin ᾱ)² )            (MODEL.md 2.1, eq. 2.1)

    Args:
        T: effective axial force at the segment, N, tension positive.
        W: buoyed weight of the segment, N (w_b ΔL).
        inc_mean: mean inclination ᾱ, rad.
        dinc: inclination change Δα = α_lower − α_upper, rad (positive in a build).
        dazi: azimuth change Δφ = φ_lower − φ_upper, rad.

    Returns:
        N ≥ 0, N (total over the segment, not per metre).

    Under tension in a build (T Δα > 0) the curvature pulls the pipe to the high side and
    the weight to the low side, so the two terms subtract.
    Reference: Johancsik et al. (1984) SPE-11380-PA; Sheppard et al. (1987).
    """
    T = np.asarray(T, dtype=float)
    sin_a = np.sin(inc_mean)
    # N = sqrt((T Δφ sin ᾱ)² + (T Δα − W sin ᾱ)²)
    return np.hypot(T * dazi * sin_a, T * dinc - W * sin_a)


# ---------------------------------------------------------------------------------------
# public API
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TorqueDragResult:
    """Static soft-string torque and drag along the string, SI.

    Point arrays have n+1 entries at `md` = [md_top[0], md_bottom[0], …, md_bottom[n−1]]:
    the surface (top of the string), then each node (bottom of each segment; the last
    is the bit). Segment arrays have n entries, index 0 at the top.
    """

    pick_up_hookload: float  # N, axial force at the top, pulling out, + block weight
    slack_off_hookload: float  # N, axial force at the top, running in, + block weight
    rotating_hookload: float  # N, axial force at the top, rotating only, + block weight
    off_bottom_torque: float  # N m, surface torque rotating = TOB + friction torque
    md: np.ndarray  # m, (n+1,)
    axial_force_pick_up: np.ndarray  # N, (n+1,), tension positive
    axial_force_slack_off: np.ndarray  # N, (n+1,)
    axial_force_rotating: np.ndarray  # N, (n+1,)
    torque_rotating: np.ndarray  # N m, (n+1,)
    normal_force_pick_up: np.ndarray  # N, (n,), wall contact force of each segment
    normal_force_slack_off: np.ndarray  # N, (n,)
    normal_force_rotating: np.ndarray  # N, (n,)
    # the slack-off (sliding on bottom with the WOB) against the critical loads
    buckling: "BucklingProfile | None" = None


@dataclass(frozen=True)
class BucklingProfile:
    """The slack-off case against the buckling limits (drillsim.buckling), SI.

    `axial_force` is the slack-off profile at `md` (surface and nodes, compression
    negative), with Mitchell's helical contact force in it when `model` is
    helical_contact; the intervals are [md_top, md_bottom] pairs where it reaches the
    sinusoidal / helical critical load; `code` 0/1/2 per segment from its mean force."""

    model: str
    md: np.ndarray  # m, (n+1,)
    axial_force: np.ndarray  # N, (n+1,)
    limits: BucklingLimits
    sinusoidal_intervals: list
    helical_intervals: list
    code: np.ndarray  # (n,) int8


def _per_segment(value, default: np.ndarray, name: str) -> np.ndarray:
    """A (n,) float64 friction array from an override (scalar or (n,)) or the default."""
    if value is None:
        return np.ascontiguousarray(default, dtype=np.float64)
    arr = np.asarray(value, dtype=np.float64)
    n = default.shape[0]
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0.0):
        raise ValueError(f"{name} must be finite and >= 0, got min {arr.min()!r}")
    return np.ascontiguousarray(arr)


def _point_md(bundle: SegmentBundle) -> np.ndarray:
    """MD of the surface point and of every node, m, (n+1,)."""
    return np.concatenate(([float(bundle.md_top[0])], np.asarray(bundle.md_bottom, float)))


def friction_free_tension(bundle: SegmentBundle, wob: float = 0.0) -> np.ndarray:
    """Effective axial force with μ = 0 at the surface and every node, N, (n+1,).

    T_top,i = T_bottom,i + W_i cos ᾱ_i,  T_bit = −WOB           (MODEL.md 2.1 with μ = 0)

    This is the static equilibrium of the dynamic model (MODEL.md 3.2: node gravity
    load W_i cos ᾱ_i, WOB on the last node), the reference of the V10 check.

    Args:
        bundle: the segment bundle (weight_buoyed in N, inc_mean in rad).
        wob: weight on bit, N (compression at the bit; 0 off bottom).

    Returns:
        T at [surface, node 0, …, node n−1] (tension positive), N.
    Reference: Johancsik et al. (1984) SPE-11380-PA.
    """
    # ΔT_i = W_i cos ᾱ_i
    dT = np.asarray(bundle.weight_buoyed, float) * np.cos(np.asarray(bundle.inc_mean, float))
    # T_j = −WOB + Σ_{i ≥ j} W_i cos ᾱ_i  (summed bottom-up in the kernel's order, so the
    # rotating profile of `torque_drag` is reproduced bit for bit)
    return np.cumsum(np.concatenate(([-float(wob)], dT[::-1])))[::-1].copy()


def torque_drag(
    bundle: SegmentBundle,
    wob: float = 0.0,
    tob: float = 0.0,
    block_weight: float = 0.0,
    *,
    mu=None,
    mu_pick_up=None,
    mu_slack_off=None,
    mu_rotating=None,
    buckling: str = "none",
) -> TorqueDragResult:
    """Static soft-string hookloads and torque: pick-up, slack-off and rotating.

    Bottom-up from T = −WOB and M = TOB at the bit, per segment (MODEL.md 2.1):
        N  = sqrt((T Δφ sin ᾱ)² + (T Δα − W sin ᾱ)²)
        ΔT = W cos ᾱ ± μk N   (+ pick-up, − slack-off, 0 rotating)
        ΔM = μk N r_c         (rotating, with the rotating T)
    Each segment is integrated exactly for its frozen geometry (see the module
    docstring), so coarse segments (30 m in a 10°/30 m build) stay accurate.

    Args:
        bundle: segment bundle; uses weight_buoyed (N), inc_mean, dinc, dazi (rad),
            contact_radius (m), mu_kinetic, md_top, md_bottom (m).
        wob: weight on bit, N (compression at the bit, applied in all three modes).
        tob: torque on bit, N m (rotating).
        block_weight: travelling-block / top-drive weight added to the hookloads, N.
        mu: kinetic friction override for all modes, scalar or (n,).
        mu_pick_up, mu_slack_off, mu_rotating: per-mode overrides, scalar or (n,); they
            take precedence over `mu`, which takes precedence over bundle.mu_kinetic.
        buckling: "none" (soft string only) or "helical_contact": Mitchell's contact
            force added to the slack-off normal force where the compression reaches the
            helical critical load (drillsim.buckling). Either way the result carries
            the slack-off profile against the critical loads (`buckling`).

    Returns:
        TorqueDragResult (hookloads N, torque N m, profiles at the surface and nodes).
    Reference: Johancsik et al. (1984) SPE-11380-PA; Sheppard et al. (1987).
    """
    n = bundle.n
    if n < 1:
        raise ValueError("torque_drag needs a bundle with at least one segment")
    if buckling not in BUCKLING_MODELS:
        raise ValueError(f"buckling must be one of {', '.join(BUCKLING_MODELS)}, "
                         f"got {buckling!r}")
    base = _per_segment(mu, np.asarray(bundle.mu_kinetic, float), "mu")
    mu_pu = _per_segment(mu_pick_up, base, "mu_pick_up")
    mu_so = _per_segment(mu_slack_off, base, "mu_slack_off")
    mu_rot = _per_segment(mu_rotating, base, "mu_rotating")

    def flat(x):
        return np.ascontiguousarray(x, dtype=np.float64)

    T_pu, T_so, T_rot, M_rot, N_pu, N_so, N_rot = torque_drag_profiles(
        flat(bundle.weight_buoyed), flat(bundle.inc_mean), flat(bundle.dinc),
        flat(bundle.dazi), flat(bundle.contact_radius), mu_pu, mu_so, mu_rot,
        -float(wob), float(tob),
    )
    limits = buckling_limits(bundle)
    if buckling == "helical_contact":
        T_so, N_so = _helical_slack_off(bundle, mu_so, limits, -float(wob))
    md = _point_md(bundle)
    profile = BucklingProfile(
        model=buckling, md=md, axial_force=T_so, limits=limits,
        sinusoidal_intervals=buckled_intervals(md, T_so, limits.sinusoidal_critical_load),
        helical_intervals=buckled_intervals(md, T_so, limits.helical_critical_load),
        code=buckled_code(0.5 * (T_so[:-1] + T_so[1:]), limits),
    )
    return TorqueDragResult(
        pick_up_hookload=float(T_pu[0]) + float(block_weight),
        slack_off_hookload=float(T_so[0]) + float(block_weight),
        rotating_hookload=float(T_rot[0]) + float(block_weight),
        off_bottom_torque=float(M_rot[0]),
        md=_point_md(bundle),
        axial_force_pick_up=T_pu,
        axial_force_slack_off=T_so,
        axial_force_rotating=T_rot,
        torque_rotating=M_rot,
        normal_force_pick_up=N_pu,
        normal_force_slack_off=N_so,
        normal_force_rotating=N_rot,
        buckling=profile,
    )


def _helical_slack_off(bundle: SegmentBundle, mu_so: np.ndarray, limits: BucklingLimits,
                       T_bit: float):
    """(T, N) of the slack-off with Mitchell's contact force (kernels/buckling.py)."""

    def flat(x):
        return np.ascontiguousarray(x, dtype=np.float64)

    return buckled_slack_off_profile(
        flat(bundle.weight_buoyed), flat(bundle.inc_mean), flat(bundle.dinc),
        flat(bundle.dazi), flat(mu_so), flat(limits.helical_critical_load),
        flat(limits.helical_contact_coefficient), float(T_bit))


def _slack_off_surface_force(bundle, mu_so, limits, wob: float, buckling: str) -> float:
    """Axial force at the surface while slacking off with `wob` on the bit, N."""
    if buckling == "helical_contact":
        return float(_helical_slack_off(bundle, mu_so, limits, -wob)[0][0])
    T = torque_drag_profiles(
        *(np.ascontiguousarray(x, dtype=np.float64) for x in (
            bundle.weight_buoyed, bundle.inc_mean, bundle.dinc, bundle.dazi,
            bundle.contact_radius, mu_so, mu_so, mu_so)), -float(wob), 0.0)[1]
    return float(T[0])


def lockup_wob(bundle: SegmentBundle, block_weight: float = 0.0, *, mu=None,
               mu_slack_off=None, buckling: str = "none", tolerance: float = 1.0) -> float:
    """The largest WOB reachable by slacking off (lock-up), N.

    The slack-off hookload T_surface(WOB) + block weight falls as the WOB rises (the
    solutions of the bottom-up ODE do not cross, so T_surface is monotone in T_bit);
    the rig can set down no more than the whole hookload, so the lock-up WOB is where
    the hookload reaches 0 (with helical_contact also where the compression grows
    without bound, T_surface = −∞). Found by bisection to `tolerance` (N) between 0 and
    the friction-free limit Σ W cos ᾱ + block weight. 0 when even WOB = 0 needs a push.
    Reference: Wu & Juvkam-Wold (1995); Mitchell (1986) for the helical drag.
    """
    if buckling not in BUCKLING_MODELS:
        raise ValueError(f"buckling must be one of {', '.join(BUCKLING_MODELS)}")
    base = _per_segment(mu, np.asarray(bundle.mu_kinetic, float), "mu")
    mu_so = _per_segment(mu_slack_off, base, "mu_slack_off")
    limits = buckling_limits(bundle)
    block_weight = float(block_weight)

    def hookload(wob: float) -> float:
        return _slack_off_surface_force(bundle, mu_so, limits, wob, buckling) + block_weight

    if not hookload(0.0) > 0.0:
        return 0.0
    lo = 0.0
    hi = float(np.sum(np.asarray(bundle.weight_buoyed, float)
                      * np.cos(np.asarray(bundle.inc_mean, float)))) + block_weight
    hi = max(hi, 1.0)
    while hookload(hi) > 0.0:  # safety: the friction-free bound always gives ≤ 0
        hi *= 2.0
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        if hookload(mid) > 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _at_points(per_segment: np.ndarray) -> list:
    """A per-segment array at the n+1 points (the surface takes segment 0's value, node
    i that of segment i, the segment above it), JSON-ready: null where not finite."""
    values = np.concatenate((per_segment[:1], per_segment))
    return [float(v) if np.isfinite(v) else None for v in values]


def buckling_json(profile: BucklingProfile, lockup: float) -> dict:
    """The `buckling` object of `torque-drag --json` (PRODUCT.md), SI.

    md, axial_force and the critical loads at the surface and every node (a point takes
    the load of the segment above it; null where the pipe cannot buckle, e.g. a
    stabilizer); axial_force compression negative (−inf after lock-up is null)."""
    return {
        "md": profile.md.tolist(),
        "sinusoidal_critical_load": _at_points(profile.limits.sinusoidal_critical_load),
        "helical_critical_load": _at_points(profile.limits.helical_critical_load),
        "axial_force": [float(v) if np.isfinite(v) else None for v in profile.axial_force],
        "sinusoidal_intervals": profile.sinusoidal_intervals,
        "helical_intervals": profile.helical_intervals,
        "lockup_wob": float(lockup),
    }


# the static case of each `operation.mode`: (profile of TorqueDragResult, on bottom)
_OPERATION_CASES = {
    "slack_off": ("slack_off", False),
    "sliding": ("slack_off", True),
    "drilling": ("rotating", True),
    "rotating_off_bottom": ("rotating", False),
    "pick_up": ("pick_up", False),
}


def buckling_for_operation(bundle: SegmentBundle, mode: str, wob_setpoint: float,
                           block_weight: float = 0.0, buckling: str = "none") -> dict:
    """The buckled intervals of the static case of a plan's operation (`validate`).

    slack_off: running in off bottom; sliding: slack-off on bottom with the WOB set
    point on the bit; drilling: rotating on bottom (axial friction-free profile) with
    it; rotating_off_bottom and pick_up: their profiles off bottom. Returns {case, wob
    (N), sinusoidal_intervals, helical_intervals ([[md_top, md_bottom], ...], m),
    lockup_wob (N)}.
    """
    profile_name, on_bottom = _OPERATION_CASES[mode]
    wob = float(wob_setpoint) if on_bottom else 0.0
    r = torque_drag(bundle, wob=wob, block_weight=block_weight, buckling=buckling)
    if profile_name == "slack_off":
        T = r.buckling.axial_force
    else:
        T = getattr(r, f"axial_force_{profile_name}")
    limits = r.buckling.limits
    md = r.md
    return {
        "case": f"{mode}, WOB {wob / 1e3:.1f} kN" if on_bottom else mode,
        "wob": wob,
        "sinusoidal_intervals": buckled_intervals(md, T, limits.sinusoidal_critical_load),
        "helical_intervals": buckled_intervals(md, T, limits.helical_critical_load),
        "lockup_wob": lockup_wob(bundle, block_weight, buckling=buckling),
    }
