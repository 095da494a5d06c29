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

from drillsim.kernels.torque_drag import normal_force_scalar, torque_drag_profiles
from drillsim.kernels.torque_drag import segment_step as _segment_step  # noqa: F401 (tests)
from drillsim.segments import SegmentBundle

__all__ = [
    "TorqueDragResult",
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

    Returns:
        TorqueDragResult (hookloads N, torque N m, profiles at the surface and nodes).
    Reference: Johancsik et al. (1984) SPE-11380-PA; Sheppard et al. (1987).
    """
    n = bundle.n
    if n < 1:
        raise ValueError("torque_drag needs a bundle with at least one segment")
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
    )
