"""Verification of the positive-displacement mud motor kernel (MODEL.md 5; check V12).

pdm_torque(Q, w_rel, V_r, eta, R_leak, dp_max) -> (dp, T_m, dT_m/dw_rel) with
    dp  = R_leak (Q - V_r w_rel / 2 pi),  clipped to [-dp_max, dp_max]
    T_m = eta dp V_r / (2 pi)
MODEL.md 5 defaults [DEF]: V_r = 0.015 m3/rev, eta = 0.8, dp_max = 4 MPa,
R_leak = 6.35e8 Pa s/m3, at Q = 400 gpm. Every tolerance is stated with its reason.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from drillsim.kernels.mud_motor import pdm_torque

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm
GPM = 3.785411784e-3 / 60.0  # m3/s per US gallon per minute (1 US gal = 3.785411784 L)

V_R, ETA, DP_MAX, R_LEAK = 0.015, 0.8, 4.0e6, 6.35e8  # MODEL.md 5 [DEF]
Q400 = 400.0 * GPM  # 0.025236 m3/s

# closed forms
W_NOLOAD = 2.0 * math.pi * Q400 / V_R  # rad/s, no-load speed 2 pi Q / V_r
T_STALL = ETA * DP_MAX * V_R / (2.0 * math.pi)  # N m, eta dp_max V_r / (2 pi)
# speed at which dp reaches dp_max: the leakage dp_max / R_leak is lost from the flow
W_STALL = 2.0 * math.pi * (Q400 - DP_MAX / R_LEAK) / V_R  # rad/s
# speed at which the braking dp reaches -dp_max
W_BRAKE = 2.0 * math.pi * (Q400 + DP_MAX / R_LEAK) / V_R  # rad/s
# slope of the line: dT/dw = -eta R_leak V_r^2 / (4 pi^2)
SLOPE = -ETA * R_LEAK * V_R**2 / (4.0 * math.pi**2)  # N m s/rad


def motor(w_rel, flow=Q400):
    return pdm_torque(flow, w_rel, V_R, ETA, R_LEAK, DP_MAX)


def test_v12_no_load_speed():
    w0 = brentq(lambda w: motor(w)[1], 0.5 * W_NOLOAD, 1.1 * W_NOLOAD, xtol=1e-14)
    # the kernel's zero-torque speed is 2 pi Q / V_r to rounding (brentq xtol 1e-14)
    assert w0 == pytest.approx(W_NOLOAD, rel=1e-12)
    # MODEL.md 5 / V12: 100.9 rpm at 400 gpm (rounded to 4 digits; measured 100.94 rpm)
    assert w0 / RPM == pytest.approx(100.9, rel=0.005)
    dp, t, _ = motor(W_NOLOAD)
    assert abs(dp) < 1e-6 * DP_MAX and abs(t) < 1e-6 * T_STALL  # rounding of Q - V_r w/2pi


def test_v12_stall_torque():
    # at w_rel = 0, R_leak Q = 16 MPa > dp_max: the motor is at its stall pressure
    dp, t, dt = motor(0.0)
    assert dp == DP_MAX
    assert dt == 0.0
    # T_m = eta dp_max V_r / (2 pi) to rounding
    assert t == pytest.approx(T_STALL, rel=1e-14)
    # MODEL.md 5 / V12: 7.64 kN m at 4 MPa, eta = 0.8 (3 digits; measured 7.639 kN m)
    assert t / 1e3 == pytest.approx(7.64, rel=0.005)


def test_v12_torque_speed_line_linear():
    # points strictly between the stall-pressure speed and the no-load speed
    ws = np.linspace(W_STALL, W_NOLOAD, 11)[1:-1]
    for w in ws:
        dp, t, dt = motor(w)
        # straight line through (W_STALL, T_STALL) and (W_NOLOAD, 0): rounding only
        line = T_STALL * (W_NOLOAD - w) / (W_NOLOAD - W_STALL)
        assert t == pytest.approx(line, rel=1e-10)
        # the slope returned is the slope of that line, the same at every point
        assert dt == pytest.approx(SLOPE, rel=1e-12)
        assert dt == pytest.approx(-T_STALL / (W_NOLOAD - W_STALL), rel=1e-10)
        # power balance: the shaft gets eta of the hydraulic power of the flow that passes
        # the rotor, the pump flow less the leakage dp / R_leak (T w = eta dp (Q - dp/R))
        assert t * w == pytest.approx(ETA * dp * (Q400 - dp / R_LEAK), rel=1e-10)
        assert 0.0 < dp < DP_MAX
    # below the stall-pressure speed the torque is held at the stall value
    for w in (-1.0, 0.0, 0.5 * W_STALL, 0.999 * W_STALL):
        assert motor(w)[1] == pytest.approx(T_STALL, rel=1e-14)
        assert motor(w)[2] == 0.0


def test_v12_speed_drop_at_stall_pressure():
    """R_leak = 6.35e8 Pa s/m3 gives the 25 % speed drop at dp_max, 400 gpm (MODEL.md 5)."""

    def loaded(w):  # +1 on the line, -1 where dp is held at dp_max
        return 1.0 if motor(w)[2] != 0.0 else -1.0

    lo, hi = 0.5 * W_NOLOAD, W_NOLOAD
    while hi - lo > 1e-12:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if loaded(mid) > 0 else (mid, hi)
    w_kink = 0.5 * (lo + hi)
    # the kink is where the leakage dp_max / R_leak is lost from the flow (bisection 1e-12)
    assert w_kink == pytest.approx(W_STALL, rel=1e-10)
    drop = 1.0 - w_kink / W_NOLOAD
    # closed form 1 - dp_max / (R_leak Q) = 24.96 %; 25 % within 0.1 point (R_leak is
    # quoted to 3 digits)
    assert drop == pytest.approx(DP_MAX / (R_LEAK * Q400), rel=1e-10)
    assert drop == pytest.approx(0.25, abs=1e-3)
    # the same ratio follows from the two closed forms: T_stall / |slope| = w0 - w_stall
    assert T_STALL / -SLOPE == pytest.approx(W_NOLOAD - W_STALL, rel=1e-12)


@pytest.mark.parametrize("frac", [0.1, 0.5, 0.8, 0.9, 1.0, 1.1, 1.2, 1.5, 2.0])
def test_v12_slope_matches_finite_difference(frac):
    w = frac * W_NOLOAD  # from the stall plateau over the line to the braking plateau
    # every point is >= 0.1 rad/s from a kink (W_STALL = 0.750 w0, W_BRAKE = 1.250 w0)
    assert min(abs(w - W_STALL), abs(w - W_BRAKE)) > 0.1
    h = 1e-6
    fd = (motor(w + h)[1] - motor(w - h)[1]) / (2 * h)
    # T is piecewise linear, so the central difference is exact up to rounding,
    # ~1e-16 T_stall / h ~ 1e-6 N m s/rad
    assert motor(w)[2] == pytest.approx(fd, abs=1e-4)


def test_braking_branch_when_overdriven():
    """Rotor faster than no-load speed: dp < 0, the motor pumps and brakes the rotor.

    mud_motor.py deviates from MODEL.md 5 here on purpose (its module docstring): with dp
    clipped at 0 an overdriven rotor would spin free with no torque and keep any
    overspeed forever.
    """
    # antisymmetric about the no-load speed inside the linear range
    for dw in (0.1, 0.5, 1.0, 0.99 * (W_NOLOAD - W_STALL)):
        up = motor(W_NOLOAD + dw)
        down = motor(W_NOLOAD - dw)
        assert up[0] < 0.0 and up[1] < 0.0
        # rounding of Q - V_r w / 2 pi near its zero: 1e-9 of T_stall
        assert up[1] == pytest.approx(-down[1], abs=1e-9 * T_STALL)
        assert up[2] == pytest.approx(SLOPE, rel=1e-12)
        # it absorbs shaft power (T w < 0) and pumps against the flow (dp Q < 0)
        assert up[1] * (W_NOLOAD + dw) < 0.0 and up[0] * Q400 < 0.0
    # the braking pressure is clipped at -dp_max, symmetric with the stall limit
    for w in (1.001 * W_BRAKE, 2.0 * W_BRAKE):
        dp, t, dt = motor(w)
        assert dp == -DP_MAX and dt == 0.0
        assert t == pytest.approx(-T_STALL, rel=1e-14)
    # the brake limit is as far above w0 as the stall-pressure speed is below it
    assert W_BRAKE - W_NOLOAD == pytest.approx(W_NOLOAD - W_STALL, rel=1e-12)


def test_no_flow_rotor_turned_is_a_linear_brake():
    """Pumps off, rotor turned (by the string, or windmilling): pure braking."""
    w_lim = 2.0 * math.pi * DP_MAX / (R_LEAK * V_R)  # 2.64 rad/s builds dp_max
    for w in (0.1, 1.0, 0.99 * w_lim):
        dp, t, dt = motor(w, flow=0.0)
        # a passive linear brake while |dp| < dp_max: the motor pumps against the turning
        # (dp < 0), absorbs shaft power (T w < 0), twice the speed twice the torque, and
        # T = slope * w with the slope of the loaded line (rounding only)
        assert dp < 0.0 and t * w < 0.0
        assert motor(0.5 * w, flow=0.0)[0] == pytest.approx(0.5 * dp, rel=1e-12)
        assert t == pytest.approx(SLOPE * w, rel=1e-12)
        assert dt == pytest.approx(SLOPE, rel=1e-12)
    assert motor(0.0, flow=0.0)[:2] == (0.0, 0.0)
    # beyond the speed that builds dp_max: held at -T_stall
    for w in (1.01 * w_lim, 10.0):
        assert motor(w, flow=0.0)[1] == pytest.approx(-T_STALL, rel=1e-14)
