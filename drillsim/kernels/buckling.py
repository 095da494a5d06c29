"""Mitchell's helical contact force in the kernels: dynamic normal force and static slack-off.

Where the compression F = −T of a segment reaches its helical critical load F_h, the
helix presses on the wall with (Mitchell 1986, SPE-13064-PA), per segment,

    N_c = k_h F²,   k_h = r ΔL / (4 E I)                      (w_c = r F² / (4 E I))

added to the soft-string normal force (drillsim.buckling computes F_h and k_h).

* `helical_contact_force`: the term itself, for the dynamic model (fast-math `kernel`,
  inline in `wall_contact.wall_normal_force`).
* `buckled_slack_off_profile`: the static slack-off (running in, or sliding on bottom
  with T_bit = −WOB) of drillsim/kernels/torque_drag.py with the contact force in the
  helical intervals (IEEE `exact_kernel`, like the other static kernels):

      dT/dt = W cos ᾱ − μ [ sqrt((a T)² + (b T − c)²) + k_h T² H(−T − F_h) ]

  t ∈ [0, 1] from the bottom of the segment up (a = Δφ sin ᾱ, b = Δα, c = W sin ᾱ).
  A segment that is not helical at either end (the solution of a scalar autonomous ODE
  is monotone, so nowhere between) keeps the exact soft-string step, bit for bit. A
  segment that is helical somewhere is integrated with RK4 substeps on one side of the
  switch at T = −F_h; the substep that crosses it is cut at the crossing (bisection on
  the substep length) and the rest is integrated on the other side. Where the
  compression grows without bound (the Riccati term k_h T² makes T reach −∞ in a finite
  length: lock-up) the force is returned as −inf.
"""

from __future__ import annotations

import math

import numpy as np

from drillsim.kernels.jit import exact_kernel, kernel
from drillsim.kernels.torque_drag import normal_integral_linear_T, segment_step

HELICAL_SUBSTEPS = 16  # RK4 substeps of a segment with a helical part
CROSSING_BISECTIONS = 60  # halvings of the substep that crosses T = −F_h
LOCKED_FORCE = 1e12  # N: a compression above this is taken as infinite (lock-up)


@kernel(inline=True)
def helical_contact_force(T, F_h, k_h):
    """Mitchell's contact force of a segment under axial force T (N, tension +), N.

    N_c = k_h T² where −T ≥ F_h (helically buckled), else 0 (k_h in 1/N, F_h in N)."""
    if -T >= F_h:
        # N_c = k_h F² = r ΔL F² / (4 E I)
        return k_h * T * T
    return 0.0


@exact_kernel
def _rate(T, g, a, b, c, s_mu, k_h, helical):
    """dT/dt of the frozen segment ODE on one side of the helical switch, N."""
    # dT/dt = W cos ᾱ + sμ [ sqrt((a T)² + (b T − c)²) + k_h T² ]  (k_h term if helical)
    n = math.hypot(a * T, b * T - c)
    if helical:
        n += k_h * T * T
    return g + s_mu * n


@exact_kernel
def _rk4(T, h, g, a, b, c, s_mu, k_h, helical):
    """One classical RK4 step of length h of `_rate`, N."""
    k1 = _rate(T, g, a, b, c, s_mu, k_h, helical)
    k2 = _rate(T + 0.5 * h * k1, g, a, b, c, s_mu, k_h, helical)
    k3 = _rate(T + 0.5 * h * k2, g, a, b, c, s_mu, k_h, helical)
    k4 = _rate(T + h * k3, g, a, b, c, s_mu, k_h, helical)
    # T ← T + h (k1 + 2 k2 + 2 k3 + k4)/6
    return T + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0


@exact_kernel
def buckled_segment_step(T0, W, inc_mean, dinc, dazi, s_mu, F_h, k_h):
    """Axial force at the top of a segment with the helical contact force, N.

    dT/dt = W cos ᾱ + sμ [N_soft(T) + k_h T² H(−T − F_h)],  t: 0 (bottom) → 1 (top)

    Args: T0 (N at the bottom, tension +), W (N), inc_mean, dinc, dazi (rad), s_mu
    (signed friction coefficient, −μ slack-off), F_h (N, helical critical load),
    k_h (1/N, Mitchell coefficient). Returns −inf at lock-up.
    """
    if T0 == -math.inf:
        return T0
    T_soft = segment_step(T0, W, inc_mean, dinc, dazi, s_mu)
    if -T0 < F_h and -T_soft < F_h:
        return T_soft
    sin_a = math.sin(inc_mean)
    g = W * math.cos(inc_mean)
    a = dazi * sin_a
    c = W * sin_a
    T_switch = -F_h
    h = 1.0 / HELICAL_SUBSTEPS
    t = 0.0
    T = T0
    helical = -T0 >= F_h
    while t < 1.0:
        step = min(h, 1.0 - t)
        T_new = _rk4(T, step, g, a, dinc, c, s_mu, k_h, helical)
        if not math.isfinite(T_new) or T_new < -LOCKED_FORCE:
            return -math.inf
        if (-T_new >= F_h) == helical:
            T = T_new
            t += step
            continue
        # the switch T = −F_h is crossed inside this substep: bisect its length
        lo = 0.0
        hi = step
        for _ in range(CROSSING_BISECTIONS):
            mid = 0.5 * (lo + hi)
            if (-_rk4(T, mid, g, a, dinc, c, s_mu, k_h, helical) >= F_h) == helical:
                lo = mid
            else:
                hi = mid
        t += hi
        T = T_switch
        helical = not helical
        # on the far side the flow may point back to the switch (a sliding state):
        # then T stays on it for the rest of the segment
        if (_rate(T, g, a, dinc, c, s_mu, k_h, helical) > 0.0) == helical:
            return T_switch
    return T


@exact_kernel
def buckled_slack_off_profile(W, inc_mean, dinc, dazi, mu_so, F_h, k_h, T_bit):
    """Bottom-up slack-off with Mitchell's contact force in the helical intervals.

    Arrays (n,) per segment, index 0 top; F_h (N), k_h (1/N) from drillsim.buckling.
    Returns T (N, (n+1,), index 0 the surface, −inf above a lock-up) and the normal
    force of each segment N (N, (n,), soft-string plus helical contact).
    """
    n = W.shape[0]
    T = np.empty(n + 1)
    N = np.empty(n)
    T[n] = T_bit
    for i in range(n - 1, -1, -1):
        g = W[i] * math.cos(inc_mean[i])
        # slack-off: ΔT = W cos ᾱ − μ (N_soft + N_c)
        T[i] = buckled_segment_step(T[i + 1], W[i], inc_mean[i], dinc[i], dazi[i],
                                    -mu_so[i], F_h[i], k_h[i])
        if mu_so[i] > 1e-6:
            # ∫N = (W cos ᾱ − ΔT)/μ
            N[i] = (g - (T[i] - T[i + 1])) / mu_so[i]
        else:
            # no friction: T is linear along the segment, N = ∫ N_soft + ∫ k_h T²
            N[i] = (normal_integral_linear_T(T[i + 1], T[i], W[i], inc_mean[i], dinc[i],
                                             dazi[i])
                    + k_h[i] * _square_integral_beyond(T[i + 1], T[i], -F_h[i]))
    return T, N


@exact_kernel
def _square_integral_beyond(T0, T1, T_switch):
    """∫₀¹ T² H(T_switch − T) dt for T linear from T0 to T1 (N²): the helical part."""
    lo = min(T0, T1)
    hi = min(max(T0, T1), T_switch)
    if hi <= lo:
        return 0.0
    if T1 == T0:
        return T0 * T0
    # ∫ T² dt = (hi³ − lo³) / (3 |T1 − T0|)
    return (hi * hi * hi - lo * lo * lo) / (3.0 * abs(T1 - T0))
