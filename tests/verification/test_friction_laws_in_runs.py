"""The friction laws and the weight-only normal force in whole-string runs (issue 11):
the energy audit with every law and coupling, fixed step against LSODA on a sliding
case, the static level of the threshold law at steady state, and N = |W sin a| of
`weight_only` on every node. Tolerances are stated with their reasons."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from drillsim.simulation import run

try:
    import dyn_helpers as dh
    import test_lsoda as tl
except ImportError:  # pragma: no cover
    from tests.verification import dyn_helpers as dh
    from tests.verification import test_lsoda as tl

OPEN = "wellbore.1.friction"
LAWS = {
    "element": [],
    "stribeck": [f"{OPEN}={{static: 0.30, kinetic: 0.25, law: stribeck, "
                 f"stribeck_speed: 0.05, stribeck_exponent: 1.0}}"],
    "threshold": [f"{OPEN}={{static: 0.30, kinetic: 0.25, law: threshold, "
                  f"threshold_speed: 0.01}}"],
}


def _run(tmp_path, *overrides, name="run"):
    loaded = dh.load(dh.HORIZONTAL_WELL, *overrides)
    path = tmp_path / f"{name}.h5"
    result = run(loaded, path, overwrite=True)
    assert result.complete
    return result, path


@pytest.mark.parametrize("coupling", ["resultant", "independent"])
@pytest.mark.parametrize("law", ["stribeck", "threshold"])
@pytest.mark.parametrize("mode", ["rotating_off_bottom", "slack_off"])
def test_energy_audit_with_each_law(law, coupling, mode, tmp_path):
    """V14 with the laws: the friction dissipation is summed from the force each law
    applied, so the balance holds to the scheme's O(dt) oscillation as with the element
    (measured 6e-6 .. 3e-5 there); a law that lost or double-counted work in its held
    or static-level steps would miss by the size of the friction term (10-50 %).
    Measured with the laws: 8.0e-5 .. 1.12e-4 on the default mesh (lumped, dt 1.667 ms),
    6.3e-5 .. 9.0e-5 unlumped (0.769 ms); 2e-4 is still 500x below a lost term."""
    overrides = LAWS[law] + [f"simulation.friction_coupling={coupling}",
                             f"operation.mode={mode}", "simulation.duration=8"]
    if mode == "slack_off":
        overrides.append("operation.surface_rpm=0")
    result, path = _run(tmp_path, *overrides)
    audit = result.energy
    assert audit["relative_residual"] < 2e-4
    with h5py.File(path, "r") as f:
        assert np.all(np.isfinite(f["string/friction_force"][()]))
        stored = json.loads(f.attrs["energy_audit"])
        friction = f["energy/friction_dissipation"][-1]
    assert friction > 0.05 * audit["input_work"]  # the laws' work is a large term
    assert stored == pytest.approx(audit, rel=1e-12)


JWELL_LAWS = {
    "element": "",
    "stribeck": ", law: stribeck, stribeck_speed: 0.05",
    "threshold": ", law: threshold, threshold_speed: 0.01",
}


@pytest.mark.parametrize("law", ["element", "stribeck", "threshold"])
def test_fixed_step_and_lsoda_agree_while_sliding(law):
    """The J-well of test_lsoda rotating at 60 rpm: after the ramp every contact slides
    at r_c omega = 0.36-0.5 m/s, where LSODA's smooth friction equals each law (the
    Stribeck curve at 0.05 m/s adds 0.01-0.03 % to mu_k there, the threshold law is at
    mu_k above 0.01 m/s). Means of the last second within 2 %, as for the element
    (measured there 0.45 % bit speed, 0.08 % surface torque)."""
    text = tl.JWELL.replace("friction: {static: 0.30, kinetic: 0.25}",
                            "friction: {static: 0.30, kinetic: 0.25" + JWELL_LAWS[law] + "}")
    assert JWELL_LAWS[law] in text
    tl.assert_sliding_agreement(text)


def test_stribeck_wall_torque_follows_the_curve_at_each_contacts_speed(tmp_path):
    """Rotating steadily, each contact slides at its own r_c |omega|: the wall torque of
    every sliding lateral node, sample by sample, is mu(r_c |omega|) N r_c with the
    Stribeck curve, from the same run's stored speeds and normal forces; and the surface
    torque rises above the element's (mu_k) accordingly."""
    from drillsim import layout as L
    from drillsim.simulation import prepare

    high = [f"{OPEN}={{static: 0.30, kinetic: 0.25, law: stribeck, stribeck_speed: 0.3}}"]
    # sample by sample: the along-string histories at the full output rate
    every_sample = "simulation.output.string_interval=0.01"
    _, element = _run(tmp_path, "simulation.duration=20", name="element")
    _, stribeck = _run(tmp_path, *high, "simulation.duration=20", every_sample,
                       name="stribeck")
    r_c = prepare(dh.load(dh.HORIZONTAL_WELL, *high)).NP[L.NP_RC]
    with h5py.File(stribeck, "r") as f:
        keep = f["time"][()] >= 15.0
        md = f["string/md"][()]
        torque = np.abs(f["string/friction_torque"][()][keep]).astype(float)
        normal = f["string/normal_force"][()][keep].astype(float)
        omega = f["string/angular_velocity"][()][keep].astype(float)
        axial = f["string/axial_velocity"][()][keep].astype(float)
        tq_st = f["surface/torque"][()][keep].mean()
    with h5py.File(element, "r") as f:
        tq_el = f["surface/torque"][()][f["time"][()] >= 15.0].mean()
    lateral = md > 1400.0
    speed = np.hypot(axial, r_c * omega)[:, lateral]
    mu_curve = 0.25 + 0.05 * np.exp(-speed / 0.3)
    mu_seen = torque[:, lateral] / (normal[:, lateral] * r_c[lateral])
    # the resultant element puts mu N along u: |F_tan| = mu N |r_c w| / |u| ~ mu N
    mu_curve *= np.abs(r_c[lateral] * omega[:, lateral]) / speed
    # 0.5 %: the law takes the speed at the step start, the file the speed at the step
    # end, and stores float32; a wrong curve (v_s, exponent, mu_s - mu_k) misses by > 3 %
    assert np.median(np.abs(mu_seen / mu_curve - 1.0)) < 5e-3
    assert np.median(mu_curve) > 1.02 * 0.25  # the curve is above mu_k here (3 %)
    assert tq_st > 1.01 * tq_el


def test_weight_only_normal_force_is_the_buoyed_weight_component(tmp_path):
    """`weight_only`: N_i = |W_i sin a_i| on every node, whatever the tension, so the
    build section loses its tension x curvature contact force."""
    from drillsim.simulation import prepare
    from drillsim import layout as L

    overrides = ["simulation.normal_force_model=weight_only", "simulation.duration=1"]
    model = prepare(dh.load(dh.HORIZONTAL_WELL, *overrides))
    expected = np.abs(model.NP[L.NP_W] * model.NP[L.NP_SIN])
    _, path = _run(tmp_path, *overrides, name="weight_only")
    _, soft = _run(tmp_path, "simulation.duration=1", name="soft")
    with h5py.File(path, "r") as f:
        normal = f["string/normal_force"][()]
        md = f["string/md"][()]
    # N = sqrt(0 + (0 - W sin a)^2) exactly; the file stores float32 (rtol 6e-8)
    assert np.allclose(normal, expected[None, :], rtol=1e-7, atol=0.0)
    with h5py.File(soft, "r") as f:
        soft_normal = f["string/normal_force"][()][-1]
    build = (md > 1150.0) & (md < 1350.0)
    assert np.all(np.abs(soft_normal[build] - normal[-1][build]) > 1.0)  # the curvature term


def test_weight_only_dynamic_at_steady_state_matches_its_static_model():
    """V10 with `weight_only`: rotating off bottom at 60 rpm, once the start-up has
    decayed (40-60 s), the surface torque equals the static torque and drag on the same
    normal-force model (params.normal_force_bundle) plus the mud's viscous torque; and it
    differs from the soft-string value, so the check sees the model. 0.5 %, as V10b's
    settled window (measured 4e-7 there)."""
    from drillsim import layout as L
    from drillsim.params import normal_force_bundle
    from drillsim.torque_drag import torque_drag

    r = dh.simulate(dh.HORIZONTAL_WELL, 60.0, "simulation.normal_force_model=weight_only")
    model = r.model
    omega = 2.0 * np.pi  # 60 rpm
    viscous = float(np.sum(model.NP[L.NP_CV])) * omega
    static = torque_drag(normal_force_bundle(model.plan, model.bundle),
                         block_weight=model.plan.rig.block_weight)
    soft = torque_drag(model.bundle, block_weight=model.plan.rig.block_weight)
    assert abs(static.off_bottom_torque / soft.off_bottom_torque - 1.0) > 0.003
    torque = r.mean(L.O_SURF_TORQUE, 40.0, 60.0)
    assert torque == pytest.approx(static.off_bottom_torque + viscous, rel=5e-3)
    hookload = r.mean(L.O_HOOKLOAD, 40.0, 60.0)
    assert hookload == pytest.approx(static.rotating_hookload, rel=5e-3)
