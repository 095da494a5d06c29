"""Smooth right-hand side dy/dt of the string model, for the variable-step solver (LSODA).

MODEL.md 3.4: a variable-step solver can be used only with smoothed friction. This is
the continuous-time form of `drillsim.kernels.step` with the same state layout
(`drillsim.layout`: y[0:n] = x, [n:2n] = v, [2n:3n] = theta, [3n:4n] = omega, then the
N_EXTRA surface/bit states) and the same forces, with these differences:

* Wall friction is the smooth regularisation of the kinetic force, no asperity states:
      resultant coupling:   F = mu_k N tanh(|u| / v_s) u / |u|,   u = (v, r_c omega)
      independent coupling: F_ax = mu_k N tanh(v / v_s), F_tan = mu_k N tanh(r_c omega / v_s)
  The force on the pipe is -F (torque -F_tan r_c). v_s is the smoothing speed, by
  default the stick band SP[SP_V_B] (the solver may pass a copy of SP with a larger
  value: a larger v_s is less stiff but lets the string creep under loads below
  mu_k N). There is no static friction (mu_s only switches the contact off when it is
  0, as in `friction.contact_2d`), so this mode is exact only where everything slides
  at |u| >> v_s; a sticking contact becomes a stiff viscous damper mu_k N / v_s.
* The prescribed top drive is a known function: theta_td' = omega_td(t) and
  omega_td' = d omega_td/dt (the derivative of the smooth ramp), so the W_TD state stays
  consistent with the function (the forces use omega_td(t) itself). The induction top
  drive (`top_drive`) is the quill DOF J_td w_q' = T_drive - tau_0 with its controller
  states as ODEs (`quill_rates`); TD_TORQUE is unused (derivative 0) under control none.
* The rock face advances at the instantaneous ROP. step.py lags it by one step; here
  the loop WOB = k_c delta + c_c (v_bit - ROP - v_undulation), ROP = K_r WOB Omega_b is
  solved exactly: WOB = WOB(ROP = 0) / (1 + c_c K_r Omega_b) (the h -> 0 limit of step.py).
* The local implicit treatment of step.py (asperity, bit contact, torque slope, rotor)
  is not needed: everything is explicit in dy/dt, the stiff solver does the rest.

The forces are those of `drillsim.kernels.assembly`, `wall_contact` and `drive_law`,
the same calls as the fixed step makes; this module only builds dy/dt from them (and
closes the WOB-ROP loop of the bit, which the fixed step lags instead).

Energy accumulators. When y is longer than 4 n + N_EXTRA by N_E, the N_E trailing
entries are the cumulative work terms of `drillsim.layout` (E_TOP_DRIVE ... E_MOTOR) and
dy gets their power terms, so the solver integrates them with the state. Their sum
balances d/dt `sampling.mechanical_energy` exactly in the continuous system.
"""

from __future__ import annotations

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
from drillsim.kernels.boundaries import agitator_force_at, smooth_ramp
from drillsim.kernels.drive_law import (
    open_loop_torque,
    prescribed_quill_acceleration,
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
    MOTOR_NONE,
    TD_PRESCRIBED,
)
from drillsim.kernels.friction import SLIP
from drillsim.kernels.friction_laws import FRICTION_LAW_ELEMENT
from drillsim.kernels.jit import kernel
from drillsim.kernels.sampling import record
from drillsim.kernels.top_drive import soft_torque_cut
from drillsim.kernels.wall_contact import (
    wall_friction_smooth,
    wall_normal_force,
    wall_parameters,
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
    F_AX,
    F_TAN,
    FEED_INT,
    G_AX,
    G_TAN,
    MODE_AX,
    MODE_TAN,
    N_AUX,
    NP_MUK,
    NP_LAW,
    NP_LAW_EXP,
    NP_LAW_SPEED,
    N_E,
    N_EXTRA,
    N_FRICTION_STATES,
    N_ONODE,
    N_OUT,
    NP_AG,
    NP_CH,
    NP_COS,
    NP_CV,
    NP_DAZI,
    NP_DINC,
    NP_KHEL,
    NP_FHEL,
    NP_J,
    NP_M,
    NP_MUK,
    NP_MUS,
    NP_RC,
    NP_SIN,
    NP_W,
    SP_BIT_MODEL,
    SP_BLOCK_MODE,
    SP_C_DL,
    SP_CC,
    SP_GRAV,
    SP_J_TD,
    SP_KR,
    SP_M_HOOK,
    SP_MOTOR,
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

TRACK_TIME = 1.0e-4  # s: soft_torque low-pass tracking the string torque during the ramp


@kernel
def quill_rates(t, y, b, SP, tau0, dy):
    """Induction top drive (MODEL.md 6), continuous form of `step.top_drive_update`.

    J_td dw_q/dt = T_drive - tau_0. Fills dy of W_TD, TD_INT, TD_TORQUE, TD_TLP and
    returns T_drive (N m at the quill).
      none:        T_drive = T_q(w_q, f_s(t)) from the Kloss curve (TD_TORQUE not used)
      pi:          T_cmd = K_p e + K_i int(e), int(e)' = e unless saturated (anti-windup),
                   tau_e T_drive' = T_cmd - T_drive
      soft_torque: as pi with W_ref = W_set - cut after the ramp, cut = (tau_0 -
                   tau_lp)/Z_c limited to +-SP_TD_CUT W_set; T_f tau_lp' = tau_0 - tau_lp.
                   During the ramp step.py holds tau_lp = tau_0; here tau_lp follows
                   tau_0 with the lag TRACK_TIME (stiff, but BDF does not mind).
    The law (Kloss torque, soft-torque cut, command and its ceiling) is `drive_law`,
    shared with `step.top_drive_update`.
    """
    w = y[b + W_TD]
    n_g = SP[SP_TD_NG]
    t_lim = SP[SP_TD_TLIM]
    ramp = smooth_ramp(t, SP[SP_RAMP])
    control = SP[SP_TD_CONTROL]
    dy[b + TD_INT] = 0.0
    dy[b + TD_TORQUE] = 0.0
    dy[b + TD_TLP] = 0.0
    if control == CONTROL_NONE:
        # V/f: the supply frequency puts the synchronous speed at the set quill speed
        t_q, _slope = open_loop_torque(w, SP[SP_OMEGA_SET] * ramp, SP, n_g, t_lim)
        dy[b + W_TD] = (t_q - tau0) / SP[SP_J_TD]
        return t_q
    ref = SP[SP_OMEGA_SET] * ramp
    if control == CONTROL_SOFT_TORQUE:
        tlp = y[b + TD_TLP]
        if t < SP[SP_RAMP]:
            dy[b + TD_TLP] = (tau0 - tlp) / TRACK_TIME
        else:
            ref -= soft_torque_cut(tau0, tlp, SP[SP_TD_Z], SP[SP_TD_CUT], SP[SP_OMEGA_SET])
            dy[b + TD_TLP] = (tau0 - tlp) / SP[SP_TD_TF]
    error, t_cmd, saturated = speed_loop_command(ref, w, y[b + TD_INT], SP, n_g, t_lim)
    if saturated == 0.0:
        dy[b + TD_INT] = error
    t_drive = y[b + TD_TORQUE]
    dy[b + TD_TORQUE] = (t_cmd - t_drive) / SP[SP_TD_TAU_E]
    dy[b + W_TD] = (t_drive - tau0) / SP[SP_J_TD]
    return t_drive


@kernel
def evaluate(t, y, NP, SP, dy, f, tau, aux, g):
    """dy/dt at (t, y) in place, plus what the outputs need.

    f, tau (n+1): spring tension / torque of each segment (index n: the bit boundary,
    f[n] = -WOB, tau[n] = TOB without a motor); aux (N_AUX): instantaneous WOB, TOB, ROP,
    hookload, agitator force, motor dp and torque, contact, block speed (layout table
    AUX); g (n, 2): friction fractions (g_ax, g_tan), F = mu_k N g (0 off contact).
    """
    n = NP.shape[1]
    b = 4 * n
    grav = SP[SP_GRAV]
    motor = SP[SP_MOTOR] != MOTOR_NONE
    with_energy = dy.shape[0] >= b + N_EXTRA + N_E
    e0 = b + N_EXTRA

    # ---- surface boundaries
    x_hook = y[b + X_HOOK]
    v_hook = y[b + V_HOOK]
    x_blk = y[b + X_BLOCK]
    hookload = hookload_now(y, n, SP)
    v_blk = block_velocity(t, y, n, SP, hookload)
    prescribed = SP[SP_TD_MODEL] == TD_PRESCRIBED
    w_td = speed_set_point(t, SP) if prescribed else y[b + W_TD]

    # ---- spring forces and torques of every segment, and the power of their dampers
    p_damp = segment_springs(y, NP, x_hook, v_hook, y[b + TH_TD], w_td, f, tau)

    # ---- top drive: the prescribed quill is a known function of t; the induction
    #      quill has its own inertia, J_td w_q' = T_drive - tau_0
    if prescribed:
        t_drive = tau[0]
        dy[b + W_TD] = prescribed_quill_acceleration(t, SP)
        dy[b + TD_INT] = 0.0
        dy[b + TD_TORQUE] = 0.0
        dy[b + TD_TLP] = 0.0
    else:
        t_drive = quill_rates(t, y, b, SP, tau[0], dy)

    # ---- bit-rock interaction at the bottom node (rotor with a mud motor)
    ib = n - 1
    x_bit, v_bit, th_bit, w_bit = bit_state(y, n, SP)
    wob = 0.0
    tob = 0.0
    contact = 0.0
    rop = 0.0
    bit_model = SP[SP_BIT_MODEL]
    if bit_model == BIT_DETOURNAY:
        # depth-of-cut law: the contact damper sees the face advancing at the ROP the law
        # gives, so WOB and ROP are solved together by fixed-point iteration (the loop
        # gain c_c dROP/dWOB is ~0.05: four passes converge to ~1e-5)
        for _ in range(4):
            wob, tob, _slope, contact, rop = detournay_forces(SP, x_bit, v_bit, th_bit, w_bit,
                                                              y[b + X_ROCK], rop)
    elif bit_model != BIT_OFF_BOTTOM:
        cutting = 1.0 if bit_model == BIT_YIGIT else 0.0
        # contact force with the rock face at rest (ROP = 0) ...
        wob, tob, _slope, contact = yigit_forces(SP, x_bit, v_bit, th_bit, w_bit, y[b + X_ROCK],
                                                 0.0, cutting)
        if bit_model == BIT_YIGIT and wob > 0.0 and w_bit > 0.0:
            # ... then with the face advancing at ROP = K_r WOB Omega_b (linear in WOB):
            # WOB = WOB_0 - c_c ROP  ->  WOB = WOB_0 / (1 + c_c K_r Omega_b); TOB ~ WOB
            scale = 1.0 / (1.0 + SP[SP_CC] * SP[SP_KR] * w_bit)
            wob *= scale
            tob *= scale
            rop = linear_rop(wob, w_bit, SP[SP_KR])
    bit_boundary(SP, f, tau, n, wob, tob)

    # ---- mud motor: J_r dw_r/dt = T_m - TOB; the housing (node n-1) gets -T_m
    t_motor = 0.0
    dp = 0.0
    if motor:
        w_house = y[3 * n + ib]
        dp, t_motor, _dtm = motor_torque(SP, w_bit - w_house)
        dy[b + TH_ROTOR] = w_bit
        dy[b + W_ROTOR] = (t_motor - tob) / SP[SP_PDM_JR]
    else:
        dy[b + TH_ROTOR] = 0.0
        dy[b + W_ROTOR] = 0.0

    # ---- nodes: m a = f_{i,i+1} - f_{i-1,i} + W cos(a) - c_h v + F_ag - F_ax
    #             J w' = tau_{i-1,i} - tau_{i,i+1} - c_v w - F_tan r_c (- T_m at the housing)
    wall = wall_parameters(SP)
    f_ag = agitator_force_at(t, SP)
    p_fric = 0.0
    p_grav = 0.0
    p_ag = 0.0
    for i in range(n):
        vi = y[n + i]
        wi = y[3 * n + i]
        W = NP[NP_W, i]
        N = wall_normal_force(wall, f[i], f[i + 1], W, NP[NP_SIN, i], NP[NP_DINC, i],
                              NP[NP_DAZI, i], NP[NP_FHEL, i], NP[NP_KHEL, i])
        rc = NP[NP_RC, i]
        fa, ft, ga, gt = wall_friction_smooth(wall, vi, wi, N, rc, NP[NP_MUS, i],
                                              NP[NP_MUK, i], NP[NP_LAW, i],
                                              NP[NP_LAW_SPEED, i], NP[NP_LAW_EXP, i])
        g[i, 0] = ga
        g[i, 1] = gt
        p_ax = axial_load(NP, f, i, vi, f_ag) - fa
        p_t = torsional_load(NP, tau, i, wi) - ft * rc
        if motor and i == ib:
            p_t -= t_motor
        dy[i] = vi
        dy[n + i] = p_ax / NP[NP_M, i]
        dy[2 * n + i] = wi
        dy[3 * n + i] = p_t / NP[NP_J, i]
        p_fric += fa * vi + ft * rc * wi
        p_grav += W * NP[NP_COS, i] * vi
        p_damp += NP[NP_CH, i] * vi * vi + NP[NP_CV, i] * wi * wi
        p_ag += NP[NP_AG, i] * f_ag * vi

    # ---- hook: m_0 a_0 = -k_dl (x_0 - x_blk) - c_dl (v_0 - v_blk) + m_0 g + f_0
    m0 = SP[SP_M_HOOK]
    f_line_el, f_line_d = drill_line_force(SP, x_hook, v_hook, x_blk, v_blk)
    f_line = f_line_el + f_line_d
    dy[b + X_HOOK] = v_hook
    dy[b + V_HOOK] = (-f_line + m0 * grav + f[0]) / m0
    dy[b + TH_TD] = w_td
    dy[b + X_BLOCK] = v_blk
    if SP[SP_BLOCK_MODE] == BLOCK_AUTODRILLER:
        error = autodriller_error(SP, hookload)
        dy[b + FEED_INT] = error if autodriller_integrating(y, n, SP, error) else 0.0
    else:
        dy[b + FEED_INT] = 0.0
    dy[b + X_ROCK] = rop

    if with_energy:
        dvl = v_hook - v_blk
        p_damp += SP[SP_C_DL] * dvl * dvl
        p_grav += m0 * grav * v_hook
        # the prescribed quill does tau_0 w_td on the string; the induction motor does
        # T_drive w_q on the quill inertia (its kinetic energy is in mechanical_energy)
        dy[e0 + E_TOP_DRIVE] = t_drive * w_td
        dy[e0 + E_BLOCK] = -f_line * v_blk
        dy[e0 + E_AGITATOR] = p_ag
        dy[e0 + E_GRAVITY] = p_grav
        dy[e0 + E_FRICTION] = p_fric
        dy[e0 + E_DAMPING] = p_damp
        dy[e0 + E_BIT] = wob * v_bit + tob * w_bit
        dy[e0 + E_MOTOR] = t_motor * (w_bit - y[3 * n + ib]) if motor else 0.0
        for k in range(e0 + N_E, dy.shape[0]):
            dy[k] = 0.0

    store_aux(aux, wob, tob, rop, hookload, f_ag, dp, t_motor, contact, v_blk)


@kernel
def rhs(t, y, NP, SP, dy):
    """dy/dt in place (state layout of `drillsim.layout`, optionally + N_E energies)."""
    n = NP.shape[1]
    f = np.empty(n + 1)
    tau = np.empty(n + 1)
    aux = np.empty(N_AUX)
    g = np.empty((n, 2))
    evaluate(t, y, NP, SP, dy, f, tau, aux, g)


@kernel
def rhs_permuted(t, z, perm, NP, SP, y, dy, dz):
    """dz/dt for the permuted state z[k] = y[perm[k]] (y, dy: scratch of len(z))."""
    m = z.shape[0]
    for k in range(m):
        y[perm[k]] = z[k]
    rhs(t, y, NP, SP, dy)
    for k in range(m):
        dz[k] = dy[perm[k]]


@kernel
def banded_jacobian(t, z, dz0, perm, NP, SP, lband, uband, n_band, jac):
    """Finite-difference Jacobian of `rhs_permuted` in LAPACK packed band storage.

    jac[uband + i - j, j] = d dz_i / d z_j for i - lband <= j <= i + uband (the format of
    scipy's LSODA with lband/uband). Columns are perturbed in groups spaced by
    lband + uband + 1 (Curtis-Powell-Reid), so lband + uband + 1 evaluations suffice.
    Only the first n_band states are perturbed (the energy accumulators are never inputs
    of dz, their columns are zero). dz0 = dz(t, z).
    """
    m = z.shape[0]
    width = lband + uband + 1
    zp = z.copy()
    dz1 = np.empty(m)
    y = np.empty(m)
    dy = np.empty(m)
    step = np.empty(m)
    for r in range(width):
        for j in range(m):
            jac[r, j] = 0.0
    for group in range(width):
        if group >= n_band:
            break
        for j in range(group, n_band, width):
            # h_j = sqrt(eps) max(|z_j|, 1): the states are SI, O(1) or larger except the
            # velocities, for which h = 1.5e-8 m/s stays far below the friction smoothing
            # speed (the sharpest curvature) while the round-off eps |dz| / h stays small
            h = 1.4901161193847656e-08 * max(abs(z[j]), 1.0)
            zp[j] = z[j] + h
            step[j] = zp[j] - z[j]
        rhs_permuted(t, zp, perm, NP, SP, y, dy, dz1)
        for j in range(group, n_band, width):
            lo = j - uband
            lo = max(lo, 0)
            hi = j + lband + 1
            hi = min(hi, m)
            for i in range(lo, hi):
                jac[uband + i - j, j] = (dz1[i] - dz0[i]) / step[j]
            zp[j] = z[j]


@kernel
def outputs(t, y, NP, SP, out_col, onode_col):
    """One output sample at (t, y): out_col (N_OUT,), onode_col (N_ONODE, n).

    The channels are those of `sampling.record`, which is reused: the smooth friction is
    passed to it as a sliding contact (mode SLIP, direction g with F = mu_k N g), so
    ON_FRICTION / ON_FRICTION_TORQUE are the smooth forces and ON_STUCK is 0; the
    quill speed is omega_td(t).
    """
    n = NP.shape[1]
    m = y.shape[0]
    yy = y.copy()
    if SP[SP_TD_MODEL] == TD_PRESCRIBED:
        yy[4 * n + W_TD] = speed_set_point(t, SP)
    dy = np.empty(m)
    f = np.empty(n + 1)
    tau = np.empty(n + 1)
    aux = np.empty(N_AUX)
    g = np.empty((n, 2))
    evaluate(t, yy, NP, SP, dy, f, tau, aux, g)
    fs = np.zeros((n, N_FRICTION_STATES))
    wall = wall_parameters(SP)
    for i in range(n):
        fs[i, MODE_AX] = SLIP
        fs[i, MODE_TAN] = SLIP
        fs[i, G_AX] = g[i, 0]
        fs[i, G_TAN] = g[i, 1]
        if NP[NP_LAW, i] != FRICTION_LAW_ELEMENT:
            # the laws' output reads the force itself: F = mu_k N g
            N = wall_normal_force(wall, f[i], f[i + 1], NP[NP_W, i], NP[NP_SIN, i],
                                  NP[NP_DINC, i], NP[NP_DAZI, i], NP[NP_FHEL, i],
                                  NP[NP_KHEL, i])
            fs[i, F_AX] = NP[NP_MUK, i] * N * g[i, 0]
            fs[i, F_TAN] = NP[NP_MUK, i] * N * g[i, 1]
    out = np.empty((N_OUT, 1))
    onode = np.empty((N_ONODE, 1, n))
    record(yy, fs, NP, SP, f, tau, aux, out, onode, 0, True)
    for k in range(N_OUT):
        out_col[k] = out[k, 0]
    for k in range(N_ONODE):
        for i in range(n):
            onode_col[k, i] = onode[k, 0, i]


@kernel
def dependency_pattern(t, y, NP, SP, rel_step, nonzero):
    """Mark the nonzeros of the finite-difference Jacobian of `rhs` at (t, y).

    nonzero (m, m) bool is or-ed in place: nonzero[r, c] becomes True when perturbing y_c
    by rel_step max(|y_c|, 1) changes dy_r/dt at all (one-sided, every column).
    """
    m = y.shape[0]
    dy0 = np.empty(m)
    dy1 = np.empty(m)
    yp = y.copy()
    rhs(t, y, NP, SP, dy0)
    for c in range(m):
        yp[c] = y[c] + rel_step * max(abs(y[c]), 1.0)
        rhs(t, yp, NP, SP, dy1)
        for r in range(m):
            if dy1[r] != dy0[r]:
                nonzero[r, c] = True
        yp[c] = y[c]
