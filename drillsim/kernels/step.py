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

from drillsim.kernels.assembly import (
    autodriller_error,
    autodriller_integrating,
    axial_load,
    bit_boundary,
    bit_state,
    block_velocity,
    detournay_forces,
    drill_line_force,
    hookload_now,
    motor_torque,
    segment_springs,
    store_aux,
    torsional_load,
    yigit_forces,
)
from drillsim.kernels.bit_rock import linear_rop
from drillsim.kernels.boundaries import agitator_force_at, phase_ramp, ramped
from drillsim.kernels.drive_law import (
    open_loop_torque,
    speed_loop_command,
    speed_set_point,
)
from drillsim.kernels.enums import (
    BIT_DETOURNAY,
    BIT_OFF_BOTTOM,
    BIT_YIGIT,
    BLOCK_AUTODRILLER,
    CONTROL_NONE,
    CONTROL_SOFT_TORQUE,
    COUPLING_RESULTANT,
    MOTOR_NONE,
    TD_PRESCRIBED,
)
from drillsim.kernels.friction import contact_2d, contact_independent
from drillsim.kernels.friction_laws import (
    FRICTION_LAW_ELEMENT,
    FRICTION_LAW_THRESHOLD,
    threshold_2d,
    threshold_independent,
)
from drillsim.kernels.jit import kernel
from drillsim.kernels.sampling import mechanical_energy, record, sample_springs
from drillsim.kernels.top_drive import soft_torque_cut
from drillsim.kernels.wall_contact import (
    sliding_coefficients,
    wall_normal_force,
    wall_parameters,
)
from drillsim.layout import (
    F_AX,
    F_TAN,
    A_AG,
    A_ROP,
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
    NP_KHEL,
    NP_FHEL,
    NP_LAW,
    NP_LAW_EXP,
    NP_LAW_SPEED,
    NP_M,
    NP_MT,
    NP_MUK,
    NP_MUS,
    NP_RC,
    NP_SIN,
    NP_W,
    SP_BIT_MODEL,
    SP_BLOCK_MODE,
    SP_CC,
    SP_GRAV,
    SP_J_TD,
    SP_KC,
    SP_KR,
    SP_M_HOOK,
    SP_MOTOR,
    SP_OMEGA_PREV,
    SP_OMEGA_SET,
    SP_PDM_JR,
    SP_RAMP,
    SP_TD_CONTROL,
    SP_TD_CUT,
    SP_TD_MODEL,
    SP_TD_NG,
    SP_TD_TAU_E,
    SP_TD_TF,
    SP_TD_TLIM,
    SP_TD_Z,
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


@kernel(inline=True)
def surface_at_step_start(t, h, y, n, b, SP):
    """The surface boundaries at the start of a step (both schemes): hook position and
    velocity, block position, hookload, block velocity, whether the quill speed is
    prescribed, the quill speed now and at the end of the step (a prescribed quill's is
    written into y; an induction quill's end speed comes from `top_drive_update`)."""
    x_hook = y[b + X_HOOK]
    v_hook = y[b + V_HOOK]
    x_blk = y[b + X_BLOCK]
    hookload = hookload_now(y, n, SP)
    v_blk = block_velocity(t, y, n, SP, hookload)
    prescribed = SP[SP_TD_MODEL] == TD_PRESCRIBED
    if prescribed:
        w_td = speed_set_point(t, SP)
        w_td_new = speed_set_point(t + h, SP)
        y[b + W_TD] = w_td
    else:
        w_td = y[b + W_TD]
        w_td_new = w_td
    return x_hook, v_hook, x_blk, hookload, v_blk, prescribed, w_td, w_td_new


@kernel(inline=True)
def bit_rock_at_step_start(y, n, b, SP, aux):
    """The bit's state and the bit-rock forces at the start of a step (both schemes):
    (x, v, theta, omega of the bit, WOB, TOB, dTOB/domega, contact, ROP)."""
    x_bit, v_bit, th_bit, w_bit = bit_state(y, n, SP)
    wob = 0.0
    tob = 0.0
    tob_slope = 0.0
    contact = 0.0
    rop = 0.0
    bit_model = SP[SP_BIT_MODEL]
    if bit_model == BIT_DETOURNAY:
        # depth-of-cut law (Detournay & Defourny 1992)
        wob, tob, tob_slope, contact, rop = detournay_forces(SP, x_bit, v_bit, th_bit, w_bit,
                                                             y[b + X_ROCK], aux[A_ROP])
    elif bit_model != BIT_OFF_BOTTOM:
        # yigit (cutting torque, ROP) or spring (the contact alone)
        x_rock = y[b + X_ROCK]
        # the rock face advances at the ROP of the previous step
        rop = aux[A_ROP]
        wob, tob, tob_slope, contact = yigit_forces(SP, x_bit, v_bit, th_bit, w_bit, x_rock,
                                                    rop, 1.0 if bit_model == BIT_YIGIT else 0.0)
        if bit_model == BIT_YIGIT:
            rop = linear_rop(wob, w_bit, SP[SP_KR])
        else:
            rop = 0.0
    return x_bit, v_bit, th_bit, w_bit, wob, tob, tob_slope, contact, rop


@kernel
def top_drive_update(t, h, y, b, SP, tau0):
    """Induction top drive (MODEL.md 6): new quill speed and the drive torque of the step.

    J_td dw_q/dt = T_q - tau_0, with T_q from the Kloss curve (control none; its slope
    taken implicitly) or from the speed loop with a first-order torque lag (pi,
    soft_torque). Controller states are advanced in place; the law is `drive_law`.
    """
    w = y[b + W_TD]
    j_td = SP[SP_J_TD]
    n_g = SP[SP_TD_NG]
    t_lim = SP[SP_TD_TLIM]
    # the set point on the ramp of the phase, drive_law.speed_set_point written out:
    # with w_prev = 0 (one mode) it is the product the V/f law always took
    ramp = phase_ramp(t, SP)
    w_prev = SP[SP_OMEGA_PREV]
    control = SP[SP_TD_CONTROL]
    if control == CONTROL_NONE:
        # V/f: the supply frequency puts the synchronous speed at the set quill speed
        if w_prev == 0.0:
            t_q, slope = open_loop_torque(w, SP[SP_OMEGA_SET] * ramp, SP, n_g, t_lim)
        else:
            t_q, slope = open_loop_torque(w, ramped(w_prev, SP[SP_OMEGA_SET], ramp), SP, n_g,
                                          t_lim)
        # J (w' - w)/h = T_q + dT_q/dw (w' - w) - tau_0   (slope <= 0, implicit)
        w_new = w + h * (t_q - tau0) / (j_td - h * slope)
        t_drive = t_q + slope * (w_new - w)
        y[b + TD_TORQUE] = t_drive
        return w_new, t_drive
    ref = SP[SP_OMEGA_SET] * ramp if w_prev == 0.0 else ramped(w_prev, SP[SP_OMEGA_SET], ramp)
    if control == CONTROL_SOFT_TORQUE:
        # soft torque: W_ref = W_set - (tau_0 - tau_lp)/Z_c ; tau_lp' = (tau_0 - tau_lp)/T_f
        # engaged after the start-up ramp (the low-pass tracks tau_0 during it)
        if t < SP[SP_RAMP]:
            y[b + TD_TLP] = tau0
        ref -= soft_torque_cut(tau0, y[b + TD_TLP], SP[SP_TD_Z], SP[SP_TD_CUT],
                               SP[SP_OMEGA_SET])
        y[b + TD_TLP] += h * (tau0 - y[b + TD_TLP]) / SP[SP_TD_TF]
    error, t_cmd, saturated = speed_loop_command(ref, w, y[b + TD_INT], SP, n_g, t_lim)
    if saturated == 0.0:
        y[b + TD_INT] += h * error  # anti-windup: integrate only when not saturated
    # tau_e dT/dt = T_cmd - T  (exact for the step)
    t_drive = y[b + TD_TORQUE]
    t_drive += (1.0 - math.exp(-h / SP[SP_TD_TAU_E])) * (t_cmd - t_drive)
    y[b + TD_TORQUE] = t_drive
    w_new = w + h * (t_drive - tau0) / j_td
    return w_new, t_drive


@kernel(inline=True)
def springs_and_quill(t, h, y, NP, SP, n, b, x_hook, v_hook, w_td, w_td_new, prescribed, f,
                      tau, v_old, w_old):
    """The spring tensions f and torques tau of every segment at the start of a step, the
    node velocities they were taken at (v_old, w_old), and the quill: (speed at the end of
    the step, drive torque); both schemes."""
    segment_springs(y, NP, x_hook, v_hook, y[b + TH_TD], w_td, f, tau)
    for i in range(n):
        v_old[i] = y[n + i]
        w_old[i] = y[3 * n + i]
    # top drive (induction): quill speed for the end of the step, against tau_0 at t
    t_drive = tau[0]
    if not prescribed:
        w_td_new, t_drive = top_drive_update(t, h, y, b, SP, tau[0])
    return w_td_new, t_drive


@kernel
def step(y, fs, NP, SP, E, t, h, f, tau, v_old, w_old, aux, normal):
    """Advance the state y (and friction states fs) from t to t + h, in place.

    f, tau (n+1): scratch for the spring tension / torque of each segment (index n: the
    bit boundary); v_old, w_old (n): scratch; aux (N_AUX): instantaneous outputs;
    normal (n): scratch for the wall normal force of each node.
    """
    n = NP.shape[1]
    b = 4 * n
    g = SP[SP_GRAV]
    motor = SP[SP_MOTOR] != MOTOR_NONE

    # ---- surface boundaries at the start of the step
    x_hook, v_hook, x_blk, hookload, v_blk, prescribed, w_td, w_td_new = \
        surface_at_step_start(t, h, y, n, b, SP)

    # ---- spring forces (tension +) and torques (passed downhole) of every segment, the
    #      node velocities they were taken at, and the induction quill's end speed
    w_td_new, t_drive = springs_and_quill(t, h, y, NP, SP, n, b, x_hook, v_hook, w_td,
                                          w_td_new, prescribed, f, tau, v_old, w_old)

    # ---- bit-rock interaction at the bottom node (rotor with a mud motor)
    ib = n - 1
    x_bit, v_bit, th_bit, w_bit, wob, tob, tob_slope, contact, rop = \
        bit_rock_at_step_start(y, n, b, SP, aux)
    # bottom boundary: the rock pushes the bit uphole with WOB
    bit_boundary(SP, f, tau, n, wob, tob)

    # ---- mud motor: rotor (+ bit) as its own torsional DOF on the housing (node n-1)
    t_motor = 0.0
    dp = 0.0
    if motor:
        w_house = y[3 * n + ib]
        w_rel = w_bit - w_house
        dp, t_motor, dtm = motor_torque(SP, w_rel)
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
    wall = wall_parameters(SP)
    coupling, _nf_avg, v_b, delta0, zeta, _buckling = wall
    resultant = coupling == COUPLING_RESULTANT
    f_ag = agitator_force_at(t, SP)
    e_fric = 0.0
    e_grav = 0.0
    e_damp = 0.0
    e_ag = 0.0
    # N_i from the tension at the node (the one normal-force call, wall_contact), in a
    # loop of its own: without the friction element's branches in it, the processor
    # overlaps the nodes' square roots (the node loop below about 4 % faster)
    for i in range(n):
        normal[i] = wall_normal_force(wall, f[i], f[i + 1], NP[NP_W, i], NP[NP_SIN, i],
                                      NP[NP_DINC, i], NP[NP_DAZI, i], NP[NP_FHEL, i],
                                      NP[NP_KHEL, i])
    for i in range(n):
        vi = v_old[i]
        wi = w_old[i]
        W = NP[NP_W, i]
        N = normal[i]
        # m_i a_i = f_{i,i+1} - f_{i-1,i} + W_i cos(a_i) - c_h v_i + F_ag
        p_ax = axial_load(NP, f, i, vi, f_ag)
        # J_i dw_i/dt = tau_{i-1,i} - tau_{i,i+1} - c_v w_i
        p_t = torsional_load(NP, tau, i, wi)
        kx_ax = 0.0
        cx_ax = 0.0
        cx_t = 0.0
        cx_tan = 0.0  # cx_t in the tangential direction, cx_t / r_c^2
        rc = NP[NP_RC, i]
        if i == ib:
            if motor:
                # - T_m on the motor housing
                p_t -= t_motor
            elif tob_slope > 0.0:
                cx_t = tob_slope
                cx_tan = cx_t / (rc * rc)
            if contact != 0.0:
                kx_ax = SP[SP_KC]
                cx_ax = SP[SP_CC]
        # the wall friction element over the step: u = r_c omega and P = torque / r_c in
        # the tangential direction, m_tan = J / r_c^2 (the one friction call of the step)
        m = NP[NP_M, i]
        m_t = NP[NP_MT, i]
        law = NP[NP_LAW, i]
        if law == FRICTION_LAW_THRESHOLD:
            # the threshold law (friction_laws): no asperity, held or sliding
            if resultant:
                ua, ut, fa, ft = threshold_2d(vi, rc * wi, p_ax, p_t / rc, m, m_t, h, N,
                                              NP[NP_MUS, i], NP[NP_MUK, i],
                                              NP[NP_LAW_SPEED, i], kx_ax, cx_ax, 0.0,
                                              cx_tan, fs, i)
            else:
                ua, ut, fa, ft = threshold_independent(vi, rc * wi, p_ax, p_t / rc, m, m_t,
                                                       h, N, NP[NP_MUS, i], NP[NP_MUK, i],
                                                       NP[NP_LAW_SPEED, i], kx_ax, cx_ax,
                                                       0.0, cx_tan, fs, i)
        else:
            # the element, sliding at mu_k or on the Stribeck curve (friction_laws)
            mu_ax, mu_tan = sliding_coefficients(resultant, law, vi, rc * wi, NP[NP_MUS, i],
                                                 NP[NP_MUK, i], NP[NP_LAW_SPEED, i],
                                                 NP[NP_LAW_EXP, i])
            if resultant:
                ua, ut, fa, ft = contact_2d(vi, rc * wi, p_ax, p_t / rc, m, m_t, h, N,
                                            NP[NP_MUS, i], mu_ax, delta0, zeta, v_b, kx_ax,
                                            cx_ax, 0.0, cx_tan, fs, i)
            else:
                ua, ut, fa, ft = contact_independent(vi, rc * wi, p_ax, p_t / rc, m, m_t, h,
                                                     N, NP[NP_MUS, i], mu_ax, mu_tan, delta0,
                                                     zeta, v_b, kx_ax, cx_ax, 0.0,
                                                     cx_tan, fs, i)
        if law != FRICTION_LAW_ELEMENT:
            # the laws' output channels read the force of the step
            fs[i, F_AX] = fa
            fs[i, F_TAN] = ft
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
    f_line_el, f_line_d = drill_line_force(SP, x_hook, v_hook, x_blk, v_blk)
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
    if SP[SP_BLOCK_MODE] == BLOCK_AUTODRILLER:
        error = autodriller_error(SP, hookload)
        if autodriller_integrating(y, n, SP, error):
            y[b + FEED_INT] += h * error
    y[b + X_ROCK] += h * rop

    store_aux(aux, wob, tob, rop, hookload, f_ag, dp, t_motor, contact, v_blk)


# the stop flag is read every STOP_CHECK_MASK + 1 steps (a power of two): a few ms
STOP_CHECK_MASK = 4095


@kernel(nogil=True)
def advance(y, fs, NP, SP, E, k0, h, n_samples, every, out, onode, aux, energy, stop,
            row0, node_every):
    """Run n_samples * every steps from step number k0, a sample every `every` steps.

    Time is (k0 + k) h from the global step count, so the result does not depend on how
    a run is cut into chunks (with t0 + k h it would, by rounding, and the stick-slip
    dynamics amplify any difference).

    energy (n_samples, N_E + 1): the cumulative work terms E and, last, the mechanical
    energy at each sample.

    row0, node_every: the along-string channels (onode) are recorded only for the
    samples whose row (row0 + s, the writer's count) is a multiple of node_every (the
    others stay zero); row0 = 0, node_every = 1 records every sample.

    stop (1,) int64: checked every STOP_CHECK_MASK + 1 steps; non-zero ends the chunk at
    once (the signal handler sets it while this runs in a worker thread), so a sample of
    millions of steps still answers SIGINT/SIGTERM within milliseconds.

    Returns (samples written, status, node): status 0 ok, 1 non-finite state (node: the
    first node found non-finite, -1 for a surface state), 2 stopped by the flag (the
    state is then part-way into the next sample; the run ends).
    """
    n = NP.shape[1]
    f = np.zeros(n + 1)
    tau = np.zeros(n + 1)
    v_old = np.zeros(n)
    w_old = np.zeros(n)
    normal = np.zeros(n)
    k = k0
    for s in range(n_samples):
        for _ in range(every):
            step(y, fs, NP, SP, E, k * h, h, f, tau, v_old, w_old, aux, normal)
            k += 1
            if (k & STOP_CHECK_MASK) == 0 and stop[0] != 0:
                return s, 2, -1
        # the agitator force at the sample time; spring forces at the sampled state
        aux[A_AG] = agitator_force_at(k * h, SP)
        sample_springs(y, NP, SP, f, tau, aux)
        record(y, fs, NP, SP, f, tau, aux, out, onode, s, (row0 + s) % node_every == 0)
        for k_e in range(E.shape[0]):
            energy[s, k_e] = E[k_e]
        energy[s, E.shape[0]] = mechanical_energy(y, NP, SP)
        for i in range(y.shape[0]):
            if not math.isfinite(y[i]):
                node = i % n if i < 4 * n else -1
                return s + 1, 1, node
    return n_samples, 0, 0
