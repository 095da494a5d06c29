"""The implicit integrator for fine meshes (`simulation.integrator.method: implicit`).

Why. The fixed step (`drillsim.kernels.step`) is explicit in the string's chain springs,
so its step is bounded by the highest chain mode, h < 2/omega_max ~ L_seg / c: halving
the segment length halves the step and doubles the nodes, an N^2 cost. Here the two
chains are implicit, the cost per step is O(N) (one tridiagonal solve per chain), and
the step is chosen for accuracy (`drillsim.stability.implicit_step_choice`).

Scheme (one step t -> t + h):

* The axial chain (hook on the drill line, nodes 0..n-1) and the torsional chain
  (nodes 0..n-1 below the quill) by the trapezoidal rule (= implicit midpoint for these
  linear springs and dampers):
      m (v' - v)/h = F((x + x')/2, (v + v')/2) + (local terms),   x' = x + h (v + v')/2
  so a segment force is f = k (dx + h (dv + dv')/4) + c (dv + dv')/2: second order,
  A-stable, and it conserves the chain's energy exactly, so the energy audit (V14)
  stays a real check (backward Euler would dissipate ~ k h dv^2 / 2 per spring, more
  than the material damper on short segments, with nothing in the work terms for it).
  The mud dampers are trapezoidal too. The drill line likewise.
* The stiff local elements keep the backward-Euler treatment of `step`: the asperity
  spring-damper of each wall contact, the bit-torque slope, the motor torque's slope
  (L-stable where the stiffness is far above 1/h^2). The rock contact spring and damper
  are trapezoidal like the chain.
* Friction (switching) by a predictor-corrector split:
    1. predictor: each contact enters its node's row in the mode it starts the step in,
       as an affine force F = F0 + G u' (STICK: k_a (q + h u') + b_a u'; SLIP:
       mu N g with g frozen in the step; `predictor_friction`); one Thomas solve per
       chain gives every new velocity;
    2. corrector: each node's own element (the same calls as `step`) is run over the
       step with its neighbours at their predicted velocities: it returns the node's
       new velocity and updates its mode (breakaway, re-stick, reversal).
  Where no contact changes mode, 2. reproduces 1. to rounding (the element solves the
  same row). Where one does, the node is corrected with its neighbours frozen: a
  splitting error local to that node and that step, first order in h. The friction
  modes change once per step, as in `step`.
* Boundaries as in `step`: hookload, block velocity, autodriller from the state at t;
  the prescribed quill exactly, the induction quill explicit against the torque at t
  (drive_law); the rock face at the ROP of the previous step. The mud-motor rotor is
  one more row of the torsional system, tied to the housing by the motor torque
  linearised in the step (backward Euler in the relative speed, like `step`'s rotor,
  but implicit in the housing too). The normal forces N_i use the tensions at t.

The overall order is two for smooth motion and one at a friction switch (as the fixed
step). Energy: every work term takes the force of the step and the step-average
velocity (v + v')/2, as in `step`.
"""

from __future__ import annotations

import math

import numpy as np

from drillsim.kernels.assembly import (
    autodriller_error,
    autodriller_integrating,
    bit_boundary,
    motor_torque,
    store_aux,
)
from drillsim.kernels.boundaries import agitator_force_at
from drillsim.kernels.enums import (
    BLOCK_AUTODRILLER,
    COUPLING_RESULTANT,
    MOTOR_NONE,
)
from drillsim.kernels.friction import STICK, contact_2d, contact_independent
from drillsim.kernels.friction_laws import (
    FRICTION_LAW_ELEMENT,
    FRICTION_LAW_THRESHOLD,
    threshold_2d,
    threshold_independent,
)
from drillsim.kernels.jit import kernel
from drillsim.kernels.sampling import mechanical_energy, record, sample_springs
from drillsim.kernels.step import (
    STOP_CHECK_MASK,
    bit_rock_at_step_start,
    surface_at_step_start,
    springs_and_quill,
)
from drillsim.kernels.wall_contact import (
    sliding_coefficients,
    wall_normal_force,
    wall_parameters,
)
from drillsim.layout import (
    A_AG,
    ARMED_AX,
    ARMED_TAN,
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
    NP_AG,
    NP_CA,
    NP_CH,
    NP_COS,
    NP_CT,
    NP_CV,
    NP_DAZI,
    NP_DINC,
    NP_FHEL,
    NP_J,
    NP_KA,
    NP_KHEL,
    NP_KT,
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
    SP_BLOCK_MODE,
    SP_C_DL,
    SP_CC,
    SP_GRAV,
    SP_K_DL,
    SP_KC,
    SP_M_HOOK,
    SP_MOTOR,
    SP_PDM_JR,
    TH_ROTOR,
    TH_TD,
    V_HOOK,
    W_ROTOR,
    W_TD,
    X_BLOCK,
    X_HOOK,
    X_ROCK,
)

# rows of the scratch array `wk` (N_WORK, n + 1)
W_LO, W_DI, W_UP, W_RHS, W_SOL = 0, 1, 2, 3, 4  # axial system: hook (row 0), nodes 1..n
T_LO, T_DI, T_UP, T_RHS, T_SOL = 5, 6, 7, 8, 9  # torsional system: nodes 0..n-1
W_PE, W_PT = 10, 11  # explicit axial force (N) and torque (N m) of each node
W_AA, W_AT = 12, 13  # chain conductances a_j = h k_j / 4 + c_j / 2 of each segment
W_FE, W_TE = 14, 15  # explicit part of each segment's trapezoidal force / torque
W_N = 16  # wall normal force of each node (N), from the tensions at t
N_WORK = 17

# a held contact of the threshold law enters the predictor as a damper to the wall of
# HELD_DAMPING m / h (its velocity then ~0, as the law holds it); the corrector applies
# the law itself
HELD_DAMPING = 1.0e3


@kernel(inline=True)
def forward_row(lo, di, up, rhs, i):
    """Row i > 0 of the Thomas forward sweep, in place:
    c'_i = up_i / (di_i - lo_i c'_{i-1}) ; d'_i = (rhs_i - lo_i d'_{i-1}) / (same)."""
    den = di[i] - lo[i] * up[i - 1]
    up[i] = up[i] / den
    rhs[i] = (rhs[i] - lo[i] * rhs[i - 1]) / den


@kernel(inline=True)
def first_row(di, up, rhs):
    """Row 0 of the forward sweep: c'_0 = up_0 / di_0 ; d'_0 = rhs_0 / di_0."""
    up[0] = up[0] / di[0]
    rhs[0] = rhs[0] / di[0]


@kernel
def thomas(lo, di, up, rhs, sol, m):
    """Solve the tridiagonal system lo_i s_{i-1} + di_i s_i + up_i s_{i+1} = rhs_i,
    i = 0..m-1, into sol (Thomas algorithm, O(m); up and rhs are overwritten). The
    rows here are diagonally dominant (m/h + sum of conductances > |lo| + |up|), so no
    pivoting is needed."""
    first_row(di, up, rhs)
    for i in range(1, m):
        forward_row(lo, di, up, rhs, i)
    sol[m - 1] = rhs[m - 1]
    for i in range(m - 2, -1, -1):
        # s_i = d'_i - c'_i s_{i+1}
        sol[i] = rhs[i] - up[i] * sol[i + 1]


@kernel
def thomas_pair(lo, di, up, rhs, sol, m, tlo, tdi, tup, trhs, tsol, mt):
    """`thomas` on two independent systems (sizes m and mt) in the same loops, row by
    row, so that the processor overlaps their dependency chains (each forward row waits
    for a division of the row before): each system's arithmetic is exactly `thomas`'s,
    the time of a step's two solves about that of one."""
    first_row(di, up, rhs)
    first_row(tdi, tup, trhs)
    common = min(m, mt)
    for i in range(1, common):
        forward_row(lo, di, up, rhs, i)
        forward_row(tlo, tdi, tup, trhs, i)
    for i in range(common, m):
        forward_row(lo, di, up, rhs, i)
    for i in range(common, mt):
        forward_row(tlo, tdi, tup, trhs, i)
    # back substitution, s_i = d'_i - c'_i s_{i+1}: the rows beyond the common ones first
    sol[m - 1] = rhs[m - 1]
    tsol[mt - 1] = trhs[mt - 1]
    for i in range(m - 2, common - 2, -1):
        sol[i] = rhs[i] - up[i] * sol[i + 1]
    for i in range(mt - 2, common - 2, -1):
        tsol[i] = trhs[i] - tup[i] * tsol[i + 1]
    for i in range(common - 2, -1, -1):
        sol[i] = rhs[i] - up[i] * sol[i + 1]
        tsol[i] = trhs[i] - tup[i] * tsol[i + 1]


@kernel(inline=True)
def predictor_friction(resultant, law, u_ax, u_tan, m_ax, m_tan, h, N, mu_s, mu_k, v_law,
                       delta, delta0, zeta, fs, i):
    """The wall friction of node i in the mode it starts the step in, as an affine
    function of the new sliding velocities: F_ax = F0_ax + G_ax u_ax', F_tan = F0_tan +
    G_tan u_tan' (N; G in N s/m). Returns (G_ax, F0_ax, G_tan, F0_tan). The element's own
    rules (friction.contact_2d / contact_1d) in their current mode; the corrector then
    runs the element itself. Inline: a called kernel with the array fs would cost a
    reference-count update per node (wall_contact's note)."""
    if N <= 0.0 or mu_s <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    if law == FRICTION_LAW_THRESHOLD:
        held_ax = fs[i, MODE_AX] == STICK
        held_tan = held_ax if resultant else fs[i, MODE_TAN] == STICK
        g_ax = 0.0
        f_ax = fs[i, F_AX]
        g_tan = 0.0
        f_tan = fs[i, F_TAN]
        if held_ax:
            g_ax = HELD_DAMPING * m_ax / h
            f_ax = 0.0
        if held_tan:
            g_tan = HELD_DAMPING * m_tan / h
            f_tan = 0.0
        return g_ax, f_ax, g_tan, f_tan
    mu_ax, mu_tan = sliding_coefficients(resultant, law, u_ax, u_tan, mu_s, mu_k, v_law,
                                         delta)
    # k_a = mu_s N / delta0 ; b_a = 2 zeta sqrt(k_a m)
    k_a = mu_s * N / delta0
    if resultant:
        if fs[i, MODE_AX] == STICK:
            # F = k_a (q + h u') + b_a u'
            b_ax = 2.0 * zeta * math.sqrt(k_a * m_ax)
            b_tan = 2.0 * zeta * math.sqrt(k_a * m_tan)
            return b_ax + h * k_a, k_a * fs[i, Q_AX], b_tan + h * k_a, k_a * fs[i, Q_TAN]
        ga = fs[i, G_AX]
        gt = fs[i, G_TAN]
        speed = math.sqrt(u_ax * u_ax + u_tan * u_tan)
        if fs[i, ARMED_AX] != 0.0 and speed > 0.0:
            # g = u / |u|
            ga = u_ax / speed
            gt = u_tan / speed
        # F = mu_k N g
        return 0.0, mu_ax * N * ga, 0.0, mu_tan * N * gt
    # independent: one 1-D element per direction (friction.contact_1d)
    g_ax, f_ax = predictor_1d(fs[i, MODE_AX], fs[i, Q_AX], fs[i, G_AX], fs[i, ARMED_AX],
                              u_ax, m_ax, mu_ax, k_a, N, zeta, h)
    g_tan, f_tan = predictor_1d(fs[i, MODE_TAN], fs[i, Q_TAN], fs[i, G_TAN],
                                fs[i, ARMED_TAN], u_tan, m_tan, mu_tan, k_a, N, zeta, h)
    return g_ax, f_ax, g_tan, f_tan


@kernel(inline=True)
def predictor_1d(mode, q, g_last, armed, u, m, mu, k_a, N, zeta, h):
    """One direction of the independent element (friction.contact_1d) in its current
    mode as an affine function of the new velocity, F = F0 + G u': (G, F0). Numbers in,
    not the state array (wall_contact's note)."""
    if mode == STICK:
        # F = k_a (q + h u') + b_a u',  b_a = 2 zeta sqrt(k_a m)
        b = 2.0 * zeta * math.sqrt(k_a * m)
        return b + h * k_a, k_a * q
    g = g_last
    if armed != 0.0 and u != 0.0:
        g = 1.0 if u > 0.0 else -1.0
    # F = mu_k N g
    return 0.0, mu * N * g


@kernel(inline=True)
def bit_row_terms(i, ib, motor, tob_slope, contact, kc, cc):
    """The implicit terms of node i's rows from the bit (zero off the bit node):
    (k_c / 4 on the axial position, c_c / 2 on the axial velocity, the TOB slope on the
    torsional one without a motor). The rock contact is trapezoidal like the chain:
    k_c (p + p')/2 + c_c (v + v')/2 = WOB + k_c h v / 4 + (k_c / 4) h v' + (c_c / 2)(v' - v)."""
    kx_ax = 0.0
    cx_ax = 0.0
    cx_t = 0.0
    if i == ib:
        if not motor and tob_slope > 0.0:
            cx_t = tob_slope
        if contact != 0.0:
            kx_ax = 0.25 * kc
            cx_ax = 0.5 * cc
    return kx_ax, cx_ax, cx_t


@kernel
def implicit_step(y, fs, NP, SP, E, t, h, f, tau, v_old, w_old, aux, wk):
    """Advance y (and the friction states fs) from t to t + h, in place (module doc).

    f, tau (n+1), v_old, w_old (n): scratch as in `step.step`; wk (N_WORK, n+1): the
    rows of the two tridiagonal systems and the per-node explicit loads.
    """
    n = NP.shape[1]
    b = 4 * n
    g = SP[SP_GRAV]
    motor = SP[SP_MOTOR] != MOTOR_NONE

    # ---- surface boundaries at the start of the step (as `step`)
    x_hook, v_hook, x_blk, hookload, v_blk, prescribed, w_td, w_td_new = \
        surface_at_step_start(t, h, y, n, b, SP)

    # ---- spring forces at t: the normal forces, the bit boundary, the induction quill
    #      (against the string torque at t, explicit, as `step`)
    w_td_new, t_drive = springs_and_quill(t, h, y, NP, SP, n, b, x_hook, v_hook, w_td,
                                          w_td_new, prescribed, f, tau, v_old, w_old)

    # ---- bit-rock interaction (as `step`)
    ib = n - 1
    x_bit, v_bit, th_bit, w_bit, wob, tob, tob_slope, contact, rop = \
        bit_rock_at_step_start(y, n, b, SP, aux)
    bit_boundary(SP, f, tau, n, wob, tob)

    # ---- mud motor: the rotor (+ bit) joins the torsional system as row n, tied to the
    #      housing (node n-1) by the motor torque linearised in the step:
    #      T = T_m + c_m ((w_h' - w_h) - (w_r' - w_r)),  c_m = -dT_m/dw_rel >= 0
    #      (with the housing explicit, as in `step`, a short bottom segment's small
    #      inertia against c_m goes unstable at the accuracy step)
    t_motor = 0.0
    dp = 0.0
    c_m = 0.0
    slope_r = 0.0
    w_house = 0.0
    if motor:
        w_house = y[3 * n + ib]
        w_rel = w_bit - w_house
        dp, t_motor, dtm = motor_torque(SP, w_rel)
        c_m = -dtm if dtm < 0.0 else 0.0
        slope_r = tob_slope if tob_slope > 0.0 else 0.0

    # ---- the trapezoidal chain forces: f_j = fe_j + a_j dv_j' with
    #      a_j = h k_j / 4 + c_j / 2,  fe_j = k_j dx_j + a_j dv_j
    aa = wk[W_AA]
    at = wk[W_AT]
    fe = wk[W_FE]
    te = wk[W_TE]
    x_up = x_hook
    v_up = v_hook
    th_up = y[b + TH_TD]
    w_up = w_td
    for j in range(n):
        aa[j] = 0.25 * h * NP[NP_KA, j] + 0.5 * NP[NP_CA, j]
        at[j] = 0.25 * h * NP[NP_KT, j] + 0.5 * NP[NP_CT, j]
        xj = y[j]
        thj = y[2 * n + j]
        # fe_j = k_j (x_j - x_{j-1}) + a_j (v_j - v_{j-1})
        fe[j] = NP[NP_KA, j] * (xj - x_up) + aa[j] * (v_old[j] - v_up)
        # te_j = k_t,j (theta_{j-1} - theta_j) + a_t,j (omega_{j-1} - omega_j)
        te[j] = NP[NP_KT, j] * (th_up - thj) + at[j] * (w_up - w_old[j])
        x_up = xj
        v_up = v_old[j]
        th_up = thj
        w_up = w_old[j]
    # the bit closes the chains explicitly (the contact's implicit part is local)
    aa[n] = 0.0
    at[n] = 0.0
    fe[n] = f[n]
    te[n] = tau[n]
    n_t = n
    if motor:
        # the motor as the "segment" from the housing to the rotor:
        # T = te_n + c_m (w_h' - w_r'),  te_n = T_m + c_m (w_r - w_h)
        at[n] = c_m
        te[n] = t_motor + c_m * (w_bit - w_house)
        n_t = n + 1

    # ---- predictor rows: node i is row i+1 of the axial system (the hook is row 0)
    wall = wall_parameters(SP)
    coupling, _nf_avg, v_b, delta0, zeta, _buckling = wall
    resultant = coupling == COUPLING_RESULTANT
    # the agitator force at mid-step, t + h/2 (second order with the trapezoidal chains)
    f_ag = agitator_force_at(t + 0.5 * h, SP)
    lo = wk[W_LO]
    di = wk[W_DI]
    up = wk[W_UP]
    rhs = wk[W_RHS]
    sol = wk[W_SOL]
    tlo = wk[T_LO]
    tdi = wk[T_DI]
    tup = wk[T_UP]
    trhs = wk[T_RHS]
    tsol = wk[T_SOL]
    pe = wk[W_PE]
    pt = wk[W_PT]
    kc = SP[SP_KC]
    cc = SP[SP_CC]
    # the wall normal forces in a loop of their own (as `step`: the processor overlaps
    # the nodes' square roots without the friction branches around them)
    normal = wk[W_N]
    for i in range(n):
        normal[i] = wall_normal_force(wall, f[i], f[i + 1], NP[NP_W, i], NP[NP_SIN, i],
                                      NP[NP_DINC, i], NP[NP_DAZI, i], NP[NP_FHEL, i],
                                      NP[NP_KHEL, i])
    for i in range(n):
        vi = v_old[i]
        wi = w_old[i]
        W = NP[NP_W, i]
        N = normal[i]
        # explicit load: fe_{i+1} - fe_i + W cos(a) + F_ag - c_h v / 2
        pe[i] = (fe[i + 1] - fe[i] + W * NP[NP_COS, i] + NP[NP_AG, i] * f_ag
                 - 0.5 * NP[NP_CH, i] * vi)
        # te_i - te_{i+1} - c_v w / 2 (+ a_t,0 w_q' at the quill)
        ptor = te[i] - te[i + 1] - 0.5 * NP[NP_CV, i] * wi
        if i == 0:
            ptor += at[0] * w_td_new
        kx_ax, cx_ax, cx_t = bit_row_terms(i, ib, motor, tob_slope, contact, kc, cc)
        if kx_ax != 0.0:  # the rock contact's k_c h v / 4 (bit_row_terms): a load
            pe[i] -= kx_ax * h * vi
        pt[i] = ptor
        m = NP[NP_M, i]
        J = NP[NP_J, i]
        rc = NP[NP_RC, i]
        m_t = J / (rc * rc)
        g_ax, f_ax, g_tan, f_tan = predictor_friction(resultant, NP[NP_LAW, i], vi, rc * wi,
                                                      m, m_t, h, N, NP[NP_MUS, i],
                                                      NP[NP_MUK, i], NP[NP_LAW_SPEED, i],
                                                      NP[NP_LAW_EXP, i], delta0, zeta, fs, i)
        # (m/h + a_i + a_{i+1} + c_h/2 + c_x + h k_x + G) v_i' - a_i v_{i-1}' - a_{i+1} v_{i+1}'
        #     = m v_i / h + P_i + c_x v_i - F0
        r = i + 1
        di[r] = (m / h + aa[i] + aa[i + 1] + 0.5 * NP[NP_CH, i] + cx_ax + h * kx_ax + g_ax)
        lo[r] = -aa[i]
        up[r] = -aa[i + 1]
        rhs[r] = m * vi / h + pe[i] + cx_ax * vi - f_ax
        # torsion in rad/s: the tangential element terms times r_c (force) and r_c^2 (G)
        tdi[i] = (J / h + at[i] + at[i + 1] + 0.5 * NP[NP_CV, i] + cx_t + rc * rc * g_tan)
        tlo[i] = -at[i] if i > 0 else 0.0
        tup[i] = -at[i + 1]
        trhs[i] = J * wi / h + ptor + cx_t * wi - rc * f_tan
    # hook: m_0 (v_0' - v_0)/h = -F_line + m_0 g + f_0, both trapezoidal:
    # F_line = k_dl (dx_l + h (v_0 + v_0')/4 - h v_blk / 2) + c_dl ((v_0 + v_0')/2 - v_blk)
    m0 = SP[SP_M_HOOK]
    k_dl = SP[SP_K_DL]
    c_dl = SP[SP_C_DL]
    a_dl = 0.25 * h * k_dl + 0.5 * c_dl
    fl_e = (k_dl * (x_hook - x_blk + 0.25 * h * v_hook - 0.5 * h * v_blk)
            + c_dl * (0.5 * v_hook - v_blk))
    lo[0] = 0.0
    di[0] = m0 / h + a_dl + aa[0]
    up[0] = -aa[0]
    rhs[0] = m0 * v_hook / h - fl_e + m0 * g + fe[0]
    if motor:
        # rotor: J_r (w_r' - w_r)/h = te_n + c_m (w_h' - w_r') - TOB - S (w_r' - w_r)
        j_r = SP[SP_PDM_JR]
        tlo[n] = -c_m
        tdi[n] = j_r / h + c_m + slope_r
        tup[n] = 0.0
        trhs[n] = j_r * w_bit / h + te[n] - tob + slope_r * w_bit
    # the axial and the torsional system, solved together (thomas_pair)
    thomas_pair(lo, di, up, rhs, sol, n + 1, tlo, tdi, tup, trhs, tsol, n_t)
    v_hook_new = sol[0]

    # ---- corrector: each node's element over the step, neighbours at their predicted
    #      velocities; its row written in the element's form
    #      m (u' - u)/h = P - F(u') - k_x h u' - c_x (u' - u)
    e_fric = 0.0
    e_grav = 0.0
    e_damp = 0.0
    e_ag = 0.0
    # the segment above node i at t and t + h, for the material dampers
    v_up_o = v_hook
    v_up_n = v_hook_new
    w_up_o = w_td
    w_up_n = w_td_new
    for i in range(n):
        vi = v_old[i]
        wi = w_old[i]
        N = wk[W_N, i]
        W = NP[NP_W, i]
        a_below = aa[i + 1]
        at_below = at[i + 1]
        v_below = sol[i + 2] if i + 1 < n else 0.0
        w_above = tsol[i - 1] if i > 0 else 0.0
        w_below = tsol[i + 1] if i + 1 < n_t else 0.0
        # A = a_i + a_{i+1} + c_h / 2: the implicit chain terms on the node's own velocity
        A = aa[i] + a_below + 0.5 * NP[NP_CH, i]
        At = at[i] + at_below + 0.5 * NP[NP_CV, i]
        # P = P_i + a_i v_{i-1}' + a_{i+1} v_{i+1}' - A v_i
        p_ax = pe[i] + aa[i] * sol[i] + a_below * v_below - A * vi
        p_t = pt[i] + (at[i] * w_above if i > 0 else 0.0) + at_below * w_below - At * wi
        kx_ax, cx_ax, cx_t = bit_row_terms(i, ib, motor, tob_slope, contact, kc, cc)
        rc = NP[NP_RC, i]
        m = NP[NP_M, i]
        m_t = NP[NP_J, i] / (rc * rc)
        cxa = A + cx_ax
        cxt = (At + cx_t) / (rc * rc)
        law = NP[NP_LAW, i]
        if law == FRICTION_LAW_THRESHOLD:
            if resultant:
                ua, ut, fa, ft = threshold_2d(vi, rc * wi, p_ax, p_t / rc, m, m_t, h, N,
                                              NP[NP_MUS, i], NP[NP_MUK, i],
                                              NP[NP_LAW_SPEED, i], kx_ax, cxa, 0.0, cxt, fs, i)
            else:
                ua, ut, fa, ft = threshold_independent(vi, rc * wi, p_ax, p_t / rc, m, m_t,
                                                       h, N, NP[NP_MUS, i], NP[NP_MUK, i],
                                                       NP[NP_LAW_SPEED, i], kx_ax, cxa,
                                                       0.0, cxt, fs, i)
        else:
            mu_ax, mu_tan = sliding_coefficients(resultant, law, vi, rc * wi, NP[NP_MUS, i],
                                                 NP[NP_MUK, i], NP[NP_LAW_SPEED, i],
                                                 NP[NP_LAW_EXP, i])
            if resultant:
                ua, ut, fa, ft = contact_2d(vi, rc * wi, p_ax, p_t / rc, m, m_t, h, N,
                                            NP[NP_MUS, i], mu_ax, delta0, zeta, v_b, kx_ax,
                                            cxa, 0.0, cxt, fs, i)
            else:
                ua, ut, fa, ft = contact_independent(vi, rc * wi, p_ax, p_t / rc, m, m_t, h,
                                                     N, NP[NP_MUS, i], mu_ax, mu_tan, delta0,
                                                     zeta, v_b, kx_ax, cxa, 0.0, cxt, fs, i)
        if law != FRICTION_LAW_ELEMENT:
            fs[i, F_AX] = fa
            fs[i, F_TAN] = ft
        wn = ut / rc
        y[n + i] = ua
        y[3 * n + i] = wn
        va = 0.5 * (vi + ua)
        wa = 0.5 * (wi + wn)
        e_fric += h * (fa * va + ft * rc * wa)
        e_grav += h * W * NP[NP_COS, i] * va
        # mud dampers at the step-average velocity: c_h (v + v')/2, c_v (w + w')/2
        e_damp += h * (NP[NP_CH, i] * va * va + NP[NP_CV, i] * wa * wa)
        e_ag += h * NP[NP_AG, i] * f_ag * va
        if i == ib:
            wob_eff = wob + kx_ax * h * (vi + ua) + cx_ax * (ua - vi)
            tob_eff = tob + cx_t * (wn - wi)
            E[E_BIT] += h * wob_eff * va
            if not motor:
                E[E_BIT] += h * tob_eff * wa
            wob = wob_eff
            if not motor:
                tob = tob_eff
        # material dampers of segment i: c_m ((dv + dv')/2)^2
        dv = 0.5 * ((vi - v_up_o) + (ua - v_up_n))
        dw = 0.5 * ((w_up_o - wi) + (w_up_n - wn))
        e_damp += h * (NP[NP_CA, i] * dv * dv + NP[NP_CT, i] * dw * dw)
        v_up_o = vi
        v_up_n = ua
        w_up_o = wi
        w_up_n = wn
        # positions: x' = x + h (v + v')/2
        y[i] += 0.5 * h * (vi + ua)
        y[2 * n + i] += 0.5 * h * (wi + wn)

    if motor:
        w_r_new = tsol[n]
        w_h_new = y[3 * n + ib]
        t_eff = te[n] + c_m * (w_h_new - w_r_new)
        tob_eff = tob + slope_r * (w_r_new - w_bit)
        w_avg = 0.5 * (w_bit + w_r_new)
        # motor power T (w_r - w_h) at the step averages; TOB on the rotor
        E[E_MOTOR] += h * t_eff * (w_avg - 0.5 * (w_house + w_h_new))
        E[E_BIT] += h * tob_eff * w_avg
        y[b + W_ROTOR] = w_r_new
        y[b + TH_ROTOR] = th_bit + h * w_avg
        t_motor = t_eff
        tob = tob_eff

    # ---- hook and drill line over the step
    vh_avg = 0.5 * (v_hook + v_hook_new)
    f_line_el = k_dl * (x_hook - x_blk + 0.5 * h * vh_avg - 0.5 * h * v_blk)
    f_line_d = c_dl * (vh_avg - v_blk)
    e_grav += h * m0 * g * vh_avg
    E[E_BLOCK] += -h * (f_line_el + f_line_d) * v_blk
    e_damp += h * f_line_d * (vh_avg - v_blk)

    if prescribed:
        # the quill does tau_0 w_q on the string, tau_0 = te_0 + a_t,0 (w_q' - w_0')
        t_drive = te[0] + at[0] * (w_td_new - y[3 * n])
    E[E_TOP_DRIVE] += h * t_drive * 0.5 * (w_td + w_td_new)
    E[E_FRICTION] += e_fric
    E[E_GRAVITY] += e_grav
    E[E_DAMPING] += e_damp
    E[E_AGITATOR] += e_ag

    # ---- surface positions
    y[b + V_HOOK] = v_hook_new
    y[b + X_HOOK] = x_hook + h * vh_avg
    y[b + TH_TD] += 0.5 * h * (w_td + w_td_new)
    y[b + W_TD] = w_td_new
    y[b + X_BLOCK] = x_blk + h * v_blk
    if SP[SP_BLOCK_MODE] == BLOCK_AUTODRILLER:
        error = autodriller_error(SP, hookload)
        if autodriller_integrating(y, n, SP, error):
            y[b + FEED_INT] += h * error
    y[b + X_ROCK] += h * rop

    store_aux(aux, wob, tob, rop, hookload, f_ag, dp, t_motor, contact, v_blk)


@kernel(nogil=True)
def advance_implicit(y, fs, NP, SP, E, k0, h, n_samples, every, out, onode, aux, energy,
                     stop, row0, node_every):
    """`step.advance` with `implicit_step`: n_samples * every steps from step k0, a sample
    every `every` steps; same outputs, status codes and stop flag."""
    n = NP.shape[1]
    f = np.zeros(n + 1)
    tau = np.zeros(n + 1)
    v_old = np.zeros(n)
    w_old = np.zeros(n)
    wk = np.zeros((N_WORK, n + 1))
    k = k0
    for s in range(n_samples):
        for _ in range(every):
            implicit_step(y, fs, NP, SP, E, k * h, h, f, tau, v_old, w_old, aux, wk)
            k += 1
            if (k & STOP_CHECK_MASK) == 0 and stop[0] != 0:
                return s, 2, -1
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
