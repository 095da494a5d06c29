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

Per-segment integration scheme
------------------------------
A plain explicit step that evaluates N with T at the lower end of the segment is only
first order in the segment length: at 30 m segments in a 10°/30 m build the capstan
factor of the build comes out as (1 + μΔα)^9 instead of e^{μπ/2}, 0.8 % low for
μ = 0.25. Here each segment is integrated *exactly* for its frozen geometry:

    dT/dt = W cos ᾱ + s μ sqrt( (a T)² + (b T − c)² ),   t ∈ [0, 1] from the bottom up,
    a = Δφ sin ᾱ,  b = Δα,  c = W sin ᾱ,  s = +1 / −1 / 0,

i.e. the Sheppard ODE dT/ds = w cos α ± μ |T dα/ds − w sin α| with the inclination in
the trigonometric terms held at the segment mean (the same W cos ᾱ gravity load and the
same normal-force formula (2.1) as the dynamic model, MODEL.md 2.2 and 3.2, so the
friction-free result is exactly the dynamic model's static equilibrium). The remaining
error is that of the midpoint rule in the geometry, second order in the segment length.
On the V5 J-well at 30 m segments (μ = 0.25) the pick-up hookload is +0.020 % off the
closed form (slack-off +0.052 %); the explicit lower-end step gives −0.42 % / +0.23 %.

- 2-D segments (a = 0): the ODE is piecewise linear in T with one kink at T* = c/b,
  where the contact switches between the low and high side. On each side the solution
  is an exponential; the crossing of the kink (at most one, the solution of a scalar
  autonomous ODE is monotone) is located in closed form and the other branch is
  followed for the rest of the segment. Exact for the frozen ODE, hence exact for the
  capstan (V3) and straight sections (V4).
- 3-D segments (a ≠ 0): N(T) is smooth but has a sharp minimum near the side switch
  when Δφ is small; four classical RK4 substeps per segment (relative error < 1e-7 in
  the tests, against 1e-5 for a single step).
- Rotating: T(t) = T_lower + W cos ᾱ t is linear, so ∫ N dt over the segment is the
  integral of the norm of a vector linear in t, evaluated in closed form (this handles a
  contact-side switch inside the segment without loss of accuracy).

Kernels (names starting with ``_`` and `normal_force_scalar`) use only math, numpy, numba;
the public functions below them convert the bundle into flat float64 arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

import drillsim.kernels  # noqa: F401  (first: it sets the numba cache folder)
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


@numba.njit(cache=True)
def normal_force_scalar(T, W, inc_mean, dinc, dazi):
    """Scalar jitted twin of `segment_normal_force` for numba kernels, N.

    N = sqrt( (T Δφ sin ᾱ)² + (T Δα − W sin ᾱ)² )            (MODEL.md 2.1, eq. 2.1)

    Args: T (N, tension +), W (N, buoyed segment weight), inc_mean (rad), dinc (rad,
    α_lower − α_upper), dazi (rad, φ_lower − φ_upper).
    Reference: Johancsik et al. (1984) SPE-11380-PA; Sheppard et al. (1987).
    """
    sin_a = math.sin(inc_mean)
    # N = sqrt((T Δφ sin ᾱ)² + (T Δα − W sin ᾱ)²)
    return math.hypot(T * dazi * sin_a, T * dinc - W * sin_a)


# ---------------------------------------------------------------------------------------
# per-segment kernels
# ---------------------------------------------------------------------------------------


@numba.njit(cache=True)
def _phi1(x):
    """φ1(x) = (e^x − 1)/x, with φ1(0) = 1 (dimensionless, stable near 0)."""
    if abs(x) < 1e-8:
        return 1.0 + 0.5 * x
    return math.expm1(x) / x


@numba.njit(cache=True)
def _log1p_ratio(x):
    """ln(1 + x)/x, with value 1 at x = 0 (dimensionless, stable near 0)."""
    if abs(x) < 1e-8:
        return 1.0 - 0.5 * x
    return math.log1p(x) / x


@numba.njit(cache=True)
def _step_linear_branch(T0, lam, h, dt):
    """Exact solution of dT/dt = λ T + h after a time dt, N.

    T(dt) = T0 + (λ T0 + h) dt φ1(λ dt)

    Args: T0 (N), lam (1, per segment fraction), h (N), dt (segment fraction).
    """
    # T(dt) = T0 + (λ T0 + h) dt φ1(λ dt)
    return T0 + (lam * T0 + h) * dt * _phi1(lam * dt)


@numba.njit(cache=True)
def _step_2d_exact(T0, g, b, c, s_mu):
    """Axial force at the top of a planar segment, exact for the frozen ODE, N.

    dT/dt = g + sμ |b T − c|,  t: 0 (bottom) → 1 (top)
    On a contact side σ = sign(b T − c):  dT/dt = λ T + h,  λ = sμ σ b,  h = g − sμ σ c.

    Args:
        T0: axial force at the bottom of the segment, N (tension +).
        g: W cos ᾱ, N.  b: Δα, rad.  c: W sin ᾱ, N.
        s_mu: signed friction coefficient, +μ pick-up, −μ slack-off, 0 rotating.
    Reference: Sheppard et al. (1987) differential soft-string equation, 2-D.
    """
    f0 = b * T0 - c
    if f0 > 0.0:
        sigma = 1.0
    elif f0 < 0.0:
        sigma = -1.0
    else:
        # on the kink: the flow leaves it in the direction of dT/dt = g
        d = b * g
        if d > 0.0:
            sigma = 1.0
        elif d < 0.0:
            sigma = -1.0
        else:
            # N = 0 and stays 0 (g = 0 fixed point, or b = c = 0): dT/dt = g
            return T0 + g
    lam = s_mu * sigma * b
    h = g - s_mu * sigma * c
    T1 = _step_linear_branch(T0, lam, h, 1.0)
    if b != 0.0 and sigma * (b * T1 - c) < 0.0:
        # the contact switches side at T* = c / b, reached at
        # t* = ln(1 + λ (T* − T0)/F0) / λ,  F0 = λ T0 + h
        T_k = c / b
        F0 = lam * T0 + h
        dT = T_k - T0
        t_k = dT / F0 * _log1p_ratio(lam * dT / F0)
        t_k = min(max(t_k, 0.0), 1.0)
        sigma = -sigma
        lam = s_mu * sigma * b
        h = g - s_mu * sigma * c
        T1 = _step_linear_branch(T_k, lam, h, 1.0 - t_k)
    return T1


@numba.njit(cache=True)
def _rate_3d(T, g, a, b, c, s_mu):
    """dT/dt = g + sμ sqrt((a T)² + (b T − c)²) of the frozen 3-D segment ODE, N."""
    # dT/dt = W cos ᾱ ± μ sqrt((T Δφ sin ᾱ)² + (T Δα − W sin ᾱ)²)
    return g + s_mu * math.hypot(a * T, b * T - c)


RK4_SUBSTEPS = 4  # per 3-D segment; N(T) has a sharp (not kinked) minimum when Δφ is small


@numba.njit(cache=True)
def _step_3d_rk4(T0, g, a, b, c, s_mu):
    """Axial force at the top of a 3-D segment, classical RK4 in t ∈ [0, 1], N.

    RK4_SUBSTEPS equal steps h: T ← T + h (k1 + 2 k2 + 2 k3 + k4)/6.

    Args: T0 (N), g = W cos ᾱ (N), a = Δφ sin ᾱ (rad), b = Δα (rad), c = W sin ᾱ (N),
    s_mu (signed friction coefficient).
    """
    h = 1.0 / RK4_SUBSTEPS
    T = T0
    for _ in range(RK4_SUBSTEPS):
        k1 = _rate_3d(T, g, a, b, c, s_mu)
        k2 = _rate_3d(T + 0.5 * h * k1, g, a, b, c, s_mu)
        k3 = _rate_3d(T + 0.5 * h * k2, g, a, b, c, s_mu)
        k4 = _rate_3d(T + h * k3, g, a, b, c, s_mu)
        # T ← T + h (k1 + 2 k2 + 2 k3 + k4)/6
        T = T + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
    return T


@numba.njit(cache=True)
def _segment_step(T0, W, inc_mean, dinc, dazi, s_mu):
    """Axial force at the top of segment given the force T0 at its bottom, N.

    dT/dt = W cos ᾱ + sμ sqrt((T Δφ sin ᾱ)² + (T Δα − W sin ᾱ)²),  t: 0 → 1 going up

    Args: T0 (N, tension +), W (N), inc_mean (rad), dinc (rad), dazi (rad),
    s_mu (+μ pick-up, −μ slack-off, 0 rotating).
    Reference: Johancsik et al. (1984); Sheppard et al. (1987).
    """
    sin_a = math.sin(inc_mean)
    g = W * math.cos(inc_mean)
    a = dazi * sin_a
    c = W * sin_a
    if s_mu == 0.0:
        # ΔT = W cos ᾱ
        return T0 + g
    if a == 0.0:
        return _step_2d_exact(T0, g, dinc, c, s_mu)
    return _step_3d_rk4(T0, g, a, dinc, c, s_mu)


@numba.njit(cache=True)
def _antideriv_hypot(u, e2):
    """F(u) = ∫ sqrt(u² + e²) du = ½ [u sqrt(u² + e²) + e² asinh(u/e)] (dimensionless)."""
    r = math.sqrt(u * u + e2)
    if e2 > 0.0:
        return 0.5 * (u * r + e2 * math.asinh(u / math.sqrt(e2)))
    return 0.5 * u * r


@numba.njit(cache=True)
def _normal_integral_linear_T(T0, T1, W, inc_mean, dinc, dazi):
    """Normal force of a segment over which T varies linearly from T0 to T1, N.

    N_seg = ∫₀¹ |p + q t| dt,  p = (a T0, b T0 − c),  q = (a, b) (T1 − T0),
    a = Δφ sin ᾱ, b = Δα, c = W sin ᾱ (eq. 2.1 with T = T0 + (T1 − T0) t).
    Closed form with u = t + p·q/|q|², e = |p × q|/|q|²:
    N_seg = |q| [F(u0 + 1) − F(u0)],  F(u) = ½ [u sqrt(u² + e²) + e² asinh(u/e)].

    Args: T0, T1 (N, at the bottom and top), W (N), inc_mean, dinc, dazi (rad).
    """
    sin_a = math.sin(inc_mean)
    a = dazi * sin_a
    c = W * sin_a
    dT = T1 - T0
    p1 = a * T0
    p2 = dinc * T0 - c
    q1 = a * dT
    q2 = dinc * dT
    qq = q1 * q1 + q2 * q2
    pp = p1 * p1 + p2 * p2
    if qq <= 1e-16 * pp or qq == 0.0:
        # |q| ≪ |p|: N barely changes along the segment, midpoint value
        return math.hypot(p1 + 0.5 * q1, p2 + 0.5 * q2)
    u0 = (p1 * q1 + p2 * q2) / qq
    cross = (p1 * q2 - p2 * q1) / qq
    e2 = cross * cross
    # N_seg = |q| [F(u0 + 1) − F(u0)]
    return math.sqrt(qq) * (_antideriv_hypot(u0 + 1.0, e2) - _antideriv_hypot(u0, e2))


@numba.njit(cache=True)
def _torque_drag_kernel(W, inc_mean, dinc, dazi, r_c, mu_pu, mu_so, mu_rot, T_bit, M_bit):
    """Bottom-up soft-string integration of the three running modes.

    Arrays (n,) per segment, index 0 top; outputs (n+1,) with index 0 the surface and
    index i+1 the node at the bottom of segment i (MODEL.md 3.1 node convention).

    Args: W (N), inc_mean, dinc, dazi (rad), r_c (m), mu_pu, mu_so, mu_rot (friction
    coefficients per segment), T_bit (N, = −WOB), M_bit (N m, = TOB).
    Returns: T_pu, T_so, T_rot (N), M_rot (N m) at the n+1 points; N_pu, N_so, N_rot
    (N, per segment).
    """
    n = W.shape[0]
    T_pu = np.empty(n + 1)
    T_so = np.empty(n + 1)
    T_rot = np.empty(n + 1)
    M_rot = np.empty(n + 1)
    N_pu = np.empty(n)
    N_so = np.empty(n)
    N_rot = np.empty(n)
    T_pu[n] = T_bit
    T_so[n] = T_bit
    T_rot[n] = T_bit
    M_rot[n] = M_bit
    for i in range(n - 1, -1, -1):
        g = W[i] * math.cos(inc_mean[i])
        # pick-up: ΔT = W cos ᾱ + μ N
        T_pu[i] = _segment_step(T_pu[i + 1], W[i], inc_mean[i], dinc[i], dazi[i], mu_pu[i])
        if mu_pu[i] > 1e-6:
            # ∫N = (ΔT − W cos ᾱ)/μ
            N_pu[i] = (T_pu[i] - T_pu[i + 1] - g) / mu_pu[i]
        else:
            N_pu[i] = _normal_integral_linear_T(T_pu[i + 1], T_pu[i], W[i], inc_mean[i],
                                                dinc[i], dazi[i])
        # slack-off: ΔT = W cos ᾱ − μ N
        T_so[i] = _segment_step(T_so[i + 1], W[i], inc_mean[i], dinc[i], dazi[i], -mu_so[i])
        if mu_so[i] > 1e-6:
            # ∫N = (W cos ᾱ − ΔT)/μ
            N_so[i] = (g - (T_so[i] - T_so[i + 1])) / mu_so[i]
        else:
            N_so[i] = _normal_integral_linear_T(T_so[i + 1], T_so[i], W[i], inc_mean[i],
                                                dinc[i], dazi[i])
        # rotating: ΔT = W cos ᾱ
        T_rot[i] = T_rot[i + 1] + g
        N_rot[i] = _normal_integral_linear_T(T_rot[i + 1], T_rot[i], W[i], inc_mean[i],
                                             dinc[i], dazi[i])
        # ΔM = μ N r_c
        M_rot[i] = M_rot[i + 1] + mu_rot[i] * N_rot[i] * r_c[i]
    return T_pu, T_so, T_rot, M_rot, N_pu, N_so, N_rot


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

    T_pu, T_so, T_rot, M_rot, N_pu, N_so, N_rot = _torque_drag_kernel(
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
