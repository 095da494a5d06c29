"""Buckling criteria and Mitchell's contact force against their closed forms.

drillsim.buckling evaluates each critical load per segment from the bundle; these tests
rebuild every input by hand (I = π/64 (OD⁴ − ID⁴), w_b = W_b / L, r = (D_hole −
D_contact)/2) and compare with the published formulas. Tolerances: 1e-12 relative where
the code evaluates the same formula in another order (round-off only); exact (==)
where the same expression is evaluated.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drillsim.buckling import (
    BUCKLED_HELICAL,
    BUCKLED_NONE,
    BUCKLED_SINUSOIDAL,
    buckled_code,
    buckled_intervals,
    buckling_limits,
    chen_cheatham,
    dawson_paslay,
    mitchell_contact_force,
    wu_juvkam_wold_curved,
)
from drillsim.kernels.buckling import helical_contact_force
from tests.factories import DP_ID, DP_OD, E_STEEL, HOLE, bundle_from_stations, inclined_bundle

TJ_OD = 0.15875  # m, 6-1/4 in tool joint
EI = E_STEEL * math.pi / 64.0 * (DP_OD**4 - DP_ID**4)  # N m², body of the 4-1/2 in pipe
W_B = 229.4  # N/m
R_TJ = 0.5 * (HOLE - TJ_OD)  # m, radial clearance at the tool joints


def _lateral(inc_deg: float, **kw):
    return inclined_bundle(10, 300.0, math.radians(inc_deg), weight_per_length=W_B,
                           contact_radius=0.5 * TJ_OD, **kw)


@pytest.mark.parametrize("inc_deg", [30.0, 60.0, 90.0])
def test_straight_hole_dawson_paslay_and_chen_cheatham(inc_deg):
    limits = buckling_limits(_lateral(inc_deg))
    q = EI * W_B * math.sin(math.radians(inc_deg)) / R_TJ
    # F_s = 2 sqrt(E I w_b sin a / r) (Dawson & Paslay 1984)
    np.testing.assert_allclose(limits.sinusoidal_critical_load, 2.0 * math.sqrt(q), rtol=1e-12)
    # F_h = 2 sqrt(2) sqrt(E I w_b sin a / r) (Chen, Lin & Cheatham 1990)
    np.testing.assert_allclose(limits.helical_critical_load, 2.0 * math.sqrt(2.0 * q),
                               rtol=1e-12)
    # the clearance uses the tool-joint OD, I the body
    np.testing.assert_allclose(limits.radial_clearance, R_TJ, rtol=1e-15)
    np.testing.assert_allclose(limits.bending_stiffness, EI, rtol=1e-12)


def test_clearance_from_the_body_without_tool_joints():
    b = inclined_bundle(4, 120.0, math.radians(90.0), weight_per_length=W_B)
    limits = buckling_limits(b)
    np.testing.assert_allclose(limits.radial_clearance, 0.5 * (HOLE - DP_OD), rtol=1e-15)


def test_horizontal_well_numbers():
    # the shipped lateral (4-1/2 in DP, 6-1/4 in joints, 8-3/4 in hole): about 155 and
    # 219 kN, the figures docs/theory/buckling.md quotes
    F_s = dawson_paslay(EI, W_B, math.pi / 2, R_TJ)
    assert F_s == pytest.approx(154.7e3, rel=2e-3)
    assert chen_cheatham(EI, W_B, math.pi / 2, R_TJ) == pytest.approx(math.sqrt(2) * F_s,
                                                                      rel=1e-14)


def test_vertical_limit():
    limits = buckling_limits(_lateral(0.0))
    # inclined criteria are 0 at a = 0; the vertical limits 2.55 / 5.55 (E I w_b²)^(1/3)
    # (Wu, Juvkam-Wold & Lu 1993) take over
    base = (EI * W_B**2) ** (1.0 / 3.0)
    np.testing.assert_allclose(limits.sinusoidal_critical_load, 2.55 * base, rtol=1e-12)
    np.testing.assert_allclose(limits.helical_critical_load, 5.55 * base, rtol=1e-12)
    # a few degrees off vertical the larger of the two governs
    small = buckling_limits(_lateral(0.5)).sinusoidal_critical_load[0]
    assert small == pytest.approx(max(2.55 * base, dawson_paslay(EI, W_B, math.radians(0.5),
                                                                  R_TJ)), rel=1e-12)


def test_curved_hole_wu_juvkam_wold():
    # a 10°/30 m build through 60° (one segment per station pair)
    kappa = math.radians(10.0) / 30.0
    md = np.array([0.0, 30.0, 60.0])
    inc = np.radians([55.0, 65.0, 75.0])
    b = bundle_from_stations(md, inc, weight_per_length=W_B, contact_radius=0.5 * TJ_OD)
    limits = buckling_limits(b)
    for i in range(2):
        a = b.inc_mean[i]
        # F_s = (4 E I κ / r)[1 + sqrt(1 + r w_b sin a / (4 E I κ²))]
        closed = 4 * EI * kappa / R_TJ * (1 + math.sqrt(1 + R_TJ * W_B * math.sin(a)
                                                        / (4 * EI * kappa**2)))
        assert limits.sinusoidal_critical_load[i] == pytest.approx(closed, rel=1e-12)
        assert limits.helical_critical_load[i] == pytest.approx(math.sqrt(2) * closed,
                                                                rel=1e-12)
        # a build holds the pipe down: far above the straight-hole load
        assert closed > 3.0 * dawson_paslay(EI, W_B, a, R_TJ)
    # a drop lowers it; κ → 0 gives Dawson-Paslay
    a = math.radians(60.0)
    assert wu_juvkam_wold_curved(EI, W_B, a, R_TJ, -kappa) < dawson_paslay(EI, W_B, a, R_TJ)
    assert wu_juvkam_wold_curved(EI, W_B, a, R_TJ, 1e-12) == pytest.approx(
        dawson_paslay(EI, W_B, a, R_TJ), rel=1e-6)


def test_stabilizer_cannot_buckle():
    b = _lateral(90.0)
    b.contact_radius[3] = 0.5 * HOLE  # full gauge
    limits = buckling_limits(b)
    assert math.isinf(limits.sinusoidal_critical_load[3])
    assert math.isinf(limits.helical_critical_load[3])
    assert limits.helical_contact_coefficient[3] == 0.0


def test_mitchell_contact_force_closed_form():
    F = np.array([0.0, 1e5, 2.5e5, 4e5])
    # w_c = r F² / (4 E I) (Mitchell 1986)
    expected = R_TJ * F**2 / (4.0 * EI)
    np.testing.assert_allclose(mitchell_contact_force(F, R_TJ, EI), expected, rtol=1e-15)
    # at Chen-Cheatham's load the helix presses with 2 w_b sin a per length
    F_h = chen_cheatham(EI, W_B, math.pi / 2, R_TJ)
    assert mitchell_contact_force(F_h, R_TJ, EI) == pytest.approx(2.0 * W_B, rel=1e-12)
    # the kernel's term per segment: k_h T² = r L F² / (4 E I) beyond F_h, 0 before
    limits = buckling_limits(_lateral(90.0))
    k_h = limits.helical_contact_coefficient[0]
    assert k_h == pytest.approx(R_TJ * 30.0 / (4.0 * EI), rel=1e-12)
    f_h = limits.helical_critical_load[0]
    T = -1.2 * f_h
    assert helical_contact_force(T, f_h, k_h) == pytest.approx(
        30.0 * mitchell_contact_force(-T, R_TJ, EI), rel=1e-12)
    assert helical_contact_force(-0.99 * f_h, f_h, k_h) == 0.0
    assert helical_contact_force(1e6, f_h, k_h) == 0.0  # tension


def test_codes_and_intervals():
    limits = buckling_limits(_lateral(90.0))
    F_s = limits.sinusoidal_critical_load[0]
    F_h = limits.helical_critical_load[0]
    codes = buckled_code(np.array([1e5, -0.5 * F_s, -F_s, -0.5 * (F_s + F_h), -F_h,
                                   -2 * F_h, 0.0, 0.0, 0.0, 0.0]), limits)
    assert codes.tolist()[:6] == [BUCKLED_NONE, BUCKLED_NONE, BUCKLED_SINUSOIDAL,
                                  BUCKLED_SINUSOIDAL, BUCKLED_HELICAL, BUCKLED_HELICAL]
    # compression linear from 0 at MD 0 to 2 F_h at MD 300: helical from MD 150
    md = np.linspace(0.0, 300.0, 11)
    T = -2.0 * F_h * md / 300.0
    hel = buckled_intervals(md, T, limits.helical_critical_load)
    assert len(hel) == 1 and hel[0][0] == pytest.approx(150.0, rel=1e-12)
    assert hel[0][1] == 300.0
    sin = buckled_intervals(md, T, limits.sinusoidal_critical_load)
    assert sin[0][0] == pytest.approx(150.0 / math.sqrt(2.0), rel=1e-12)
