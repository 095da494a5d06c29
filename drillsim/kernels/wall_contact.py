"""The wall contact of a node: where each path evaluates the normal force and the friction.

`wall_parameters` reads the plan's wall-contact choices from SP once per step, before
the node loop (where the integrators always read them). Per node:

* `wall_normal_force`: N_i from the segment tensions above and below the node, today
  the soft-string model with the tension chosen by SP_NF_AVG. The fixed step, the smooth
  right-hand side and the outputs all call it: a new normal-force model (weight only,
  a buckling contact force added to N) is added here once.
* the friction of the fixed step is the element of `drillsim.kernels.friction`
  (`contact_2d` / `contact_independent` by SP_COUPLING), called at one place in
  `step.step`; `wall_friction_smooth` is the tanh law of the LSODA path;
  `wall_friction_output` the friction force and stuck flag an element's state carries,
  for the output channels. A per-node friction law (a law code and its parameters in
  new NP rows) would switch inside these and inside the element.

The per-node pieces take numbers, not arrays: numba splices an inline piece into the
node loop, and an array argument would cost a reference-count update per node and
call (about a third of the step's time for the friction call, measured).
"""
from __future__ import annotations

from drillsim.kernels.enums import COUPLING_RESULTANT, NF_TENSION_ABOVE
from drillsim.kernels.friction import STICK, smooth_friction_direction
from drillsim.kernels.jit import kernel
from drillsim.kernels.normal_force import soft_string_normal_force
from drillsim.layout import (
    G_AX,
    G_TAN,
    MODE_AX,
    MODE_TAN,
    NP_MUK,
    NP_MUS,
    Q_AX,
    Q_TAN,
    SP_COUPLING,
    SP_DELTA0,
    SP_NF_AVG,
    SP_V_B,
    SP_ZETA_A,
)


@kernel(inline=True)
def wall_parameters(SP):
    """The plan's wall-contact choices, read once per step before the node loop:
    (coupling, tension for N, delta0 (m), zeta_a, v_b (m/s)) of SP_COUPLING, SP_NF_AVG,
    SP_DELTA0, SP_ZETA_A, SP_V_B."""
    return SP[SP_COUPLING], SP[SP_NF_AVG], SP[SP_V_B], SP[SP_DELTA0], SP[SP_ZETA_A]


@kernel(inline=True)
def wall_normal_force(wall, f_above, f_below, W, sin_inc, dinc, dazi):
    """Wall normal force on a node (N) from the tensions of the springs above and below
    it (N, tension +), its buoyed weight W (N), the sine of its mean inclination and the
    inclination and azimuth changes across it (rad)."""
    if wall[1] != NF_TENSION_ABOVE:
        # T_i = (f_{i-1,i} + f_{i,i+1}) / 2
        T = 0.5 * (f_above + f_below)
    else:
        # T_i = f_{i-1,i}, the spring above
        T = f_above
    return soft_string_normal_force(T, W, sin_inc, dinc, dazi)


@kernel(inline=True)
def wall_friction_smooth(wall, v, w, N, rc, mu_s, mu_k):
    """Smooth kinetic friction of a node (LSODA path) at axial speed v (m/s), rotary speed
    w (rad/s), normal force N (N), contact radius rc (m): (F_ax, F_tan, g_ax, g_tan) with
    F = mu_k N g (N); all zero off contact or where mu_s = 0."""
    fa = 0.0
    ft = 0.0
    ga = 0.0
    gt = 0.0
    if N > 0.0 and mu_s > 0.0:
        ga, gt = smooth_friction_direction(v, rc * w, wall[2], wall[0] != COUPLING_RESULTANT)
        fa = mu_k * N * ga
        ft = mu_k * N * gt
    return fa, ft, ga, gt


@kernel(inline=True)
def wall_friction_output(NP, wall, fs, i, N):
    """(F_ax (N), F_tan (N), stuck) carried by the friction state of node i: the stick
    force is k_a q, the slip force mu_k N g; the force on the pipe is -F."""
    k_a = NP[NP_MUS, i] * N / wall[3]
    resultant = wall[0] == COUPLING_RESULTANT
    if resultant:
        stuck = fs[i, MODE_AX] == STICK and N > 0.0
    else:
        stuck = fs[i, MODE_AX] == STICK and fs[i, MODE_TAN] == STICK and N > 0.0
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
