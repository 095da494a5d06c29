"""Verification of the dynamic lumped string (MODEL.md 3, checks V6, V7, V9, V10, V14).

Everything runs through the loader, `drillsim.simulation.prepare` / `make_solver` and
the fixed-step kernel `drillsim.kernels.step.advance`, on inline plans (see
dyn_helpers.py). References are the chain eigen-solutions of `drillsim.modes`, the
static soft-string model `drillsim.torque_drag` (verified on its own against closed
forms in test_torque_drag.py) and closed forms from MODEL.md 11. Every tolerance is
stated next to its assertion with the reason for it; the values measured when the test
was written are quoted as "measured".

Mud damping in the references. The dynamic model has per-length mud damping that the
static model does not: torsional c_v' (N m s/rad per m) and axial c_h' (N s/m per m).
In a steady state every node moves with the same speed, so they add exactly
c_v' L omega to the surface torque and c_h' L v_trip to the pick-up hookload
(subtract for slack-off). The damping is left on (the defaults of the time, written
out in dyn_helpers.HORIZONTAL_WELL: c_v' = 0.05, c_h' = 2.0) and these terms are *added
to the static references* rather than set to 0, so the check covers them too. (In the build the axial damping force below it passes through the
capstan, a second-order effect: 2 N s/m per m x 2870 m x 0.1 m/s = 0.6 kN, capstan
excess ~ 0.4 x that, < 0.1 % of the hookload.)
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.optimize import brentq

from drillsim import layout as L
from drillsim.config.loader import load_plan
from drillsim.errors import ConfigError
from drillsim.modes import axial_frequencies, chain_frequencies, torsional_frequencies
from drillsim.params import RPM, bundle_from_loaded
from drillsim.simulation import make_solver, run
from drillsim.solvers.fixed import FixedStepSolver
from drillsim.torque_drag import torque_drag
from tests.verification import dyn_helpers as dh

REPO = Path(__file__).resolve().parents[2]


def _viscous_torque(model, omega: float) -> float:
    """c_v' L omega: the torsional mud damping of a string turning rigidly, N m."""
    c_v = model.plan.simulation.torsional_damping_per_length
    return c_v * float(model.bundle.length.sum()) * omega


def _axial_damping(model, v: float) -> float:
    """c_h' L v: the axial mud damping of a string sliding rigidly, N."""
    return model.plan.simulation.axial_damping_per_length * float(model.bundle.length.sum()) * v


# ---------------------------------------------------------------------------------------
# 1. at rest stays at rest
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["rotating_off_bottom", "drilling"])
def test_at_rest_stays_at_rest(mode):
    # friction on, top drive at 0 rpm: the model starts in its static equilibrium
    # (springs pre-stretched, hook on the drill line, for drilling the static WOB in the
    # rock spring) with every contact stuck and the asperities unloaded, so nothing moves.
    r = dh.simulate(dh.HORIZONTAL_WELL, 2.0, f"operation.mode={mode}", "operation.surface_rpm=0")
    model = r.model
    assert r.status == 0
    # The net force on each node is a sum of ~1e5 N terms that cancel to round-off
    # (~1e-10 N): velocities stay at ~1e-14 m/s (measured 3e-14). 1e-9 leaves a factor
    # 1e5 while any real start-up transient (a wrong static state, a friction force at
    # rest) gives mm/s.
    assert np.abs(r.onode[L.ON_AXIAL_VEL]).max() < 1e-9
    assert np.abs(r.onode[L.ON_ANG_VEL]).max() < 1e-9
    assert abs(r.solver.y[4 * model.n + L.V_HOOK]) < 1e-9
    assert np.abs(r.out[L.O_BIT_OMEGA]).max() < 1e-9
    # hookload = the static (friction-free) value; round-off of k_dl (x_hook - x_blk)
    # only (measured 1e-14 relative on 3.7e5 N)
    static = torque_drag(model.bundle, wob=model.static_wob,
                         block_weight=model.plan.rig.block_weight).rotating_hookload
    np.testing.assert_allclose(r.out[L.O_HOOKLOAD], static, rtol=1e-12)
    # off bottom WOB is exactly 0; drilling holds the static WOB in the rock spring
    np.testing.assert_allclose(r.out[L.O_WOB], model.static_wob, rtol=1e-12, atol=0.0)
    assert np.abs(r.out[L.O_SURF_TORQUE]).max() < 1e-6
    # every node in wall contact stays stuck the whole time
    contact = r.onode[L.ON_NORMAL] > 0.0
    assert contact.any()
    assert np.array_equal(r.onode[L.ON_STUCK] > 0.0, contact)


# ---------------------------------------------------------------------------------------
# 2. V10a: friction off, hookload = sum W_b cos(a) + block weight, WOB = 0
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("rpm", [0, 60])
def test_v10a_friction_off_hookload_is_buoyed_weight(rpm):
    block_weight = 150e3
    r = dh.simulate(dh.HORIZONTAL_WELL, 5.0, *dh.FRICTION_OFF, f"operation.surface_rpm={rpm}",
                    f"rig.block_weight={block_weight}")
    b = r.model.bundle
    assert np.all(b.mu_kinetic == 0.0) and np.all(b.mu_static == 0.0)
    direct = float(np.sum(b.weight_buoyed * np.cos(b.inc_mean))) + block_weight
    td = torque_drag(b, block_weight=block_weight)
    # the two references are the same sum in another order (round-off, 1e-15)
    assert td.rotating_hookload == pytest.approx(direct, rel=1e-12)
    # With friction off the axial chain is decoupled from the rotation and sits in the
    # static state it started in: equal to round-off at every sample (measured
    # 5e-15 relative on 5.2e5 N).
    np.testing.assert_allclose(r.out[L.O_HOOKLOAD], direct, rtol=1e-12)
    assert np.all(r.out[L.O_WOB] == 0.0)
    assert np.abs(r.onode[L.ON_FRICTION]).max() == 0.0
    assert np.abs(r.onode[L.ON_FRICTION_TORQUE]).max() == 0.0


# ---------------------------------------------------------------------------------------
# 3. V10b: rotating off bottom vs static torque and drag
# ---------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def rotating_run():
    # 60 rpm, prescribed top drive ramped in over 2 s, 60 s simulated (~0.3 s wall)
    return dh.simulate(dh.HORIZONTAL_WELL, 60.0)


def test_v10b_rotating_off_bottom_means_match_torque_drag(rotating_run):
    r = rotating_run
    model = r.model
    omega = 60.0 * RPM
    td = torque_drag(model.bundle, block_weight=model.plan.rig.block_weight)
    # reference torque: static friction torque (8.15 kN m) + torsional mud damping
    # c_v' L omega (c_v' = 0.05 N m s/rad per m: 0.90 kN m, 10 % of the total, so the
    # comparison fails by 11 % without it)
    ref_torque = td.off_bottom_torque + _viscous_torque(model, omega)

    # last half of a 20 s run (MODEL.md V10). The first torsional mode (~0.22 Hz) is
    # excited by the start-up; while every contact slides Coulomb friction does not damp
    # it, only c_v' and the material damping do, so some of it is left in 10-20 s
    # (bit-speed std 0.4 rad/s) and a window of ~2 periods is biased by the unfinished
    # one. Measured +0.25 % (+1.0 % with c_v' = 0.01); 2 % is the MODEL.md V10 tolerance.
    torque_10_20 = r.mean(L.O_SURF_TORQUE, 10.0, 20.0)
    assert torque_10_20 == pytest.approx(ref_torque, rel=0.02)
    # Once the oscillation has decayed (40-60 s, bit-speed std 1e-4 rad/s) the bias goes:
    # measured +4e-7; 0.5 % shows the offset above is the transient, not a model error.
    torque_40_60 = r.mean(L.O_SURF_TORQUE, 40.0, 60.0)
    assert torque_40_60 == pytest.approx(ref_torque, rel=0.005)

    # hookload: rotating only, no axial sliding, so no axial friction (resultant
    # coupling, v_ax = 0) and the axial state stays static: equal to round-off
    # (measured 3e-16); 2 % is what MODEL.md asks, 1e-9 is what the model does.
    hl = r.mean(L.O_HOOKLOAD, 10.0, 20.0)
    assert hl == pytest.approx(td.rotating_hookload, rel=1e-9)

    # Instantaneous check at the end, with every contact sliding: the wall normal force
    # of each node is the static soft-string one (same tension, same formula 2.1) and the
    # friction torque sums to the static torque to round-off. Any error in the normal
    # force or the tangential friction direction would show here at full size.
    assert not r.onode[L.ON_STUCK, -1].any()
    np.testing.assert_allclose(r.onode[L.ON_NORMAL, -1], td.normal_force_rotating,
                               rtol=1e-9, atol=1e-6)
    friction_torque = -float(r.onode[L.ON_FRICTION_TORQUE, -1].sum())
    assert friction_torque == pytest.approx(td.off_bottom_torque, rel=1e-9)


# ---------------------------------------------------------------------------------------
# 4. V10c: steady pick-up and slack-off vs static torque and drag
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["pick_up", "slack_off"])
def test_v10c_steady_trip_hookload_matches_torque_drag(mode):
    v = 0.1  # m/s
    r = dh.simulate(dh.HORIZONTAL_WELL, 40.0, f"operation.mode={mode}", "operation.surface_rpm=0",
                    f"operation.trip_speed={v}")
    model = r.model
    td = torque_drag(model.bundle, block_weight=model.plan.rig.block_weight)
    if mode == "pick_up":
        ref = td.pick_up_hookload + _axial_damping(model, v)
        v_bit = -v
    else:
        ref = td.slack_off_hookload - _axial_damping(model, v)
        v_bit = v
    # Steady window 20-40 s. The block ramps in over 2 s; the string has to stretch (pick-
    # up) or relax (slack-off) by ~0.4 m before the bit moves, 4-5 s at 0.1 m/s, and the
    # static -> kinetic breakaway runs down the string. By 20 s the whole string slides:
    # the bit follows the block within 2 % and no contact is stuck.
    w = r.window(20.0, 40.0)
    assert r.bit_axial_velocity[w].mean() == pytest.approx(v_bit, rel=0.02)
    assert r.onode[L.ON_STUCK][w].mean() < 0.005
    # Mean hookload: an axial oscillation (hookload std ~6.5 kN, decaying slowly: sliding
    # Coulomb friction does not damp it) remains and biases a finite window a little.
    # Measured -0.013 % (pick-up, 505.3 kN), +0.022 % (slack-off, 229.7 kN); 2 % is the
    # MODEL.md V10 tolerance.
    hl = r.mean(L.O_HOOKLOAD, 20.0, 40.0)
    assert hl == pytest.approx(ref, rel=0.02)


# ---------------------------------------------------------------------------------------
# 5. V9: rotation cuts the axial drag by v_ax / sqrt(v_ax^2 + (r_c omega)^2)
# ---------------------------------------------------------------------------------------


def test_v9_rotation_cuts_axial_drag_uniform_lateral():
    v = 0.02  # m/s, pick-up
    omega = 60.0 * RPM
    common = ("operation.mode=pick_up", f"operation.trip_speed={v}", "operation.ramp_time=5")
    runs = {
        "still": dh.simulate(dh.LATERAL, 60.0, *common, "operation.surface_rpm=0"),
        "resultant": dh.simulate(dh.LATERAL, 60.0, *common, "operation.surface_rpm=60"),
        "independent": dh.simulate(dh.LATERAL, 60.0, *common, "operation.surface_rpm=60",
                                   "simulation.friction_coupling=independent"),
    }
    model = runs["still"].model
    b = model.bundle
    assert np.allclose(b.inc_mean, 0.5 * math.pi) and np.all(b.dinc == 0.0)
    # axial drag = hookload - friction-free hookload (0 here: cos 90 deg) - mud damping
    free = torque_drag(b).rotating_hookload
    drag = {k: r.mean(L.O_HOOKLOAD, 30.0, 60.0) - free - _axial_damping(model, v)
            for k, r in runs.items()}
    mu_w = float(np.sum(b.mu_kinetic * b.weight_buoyed))
    # Not rotating: drag = mu_k W (N = W on every node, no capstan in a straight lateral).
    # Measured -0.013 %; 1 % allows for the slowly decaying axial oscillation.
    assert drag["still"] == pytest.approx(mu_w, rel=0.01)
    # Rotating, resultant coupling: each sliding node carries mu_k N v/|u|, u the
    # resultant of v and r_c omega (tool-joint contact radius 0.0794 m: factor 0.0401).
    # The only departure in steady sliding is the residual torsional oscillation (drag
    # ~ 1/omega, so second order in its amplitude). The ramp is 5 s to excite it less.
    # Measured +0.013 % (ratio 0.040075 vs 0.040070); 1 %.
    r_c = b.contact_radius
    factor = float(np.sum(b.mu_kinetic * b.weight_buoyed * v / np.hypot(v, r_c * omega))) / mu_w
    assert factor == pytest.approx(0.0401, abs=1e-4)
    assert drag["resultant"] / drag["still"] == pytest.approx(factor, rel=0.01)
    # Two independent 1-D elements: the axial element does not see the rotation, so the
    # drag is that of the still pipe (measured identical, 2e-16).
    assert drag["independent"] / drag["still"] == pytest.approx(1.0, rel=0.005)
    # the rotating runs really turn: the bit at the set speed within 1 %
    for k in ("resultant", "independent"):
        assert runs[k].mean(L.O_BIT_OMEGA, 30.0, 60.0) == pytest.approx(omega, rel=0.01)


def test_v9_rotation_cuts_slack_off_drag_horizontal_well():
    # The same in the horizontal well, slack-off: vertical (no contact), build (contact
    # force depends on the tension, capstan) and lateral. The prediction is the static
    # model with the axial friction coefficient of each segment cut by its factor,
    # mu_eff,i = mu_k,i v / sqrt(v^2 + (r_c,i omega)^2).
    v = 0.02
    omega = 60.0 * RPM
    common = ("operation.mode=slack_off", f"operation.trip_speed={v}", "operation.ramp_time=5")
    still = dh.simulate(dh.HORIZONTAL_WELL, 60.0, *common, "operation.surface_rpm=0")
    turning = dh.simulate(dh.HORIZONTAL_WELL, 60.0, *common, "operation.surface_rpm=60")
    indep = dh.simulate(dh.HORIZONTAL_WELL, 60.0, *common, "operation.surface_rpm=60",
                        "simulation.friction_coupling=independent")
    model = still.model
    b = model.bundle
    free = torque_drag(b).rotating_hookload
    damp = -_axial_damping(model, v)

    def drag(r):
        return r.mean(L.O_HOOKLOAD, 30.0, 60.0) - free - damp

    factor = v / np.hypot(v, b.contact_radius * omega)
    pred_still = torque_drag(b).slack_off_hookload - free
    pred_turning = torque_drag(b, mu=b.mu_kinetic * factor).slack_off_hookload - free
    # Not rotating at 0.02 m/s the string partly stick-slips axially (8 % of the contact
    # samples stuck) but the mean drag is the kinetic one: measured +0.16 %; 2 % (V10).
    assert drag(still) == pytest.approx(pred_still, rel=0.02)
    # Rotating: drag cut to 2.8 % of the still value. Measured ratio 0.02835 against
    # 0.02840 predicted (-0.16 %); 2 % for the same reasons as in the lateral plus the
    # capstan of the small mud-damping force.
    ratio = drag(turning) / drag(still)
    assert ratio == pytest.approx(pred_turning / pred_still, rel=0.02)
    assert ratio < 0.035
    # independent coupling: no relief (measured ratio 1.0000)
    assert drag(indep) / drag(still) == pytest.approx(1.0, rel=0.01)


# ---------------------------------------------------------------------------------------
# 6. V6 / V7: free vibration from the time response
# ---------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def free_vibration():
    """Uniform vertical pipe, no friction, no damping: an axial velocity kick of
    0.01 m/s at the bit and a step of the quill speed to 10 rpm at t = 0 (ramp 0: the
    string starts at rest under a quill already turning). 30 s at dt = 0.31 ms."""
    model = dh.model_of(dh.VERTICAL)
    n = model.n
    model.y0[n + n - 1] = 0.01  # bit axial velocity, m/s
    return dh.Run(model, 30.0)


def test_v6_axial_free_vibration_frequencies(free_vibration):
    r = free_vibration
    b = r.model.bundle
    rig = r.model.plan.rig
    # The axial top of the dynamic model is the hook (100 kg) on the drill line
    # (1e9 N/m) tied to the held block: the exact lumped reference is the chain with the
    # hook as an extra node, fixed at the block.
    f_hook = chain_frequencies(np.r_[rig.hook_mass, b.mass],
                               np.r_[rig.drill_line_stiffness, b.k_axial],
                               n_modes=3, top="fixed", bottom="free")
    f_fixed = axial_frequencies(b, n_modes=3, top="fixed", bottom="free")
    t = r.time
    v_bit = r.bit_axial_velocity
    df = f_fixed[0]
    for j in range(3):
        f_sim = dh.spectral_peak(t, v_bit, f_hook[j] - 0.4 * df, f_hook[j] + 0.4 * df)
        # Against the exact chain: symplectic Euler shifts a mode by (omega h)^2 / 24
        # (< 1e-5 here) and the spectral peak estimate (30 cycles of mode 1, Hann window,
        # interpolated) is good to ~1e-5. Measured |err| <= 4e-6; 0.1 %.
        assert f_sim == pytest.approx(f_hook[j], rel=1e-3), j
        # Against the top-fixed string alone (MODEL.md V6 boundary): the 1e9 N/m line
        # adds a top compliance 1e-9 m/N next to the string's L/EA = 1.7e-6 m/N, which
        # lowers the modes by 0.06 % (measured -0.058 %). 2 % as asked of V6.
        assert f_sim == pytest.approx(f_fixed[j], rel=0.02), j
    # the first mode at ~1.0 Hz: 4-1/2 in pipe with the internal mud in the axial mass
    assert 0.9 < f_fixed[0] < 1.1


def test_v6_torsional_free_vibration_frequencies(free_vibration):
    r = free_vibration
    # the prescribed quill speed is a fixed top for the torsional perturbation
    f_ref = torsional_frequencies(r.model.bundle, n_modes=3, top="fixed", bottom="free")
    w_bit = r.out[L.O_BIT_OMEGA]
    # the string follows the quill on average
    assert w_bit[r.window(5.0)].mean() == pytest.approx(10.0 * RPM, rel=0.02)
    for j in range(3):
        f_sim = dh.spectral_peak(r.time, w_bit, f_ref[j] - 0.4 * f_ref[0],
                                 f_ref[j] + 0.4 * f_ref[0])
        # exact chain, same numerics as the axial case; measured |err| <= 2e-6; 0.1 %
        assert f_sim == pytest.approx(f_ref[j], rel=1e-3), j


def test_v7_torsional_pipe_with_bha():
    """MODEL.md V7: 2800 m of pipe on a 60 m collar BHA (J_BHA/J_pipe = 0.18), fixed top.

    Continuous pipe with a rigid end inertia: beta tan beta = J_pipe / J_BHA,
    f1 = beta sqrt(k_pipe / J_pipe) / (2 pi) with k_pipe = G I_p / L.
    """
    text = dh.VERTICAL.replace("md: [0, 1000]", "md: [0, 2870]").replace(
        "bottom_md: 1000", "bottom_md: 2870").replace(
        '  - {type: drill_pipe, length: 999.7, od: "4.5 in", id: 0.09718, linear_mass: 27.4}\n',
        '  - {type: drill_pipe, length: 2800, od: "4.5 in", id: 0.09718, linear_mass: 27.4}\n'
        '  - {type: collar, length: 60, od: "6.75 in", id: 0.0714, linear_mass: 150}\n')
    r = dh.simulate(text, 40.0)
    b = r.model.bundle
    types = np.array([b.component_types[c] for c in b.component_index])
    pipe = types == "drill_pipe"
    j_pipe = float(b.inertia[pipe].sum())
    j_bha = float(b.inertia[~pipe].sum())  # collars + bit
    k_pipe = 1.0 / float(np.sum(1.0 / b.k_torsion[pipe]))
    beta = brentq(lambda x: x * math.tan(x) - j_pipe / j_bha, 1e-9, 0.5 * math.pi - 1e-12)
    f_v7 = beta * math.sqrt(k_pipe / j_pipe) / (2.0 * math.pi)
    f_chain = torsional_frequencies(b, n_modes=1)[0]
    f_sim = dh.spectral_peak(r.time, r.out[L.O_BIT_OMEGA], 0.5 * f_chain, 1.5 * f_chain)
    # time response vs the lumped chain: measured -1e-5; 0.1 % (numerics as above)
    assert f_sim == pytest.approx(f_chain, rel=1e-3)
    # vs the continuous V7 formula: each node carries its whole segment's inertia at the
    # segment bottom, which lowers the first mode by ~1/(2 N) (MODEL.md V6 table: 0.8 %
    # at N = 60); N = 94 pipe segments: measured -0.44 % (0.2159 vs 0.2169 Hz); 1.5 %.
    assert f_sim == pytest.approx(f_v7, rel=0.015)
    assert 0.2 < f_v7 < 0.24  # ~0.22 Hz, a period of ~4.6 s


# ---------------------------------------------------------------------------------------
# 7. V14: energy audit of complete runs (HDF5 attribute)
# ---------------------------------------------------------------------------------------

ENERGY_CASES = {
    "rotating_off_bottom": (dh.HORIZONTAL_WELL, ["simulation.duration=20"]),
    "pick_up": (dh.HORIZONTAL_WELL, ["operation.mode=pick_up", "operation.surface_rpm=0",
                                     "simulation.duration=20"]),
    "slack_off": (dh.HORIZONTAL_WELL, ["operation.mode=slack_off", "operation.surface_rpm=0",
                                       "simulation.duration=20"]),
    "pick_up_rotating": (dh.HORIZONTAL_WELL, ["operation.mode=pick_up", "simulation.duration=20"]),
    "drilling": (dh.HORIZONTAL_WELL, ["operation.mode=drilling", "simulation.duration=30"]),
    "drilling_induction_top_drive": (dh.HORIZONTAL_WELL, [
        "operation.mode=drilling", "top_drive.model=induction", "simulation.duration=20"]),
    # the shipped plan: mud motor and agitator add their own work terms
    "drilling_motor_agitator": (REPO / "configs" / "horizontal_well.yaml",
                                ["operation.mode=drilling", "simulation.duration=10"]),
}


@pytest.mark.parametrize("case", list(ENERGY_CASES))
def test_v14_energy_audit(case, tmp_path):
    source, overrides = ENERGY_CASES[case]
    if isinstance(source, Path):
        loaded = load_plan(source, overrides)
    else:
        loaded = dh.load(source, *overrides)
    path = tmp_path / f"{case}.h5"
    result = run(loaded, path, overwrite=True)
    assert result.complete
    with h5py.File(path, "r") as f:
        stored = json.loads(f.attrs["energy_audit"])
        e = {key: f["energy"][key][:] for key in f["energy"]}
    assert stored == pytest.approx(result.energy, rel=1e-12)
    # MODEL.md V14: residual below 0.5 % of the input work. Symplectic Euler conserves a
    # modified energy, so the residual is an O(dt) oscillation, not a drift: measured
    # 6e-6 .. 3e-5 (it halves with dt). A work term that is missing or counted with the
    # wrong sign costs the size of that term, typically 10-100 % of the input. What the
    # audit cannot see is a wrong force that is booked consistently: the friction
    # dissipation is summed from the force the element applied, so a wrong coefficient
    # (mu_s used while slipping) balances as well as the right one. That is checked by
    # test_friction_dissipation_is_mu_k_n_v below.
    assert stored["relative_residual"] < 0.005
    assert stored["input_work"] > 0.0
    # the same balance at every stored sample, from the stored channels
    inputs = (e["top_drive_work"] + e["block_work"] + e["agitator_work"] + e["gravity_work"]
              + e["motor_work"])
    losses = e["friction_dissipation"] + e["damping_dissipation"] + e["bit_work"]
    residual = (e["mechanical_energy"] - e["mechanical_energy"][0]) - (inputs - losses)
    assert residual[-1] == pytest.approx(stored["residual"], rel=1e-9, abs=1e-6)
    assert np.abs(residual).max() < 0.005 * stored["input_work"]
    # dissipation is dissipation
    assert e["damping_dissipation"][-1] > 0.0
    assert e["friction_dissipation"][-1] > 0.0


def test_friction_dissipation_is_mu_k_n_v(tmp_path):
    """Pulling out of hole without rotation (0.2 m/s), every wall contact slides: it must
    dissipate mu_k N |v| (MODEL.md 1.2, SLIP), with mu_k the plan's kinetic coefficient
    (0.20 cased, 0.25 open hole) and N, v the stored channels. The rate of the stored
    cumulative friction dissipation over the last 10 s is compared with the time mean of
    sum mu_k N |v| over the samples. Measured agreement 0.02 %; 2 % allows for sampling
    and the few contacts near the stick band. mu_s in slip would be 20 % high."""
    loaded = dh.load(dh.HORIZONTAL_WELL, "operation.mode=pick_up", "operation.surface_rpm=0",
                     "simulation.duration=20",
                     "simulation.output.string_interval=0.01")  # N, v at every sample
    path = tmp_path / "pick_up.h5"
    result = run(loaded, path, overwrite=True)
    assert result.complete
    bundle, _ = bundle_from_loaded(loaded)
    with h5py.File(path, "r") as f:
        t = f["time"][:]
        dissipated = f["energy/friction_dissipation"][:]
        normal = f["string/normal_force"][:].astype(float)
        speed = np.abs(f["string/axial_velocity"][:].astype(float))
        stuck = f["string/stuck"][:]
    window = t >= t[-1] - 10.0
    assert not stuck[window].any()  # all sliding: the check is about the slip force
    assert np.all(speed[window][:, normal[window].max(axis=0) > 0] > 0.01)  # >> v_b
    # the plan's coefficients by hand: cased above 1100 m, open below
    mid = 0.5 * (bundle.md_top + bundle.md_bottom)
    mu_k = np.where(mid <= 1100.0, 0.20, 0.25)
    expected = float(np.mean(np.sum(mu_k[None, :] * normal[window] * speed[window], axis=1)))
    t_w = t[window]
    measured = (dissipated[window][-1] - dissipated[window][0]) / (t_w[-1] - t_w[0])
    assert expected > 1e4  # W: tens of kW, a real load
    assert measured == pytest.approx(expected, rel=0.02)


# ---------------------------------------------------------------------------------------
# 8. convergence of the fixed step (drilling, bit stick-slip)
# ---------------------------------------------------------------------------------------


def test_fixed_step_convergence_drilling():
    # Drilling at 60 kN, 60 rpm, Yigit bit: torsional stick-slip of the bit (period
    # ~4.5 s, bit peaks ~15 rad/s against 6.3 at the quill). Statistics over 20-120 s
    # (~22 cycles) at dt = 2 ms (the default for this string) and 1 ms.
    stats = {}
    for dt in (0.002, 0.001):
        r = dh.simulate(dh.HORIZONTAL_WELL, 120.0, "operation.mode=drilling",
                        f"simulation.integrator.dt={dt}")
        assert r.status == 0 and r.solver.dt == pytest.approx(dt, rel=1e-12)
        w = r.window(20.0, 120.0)
        bit = r.out[L.O_BIT_OMEGA]
        ups = dh.upward_crossings(r.time[w], bit[w], 10.0)
        stats[dt] = {"mean": bit[w].mean(), "std": bit[w].std(),
                     "wob": r.out[L.O_WOB][w].mean(), "period": np.diff(ups).mean()}
    coarse, fine = stats[0.002], stats[0.001]
    # a real stick-slip limit cycle, not a steady rotation
    assert coarse["std"] > 0.5 * 60.0 * RPM
    assert 3.0 < coarse["period"] < 8.0
    # First-order scheme on a switched limit cycle: halving dt moves the stick-slip
    # period by ~0.05 %. The mean bit speed over a window is the quill speed plus
    # (change of string twist)/window, so it mostly measures where in the cycle the window
    # ends; ~22 cycles keep that small. Measured changes 2 -> 1 ms: mean -0.054 %,
    # std -0.12 %, WOB -0.007 %, period -0.053 % (1 -> 0.5 ms: about half of each, first
    # order). With c_v' = 0.01 (stronger stick-slip) they were 0.25 / 0.20 / 0.02 /
    # 0.14 %. The limit asked is 1 %.
    for key in ("mean", "std", "wob", "period"):
        assert fine[key] == pytest.approx(coarse[key], rel=0.01), key


# ---------------------------------------------------------------------------------------
# 9. stable time-step guard
# ---------------------------------------------------------------------------------------


def test_stable_dt_guard(tmp_path):
    # undamped string (VERTICAL): the symplectic-Euler limit 2/omega_max is then exact
    model = dh.model_of(dh.VERTICAL)
    _, limit = make_solver(model)
    h_max = limit.stable_time_step
    # the output interval is set to dt so that choose_step keeps dt as given (it would
    # otherwise round it down to divide the interval)

    def settings(dt, force=False):
        return [f"simulation.integrator.dt={dt!r}", f"simulation.output.interval={dt!r}",
                f"simulation.integrator.force={'true' if force else 'false'}"]

    above = 1.01 * h_max
    below = 0.99 * h_max
    with pytest.raises(ConfigError) as info:
        make_solver(dh.model_of(dh.VERTICAL, *settings(above)))
    assert [p.path for p in info.value.problems] == ["simulation.integrator.dt"]
    assert "force" in info.value.problems[0].message
    # run() refuses the same plan before writing anything
    with pytest.raises(ConfigError):
        run(dh.load(dh.VERTICAL, *settings(above)), tmp_path / "x.h5")

    # force: true runs it, and the limit is real: with an axial kick the highest mode
    # grows without bound at 1.01 x the limit and stays bounded at 0.99 x.
    outcome = {}
    for name, dt, force in (("above", above, True), ("below", below, False)):
        m = dh.model_of(dh.VERTICAL, *settings(dt, force))
        solver, _ = make_solver(m)
        assert solver.dt == pytest.approx(dt, rel=1e-12)
        m.y0[m.n + m.n - 1] = 0.01
        chunk = FixedStepSolver(m, solver.dt, solver.every).run_chunk(int(5.0 / dt))
        outcome[name] = (chunk.status, np.nanmax(np.abs(chunk.onode[L.ON_AXIAL_VEL])))
    assert outcome["above"][0] == 1  # non-finite state detected
    assert outcome["below"][0] == 0
    assert outcome["below"][1] <= 0.0100001  # the kick never grows (energy conserved)
