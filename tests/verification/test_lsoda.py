"""The LSODA verification solver (MODEL.md 3.4 "smooth" mode): banded Jacobian of the
permuted state, agreement with the fixed-step integrator on smooth cases, and a full run.

Measured when written (fixed step at its default dt, LSODA rtol 1e-6 / atol 1e-8,
smoothing speed v_s = the stick band 1e-4 m/s, samples every 10 ms):

* vertical 600 m string (no wall contact), prescribed 60 rpm, 1 s ramp, 3 s: largest
  difference of the bit speed 0.18 % and of the surface torque 0.05 % of their range
  (mid-string torque 0.07 %). Induction top drive (bit speed / surface torque / quill
  speed): none 0.36 / 0.21 / 0.30 %, pi 0.03 / 0.25 / 0.003 %, soft_torque
  0.19 / 0.44 / 0.22 %.
* 60 deg J-well, sliding friction everywhere after the 1 s ramp (60 rpm), means over the
  last second: bit speed 0.45 %, surface torque 0.08 %, hookload and summed friction
  torque < 1e-10. Whole histories, start-up stick included: 1.0 % of the range.
"""

from __future__ import annotations

import json
import warnings

import h5py
import numpy as np
import pytest

from drillsim import layout as L
from drillsim.config.loader import load_plan_text
from drillsim.kernels.rhs import banded_jacobian, rhs_permuted
from drillsim.simulation import prepare, run
from drillsim.solvers.fixed import FixedStepSolver
from drillsim.solvers.lsoda import LsodaSolver, band_of, permutation
from drillsim.stability import choose_step, model_step_limit

INTERVAL = 0.01  # s, output samples

# a 600 m vertical string: soft-string normal force zero everywhere, so no friction
VERTICAL = """\
name: lsoda vertical
trajectory:
  survey: {md: [0, 600], inclination: [0, 0], azimuth: [0, 0]}
wellbore:
  - {type: open, bottom_md: 600, diameter: "8.5 in"}
string:
  - {type: drill_pipe, length: 509.7, od: "5 in", id: "4.276 in", linear_mass: "21.9 lb/ft"}
  - {type: collar, length: 90, od: "6.5 in", id: "2.8125 in"}
  - {type: bit, diameter: "8.5 in"}
top_drive: {model: prescribed}
operation: {mode: rotating_off_bottom, surface_rpm: 60, ramp_time: 1.0}
simulation: {duration: 3, segment_length: 30}
"""

# 300 m vertical, 10 deg/30 m build to 60 deg, 400 m tangent: wall contact below 300 m
JWELL = """\
name: lsoda j-well
trajectory:
  sections:
    - {vertical: 300}
    - {build: {rate: "10 deg/30m", to_inclination: 60}}
    - {hold: 400}
wellbore:
  - {type: open, bottom_md: 880, diameter: "8.75 in", friction: {static: 0.30, kinetic: 0.25}}
string:
  - {type: drill_pipe, length: 789.7, od: "4.5 in", id: 0.09718, linear_mass: 27.4, tool_joint_od: "6.25 in"}
  - {type: collar, length: 90, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: bit, diameter: "8.75 in"}
top_drive: {model: prescribed}
operation: {mode: rotating_off_bottom, surface_rpm: 60, ramp_time: 1.0}
simulation: {duration: 3, segment_length: 30}
"""

# everything that couples states: 3-D survey (azimuth change), wall contact from the top
# node down, agitator, mud motor, drilling with an undulating rock face, autodriller
DRILLING = """\
name: lsoda band check
trajectory:
  survey: {md: [0, 30, 300, 500], inclination: [0, 5, 40, 60], azimuth: [0, 10, 30, 60]}
wellbore:
  - {type: open, bottom_md: 500, diameter: "8.75 in", friction: {static: 0.30, kinetic: 0.25}}
string:
  - {type: drill_pipe, length: 400, od: "4.5 in", id: 0.09718, linear_mass: 27.4, tool_joint_od: "6.25 in"}
  - {type: agitator, length: 6, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: collar, length: 85.7, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: mud_motor, length: 8, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: bit, diameter: "8.75 in"}
bit_rock: {model: yigit, undulation_amplitude: 0.0005}
top_drive: TOP_DRIVE
operation: {mode: drilling, surface_rpm: 60, flow_rate: "400 gpm", wob_setpoint: 20000}
simulation: {duration: 1, segment_length: 30}
"""

TOP_DRIVES = {
    "prescribed": "{model: prescribed}",
    "induction": "{model: induction, control: none}",
    "pi": "{model: induction, control: pi}",
    "soft_torque": "{model: induction, control: soft_torque}",
}


def _model(text: str, top_drive: str | None = None):
    if top_drive is not None:
        text = text.replace("top_drive: {model: prescribed}", f"top_drive: {top_drive}")
        text = text.replace("top_drive: TOP_DRIVE", f"top_drive: {top_drive}")
    return prepare(load_plan_text(text))


def _both(model, duration: float):
    """(fixed chunk, lsoda chunk, lsoda solver) over `duration` s from t = 0."""
    dt, every = choose_step(None, model_step_limit(model), INTERVAL)
    m = round(duration / INTERVAL)
    fixed = FixedStepSolver(model, dt, every).run_chunk(m)
    solver = LsodaSolver(model, INTERVAL)
    smooth = solver.run_chunk(m)
    assert fixed.status == 0 and smooth.status == 0, solver.message
    assert len(smooth.time) == m
    np.testing.assert_allclose(smooth.time, fixed.time, rtol=0, atol=1e-12)
    return fixed, smooth, solver


def _max_diff_of_range(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.ptp(a))


# --------------------------------------------------------------------------- (a) band
def _generic_state(model, solver, t_rng=3):
    """A state away from any symmetry: rotating, moving axially, bit in contact."""
    rng = np.random.default_rng(t_rng)
    n = model.n
    b = 4 * n
    y = np.zeros(solver.m)
    y[:solver.n_mech] = model.y0
    y[:n] += 1e-4 * rng.standard_normal(n)
    y[n:2 * n] = 2e-3 * rng.standard_normal(n)
    y[2 * n:3 * n] = rng.uniform(0, 6, n)
    y[3 * n:4 * n] = 4.0 + 0.5 * rng.standard_normal(n)
    y[b + L.V_HOOK] = 1e-3
    y[b + L.TH_TD] = 7.0
    y[b + L.W_TD] = 5.0
    y[b + L.X_BLOCK] = 1e-3
    y[b + L.FEED_INT] = 100.0
    y[b + L.TH_ROTOR] = 2.0
    y[b + L.W_ROTOR] = y[4 * n - 1] + 8.0
    y[b + L.TD_INT] = 0.1
    y[b + L.TD_TORQUE] = 3000.0
    y[b + L.TD_TLP] = 2000.0
    y[solver.n_mech:] = rng.uniform(0, 1e4, L.N_E)
    return y


def _fd_pattern(solver, t, z):
    """Exact-zero pattern of the finite-difference Jacobian d dz_i / d z_j (all columns)."""
    m = solver.m
    y = np.empty(m)
    dy = np.empty(m)
    dz0 = np.empty(m)
    rhs_permuted(t, z, solver.perm, solver.NP, solver.SP, y, dy, dz0)
    nonzero = np.zeros((m, m), dtype=bool)
    dz1 = np.empty(m)
    for j in range(m):
        zp = z.copy()
        zp[j] += 1e-6 * max(abs(z[j]), 1.0)
        rhs_permuted(t, zp, solver.perm, solver.NP, solver.SP, y, dy, dz1)
        nonzero[:, j] = dz1 != dz0
    return nonzero, dz0


@pytest.mark.parametrize("top_drive", list(TOP_DRIVES))
def test_banded_structure_holds_every_fd_jacobian_entry(top_drive):
    model = _model(DRILLING, TOP_DRIVES[top_drive])
    assert model.motor and model.agitator_node >= 0 and model.SP[L.SP_S0] > 0
    solver = LsodaSolver(model, INTERVAL)
    lband, uband = solver.band
    k = solver.n_mech  # mechanical states; the energy accumulators are last
    y = _generic_state(model, solver)
    z = y[solver.perm]
    for t in (0.5, 3.0):  # inside and after the start-up ramp (soft_torque branches)
        nz, _ = _fd_pattern(solver, t, z)
        # the energy accumulators feed back into nothing
        assert not nz[:, k:].any()
        mech = nz[:k, :k]
        rows, cols = np.nonzero(mech)
        assert np.all(rows - cols <= lband), f"entry below the band, lband={lband}"
        assert np.all(cols - rows <= uband), f"entry above the band, uband={uband}"
        # every numerical dependence is in the structural pattern
        pattern = solver.pattern[np.ix_(solver.perm, solver.perm)][:k, :k]
        assert not (mech & ~pattern).any()
        # and the band is tight: the finite differences reach both of its edges
        assert band_of(mech, np.arange(k), k) == (lband, uband)
    expected = {"prescribed": (7, 5), "induction": (7, 5), "pi": (7, 5), "soft_torque": (7, 12)}
    assert (lband, uband) == expected[top_drive]


def test_band_without_motor_undulation_or_contact():
    # vertical: no normal force, so omega_i' does not see x_{i-1}: (5, 4)
    solver = LsodaSolver(_model(VERTICAL), INTERVAL)
    assert solver.band == (5, 4)
    # wall contact: omega_i' depends on x_{i-1} through N_i(T_i): (7, 4)
    solver = LsodaSolver(_model(JWELL), INTERVAL)
    assert solver.band == (7, 4)


def test_numba_band_jacobian_matches_dense_finite_differences():
    model = _model(DRILLING, TOP_DRIVES["pi"])
    solver = LsodaSolver(model, INTERVAL)
    lband, uband = solver.band
    m, k = solver.m, solver.n_mech
    z = _generic_state(model, solver)[solver.perm]
    t = 3.0
    y = np.empty(m)
    dy = np.empty(m)
    dz0 = np.empty(m)
    rhs_permuted(t, z, solver.perm, solver.NP, solver.SP, y, dy, dz0)
    packed = np.empty((lband + uband + 1, m))
    banded_jacobian(t, z, dz0, solver.perm, solver.NP, solver.SP, lband, uband, k, packed)
    # one column at a time with the same one-sided step: the grouped (Curtis-Powell-Reid)
    # evaluation must give the same numbers, since the columns perturbed together never
    # share a row inside the band
    dense = np.zeros((m, m))
    dz1 = np.empty(m)
    for j in range(k):
        zp = z.copy()
        zp[j] = z[j] + 1.4901161193847656e-08 * max(abs(z[j]), 1.0)
        rhs_permuted(t, zp, solver.perm, solver.NP, solver.SP, y, dy, dz1)
        dense[:, j] = (dz1 - dz0) / (zp[j] - z[j])
    # (rows of the mechanical states; an energy row sums over all columns of a group)
    for j in range(k):
        for i in range(max(0, j - uband), min(k, j + lband + 1)):
            assert packed[uband + i - j, j] == dense[i, j], (i, j)
    assert (np.abs(dense[:k, :k]) > 0).sum() > 4 * k  # not trivially zero


def test_permutation_interleaves_nodes():
    n = 4
    perm = permutation(n)
    assert perm.size == L.n_state(n) + L.N_E
    top = 9
    for i in range(n):
        assert list(perm[top + 4 * i: top + 4 * i + 4]) == [i, n + i, 2 * n + i, 3 * n + i]
    assert perm[top - 1] == 4 * n + L.W_TD and perm[top - 4] == 4 * n + L.X_HOOK
    assert list(perm[top + 4 * n: top + 4 * n + 3]) == [4 * n + L.X_ROCK, 4 * n + L.W_ROTOR,
                                                        4 * n + L.TH_ROTOR]


def test_invalid_band_falls_back_to_dense_and_agrees():
    model = _model(VERTICAL)
    m = round(0.3 / INTERVAL)
    banded = LsodaSolver(model, INTERVAL)
    with pytest.warns(UserWarning, match="dense Jacobian"):
        narrow = LsodaSolver(model, INTERVAL, lband=2, uband=1)
    assert narrow.band is None
    dense = LsodaSolver(model, INTERVAL, banded=False)
    assert dense.band is None
    wide = LsodaSolver(model, INTERVAL, lband=8, uband=6)  # wider than needed is valid
    assert wide.band == (8, 6)
    ref = banded.run_chunk(m)
    for other in (narrow, dense, wide):
        got = other.run_chunk(m)
        assert got.status == 0
        for ch in (L.O_BIT_OMEGA, L.O_SURF_TORQUE):
            # to the solver tolerance (rtol 1e-6): 1e-4 of the range
            assert _max_diff_of_range(ref.out[ch], got.out[ch]) < 1e-4


def test_failure_returns_status_1():
    model = _model(VERTICAL)
    solver = LsodaSolver(model, INTERVAL)
    solver.SP[L.SP_GRAV] = np.nan  # poisons every acceleration
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the failure is reported, not warned
        chunk = solver.run_chunk(5)
    assert chunk.status == 1
    assert len(chunk.time) == 0 and chunk.energy.shape == (0, L.N_E + 1)
    assert solver.message
    again = solver.run_chunk(5)
    assert again.status == 1 and len(again.time) == 0


# ------------------------------------------------------- (b) fixed step against LSODA
def test_fixed_and_lsoda_agree_without_friction():
    """Vertical string spun up off bottom (no wall contact): whole histories, 3 s."""
    fixed, smooth, _ = _both(_model(VERTICAL), 3.0)
    for ch in (L.O_BIT_OMEGA, L.O_SURF_TORQUE):
        assert np.ptp(fixed.out[ch]) > 0
        # 1 % of the range (measured 0.18 % for the bit speed, 0.05 % for the torque)
        assert _max_diff_of_range(fixed.out[ch], smooth.out[ch]) < 0.01
    # along-string torque at mid-string too
    mid = fixed.onode.shape[2] // 2
    a = fixed.onode[L.ON_TORQUE, :, mid]
    b = smooth.onode[L.ON_TORQUE, :, mid]
    assert _max_diff_of_range(a, b) < 0.01


@pytest.mark.parametrize("top_drive", ["induction", "pi", "soft_torque"])
def test_fixed_and_lsoda_agree_with_the_induction_top_drive(top_drive):
    fixed, smooth, _ = _both(_model(VERTICAL, TOP_DRIVES[top_drive]), 3.0)
    for ch in (L.O_BIT_OMEGA, L.O_SURF_TORQUE, L.O_TD_OMEGA):
        # 1.5 % of the range (measured at most 0.44 %, soft_torque surface torque)
        assert _max_diff_of_range(fixed.out[ch], smooth.out[ch]) < 0.015


def test_fixed_and_lsoda_agree_on_sliding_friction():
    """J-well rotating at 60 rpm: after the ramp every contact slides (nothing sticks in
    the fixed step), so the kinetic friction of both models is mu_k N; means of the last
    second within 2 % (measured 0.45 % bit speed, 0.08 % surface torque)."""
    fixed, smooth = assert_sliding_agreement(JWELL)
    assert not smooth.onode[L.ON_STUCK].any()


def assert_sliding_agreement(text: str):
    """The J-well rotating at 60 rpm (JWELL or a variant): after the ramp there is wall
    contact and nothing sticks in the fixed step; bit speed, surface torque, hookload and
    the summed friction torque of both paths agree within 2 % over the last second.
    Returns the (fixed, lsoda) chunks."""
    fixed, smooth, _solver = _both(_model(text), 3.0)
    late = fixed.time > 2.0
    assert np.max(fixed.onode[L.ON_NORMAL][late]) > 0  # there is wall contact ...
    assert not fixed.onode[L.ON_STUCK][late].any()  # ... and it slides
    for ch in (L.O_BIT_OMEGA, L.O_SURF_TORQUE, L.O_HOOKLOAD):
        a = fixed.out[ch][late].mean()
        b = smooth.out[ch][late].mean()
        assert abs(a - b) <= 0.02 * abs(a), (ch, a, b)
    # the friction torque along the string, summed, agrees as well
    a = fixed.onode[L.ON_FRICTION_TORQUE][late].sum(axis=1).mean()
    b = smooth.onode[L.ON_FRICTION_TORQUE][late].sum(axis=1).mean()
    assert abs(a - b) <= 0.02 * abs(a)
    return fixed, smooth


def test_lsoda_energy_accumulators_balance():
    """The work terms are integrated states: their balance with the mechanical energy
    holds to the solver tolerance (fixed step: its own audit)."""
    from drillsim.simulation import energy_audit

    model = _model(DRILLING, TOP_DRIVES["induction"])
    solver = LsodaSolver(model, INTERVAL)
    first = solver.initial_sample()
    chunk = solver.run_chunk(50)
    assert chunk.status == 0 and chunk.energy.shape == (50, L.N_E + 1)
    audit = energy_audit(chunk.energy[-1], first.energy[0, -1])
    assert audit["input_work"] > 0
    assert audit["relative_residual"] < 1e-5


# ---------------------------------------------------------------- (c) a complete run
def test_run_with_lsoda_writes_a_complete_hdf5(tmp_path):
    text = JWELL.replace("simulation: {duration: 3, segment_length: 30}",
                         "simulation: {duration: 0.5, segment_length: 30, "
                         "integrator: {method: lsoda}}")
    loaded = load_plan_text(text, base_dir=tmp_path)
    out = tmp_path / "lsoda.h5"
    result = run(loaded, out)
    assert result.complete and result.simulated_time == pytest.approx(0.5)
    assert result.energy["relative_residual"] < 1e-5
    with h5py.File(out, "r") as f:
        assert bool(f.attrs["complete"])
        settings = json.loads(f.attrs["integrator"])
        assert settings["method"] == "lsoda" and settings["dt"] is None
        time = f["time"][:]
        assert len(time) == 51
        np.testing.assert_allclose(time, np.arange(51) * INTERVAL, atol=1e-12)
        for name in ("bit/angular_velocity", "surface/torque", "surface/hookload",
                     "energy/mechanical_energy", "energy/friction_dissipation"):
            assert f[name].shape == (51,)
            assert np.all(np.isfinite(f[name][:]))
        # the along-string histories every 0.1 s (simulation.output.string_interval)
        assert f["string/axial_force"].shape == (6, result.n_nodes)
        np.testing.assert_array_equal(f["string/time"][:], time[::10])
        assert f["surface/torque"][-1] > 0


def test_derived_pattern_couples_the_detournay_rock_face_to_the_bit():
    """The rock face advances at the ROP of the law for detournay as well as yigit, so
    X_ROCK' depends on the bit's position, speed and rotation speed (the hand-written
    pattern of earlier versions had this for yigit only)."""
    text = DRILLING.replace("bit_rock: {model: yigit, undulation_amplitude: 0.0005}",
                            "bit_rock: {model: detournay}")
    model = _model(text, TOP_DRIVES["pi"])
    solver = LsodaSolver(model, INTERVAL)
    n = model.n
    b = 4 * n
    rock_row = solver.pattern[b + L.X_ROCK]
    assert rock_row[n - 1] and rock_row[2 * n - 1]  # bit position and velocity
    assert rock_row[b + L.W_ROTOR]  # the bit turns with the motor rotor
    assert not rock_row[: n - 1].any()  # and nothing above the bit node
