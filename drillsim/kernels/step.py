"""The fixed-step integrator: lumped-segment axial-torsional string (MODEL.md 3).

Scheme: semi-implicit (symplectic) Euler. Velocities are advanced with the forces at the
start of the step, positions with the new velocities:
    m_i (v_i' - v_i) / h = F_i(x, v, t)          x_i' = x_i + h v_i'
Symplectic Euler is explicit for the structural chain (stable for h < 2/omega_max, the
highest mode of the lumped chain; `drillsim.stability` computes it), first order but
energy-conserving in the long run for the linear springs, and it costs one force
evaluation per step. The *stiff local* elements that would otherwise set the step (the
asperity spring-damper of every wall contact, the bit-rock contact spring, the slope of
the bit torque, the mud-motor rotor) are integrated implicitly within the step at their
own node (`friction._implicit_velocity`): local, so the cost is a division per node.
Friction modes are updated once per step.

Energy accounting uses the step-average velocity (v + v')/2 with the forces of the step,
which makes the kinetic-energy identity exact; see `drillsim.energy` for the audit.
"""

from __future__ import annotations

import math

import numpy as np

from drillsim.kernels.bit_rock import detournay_contact, linear_rop, yigit_contact
from drillsim.kernels.boundaries import (
    agitator_force_at,
    autodriller_feed,
    autodriller_integrates,
    smooth_ramp,
)
from drillsim.kernels.friction import (
    MODE_AX,
    MODE_TAN,
    STICK,
    contact_2d,
    contact_independent,
)
from drillsim.kernels.jit import kernel
from drillsim.kernels.mud_motor import pdm_torque
from drillsim.kernels.normal_force import soft_string_normal_force
from drillsim.kernels.top_drive import (
    drive_torque_ceiling,
    induction_quill_torque,
    soft_torque_cut,
    speed_loop_torque,
    vf_supply_frequency,
)
from drillsim.layout import (
    E_AGITATOR,
    E_BIT,
    E_BLOCK,
    E_DAMPING,
    E_FRICTION,
    E_GRAVITY,
    E_MOTOR,
    E_TOP_DRIVE,
    FEED_INT,
    NP_AG,
    NP_CA,
    NP_CH,
    NP_COS,
    NP_CT,
    NP_CV,
    NP_DAZI,
    NP_DINC,
    NP_J,
    NP_KA,
    NP_KT,
    NP_M,
    NP_MUK,
    NP_MUS,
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
    ON_AXIAL_FORCE,
    ON_AXIAL_VEL,
    ON_FRICTION,
    ON_FRICTION_TORQUE,
    ON_NORMAL,
    ON_STUCK,
    ON_TORQUE,
    SP_B1,
    SP_B2,
    SP_B3,
    SP_BIT_MODEL,
    SP_BLOCK_MODE,
    SP_BLOCK_SPEED,
    SP_BLOCK_WEIGHT,
    SP_C_DL,
    SP_CC,
    SP_COUPLING,
    SP_DELTA0,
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
    SP_J_TD,
    SP_K_DL,
    SP_KC,
    SP_KI_AD,
    SP_KP_AD,
    SP_KR,
    SP_M_HOOK,
    SP_MOTOR,
    SP_MUB_RB,
    SP_NB,
    SP_NF_AVG,
    SP_OMEGA_SET,
    SP_PDM_DPMAX,
    SP_PDM_ETA,
    SP_PDM_JR,
    SP_PDM_RLEAK,
    SP_PDM_VR,
    SP_RAMP,
    SP_S0,
    SP_TD_CONTROL,
    SP_TD_CUT,
    SP_TD_FBASE,
    SP_TD_KI,
    SP_TD_KP,
    SP_TD_MODEL,
    SP_TD_NG,
    SP_TD_POLE_PAIRS,
    SP_TD_SLIP_B,
    SP_TD_TAU_E,
    SP_TD_TB,
    SP_TD_TF,
    SP_TD_TLIM,
    SP_TD_Z,
    SP_V_B,
    SP_WOB_SET,
    SP_ZETA_A,
    TD_INT,
    TD_TLP,
    TD_TORQUE,
    TH_ROTOR,
    TH_TD,
    V_HOOK,
    W_ROTOR,
    W_TD,
    X_BLOCK,
    X_HOOK,
    X_ROCK,
)

# indices of the scratch vector `aux` (instantaneous values of the last step)
A_WOB, A_TOB, A_ROP, A_HOOKLOAD, A_AG, A_DP, A_TM, A_CONTACT, A_VBLK = range(9)
N_AUX = 9


@kernel
def top_drive_speed(t, SP):
    """Prescribed quill speed: the set point reached by a smooth ramp (rad/s)."""
    return SP[SP_OMEGA_SET] * smooth_ramp(t, SP[SP_RAMP])


@kernel
def top_drive_update(t, h, y, b, SP, tau0):
    """Induction top drive (MODEL.md 6): new quill speed and the drive torque of the step.

    J_td dw_q/dt = T_q - tau_0, with T_q from the Kloss curve (control none; its slope
    taken implicitly) or from the speed loop with a first-order torque lag (pi,
    soft_torque). Controller states are advanced in place.
    """
    w = y[b + W_TD]
    j_td = SP[SP_J_TD]
    n_g = SP[SP_TD_NG]
    t_lim = SP[SP_TD_TLIM]
    ramp = smooth_ramp(t, SP[SP_RAMP])
    control = SP[SP_TD_CONTROL]
    if control == 0.0:
        # V/f: the supply frequency puts the synchronous speed at the set quill speed
        f_s = vf_supply_frequency(SP[SP_OMEGA_SET] * ramp, SP[SP_TD_POLE_PAIRS], n_g)
        t_q, slope = induction_quill_torque(w, f_s, SP[SP_TD_POLE_PAIRS], SP[SP_TD_TB],
                                            SP[SP_TD_SLIP_B], SP[SP_TD_FBASE], n_g, t_lim)
        # J (w' - w)/h = T_q + dT_q/dw (w' - w) - tau_0   (slope <= 0, implicit)
        w_new = w + h * (t_q - tau0) / (j_td - h * slope)
        t_drive = t_q + slope * (w_new - w)
        y[b + TD_TORQUE] = t_drive
        return w_new, t_drive
    ref = SP[SP_OMEGA_SET] * ramp
    if control == 2.0:
        # soft torque: W_ref = W_set - (tau_0 - tau_lp)/Z_c ; tau_lp' = (tau_0 - tau_lp)/T_f
        # engaged after the start-up ramp (the low-pass tracks tau_0 during it)
        if t < SP[SP_RAMP]:
            y[b + TD_TLP] = tau0
        ref -= soft_torque_cut(tau0, y[b + TD_TLP], SP[SP_TD_Z], SP[SP_TD_CUT],
                               SP[SP_OMEGA_SET])
        y[b + TD_TLP] += h * (tau0 - y[b + TD_TLP]) / SP[SP_TD_TF]
    error = ref - w
    t_max = drive_torque_ceiling(ref, SP[SP_TD_POLE_PAIRS], n_g, SP[SP_TD_TB], SP[SP_TD_FBASE],
                                 t_lim)
    t_cmd, saturated = speed_loop_torque(error, y[b + TD_INT], SP[SP_TD_KP], SP[SP_TD_KI], t_max)
    if saturated == 0.0:
        y[b + TD_INT] += h * error  # anti-windup: integrate only when not saturated
    # tau_e dT/dt = T_cmd - T  (exact for the step)
    t_drive = y[b + TD_TORQUE]
    t_drive += (1.0 - math.exp(-h / SP[SP_TD_TAU_E])) * (t_cmd - t_drive)
    y[b + TD_TORQUE] = t_drive
    w_new = w + h * (t_drive - tau0) / j_td
    return w_new, t_drive


@kernel
def hookload_now(y, n, SP):
    """Hookload as a rig measures it: drill-line force - hook weight + block weight (N)."""
    b = 4 * n
    f_line = SP[SP_K_DL] * (y[b + X_HOOK] - y[b + X_BLOCK])
    return f_line - SP[SP_M_HOOK] * SP[SP_GRAV] + SP[SP_BLOCK_WEIGHT]


@kernel
def block_velocity(t, y, n, SP, hookload):
    mode = SP[SP_BLOCK_MODE]
    if mode == 1.0:
        return SP[SP_BLOCK_SPEED] * smooth_ramp(t, SP[SP_RAMP])
    if mode == 2.0:
        # surface WOB = off-bottom hookload - hookload
        error = SP[SP_WOB_SET] - (SP[SP_HL_ZERO] - hookload)
        return autodriller_feed(error, y[4 * n + FEED_INT], SP[SP_KP_AD], SP[SP_KI_AD],
                                SP[SP_FEED_MAX])
    return 0.0


@kernel
def step(y, fs, NP, SP, E, t, h, f, tau, v_old, w_old, aux):
    """Advance the state y (and friction states fs) from t to t + h, in place.

    f, tau (n+1): scratch for the spring tension / torque of each segment (index n: the
    bit boundary); v_old, w_old (n): scratch; aux (N_AUX): instantaneous outputs.
    """
    n = NP.shape[1]
    b = 4 * n
    g = SP[SP_GRAV]
    motor = SP[SP_MOTOR] != 0.0

    # ---- surface boundaries at the start of the step
    x_hook = y[b + X_HOOK]
    v_hook = y[b + V_HOOK]
    x_blk = y[b + X_BLOCK]
    hookload = hookload_now(y, n, SP)
    v_blk = block_velocity(t, y, n, SP, hookload)
    prescribed = SP[SP_TD_MODEL] == 0.0
    if prescribed:
        w_td = top_drive_speed(t, SP)
        w_td_new = top_drive_speed(t + h, SP)
        y[b + W_TD] = w_td
    else:
        w_td = y[b + W_TD]
        w_td_new = w_td

    # ---- spring forces (tension +) and torques (passed downhole) of every segment
    # f_i = k_a,i (x_i - x_{i-1}) + c_m,i (v_i - v_{i-1})
    # tau_i = k_t,i (theta_{i-1} - theta_i) + c_tm,i (omega_{i-1} - omega_i)
    x_up = x_hook
    v_up = v_hook
    th_up = y[b + TH_TD]
    w_up = w_td
    for i in range(n):
        xi = y[i]
        vi = y[n + i]
        thi = y[2 * n + i]
        wi = y[3 * n + i]
        f[i] = NP[NP_KA, i] * (xi - x_up) + NP[NP_CA, i] * (vi - v_up)
        tau[i] = NP[NP_KT, i] * (th_up - thi) + NP[NP_CT, i] * (w_up - wi)
        v_old[i] = vi
        w_old[i] = wi
        x_up = xi
        v_up = vi
        th_up = thi
        w_up = wi

    # ---- top drive (induction): quill speed for the end of the step
    t_drive = tau[0]
    if not prescribed:
        w_td_new, t_drive = top_drive_update(t, h, y, b, SP, tau[0])

    # ---- bit-rock interaction at the bottom node (rotor with a mud motor)
    ib = n - 1
    x_bit = y[ib]
    v_bit = y[n + ib]
    if motor:
        th_bit = y[b + TH_ROTOR]
        w_bit = y[b + W_ROTOR]
    else:
        th_bit = y[2 * n + ib]
        w_bit = y[3 * n + ib]
    wob = 0.0
    tob = 0.0
    tob_slope = 0.0
    contact = 0.0
    rop = 0.0
    bit_model = SP[SP_BIT_MODEL]
    if bit_model == 3.0:
        # depth-of-cut law (Detournay & Defourny 1992)
        wob, tob, tob_slope, contact, rop = detournay_contact(
            x_bit, v_bit, th_bit, w_bit, y[b + X_ROCK], aux[A_ROP], SP[SP_KC], SP[SP_CC],
            SP[SP_DT_A], SP[SP_DT_EPS], SP[SP_DT_ZETA], SP[SP_DT_SIGMA], SP[SP_DT_ELL],
            SP[SP_DT_MU], SP[SP_DT_GAMMA], SP[SP_DT_OMEGA_S])
    elif bit_model != 0.0:
        x_rock = y[b + X_ROCK]
        # the rock face advances at the ROP of the previous step
        rop = aux[A_ROP]
        wob, tob, tob_slope, contact = yigit_contact(
            x_bit, v_bit, th_bit, w_bit, x_rock, rop, SP[SP_KC], SP[SP_CC], SP[SP_S0],
            SP[SP_NB], SP[SP_MUB_RB], SP[SP_B1], SP[SP_B2], SP[SP_B3],
            1.0 if bit_model == 1.0 else 0.0)
        if bit_model == 1.0:
            rop = linear_rop(wob, w_bit, SP[SP_KR])
        else:
            rop = 0.0
    # bottom boundary: the rock pushes the bit uphole with WOB
    f[n] = -wob
    tau[n] = 0.0 if motor else tob

    # ---- mud motor: rotor (+ bit) as its own torsional DOF on the housing (node n-1)
    t_motor = 0.0
    dp = 0.0
    if motor:
        w_house = y[3 * n + ib]
        w_rel = w_bit - w_house
        dp, t_motor, dtm = pdm_torque(SP[SP_FLOW], w_rel, SP[SP_PDM_VR], SP[SP_PDM_ETA],
                                      SP[SP_PDM_RLEAK], SP[SP_PDM_DPMAX])
        # J_r dw_r/dt = T_m - TOB, local implicit in w_r (housing explicit):
        # J_r (w' - w)/h = T_m + dT_m/dw (w' - w) - TOB - S (w' - w)
        slope = tob_slope if tob_slope > 0.0 else 0.0
        w_r_new = w_bit + h * (t_motor - tob) / (SP[SP_PDM_JR] - h * dtm + h * slope)
        t_eff = t_motor + dtm * (w_r_new - w_bit)
        tob_eff = tob + slope * (w_r_new - w_bit)
        w_avg = 0.5 * (w_bit + w_r_new)
        E[E_MOTOR] += h * t_eff * (w_avg - w_house)
        E[E_BIT] += h * tob_eff * w_avg
        y[b + W_ROTOR] = w_r_new
        y[b + TH_ROTOR] = th_bit + h * w_r_new
        t_motor = t_eff

    # ---- nodes: forces, wall friction (local implicit), new velocities
    coupling = SP[SP_COUPLING]
    nf_avg = SP[SP_NF_AVG]
    v_b = SP[SP_V_B]
    delta0 = SP[SP_DELTA0]
    zeta = SP[SP_ZETA_A]
    f_ag = agitator_force_at(t, SP)
    e_fric = 0.0
    e_grav = 0.0
    e_damp = 0.0
    e_ag = 0.0
    for i in range(n):
        vi = v_old[i]
        wi = w_old[i]
        # T_i = (f_{i-1,i} + f_{i,i+1}) / 2   (or the spring above alone)
        if nf_avg != 0.0:
            T = 0.5 * (f[i] + f[i + 1])
        else:
            T = f[i]
        W = NP[NP_W, i]
        N = soft_string_normal_force(T, W, NP[NP_SIN, i], NP[NP_DINC, i], NP[NP_DAZI, i])
        # m_i a_i = f_{i,i+1} - f_{i-1,i} + W_i cos(a_i) - c_h v_i + F_ag
        p_ax = f[i + 1] - f[i] + W * NP[NP_COS, i] - NP[NP_CH, i] * vi + NP[NP_AG, i] * f_ag
        # J_i dw_i/dt = tau_{i-1,i} - tau_{i,i+1} - c_v w_i   (- T_m on the motor housing)
        p_t = tau[i] - tau[i + 1] - NP[NP_CV, i] * wi
        kx_ax = 0.0
        cx_ax = 0.0
        cx_t = 0.0
        rc = NP[NP_RC, i]
        if i == ib:
            if motor:
                p_t -= t_motor
            elif tob_slope > 0.0:
                cx_t = tob_slope
            if contact != 0.0:
                kx_ax = SP[SP_KC]
                cx_ax = SP[SP_CC]
        m = NP[NP_M, i]
        m_t = NP[NP_J, i] / (rc * rc)
        if coupling == 0.0:
            ua, ut, fa, ft = contact_2d(vi, rc * wi, p_ax, p_t / rc, m, m_t, h, N,
                                        NP[NP_MUS, i], NP[NP_MUK, i], delta0, zeta, v_b,
                                        kx_ax, cx_ax, 0.0, cx_t / (rc * rc), fs, i)
        else:
            ua, ut, fa, ft = contact_independent(vi, rc * wi, p_ax, p_t / rc, m, m_t, h, N,
                                                 NP[NP_MUS, i], NP[NP_MUK, i], delta0, zeta,
                                                 v_b, kx_ax, cx_ax, 0.0, cx_t / (rc * rc),
                                                 fs, i)
        wn = ut / rc
        y[n + i] = ua
        y[3 * n + i] = wn
        va = 0.5 * (vi + ua)
        wa = 0.5 * (wi + wn)
        e_fric += h * (fa * va + ft * rc * wa)
        e_grav += h * W * NP[NP_COS, i] * va
        e_damp += h * (NP[NP_CH, i] * vi * va + NP[NP_CV, i] * wi * wa)
        e_ag += h * NP[NP_AG, i] * f_ag * va
        if i == ib:
            # the implicit part of the bit contact and torque joins the explicit part
            wob_eff = wob + kx_ax * h * ua + cx_ax * (ua - vi)
            tob_eff = tob + cx_t * (wn - wi)
            E[E_BIT] += h * wob_eff * va
            if not motor:
                E[E_BIT] += h * tob_eff * wa
            wob = wob_eff
            if not motor:
                tob = tob_eff

    # ---- hook on the drill line: m_0 a_0 = -k_dl (x_0 - x_blk) - c_dl (v_0 - v_blk) + m_0 g + f_0
    m0 = SP[SP_M_HOOK]
    f_line_el = SP[SP_K_DL] * (x_hook - x_blk)
    f_line_d = SP[SP_C_DL] * (v_hook - v_blk)
    v_hook_new = v_hook + h * (-f_line_el - f_line_d + m0 * g + f[0]) / m0
    vh_avg = 0.5 * (v_hook + v_hook_new)
    e_grav += h * m0 * g * vh_avg
    # power into the system through the block end of the drill line: -F_line v_blk
    E[E_BLOCK] += -h * (f_line_el + f_line_d) * v_blk
    e_damp += h * f_line_d * (vh_avg - v_blk)

    # ---- material dampers (need both end velocities, old and new)
    v_up_o = v_hook
    v_up_n = v_hook_new
    w_up_o = w_td
    w_up_n = w_td_new
    for i in range(n):
        dv_o = v_old[i] - v_up_o
        dv_n = y[n + i] - v_up_n
        dw_o = w_up_o - w_old[i]
        dw_n = w_up_n - y[3 * n + i]
        e_damp += h * (NP[NP_CA, i] * dv_o * 0.5 * (dv_o + dv_n)
                       + NP[NP_CT, i] * dw_o * 0.5 * (dw_o + dw_n))
        v_up_o = v_old[i]
        v_up_n = y[n + i]
        w_up_o = w_old[i]
        w_up_n = y[3 * n + i]
    # top drive: the quill does work tau_0 w_td on the string (prescribed speed), or the
    # motor does T_drive w_td on the quill inertia (induction)
    E[E_TOP_DRIVE] += h * t_drive * 0.5 * (w_td + w_td_new)

    E[E_FRICTION] += e_fric
    E[E_GRAVITY] += e_grav
    E[E_DAMPING] += e_damp
    E[E_AGITATOR] += e_ag

    # ---- positions: x' = x + h v'
    for i in range(n):
        y[i] += h * y[n + i]
        y[2 * n + i] += h * y[3 * n + i]
    y[b + V_HOOK] = v_hook_new
    y[b + X_HOOK] = x_hook + h * v_hook_new
    if prescribed:
        y[b + TH_TD] += h * 0.5 * (w_td + w_td_new)
    else:
        y[b + TH_TD] += h * w_td_new
    y[b + W_TD] = w_td_new
    y[b + X_BLOCK] = x_blk + h * v_blk
    if SP[SP_BLOCK_MODE] == 2.0:
        error = SP[SP_WOB_SET] - (SP[SP_HL_ZERO] - hookload)
        if autodriller_integrates(error, y[b + FEED_INT], SP[SP_KP_AD], SP[SP_KI_AD],
                                  SP[SP_FEED_MAX]):
            y[b + FEED_INT] += h * error
    y[b + X_ROCK] += h * rop

    aux[A_WOB] = wob
    aux[A_TOB] = tob
    aux[A_ROP] = rop
    aux[A_HOOKLOAD] = hookload
    aux[A_AG] = f_ag
    aux[A_DP] = dp
    aux[A_TM] = t_motor
    aux[A_CONTACT] = contact
    aux[A_VBLK] = v_blk


@kernel
def record(y, fs, NP, SP, f, tau, aux, out, onode, s):
    """Store output sample s (instantaneous values at the end of the last step)."""
    n = NP.shape[1]
    b = 4 * n
    motor = SP[SP_MOTOR] != 0.0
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
    nf_avg = SP[SP_NF_AVG]
    coupling = SP[SP_COUPLING]
    delta0 = SP[SP_DELTA0]
    for i in range(n):
        T = 0.5 * (f[i] + f[i + 1]) if nf_avg != 0.0 else f[i]
        N = soft_string_normal_force(T, NP[NP_W, i], NP[NP_SIN, i], NP[NP_DINC, i],
                                     NP[NP_DAZI, i])
        onode[ON_AXIAL_FORCE, s, i] = 0.5 * (f[i] + f[i + 1])
        onode[ON_TORQUE, s, i] = 0.5 * (tau[i] + tau[i + 1])
        onode[ON_AXIAL_VEL, s, i] = y[n + i]
        onode[ON_ANG_VEL, s, i] = y[3 * n + i]
        onode[ON_NORMAL, s, i] = N
        # friction on the pipe: -F; the stick force is k_a q, the slip force mu_k N g
        k_a = NP[NP_MUS, i] * N / delta0
        if coupling == 0.0:
            stuck = fs[i, MODE_AX] == STICK and N > 0.0
        else:
            stuck = fs[i, MODE_AX] == STICK and fs[i, MODE_TAN] == STICK and N > 0.0
        if fs[i, MODE_AX] == STICK:
            fa = k_a * fs[i, 0]
        else:
            fa = NP[NP_MUK, i] * N * fs[i, 4]
        if coupling == 0.0:
            ftan_stick = fs[i, MODE_AX] == STICK
        else:
            ftan_stick = fs[i, MODE_TAN] == STICK
        if ftan_stick:
            ft = k_a * fs[i, 1]
        else:
            ft = NP[NP_MUK, i] * N * fs[i, 5]
        onode[ON_FRICTION, s, i] = -fa
        onode[ON_FRICTION_TORQUE, s, i] = -ft * NP[NP_RC, i]
        onode[ON_STUCK, s, i] = 1.0 if stuck else 0.0


@kernel
def mechanical_energy(y, NP, SP):
    """Kinetic + elastic energy of string, hook, rotor and drill line (J).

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
    if SP[SP_MOTOR] != 0.0:
        wr = y[b + W_ROTOR]
        e += 0.5 * SP[SP_PDM_JR] * wr * wr
    if SP[SP_TD_MODEL] != 0.0:
        wq = y[b + W_TD]
        e += 0.5 * SP[SP_J_TD] * wq * wq
    return e


@kernel
def advance(y, fs, NP, SP, E, k0, h, n_samples, every, out, onode, aux, energy):
    """Run n_samples * every steps from step number k0, a sample every `every` steps.

    Time is (k0 + k) h from the global step count, so the result does not depend on how
    a run is cut into chunks (with t0 + k h it would, by rounding, and the stick-slip
    dynamics amplify any difference).

    energy (n_samples, N_E + 1): the cumulative work terms E and, last, the mechanical
    energy at each sample.

    Returns (samples written, status, node): status 0 ok, 1 non-finite state (node: the
    first node found non-finite, -1 for a surface state).
    """
    n = NP.shape[1]
    f = np.zeros(n + 1)
    tau = np.zeros(n + 1)
    v_old = np.zeros(n)
    w_old = np.zeros(n)
    k = k0
    for s in range(n_samples):
        for _ in range(every):
            step(y, fs, NP, SP, E, k * h, h, f, tau, v_old, w_old, aux)
            k += 1
        # the agitator force at the sample time; spring forces at the sampled state
        aux[A_AG] = agitator_force_at(k * h, SP)
        _spring_forces(y, NP, SP, f, tau, aux)
        record(y, fs, NP, SP, f, tau, aux, out, onode, s)
        for k_e in range(E.shape[0]):
            energy[s, k_e] = E[k_e]
        energy[s, E.shape[0]] = mechanical_energy(y, NP, SP)
        for i in range(y.shape[0]):
            if not math.isfinite(y[i]):
                node = i % n if i < 4 * n else -1
                return s + 1, 1, node
    return n_samples, 0, 0


@kernel
def _spring_forces(y, NP, SP, f, tau, aux):
    n = NP.shape[1]
    b = 4 * n
    x_up = y[b + X_HOOK]
    v_up = y[b + V_HOOK]
    th_up = y[b + TH_TD]
    w_up = y[b + W_TD]
    for i in range(n):
        f[i] = NP[NP_KA, i] * (y[i] - x_up) + NP[NP_CA, i] * (y[n + i] - v_up)
        tau[i] = NP[NP_KT, i] * (th_up - y[2 * n + i]) + NP[NP_CT, i] * (w_up - y[3 * n + i])
        x_up = y[i]
        v_up = y[n + i]
        th_up = y[2 * n + i]
        w_up = y[3 * n + i]
    f[n] = -aux[A_WOB]
    tau[n] = 0.0 if SP[SP_MOTOR] != 0.0 else aux[A_TOB]

