"""Force assembly: the physics both integrators share, written once (MODEL.md 3).

`step` (fixed-step symplectic Euler) and `rhs` (dy/dt for LSODA) are time schemes
around these pieces; each piece binds a sub-model kernel (`bit_rock`, `mud_motor`,
`boundaries`, ...) to the plan's parameters in SP / NP:

* `segment_springs`: tension and torque of every segment, with its material damper;
* node loads without the wall contact: `axial_load`, `torsional_load` (the wall contact
  is `drillsim.kernels.wall_contact`, the top drive `drillsim.kernels.drive_law`);
* the bit: `bit_state` (the rotor with a mud motor), `yigit_forces` (yigit and spring)
  and `detournay_forces` with the rock face moving at a given speed, `bit_boundary`
  (f[n], tau[n]); the switch over SP_BIT_MODEL stays with each scheme, because the
  schemes move the rock face differently (the fixed step at the ROP of the previous
  step, the smooth rhs at the ROP the law gives);
* `motor_torque`: the mud motor on the rotor;
* surface: `hookload_now`, `block_velocity`, `autodriller_error`,
  `autodriller_integrating`, `drill_line_force`;
* `store_aux`: the instantaneous values the outputs read (layout table AUX).

Most pieces are `@kernel(inline=True)`, spliced into each caller by numba: the schemes
compile as if the code were written out in them, so sharing costs no call and every
result stays bit for bit what it was (tests/golden). See `drillsim.kernels.jit` on why
the shape of each piece (where it reads SP, inline or called) was kept as it was.
"""
from __future__ import annotations

from drillsim.kernels.bit_rock import detournay_contact, yigit_contact
from drillsim.kernels.boundaries import autodriller_feed, autodriller_integrates, phase_ramp
from drillsim.kernels.enums import (
    BLOCK_AUTODRILLER,
    BLOCK_VELOCITY,
    MOTOR_NONE,
)
from drillsim.kernels.jit import kernel
from drillsim.kernels.mud_motor import pdm_torque
from drillsim.layout import (
    A_AG,
    A_CONTACT,
    A_DP,
    A_HOOKLOAD,
    A_ROP,
    A_TM,
    A_TOB,
    A_VBLK,
    A_WOB,
    FEED_INT,
    NP_AG,
    NP_CA,
    NP_CH,
    NP_COS,
    NP_CT,
    NP_CV,
    NP_KA,
    NP_KT,
    NP_W,
    SP_B1,
    SP_B2,
    SP_B3,
    SP_BLOCK_MODE,
    SP_BLOCK_SPEED,
    SP_BLOCK_SPEED_PREV,
    SP_BLOCK_WEIGHT,
    SP_C_DL,
    SP_CC,
    SP_DT_A,
    SP_DT_ELL,
    SP_DT_EPS,
    SP_DT_GAMMA,
    SP_DT_MU,
    SP_DT_OMEGA_S,
    SP_DT_SIGMA,
    SP_DT_ZETA,
    SP_FEED_MAX,
    SP_FLOW,
    SP_GRAV,
    SP_HL_ZERO,
    SP_K_DL,
    SP_KC,
    SP_KI_AD,
    SP_KP_AD,
    SP_M_HOOK,
    SP_MOTOR,
    SP_MUB_RB,
    SP_NB,
    SP_PDM_DPMAX,
    SP_PDM_ETA,
    SP_PDM_RLEAK,
    SP_PDM_VR,
    SP_S0,
    SP_WOB_SET,
    TH_ROTOR,
    W_ROTOR,
    X_BLOCK,
    X_HOOK,
)


# ---------------------------------------------------------------- string segments
@kernel(inline=True)
def segment_springs(y, NP, x_top, v_top, th_top, w_top, f, tau):
    """Spring tension f_i (N, tension +) and torque tau_i (N m, passed downhole) of every
    segment i = 0..n-1, segment 0 hanging from the hook / quill at (x_top, v_top, th_top,
    w_top); f[n], tau[n] (the bit boundary) are left to the caller (`bit_boundary`).

    Returns the power dissipated in the material dampers, sum c_m dv^2 + c_tm dw^2 (W).
    """
    n = NP.shape[1]
    x_up = x_top
    v_up = v_top
    th_up = th_top
    w_up = w_top
    p_damp = 0.0
    for i in range(n):
        xi = y[i]
        vi = y[n + i]
        thi = y[2 * n + i]
        wi = y[3 * n + i]
        dv = vi - v_up
        dw = w_up - wi
        # f_i = k_a,i (x_i - x_{i-1}) + c_m,i (v_i - v_{i-1})
        f[i] = NP[NP_KA, i] * (xi - x_up) + NP[NP_CA, i] * dv
        # tau_i = k_t,i (theta_{i-1} - theta_i) + c_tm,i (omega_{i-1} - omega_i)
        tau[i] = NP[NP_KT, i] * (th_up - thi) + NP[NP_CT, i] * dw
        p_damp += NP[NP_CA, i] * dv * dv + NP[NP_CT, i] * dw * dw
        x_up = xi
        v_up = vi
        th_up = thi
        w_up = wi
    return p_damp


@kernel(inline=True)
def axial_load(NP, f, i, v, f_ag):
    """Axial force on node i from everything but the wall contact (N, downhole +):
    springs, buoyed weight, mud damping at velocity v, agitator force f_ag."""
    # m_i a_i = f_{i,i+1} - f_{i-1,i} + W_i cos(a_i) - c_h v_i + F_ag
    return f[i + 1] - f[i] + NP[NP_W, i] * NP[NP_COS, i] - NP[NP_CH, i] * v + NP[NP_AG, i] * f_ag


@kernel(inline=True)
def torsional_load(NP, tau, i, w):
    """Torque on node i from the springs and the mud at speed w, without the wall (N m)."""
    # J_i dw_i/dt = tau_{i-1,i} - tau_{i,i+1} - c_v w_i
    return tau[i] - tau[i + 1] - NP[NP_CV, i] * w


# ---------------------------------------------------------------- bit and rock
@kernel(inline=True)
def bit_state(y, n, SP):
    """(x, v, theta, omega) of the bit: the bottom node, turned by the rotor with a motor."""
    ib = n - 1
    x_bit = y[ib]
    v_bit = y[n + ib]
    if SP[SP_MOTOR] != MOTOR_NONE:
        th_bit = y[4 * n + TH_ROTOR]
        w_bit = y[4 * n + W_ROTOR]
    else:
        th_bit = y[2 * n + ib]
        w_bit = y[3 * n + ib]
    return x_bit, v_bit, th_bit, w_bit


@kernel(inline=True)
def detournay_forces(SP, x_bit, v_bit, th_bit, w_bit, x_rock, face_speed):
    """Drag bit, depth-of-cut law (Detournay & Defourny 1992) with the plan's parameters,
    the rock face at x_rock (m) moving at face_speed (m/s): (WOB (N), TOB (N m),
    dTOB/dOmega (N m s/rad), in contact (0/1), ROP (m/s))."""
    return detournay_contact(x_bit, v_bit, th_bit, w_bit, x_rock, face_speed, SP[SP_KC],
                             SP[SP_CC], SP[SP_DT_A], SP[SP_DT_EPS], SP[SP_DT_ZETA],
                             SP[SP_DT_SIGMA], SP[SP_DT_ELL], SP[SP_DT_MU], SP[SP_DT_GAMMA],
                             SP[SP_DT_OMEGA_S])


@kernel(inline=True)
def yigit_forces(SP, x_bit, v_bit, th_bit, w_bit, x_rock, face_speed, cutting):
    """Contact with the undulating rock face at x_rock (m) moving at face_speed (m/s), and
    (cutting = 1, model yigit) the velocity-weakening torque of Yigit & Christoforou with
    the plan's parameters: (WOB (N), TOB (N m), dTOB/dOmega (N m s/rad), in contact)."""
    return yigit_contact(x_bit, v_bit, th_bit, w_bit, x_rock, face_speed, SP[SP_KC], SP[SP_CC],
                         SP[SP_S0], SP[SP_NB], SP[SP_MUB_RB], SP[SP_B1], SP[SP_B2], SP[SP_B3],
                         cutting)


@kernel(inline=True)
def bit_boundary(SP, f, tau, n, wob, tob):
    """Close the segment arrays at the bit: f[n], tau[n] from WOB (N) and TOB (N m)."""
    # the rock pushes the bit uphole with WOB; TOB acts on the bottom node, or on the
    # rotor when a mud motor carries the bit
    f[n] = -wob
    tau[n] = 0.0 if SP[SP_MOTOR] != MOTOR_NONE else tob


@kernel(inline=True)
def motor_torque(SP, w_rel):
    """Mud motor at the plan's flow: (dp (Pa), T_m (N m), dT_m/dw_rel (N m s/rad)) at the
    rotor speed w_rel relative to the housing (rad/s)."""
    return pdm_torque(SP[SP_FLOW], w_rel, SP[SP_PDM_VR], SP[SP_PDM_ETA], SP[SP_PDM_RLEAK],
                      SP[SP_PDM_DPMAX])


# ---------------------------------------------------------------- surface
@kernel
def hookload_now(y, n, SP):
    """Hookload as a rig measures it: drill-line force - hook weight + block weight (N)."""
    b = 4 * n
    f_line = SP[SP_K_DL] * (y[b + X_HOOK] - y[b + X_BLOCK])
    return f_line - SP[SP_M_HOOK] * SP[SP_GRAV] + SP[SP_BLOCK_WEIGHT]


@kernel(inline=True)
def autodriller_error(SP, hookload):
    """Autodriller error: set point - surface WOB, surface WOB = off-bottom HL - HL (N)."""
    return SP[SP_WOB_SET] - (SP[SP_HL_ZERO] - hookload)


@kernel
def block_velocity(t, y, n, SP, hookload):
    """Travelling-block velocity of the drawworks (m/s, downhole +) for SP_BLOCK_MODE."""
    mode = SP[SP_BLOCK_MODE]
    if mode == BLOCK_VELOCITY:
        ramp = phase_ramp(t, SP)
        v_prev = SP[SP_BLOCK_SPEED_PREV]
        if v_prev == 0.0:  # one mode: the start-up ramp
            return SP[SP_BLOCK_SPEED] * ramp
        # v_blk(t) = v_prev + (v_set - v_prev) r(t - t_0)
        return v_prev + (SP[SP_BLOCK_SPEED] - v_prev) * ramp
    if mode == BLOCK_AUTODRILLER:
        # surface WOB = off-bottom hookload - hookload
        error = autodriller_error(SP, hookload)
        return autodriller_feed(error, y[4 * n + FEED_INT], SP[SP_KP_AD], SP[SP_KI_AD],
                                SP[SP_FEED_MAX])
    return 0.0


@kernel(inline=True)
def autodriller_integrating(y, n, SP, error):
    """Anti-windup of the autodriller integral FEED_INT at this error (N): True while the
    feed is inside its limits or the error drives it back inside."""
    return autodriller_integrates(error, y[4 * n + FEED_INT], SP[SP_KP_AD], SP[SP_KI_AD],
                                  SP[SP_FEED_MAX])


@kernel(inline=True)
def drill_line_force(SP, x_hook, v_hook, x_blk, v_blk):
    """(elastic, damper) force of the drill line on the hook, tension + (N)."""
    # F_line = k_dl (x_0 - x_blk) + c_dl (v_0 - v_blk)
    return SP[SP_K_DL] * (x_hook - x_blk), SP[SP_C_DL] * (v_hook - v_blk)


# ---------------------------------------------------------------- outputs
@kernel(inline=True)
def store_aux(aux, wob, tob, rop, hookload, f_ag, dp, t_motor, contact, v_blk):
    """The instantaneous values the outputs read (layout table AUX)."""
    aux[A_WOB] = wob
    aux[A_TOB] = tob
    aux[A_ROP] = rop
    aux[A_HOOKLOAD] = hookload
    aux[A_AG] = f_ag
    aux[A_DP] = dp
    aux[A_TM] = t_motor
    aux[A_CONTACT] = contact
    aux[A_VBLK] = v_blk
