"""Verification of the static soft-string model against closed forms (MODEL.md 11 V3-V5).

Each tolerance is stated with its reason. The per-segment scheme is exact for the frozen
segment geometry (see drillsim/torque_drag.py), so straight sections and the capstan are
exact to rounding; in a build the only error is the midpoint-rule geometry, O(ΔL²).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from drillsim.torque_drag import (
    friction_free_tension,
    normal_force_scalar,
    segment_normal_force,
    torque_drag,
)
from tests.factories import (
    BUILD_RATE,
    KOP,
    LATERAL,
    R_C,
    W_B,
    bundle_from_stations,
    inclined_bundle,
    j_well_bundle,
    uniform_pipe_bundle,
)

RADIUS = 1.0 / BUILD_RATE  # m, R = 30 / (10° in rad) = 171.887 m
L_BUILD = 0.5 * math.pi * RADIUS  # m, 270 m


# ---------------------------------------------------------------------------------------
# normal-force formula (MODEL.md 2.1 sign convention)
# ---------------------------------------------------------------------------------------


def test_normal_force_sign_convention_build_under_tension_subtracts():
    # build (Δα > 0) under tension: N = |T Δα − W sin ᾱ|, the terms subtract
    T, W, a, da = 1.0e5, 2000.0, math.radians(45.0), math.radians(5.0)
    expected = abs(T * da - W * math.sin(a))
    assert segment_normal_force(T, W, a, da, 0.0) == pytest.approx(expected, rel=1e-15)
    # under compression the two add
    assert segment_normal_force(-T, W, a, da, 0.0) == pytest.approx(
        T * da + W * math.sin(a), rel=1e-15)
    # numpy version and the jitted scalar twin agree, arrays broadcast
    Ts = np.array([-1e5, 0.0, 3e4, 2e5])
    got = segment_normal_force(Ts, W, a, da, 0.02)
    twin = np.array([normal_force_scalar(t, W, a, da, 0.02) for t in Ts])
    np.testing.assert_allclose(got, twin, rtol=1e-14)


def test_dynamic_kernel_follows_the_same_sign_convention():
    """The dynamic model's normal force (drillsim.kernels.normal_force) against physics,
    not its formula: in a build, a tension T = W sin a / da lifts the pipe off the low
    side exactly as far as gravity pushes it down (N = 0); more tension presses it on the
    high side, linearly; compression and slack always press, with N growing with |T|."""
    from drillsim.kernels.normal_force import soft_string_normal_force as n_dyn

    W, a, da = 2000.0, math.radians(45.0), math.radians(5.0)
    sin_a = math.sin(a)
    t_float = W * sin_a / da  # the tension at which the pipe floats
    assert n_dyn(t_float, W, sin_a, da, 0.0) == pytest.approx(0.0, abs=1e-9 * W)
    # slack pipe: its weight only
    assert n_dyn(0.0, W, sin_a, da, 0.0) == pytest.approx(W * sin_a, rel=1e-15)
    # between slack and floating the contact force falls; beyond, it rises again
    tensions = np.linspace(0.0, 3 * t_float, 31)
    forces = np.array([n_dyn(t, W, sin_a, da, 0.0) for t in tensions])
    k = int(np.argmin(forces))
    assert tensions[k] == pytest.approx(t_float, rel=1e-12)
    assert np.all(np.diff(forces[: k + 1]) < 0) and np.all(np.diff(forces[k:]) > 0)
    # under compression the curvature adds to the weight: more than the slack value
    for t in (-1e3, -1e4, -1e5):
        assert n_dyn(t, W, sin_a, da, 0.0) > W * sin_a
    # a drop (da < 0) under tension: both push the same way
    assert n_dyn(t_float, W, sin_a, -da, 0.0) == pytest.approx(2 * W * sin_a, rel=1e-12)


# ---------------------------------------------------------------------------------------
# V3 capstan
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("plane", ["inclination", "azimuth"])
@pytest.mark.parametrize("n_seg", [3, 9, 90])
def test_v3_capstan(plane, n_seg):
    """Weightless pipe through a 90° bend: T_out/T_in = e^{μΔα} = 1.60198 (μ = 0.3)."""
    mu = 0.3
    md = np.linspace(0.0, L_BUILD, n_seg + 1)
    if plane == "inclination":
        # vertical build 0 → 90°: 2-D branch (exact exponential per segment)
        inc, azi = md / RADIUS, np.zeros_like(md)
    else:
        # horizontal turn 0 → 90° in azimuth: the 3-D RK4 branch
        inc, azi = np.full_like(md, 0.5 * math.pi), md / RADIUS
    b = bundle_from_stations(md, inc, azi, weight_per_length=0.0, mu=mu)
    t_in = 1.0e5
    res = torque_drag(b, wob=-t_in)  # tension T_in pulled at the lower end
    ratio = res.pick_up_hookload / t_in
    # the spec's printed value
    assert math.exp(mu * math.pi / 2) == pytest.approx(1.60198, abs=5e-6)
    # acceptance 0.1 % (MODEL.md V3); the scheme is exact for the capstan, so the
    # measured error is rounding (2-D: 1e-12) or RK4 truncation (3-D, four substeps per
    # segment: ~1e-8 for 3 segments of 30°; 1e-5 bounds it)
    assert ratio == pytest.approx(math.exp(mu * math.pi / 2), rel=1e-3)
    tight = 1e-12 if plane == "inclination" else 1e-5
    assert ratio == pytest.approx(math.exp(mu * math.pi / 2), rel=tight)
    # slack-off through the bend: T_out/T_in = e^{−μΔα}
    assert res.slack_off_hookload / t_in == pytest.approx(math.exp(-mu * math.pi / 2),
                                                          rel=tight)


# ---------------------------------------------------------------------------------------
# V4 straight inclined sections
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("inc_deg", [0.0, 15.0, 45.0, 60.0, 87.0, 90.0])
@pytest.mark.parametrize("t_bot", [0.0, -40e3, 60e3])
def test_v4_straight_inclined(inc_deg, t_bot):
    """T_top = T_bot + wL(cos α ± μ sin α); rotating torque μ w L sin α r_c."""
    mu, w, L, r_c, n = 0.27, W_B, 1234.0, R_C, 17
    alpha = math.radians(inc_deg)
    b = inclined_bundle(n, L, alpha, weight_per_length=w, mu=mu, contact_radius=r_c)
    res = torque_drag(b, wob=-t_bot, tob=1500.0)
    pu = t_bot + w * L * (math.cos(alpha) + mu * math.sin(alpha))
    so = t_bot + w * L * (math.cos(alpha) - mu * math.sin(alpha))
    rot = t_bot + w * L * math.cos(alpha)
    torque = 1500.0 + mu * w * L * math.sin(alpha) * r_c
    # "exact to rounding": a straight segment has a constant N = W sin α, each step is
    # exact, and 17 sums of ~1e5 N lose at most a few ulp; 1e-12 relative to the total
    # hookload scale (w L) leaves room for that and nothing else
    scale = w * L
    assert res.pick_up_hookload == pytest.approx(pu, abs=1e-12 * scale)
    assert res.slack_off_hookload == pytest.approx(so, abs=1e-12 * scale)
    assert res.rotating_hookload == pytest.approx(rot, abs=1e-12 * scale)
    assert res.off_bottom_torque == pytest.approx(torque, abs=1e-12 * scale * r_c)
    # vertical: no contact, no friction torque
    if inc_deg == 0.0:
        assert res.off_bottom_torque == pytest.approx(1500.0, abs=1e-9)
        assert np.all(res.normal_force_rotating == 0.0)
    # profiles: linear in MD, ends at the bit
    frac = (b.md_bottom[-1] - res.md) / L
    np.testing.assert_allclose(res.axial_force_pick_up, t_bot + frac * (pu - t_bot),
                               atol=1e-12 * scale)
    assert res.axial_force_rotating[-1] == t_bot
    assert res.torque_rotating[-1] == 1500.0


# ---------------------------------------------------------------------------------------
# V5 J-well
# ---------------------------------------------------------------------------------------


def _v5_build_tension(u, t_heel, mu, w, radius):
    """Closed-form axial force in the build at u = π/2 − α (from the heel, going up), N.

    Both pick-up (n = T/R − w sin α > 0) and slack-off (T < 0, n = w sin α − T/R) give
    dT/du = μ T + R w (sin u − μ cos u), whose solution is
    T(u) = (T_heel + a R w) e^{μu} − R w (b sin u + a cos u),
    a = (1 − μ²)/(1 + μ²), b = 2μ/(1 + μ²); at u = π/2 it is MODEL.md V5's
    T_KOP = T_heel e + R w (a e − b), e = exp(μπ/2).
    """
    a = (1 - mu**2) / (1 + mu**2)
    b = 2 * mu / (1 + mu**2)
    return (t_heel + a * radius * w) * np.exp(mu * u) - radius * w * (b * np.sin(u)
                                                                        + a * np.cos(u))


def v5_closed_form(mu, w=W_B, r_c=R_C, radius=RADIUS, l_v=KOP, l_h=LATERAL):
    """MODEL.md V5 closed form: hookloads (N) and off-bottom torque (N m), validity checked."""
    a = (1 - mu**2) / (1 + mu**2)
    b = 2 * mu / (1 + mu**2)
    e = math.exp(mu * math.pi / 2)
    out = {}
    u = np.linspace(0.0, 0.5 * math.pi, 2001)
    alpha = 0.5 * math.pi - u
    for mode, sign in (("pick_up", 1.0), ("slack_off", -1.0)):
        # lateral, bit off bottom: T_heel = ± μ w L_h
        t_heel = sign * mu * w * l_h
        # T_KOP = T_heel e + R w (a e − b)
        t_kop = t_heel * e + radius * w * (a * e - b)
        # the closed form holds only while the contact side does not change:
        # PU needs T/R > w sin α throughout, SO needs T < 0 throughout
        t_arc = _v5_build_tension(u, t_heel, mu, w, radius)
        assert t_arc[-1] == pytest.approx(t_kop, rel=1e-12)
        if sign > 0:
            assert np.all(t_arc / radius > w * np.sin(alpha)), "PU closed form invalid"
        else:
            assert np.all(t_arc < 0.0), "SO closed form invalid"
        # T_surf = T_KOP + w L_v
        out[mode] = t_kop + w * l_v
        out[mode + "_kop"] = t_kop
    out["rotating"] = w * (l_v + radius)  # w × TVD
    # M = μ r_c w [L_h + R(π/6 + √3 − 2 + √3 − π/3)]
    s3 = math.sqrt(3.0)
    out["torque"] = mu * r_c * w * (l_h + radius * (math.pi / 6 + s3 - 2 + s3 - math.pi / 3))
    return out


def _rel_errors(mu, seg_len):
    ref = v5_closed_form(mu)
    res = torque_drag(j_well_bundle(seg_len, mu=mu))
    got = {"pick_up": res.pick_up_hookload, "slack_off": res.slack_off_hookload,
           "rotating": res.rotating_hookload, "torque": res.off_bottom_torque}
    return {k: abs(got[k] / ref[k] - 1.0) for k in got}, got


# MODEL.md V5 table: (μ, PU kN, SO kN, torque kN m); rotating 291.8 kN for all
V5_TABLE = [(0.20, 381.2, 192.8, 4.36), (0.25, 412.7, 157.9, 5.45), (0.30, 448.7, 118.0, 6.54)]


@pytest.mark.reference
def test_v5_closed_form_reproduces_table():
    """Reference only: our closed form against the printed table, to its precision."""
    for mu, pu, so, tq in V5_TABLE:
        ref = v5_closed_form(mu)
        # half a unit of the last printed digit
        assert ref["pick_up"] / 1e3 == pytest.approx(pu, abs=0.05)
        assert ref["slack_off"] / 1e3 == pytest.approx(so, abs=0.05)
        assert ref["rotating"] / 1e3 == pytest.approx(291.8, abs=0.05)
        assert ref["torque"] / 1e3 == pytest.approx(tq, abs=0.005)
    ref = v5_closed_form(0.25)
    assert ref["pick_up_kop"] / 1e3 == pytest.approx(160.4, abs=0.05)
    assert ref["slack_off_kop"] / 1e3 == pytest.approx(-94.4, abs=0.05)
    # the bracket π/6 + √3 − 2 + √3 − π/3 = 0.94050; MODEL.md prints 0.9406, a rounding
    # slip of 1e-4 that moves the torque by 0.1 N m (below the table's precision)
    s3 = math.sqrt(3.0)
    assert math.pi / 6 + s3 - 2 + s3 - math.pi / 3 == pytest.approx(0.9406, abs=1.5e-4)
    assert math.pi / 6 + s3 - 2 + s3 - math.pi / 3 == pytest.approx(0.94050, abs=5e-6)


@pytest.mark.reference
def test_v5_closed_form_against_ode():
    """Reference only: the closed form against the Sheppard ODE with |·| solved by RK45."""
    mu = 0.25

    def rhs(s, y, sign):
        # s: distance up from the heel along the arc; α = π/2 − s/R
        alpha = 0.5 * math.pi - s / RADIUS
        # dT/ds = w cos α ± μ |T/R − w sin α|
        return [W_B * math.cos(alpha) + sign * mu * abs(y[0] / RADIUS
                                                           - W_B * math.sin(alpha))]

    ref = v5_closed_form(mu)
    for mode, sign in (("pick_up", 1.0), ("slack_off", -1.0)):
        sol = solve_ivp(rhs, (0.0, L_BUILD), [sign * mu * W_B * LATERAL], args=(sign,),
                        rtol=1e-11, atol=1e-6)
        # tight ODE tolerances: agreement to 1e-8 checks the algebra of the closed form
        assert sol.y[0, -1] == pytest.approx(ref[mode + "_kop"], rel=1e-8)


@pytest.mark.parametrize("mu", [0.20, 0.25, 0.30])
def test_v5_jwell_30m_segments(mu):
    """30 m segments against the closed form, within 0.5 % (MODEL.md V5 acceptance)."""
    err, got = _rel_errors(mu, 30.0)
    for key, e in err.items():
        # 0.5 %: acceptance of the brief; the frozen-geometry error at 30 m is ~0.01 %
        assert e < 5e-3, (key, e)
    # table values to their printed precision (half a unit of the last digit plus the
    # 30 m discretisation error, < 0.1 kN; 0.005 kN m on the torque)
    row = {r[0]: r for r in V5_TABLE}[mu]
    assert got["pick_up"] / 1e3 == pytest.approx(row[1], abs=0.15)
    assert got["slack_off"] / 1e3 == pytest.approx(row[2], abs=0.15)
    assert got["rotating"] / 1e3 == pytest.approx(291.8, abs=0.15)
    assert got["torque"] / 1e3 == pytest.approx(row[3], abs=0.006)


@pytest.mark.parametrize("mu", [0.20, 0.25, 0.30])
def test_v5_jwell_converges(mu):
    """Error at 10 m ≤ error at 30 m for every quantity, and 3 m within 0.1 %."""
    e30, _ = _rel_errors(mu, 30.0)
    e10, _ = _rel_errors(mu, 10.0)
    e3, _ = _rel_errors(mu, 3.0)
    for key in e30:
        # convergence: a second-order scheme drops the error ~9× from 30 m to 10 m;
        # the 1e-12 absorbs rounding when an error is already at machine level
        assert e10[key] <= e30[key] + 1e-12, (key, e30[key], e10[key])
        # 0.1 %: the brief's 3 m acceptance (measured ~1e-6)
        assert e3[key] < 1e-3, (key, e3[key])


def test_v5_slack_off_stays_in_compression_through_build():
    """The table's SO closed form assumes T < 0 throughout the build: the numerical
    profile confirms it (and the normal force never vanishes there)."""
    res = torque_drag(j_well_bundle(10.0, mu=0.25))
    in_build = (res.md >= KOP) & (res.md <= KOP + L_BUILD)
    assert np.all(res.axial_force_slack_off[in_build] < 0.0)


def test_rotating_profile_equals_friction_free_tension():
    """Rotating axial force = μ = 0 equilibrium of the dynamic model, bit-for-bit."""
    b = j_well_bundle(30.0)
    res = torque_drag(b, wob=60e3, tob=2e3, block_weight=2e5)
    t0 = friction_free_tension(b, wob=60e3)
    np.testing.assert_array_equal(res.axial_force_rotating, t0)
    assert res.rotating_hookload == t0[0] + 2e5
    assert res.axial_force_pick_up[-1] == -60e3
    # μ = 0 overrides collapse all three modes onto the same line
    res0 = torque_drag(b, wob=60e3, mu=0.0)
    np.testing.assert_allclose(res0.axial_force_pick_up, t0, rtol=0, atol=1e-7)
    np.testing.assert_allclose(res0.axial_force_slack_off, t0, rtol=0, atol=1e-7)
    assert res0.off_bottom_torque == 0.0


def test_mu_overrides():
    b = j_well_bundle(30.0, mu=0.25)
    base = torque_drag(b)
    # a per-segment array equal to the bundle's μ gives the same answer
    same = torque_drag(b, mu=np.full(b.n, 0.25))
    assert same.pick_up_hookload == base.pick_up_hookload
    # per-mode override takes precedence over mu
    mixed = torque_drag(b, mu=0.30, mu_pick_up=0.25)
    assert mixed.pick_up_hookload == base.pick_up_hookload
    assert mixed.slack_off_hookload == pytest.approx(v5_closed_form(0.30)["slack_off"],
                                                     rel=5e-3)
    with pytest.raises(ValueError):
        torque_drag(b, mu=np.zeros(b.n + 1))
    with pytest.raises(ValueError):
        torque_drag(b, mu_rotating=-0.1)


def _build_torque_error(n_build):
    md = np.concatenate((np.linspace(0, KOP, 12),
                         np.linspace(KOP, KOP + L_BUILD, n_build + 1)[1:],
                         np.linspace(KOP + L_BUILD, KOP + L_BUILD + LATERAL, 16)[1:]))
    inc = np.clip((md - KOP) / RADIUS, 0.0, 0.5 * math.pi)
    b = bundle_from_stations(md, inc, weight_per_length=W_B, mu=0.25, contact_radius=R_C)
    return abs(torque_drag(b).off_bottom_torque / v5_closed_form(0.25)["torque"] - 1.0)


def test_contact_side_switch_inside_a_segment():
    """Rotating torque in the build: n = w|1 − 2 sin α| changes sign at α = 30°. With
    segment boundaries off 30° (7 and 14 build segments) the switch falls inside a
    segment; the closed-form |linear| integral keeps second-order convergence."""
    e7, e14 = _build_torque_error(7), _build_torque_error(14)
    # 38.6 m segments (Δα = 12.9°): measured 1.0e-3, from the midpoint geometry of the
    # kink segment; 2e-3 bounds it with margin, well inside the 0.5 % acceptance
    assert e7 < 2e-3
    # second order: halving the segment divides the error by ~4 (measured 4.1)
    assert e14 < e7 / 3.0


def test_vertical_pipe_hookload_and_block_weight():
    b = uniform_pipe_bundle(50, 1000.0, weight_per_length=200.0)
    res = torque_drag(b, block_weight=3e5)
    # vertical: all three hookloads are w L + block weight, exact to rounding
    for h in (res.pick_up_hookload, res.slack_off_hookload, res.rotating_hookload):
        assert h == pytest.approx(2e5 + 3e5, rel=1e-14)
    assert res.md[0] == 0.0 and res.md[-1] == 1000.0 and res.md.size == b.n + 1


def test_large_bundle_runs():
    """10,000 segments: the jitted kernel handles it (timing is not asserted)."""
    md = np.linspace(0.0, 10000.0, 10001)
    rng = np.random.default_rng(1)
    inc = np.clip(np.cumsum(rng.normal(0.0, 0.004, md.size)), 0.0, 1.6)
    azi = np.cumsum(rng.normal(0.0, 0.004, md.size))
    b = bundle_from_stations(md, inc, azi, weight_per_length=W_B, mu=0.25)
    res = torque_drag(b, wob=50e3, tob=3e3)
    assert res.axial_force_pick_up.shape == (10001,)
    assert np.all(np.isfinite(res.axial_force_pick_up))
    assert np.all(np.isfinite(res.torque_rotating))
    # friction ordering: pick-up ≥ rotating ≥ slack-off at every point
    assert np.all(res.axial_force_pick_up >= res.axial_force_rotating - 1e-6)
    assert np.all(res.axial_force_slack_off <= res.axial_force_rotating + 1e-6)


def test_segment_step_matches_frozen_ode_including_side_switch():
    """The per-segment update against RK45 (tight tolerances) on the frozen ODE
    dT/dt = W cos ᾱ ± μ sqrt((T Δφ sin ᾱ)² + (T Δα − W sin ᾱ)²), t ∈ [0, 1], for cases
    where the contact switches side inside the segment (T Δα − W sin ᾱ changes sign)."""
    from drillsim.torque_drag import _segment_step

    cases = [
        # (T0, W, ᾱ, Δα, Δφ, sμ): 2-D, T0 Δα < W sin ᾱ at the start, > at the end
        # pick-up in a build, crossing from the low to the high side
        (1.8e4, 8000.0, math.radians(60.0), math.radians(20.0), 0.0, 0.3),
        # slack-off in a drop under compression
        (-2.4e4, 8000.0, math.radians(45.0), math.radians(-15.0), 0.0, -0.3),
        # beyond horizontal (W cos ᾱ < 0): T falls through the switch
        (1.1e4, 6000.0, math.radians(120.0), math.radians(30.0), 0.0, 0.25),
        (1.0e4, 6000.0, math.radians(120.0), math.radians(30.0), 0.0, -0.25),
        # 3-D (RK4 branch), near-switch
        (2.0e4, 8000.0, math.radians(70.0), math.radians(20.0), math.radians(3.0), 0.3),
    ]
    for T0, W, a, da, dp, smu in cases:
        def rhs(t, y):
            return [W * math.cos(a) + smu * normal_force_scalar(y[0], W, a, da, dp)]

        ref = solve_ivp(rhs, (0.0, 1.0), [T0], rtol=1e-12, atol=1e-8, max_step=1e-3).y[0, -1]
        scale = abs(T0) + W
        f_start = T0 * da - W * math.sin(a)
        f_end = ref * da - W * math.sin(a)
        if dp == 0.0:
            assert f_start * f_end < 0.0  # the case does switch side
            # exact kink handling: agreement to the ODE solver's own tolerance
            assert _segment_step(T0, W, a, da, dp, smu) == pytest.approx(ref, abs=1e-8 * scale)
        else:
            # four RK4 substeps over a smooth-but-sharp N(T): measured 4e-8 of the force
            # scale (one step would give 1e-5); 1e-6 leaves margin
            assert _segment_step(T0, W, a, da, dp, smu) == pytest.approx(ref, abs=1e-6 * scale)
