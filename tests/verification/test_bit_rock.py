"""Verification of the bit-rock kernels (MODEL.md 4; check V11).

* V11: bit-bounce threshold of a rigid bit pressed onto an undulating rock face, found
  by integrating one mass against `yigit_contact` and compared with the closed form.
* The Yigit/LAVI torque law with the LIT-6 numbers, its slope and the default ROP law.
* The Detournay-Defourny depth-of-cut law `detournay_law` / `detournay_contact`.

Every tolerance is stated next to its assertion with the reason for it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit
from scipy.optimize import brentq

from drillsim.kernels.bit_rock import (
    bit_friction_factor,
    bit_friction_peak,
    detournay_contact,
    detournay_law,
    linear_rop,
    yigit_contact,
)

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm
HOUR = 3600.0  # s

# ----------------------------------------------------------------------------------------
# V11 bit-bounce threshold
# ----------------------------------------------------------------------------------------
# A rigid bit of mass m, pushed downhole by a constant W0, on the face x_r = s0 sin(n_b W t).
# While it follows the face, m x_r'' = W0 - WOB, so WOB = W0 + m s0 (n_b W)^2 sin(n_b W t)
# and it lifts off when m s0 (n_b W)^2 > W0:  W* = sqrt(W0 / (m s0)) / n_b.
#
# Finite contact stiffness. On the spring k_c the bit is a base-excited oscillator of
# natural frequency w_n = sqrt(k_c / m); the contact force swings by m w^2 |X| with the
# transmissibility X / s0 = (k_c + i w c_c) / (k_c - m w^2 + i w c_c), amplified above the
# rigid value, so bounce starts *earlier*. Undamped, m s0 w^2 / (1 - m w^2 / k_c) = W0
# gives exactly W*_k = sqrt(W0 / (m (s0 + W0 / k_c))) / n_b: the rigid form with s0
# increased by the static penetration W0 / k_c. With k_c = 1e10 N/m, W0 / k_c = 5 um and
# the shift is -0.25 %, well under the 2 % of the brief; the damping enters only at
# O(zeta^2 (w / w_n)^4) and is kept in the exact root `v11_threshold_elastic`.
W0_V11, M_V11, S0_V11, NB_V11 = 50.0e3, 3000.0, 1.0e-3, 3.0
ZETA_V11 = 0.05  # small contact damping: kills start-up transients in ~11 ms
H_V11 = 1.0e-5  # s; w_n h = 0.018 for k_c = 1e10 (symplectic Euler stable below 2)
T_SETTLE, T_MEASURE = 0.2, 1.0  # s


def v11_threshold_rigid(w0, m, s0, nb):
    """W* = sqrt(W0 / (m s0)) / n_b (rad/s)."""
    return math.sqrt(w0 / (m * s0)) / nb


def v11_threshold_elastic(w0, m, s0, nb, kc, cc):
    """Root of m s0 w^2 |(k_c + i w c_c) / (k_c - m w^2 + i w c_c)| = W0, w = n_b W."""

    def excess(omega):
        w = nb * omega
        trans = (kc + 1j * w * cc) / (kc - m * w * w + 1j * w * cc)
        return m * s0 * w * w * abs(trans) - w0

    return brentq(excess, 1e-3, v11_threshold_rigid(w0, m, s0, nb) * 1.0001, xtol=1e-12)


# Plain @njit (no cache): a cached harness would embed a stale compiled yigit_contact.
@njit
def _bounce_fraction(omega, w0, m, s0, nb, kc, cc, x0, v0, h, n_settle, n_measure):
    """Fraction of the measured steps with the bit out of contact (symplectic Euler)."""
    x = x0
    v = v0
    out = 0
    for k in range(n_settle + n_measure):
        theta = omega * (k * h)
        wob, _tob, _slope, contact = yigit_contact(x, v, theta, omega, 0.0, 0.0, kc, cc,
                                                   s0, nb, 0.0, 0.0, 0.0, 0.0, 0.0)
        # m dv/dt = W0 - WOB
        v += h * (w0 - wob) / m
        x += h * v
        if k >= n_settle and contact == 0.0:
            out += 1
    return out / n_measure


def bounce_fraction(omega, kc, zeta=ZETA_V11):
    """Start on the linear steady state in contact (no start-up bounce), then measure."""
    m, s0, nb, w0 = M_V11, S0_V11, NB_V11, W0_V11
    cc = 2.0 * zeta * math.sqrt(kc * m)
    w = nb * omega
    # x = W0/k_c + Im(X e^{iwt}),  X = s0 (k_c + i w c_c) / (k_c - m w^2 + i w c_c)
    X = s0 * (kc + 1j * w * cc) / (kc - m * w * w + 1j * w * cc)
    x0 = w0 / kc + X.imag
    v0 = w * X.real
    return _bounce_fraction(omega, w0, m, s0, nb, kc, cc, x0, v0, H_V11,
                            round(T_SETTLE / H_V11), round(T_MEASURE / H_V11))


def bounce_onset(kc, lo, hi, tol=1e-3):
    """Bisection on 'fraction out of contact > 0' between a bounce-free lo and a bouncing hi."""
    assert bounce_fraction(lo, kc) == 0.0
    assert bounce_fraction(hi, kc) > 0.0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if bounce_fraction(mid, kc) > 0.0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


@pytest.mark.reference
def test_v11_closed_form_value():
    """Reference only: the V11 rigid threshold of this file gives the MODEL.md value."""
    # MODEL.md 11: 43 rad/s (411 rpm); the brief: 43.03 rad/s
    omega_star = v11_threshold_rigid(W0_V11, M_V11, S0_V11, NB_V11)
    assert omega_star == pytest.approx(43.03, abs=0.005)
    assert omega_star / RPM == pytest.approx(411.0, abs=0.5)


def test_v11_bounce_onset_stiff_contact():
    kc = 1.0e10
    cc = 2.0 * ZETA_V11 * math.sqrt(kc * M_V11)
    rigid = v11_threshold_rigid(W0_V11, M_V11, S0_V11, NB_V11)
    elastic = v11_threshold_elastic(W0_V11, M_V11, S0_V11, NB_V11, kc, cc)
    # the undamped correction s0 -> s0 + W0/k_c (see the header) agrees with the exact root
    # to O(zeta^2 r^2) ~ 1e-7
    assert elastic == pytest.approx(
        math.sqrt(W0_V11 / (M_V11 * (S0_V11 + W0_V11 / kc))) / NB_V11, rel=1e-6)
    # the finite-stiffness shift is well under the 2 % tolerance: -0.25 %
    assert -0.003 < elastic / rigid - 1.0 < -0.002
    # no bounce 2 % below the closed form, bounce 2 % above it
    onset = bounce_onset(kc, 0.98 * rigid, 1.02 * rigid)
    # brief: onset within 2 % of the rigid closed form (measured -0.25 %, all of it the
    # finite-stiffness shift)
    assert onset == pytest.approx(rigid, rel=0.02)
    # and within 0.05 % of the elastic root: bisection resolution 1e-3 rad/s (2e-5) plus
    # the O((w_n h)^2) = 3e-4-of-the-shift error of the step (measured +7e-6)
    assert onset == pytest.approx(elastic, rel=5e-4)


def test_v11_bounce_onset_default_soft_contact():
    """With the MODEL.md 4 default k_c = 1e8 N/m, w_n = 183 rad/s is near n_b W = 105 rad/s:
    the dynamic amplification lowers the onset by 18 %, as the elastic root predicts."""
    kc = 1.0e8
    cc = 2.0 * ZETA_V11 * math.sqrt(kc * M_V11)
    rigid = v11_threshold_rigid(W0_V11, M_V11, S0_V11, NB_V11)
    elastic = v11_threshold_elastic(W0_V11, M_V11, S0_V11, NB_V11, kc, cc)
    assert elastic / rigid == pytest.approx(1.0 / math.sqrt(1.5), rel=1e-3)
    onset = bounce_onset(kc, 0.98 * elastic, 1.02 * elastic)
    # 0.05 %: bisection resolution plus the step error (measured +2.4e-5)
    assert onset == pytest.approx(elastic, rel=5e-4)


def test_v11_no_bounce_flat_face_and_static_wob():
    """s0 = 0: the bit rests at delta = W0/k_c with WOB = W0 and never leaves the face."""
    kc = 1.0e10
    cc = 2.0 * ZETA_V11 * math.sqrt(kc * M_V11)
    frac = _bounce_fraction(40.0, W0_V11, M_V11, 0.0, NB_V11, kc, cc, W0_V11 / kc, 0.0,
                            H_V11, 100, 1000)
    assert frac == 0.0
    wob, _tob, _s, contact = yigit_contact(W0_V11 / kc, 0.0, 1.0, 40.0, 0.0, 0.0, kc, cc,
                                           0.0, NB_V11, 0.0239, 1.91, 8.5, 5.47, 0.0)
    # exact up to the rounding of W0/k_c * k_c
    assert wob == pytest.approx(W0_V11, rel=1e-14)
    assert contact == 1.0


# ----------------------------------------------------------------------------------------
# Yigit / LAVI torque law (MODEL.md 4, LIT-6)
# ----------------------------------------------------------------------------------------
MUB_RB, B1, B2, B3 = 0.0239, 1.91, 8.5, 5.47  # m, s/rad, s/rad, s^2/rad^2  [LIT-6]
KC_DEF = 1.0e8  # N/m [DEF]


def lit6_tob_per_wob(omega):
    """TOB/WOB = mu_b0 R_b [tanh(b1 W) + b2 W / (1 + b3 W^2)] (m)."""
    return MUB_RB * (math.tanh(B1 * omega) + B2 * omega / (1.0 + B3 * omega * omega))


def _yigit_in_contact(omega, delta=6.0e-4, theta=0.0, s0=0.0, cutting=1.0):
    return yigit_contact(delta, 0.0, theta, omega, 0.0, 0.0, KC_DEF, 0.0, s0, 3.0, MUB_RB,
                         B1, B2, B3, cutting)


@pytest.mark.parametrize("omega", [-2.0, 0.0, 0.05, 0.2, 0.43, 1.0, 3.0, 150 * RPM, 50.0])
def test_yigit_torque_law_values(omega):
    wob, tob, _slope, contact = _yigit_in_contact(omega)
    # WOB = k_c delta = 60 kN; rounding only
    assert wob == pytest.approx(60.0e3, rel=1e-14)
    assert contact == 1.0
    # TOB = WOB mu_b0 R_b [...]: same formula, different evaluation order; 1e-12 allows
    # for fast-math reassociation
    assert tob == pytest.approx(wob * lit6_tob_per_wob(omega), rel=1e-12, abs=1e-12)


def test_yigit_spot_values():
    # hand values: W = 1 rad/s, tanh(1.91) = 0.957085, 8.5/6.47 = 1.313756 -> 2.270841
    factor, _ = bit_friction_factor(1.0, B1, B2, B3)
    assert factor == pytest.approx(2.270841, abs=2e-6)  # 7 digits of the hand value
    # at 150 rpm the hump has nearly gone: 1 + 8.5/(5.47 * 15.708) = 1.0989
    factor, _ = bit_friction_factor(150 * RPM, B1, B2, B3)
    assert factor == pytest.approx(1.0989, abs=1e-4)  # 4 decimals of the hand value


@pytest.mark.parametrize("omega", [-1.0, 0.01, 0.1, 0.43, 0.8, 2.0, 15.0])
def test_yigit_slope_matches_finite_difference(omega):
    _w, _t, slope, _c = _yigit_in_contact(omega)
    h = 1e-6
    tp = _yigit_in_contact(omega + h)[1]
    tm = _yigit_in_contact(omega - h)[1]
    fd = (tp - tm) / (2.0 * h)
    # central difference: truncation ~ h^2 T''' ~ 1e-9 and rounding ~ 1e-16 T / h ~ 1e-7 N m s
    assert slope == pytest.approx(fd, rel=1e-6, abs=1e-5)


def test_yigit_peak_near_043_about_25x_high_speed():
    omegas = np.linspace(0.05, 3.0, 29501)  # 1e-4 rad/s grid
    values = np.array([bit_friction_factor(w, B1, B2, B3)[0] for w in omegas])
    k = int(np.argmax(values))
    w_peak, peak = omegas[k], values[k]
    # MODEL.md 4 puts the peak "near 0.43 rad/s": that is 1/sqrt(b3) = 0.4276, the peak of
    # the hump term alone. The rising tanh term moves the peak of the sum to 0.542 rad/s;
    # the crest is flat, so at 0.43 rad/s the factor is still 98 % of the peak.
    assert 0.53 < w_peak < 0.55  # measured 0.5421 (grid 1e-4)
    at_043 = bit_friction_factor(1.0 / math.sqrt(B3), B1, B2, B3)[0]
    assert at_043 / peak == pytest.approx(0.98, abs=0.01)  # measured 0.979
    # the slope returned vanishes at the peak (grid resolution 1e-4 rad/s x |f''| ~ 10)
    assert abs(bit_friction_factor(w_peak, B1, B2, B3)[1]) < 2e-3
    # "about 2.5x the high-speed value": Omega -> infinity, tanh -> 1 and the hump
    # b2/(b3 Omega) -> 0, so the high-speed factor is 1; measured peak 2.543
    assert peak / 1.0 == pytest.approx(2.5, abs=0.05)
    # and 2.31x the value at the 150 rpm default bit speed (1.0989)
    at_150 = bit_friction_factor(150 * RPM, B1, B2, B3)[0]
    assert peak / at_150 == pytest.approx(2.31, abs=0.01)
    # bit_friction_peak finds the same peak by bisection on the slope (to ~1e-15); the
    # grid search above is within its 1e-4 rad/s spacing, its value within 1e-7
    w_p, f_p = bit_friction_peak(B1, B2, B3)
    assert w_p == pytest.approx(w_peak, abs=1e-4)
    assert f_p == pytest.approx(peak, abs=1e-7)
    assert f_p >= peak
    # no interior peak without the hump
    w_none, _ = bit_friction_peak(B1, 0.0, B3)
    assert w_none == math.inf


def test_yigit_contact_geometry_and_switches():
    kc, cc, s0, nb = 1.0e8, 2.0e5, 5.0e-4, 3.0
    theta, omega, rop = 0.3, 12.0, 5.0e-3
    x_rock = 1.0
    x_face = x_rock + s0 * math.sin(nb * theta)
    v_face = rop + s0 * nb * omega * math.cos(nb * theta)
    x_bit, v_bit = x_face + 4.0e-4, 0.01
    wob, tob, _slope, contact = yigit_contact(x_bit, v_bit, theta, omega, x_rock, rop, kc,
                                              cc, s0, nb, MUB_RB, B1, B2, B3, 1.0)
    # WOB = k_c (x_b - x_r) + c_c (v_b - v_r): rounding of x_face (1 + 5e-4) only
    assert wob == pytest.approx(kc * (x_bit - x_face) + cc * (v_bit - v_face), rel=1e-9)
    assert tob == pytest.approx(wob * lit6_tob_per_wob(omega), rel=1e-12)
    assert contact == 1.0
    # cutting = 0: a frictionless spring
    w2, t2, s2, c2 = yigit_contact(x_bit, v_bit, theta, omega, x_rock, rop, kc, cc, s0, nb,
                                   MUB_RB, B1, B2, B3, 0.0)
    assert (w2, t2, s2, c2) == (wob, 0.0, 0.0, 1.0)
    # off the face: everything zero (bit bounce)
    assert yigit_contact(x_face - 1e-6, 0.0, theta, omega, x_rock, rop, kc, cc, s0, nb,
                         MUB_RB, B1, B2, B3, 1.0) == (0.0, 0.0, 0.0, 0.0)
    # penetrating but lifting off faster than the damper allows: WOB <= 0 -> open
    assert yigit_contact(x_face + 1e-6, -1.0, theta, omega, x_rock, rop, kc, cc, s0, nb,
                         MUB_RB, B1, B2, B3, 1.0) == (0.0, 0.0, 0.0, 0.0)


def test_default_linear_rop_20_m_per_h():
    kr = 5.9e-9  # m/(N rad) [DEF/CALC]
    rop = linear_rop(60.0e3, 150 * RPM, kr)
    # MODEL.md 4: 20 m/h at 60 kN and 150 rpm; measured 20.02 m/h (K_r is rounded)
    assert rop * HOUR == pytest.approx(20.0, rel=0.01)
    # ROP = K_r WOB W exactly
    assert rop == pytest.approx(kr * 60.0e3 * 150 * RPM, rel=1e-15)
    # no drilling off bottom or turning backwards
    assert linear_rop(0.0, 150 * RPM, kr) == 0.0
    assert linear_rop(60.0e3, 0.0, kr) == 0.0
    assert linear_rop(60.0e3, -1.0, kr) == 0.0


# ----------------------------------------------------------------------------------------
# Detournay-Defourny depth-of-cut law
# ----------------------------------------------------------------------------------------
# Illustrative drag bit (docs/theory/bit_rock.md): 8-3/4 in bit, a medium-strength rock.
A_B = 0.1111  # m, bit radius
EPS = 150.0e6  # Pa, intrinsic specific energy
ZETA = 0.7  # cutting-force ratio
SIGMA = 60.0e6  # Pa, contact stress under the wear flats
ELL = 2.0e-3  # m, total wear-flat length
MU = 0.3  # wear-flat friction
GAMMA = 1.0  # bit geometry number
OMEGA_S = 0.05  # rad/s, sign regularisation
WF_STAR = A_B * ELL * SIGMA  # 13.33 kN
DET = (A_B, EPS, ZETA, SIGMA, ELL, MU, GAMMA, OMEGA_S)


def law(wob, omega):
    return detournay_law(wob, omega, *DET)


@pytest.mark.parametrize("wob", [1.0, 0.3 * WF_STAR, 0.999 * WF_STAR, WF_STAR])
@pytest.mark.parametrize("omega", [0.01, 1.0, 150 * RPM])
def test_detournay_no_cutting_below_wf_star(wob, omega):
    tob, _slope, rop, d, wf = law(wob, omega)
    # phase I: the wear flats carry all the weight, nothing is cut
    assert d == 0.0 and rop == 0.0
    assert wf == wob
    # pure friction: TOB proportional to WOB (rounding only) ...
    assert law(0.5 * wob, omega)[0] == pytest.approx(0.5 * tob, rel=1e-12)
    # ... rising with the speed to the frictional-contact torque of Detournay & Defourny
    # (1992), T = mu gamma a W / 2, once the sign regularisation has saturated
    fast = law(wob, 150 * RPM)[0]  # tanh(314) = 1 to double precision
    assert fast == pytest.approx(0.5 * MU * GAMMA * A_B * wob, rel=1e-13)
    assert 0.0 < tob <= fast
    if omega < 5 * OMEGA_S:  # still on the regularisation ramp: strictly below
        assert tob < law(wob, 2 * omega)[0] < fast


def test_detournay_depth_of_cut_linear_above_wf_star():
    omega = 150 * RPM
    wobs = WF_STAR + np.array([1.0, 1.0e3, 1.0e4, 3.0e4, 4.667e4, 1.0e5])
    out = np.array([law(w, omega) for w in wobs])
    d, rop, wf = out[:, 3], out[:, 2], out[:, 4]
    # d = (WOB - W_f*) / (zeta a eps): rounding only
    np.testing.assert_allclose(d, (wobs - WF_STAR) / (ZETA * A_B * EPS), rtol=1e-12)
    np.testing.assert_allclose(wf, WF_STAR, rtol=1e-15)
    # a straight line through (W_f*, 0): fit slope and intercept; rounding only
    slope, intercept = np.polyfit(wobs, d, 1)
    assert slope == pytest.approx(1.0 / (ZETA * A_B * EPS), rel=1e-9)
    assert -intercept / slope == pytest.approx(WF_STAR, rel=1e-9)
    # ROP = d W / (2 pi): rounding only
    np.testing.assert_allclose(rop, d * omega / (2 * math.pi), rtol=1e-14)
    # 60 kN at 150 rpm: d = 4.0 mm/rev and ROP = 36 m/h for this rock (hand values)
    _t, _s, rop60, d60, _wf = law(60.0e3, omega)
    assert d60 == pytest.approx(4.00e-3, rel=2e-3)  # 3 digits of the hand value 4.003e-3
    assert rop60 * HOUR == pytest.approx(36.0, rel=2e-3)  # 36.03 m/h


@pytest.mark.parametrize("wob", [2.0e4, 6.0e4, 1.2e5])
def test_detournay_torque_consistent_with_equations(wob):
    omega = 150 * RPM  # tanh(314) = 1 to double precision: H = S = 1
    tob, _slope, rop, d, wf = law(wob, omega)
    # TOB = 1/2 a^2 eps d + 1/2 mu gamma a W_f*: rounding only
    assert tob == pytest.approx(0.5 * A_B**2 * EPS * d + 0.5 * MU * GAMMA * A_B * WF_STAR,
                                rel=1e-13)
    # the E-S diagram of Detournay & Defourny: E = 2 TOB/(a^2 d), S = WOB/(a d) lie on the
    # friction line E = (1 - mu gamma zeta) eps + mu gamma S; rounding only
    E = 2.0 * tob / (A_B**2 * d)
    S = wob / (A_B * d)
    assert E == pytest.approx((1.0 - MU * GAMMA * ZETA) * EPS + MU * GAMMA * S, rel=1e-12)
    # the cutting power is eps times the rate of rock removed: T_c W = eps pi a^2 ROP
    t_cut = tob - 0.5 * MU * GAMMA * A_B * wf
    assert t_cut * omega == pytest.approx(EPS * math.pi * A_B**2 * rop, rel=1e-12)


def test_detournay_continuous_at_wf_star():
    omega = 2.0
    below = law(WF_STAR * (1 - 1e-12), omega)
    above = law(WF_STAR * (1 + 1e-12), omega)
    # TOB and ROP are continuous in WOB at the onset of cutting (differences ~1e-12 relative)
    assert above[0] == pytest.approx(below[0], rel=1e-10)
    assert abs(above[2] - below[2]) < 1e-15


@pytest.mark.parametrize("wob", [0.5 * WF_STAR, 6.0e4])
@pytest.mark.parametrize("omega", [-0.5, -0.02, 0.003, 0.02, 0.05, 0.2, 2.0])
def test_detournay_slope_matches_finite_difference(wob, omega):
    _t, slope, _r, _d, _wf = law(wob, omega)
    h = 1e-7
    fd = (law(wob, omega + h)[0] - law(wob, omega - h)[0]) / (2.0 * h)
    scale = 0.5 * (A_B**2 * EPS * law(wob, omega)[3] + MU * GAMMA * A_B * WF_STAR) / OMEGA_S
    # central difference with h = 1e-7 rad/s (none of the points is within h of the kink
    # at 0): truncation h^2 T'''/6 ~ 1e-10 scale, rounding 1e-16 TOB / h ~ 1e-8 scale
    assert slope == pytest.approx(fd, rel=1e-6, abs=1e-7 * scale)


def test_detournay_slope_one_sided_at_zero():
    """At W = 0 the returned slope is the backward (friction only) one, >= 0 on both sides."""
    wob = 6.0e4
    _t, slope0, _r, d, wf = law(wob, 0.0)
    t_fric = 0.5 * MU * GAMMA * A_B * wf
    t_cut = 0.5 * A_B**2 * EPS * d
    assert slope0 == pytest.approx(t_fric / OMEGA_S, rel=1e-14)
    assert law(wob, 1e-12)[1] == pytest.approx((t_fric + t_cut) / OMEGA_S, rel=1e-9)


@pytest.mark.parametrize("omega", [1e-3, 0.01, 0.05, 0.3, 5.0])
def test_detournay_sign_regularisation_odd(omega):
    # below W_f* the torque is all friction: exactly odd in W
    wob = 0.7 * WF_STAR
    assert law(wob, -omega)[0] == -law(wob, omega)[0]
    assert law(wob, -omega)[1] == law(wob, omega)[1]  # even slope
    # above W_f*: the friction part is odd, the cutting part is off for W <= 0
    wob = 6.0e4
    tp, _sp, rp, d, wf = law(wob, omega)
    tm, _sm, rm, _d, _wf = law(wob, -omega)
    s = math.tanh(omega / OMEGA_S)
    t_fric = 0.5 * MU * GAMMA * A_B * wf
    t_cut = 0.5 * A_B**2 * EPS * d
    assert tm == pytest.approx(-t_fric * s, rel=1e-14)  # rounding only
    assert tp + tm == pytest.approx(t_cut * s, rel=1e-12)  # rounding only
    assert rm == 0.0 and rp > 0.0
    # at rest: no torque at all (no backward creep of a bit standing still)
    assert law(wob, 0.0)[0] == 0.0 and law(wob, 0.0)[2] == 0.0


def test_detournay_contact_wob_and_switches():
    kc, cc = 1.0e8, 2.0e5
    x_rock, rop_prev = 10.0, 4.0e-3
    x_bit, v_bit, omega = x_rock + 5.0e-4, 6.0e-3, 150 * RPM
    wob, tob, slope, contact, rop = detournay_contact(x_bit, v_bit, 0.7, omega, x_rock,
                                                      rop_prev, kc, cc, *DET)
    # WOB = k_c (x_b - x_f) + c_c (v_b - ROP_prev): rounding of x_bit - x_rock only
    assert wob == pytest.approx(kc * 5.0e-4 + cc * (v_bit - rop_prev), rel=1e-10)
    assert contact == 1.0
    # everything else is detournay_law at that WOB, bit-for-bit
    t2, s2, r2, _d, _wf = law(wob, omega)
    assert (tob, slope, rop) == (t2, s2, r2)
    # the face is flat: theta_bit does not matter
    assert detournay_contact(x_bit, v_bit, 123.4, omega, x_rock, rop_prev, kc, cc,
                             *DET) == (wob, tob, slope, contact, rop)
    # off the face, or lifting off faster than the damper allows: open contact, all zero
    zero = (0.0, 0.0, 0.0, 0.0, 0.0)
    assert detournay_contact(x_rock - 1e-6, 0.0, 0.0, omega, x_rock, rop_prev, kc, cc,
                             *DET) == zero
    assert detournay_contact(x_rock + 1e-6, -1.0, 0.0, omega, x_rock, rop_prev, kc, cc,
                             *DET) == zero


@njit
def _steady_drilling(w0, m, omega, kc, cc, a, eps, zeta, sigma, ell, mu, gamma, omega_s, h,
                     n):
    """Rigid bit pushed by W0 at a held speed; the face advances at the ROP (as step.py)."""
    x = w0 / kc
    v = 0.0
    x_rock = 0.0
    rop = 0.0
    wob = 0.0
    for _ in range(n):
        wob, _tob, _slope, _c, rop_new = detournay_contact(x, v, 0.0, omega, x_rock, rop,
                                                           kc, cc, a, eps, zeta, sigma, ell,
                                                           mu, gamma, omega_s)
        # m dv/dt = W0 - WOB
        v += h * (w0 - wob) / m
        x += h * v
        x_rock += h * rop_new
        rop = rop_new
    return wob, v, rop


def test_detournay_steady_drilling_bit_follows_face():
    w0, m, omega = 60.0e3, 3000.0, 150 * RPM
    kc = 1.0e8
    cc = 2.0 * 0.5 * math.sqrt(kc * m)  # zeta_c = 0.5: settles in ~0.1 s
    wob, v, rop = _steady_drilling(w0, m, omega, kc, cc, *DET, 1e-5, 100_000)
    _t, _s, rop_law, _d, _wf = law(w0, omega)
    # after 1 s (about 20 decay times of the bit on the contact spring, which ROP feedback
    # damps further) the bit carries W0 and advances with the face at the law's ROP;
    # 1e-6 leaves room for the residual transient
    assert wob == pytest.approx(w0, rel=1e-6)
    assert rop == pytest.approx(rop_law, rel=1e-6)
    assert v == pytest.approx(rop_law, rel=1e-6)
