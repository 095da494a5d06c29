"""The wall contact of a node, the one place each integrator evaluates it (MODEL.md 1, 2).

`wall_parameters` reads the plan's choices from SP once per step (before the node loop,
where the integrators always read them); then, per node, each a switch on those choices
(NP for per-node data):

* `wall_normal_force`: N_i from the segment forces (today the soft-string model with the
  tension chosen by SP_NF_AVG). The fixed step, the smooth right-hand side and the
  outputs all call it, so a new normal-force model (e.g. weight only, or a buckling
  contact force added to N) is added here once.
* `wall_friction_step`: one local implicit step of the stick-slip element at node i
  (fixed step; `friction.contact_2d` or `friction.contact_independent` by SP_COUPLING).
* `wall_friction_smooth`: the tanh-regularised kinetic friction of the LSODA path.
* `wall_friction_output`: the friction force and stuck flag that the element's state
  carries, for the output channels.

The per-node friction law (NP_LAW, with NP_LAW_SPEED and NP_LAW_EXP;
`drillsim.kernels.friction_laws`) is the switch inside the friction calls, the same in
both paths: the element, the element sliding on a Stribeck curve, or the threshold law.
"""

from __future__ import annotations

import math

from drillsim.kernels.enums import COUPLING_RESULTANT, NF_TENSION_ABOVE, NF_WEIGHT_ONLY
from drillsim.kernels.friction import (
    STICK,
    contact_2d,
    contact_independent,
    smooth_friction_direction,
)
from drillsim.kernels.friction_laws import (
    FRICTION_LAW_ELEMENT,
    FRICTION_LAW_STRIBECK,
    FRICTION_LAW_THRESHOLD,
    stribeck_coefficient,
    threshold_2d,
    threshold_coefficient_smooth,
    threshold_independent,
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
    NP_DAZI,
    NP_DINC,
    NP_J,
    NP_LAW,
    NP_LAW_EXP,
    NP_LAW_SPEED,
    NP_M,
    NP_MUK,
    NP_MUS,
    NP_RC,
    NP_SIN,
    NP_W,
    Q_AX,
    Q_TAN,
    SP_COUPLING,
    SP_DELTA0,
    SP_NF_AVG,
    SP_NF_MODEL,
    SP_V_B,
    SP_ZETA_A,
)


@kernel(inline=True)
def wall_parameters(SP):
    """The plan's wall-contact choices, read once per step before the node loop:
    (coupling, tension for N, v_b (m/s), delta0 (m), zeta_a, normal-force model) of
    SP_COUPLING, SP_NF_AVG, SP_V_B, SP_DELTA0, SP_ZETA_A, SP_NF_MODEL."""
    return (SP[SP_COUPLING], SP[SP_NF_AVG], SP[SP_V_B], SP[SP_DELTA0], SP[SP_ZETA_A],
            SP[SP_NF_MODEL])


@kernel(inline=True)
def wall_normal_force(NP, wall, f, i):
    """Wall normal force on node i (N) from the segment tensions f (N)."""
    if wall[5] == NF_WEIGHT_ONLY:
        # N = |W sin a|: the buoyed weight's normal component, no tension x curvature
        return soft_string_normal_force(0.0, NP[NP_W, i], NP[NP_SIN, i], NP[NP_DINC, i],
                                        NP[NP_DAZI, i])
    if wall[1] != NF_TENSION_ABOVE:
        # T_i = (f_{i-1,i} + f_{i,i+1}) / 2
        T = 0.5 * (f[i] + f[i + 1])
    else:
        # T_i = f_{i-1,i}, the spring above
        T = f[i]
    return soft_string_normal_force(T, NP[NP_W, i], NP[NP_SIN, i], NP[NP_DINC, i],
                                    NP[NP_DAZI, i])


@kernel(inline=True)
def wall_friction_step(NP, wall, fs, i, v, w, p_ax, p_t, h, N, kx_ax, cx_ax, cx_t):
    """The friction element of node i over one step, with the node's new velocities.

    v (m/s), w (rad/s): node velocities at the start of the step; p_ax (N), p_t (N m):
    every other force and torque on the node (explicit); N: normal force (N); kx_ax,
    cx_ax, cx_t: further local implicit axial spring / damper (N/m, N s/m) and torsional
    damper (N m s/rad) whose explicit part is already in p_ax / p_t (the bit contact).
    The tangential direction is taken at the contact radius: u = r_c omega, P = p_t / r_c,
    m_tan = J / r_c^2. Returns (v', omega', F_ax (N), F_tan (N)); the force on the pipe
    is -F, its torque -F_tan r_c.
    """
    coupling, _nf, v_b, delta0, zeta, _nf_model = wall
    rc = NP[NP_RC, i]
    m = NP[NP_M, i]
    m_t = NP[NP_J, i] / (rc * rc)
    law = NP[NP_LAW, i]
    if law == FRICTION_LAW_THRESHOLD:
        if coupling == COUPLING_RESULTANT:
            ua, ut, fa, ft = threshold_2d(v, rc * w, p_ax, p_t / rc, m, m_t, h, N,
                                          NP[NP_MUS, i], NP[NP_MUK, i], NP[NP_LAW_SPEED, i],
                                          kx_ax, cx_ax, 0.0, cx_t / (rc * rc), fs, i)
        else:
            ua, ut, fa, ft = threshold_independent(v, rc * w, p_ax, p_t / rc, m, m_t, h, N,
                                                   NP[NP_MUS, i], NP[NP_MUK, i],
                                                   NP[NP_LAW_SPEED, i], kx_ax, cx_ax, 0.0,
                                                   cx_t / (rc * rc), fs, i)
        return ua, ut / rc, fa, ft
    # the element's sliding coefficient: mu_k, or mu(|u|) on the Stribeck curve at the
    # sliding speed of the step start (resultant: |u|; independent: each direction's)
    mu_ax = NP[NP_MUK, i]
    mu_tan = mu_ax
    if law == FRICTION_LAW_STRIBECK:
        if coupling == COUPLING_RESULTANT:
            mu_ax = stribeck_coefficient(math.sqrt(v * v + rc * w * rc * w), NP[NP_MUS, i],
                                         NP[NP_MUK, i], NP[NP_LAW_SPEED, i], NP[NP_LAW_EXP, i])
            mu_tan = mu_ax
        else:
            mu_ax = stribeck_coefficient(abs(v), NP[NP_MUS, i], NP[NP_MUK, i],
                                         NP[NP_LAW_SPEED, i], NP[NP_LAW_EXP, i])
            mu_tan = stribeck_coefficient(abs(rc * w), NP[NP_MUS, i], NP[NP_MUK, i],
                                          NP[NP_LAW_SPEED, i], NP[NP_LAW_EXP, i])
    if coupling == COUPLING_RESULTANT:
        ua, ut, fa, ft = contact_2d(v, rc * w, p_ax, p_t / rc, m, m_t, h, N, NP[NP_MUS, i],
                                    mu_ax, delta0, zeta, v_b, kx_ax, cx_ax, 0.0,
                                    cx_t / (rc * rc), fs, i)
    else:
        ua, ut, fa, ft = contact_independent(v, rc * w, p_ax, p_t / rc, m, m_t, h, N,
                                             NP[NP_MUS, i], mu_ax, mu_tan, delta0, zeta,
                                             v_b, kx_ax, cx_ax, 0.0, cx_t / (rc * rc), fs, i)
    if law != FRICTION_LAW_ELEMENT:
        fs[i, F_AX] = fa
        fs[i, F_TAN] = ft
    return ua, ut / rc, fa, ft


@kernel(inline=True)
def wall_friction_smooth(NP, wall, i, v, w, N, g):
    """Smooth friction of node i (LSODA path): (F_ax, F_tan) (N), F = mu_k N g, with the
    fractions g stored in g[i, 0], g[i, 1]; zero off contact or where mu_s = 0.

    element: mu_k N tanh(|u| / v_s) u / |u| (no static friction); stribeck: the same with
    mu(|u|) of the Stribeck curve; threshold: with mu_s below the threshold speed and
    mu_k above, joined by a tanh step as wide as the smoothing speed v_s
    (`friction_laws.threshold_coefficient_smooth`). g = F / (mu_k N) in every case.
    """
    rc = NP[NP_RC, i]
    fa = 0.0
    ft = 0.0
    g[i, 0] = 0.0
    g[i, 1] = 0.0
    if N > 0.0 and NP[NP_MUS, i] > 0.0:
        independent = wall[0] != COUPLING_RESULTANT
        ga, gt = smooth_friction_direction(v, rc * w, wall[2], independent)
        law = NP[NP_LAW, i]
        if law != FRICTION_LAW_ELEMENT and NP[NP_MUK, i] > 0.0:
            # scale the kinetic fractions by mu(|u|) / mu_k, per direction if independent
            s_ax = abs(v) if independent else math.sqrt(v * v + rc * w * rc * w)
            s_tan = abs(rc * w) if independent else s_ax
            ga *= _smooth_level(NP, wall, i, s_ax) / NP[NP_MUK, i]
            gt *= _smooth_level(NP, wall, i, s_tan) / NP[NP_MUK, i]
        g[i, 0] = ga
        g[i, 1] = gt
        fa = NP[NP_MUK, i] * N * ga
        ft = NP[NP_MUK, i] * N * gt
    return fa, ft


@kernel(inline=True)
def _smooth_level(NP, wall, i, speed):
    """The friction coefficient of the smooth path at a sliding speed (m/s)."""
    if NP[NP_LAW, i] == FRICTION_LAW_STRIBECK:
        return stribeck_coefficient(speed, NP[NP_MUS, i], NP[NP_MUK, i], NP[NP_LAW_SPEED, i],
                                    NP[NP_LAW_EXP, i])
    return threshold_coefficient_smooth(speed, NP[NP_MUS, i], NP[NP_MUK, i],
                                        NP[NP_LAW_SPEED, i], wall[2])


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
