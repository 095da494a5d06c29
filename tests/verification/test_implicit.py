"""Verification of `simulation.integrator.method: implicit` (issue 16.3; MODEL.md 11).

The implicit scheme (drillsim/kernels/implicit_step.py) takes the axial and torsional
chains by the trapezoidal rule, one tridiagonal solve per chain, and the friction and
bit contact through their local elements (predictor-corrector). The V-cases of
test_dynamics.py that concern the time scheme are run again with it, on the same inline
plans (dyn_helpers.py), against the same references: the static soft-string model, the
chain eigen-solutions and closed forms. The default step is the accuracy step
(stability.implicit_step_of_run: 2 ms here, no agitator), far above the fixed step of
the fine-mesh cases. Tolerances are stated with their reasons; "measured" quotes the
value when the test was written.
"""

from __future__ import annotations

import json
import math

import h5py
import numpy as np
import pytest

from drillsim import layout as L
from drillsim.config.loader import load_plan
from drillsim.kernels.implicit_step import thomas, thomas_pair
from drillsim.modes import chain_frequencies, torsional_frequencies
from drillsim.params import RPM
from drillsim.simulation import make_solver, prepare, run
from drillsim.solvers.implicit import ImplicitSolver
from drillsim.stability import IMPLICIT_DT_TARGET, implicit_step_of_run
from drillsim.torque_drag import torque_drag
from tests.verification import dyn_helpers as dh
from tests.verification.test_dynamics import (
    ENERGY_CASES,
    REPO,
    _axial_damping,
    _viscous_torque,
)

IMPLICIT = "simulation.integrator.method=implicit"


def simulate(text: str, duration: float, *overrides: str) -> dh.Run:
    r = dh.simulate(text, duration, IMPLICIT, *overrides)
    assert isinstance(r.solver, ImplicitSolver)
    return r


def trapezoidal_frequency(f: float, h: float) -> float:
    """The frequency the trapezoidal rule gives an undamped mode f (Hz) at step h:
    tan(omega_h h / 2) = omega h / 2."""
    return math.atan(math.pi * f * h) / (math.pi * h)


# ---------------------------------------------------------------------------------------
# the tridiagonal solve and the step choice
# ---------------------------------------------------------------------------------------


def test_thomas_solves_a_diagonally_dominant_tridiagonal_system():
    rng = np.random.default_rng(16)
    m = 57
    lo = -rng.uniform(0.1, 1.0, m)
    up = -rng.uniform(0.1, 1.0, m)
    lo[0] = 0.0
    up[-1] = 0.0
    di = np.abs(lo) + np.abs(up) + rng.uniform(0.01, 2.0, m)
    rhs = rng.normal(size=m)
    dense = np.diag(di) + np.diag(lo[1:], -1) + np.diag(up[:-1], 1)
    expected = np.linalg.solve(dense, rhs)
    sol = np.zeros(m)
    thomas(lo.copy(), di.copy(), up.copy(), rhs.copy(), sol, m)
    # Thomas on a diagonally dominant system is backward stable: round-off only
    np.testing.assert_allclose(sol, expected, rtol=1e-12, atol=1e-14)


def _dominant_system(rng, m):
    lo = -rng.uniform(0.1, 1.0, m)
    up = -rng.uniform(0.1, 1.0, m)
    lo[0] = 0.0
    up[-1] = 0.0
    di = np.abs(lo) + np.abs(up) + rng.uniform(0.01, 2.0, m)
    return lo, di, up, rng.normal(size=m)


@pytest.mark.parametrize("m, mt", [(58, 57), (58, 58), (3, 5), (2, 1), (1, 1)])
def test_thomas_pair_gives_each_system_exactly_what_thomas_gives(m, mt):
    # the step solves the axial system (n + 1 rows) and the torsional one (n, or n + 1
    # with a mud motor) together; that must be a reordering only, equal to the last bit
    rng = np.random.default_rng(m * 100 + mt)
    axial, torsional = _dominant_system(rng, m), _dominant_system(rng, mt)
    expected = []
    for system, size in ((axial, m), (torsional, mt)):
        sol = np.zeros(size)
        thomas(*(a.copy() for a in system), sol, size)
        expected.append(sol)
    sol, tsol = np.zeros(m), np.zeros(mt)
    thomas_pair(*(a.copy() for a in axial), sol, m, *(a.copy() for a in torsional), tsol, mt)
    assert np.array_equal(sol, expected[0]) and np.array_equal(tsol, expected[1])


def test_default_step_is_the_accuracy_step_not_the_stability_limit():
    # 5 m segments: the fixed step is bounded by the shortest segment (about 0.9 ms
    # stable), the implicit one is not
    model = dh.model_of(dh.HORIZONTAL_WELL, IMPLICIT, "simulation.segment_length=5")
    solver, limit = make_solver(model)
    assert isinstance(solver, ImplicitSolver)
    assert solver.dt == pytest.approx(IMPLICIT_DT_TARGET, rel=1e-12)
    assert solver.dt > 2.0 * limit.stable_time_step
    # a requested dt is kept (rounded down to divide the output interval), above the
    # fixed limit without `force`
    model = dh.model_of(dh.HORIZONTAL_WELL, IMPLICIT, "simulation.segment_length=5",
                        "simulation.integrator.dt=0.004")
    solver, limit = make_solver(model)
    assert solver.dt == pytest.approx(0.01 / 3, rel=1e-12)
    # with an agitator the period binds: 40 steps per period, as the fixed default
    m = prepare(load_plan(REPO / "configs" / "horizontal_well.yaml", [IMPLICIT]))
    f_ag = float(m.SP[L.SP_AG_FREQ])
    chosen = implicit_step_of_run(None, m, 0.01, f_ag)
    assert chosen["time_step_source"] == "agitator"
    assert chosen["time_step_target"] == pytest.approx(1.0 / (40.0 * f_ag), rel=1e-12)


# ---------------------------------------------------------------------------------------
# at rest, V10a, V10b, V10c, V9
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["rotating_off_bottom", "drilling"])
def test_at_rest_stays_at_rest(mode):
    # the static state is an exact equilibrium of the implicit rows too: their
    # explicit part is the fixed step's force, zero at rest, and the implicit part
    # acts on velocity changes only. Same bounds as test_dynamics (round-off; measured
    # velocities < 1e-13 m/s).
    r = simulate(dh.HORIZONTAL_WELL, 2.0, f"operation.mode={mode}", "operation.surface_rpm=0")
    assert r.status == 0
    assert np.abs(r.onode[L.ON_AXIAL_VEL]).max() < 1e-9
    assert np.abs(r.onode[L.ON_ANG_VEL]).max() < 1e-9
    np.testing.assert_allclose(r.out[L.O_WOB], r.model.static_wob, rtol=1e-12, atol=0.0)
    contact = r.onode[L.ON_NORMAL] > 0.0
    assert contact.any()
    assert np.array_equal(r.onode[L.ON_STUCK] > 0.0, contact)


def test_v10a_friction_off_hookload_is_buoyed_weight():
    block_weight = 150e3
    r = simulate(dh.HORIZONTAL_WELL, 5.0, *dh.FRICTION_OFF, "operation.surface_rpm=60",
                 f"rig.block_weight={block_weight}")
    b = r.model.bundle
    direct = float(np.sum(b.weight_buoyed * np.cos(b.inc_mean))) + block_weight
    # the axial chain is decoupled from the rotation and stays in its static state:
    # round-off (measured 2e-15 relative)
    np.testing.assert_allclose(r.out[L.O_HOOKLOAD], direct, rtol=1e-12)
    assert np.all(r.out[L.O_WOB] == 0.0)


def test_v10b_rotating_off_bottom_means_match_torque_drag():
    r = simulate(dh.HORIZONTAL_WELL, 60.0)
    model = r.model
    td = torque_drag(model.bundle, block_weight=model.plan.rig.block_weight)
    ref_torque = td.off_bottom_torque + _viscous_torque(model, 60.0 * RPM)
    # as the fixed step (test_dynamics): 10-20 s carries the start-up's first torsional
    # mode (measured +0.25 %, MODEL.md V10 2 %), 40-60 s is steady (measured 4e-7, 0.5 %)
    assert r.mean(L.O_SURF_TORQUE, 10.0, 20.0) == pytest.approx(ref_torque, rel=0.02)
    assert r.mean(L.O_SURF_TORQUE, 40.0, 60.0) == pytest.approx(ref_torque, rel=0.005)
    # rotating only: the axial state stays static (measured 1e-15)
    assert r.mean(L.O_HOOKLOAD, 10.0, 20.0) == pytest.approx(td.rotating_hookload, rel=1e-9)
    # every contact sliding at the end: normal forces and friction torque are the static
    # soft-string ones to round-off, as with the fixed step
    assert not r.onode[L.ON_STUCK, -1].any()
    np.testing.assert_allclose(r.onode[L.ON_NORMAL, -1], td.normal_force_rotating,
                               rtol=1e-9, atol=1e-6)
    friction_torque = -float(r.onode[L.ON_FRICTION_TORQUE, -1].sum())
    assert friction_torque == pytest.approx(td.off_bottom_torque, rel=1e-9)


@pytest.mark.parametrize("mode", ["pick_up", "slack_off"])
def test_v10c_steady_trip_hookload_matches_torque_drag(mode):
    v = 0.1
    r = simulate(dh.HORIZONTAL_WELL, 40.0, f"operation.mode={mode}", "operation.surface_rpm=0",
                 f"operation.trip_speed={v}")
    model = r.model
    td = torque_drag(model.bundle, block_weight=model.plan.rig.block_weight)
    if mode == "pick_up":
        ref, v_bit = td.pick_up_hookload + _axial_damping(model, v), -v
    else:
        ref, v_bit = td.slack_off_hookload - _axial_damping(model, v), v
    w = r.window(20.0, 40.0)
    # the whole string slides by 20 s (bit within 2 % of the block speed, as fixed)
    assert r.bit_axial_velocity[w].mean() == pytest.approx(v_bit, rel=0.02)
    assert r.onode[L.ON_STUCK][w].mean() < 0.005
    # mean hookload 20-40 s: MODEL.md V10 2 % (the slowly decaying axial oscillation
    # biases a finite window; measured within 0.03 %)
    assert r.mean(L.O_HOOKLOAD, 20.0, 40.0) == pytest.approx(ref, rel=0.02)


def test_v9_rotation_cuts_axial_drag_uniform_lateral():
    v = 0.02
    common = ("operation.mode=pick_up", f"operation.trip_speed={v}", "operation.ramp_time=5")
    still = simulate(dh.LATERAL, 60.0, *common, "operation.surface_rpm=0")
    turning = simulate(dh.LATERAL, 60.0, *common, "operation.surface_rpm=60")
    model = still.model
    b = model.bundle
    free = torque_drag(b).rotating_hookload

    def drag(r):
        return r.mean(L.O_HOOKLOAD, 30.0, 60.0) - free - _axial_damping(model, v)

    mu_w = float(np.sum(b.mu_kinetic * b.weight_buoyed))
    # not rotating: mu_k W (1 %, as the fixed step)
    assert drag(still) == pytest.approx(mu_w, rel=0.01)
    # rotating: cut by v / |u| per node (resultant coupling); 1 % as the fixed step
    factor = float(np.sum(b.mu_kinetic * b.weight_buoyed
                          * v / np.hypot(v, b.contact_radius * 60.0 * RPM))) / mu_w
    assert drag(turning) / drag(still) == pytest.approx(factor, rel=0.01)


# ---------------------------------------------------------------------------------------
# V6 / V7 free vibration: the trapezoidal rule's own frequency shift, second order
# ---------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def free_vibration():
    """The undamped, frictionless vertical pipe of test_dynamics with an axial kick at
    the bit and the quill stepped to 10 rpm, at dt = 5 ms (the output interval), about
    8x the fixed step's stability limit of this string."""
    model = dh.model_of(dh.VERTICAL, IMPLICIT, "simulation.integrator.dt=0.005")
    n = model.n
    model.y0[n + n - 1] = 0.01
    solver, _ = make_solver(model)
    return dh.Run(model, 30.0, solver=solver)


def test_v6_axial_free_vibration_frequencies(free_vibration):
    r = free_vibration
    h = r.solver.dt
    assert h == pytest.approx(0.005, rel=1e-12)
    assert h > 5.0 * make_solver(r.model)[1].stable_time_step
    b = r.model.bundle
    rig = r.model.plan.rig
    f_hook = chain_frequencies(np.r_[rig.hook_mass, b.mass],
                               np.r_[rig.drill_line_stiffness, b.k_axial],
                               n_modes=3, top="fixed", bottom="free")
    df = f_hook[0]
    for j in range(3):
        f_sim = dh.spectral_peak(r.time, r.bit_axial_velocity, f_hook[j] - 0.4 * df,
                                 f_hook[j] + 0.4 * df)
        # The trapezoidal rule maps a mode f to atan(pi f h) / (pi h), about
        # -(2 pi f h)^2 / 12: -0.008 % for mode 1, -0.2 % for mode 3 at h = 5 ms. The
        # simulated peaks sit on that prediction: measured |err| <= 1.4e-7 (the spectral
        # estimate is good to ~1e-5); 1e-5. Any first-order or phase error of the
        # scheme (the fixed step's (omega h)^2/24 law, a lagged boundary) fails this.
        assert f_sim == pytest.approx(trapezoidal_frequency(f_hook[j], h), rel=1e-5), j
        # and against the exact chain within the predicted shift plus 0.1 %
        shift = 1.0 - trapezoidal_frequency(f_hook[j], h) / f_hook[j]
        assert abs(f_sim / f_hook[j] - 1.0) < shift + 1e-3, j


def test_v6_torsional_free_vibration_frequencies(free_vibration):
    r = free_vibration
    h = r.solver.dt
    f_ref = torsional_frequencies(r.model.bundle, n_modes=3, top="fixed", bottom="free")
    w_bit = r.out[L.O_BIT_OMEGA]
    assert w_bit[r.window(5.0)].mean() == pytest.approx(10.0 * RPM, rel=0.02)
    for j in range(3):
        f_sim = dh.spectral_peak(r.time, w_bit, f_ref[j] - 0.4 * f_ref[0],
                                 f_ref[j] + 0.4 * f_ref[0])
        # same prediction and tolerance as the axial case (measured |err| <= 3.1e-7)
        assert f_sim == pytest.approx(trapezoidal_frequency(f_ref[j], h), rel=1e-5), j


def test_v6_second_order_in_the_step():
    """Halving the step cuts the error of the third axial mode by 4 (second order)."""
    errors = {}
    for h in (0.005, 0.0025):
        model = dh.model_of(dh.VERTICAL, IMPLICIT, f"simulation.integrator.dt={h}",
                            f"simulation.output.interval={h}")
        model.y0[2 * model.n - 1] = 0.01
        solver, _ = make_solver(model)
        r = dh.Run(model, 30.0, solver=solver)
        b = model.bundle
        rig = model.plan.rig
        f_ax = chain_frequencies(np.r_[rig.hook_mass, b.mass],
                                 np.r_[rig.drill_line_stiffness, b.k_axial], n_modes=3)[2]
        f_sim = dh.spectral_peak(r.time, r.bit_axial_velocity, 0.9 * f_ax, 1.1 * f_ax)
        errors[h] = f_sim / f_ax - 1.0
    # measured -0.202 % and -0.0506 %, ratio 3.99; 3.5 .. 4.5 rejects first order (2)
    # and leaves room for the spectral estimate
    assert 3.5 < errors[0.005] / errors[0.0025] < 4.5


def test_v7_torsional_pipe_with_bha():
    text = dh.VERTICAL.replace("md: [0, 1000]", "md: [0, 2870]").replace(
        "bottom_md: 1000", "bottom_md: 2870").replace(
        '  - {type: drill_pipe, length: 999.7, od: "4.5 in", id: 0.09718, linear_mass: 27.4}\n',
        '  - {type: drill_pipe, length: 2800, od: "4.5 in", id: 0.09718, linear_mass: 27.4}\n'
        '  - {type: collar, length: 60, od: "6.75 in", id: 0.0714, linear_mass: 150}\n')
    r = simulate(text, 40.0)
    f_chain = torsional_frequencies(r.model.bundle, n_modes=1)[0]
    f_sim = dh.spectral_peak(r.time, r.out[L.O_BIT_OMEGA], 0.5 * f_chain, 1.5 * f_chain)
    # 0.22 Hz at 5 ms: the trapezoidal shift is 4e-5; 0.1 % as the fixed step
    assert f_sim == pytest.approx(f_chain, rel=1e-3)


# ---------------------------------------------------------------------------------------
# V14 energy audit
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", list(ENERGY_CASES))
def test_v14_energy_audit(case, tmp_path):
    source, overrides = ENERGY_CASES[case]
    if not isinstance(source, str):
        loaded = load_plan(source, [*overrides, IMPLICIT])
    else:
        loaded = dh.load(source, *overrides, IMPLICIT)
    path = tmp_path / f"{case}.h5"
    result = run(loaded, path, overwrite=True)
    assert result.complete
    with h5py.File(path, "r") as f:
        stored = json.loads(f.attrs["energy_audit"])
        settings = json.loads(f.attrs["resolved_parameters"])["integrator"] \
            if "resolved_parameters" in f.attrs else {"method": "implicit"}
        e = {key: f["energy"][key][:] for key in f["energy"]}
    assert settings["method"] == "implicit"
    # The trapezoidal chains conserve their energy exactly, so what is left is the
    # friction split (a switching node corrected with its neighbours at their predicted
    # velocities), the induction quill against the torque at t and the motor housing:
    # measured 1e-15 .. 3e-9 with the prescribed quill and no motor, 4.8e-5 with the
    # induction quill, 8.2e-5 for the shipped plan (motor, agitator). MODEL.md V14:
    # 0.5 %. A missing or mis-signed work term costs 10-100 % of the input.
    assert stored["relative_residual"] < 0.005
    if "induction" not in case and "motor" not in case:
        # only the friction split is left: 1e-6 (300x the measured worst)
        assert stored["relative_residual"] < 1e-6
    inputs = (e["top_drive_work"] + e["block_work"] + e["agitator_work"] + e["gravity_work"]
              + e["motor_work"])
    losses = e["friction_dissipation"] + e["damping_dissipation"] + e["bit_work"]
    residual = (e["mechanical_energy"] - e["mechanical_energy"][0]) - (inputs - losses)
    assert np.abs(residual).max() < 0.005 * stored["input_work"]
    assert e["damping_dissipation"][-1] > 0.0
    assert e["friction_dissipation"][-1] > 0.0


def test_energy_is_conserved_to_round_off_without_switching():
    # rotating off bottom with every contact sliding after the start-up: nothing
    # switches, the chains are trapezoidal, so the balance closes to round-off
    # (measured 6e-12 relative over 20 s, against 7e-6 for the fixed step)
    r = simulate(dh.HORIZONTAL_WELL, 20.0)
    assert r.audit()["relative_residual"] < 1e-8


# ---------------------------------------------------------------------------------------
# against the fixed step: stick-slip drilling and a fine mesh
# ---------------------------------------------------------------------------------------


def _stats(r: dh.Run, t0: float, t1: float) -> dict:
    w = r.window(t0, t1)
    bit = r.out[L.O_BIT_OMEGA]
    ups = dh.upward_crossings(r.time[w], bit[w], 10.0)
    return {"mean": bit[w].mean(), "std": bit[w].std(), "wob": r.out[L.O_WOB][w].mean(),
            "period": np.diff(ups).mean()}


def test_stick_slip_drilling_agrees_with_the_fixed_step():
    # test_dynamics' convergence case (60 kN, 60 rpm, Yigit bit, torsional stick-slip,
    # period ~4.5 s), 20-120 s, fixed at 1 ms against implicit at its default 2 ms.
    fixed = dh.simulate(dh.HORIZONTAL_WELL, 120.0, "operation.mode=drilling",
                        "simulation.integrator.dt=0.001")
    implicit = simulate(dh.HORIZONTAL_WELL, 120.0, "operation.mode=drilling")
    assert implicit.solver.dt == pytest.approx(0.002, rel=1e-12)
    a, b = _stats(fixed, 20.0, 120.0), _stats(implicit, 20.0, 120.0)
    assert b["std"] > 0.5 * 60.0 * RPM  # still a stick-slip limit cycle
    # The two schemes share the first-order friction element; the fixed step's own
    # 2 -> 1 ms changes are 0.05-0.12 % (test_dynamics). Measured implicit - fixed:
    # mean +0.062 %, std +0.042 %, WOB -0.002 %, period +0.074 %; limit 1 % as there.
    for key in ("mean", "std", "wob", "period"):
        assert b[key] == pytest.approx(a[key], rel=0.01), key


def test_fine_mesh_at_ten_times_the_fixed_limit():
    # 3 m segments (957 nodes): the fixed step must stay below ~0.5 ms; the implicit
    # step of 2 ms is 4x that, and a forced 5 ms (10x) stays finite and on the same
    # means. Rotating off bottom, 10 s: surface torque and hookload means of 5-10 s.
    overrides = ("simulation.segment_length=3", "simulation.duration=10")
    ref = dh.simulate(dh.HORIZONTAL_WELL, 10.0, *overrides)
    fine = simulate(dh.HORIZONTAL_WELL, 10.0, *overrides, "simulation.integrator.dt=0.005")
    limit = make_solver(ref.model)[1].stable_time_step
    assert fine.status == 0
    assert fine.solver.dt > 9.0 * limit
    # means of a sliding string: measured -7e-6 torque, -8e-8 hookload; 0.5 %
    assert fine.mean(L.O_SURF_TORQUE, 5.0) == pytest.approx(ref.mean(L.O_SURF_TORQUE, 5.0),
                                                             rel=0.005)
    assert fine.mean(L.O_HOOKLOAD, 5.0) == pytest.approx(ref.mean(L.O_HOOKLOAD, 5.0),
                                                          rel=0.005)


def test_mud_motor_on_a_fine_mesh():
    """The shipped plan (motor, agitator) at 0.957 m segments (2999 nodes), rotating off
    bottom, 15 s. With the motor housing explicit against the rotor (as in the fixed
    step) the small inertia of the bottom node went unstable at the accuracy step: the
    rotor locked at 21.1 rad/s and the energy residual reached 39 %. With the rotor a
    row of the torsional system: bit (rotor) speed 16.86 rad/s over 12-15 s, as the
    1000-node runs of both methods (16.80 fixed, 16.80 implicit, mean of 10-30 s)."""
    loaded = load_plan(REPO / "configs" / "horizontal_well.yaml",
                       [IMPLICIT, "simulation.segment_length=0.957"])
    model = prepare(loaded)
    assert model.n > 2900
    solver, limit = make_solver(model)
    assert solver.dt > 10.0 * limit.stable_time_step
    r = dh.Run(model, 15.0, solver=solver)
    assert r.status == 0
    # against the fixed step's 16.80 rad/s at 1000 nodes (10-30 s); the locked rotor
    # was 26 % above. 1 % (the start-up's torsional mode is not gone by 12-15 s)
    assert r.mean(L.O_BIT_OMEGA, 12.0) == pytest.approx(16.80, rel=0.01)
    # measured 5.6e-5
    assert r.audit()["relative_residual"] < 1e-3
