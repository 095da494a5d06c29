"""Output samples of a state, for both integrators: channels, spring forces, energy.

`record` writes one sample of the output channels (layout tables OUTPUTS and
NODE_OUTPUTS) from the state, the friction state, the segment forces and the aux
values; the fixed step calls it with its own friction states, `rhs.outputs` with the
smooth friction dressed as sliding contacts. `sample_springs` gives the segment forces
of a sampled state, `mechanical_energy` the energy the work terms must balance.
"""

from __future__ import annotations

from drillsim.kernels.assembly import bit_boundary, hookload_now, segment_springs
from drillsim.kernels.enums import MOTOR_NONE, TD_PRESCRIBED
from drillsim.kernels.jit import kernel
from drillsim.kernels.wall_contact import (
    wall_friction_output,
    wall_buckled_state,
    wall_normal_force,
    wall_parameters,
)
from drillsim.layout import (
    A_AG,
    A_CONTACT,
    A_DP,
    A_ROP,
    A_TM,
    A_TOB,
    A_WOB,
    NP_DAZI,
    NP_DINC,
    NP_FSIN,
    NP_KHEL,
    NP_FHEL,
    NP_J,
    NP_KA,
    NP_KT,
    NP_M,
    NP_RC,
    NP_SIN,
    NP_W,
    O_AG_FORCE,
    O_BIT_OMEGA,
    O_BIT_POS,
    O_BLOCK_POS,
    O_CONTACT,
    O_HOOKLOAD,
    O_MOTOR_DP,
    O_MOTOR_TORQUE,
    O_PENETRATION,
    O_ROP,
    O_ROTOR_REL,
    O_SURF_TORQUE,
    O_TD_OMEGA,
    O_TOB,
    O_WOB,
    ON_ANG_VEL,
    ON_BUCKLING,
    ON_AXIAL_FORCE,
    ON_AXIAL_VEL,
    ON_FRICTION,
    ON_FRICTION_TORQUE,
    ON_NORMAL,
    ON_STUCK,
    ON_TORQUE,
    SP_J_TD,
    SP_K_DL,
    SP_M_HOOK,
    SP_MOTOR,
    SP_PDM_JR,
    SP_TD_MODEL,
    TH_TD,
    V_HOOK,
    W_ROTOR,
    W_TD,
    X_BLOCK,
    X_HOOK,
    X_ROCK,
)


@kernel
def record(y, fs, NP, SP, f, tau, aux, out, onode, s, nodes):
    """Store output sample s (instantaneous values at the end of the last step); the
    along-string channels (onode) only if `nodes` (the writer keeps them only every
    `string_interval`, and they cost a node loop with the normal force and friction)."""
    n = NP.shape[1]
    b = 4 * n
    motor = SP[SP_MOTOR] != MOTOR_NONE
    out[O_WOB, s] = aux[A_WOB]
    out[O_TOB, s] = aux[A_TOB]
    out[O_BIT_OMEGA, s] = y[b + W_ROTOR] if motor else y[4 * n - 1]
    out[O_BIT_POS, s] = y[n - 1]
    out[O_ROP, s] = aux[A_ROP]
    out[O_HOOKLOAD, s] = hookload_now(y, n, SP)
    out[O_SURF_TORQUE, s] = tau[0]
    out[O_TD_OMEGA, s] = y[b + W_TD]
    out[O_BLOCK_POS, s] = y[b + X_BLOCK]
    out[O_AG_FORCE, s] = aux[A_AG]
    out[O_MOTOR_DP, s] = aux[A_DP]
    out[O_MOTOR_TORQUE, s] = aux[A_TM]
    out[O_ROTOR_REL, s] = (y[b + W_ROTOR] - y[4 * n - 1]) if motor else 0.0
    out[O_CONTACT, s] = aux[A_CONTACT]
    out[O_PENETRATION, s] = y[n - 1] - y[b + X_ROCK]
    if not nodes:
        return
    wall = wall_parameters(SP)
    for i in range(n):
        N = wall_normal_force(wall, f[i], f[i + 1], NP[NP_W, i], NP[NP_SIN, i], NP[NP_DINC, i],
                              NP[NP_DAZI, i], NP[NP_FHEL, i], NP[NP_KHEL, i])
        onode[ON_AXIAL_FORCE, s, i] = 0.5 * (f[i] + f[i + 1])
        onode[ON_TORQUE, s, i] = 0.5 * (tau[i] + tau[i + 1])
        onode[ON_AXIAL_VEL, s, i] = y[n + i]
        onode[ON_ANG_VEL, s, i] = y[3 * n + i]
        onode[ON_NORMAL, s, i] = N
        # friction on the pipe: -F
        fa, ft, stuck = wall_friction_output(NP, wall, fs, i, N)
        onode[ON_FRICTION, s, i] = -fa
        onode[ON_FRICTION_TORQUE, s, i] = -ft * NP[NP_RC, i]
        onode[ON_STUCK, s, i] = 1.0 if stuck else 0.0
        onode[ON_BUCKLING, s, i] = wall_buckled_state(wall, f[i], f[i + 1], NP[NP_FSIN, i],
                                                      NP[NP_FHEL, i])


@kernel
def sample_springs(y, NP, SP, f, tau, aux):
    """Segment forces f, tau of a sampled state: the quill at its state speed W_TD, the
    bit boundary from the last WOB and TOB in aux."""
    n = NP.shape[1]
    b = 4 * n
    segment_springs(y, NP, y[b + X_HOOK], y[b + V_HOOK], y[b + TH_TD], y[b + W_TD], f, tau)
    bit_boundary(SP, f, tau, n, aux[A_WOB], aux[A_TOB])


@kernel
def mechanical_energy(y, NP, SP):
    """Kinetic + elastic energy of string, hook, rotor, quill and drill line (J).

    KE = sum m v^2/2 + J w^2/2 ;  U = sum k_a (x_i - x_{i-1})^2/2 + k_t (th_{i-1} - th_i)^2/2
    """
    n = NP.shape[1]
    b = 4 * n
    x_up = y[b + X_HOOK]
    th_up = y[b + TH_TD]
    e = 0.0
    for i in range(n):
        v = y[n + i]
        w = y[3 * n + i]
        dx = y[i] - x_up
        dth = th_up - y[2 * n + i]
        e += 0.5 * (NP[NP_M, i] * v * v + NP[NP_J, i] * w * w
                    + NP[NP_KA, i] * dx * dx + NP[NP_KT, i] * dth * dth)
        x_up = y[i]
        th_up = y[2 * n + i]
    vh = y[b + V_HOOK]
    dl = y[b + X_HOOK] - y[b + X_BLOCK]
    e += 0.5 * (SP[SP_M_HOOK] * vh * vh + SP[SP_K_DL] * dl * dl)
    if SP[SP_MOTOR] != MOTOR_NONE:
        wr = y[b + W_ROTOR]
        e += 0.5 * SP[SP_PDM_JR] * wr * wr
    if SP[SP_TD_MODEL] != TD_PRESCRIBED:
        wq = y[b + W_TD]
        e += 0.5 * SP[SP_J_TD] * wq * wq
    return e
