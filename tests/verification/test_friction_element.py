"""Verification of the stick-slip friction element (MODEL.md 1.2, 1.3; checks V1, V2, V8, V9).

Reference values are computed here from the closed forms in MODEL.md 11. Every
tolerance is stated next to its assertion with the reason for it.

One effect explains nearly all of the error left at finite delta0. The element breaks
away when the asperity *spring* force k_a q reaches mu_s N (MODEL.md 1.2). While it
sticks under a load that rises at rate dF/dt, the asperity damper carries
b_a dq/dt = (b_a / k_a) dF/dt. So q reaches delta0 a time
    tau = b_a / k_a = 2 zeta sqrt(m delta0 / (mu_s N))  (= 2 zeta / omega_a)
after the static limit is reached. In V1 this means breakaway at x_s + V tau instead of
x_s. Putting x_s -> x_s + V tau into the V1 closed form reproduces the element to about
3e-4 (the "lag-corrected" checks below). The error therefore goes as sqrt(delta0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.verification import friction_harness as fh


# ----------------------------------------------------------------------------------------
# V1 closed form (MODEL.md 11)
# ----------------------------------------------------------------------------------------
M, K, MU_S, MU_K, V_BELT, G = 1.0, 100.0, 0.5, 0.3, 0.1, 9.81
N_V1 = M * G
ZETA, V_B = 1.0, 1e-4


def v1_closed_form(m, k, mu_s, mu_k, V, N, xs_shift=0.0):
    """MODEL.md V1 formulas. xs_shift moves the breakaway point (lag correction)."""
    x_s = mu_s * N / k + xs_shift
    x_k = mu_k * N / k
    A = x_s - x_k
    w = math.sqrt(k / m)
    B = V / w
    phi = math.atan2(A, B)
    t_stick = 2.0 * A / V
    t_slip = (2.0 * math.pi - 2.0 * phi) / w
    R = math.hypot(A, B)
    return dict(x_s=x_s, x_k=x_k, A=A, t_stick=t_stick, t_slip=t_slip,
                period=t_stick + t_slip, fmax=k * (x_k + R), fmin=k * (x_k - R),
                x_restick=2.0 * x_k - x_s)


def breakaway_lag(m, delta0, mu_s, N, zeta=ZETA):
    """tau = b_a / k_a: how long the damped asperity lags a linearly rising load."""
    return 2.0 * zeta * math.sqrt(m * delta0 / (mu_s * N))


def run_v1(delta0, h, T=4.0, channel=fh.CH_1D, no_armed_rule=False):
    cf = v1_closed_form(M, K, MU_S, MU_K, V_BELT, N_V1)
    (tb, xb, tr, xr, nb, nr, fmax, fmin, xabs, ok, tc, nc) = fh.belt_run(
        channel, delta0, h, T, M, K, MU_S, MU_K, V_BELT, N_V1, ZETA, V_B, no_armed_rule,
        cf["x_k"])
    tb, xb, tr, xr, tc = tb[:nb], xb[:nb], tr[:nr], xr[:nr], tc[:nc]
    res = dict(ok=ok, nb=nb, nr=nr, fmax=fmax, fmin=fmin, xabs=xabs, x_break=xb,
               x_restick=xr, t_break=tb, t_restick=tr)
    if nb >= 2:
        res["period"] = float(np.mean(np.diff(tb)))
        # stick phase i runs from re-stick i to breakaway i + 1
        res["t_stick"] = float(np.mean(tb[1:] - tr[: nb - 1])) if nr >= 1 else math.nan
    if nc >= 2:
        # mode-independent cycle length: x falling through x_k once per slip phase
        res["period_cross"] = float(np.mean(np.diff(tc)))
    return res


@pytest.fixture(scope="module")
def v1_runs():
    # the MODEL.md table: delta0 = 1e-4 / 1e-5 / 1e-6 with h = 1e-5 / 1e-5 / 2e-6
    return {d0: run_v1(d0, h) for d0, h in ((1e-4, 1e-5), (1e-5, 1e-5), (1e-6, 2e-6))}


@pytest.mark.reference
def test_v1_closed_form_reference_numbers():
    """Reference only: the V1 closed form of this file reproduces the MODEL.md table."""
    cf = v1_closed_form(M, K, MU_S, MU_K, V_BELT, N_V1)
    # the formulas reproduce the MODEL.md table (printed to 5 significant digits)
    assert cf["period"] == pytest.approx(0.80083, abs=5e-6)
    assert cf["t_stick"] == pytest.approx(0.39240, abs=5e-6)
    assert cf["t_slip"] == pytest.approx(0.40843, abs=5e-6)
    assert cf["fmax"] == pytest.approx(5.1451, abs=5e-5)
    assert cf["fmin"] == pytest.approx(0.7409, abs=5e-5)


def test_v1_belt_accuracy_at_delta0_1e5(v1_runs):
    cf = v1_closed_form(M, K, MU_S, MU_K, V_BELT, N_V1)
    r = v1_runs[1e-5]
    assert r["ok"] and r["nb"] >= 4 and r["nr"] >= 3
    # one breakaway and one re-stick per cycle, with no chatter
    assert r["nb"] - r["nr"] in (0, 1)
    # acceptance (MODEL.md V1): period within 1 %; force extremes within 1 % of the
    # maximum spring force (measured: +0.57 %, +0.50 %, -0.50 %)
    assert abs(r["period"] / cf["period"] - 1.0) < 0.01
    assert abs(r["fmax"] - cf["fmax"]) < 0.01 * cf["fmax"]
    assert abs(r["fmin"] - cf["fmin"]) < 0.01 * cf["fmax"]
    # the x-crossing cycle length agrees with the breakaway-to-breakaway one: the
    # motion is periodic (to 1e-5 relative, which allows for the interpolated crossings)
    assert r["period_cross"] == pytest.approx(r["period"], rel=1e-5)
    # stick time. The lag tau adds tau to each stick phase, and it lowers the re-stick
    # point by V tau, which adds another tau. So the closed form must hold to 2 tau / t_stick
    # (1.46 % here); the tolerance is 2 % (measured +1.48 %)
    tau = breakaway_lag(M, 1e-5, MU_S, N_V1)
    assert 2 * tau / cf["t_stick"] < 0.015
    assert abs(r["t_stick"] / cf["t_stick"] - 1.0) < 0.02
    # re-stick position x = 2 x_k - x_s. The slip arc is symmetric about x_k, so the element
    # must re-stick at 2 x_k - x_break (its own breakaway point) to better than 1e-3 A. It may
    # differ from the closed form only by the lag shift V tau (1.5 % of A): the tolerance
    # is 2 % of A
    A = cf["A"]
    x_rs = r["x_restick"]
    assert np.all(np.abs(x_rs - (2 * cf["x_k"] - r["x_break"][: len(x_rs)])) < 1e-3 * A)
    assert np.all(np.abs(x_rs - cf["x_restick"]) < 0.02 * A)


def test_v1_convergence_in_delta0(v1_runs):
    cf = v1_closed_form(M, K, MU_S, MU_K, V_BELT, N_V1)
    d0s = (1e-4, 1e-5, 1e-6)
    for key in ("period", "fmax", "fmin", "t_stick"):
        errs = [abs(v1_runs[d0][key] - cf[key]) for d0 in d0s]
        assert errs[0] > errs[1] > errs[2], (key, errs)
    errs = [float(np.max(np.abs(v1_runs[d0]["x_restick"] - cf["x_restick"]))) for d0 in d0s]
    assert errs[0] > errs[1] > errs[2], ("x_restick", errs)
    # the MODEL.md V1 table, printed to 4 significant digits. Period: half a unit in the last
    # digit plus a little (6e-5 s). Forces: 1e-3 N, because the table's fmin at delta0 = 1e-5
    # (0.716) is 6.4e-4 N above the element's 0.7154. All other entries agree to rounding
    table = {1e-4: (0.8155, 5.225, 0.661), 1e-5: (0.8054, 5.171, 0.716),
             1e-6: (0.8023, 5.153, 0.733)}
    for d0, (per, fmx, fmn) in table.items():
        assert v1_runs[d0]["period"] == pytest.approx(per, abs=6e-5)
        assert v1_runs[d0]["fmax"] == pytest.approx(fmx, abs=1e-3)
        assert v1_runs[d0]["fmin"] == pytest.approx(fmn, abs=1e-3)


def test_v1_residual_error_is_the_breakaway_lag(v1_runs):
    # with x_s -> x_s + V tau the closed form matches the element to < 0.1 % at every
    # delta0 (measured <= 3e-4), i.e. no other error source of that size exists
    for d0, r in v1_runs.items():
        tau = breakaway_lag(M, d0, MU_S, N_V1)
        cfl = v1_closed_form(M, K, MU_S, MU_K, V_BELT, N_V1, xs_shift=V_BELT * tau)
        assert r["period"] == pytest.approx(cfl["period"], rel=1e-3)
        assert r["t_stick"] == pytest.approx(cfl["t_stick"], rel=1e-3)
        assert r["fmax"] == pytest.approx(cfl["fmax"], rel=1e-3)
        assert abs(r["fmin"] - cfl["fmin"]) < 1e-3 * cfl["fmax"]


def test_v1_armed_rule(v1_runs):
    cf = v1_closed_form(M, K, MU_S, MU_K, V_BELT, N_V1)
    # MODEL.md 1.2: without the armed rule a ~6 % period error persists. With it (the
    # element as shipped) the error is below 1 % at delta0 = 1e-5 and 0.2 % at 1e-6
    assert abs(v1_runs[1e-5]["period"] / cf["period"] - 1.0) < 0.01
    assert abs(v1_runs[1e-6]["period"] / cf["period"] - 1.0) < 0.003
    # Emulated element without the rule: the harness arms the flag at breakaway, so re-stick is
    # allowed while |u| is still inside the band. It chatters (many breakaways per cycle) and
    # does not converge: measured +5.8 % at delta0 = 1e-6. The cycle is timed by the
    # mode-independent x_k crossing. Threshold 3 %: far outside the converged element's error
    r = run_v1(1e-6, 2e-6, no_armed_rule=True)
    assert r["ok"]
    assert r["nb"] > 3 * v1_runs[1e-6]["nb"]  # chatter: > 3x as many breakaways (75 vs 5)
    assert r["period_cross"] / cf["period"] - 1.0 > 0.03


# ----------------------------------------------------------------------------------------
# V2 - block pushed by a ramp force on a fixed surface
# ----------------------------------------------------------------------------------------
RHO_F = 1.0  # N/s


def test_v2_ramp_breakaway_and_velocity():
    d0, h = 1e-5, 1e-5
    N = N_V1
    t_star = MU_S * N / RHO_F  # 4.905 s
    t_s = t_star + np.array([0.1, 0.3, 0.5, 1.0, 2.0])
    t_b, x_b, v_s, _, _, _ = fh.ramp_push(d0, h, t_star + 2.0 + 10 * h, M, N, MU_S, MU_K,
                                          RHO_F, 1e300, ZETA, V_B, t_s)
    tau = breakaway_lag(M, d0, MU_S, N)  # 2.86 ms
    # breakaway: never before t*. It comes after the asperity has pre-slid delta0 (the
    # load lag tau) plus a few steps of backward-Euler delay. Tolerance: t* + tau +/- 5 h
    # (measured t_b - t* = 2.870 ms = tau + 1.4 h)
    assert t_b >= t_star
    assert abs(t_b - (t_star + tau)) <= 5 * h
    # pre-sliding displacement at breakaway = delta0 (to 1 %: one step of motion h u)
    assert x_b == pytest.approx(d0, rel=0.01)
    # afterwards v(t) = [rho (t^2 - t*^2)/2 - mu_k N (t - t*)]/m. The lag tau offsets v by
    # (mu_s - mu_k) N tau / m = 5.6 mm/s, which is below 1 % once v > 0.56 m/s, i.e. for
    # t - t* >= 0.5 s (measured -0.51 %, -0.23 %, -0.10 % at t* + 0.5, 1, 2 s)
    v_cf = (RHO_F * (t_s**2 - t_star**2) / 2 - MU_K * N * (t_s - t_star)) / M
    late = t_s >= t_star + 0.5 - 1e-9
    assert np.all(np.abs(v_s[late] / v_cf[late] - 1.0) < 0.01)
    # started from the element's own breakaway time the formula holds at every sample, even
    # 0.1 s after breakaway. Tolerance 1e-4 relative for the O(h) time-stepping error and the
    # small velocity at breakaway (measured <= 8e-6)
    v_cf_b = (RHO_F * (t_s**2 - t_b**2) / 2 - MU_K * N * (t_s - t_b)) / M
    assert np.all(np.abs(v_s / v_cf_b - 1.0) < 1e-4)


@pytest.mark.parametrize("frac", [0.9, 0.999])
def test_v2_held_force_below_static_limit_no_creep(frac):
    d0, h = 1e-5, 1e-4
    N = N_V1
    F_hold = frac * MU_S * N
    rho = 5.0
    t_hold = F_hold / rho
    # ramp up to F_hold, hold 1 s for the asperity transient (critically damped, rate
    # omega_a ~ 700 1/s, so e^-700 after 1 s), then 1e5 more steps are recorded
    T = t_hold + 1.0 + 1e5 * h
    t_b, _, _, x_tail, v_tail, x_max = fh.ramp_push(d0, h, T, M, N, MU_S, MU_K, rho, F_hold,
                                                   ZETA, V_B, np.array([T]))
    assert t_b < 0.0  # never broke away
    # displacement is the asperity pre-sliding only: <= delta0, and equal to the elastic value
    # F_hold / k_a = frac delta0 (to 1e-9 relative)
    assert x_max <= d0
    assert x_tail[-1] == pytest.approx(frac * d0, rel=1e-9)
    # no creep: over 1e5 steps x does not move at all (bounds: 1e-20 m, 1e-15 delta0), and
    # |v| is at machine-precision level. The leftover |v| ~ 3e-18 m/s is the rounding residual
    # of P - k_a q (1 ulp of the force) divided by the asperity damping; bound 1e-15 m/s
    assert float(np.max(x_tail) - np.min(x_tail)) <= 1e-20
    assert float(np.max(np.abs(v_tail))) < 1e-15


# ----------------------------------------------------------------------------------------
# V8 - single-DOF torsional stick-slip through the tangential channel of contact_2d
# ----------------------------------------------------------------------------------------
def test_v8_torsional_stick_slip():
    # BHA-like: J = 10 kg m^2, k_t = 500 N m/rad, r_c = 0.1 m, top drive 1 rad/s,
    # N = 5 kN, mu_s = 0.5, mu_k = 0.3 -> T_s = 250 N m, T_k = 150 N m
    J, k_t, r_c, Om, N, mu_s, mu_k = 10.0, 500.0, 0.1, 1.0, 5000.0, 0.5, 0.3
    d0, h = 1e-5, 1e-5
    T_s, T_k = mu_s * N * r_c, mu_k * N * r_c
    # V1 with m -> J, k -> k_t, V -> Omega, mu_s N -> T_s, mu_k N -> T_k (N = 1 in the formula)
    cf = v1_closed_form(J, k_t, T_s, T_k, Om, 1.0)
    tb, tr, nb, nr, tmax, tmin, qax = fh.torsional_run(d0, h, 6.0, J, k_t, r_c, Om, N, mu_s,
                                                       mu_k, ZETA, V_B, 100.0)
    assert nb >= 4 and nr >= 3
    period = float(np.mean(np.diff(tb[:nb])))
    # 1 % on the period and on the torque extremes (of the max torque); measured +0.53 %,
    # +0.60 %, -0.60 % (the lag tau = 2 zeta sqrt(m_tan delta0/(mu_s N)) = 4 ms here)
    assert abs(period / cf["period"] - 1.0) < 0.01
    assert abs(tmax - cf["fmax"]) < 0.01 * cf["fmax"]
    assert abs(tmin - cf["fmin"]) < 0.01 * cf["fmax"]
    # lag-corrected closed form (twist shift Omega tau): to 0.1 %
    m_tan = J / r_c**2
    tau = breakaway_lag(m_tan, d0, mu_s, N)
    cfl = v1_closed_form(J, k_t, T_s, T_k, Om, 1.0, xs_shift=Om * tau)
    assert period == pytest.approx(cfl["period"], rel=1e-3)
    assert tmax == pytest.approx(cfl["fmax"], rel=1e-3)
    # pure rotation: the axial asperity is never loaded
    assert qax == 0.0


# ----------------------------------------------------------------------------------------
# V9 - rotation cuts axial drag (resultant) / does not (independent)
# ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("coupling", [0, 1], ids=["resultant", "independent"])
def test_v9_rotation_and_axial_drag(coupling):
    r_c, rpm, v_ax, N, mu_s, mu_k = 0.05715, 60.0, 0.01, 1000.0, 0.3, 0.25
    Om = rpm * 2 * math.pi / 60
    m, J = 100.0, 5.0
    # the node is pulled at v_ax and turned at Omega through stiff, critically damped drive
    # couplings (50 rad/s; they are also handed to the element as implicit kx, cx). The
    # average is taken over the last 2 s of 3 s, after the start-up transient has decayed
    Fa, Ft, vmin, vmax, wmin, wmax = fh.driven_rotating_slide(
        coupling, 5e-4, 1e-4, 3.0, 1.0, m, J, r_c, v_ax, Om, N, mu_s, mu_k, ZETA, V_B, 50.0)
    # velocities really are held (to 1e-6 relative)
    assert vmin == pytest.approx(v_ax, rel=1e-6) and vmax == pytest.approx(v_ax, rel=1e-6)
    assert wmin == pytest.approx(Om, rel=1e-6) and wmax == pytest.approx(Om, rel=1e-6)
    factor = v_ax / math.hypot(v_ax, r_c * Om)
    assert factor == pytest.approx(0.0278, abs=5e-5)  # MODEL.md V9
    if coupling == 0:
        # resultant: mean axial drag = mu_k N v_ax / |v| within 2 % (measured 3e-14 rel)
        assert Fa == pytest.approx(mu_k * N * factor, rel=0.02)
        # and the tangential part keeps mu_k N r_c w / |v| (the force magnitude is mu_k N)
        assert math.hypot(Fa, Ft) == pytest.approx(mu_k * N, rel=1e-6)
    else:
        # independent elements: both directions carry the full mu_k N (to 2 %; measured exact)
        assert Fa == pytest.approx(mu_k * N, rel=0.02)
        assert Ft == pytest.approx(mu_k * N, rel=0.02)


# ----------------------------------------------------------------------------------------
# resultant element in pure 1-D motion == 1-D element
# ----------------------------------------------------------------------------------------
def test_resultant_element_pure_axial_and_pure_tangential_match_1d(v1_runs):
    ref = v1_runs[1e-5]
    for ch in (fh.CH_2D_AX, fh.CH_2D_TAN):
        r = run_v1(1e-5, 1e-5, channel=ch)
        # same V1 period to 1e-6 relative (measured: bit-identical); same extremes
        assert r["period"] == pytest.approx(ref["period"], rel=1e-6)
        assert r["fmax"] == pytest.approx(ref["fmax"], rel=1e-6)
        assert r["fmin"] == pytest.approx(ref["fmin"], rel=1e-6)
        assert r["nb"] == ref["nb"] and r["nr"] == ref["nr"]


# ----------------------------------------------------------------------------------------
# time-step robustness (the implicit asperity must not need a tiny step)
# ----------------------------------------------------------------------------------------
def test_time_step_robustness():
    cf = v1_closed_form(M, K, MU_S, MU_K, V_BELT, N_V1)
    omega_a = math.sqrt(MU_S * N_V1 / 1e-5 / M)  # 700 rad/s
    # h = 1e-4: h omega_a = 0.07. Within 2 % (measured +0.60 %; fmax +0.52 %)
    assert 1e-4 * omega_a == pytest.approx(0.07, abs=0.001)
    r = run_v1(1e-5, 1e-4)
    assert r["ok"]
    assert abs(r["period"] / cf["period"] - 1.0) < 0.02
    assert abs(r["fmax"] - cf["fmax"]) < 0.02 * cf["fmax"]
    assert abs(r["fmin"] - cf["fmin"]) < 0.02 * cf["fmax"]
    # h = 1e-3 (h omega_a = 0.7): stays bounded. |x| never exceeds the closed-form maximum
    # k x = fmax by more than 5 %, and it keeps stick-slipping (measured period +0.77 %)
    r = run_v1(1e-5, 1e-3, T=20.0)
    assert r["ok"]
    assert r["xabs"] < 1.05 * cf["fmax"] / K
    assert r["nb"] >= 20
    assert abs(r["period"] / cf["period"] - 1.0) < 0.05


# ----------------------------------------------------------------------------------------
# normal force changing while stuck
# ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("d0,h", [(1e-5, 1e-5), (1e-5, 1e-4), (1e-4, 1e-4)])
def test_normal_force_ramp_down_breakaway(d0, h):
    F0, N0, rate = 2.0, 10.0, 1.0  # side force 2 N, N from 10 N down at 1 N/s
    t_cross = (N0 - F0 / MU_S) / rate  # mu_s N = F0 at t = 6 s
    t_b, N_b, N_min_stuck, q_max = fh.normal_force_schedule(
        d0, h, 10.0, M, F0, MU_S, MU_K, N0, rate, 0.0, 0.0, ZETA, V_B)
    assert t_b > 0.0
    # never before: the element holds while mu_s N > F0
    assert t_b >= t_cross
    assert q_max < d0
    # breaks away once mu_s N drops below F0, within 1 % (measured mu_s N_b / F0 = 0.99888,
    # 0.99888, 0.99645 for the three cases: the asperity lags the falling N slightly)
    assert MU_S * N_b <= F0
    assert MU_S * N_b / F0 > 0.99


@pytest.mark.parametrize("freq", [1.0, 10.0])
def test_normal_force_fluctuation_above_limit_holds(freq):
    # N oscillates by +/-3 N, with its minimum 2 % above the holding limit F0 / mu_s: the
    # element must never break away, and |q| must stay below delta0
    F0, d0, h, amp = 2.0, 1e-5, 1e-5, 3.0
    N_lim = F0 / MU_S
    t_b, _, N_min, q_max = fh.normal_force_schedule(
        d0, h, 3.0, M, F0, MU_S, MU_K, 1.02 * N_lim + amp, 0.0, amp, freq, ZETA, V_B)
    assert t_b < 0.0
    assert N_min == pytest.approx(1.02 * N_lim, rel=1e-6)
    assert q_max < d0


# ----------------------------------------------------------------------------------------
# implicit ground spring/damper (kx, cx) consistency: regression for the cx fix
# ----------------------------------------------------------------------------------------
def test_implicit_ground_damper_not_double_counted():
    # free node (N = 0), damper c to ground: explicit -c u in P plus cx = c implicitly must
    # give backward Euler on the damper, u_n = u0 / (1 + c h / m)^n -> exp(-c t / m).
    # Before the fix the damping was counted twice (u(1) = e^-4 instead of e^-2)
    m, c, h = 1.0, 2.0, 1e-3
    _, u = fh.free_node_with_ground_damper(h, 1.0, m, c, 0.0, 1.0, 0.0)
    assert u == pytest.approx((1.0 + c * h / m) ** -1000, rel=1e-12)
    assert u == pytest.approx(math.exp(-c / m), rel=0.002)  # O(h) backward-Euler error
    # very stiff damper (c h / m = 100): must decay monotonically, not ring with ratio -0.98
    _, u = fh.free_node_with_ground_damper(0.1, 0.1, m, 1000.0, 0.0, 1.0, 0.0)
    assert 0.0 < u < 0.01
