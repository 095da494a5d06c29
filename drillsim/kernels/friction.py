"""Self-contained stick-slip wall-friction element (MODEL.md 1.2 and 1.3).

After Margolis (2004) and Sarker, Rideout & Butt (2017) Sec. 2: a stiff asperity
spring-damper (bond-graph C-element) in series with an ideal slip surface.

* STICK: the contact force is elastic, F = k_a q + b_a u, with dq/dt = u (u: sliding
  velocity of the pipe relative to the wall). The asperity stiffness follows the normal
  force, k_a = mu_s N / delta0, so breakaway always happens at |q| = delta0.
* SLIP: q is frozen and F = mu_k N u/|u| (the direction of the resultant sliding
  velocity in the two-dimensional element, MODEL.md 1.3).
* Re-stick once *armed* (|u| has left the stick band v_b after breakaway) when |u|
  re-enters the band, or when the kinetic force would reverse u within a step. On
  re-stick the asperity is reloaded at the kinetic level, |q| = (mu_k/mu_s) delta0,
  along the last slip direction (force continuity).

Numerics. The element is advanced together with the velocity of its node in one
local implicit step (backward Euler on the asperity spring and damper), so the stiff
asperity never limits the time step:
    m (u' - u)/h = P - F(u'),   F = k_a (q + h u') + b_a u'   (STICK)
    m (u' - u)/h = P - mu_k N g,  g = u/|u|                  (SLIP, g frozen in the step)
P is every other force on the node (explicit). `kx`, `cx` add further local implicit
springs/dampers to ground whose explicit force is already in P (the bit contact, the
bit-torque slope): P is corrected to P - kx h u' - cx (u' - u), i.e. the spring is
taken at the new position and the damper at the new velocity.

The element's functions are inline pieces (`@kernel(inline=True)`): spliced into the
node loop of each integrator. As called kernels, their friction-state array argument
cost a reference-count update per node and step; inline, a step of the shipped
horizontal well costs 39 instead of 60 ns per node (scripts/bench.py).

`smooth_friction_direction` is the smooth (tanh) kinetic law of the LSODA path
(MODEL.md 3.4), without asperity or static friction.

Friction state per contact, one row of `fs`, columns declared in drillsim.layout.tables
(FRICTION_STATES):
    Q_AX, Q_TAN              asperity deflection, m
    MODE_AX, ARMED_AX        STICK / SLIP; armed flag (resultant: the only mode)
    G_AX, G_TAN              last slip direction (unit vector / signs)
    MODE_TAN, ARMED_TAN      (independent coupling only)
"""

from __future__ import annotations

import math

from drillsim.kernels.jit import kernel
from drillsim.layout import (  # noqa: F401 - N_FRICTION_STATES re-exported for the model
    ARMED_AX,
    ARMED_TAN,
    G_AX,
    G_TAN,
    MODE_AX,
    MODE_TAN,
    N_FRICTION_STATES,
    Q_AX,
    Q_TAN,
)

# values of the MODE_* columns
STICK = 0.0
SLIP = 1.0


@kernel(inline=True)
def _implicit_velocity(m, u, P, h, k, c, kx, cx, q):
    # m (u' - u)/h = P - k (q + h u') - c u' - kx h u' - cx (u' - u)
    # (P already holds -kx x - cx u explicitly, so the damper correction is -cx (u' - u))
    return (m * u + h * (P - k * q + cx * u)) / (m + h * (c + cx) + h * h * (k + kx))


@kernel(inline=True)
def contact_1d(u, P, m, h, N, mu_s, mu_k, delta0, zeta, v_b, kx, cx, fs, j, iq, imode, iarmed, ig):
    """One direction of the element for one step (independent coupling, or 1-D tests).

    u: sliding velocity at step start (m/s); P: other forces on the node (N);
    m: effective mass (kg); h: step (s); N: normal force (N).
    Returns (u', F): new velocity and the friction force F (force on the pipe is -F).
    """
    if N <= 0.0 or mu_s <= 0.0:
        # no contact: the asperity unloads
        fs[j, iq] = 0.0
        fs[j, imode] = STICK
        fs[j, iarmed] = 0.0
        return _implicit_velocity(m, u, P, h, 0.0, 0.0, kx, cx, 0.0), 0.0
    # k_a = mu_s N / delta0 ;  b_a = 2 zeta sqrt(k_a m)
    k_a = mu_s * N / delta0
    b_a = 2.0 * zeta * math.sqrt(k_a * m)
    q = fs[j, iq]
    if fs[j, imode] == SLIP:
        g = fs[j, ig]
        if fs[j, iarmed] != 0.0 and u != 0.0:
            g = 1.0 if u > 0.0 else -1.0
        # m (u' - u)/h = P - mu_k N g
        F = mu_k * N * g
        u_new = _implicit_velocity(m, u, P - F, h, 0.0, 0.0, kx, cx, 0.0)
        fs[j, ig] = g
        if abs(u_new) > v_b:
            fs[j, iarmed] = 1.0
        if fs[j, iarmed] != 0.0:
            if u_new * g < 0.0:
                # the kinetic force would reverse the motion: stick within this step,
                # asperity reloaded at the kinetic level
                fs[j, imode] = STICK
                q = (mu_k / mu_s) * delta0 * g
            elif abs(u_new) <= v_b:
                fs[j, imode] = STICK
                fs[j, iq] = (mu_k / mu_s) * delta0 * g
                return u_new, F
            else:
                return u_new, F
        else:
            return u_new, F
    # STICK:  F = k_a (q + h u') + b_a u'
    u_new = _implicit_velocity(m, u, P, h, k_a, b_a, kx, cx, q)
    q_new = q + h * u_new
    F = k_a * q_new + b_a * u_new
    if abs(q_new) >= delta0:
        # breakaway: freeze the deflection at the static limit
        s = 1.0 if q_new > 0.0 else -1.0
        fs[j, iq] = s * delta0
        fs[j, ig] = s
        fs[j, imode] = SLIP
        fs[j, iarmed] = 0.0
    else:
        fs[j, iq] = q_new
    return u_new, F


@kernel(inline=True)
def contact_2d(u_ax, u_tan, P_ax, P_tan, m_ax, m_tan, h, N, mu_s, mu_k, delta0, zeta, v_b,
               kx_ax, cx_ax, kx_tan, cx_tan, fs, j):
    """Resultant-velocity element (MODEL.md 1.3) for one contact and one step.

    u_ax: axial sliding velocity (m/s); u_tan = r_c omega: tangential sliding velocity at
    the contact radius (m/s); P_ax, P_tan: other forces (N; P_tan = torque / r_c);
    m_ax: node mass (kg); m_tan = J / r_c^2 (kg). Returns (u_ax', u_tan', F_ax, F_tan).
    """
    if N <= 0.0 or mu_s <= 0.0:
        fs[j, Q_AX] = 0.0
        fs[j, Q_TAN] = 0.0
        fs[j, MODE_AX] = STICK
        fs[j, ARMED_AX] = 0.0
        ua = _implicit_velocity(m_ax, u_ax, P_ax, h, 0.0, 0.0, kx_ax, cx_ax, 0.0)
        ut = _implicit_velocity(m_tan, u_tan, P_tan, h, 0.0, 0.0, kx_tan, cx_tan, 0.0)
        return ua, ut, 0.0, 0.0
    k_a = mu_s * N / delta0
    qa = fs[j, Q_AX]
    qt = fs[j, Q_TAN]
    if fs[j, MODE_AX] == SLIP:
        ga = fs[j, G_AX]
        gt = fs[j, G_TAN]
        speed = math.sqrt(u_ax * u_ax + u_tan * u_tan)
        if fs[j, ARMED_AX] != 0.0 and speed > 0.0:
            # friction opposes the resultant sliding velocity: g = u / |u|
            ga = u_ax / speed
            gt = u_tan / speed
        Fa = mu_k * N * ga
        Ft = mu_k * N * gt
        ua = _implicit_velocity(m_ax, u_ax, P_ax - Fa, h, 0.0, 0.0, kx_ax, cx_ax, 0.0)
        ut = _implicit_velocity(m_tan, u_tan, P_tan - Ft, h, 0.0, 0.0, kx_tan, cx_tan, 0.0)
        fs[j, G_AX] = ga
        fs[j, G_TAN] = gt
        speed_new = math.sqrt(ua * ua + ut * ut)
        if speed_new > v_b:
            fs[j, ARMED_AX] = 1.0
        if fs[j, ARMED_AX] == 0.0:
            return ua, ut, Fa, Ft
        if ua * ga + ut * gt < 0.0:
            # reversal within the step: stick now, reloaded at the kinetic level
            fs[j, MODE_AX] = STICK
            qa = (mu_k / mu_s) * delta0 * ga
            qt = (mu_k / mu_s) * delta0 * gt
        elif speed_new <= v_b:
            fs[j, MODE_AX] = STICK
            fs[j, Q_AX] = (mu_k / mu_s) * delta0 * ga
            fs[j, Q_TAN] = (mu_k / mu_s) * delta0 * gt
            return ua, ut, Fa, Ft
        else:
            return ua, ut, Fa, Ft
    # STICK: vector asperity, F = k_a q + b_a u per component
    b_ax = 2.0 * zeta * math.sqrt(k_a * m_ax)
    b_tan = 2.0 * zeta * math.sqrt(k_a * m_tan)
    ua = _implicit_velocity(m_ax, u_ax, P_ax, h, k_a, b_ax, kx_ax, cx_ax, qa)
    ut = _implicit_velocity(m_tan, u_tan, P_tan, h, k_a, b_tan, kx_tan, cx_tan, qt)
    qa_new = qa + h * ua
    qt_new = qt + h * ut
    Fa = k_a * qa_new + b_ax * ua
    Ft = k_a * qt_new + b_tan * ut
    qmag = math.sqrt(qa_new * qa_new + qt_new * qt_new)
    if qmag >= delta0:
        # breakaway when |k_a q| >= mu_s N, i.e. |q| >= delta0; freeze q, keep direction
        fs[j, Q_AX] = qa_new * delta0 / qmag
        fs[j, Q_TAN] = qt_new * delta0 / qmag
        fs[j, G_AX] = qa_new / qmag
        fs[j, G_TAN] = qt_new / qmag
        fs[j, MODE_AX] = SLIP
        fs[j, ARMED_AX] = 0.0
    else:
        fs[j, Q_AX] = qa_new
        fs[j, Q_TAN] = qt_new
    return ua, ut, Fa, Ft


@kernel(inline=True)
def contact_independent(u_ax, u_tan, P_ax, P_tan, m_ax, m_tan, h, N, mu_s, mu_k_ax, mu_k_tan,
                        delta0, zeta, v_b, kx_ax, cx_ax, kx_tan, cx_tan, fs, j):
    """Two independent 1-D elements, each with the full mu N (MODEL.md 1.3 alternative);
    mu_k_ax, mu_k_tan: the sliding coefficient of each (mu_k; or Stribeck's mu(|u|))."""
    ua, Fa = contact_1d(u_ax, P_ax, m_ax, h, N, mu_s, mu_k_ax, delta0, zeta, v_b, kx_ax, cx_ax,
                        fs, j, Q_AX, MODE_AX, ARMED_AX, G_AX)
    ut, Ft = contact_1d(u_tan, P_tan, m_tan, h, N, mu_s, mu_k_tan, delta0, zeta, v_b, kx_tan,
                        cx_tan, fs, j, Q_TAN, MODE_TAN, ARMED_TAN, G_TAN)
    return ua, ut, Fa, Ft


@kernel(inline=True)
def smooth_friction_direction(u_ax, u_tan, v_s, independent):
    """(g_ax, g_tan) with F = mu_k N g: the smooth friction of the LSODA path (MODEL.md
    3.4) as a fraction of mu_k N; no asperity, no static friction.

    resultant: g = tanh(|u| / v_s) u / |u| (|g| <= 1, along the sliding velocity);
    independent: g = (tanh(u_ax / v_s), tanh(u_tan / v_s)). Smooth at u = 0, where
    tanh(s/v_s)/s -> (1 - (s/v_s)^2 / 3) / v_s.
    """
    if independent:
        return math.tanh(u_ax / v_s), math.tanh(u_tan / v_s)
    s = math.sqrt(u_ax * u_ax + u_tan * u_tan)
    x = s / v_s
    if x < 1.0e-4:
        phi = (1.0 - x * x / 3.0) / v_s
    else:
        phi = math.tanh(x) / s
    return phi * u_ax, phi * u_tan
