"""MODEL.md 6 and V13: the induction top drive (Kloss curve, V/f supply, speed loops).

Three levels, each with its tolerance and the reason for it:

* the kernels of `drillsim.kernels.top_drive` against the closed forms of the Kloss curve
  (identities hold to rounding, so the tolerances are a few ulps to 1e-9);
* the quill alone, driven by the production update `step.top_drive_update` (the implicit
  Kloss step of step.py) against a constant load: the fixed point of that update is the
  Kloss small root exactly, so it settles there to rounding;
* full runs of configs/horizontal_well.yaml rotating off bottom, where the quill speed
  deficit is compared with the steady slip of the measured mean surface torque.

Closed forms (MODEL.md 6a), slip speed s = w_sync - n_g w_q at the motor shaft:
    T_m(s) = 2 T_b s s_b / (s^2 + s_b^2)        T_m(s_b) = T_b,  T_m ~ 2 T_b s / s_b
    steady slip against T_L < T_b: s = s_b (r - sqrt(r^2 - 1)),  r = T_b / T_L
    field weakening above f_base: T_b(f_s) = T_b0 (f_base / f_s)^2
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from drillsim import layout as L
from drillsim.config.loader import load_plan
from drillsim.kernels.step import top_drive_update
from drillsim.kernels.top_drive import (
    breakdown_torque,
    induction_quill_torque,
    kloss_torque,
    speed_loop_torque,
    steady_slip,
)
from drillsim.simulation import prepare, run

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"
RPM = 2.0 * math.pi / 60.0

# MODEL.md 6a defaults (the TopDrive schema defaults): 600 kW, 6 poles, 60 Hz, 2.2 x rated
T_B = 2.2 * 600e3 / (2.0 * math.pi * 60.0 / 3.0)  # N m at the motor, 10.50 kN m
S_B = 7.5  # rad/s, breakdown slip speed at the motor
N_G = 8.5
POLE_PAIRS = 3.0
F_BASE = 60.0


# --------------------------------------------------------------------------- Kloss curve
def test_breakdown_point_torque_equals_breakdown_torque():
    """V13: at s = s_b the torque is T_b (to rounding), and it is the maximum, slope 0."""
    torque, slope = kloss_torque(S_B, T_B, S_B)
    assert torque == pytest.approx(T_B, rel=1e-14)
    assert abs(slope) <= 1e-12 * T_B / S_B
    s = np.linspace(-20 * S_B, 20 * S_B, 4001)
    peak = max(abs(kloss_torque(x, T_B, S_B)[0]) for x in s)
    assert peak <= T_B * (1 + 1e-14)


def test_small_slip_is_linear():
    """V13: T ~ 2 T_b s / s_b for small slip. The ratio is 1 / (1 + (s/s_b)^2): it tends
    to 1 monotonically as s -> 0 and is within 0.5 % of 1 at s = 0.01 s_b (brief)."""
    fractions = [0.3, 0.1, 0.03, 0.01, 1e-3, 1e-5]
    ratios = [kloss_torque(x * S_B, T_B, S_B)[0] / (2 * T_B * x) for x in fractions]
    assert all(b > a for a, b in zip(ratios, ratios[1:])), ratios
    assert abs(ratios[fractions.index(0.01)] - 1.0) < 0.005
    for x, r in zip(fractions, ratios):
        # the exact ratio, to rounding
        assert r == pytest.approx(1.0 / (1.0 + x * x), rel=1e-13)
    # the small-slip slope of the curve at s = 0 is 2 T_b / s_b
    assert kloss_torque(0.0, T_B, S_B)[1] == pytest.approx(2 * T_B / S_B, rel=1e-14)


@pytest.mark.parametrize("s", [0.0, 0.01, 0.7, 1.0, 3.3, 7.5, 12.0, 60.0])
def test_kloss_is_odd_in_slip(s):
    """T_m(-s) = -T_m(s) (motoring / generating), the slope even; exact."""
    t_pos, d_pos = kloss_torque(s, T_B, S_B)
    t_neg, d_neg = kloss_torque(-s, T_B, S_B)
    assert t_neg == -t_pos
    assert d_neg == d_pos


@pytest.mark.parametrize("s", [-30.0, -7.0, -1.0, 0.0, 0.2, 3.0, 7.4, 7.6, 15.0, 80.0])
def test_kloss_slope_matches_finite_difference(s):
    """dT/ds against a central difference, step 1e-4 s_b: the truncation error is
    O(h^2 T'''), below 1e-7 of the scale 2 T_b/s_b; rounding ~ 1e-12 / 1e-4."""
    h = 1e-4 * S_B
    fd = (kloss_torque(s + h, T_B, S_B)[0] - kloss_torque(s - h, T_B, S_B)[0]) / (2 * h)
    _, slope = kloss_torque(s, T_B, S_B)
    assert slope == pytest.approx(fd, abs=1e-7 * 2 * T_B / S_B)


@pytest.mark.parametrize("f_s", [20.0, 60.0, 90.0])
@pytest.mark.parametrize("slip_frac", [-0.5, 0.05, 0.5, 1.0, 2.0])
def test_quill_torque_and_slope(f_s, slip_frac):
    """T_q = n_g T_m(w_sync - n_g w_q), dT_q/dw_q = -n_g^2 dT_m/ds (finite difference in
    w_q, same tolerance reasoning as above), with the field-weakened T_b above f_base."""
    w_sync = 2 * math.pi * f_s / POLE_PAIRS
    slip = slip_frac * S_B
    w_q = (w_sync - slip) / N_G
    t_b = T_B * min(1.0, (F_BASE / f_s) ** 2)
    t_q, slope = induction_quill_torque(w_q, f_s, POLE_PAIRS, T_B, S_B, F_BASE, N_G, 0.0)
    assert t_q == pytest.approx(N_G * 2 * t_b * slip * S_B / (slip**2 + S_B**2), rel=1e-9)
    h = 1e-4 * S_B / N_G

    def tq(w):
        return induction_quill_torque(w, f_s, POLE_PAIRS, T_B, S_B, F_BASE, N_G, 0.0)[0]

    fd = (tq(w_q + h) - tq(w_q - h)) / (2 * h)
    assert slope == pytest.approx(fd, abs=1e-7 * 2 * N_G**2 * T_B / S_B)
    scale = 2 * N_G**2 * T_B / S_B
    if abs(slip) < S_B:
        assert slope < 0.0  # falling torque-speed line on the stable branch |s| < s_b
    else:
        assert slope >= -1e-12 * scale  # flat at s_b, rising beyond (unstable branch)


def test_quill_torque_limit_clips():
    """A torque limit at the quill caps |T_q| and takes the slope away."""
    w_sync = 2 * math.pi * 60.0 / POLE_PAIRS
    w_q = (w_sync - S_B) / N_G  # breakdown: n_g T_b = 89 kN m at the quill
    t_q, slope = induction_quill_torque(w_q, 60.0, POLE_PAIRS, T_B, S_B, F_BASE, N_G, 20e3)
    assert (t_q, slope) == (20e3, 0.0)
    t_q, slope = induction_quill_torque(w_q + 2 * S_B / N_G, 60.0, POLE_PAIRS, T_B, S_B,
                                        F_BASE, N_G, 20e3)
    assert (t_q, slope) == (-20e3, 0.0)


def test_field_weakening_above_base_frequency():
    """V/f: T_b constant up to f_base; above it T_b (f_base/f_s)^2 (continuous at f_base)."""
    for f_s in (1.0, 30.0, 59.999, 60.0):
        assert breakdown_torque(f_s, T_B, F_BASE) == T_B
    for f_s in (60.001, 75.0, 120.0, 240.0):
        assert breakdown_torque(f_s, T_B, F_BASE) == pytest.approx(T_B * (F_BASE / f_s) ** 2,
                                                                   rel=1e-14)
    assert breakdown_torque(120.0, T_B, F_BASE) == pytest.approx(T_B / 4, rel=1e-14)
    # the breakdown torque the quill sees at 2 f_base is a quarter of n_g T_b
    f_s = 120.0
    w_q = (2 * math.pi * f_s / POLE_PAIRS - S_B) / N_G
    t_q, _ = induction_quill_torque(w_q, f_s, POLE_PAIRS, T_B, S_B, F_BASE, N_G, 0.0)
    assert t_q == pytest.approx(N_G * T_B / 4, rel=1e-12)


# --------------------------------------------------------------------------- steady slip
@pytest.mark.parametrize("load_frac", [1e-4, 0.01, 0.1, 0.3, 0.5, 0.8, 0.95, 0.999])
def test_steady_slip_is_the_small_root(load_frac):
    """V13: steady_slip is the small root: T_m(s) = T_L to 1e-9 (brief), 0 < s < s_b, and
    the other root s_b^2/s (the unstable branch) gives the same torque."""
    t_load = load_frac * T_B
    s = steady_slip(t_load, T_B, S_B)
    assert 0.0 < s < S_B
    assert kloss_torque(s, T_B, S_B)[0] == pytest.approx(t_load, rel=1e-9)
    assert kloss_torque(S_B**2 / s, T_B, S_B)[0] == pytest.approx(t_load, rel=1e-9)
    assert kloss_torque(s, T_B, S_B)[1] > 0.0  # stable branch


@pytest.mark.parametrize("load_frac", [1.0 + 1e-9, 1.01, 1.5, 10.0])
def test_steady_slip_nan_above_breakdown(load_frac):
    """T_L > T_b: no operating point, NaN."""
    assert math.isnan(steady_slip(load_frac * T_B, T_B, S_B))


def test_steady_slip_nan_at_breakdown():
    """Brief and the kernel's docstring: NaN when T_L >= T_b. At T_L = T_b exactly the two
    roots merge at s_b, where dT/ds = 0: not a stable operating point."""
    assert math.isnan(steady_slip(T_B, T_B, S_B))


# --------------------------------------------------------------------------- quill harness
def _quill_parameters(control: str) -> np.ndarray:
    """SP of the horizontal well's top drive (as build_model assembles it), no ramp."""
    loaded = load_plan(HORIZONTAL, ["top_drive.model=induction",
                                    f"top_drive.control={control}"])
    SP = prepare(loaded).SP.copy()
    SP[L.SP_RAMP] = 0.0
    return SP


def _drive_quill(SP, t_load, duration, h=1e-4, w0=None):
    """The quill inertia alone under the production update (step.top_drive_update: the
    implicit Kloss step for control none, the PI loop with its torque lag for pi),
    against a constant load torque t_load. Returns (times, quill speeds, drive torques)."""
    y = L.empty_state(1)
    b = 4
    y[b + L.W_TD] = SP[L.SP_OMEGA_SET] if w0 is None else w0
    n = int(round(duration / h))
    w = np.empty(n)
    td = np.empty(n)
    for k in range(n):
        w_new, t_drive = top_drive_update(k * h, h, y, b, SP, t_load)
        y[b + L.W_TD] = w_new
        y[b + L.TH_TD] += h * w_new
        w[k] = w_new
        td[k] = t_drive
    return np.arange(1, n + 1) * h, w, td


def test_plan_parameters_are_the_model_defaults():
    """The harness uses the MODEL.md 6a numbers this file's closed forms assume."""
    SP = _quill_parameters("none")
    assert SP[L.SP_TD_TB] == pytest.approx(T_B, rel=1e-12)
    assert (SP[L.SP_TD_SLIP_B], SP[L.SP_TD_NG], SP[L.SP_TD_POLE_PAIRS]) == (S_B, N_G, POLE_PAIRS)
    assert SP[L.SP_OMEGA_SET] == pytest.approx(60 * RPM)
    assert SP[L.SP_TD_CONTROL] == 0.0


@pytest.mark.parametrize("load_frac", [0.05, 0.3, 0.7, 0.95])
def test_quill_settles_at_the_kloss_slip(load_frac):
    """Open-loop V/f, supply frequency fixed by the 60 rpm set speed, constant load
    T_L = load_frac n_g T_b at the quill, starting at synchronous speed: the quill settles
    at w_sync/n_g - s/n_g with s = steady_slip(T_L/n_g). Brief: within 0.5 % of the slip.
    The update's fixed point (w' = w) is T_q = T_L exactly, so it settles there to
    rounding; the time constant J/|dT_q/dw| is 5 ms (light load) to 25 ms (0.95 T_b),
    the 1 s run is 40+ of them. Asserted: 1e-6 of the slip."""
    SP = _quill_parameters("none")
    w_set = SP[L.SP_OMEGA_SET]
    t_load = load_frac * N_G * T_B
    slip = steady_slip(t_load / N_G, T_B, S_B) / N_G  # at the quill
    _, w, td = _drive_quill(SP, t_load, 1.0)
    measured = w_set - w[-1]
    assert measured == pytest.approx(slip, rel=1e-6), (measured, slip)
    assert td[-1] == pytest.approx(t_load, rel=1e-9)
    # settled: the last 0.2 s does not move
    assert np.ptp(w[-2000:]) < 1e-9 * w_set
    # on the way down the slip never overshoots past the breakdown slip (stable branch)
    assert np.max(w_set - w) < S_B / N_G


def test_quill_stalls_above_breakdown():
    """T_L above n_g T_b: no operating point; the slip runs through s_b and keeps growing
    (the motor is pulled down the unstable branch)."""
    SP = _quill_parameters("none")
    w_set = SP[L.SP_OMEGA_SET]
    _, w, _ = _drive_quill(SP, 1.05 * N_G * T_B, 1.0)
    assert w_set - w[-1] > 3 * S_B / N_G
    assert np.all(np.diff(w[-1000:]) < 0.0)


def test_quill_pi_holds_set_speed_against_constant_load():
    """pi: the integral removes the steady error; the drive torque equals the load
    (J s^2 + kp s + ki with J = 1000, kp = 2e4, ki = 1e4: poles -0.51 and -19.5 1/s, plus
    the 20 ms torque lag; 60 s is 30 time constants of the slow pole). Asserted: speed and
    torque within 1e-6 of the set speed and the load."""
    SP = _quill_parameters("pi")
    w_set = SP[L.SP_OMEGA_SET]
    t_load = 20e3
    _, w, td = _drive_quill(SP, t_load, 60.0, h=1e-3)
    assert w[-1] == pytest.approx(w_set, rel=1e-6)
    assert td[-1] == pytest.approx(t_load, rel=1e-6)


def test_speed_loop_saturates():
    assert speed_loop_torque(1.0, 0.0, 2e4, 1e4, 1e5) == (2e4, 0.0)
    assert speed_loop_torque(10.0, 0.0, 2e4, 1e4, 1e5) == (1e5, 1.0)
    assert speed_loop_torque(-10.0, 0.0, 2e4, 1e4, 1e5) == (-1e5, 1.0)
    assert speed_loop_torque(10.0, 0.0, 2e4, 1e4, 0.0) == (2e5, 0.0)  # 0: no limit


# --------------------------------------------------------------------------- full runs
def _quill_run(tmp_path, control: str, duration: float = 30.0):
    loaded = load_plan(HORIZONTAL, ["operation.mode=rotating_off_bottom",
                                    "top_drive.model=induction", f"top_drive.control={control}",
                                    f"simulation.duration={duration}"])
    out = tmp_path / f"quill_{control}.h5"
    result = run(loaded, out, overwrite=True)
    assert result.complete
    with h5py.File(out, "r") as f:
        t = f["time"][:]
        w = f["surface/top_drive_angular_velocity"][:]
        torque = f["surface/torque"][:]
        scalars = json.loads(f.attrs["resolved_parameters"])["scalars"]
    window = t >= 0.5 * t[-1]  # the last half, as `drillsim summary`
    td = loaded.plan.top_drive
    return loaded, w[window], torque[window], scalars, td


def test_open_loop_quill_speed_deficit_is_the_steady_slip(tmp_path):
    """Horizontal well rotating off bottom, induction, control none, 30 s, last 15 s: the
    set speed minus the mean quill speed equals the steady slip of the mean surface torque
    (T_L = mean torque / n_g at the motor, T_b = ratio P / (2 pi f_base / p), p =
    poles/2, both from the plan), divided by n_g.

    The brief's tolerance, 0.5 % of the set speed, is weaker than the effect itself: the
    whole slip is 0.72 % of the set speed here (9.1 kN m of surface torque), so it would
    pass with no slip at all. Measured: deficit and predicted slip agree to 3e-6 of the
    slip (2e-8 of the set speed); the residual oscillation of the quill is 1e-4 rad/s rms,
    0.2 % of the slip, and averages out over the window. Asserted: 1e-3 of the slip."""
    loaded, w, torque, scalars, td = _quill_run(tmp_path, "none")
    w_set = loaded.plan.operation.surface_rpm * RPM
    pole_pairs = td.poles / 2
    t_b = td.breakdown_torque_ratio * td.rated_power / (2 * math.pi * td.base_frequency
                                                        / pole_pairs)
    assert scalars["SP_TD_TB"] == pytest.approx(t_b, rel=1e-12)
    assert scalars["SP_TD_POLE_PAIRS"] == pole_pairs
    slip = steady_slip(float(np.mean(torque)) / td.gear_ratio, t_b,
                       td.breakdown_slip_speed) / td.gear_ratio
    deficit = w_set - float(np.mean(w))
    assert np.mean(torque) > 5e3  # a real load: the off-bottom torque of the well
    assert slip > 0.005 * w_set  # the slip is resolvable (0.72 % of the set speed)
    assert deficit == pytest.approx(slip, rel=1e-3), (deficit, slip)
    assert abs(deficit - slip) < 0.005 * w_set  # the brief's form


def test_pi_quill_holds_the_set_speed(tmp_path):
    """control pi, same run: the integral action removes the slip. Brief: the mean quill
    speed within 0.5 % of the set point (the open-loop deficit is 0.72 %, so this
    separates the two). Measured: 3.4e-5 of the set speed. Asserted: 1e-3."""
    loaded, w, torque, _, _ = _quill_run(tmp_path, "pi")
    w_set = loaded.plan.operation.surface_rpm * RPM
    assert np.mean(torque) > 5e3
    assert float(np.mean(w)) == pytest.approx(w_set, rel=1e-3)
