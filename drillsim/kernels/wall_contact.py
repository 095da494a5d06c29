"""The wall contact of a node: where each path evaluates the normal force and the friction.

`wall_parameters` reads the plan's wall-contact choices from SP once per step, before
the node loop (where the integrators always read them). Per node:

* `wall_normal_force`: N_i from the segment tensions above and below the node: the
  soft-string model with the tension chosen by SP_NF_AVG. The plan's `weight_only`
  model is this formula with the segments' curvature (NP_DINC, NP_DAZI) set to zero by
  the model builder, N = |W sin a|, so the kernels need no branch for it. The fixed
  step, the smooth right-hand side and the outputs all call it; with
  `simulation.buckling: helical_contact` (SP_BUCKLING) it adds Mitchell's helical
  contact force (`kernels.buckling.helical_contact_force`, NP_FHEL, NP_KHEL).
  `wall_buckled_state` gives the string/buckling code of the output.
* the friction of the fixed step is called at one place in `step.step` (and in the
  implicit step's corrector): the element of `drillsim.kernels.friction` (`contact_2d` /
  `contact_independent` by SP_COUPLING) sliding at mu_k, or for a node whose law NP_LAW
  is not the element, at the Stribeck sliding coefficient (`sliding_coefficients`), or
  the threshold law of `drillsim.kernels.friction_laws` (written out in each step: an
  inline piece shared by both gave the same results but slowed both kernels by 5-10 %);
  `wall_friction_smooth` is the tanh law of the LSODA path, scaled to each law's level;
  `wall_friction_output` the friction force and stuck flag a contact's state carries,
  for the output channels.

The per-node pieces take numbers, not arrays: numba splices an inline piece into the
node loop, and an array argument would cost a reference-count update per node and
call (about a third of the step's time for the friction call, measured).
"""
from __future__ import annotations

import math

from drillsim.kernels.buckling import helical_contact_force
from drillsim.kernels.enums import BUCKLING_NONE, COUPLING_RESULTANT, NF_TENSION_ABOVE
from drillsim.kernels.friction import (
    STICK,
    smooth_friction_direction,
)
from drillsim.kernels.friction_laws import (
    FRICTION_LAW_ELEMENT,
    FRICTION_LAW_STRIBECK,
    stribeck_coefficient,
    threshold_coefficient_smooth,
)
from drillsim.kernels.jit import kernel
from drillsim.kernels.normal_force import soft_string_normal_force
from drillsim.layout import (
    F_AX,
    F_TAN,
    G_AX,
    G_TAN,
    MODE_AX,
    MODE_TAN,
    NP_LAW,
    NP_MUK,
    NP_MUS,
    Q_AX,
    Q_TAN,
    SP_BUCKLING,
    SP_COUPLING,
    SP_DELTA0,
    SP_NF_AVG,
    SP_V_B,
    SP_ZETA_A,
)


@kernel(inline=True)
def wall_parameters(SP):
    """The plan's wall-contact choices, read once per step before the node loop:
    (coupling, tension for N, v_b (m/s), delta0 (m), zeta_a, buckling) of SP_COUPLING,
    SP_NF_AVG, SP_V_B, SP_DELTA0, SP_ZETA_A, SP_BUCKLING."""
    return (SP[SP_COUPLING], SP[SP_NF_AVG], SP[SP_V_B], SP[SP_DELTA0], SP[SP_ZETA_A],
            SP[SP_BUCKLING])


@kernel(inline=True)
def wall_normal_force(wall, f_above, f_below, W, sin_inc, dinc, dazi, F_h, k_h):
    """Wall normal force on a node (N) from the tensions of the springs above and below
    it (N, tension +), its buoyed weight W (N), the sine of its mean inclination and the
    inclination and azimuth changes across it (rad); with buckling helical_contact plus
    Mitchell's contact force k_h T² where the compression reaches F_h (N; k_h 1/N)."""
    if wall[1] != NF_TENSION_ABOVE:
        # T_i = (f_{i-1,i} + f_{i,i+1}) / 2
        T = 0.5 * (f_above + f_below)
    else:
        # T_i = f_{i-1,i}, the spring above
        T = f_above
    N = soft_string_normal_force(T, W, sin_inc, dinc, dazi)
    if wall[5] != BUCKLING_NONE:
        # N_i = N_soft + r L F² / (4 E I) in a helix (Mitchell 1986)
        N += helical_contact_force(T, F_h, k_h)
    return N


@kernel(inline=True)
def wall_buckled_state(wall, f_above, f_below, F_s, F_h):
    """0 none, 1 sinusoidal, 2 helical for the tension of the normal force (N, as in
    `wall_normal_force`) against the critical loads F_s, F_h (N, compression +)."""
    if wall[1] != NF_TENSION_ABOVE:
        T = 0.5 * (f_above + f_below)
    else:
        T = f_above
    if -T >= F_h:
        return 2.0
    if -T >= F_s:
        return 1.0
    return 0.0


@kernel(inline=True)
def sliding_coefficients(resultant, law, u_ax, u_tan, mu_s, mu_k, v_s, delta):
    """(mu_ax, mu_tan): the element's sliding coefficient in each direction at the
    sliding velocity of the step start (m/s): mu_k, or on the Stribeck curve mu(|u|)
    (resultant: the speed |u|; independent: each direction's own speed)."""
    if law != FRICTION_LAW_STRIBECK:
        return mu_k, mu_k
    if resultant:
        mu = stribeck_coefficient(math.sqrt(u_ax * u_ax + u_tan * u_tan), mu_s, mu_k, v_s,
                                  delta)
        return mu, mu
    return (stribeck_coefficient(abs(u_ax), mu_s, mu_k, v_s, delta),
            stribeck_coefficient(abs(u_tan), mu_s, mu_k, v_s, delta))


@kernel(inline=True)
def wall_friction_smooth(wall, v, w, N, rc, mu_s, mu_k, law, v_law, delta):
    """Smooth friction of a node (LSODA path) at axial speed v (m/s), rotary speed w
    (rad/s), normal force N (N), contact radius rc (m): (F_ax, F_tan, g_ax, g_tan) with
    F = mu_k N g (N); all zero off contact or where mu_s = 0.

    element: mu_k N tanh(|u| / v_s) u / |u| (no static friction); stribeck: the same with
    mu(|u|) of the Stribeck curve; threshold: with mu_s below the threshold speed v_law
    and mu_k above, joined by a tanh step as wide as the smoothing speed v_s
    (`friction_laws.threshold_coefficient_smooth`).
    """
    fa = 0.0
    ft = 0.0
    ga = 0.0
    gt = 0.0
    if N > 0.0 and mu_s > 0.0:
        independent = wall[0] != COUPLING_RESULTANT
        ga, gt = smooth_friction_direction(v, rc * w, wall[2], independent)
        if law != FRICTION_LAW_ELEMENT and mu_k > 0.0:
            # scale the kinetic fractions by mu(|u|) / mu_k, per direction if independent
            s_ax = abs(v) if independent else math.sqrt(v * v + rc * w * rc * w)
            s_tan = abs(rc * w) if independent else s_ax
            if law == FRICTION_LAW_STRIBECK:
                ga *= stribeck_coefficient(s_ax, mu_s, mu_k, v_law, delta) / mu_k
                gt *= stribeck_coefficient(s_tan, mu_s, mu_k, v_law, delta) / mu_k
            else:
                ga *= threshold_coefficient_smooth(s_ax, mu_s, mu_k, v_law, wall[2]) / mu_k
                gt *= threshold_coefficient_smooth(s_tan, mu_s, mu_k, v_law, wall[2]) / mu_k
        fa = mu_k * N * ga
        ft = mu_k * N * gt
    return fa, ft, ga, gt


@kernel(inline=True)
def wall_friction_output(NP, wall, fs, i, N):
    """(F_ax (N), F_tan (N), stuck) carried by the friction state of node i: the stick
    force is k_a q, the slip force mu_k N g (element); the force of the last step
    (stribeck, threshold); the force on the pipe is -F."""
    k_a = NP[NP_MUS, i] * N / wall[3]
    resultant = wall[0] == COUPLING_RESULTANT
    if resultant:
        stuck = fs[i, MODE_AX] == STICK and N > 0.0
    else:
        stuck = fs[i, MODE_AX] == STICK and fs[i, MODE_TAN] == STICK and N > 0.0
    if NP[NP_LAW, i] != FRICTION_LAW_ELEMENT:
        return fs[i, F_AX], fs[i, F_TAN], stuck
    if fs[i, MODE_AX] == STICK:
        fa = k_a * fs[i, Q_AX]
    else:
        fa = NP[NP_MUK, i] * N * fs[i, G_AX]
    if resultant:
        ftan_stick = fs[i, MODE_AX] == STICK
    else:
        ftan_stick = fs[i, MODE_TAN] == STICK
    if ftan_stick:
        ft = k_a * fs[i, Q_TAN]
    else:
        ft = NP[NP_MUK, i] * N * fs[i, G_TAN]
    return fa, ft, stuck
