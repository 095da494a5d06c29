"""Small jitted single-node harnesses around drillsim.kernels.friction (MODEL.md 11, V1/V2/V8/V9).

Every harness uses the time stepping the element is designed for: per step
P = (other forces at step start), u = v - V_wall, (u', F) = contact(...), v = u' + V_wall,
x += h v (symplectic Euler). Mode transitions are detected by comparing the mode flag of
the friction state before and after each call.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from drillsim.kernels.friction import (
    ARMED_AX,
    G_AX,
    MODE_AX,
    Q_AX,
    contact_1d,
    contact_2d,
    contact_independent,
)

MAX_EVENTS = 256

# Plain @njit on purpose (no cache=True): a cached harness embeds the compiled friction
# kernels, and numba does not invalidate that cache when drillsim/kernels/friction.py
# changes, so a cached harness would go on testing a stale kernel.

# channel selectors for belt_run
CH_1D = 0  # contact_1d
CH_2D_AX = 1  # contact_2d, axial channel (u_tan = 0)
CH_2D_TAN = 2  # contact_2d, tangential channel (u_ax = 0)


@njit
def belt_run(channel, delta0, h, T, m, k, mu_s, mu_k, V, N, zeta, v_b, no_armed_rule=False,
             x_level=0.0):
    """V1: mass m tied to ground by spring k, sitting on a belt moving at V.

    Starts at x = 0 moving with the belt (stuck, q = 0). no_armed_rule=True (1-D channel
    only) emulates an element without the `armed` rule by setting the flag right at
    breakaway, so that re-stick is allowed while |u| is still inside the stick band.
    Returns (t_break, x_break, t_restick, x_restick, n_break, n_restick, fmax, fmin,
    xabs_max, ok, t_cross, n_cross): event times (end of the step in which the mode changed)
    and positions, the times at which x falls through x_level (linear interpolation; a
    mode-independent cycle marker),
    the extremes of the spring force k x after the first breakaway, the largest |x| seen and
    ok = False if anything became non-finite.
    """
    fs = np.zeros((1, 8))
    t_break = np.zeros(MAX_EVENTS)
    t_restick = np.zeros(MAX_EVENTS)
    x_restick = np.zeros(MAX_EVENTS)
    x_break = np.zeros(MAX_EVENTS)
    t_cross = np.zeros(MAX_EVENTS)
    nc = 0
    nb = 0
    nr = 0
    x = 0.0
    v = V
    fmax = -1e300
    fmin = 1e300
    xabs_max = 0.0
    ok = True
    nsteps = int(round(T / h))
    imode = MODE_AX  # contact_1d here and contact_2d both keep their mode in MODE_AX
    for s in range(nsteps):
        P = -k * x
        u = v - V
        mode0 = fs[0, imode]
        if channel == CH_1D:
            u2, F = contact_1d(u, P, m, h, N, mu_s, mu_k, delta0, zeta, v_b, 0.0, 0.0,
                               fs, 0, Q_AX, MODE_AX, ARMED_AX, G_AX)
        elif channel == CH_2D_AX:
            u2, ut, F, Ft = contact_2d(u, 0.0, P, 0.0, m, m, h, N, mu_s, mu_k, delta0, zeta,
                                       v_b, 0.0, 0.0, 0.0, 0.0, fs, 0)
        else:
            ua, u2, Fa, F = contact_2d(0.0, u, 0.0, P, m, m, h, N, mu_s, mu_k, delta0, zeta,
                                       v_b, 0.0, 0.0, 0.0, 0.0, fs, 0)
        v = u2 + V
        x_old = x
        x += h * v
        t = (s + 1) * h
        if x_old > x_level >= x:
            if nc < MAX_EVENTS:
                t_cross[nc] = t - h * (x_level - x) / (x_old - x)
            nc += 1
        mode1 = fs[0, imode]
        if no_armed_rule and mode1 == 1.0:
            fs[0, ARMED_AX] = 1.0
        if mode0 == 0.0 and mode1 == 1.0:
            if nb < MAX_EVENTS:
                t_break[nb] = t
                x_break[nb] = x
            nb += 1
        elif mode0 == 1.0 and mode1 == 0.0:
            if nr < MAX_EVENTS:
                t_restick[nr] = t
                x_restick[nr] = x
            nr += 1
        if nb > 0:
            fk = k * x
            if fk > fmax:
                fmax = fk
            if fk < fmin:
                fmin = fk
        if abs(x) > xabs_max:
            xabs_max = abs(x)
        if not (math.isfinite(x) and math.isfinite(v)):
            ok = False
            break
    return (t_break, x_break, t_restick, x_restick, nb, nr, fmax, fmin, xabs_max, ok,
            t_cross, nc)


@njit
def ramp_push(delta0, h, T, m, N, mu_s, mu_k, rho_F, F_hold, zeta, v_b, t_sample):
    """V2: block on a fixed surface pushed by P = min(rho_F t, F_hold).

    Returns (t_break, x_break, v_at_samples, x_hist_end, v_hist_end, x_max):
    t_break = -1 if it never broke away; v_at_samples[i] = v at t_sample[i] (nearest step
    end); x_hist_end / v_hist_end hold x and v at the end of each of the last 1e5 steps
    (or fewer if the run is shorter); x_max is the largest x seen.
    """
    fs = np.zeros((1, 8))
    x = 0.0
    v = 0.0
    nsteps = int(round(T / h))
    t_break = -1.0
    x_break = 0.0
    ns = t_sample.shape[0]
    v_s = np.full(ns, np.nan)
    idx_s = np.empty(ns, dtype=np.int64)
    for i in range(ns):
        idx_s[i] = int(round(t_sample[i] / h)) - 1
    ntail = min(100000, nsteps)
    x_tail = np.zeros(ntail)
    v_tail = np.zeros(ntail)
    x_max = 0.0
    for s in range(nsteps):
        t0 = s * h
        P = min(rho_F * t0, F_hold)
        mode0 = fs[0, MODE_AX]
        u2, F = contact_1d(v, P, m, h, N, mu_s, mu_k, delta0, zeta, v_b, 0.0, 0.0,
                           fs, 0, Q_AX, MODE_AX, ARMED_AX, G_AX)
        v = u2
        x += h * v
        if mode0 == 0.0 and fs[0, MODE_AX] == 1.0 and t_break < 0.0:
            t_break = (s + 1) * h
            x_break = x
        for i in range(ns):
            if idx_s[i] == s:
                v_s[i] = v
        if s >= nsteps - ntail:
            x_tail[s - (nsteps - ntail)] = x
            v_tail[s - (nsteps - ntail)] = v
        if x > x_max:
            x_max = x
    return t_break, x_break, v_s, x_tail, v_tail, x_max


@njit
def torsional_run(delta0, h, T, J, k_t, r_c, Omega, N, mu_s, mu_k, zeta, v_b, m_ax):
    """V8: BHA inertia J on a fixed wall, driven through a torsional spring k_t by a top
    drive turning at Omega (pure rotation through the tangential channel of contact_2d:
    u_tan = r_c w, m_tan = J / r_c^2, P_tan = spring torque / r_c).

    Starts at rest, untwisted. Returns (t_break, t_restick, nb, nr, tmax, tmin, qax_max):
    event times, the extremes of the spring torque after the first breakaway and the
    largest |q_ax| seen (must stay 0: no axial motion).
    """
    fs = np.zeros((1, 8))
    t_break = np.zeros(MAX_EVENTS)
    t_restick = np.zeros(MAX_EVENTS)
    nb = 0
    nr = 0
    th = 0.0
    w = 0.0
    m_tan = J / (r_c * r_c)
    tmax = -1e300
    tmin = 1e300
    qax_max = 0.0
    nsteps = int(round(T / h))
    for s in range(nsteps):
        t0 = s * h
        torque = k_t * (Omega * t0 - th)
        mode0 = fs[0, MODE_AX]
        ua, ut, Fa, Ft = contact_2d(0.0, r_c * w, 0.0, torque / r_c, m_ax, m_tan, h, N,
                                    mu_s, mu_k, delta0, zeta, v_b, 0.0, 0.0, 0.0, 0.0, fs, 0)
        w = ut / r_c
        th += h * w
        t = (s + 1) * h
        mode1 = fs[0, MODE_AX]
        if mode0 == 0.0 and mode1 == 1.0:
            if nb < MAX_EVENTS:
                t_break[nb] = t
            nb += 1
        elif mode0 == 1.0 and mode1 == 0.0:
            if nr < MAX_EVENTS:
                t_restick[nr] = t
            nr += 1
        if nb > 0:
            tq = k_t * (Omega * t - th)
            if tq > tmax:
                tmax = tq
            if tq < tmin:
                tmin = tq
        if abs(fs[0, Q_AX]) > qax_max:
            qax_max = abs(fs[0, Q_AX])
    return t_break, t_restick, nb, nr, tmax, tmin, qax_max


@njit
def driven_rotating_slide(coupling, delta0, h, T, t_avg, m, J, r_c, v_d, Omega, N, mu_s,
                          mu_k, zeta, v_b, w_d):
    """V9: one node on a wall, pulled axially at v_d and rotated at Omega through stiff,
    critically damped drive couplings (natural frequency w_d) whose explicit forces are in
    P and whose stiffness/damping are also handed to the element as implicit kx, cx.

    coupling: 0 resultant (contact_2d), 1 independent (contact_independent).
    Returns (mean F_ax, mean F_tan, min v, max v, min w, max w) over t >= t_avg.
    """
    fs = np.zeros((1, 8))
    m_tan = J / (r_c * r_c)
    kx_ax = m * w_d * w_d
    cx_ax = 2.0 * m * w_d
    kx_tan = m_tan * w_d * w_d
    cx_tan = 2.0 * m_tan * w_d
    x = 0.0
    v = 0.0
    th = 0.0
    w = 0.0
    nsteps = int(round(T / h))
    s_fa = 0.0
    s_ft = 0.0
    n = 0
    vmin = 1e300
    vmax = -1e300
    wmin = 1e300
    wmax = -1e300
    for s in range(nsteps):
        t0 = s * h
        P_ax = kx_ax * (v_d * t0 - x) + cx_ax * (v_d - v)
        P_tan = kx_tan * r_c * (Omega * t0 - th) + cx_tan * (r_c * Omega - r_c * w)
        if coupling == 0:
            ua, ut, Fa, Ft = contact_2d(v, r_c * w, P_ax, P_tan, m, m_tan, h, N, mu_s, mu_k,
                                        delta0, zeta, v_b, kx_ax, cx_ax, kx_tan, cx_tan,
                                        fs, 0)
        else:
            ua, ut, Fa, Ft = contact_independent(v, r_c * w, P_ax, P_tan, m, m_tan, h, N,
                                                 mu_s, mu_k, mu_k, delta0, zeta, v_b, kx_ax,
                                                 cx_ax,
                                                 kx_tan, cx_tan, fs, 0)
        v = ua
        w = ut / r_c
        x += h * v
        th += h * w
        if t0 >= t_avg:
            s_fa += Fa
            s_ft += Ft
            n += 1
            vmin = min(vmin, v)
            vmax = max(vmax, v)
            wmin = min(wmin, w)
            wmax = max(wmax, w)
    return s_fa / n, s_ft / n, vmin, vmax, wmin, wmax


@njit
def normal_force_schedule(delta0, h, T, m, F0, mu_s, mu_k, N0, rate, N_amp, N_freq, zeta, v_b):
    """Block at rest on a fixed surface under a constant side force F0 while the normal
    force varies: N(t) = N0 - rate t + N_amp sin(2 pi N_freq t).

    Returns (t_break, N_break, N_min_stuck, q_max_stuck): the breakaway time (-1: none),
    N at breakaway, the smallest N seen while stuck and the largest |q| while stuck.
    """
    fs = np.zeros((1, 8))
    v = 0.0
    x = 0.0
    nsteps = int(round(T / h))
    t_break = -1.0
    N_break = 0.0
    N_min_stuck = 1e300
    q_max_stuck = 0.0
    for s in range(nsteps):
        t1 = (s + 1) * h
        # N is the value over the step (evaluated at its end: the element sees the new N)
        N = N0 - rate * t1 + N_amp * math.sin(2.0 * math.pi * N_freq * t1)
        u2, F = contact_1d(v, F0, m, h, N, mu_s, mu_k, delta0, zeta, v_b, 0.0, 0.0,
                           fs, 0, Q_AX, MODE_AX, ARMED_AX, G_AX)
        v = u2
        x += h * v
        if fs[0, MODE_AX] == 1.0:
            t_break = t1
            N_break = N
            break
        N_min_stuck = min(N_min_stuck, N)
        q_max_stuck = max(q_max_stuck, abs(fs[0, Q_AX]))
    return t_break, N_break, N_min_stuck, q_max_stuck


@njit
def free_node_with_ground_damper(h, T, m, c, k, u0, x0):
    """No contact (N = 0): a free node on a ground spring k and damper c whose explicit
    forces are in P and which are handed to the element as implicit kx = k, cx = c.
    Returns the final (x, u)."""
    fs = np.zeros((1, 8))
    u = u0
    x = x0
    nsteps = int(round(T / h))
    for s in range(nsteps):
        P = -k * x - c * u
        u, F = contact_1d(u, P, m, h, 0.0, 0.5, 0.3, 1e-5, 1.0, 1e-4, k, c,
                          fs, 0, Q_AX, MODE_AX, ARMED_AX, G_AX)
        x += h * u
    return x, u
