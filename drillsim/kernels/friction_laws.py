"""Low-speed wall-friction laws beside the stick-slip element (docs/theory/friction.md 11).

The plan chooses a law per wellbore section (`wellbore[i].friction.law`); each node
carries its code in NP_LAW and the law's speed and exponent in NP_LAW_SPEED,
NP_LAW_EXP. The codes are plain floats so that they sit in a float64 parameter row.

* `element` (FRICTION_LAW_ELEMENT): the self-contained stick-slip element of
  `drillsim.kernels.friction` (MODEL.md 1.2, 1.3), unchanged: mu_k from breakaway on.
* `stribeck` (FRICTION_LAW_STRIBECK): the same element, but while it slides the
  coefficient falls from the static to the kinetic value with the sliding speed,
      mu(v) = mu_k + (mu_s - mu_k) exp(-(|v| / v_s)^delta),
  evaluated at the resultant sliding speed at the start of the step (explicit: the
  negative slope -N dmu/dv is a negative damper of at most N (mu_s - mu_k) delta / v_s,
  far below m / h at the default step). At breakaway |v| ~ 0, so the slip force starts
  at the static limit: friction is continuous through breakaway and re-stick.
* `threshold` (FRICTION_LAW_THRESHOLD): a memoryless Karnopp-type law. While the
  sliding speed is below v_t the wall takes whatever force holds the contact, up to
  mu_s N: the force that stops the node within the step,
      m (0 - u) / h = P - F_hold + c_x u   ->   F_hold = P + (m / h + c_x) u,
  is applied when |F_hold| <= mu_s N (the node is held, u' = 0 exactly), else
  mu_s N along F_hold (the node slides at the static level). At and above v_t the force
  is mu_k N along u; a step in which that force would reverse u passes through the band
  and is re-solved with the band's rule. No asperity spring: a held node is at rest.
  This is the law of the Aarsnes & Shor (2018) torsional model, there in angular speed.

All laws work with both couplings: `resultant` (one 2-D law on u = (v, r_c omega)) and
`independent` (a 1-D law per direction, each with the full mu N).
"""

from __future__ import annotations

import math

from drillsim.kernels.friction import SLIP, STICK, _implicit_velocity
from drillsim.kernels.jit import kernel
from drillsim.layout import F_AX, F_TAN, MODE_AX, MODE_TAN

# the self-contained stick-slip element of MODEL.md 1.2/1.3
FRICTION_LAW_ELEMENT = 0.0
# Stribeck sliding: mu(v) = mu_k + (mu_s - mu_k) exp(-(|v| / v_s)^delta)
FRICTION_LAW_STRIBECK = 1.0
# threshold (Karnopp-like): holds up to mu_s N below v_t, mu_k N above it
FRICTION_LAW_THRESHOLD = 2.0

FRICTION_LAWS = {"element": FRICTION_LAW_ELEMENT, "stribeck": FRICTION_LAW_STRIBECK,
                 "threshold": FRICTION_LAW_THRESHOLD}


@kernel
def stribeck_coefficient(speed, mu_s, mu_k, v_s, delta):
    """mu(v) = mu_k + (mu_s - mu_k) exp(-(|v| / v_s)^delta) (speed >= 0, m/s)."""
    x = speed / v_s
    if delta != 1.0:
        x = x ** delta
    return mu_k + (mu_s - mu_k) * math.exp(-x)


@kernel
def threshold_coefficient_smooth(speed, mu_s, mu_k, v_t, width):
    """The threshold law's level for the smooth (LSODA) path: mu_s below v_t, mu_k above,
    joined by a tanh step of half-width `width` (m/s):
        mu(v) = mu_k + (mu_s - mu_k) (1 - tanh((|v| - v_t) / width)) / 2."""
    return mu_k + (mu_s - mu_k) * 0.5 * (1.0 - math.tanh((speed - v_t) / width))


@kernel
def threshold_1d(u, P, m, h, N, mu_s, mu_k, v_t, kx, cx, fs, j, imode, iforce):
    """One direction of the threshold law for one step (independent coupling, 1-D tests).

    u: sliding velocity at the step start (m/s); P: every other force on the node (N);
    m: effective mass (kg); kx, cx: local implicit spring / damper to ground whose
    explicit force is in P. Returns (u', F); the force on the pipe is -F.
    """
    if N <= 0.0 or mu_s <= 0.0:
        fs[j, imode] = SLIP
        fs[j, iforce] = 0.0
        return _implicit_velocity(m, u, P, h, 0.0, 0.0, kx, cx, 0.0), 0.0
    cap = mu_s * N
    in_band = abs(u) < v_t
    if not in_band:
        # kinetic level along u
        F = mu_k * N * (1.0 if u > 0.0 else -1.0)
        u_new = _implicit_velocity(m, u, P - F, h, 0.0, 0.0, kx, cx, 0.0)
        # the kinetic force would reverse u: the step passes through the band
        in_band = u_new * u < 0.0
    if in_band:
        # F_hold = P + (m/h + c_x) u stops the node within the step
        F_hold = P + (m / h + cx) * u
        if abs(F_hold) <= cap:
            fs[j, imode] = STICK
            fs[j, iforce] = F_hold
            return 0.0, F_hold
        F = cap if F_hold > 0.0 else -cap
        u_new = _implicit_velocity(m, u, P - F, h, 0.0, 0.0, kx, cx, 0.0)
    fs[j, imode] = SLIP
    fs[j, iforce] = F
    return u_new, F


@kernel
def threshold_2d(u_ax, u_tan, P_ax, P_tan, m_ax, m_tan, h, N, mu_s, mu_k, v_t,
                 kx_ax, cx_ax, kx_tan, cx_tan, fs, j):
    """The threshold law along the resultant sliding velocity u = (u_ax, u_tan) for one
    contact and one step (arguments as `friction.contact_2d`). Returns
    (u_ax', u_tan', F_ax, F_tan)."""
    if N <= 0.0 or mu_s <= 0.0:
        fs[j, MODE_AX] = SLIP
        fs[j, F_AX] = 0.0
        fs[j, F_TAN] = 0.0
        ua = _implicit_velocity(m_ax, u_ax, P_ax, h, 0.0, 0.0, kx_ax, cx_ax, 0.0)
        ut = _implicit_velocity(m_tan, u_tan, P_tan, h, 0.0, 0.0, kx_tan, cx_tan, 0.0)
        return ua, ut, 0.0, 0.0
    cap = mu_s * N
    speed = math.sqrt(u_ax * u_ax + u_tan * u_tan)
    in_band = speed < v_t
    Fa = 0.0
    Ft = 0.0
    ua = 0.0
    ut = 0.0
    if not in_band:
        # kinetic level along the resultant sliding velocity: F = mu_k N u / |u|
        Fa = mu_k * N * u_ax / speed
        Ft = mu_k * N * u_tan / speed
        ua = _implicit_velocity(m_ax, u_ax, P_ax - Fa, h, 0.0, 0.0, kx_ax, cx_ax, 0.0)
        ut = _implicit_velocity(m_tan, u_tan, P_tan - Ft, h, 0.0, 0.0, kx_tan, cx_tan, 0.0)
        # the kinetic force would reverse the sliding: the step passes through the band
        in_band = ua * u_ax + ut * u_tan < 0.0
    if in_band:
        # F_hold = P + (m/h + c_x) u per direction stops the node within the step
        ha = P_ax + (m_ax / h + cx_ax) * u_ax
        ht = P_tan + (m_tan / h + cx_tan) * u_tan
        hold = math.sqrt(ha * ha + ht * ht)
        if hold <= cap:
            fs[j, MODE_AX] = STICK
            fs[j, F_AX] = ha
            fs[j, F_TAN] = ht
            return 0.0, 0.0, ha, ht
        # mu_s N along F_hold, the direction the node would move in
        Fa = cap * ha / hold
        Ft = cap * ht / hold
        ua = _implicit_velocity(m_ax, u_ax, P_ax - Fa, h, 0.0, 0.0, kx_ax, cx_ax, 0.0)
        ut = _implicit_velocity(m_tan, u_tan, P_tan - Ft, h, 0.0, 0.0, kx_tan, cx_tan, 0.0)
    fs[j, MODE_AX] = SLIP
    fs[j, F_AX] = Fa
    fs[j, F_TAN] = Ft
    return ua, ut, Fa, Ft


@kernel
def threshold_independent(u_ax, u_tan, P_ax, P_tan, m_ax, m_tan, h, N, mu_s, mu_k, v_t,
                          kx_ax, cx_ax, kx_tan, cx_tan, fs, j):
    """Two independent 1-D threshold laws, each with the full mu N."""
    ua, Fa = threshold_1d(u_ax, P_ax, m_ax, h, N, mu_s, mu_k, v_t, kx_ax, cx_ax, fs, j,
                          MODE_AX, F_AX)
    ut, Ft = threshold_1d(u_tan, P_tan, m_tan, h, N, mu_s, mu_k, v_t, kx_tan, cx_tan, fs, j,
                          MODE_TAN, F_TAN)
    return ua, ut, Fa, Ft
