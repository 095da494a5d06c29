"""The static slack-off with Mitchell's helical contact force against references that
share no code with drillsim.torque_drag: closed forms for a uniform lateral (the ODE is
then dF/ds = μ w below F_h and μ (w + k F²) above, k = r / (4 E I)), and an independent
integration (scipy solve_ivp, continuous geometry, the switch located by an event) of a
J-well slacking off on bottom.

Every tolerance is stated with its reason.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from drillsim.torque_drag import lockup_wob, torque_drag
from tests.factories import (
    BUILD_RATE,
    DP_ID,
    DP_OD,
    E_STEEL,
    HOLE,
    KOP,
    LATERAL,
    inclined_bundle,
    j_well_bundle,
)

TJ_OD = 0.15875  # m
W_B = 229.4  # N/m
MU = 0.25
EI = E_STEEL * math.pi / 64.0 * (DP_OD**4 - DP_ID**4)  # N m²
R = 0.5 * (HOLE - TJ_OD)  # m
K = R / (4.0 * EI)  # 1/N per m: w_c = K F²
F_H = 2.0 * math.sqrt(2.0) * math.sqrt(EI * W_B / R)  # N, Chen-Cheatham at 90°


def _lateral(length: float, n: int):
    return inclined_bundle(n, length, 0.5 * math.pi, weight_per_length=W_B, mu=MU,
                           contact_radius=0.5 * TJ_OD)


def _lateral_compression(s: float, wob: float) -> float:
    """Closed-form compression at distance s above the bit of a slacking-off lateral."""
    s_h = max(0.0, (F_H - wob) / (MU * W_B))  # where F reaches F_h
    if s <= s_h:
        # F = WOB + μ w s
        return wob + MU * W_B * s
    F0 = max(wob, F_H)
    a = math.sqrt(W_B / K)
    # F = sqrt(w/k) tan(μ sqrt(w k) (s − s_h) + atan(F_h sqrt(k/w)))
    return a * math.tan(MU * math.sqrt(W_B * K) * (s - s_h) + math.atan(F0 / a))


@pytest.mark.parametrize("wob", [30e3, 150e3, 250e3])
def test_uniform_lateral_against_the_closed_form(wob):
    length = 1200.0
    b = _lateral(length, 40)
    r = torque_drag(b, wob=wob, buckling="helical_contact")
    s = length - r.md  # distance above the bit
    expected = np.array([_lateral_compression(x, wob) for x in s])
    # The kernel integrates the frozen-segment ODE with 16 RK4 substeps and cuts the
    # substep that crosses F_h at the crossing (60 bisections); the lateral's geometry is
    # exact, so what is left is RK4 truncation: measured < 1e-10 relative. 1e-8 leaves
    # room for other machines' libm.
    np.testing.assert_allclose(-r.buckling.axial_force, expected, rtol=1e-8)
    # the helical interval starts where F = F_h
    s_h = max(0.0, (F_H - wob) / (MU * W_B))
    if s_h < length:
        # the interval ends are interpolated linearly in each segment's end forces, and
        # the force is not linear in a segment that enters the helix (tan-shaped above
        # F_h): within a segment (30 m), measured 3.7 m at 150 kN
        assert r.buckling.helical_intervals == [[0.0, pytest.approx(length - s_h, abs=30.0)]]
    else:  # 30 kN: F reaches 99 kN at the top, below F_h = 219 kN
        assert r.buckling.helical_intervals == []
    # without the contact force the same case is the soft string, F = WOB + μ w s
    plain = torque_drag(b, wob=wob)
    np.testing.assert_allclose(-plain.axial_force_slack_off, wob + MU * W_B * s, rtol=1e-12)
    assert np.array_equal(plain.buckling.axial_force, plain.axial_force_slack_off)


def test_segments_below_the_helical_load_keep_the_soft_string_bits():
    # a case that never reaches F_h is bit for bit the soft-string slack-off
    b = j_well_bundle(30.0, r_c=0.5 * TJ_OD)
    r0 = torque_drag(b, wob=0.0)
    r1 = torque_drag(b, wob=0.0, buckling="helical_contact")
    lateral = b.inc_mean > 1.0
    assert np.all(-r0.axial_force_slack_off[1:][lateral] < F_H)
    assert np.array_equal(r0.axial_force_slack_off[-10:], r1.axial_force_slack_off[-10:])


def test_lockup_of_a_lateral_pushed_from_the_top_closed_form():
    # A lateral pushed at the top with P (the block weight: the hookload reaches 0 when
    # the top compression is P). Going down from the top, atan(F sqrt(k/w)) falls by
    # μ sqrt(w k) per metre in the helix, then F falls by μ w per metre: the largest WOB.
    length = 1500.0
    P = 400e3
    b = _lateral(length, 50)
    a = math.sqrt(W_B / K)
    helix = (math.atan(P / a) - math.atan(F_H / a)) / (MU * math.sqrt(W_B * K))
    expected = F_H - MU * W_B * (length - helix)
    assert 0.0 < helix < length and expected > 0.0
    got = lockup_wob(b, P, buckling="helical_contact")
    # bisection to 1 N, plus the RK4 error of the profile (1e-10): 2 N
    assert got == pytest.approx(expected, abs=2.0)
    # without the contact force: WOB = P − μ w L
    assert lockup_wob(b, P) == pytest.approx(P - MU * W_B * length, abs=1.0)


def test_riccati_lock_up_gives_minus_infinity():
    # beyond the length where tan(.) reaches π/2 the compression is unbounded
    wob = F_H
    s_lock = (0.5 * math.pi - math.atan(F_H / math.sqrt(W_B / K))) / (MU * math.sqrt(W_B * K))
    long = torque_drag(_lateral(1.2 * s_lock, 60), wob=wob, buckling="helical_contact")
    assert long.buckling.axial_force[0] == -math.inf
    short = torque_drag(_lateral(0.8 * s_lock, 60), wob=wob, buckling="helical_contact")
    assert math.isfinite(short.buckling.axial_force[0])


# ----------------------------------------------------------------- J-well, by hand


def _critical_helical(s_md: float) -> float:
    """Helical load at MD s of the J-well, continuous geometry (same criteria)."""
    length_build = 0.5 * math.pi / BUILD_RATE
    vertical = 5.55 * (EI * W_B**2) ** (1.0 / 3.0)
    if s_md < KOP:
        return vertical
    if s_md < KOP + length_build:
        inc = (s_md - KOP) * BUILD_RATE
        a = 4.0 * EI * BUILD_RATE / R
        curved = a + math.sqrt(a * a + 4.0 * EI * W_B * math.sin(inc) / R)
        return max(math.sqrt(2.0) * curved, vertical)
    return max(F_H, vertical)


def _inclination(s_md: float) -> float:
    return min(max((s_md - KOP) * BUILD_RATE, 0.0), 0.5 * math.pi)


def _curvature(s_md: float) -> float:
    return BUILD_RATE if KOP < s_md < KOP + 0.5 * math.pi / BUILD_RATE else 0.0


def _hand_slack_off(wob: float) -> float:
    """Axial force at the surface: dT/ds (up) = w cos α − μ (|T α' − w sin α| + k T² H)."""
    total = KOP + 0.5 * math.pi / BUILD_RATE + LATERAL

    def rate(x, y, helical):
        s_md = total - x  # x: distance above the bit
        T = y[0]
        inc = _inclination(s_md)
        n = abs(T * _curvature(s_md) - W_B * math.sin(inc))
        if helical:
            n += K * T * T
        # going up, dT/dx = w cos α − μ n
        return [W_B * math.cos(inc) - MU * n]

    def switch(x, y, helical):
        return y[0] + _critical_helical(total - x)

    switch.terminal = True
    # the switch is left in one direction only: out of the helix T rises through −F_h
    # (+1), into it T falls (−1); so a restart exactly on it does not trigger again
    # the geometry changes at the heel and the KOP: integrate piece by piece
    breaks = [0.0, LATERAL, LATERAL + 0.5 * math.pi / BUILD_RATE, total]
    T = -wob
    x = 0.0
    helical = -T >= _critical_helical(total)
    for end in breaks[1:]:
        while x < end - 1e-9:
            switch.direction = 1.0 if helical else -1.0
            sol = solve_ivp(rate, (x, end), [T], args=(helical,), events=switch,
                            rtol=1e-11, atol=1e-6, max_step=5.0)
            x = float(sol.t[-1])
            T = float(sol.y[0, -1])
            if sol.status == 1:  # crossed the switch: continue on the other side
                helical = not helical
                T = -_critical_helical(total - x)
        helical = -T >= _critical_helical(total - x - 1e-9)
    return T


@pytest.mark.parametrize("wob", [60e3, 150e3])
def test_j_well_slack_off_on_bottom_against_a_hand_integration(wob):
    # 60 kN: the surface still carries 41.5 kN, the lower 830 m of the vertical pipe is a
    # helix (the vertical limit 5.55 (E I w²)^(1/3) is only 19.5 kN); 150 kN: beyond
    # lock-up (the surface would have to push), the lateral is a helix too
    hand = _hand_slack_off(wob)
    b = j_well_bundle(10.0, r_c=0.5 * TJ_OD)
    r = torque_drag(b, wob=wob, buckling="helical_contact")
    assert r.buckling.helical_intervals, "the case must buckle helically"
    # 10 m segments: the build's midpoint-rule geometry and the segment-constant critical
    # loads are the differences, O(ΔL²): measured 0.15 % / 0.017 % / 0.004 % at 30 / 10 /
    # 5 m (150 kN), 0.034 % at 10 m (60 kN); 0.1 % at 10 m. The contact force itself
    # moves the result by 66 % (60 kN) and 94 % (150 kN) of the surface force.
    assert r.axial_force_slack_off[0] == pytest.approx(hand, rel=1e-3)
    plain = torque_drag(b, wob=wob)
    assert abs(plain.axial_force_slack_off[0] - hand) > 0.5 * abs(hand)


def test_j_well_lockup_wob_against_the_hand_integration():
    from scipy.optimize import brentq

    hand = brentq(_hand_slack_off, 0.0, 150e3, xtol=1.0)
    b = j_well_bundle(10.0, r_c=0.5 * TJ_OD)
    # the same 10 m geometry error as above on the slope of T_surface(WOB): measured
    # 76.76 kN, +0.008 % from the hand value; 0.1 %
    assert lockup_wob(b, buckling="helical_contact") == pytest.approx(hand, rel=1e-3)
    # the soft string alone would promise 39 % more
    assert lockup_wob(b) > 1.3 * hand
