"""Verification of the low-speed friction laws `stribeck` and `threshold`
(drillsim/kernels/friction_laws.py, docs/theory/friction.md section 11).

Each check is a single node driven by known forces, stepped as the string's nodes are
(P = other forces at the step start, (u', F) from the law, x += h u'), against a closed
form written here. Tolerances are stated with their reasons.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from drillsim.kernels.friction import contact_1d, contact_2d
from drillsim.kernels.friction_laws import (
    stribeck_coefficient,
    threshold_1d,
    threshold_2d,
    threshold_coefficient_smooth,
)
from drillsim.layout import F_AX, F_TAN, MODE_AX, N_FRICTION_STATES

# Plain @njit (no cache): a cached harness would embed stale copies of the laws.

G = 9.81
M, N_LOAD, MU_S, MU_K = 1.0, 9.81, 0.5, 0.3
DELTA0, ZETA, V_B = 1e-5, 1.0, 1e-4


# ----------------------------------------------------------------------------------------
# Stribeck
# ----------------------------------------------------------------------------------------
def test_stribeck_curve_limits_and_shape():
    v_s = 0.01
    # closed-form points of mu(v) = mu_k + (mu_s - mu_k) exp(-(v/v_s)^delta)
    assert stribeck_coefficient(0.0, MU_S, MU_K, v_s, 1.0) == MU_S
    assert stribeck_coefficient(v_s, MU_S, MU_K, v_s, 1.0) == pytest.approx(
        MU_K + (MU_S - MU_K) / math.e, rel=1e-12)
    assert stribeck_coefficient(2 * v_s, MU_S, MU_K, v_s, 2.0) == pytest.approx(
        MU_K + (MU_S - MU_K) * math.exp(-4.0), rel=1e-12)
    assert stribeck_coefficient(100 * v_s, MU_S, MU_K, v_s, 1.0) == pytest.approx(MU_K,
                                                                                   rel=1e-12)
    speeds = np.linspace(0.0, 0.1, 50)
    mus = [stribeck_coefficient(s, MU_S, MU_K, v_s, 1.5) for s in speeds]
    assert np.all(np.diff(mus) < 0)  # falls monotonically from mu_s to mu_k


@njit
def _stribeck_belt(V, c, h, T, k, v_s, delta, x0, resultant):
    """Mass m on a belt moving at V, spring k and damper c to ground; the element slides
    on the Stribeck curve at the step-start sliding speed (as wall_contact does).
    Returns x(t) sampled every step and the friction force of the last step."""
    fs = np.zeros((1, 8))
    n = int(T / h)
    xs = np.empty(n)
    x = x0
    v = 0.0
    # start sliding (slip mode, armed), as a steady-sliding state would be
    fs[0, 2] = 1.0
    fs[0, 3] = 1.0
    fs[0, 4] = -1.0
    F = 0.0
    for s in range(n):
        u = v - V
        P = -k * x - c * v
        mu = stribeck_coefficient(abs(u), MU_S, MU_K, v_s, delta)
        if resultant:
            ua, ut, F, _ft = contact_2d(u, 0.0, P, 0.0, M, M, h, N_LOAD, MU_S, mu, DELTA0,
                                        ZETA, V_B, 0.0, c, 0.0, 0.0, fs, 0)
        else:
            ua, F = contact_1d(u, P, M, h, N_LOAD, MU_S, mu, DELTA0, ZETA, V_B, 0.0, c, fs,
                               0, 0, 2, 3, 4)
        v = ua + V
        x += h * v
        xs[s] = x
    return xs, F


@pytest.mark.parametrize("resultant", [True, False])
@pytest.mark.parametrize("speed_ratio, delta", [(0.5, 1.0), (1.0, 1.0), (3.0, 1.0),
                                                (1.0, 2.0)])
def test_stribeck_steady_sliding_on_a_belt(speed_ratio, delta, resultant):
    """Steady sliding: the spring holds the friction at the belt speed, k x = mu(V) N."""
    k, v_s = 100.0, 0.01
    V = speed_ratio * v_s
    mu_v = stribeck_coefficient(V, MU_S, MU_K, v_s, delta)
    slope = (MU_S - MU_K) * delta / v_s * (V / v_s) ** (delta - 1) * math.exp(
        -(V / v_s) ** delta)
    # effective damping c - N |mu'(V)| critical: the transient decays at sqrt(k/m) = 10 /s
    c = N_LOAD * slope + 2.0 * math.sqrt(k * M)
    x_eq = mu_v * N_LOAD / k
    xs, F = _stribeck_belt(V, c, 1e-4, 20.0, k, v_s, delta, 0.9 * x_eq, resultant)
    # the fixed point of the scheme is exact; 20 s is 200 decay times of the transient
    assert xs[-1] == pytest.approx(x_eq, rel=1e-9)
    assert F == pytest.approx(-mu_v * N_LOAD, rel=1e-9)  # F opposes u = -V


def _growth_rate(xs, h, x_eq, t0):
    """Exponential rate of the envelope of x - x_eq after t0 (1/s), from its peaks."""
    d = xs - x_eq
    i0 = int(t0 / h)
    peaks = [i for i in range(i0 + 1, d.size - 1)
             if abs(d[i]) >= abs(d[i - 1]) and abs(d[i]) > abs(d[i + 1])]
    t = np.array(peaks) * h
    a = np.log(np.abs(d[peaks]))
    return float(np.polyfit(t, a, 1)[0])


@pytest.mark.parametrize("margin", [0.9, 1.1])
def test_stribeck_negative_slope_is_negative_damping(margin):
    """Steady sliding on the falling branch: m x'' + (c - N |mu'(V)|) x' + k x = 0, so a
    small disturbance grows at (N|mu'| - c) / 2m when c < N|mu'| and decays when above
    (the classical stability limit of velocity-weakening friction)."""
    k, v_s, V, delta = 100.0, 0.01, 0.01, 1.0
    slope = (MU_S - MU_K) / v_s * math.exp(-V / v_s)  # |dmu/dv| at V
    c = margin * N_LOAD * slope
    mu_v = stribeck_coefficient(V, MU_S, MU_K, v_s, delta)
    x_eq = mu_v * N_LOAD / k
    h = 1e-5
    # A = 1e-8 m grows (or decays) by e^7 over 2 s: |x'| stays below 1e-4 m/s << V (linear)
    amplitude = 1e-8
    xs, _ = _stribeck_belt(V, c, h, 2.0, k, v_s, delta, x_eq + amplitude, True)
    expected = (N_LOAD * slope - c) / (2.0 * M)
    measured = _growth_rate(xs, h, x_eq, 0.1)
    # linear theory to 1 % (measured 0.2 %): the second-order term of mu(V + u) at |u| / V = 1e-3 and the
    # explicit (one-step-old) speed in mu, h |dmu/dv| N / m ~ 1e-5
    assert measured == pytest.approx(expected, rel=0.01)


@njit
def _ramp_breakaway(law, rate, h, T, v_t):
    """A node at rest pulled by P = rate t: returns (t_break, F just after breakaway,
    F at the end, u at the end). law 1: stribeck element, 2: threshold."""
    fs = np.zeros((1, N_FRICTION_STATES))
    u = 0.0
    t_break = -1.0
    F_after = 0.0
    F = 0.0
    for s in range(int(T / h)):
        P = rate * s * h
        if law == 1:
            mu = stribeck_coefficient(abs(u), MU_S, MU_K, v_t, 1.0)
            u, F = contact_1d(u, P, M, h, N_LOAD, MU_S, mu, DELTA0, ZETA, V_B, 0.0, 0.0, fs,
                              0, 0, 2, 3, 4)
        else:
            u, F = threshold_1d(u, P, M, h, N_LOAD, MU_S, MU_K, v_t, 0.0, 0.0, fs, 0,
                                MODE_AX, F_AX)
        if t_break < 0.0 and fs[0, 2] == 1.0:  # MODE_AX: SLIP
            t_break = (s + 1) * h
        elif t_break > 0.0 and F_after == 0.0:
            F_after = F
    return t_break, F_after, F, u


def test_stribeck_breakaway_is_continuous_at_the_static_limit():
    """The slip force starts at mu(0) = mu_s: no drop of friction at breakaway (the
    element alone drops to mu_k there)."""
    rate = 10.0  # N/s
    t_break, F_after, F_end, u_end = _ramp_breakaway(1, rate, 1e-5, 1.5, 0.05)
    # breakaway at mu_s N / rate, late by the asperity damper's lag (test_friction_element)
    assert t_break == pytest.approx(MU_S * N_LOAD / rate, rel=0.02)
    assert F_after == pytest.approx(MU_S * N_LOAD, rel=1e-3)  # continuous within a step
    assert u_end > 0.05 and F_end < MU_S * N_LOAD  # sliding faster, friction has fallen


# ----------------------------------------------------------------------------------------
# threshold
# ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("frac", [0.0, 0.5, 0.99, 1.0])
def test_threshold_holds_up_to_the_static_limit_without_creep(frac):
    fs = np.zeros((1, N_FRICTION_STATES))
    P = frac * MU_S * N_LOAD
    u = 0.0
    for _ in range(1000):
        u, F = threshold_1d(u, P, M, 1e-4, N_LOAD, MU_S, MU_K, 0.01, 0.0, 0.0, fs, 0,
                            MODE_AX, F_AX)
        assert u == 0.0 and F == P  # held exactly: the wall carries the whole load
    assert fs[0, MODE_AX] == 0.0  # STICK


def test_threshold_breakaway_at_the_static_limit():
    rate, h = 10.0, 1e-5
    t_break, F_after, _, _ = _ramp_breakaway(2, rate, h, 1.0, 0.01)
    # no asperity, no lag: the first step with P > mu_s N (two steps: P is taken at the
    # step start and the breakaway counted at its end)
    assert abs(t_break - MU_S * N_LOAD / rate) <= 2.5 * h
    assert F_after == pytest.approx(MU_S * N_LOAD, rel=1e-12)  # static level in the band


@njit
def _push(law_threshold, u0, P, h, T, v_t):
    """Constant force P on a node starting at u0: u(t) every step."""
    fs = np.zeros((1, N_FRICTION_STATES))
    n = int(T / h)
    us = np.empty(n)
    u = u0
    for s in range(n):
        u, _ = threshold_1d(u, P, M, h, N_LOAD, MU_S, MU_K, v_t, 0.0, 0.0, fs, 0, MODE_AX,
                            F_AX)
        us[s] = u
    return us


def test_threshold_static_level_in_the_band_kinetic_above():
    """From rest under P = 1.5 mu_s N: acceleration (P - mu_s N)/m until u = v_t, then
    (P - mu_k N)/m. The speed history is that piecewise line."""
    h, v_t = 1e-5, 0.01
    P = 1.5 * MU_S * N_LOAD
    us = _push(True, 0.0, P, h, 0.05, v_t)
    t = (np.arange(us.size) + 1) * h
    a_band = (P - MU_S * N_LOAD) / M
    a_kin = (P - MU_K * N_LOAD) / M
    t_v = v_t / a_band
    expected = np.where(t <= t_v, a_band * t, v_t + a_kin * (t - t_v))
    # first-order in h: the switch happens at the step end, one step late at most
    assert np.max(np.abs(us - expected)) <= a_kin * 2 * h


def test_threshold_coasting_stop_time():
    """A node sliding at u0 > v_t with no other force: decelerates at mu_k N/m down to v_t,
    then at mu_s N/m (the static level in the band) to rest, where it is held."""
    h, v_t, u0 = 1e-5, 0.01, 0.05
    us = _push(True, u0, 0.0, h, 0.05, v_t)
    stop = (np.argmax(us == 0.0) + 1) * h
    expected = M * (u0 - v_t) / (MU_K * N_LOAD) + M * v_t / (MU_S * N_LOAD)
    assert abs(stop - expected) <= 2 * h  # to a step at each of the two switches
    assert np.all(us[np.argmax(us == 0.0):] == 0.0)  # held once stopped


@njit
def _threshold_belt(v_t, h, T, k, V):
    """V1 with the threshold law: mass on a belt at V, spring k to ground. Returns the
    times at which x falls through x_k = mu_k N / k (one per slip phase)."""
    fs = np.zeros((1, N_FRICTION_STATES))
    x = 0.0
    v = V
    x_k = MU_K * N_LOAD / k
    cross = np.zeros(256)
    nc = 0
    for s in range(int(T / h)):
        u = v - V
        P = -k * x
        ua, _ = threshold_1d(u, P, M, h, N_LOAD, MU_S, MU_K, v_t, 0.0, 0.0, fs, 0, MODE_AX,
                             F_AX)
        v = ua + V
        x_new = x + h * v
        if x > x_k >= x_new and nc < 256:
            cross[nc] = (s + (x - x_k) / (x - x_new)) * h
            nc += 1
        x = x_new
    return cross[:nc]


def _v1_period(k, V):
    # MODEL.md 11 V1: t_stick = 2 A / V, t_slip = (2 pi - 2 phi) / w
    x_s, x_k = MU_S * N_LOAD / k, MU_K * N_LOAD / k
    w = math.sqrt(k / M)
    phi = math.atan2(x_s - x_k, V / w)
    return 2.0 * (x_s - x_k) / V + (2.0 * math.pi - 2.0 * phi) / w


def test_threshold_belt_stick_slip_converges_to_the_closed_form():
    """With a band much narrower than the belt speed the threshold law is Coulomb
    friction with mu_s > mu_k, whose belt stick-slip period is V1's closed form. After
    breakaway the slip speed leaves the band in t_b = sqrt(2 m v_t / (k V)) (the load
    above mu_s N rises as k V t), at the static level, which lengthens the period by
    O(t_b): the error falls as sqrt(v_t)."""
    k, V = 100.0, 0.1
    period = _v1_period(k, V)
    errors = []
    for v_t in (1e-3, 1e-4, 1e-5):
        cross = _threshold_belt(v_t, 1e-6, 3.0, k, V)
        errors.append(abs(np.mean(np.diff(cross)) / period - 1.0))
    t_b = math.sqrt(2 * M * 1e-5 / (k * V))
    assert errors[2] < 2.0 * t_b / period  # within two band-crossing times of V1
    for coarse, fine in zip(errors, errors[1:]):
        assert 2.0 < coarse / fine < 4.5  # sqrt(10) per decade of v_t


def test_threshold_2d_along_the_resultant():
    """Sliding both ways above the band: |F| = mu_k N along u; held in the band when the
    needed force is within mu_s N, and the 1-D law is the 2-D one along an axis."""
    fs = np.zeros((1, N_FRICTION_STATES))
    ua, ut, Fa, Ft = threshold_2d(0.3, 0.4, 0.0, 0.0, M, 2 * M, 1e-4, N_LOAD, MU_S, MU_K,
                                  0.01, 0.0, 0.0, 0.0, 0.0, fs, 0)
    assert math.hypot(Fa, Ft) == pytest.approx(MU_K * N_LOAD, rel=1e-12)
    assert Fa / Ft == pytest.approx(0.3 / 0.4, rel=1e-12)
    # in the band, needed force within mu_s N: held
    ua, ut, Fa, Ft = threshold_2d(0.0, 0.0, 2.0, 1.5, M, 2 * M, 1e-4, N_LOAD, MU_S, MU_K,
                                  0.01, 0.0, 0.0, 0.0, 0.0, fs, 0)
    assert (ua, ut, Fa, Ft) == (0.0, 0.0, 2.0, 1.5) and fs[0, MODE_AX] == 0.0
    assert (fs[0, F_AX], fs[0, F_TAN]) == (2.0, 1.5)
    # a needed force between mu_k N and mu_s N is held too: the static level in the band
    need = 0.5 * (MU_K + MU_S) * N_LOAD
    ua, ut, Fa, Ft = threshold_2d(0.0, 0.0, 0.6 * need, 0.8 * need, M, 2 * M, 1e-4, N_LOAD,
                                  MU_S, MU_K, 0.01, 0.0, 0.0, 0.0, 0.0, fs, 0)
    assert (ua, ut) == (0.0, 0.0) and math.hypot(Fa, Ft) == pytest.approx(need, rel=1e-12)
    # above mu_s N it slides at the static level along the needed force
    ua, ut, Fa, Ft = threshold_2d(0.0, 0.0, 3.0 * need, 0.0, M, 2 * M, 1e-4, N_LOAD, MU_S,
                                  MU_K, 0.01, 0.0, 0.0, 0.0, 0.0, fs, 0)
    assert ua > 0.0 and Fa == pytest.approx(MU_S * N_LOAD, rel=1e-12) and Ft == 0.0
    # pure axial: the 2-D law equals the 1-D one
    fs1 = np.zeros((1, N_FRICTION_STATES))
    u1, F1 = threshold_1d(0.02, 1.0, M, 1e-4, N_LOAD, MU_S, MU_K, 0.01, 0.0, 0.0, fs1, 0,
                          MODE_AX, F_AX)
    ua, ut, Fa, Ft = threshold_2d(0.02, 0.0, 1.0, 0.0, M, 2 * M, 1e-4, N_LOAD, MU_S, MU_K,
                                  0.01, 0.0, 0.0, 0.0, 0.0, fs, 0)
    assert (ua, Fa) == (u1, F1) and ut == 0.0 and Ft == 0.0


def test_threshold_smooth_level():
    """The LSODA path's threshold level: mu_s well inside the band, mu_k well above."""
    assert threshold_coefficient_smooth(0.0, MU_S, MU_K, 0.01, 1e-4) == pytest.approx(MU_S)
    assert threshold_coefficient_smooth(0.02, MU_S, MU_K, 0.01, 1e-4) == pytest.approx(MU_K)
    assert threshold_coefficient_smooth(0.01, MU_S, MU_K, 0.01, 1e-4) == pytest.approx(
        0.5 * (MU_S + MU_K))
