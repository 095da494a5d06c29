"""Issue 11 items 1-4, the model side: the friction law and the material of each
component reach the segment bundle and the kernel rows; the normal-force model reaches
the Model; a plan with each law runs."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from drillsim.config.loader import load_plan
from drillsim.errors import ConfigError
from drillsim.kernels.friction_laws import (
    FRICTION_LAW_ELEMENT,
    FRICTION_LAW_STRIBECK,
    FRICTION_LAW_THRESHOLD,
)
from drillsim.model import build_model
from drillsim.params import bundle_from_loaded, place_string
from drillsim.segments import G_ACCEL
from tests.cli_runner import invoke_cli

ROOT = Path(__file__).resolve().parents[2]
VERTICAL = ROOT / "configs" / "vertical_well.yaml"  # pipe 0-1349.7 m, collar, bit
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"

OPEN_STRIBECK = ["wellbore.1.friction={static: 0.3, kinetic: 0.25, law: stribeck, "
                 "stribeck_speed: 0.02, stribeck_exponent: 1.5}"]
OPEN_THRESHOLD = ["wellbore.1.friction={static: 0.3, kinetic: 0.25, law: threshold}"]


# each component on segments of its own (the mesh of the earlier versions), so a
# segment's material is its component's; lumped (the default) a segment spanning several
# components takes equivalent moduli (drillsim.lumping, tests/verification/test_lumping.py)
UNLUMPED = ["simulation.lump_short_components=false"]


def _bundle(plan_path: Path, overrides=()):
    loaded = load_plan(plan_path, UNLUMPED + list(overrides))
    bundle, trajectory = bundle_from_loaded(loaded)
    return loaded, bundle, trajectory


def _collar_rows(bundle):
    return np.array([bundle.component_types[c] == "collar" for c in bundle.component_index])


# --------------------------------------------------------------------------- friction law
def test_default_bundle_has_the_element_law_everywhere():
    _, bundle, _ = _bundle(HORIZONTAL)
    assert np.all(bundle.friction_law == FRICTION_LAW_ELEMENT)
    for name in ("stribeck_speed", "stribeck_exponent", "threshold_speed"):
        assert np.all(getattr(bundle, name) == 0.0), name


def test_stribeck_law_of_a_section_reaches_its_segments():
    _, bundle, _ = _bundle(VERTICAL, OPEN_STRIBECK)
    open_hole = bundle.cased < 0.5
    assert open_hole.any() and (~open_hole).any()
    assert np.all(bundle.friction_law[open_hole] == FRICTION_LAW_STRIBECK)
    assert np.all(bundle.stribeck_speed[open_hole] == 0.02)
    assert np.all(bundle.stribeck_exponent[open_hole] == 1.5)
    assert np.all(bundle.threshold_speed == 0.0)
    # the cased section keeps the element, with no law parameters
    assert np.all(bundle.friction_law[~open_hole] == FRICTION_LAW_ELEMENT)
    assert np.all(bundle.stribeck_speed[~open_hole] == 0.0)


def test_threshold_law_of_a_section_reaches_its_segments_with_its_default_speed():
    _, bundle, _ = _bundle(VERTICAL, OPEN_THRESHOLD)
    open_hole = bundle.cased < 0.5
    assert np.all(bundle.friction_law[open_hole] == FRICTION_LAW_THRESHOLD)
    assert np.all(bundle.threshold_speed[open_hole] == 1.0e-3)
    assert np.all(bundle.threshold_speed[~open_hole] == 0.0)


def test_friction_fit_copy_keeps_the_law():
    _, bundle, _ = _bundle(VERTICAL, OPEN_THRESHOLD)
    fitted = bundle.with_friction(mu_open=0.4)
    assert np.array_equal(fitted.friction_law, bundle.friction_law)
    assert np.array_equal(fitted.threshold_speed, bundle.threshold_speed)


# --------------------------------------------------------------------------- material
def test_default_bundle_has_the_plan_material_on_every_segment():
    loaded, bundle, _ = _bundle(VERTICAL)
    material = loaded.plan.material
    assert np.all(bundle.segment_youngs_modulus == material.youngs_modulus)
    assert np.all(bundle.segment_shear_modulus == material.shear_modulus)
    assert np.all(bundle.segment_density == material.density)


def test_moduli_override_scales_only_that_components_springs():
    _, base, _ = _bundle(VERTICAL)
    _, alloy, _ = _bundle(VERTICAL, ["string.collar.youngs_modulus=110e9",
                                     "string.collar.shear_modulus=42e9"])
    collar = _collar_rows(base)
    # k_a = E A / L, k_t = G I_p / L
    np.testing.assert_allclose(alloy.k_axial[collar], base.k_axial[collar] * 110e9 / 207e9,
                               rtol=1e-13)
    np.testing.assert_allclose(alloy.k_torsion[collar],
                               base.k_torsion[collar] * 42e9 / 79.3e9, rtol=1e-13)
    assert np.array_equal(alloy.k_axial[~collar], base.k_axial[~collar])
    assert np.array_equal(alloy.k_torsion[~collar], base.k_torsion[~collar])
    # the moduli move no mass
    assert np.array_equal(alloy.mass, base.mass)
    assert np.array_equal(alloy.inertia, base.inertia)
    assert np.array_equal(alloy.weight_buoyed, base.weight_buoyed)
    assert np.all(alloy.segment_youngs_modulus[collar] == 110e9)
    assert np.all(alloy.segment_youngs_modulus[~collar] == 207e9)


def test_density_override_of_a_plain_tube_sets_its_mass_inertia_and_buoyancy():
    """The vertical well's collar has no linear_mass: m' = rho A. Titanium (4430 kg/m3)."""
    loaded, base, _ = _bundle(VERTICAL)
    _, light, _ = _bundle(VERTICAL, ["string.collar.density=4430"])
    collar = _collar_rows(base)
    tube = collar.copy()
    tube[-1] = False  # the last node also carries the (steel) bit
    rho_f = loaded.plan.fluid.density
    # m'_steel = rho A L
    np.testing.assert_allclose(light.mass_steel[tube], base.mass_steel[tube] * 4430 / 7850,
                               rtol=1e-13)
    # J = rho I_p L
    np.testing.assert_allclose(light.inertia[tube], base.inertia[tube] * 4430 / 7850,
                               rtol=1e-13)
    # W_b = W_air (1 - rho_f / rho)
    np.testing.assert_allclose(light.weight_buoyed[tube],
                               light.weight_air[tube] * (1 - rho_f / 4430), rtol=1e-13)
    assert np.array_equal(light.k_axial, base.k_axial)
    for name in ("mass", "inertia", "weight_buoyed"):
        assert np.array_equal(getattr(light, name)[~collar], getattr(base, name)[~collar])


def test_bit_keeps_the_plan_materials_buoyancy_on_a_light_component():
    """The last node lumps the collar's last segment and the steel bit: each part takes
    its own buoyancy factor."""
    loaded, light, _ = _bundle(VERTICAL, ["string.collar.density=2800"])
    rho_f = loaded.plan.fluid.density
    bit = place_string(loaded.plan)[-1]
    assert bit.type == "bit" and bit.density == 7850.0
    bit_mass = bit.linear_mass * (bit.md_bottom - bit.md_top)
    tube_mass = light.mass_steel[-1] - bit_mass
    expected = G_ACCEL * (tube_mass * (1 - rho_f / 2800) + bit_mass * (1 - rho_f / 7850))
    assert light.weight_buoyed[-1] == pytest.approx(expected, rel=1e-12)
    # a single factor would lose the bit's difference
    assert light.weight_buoyed[-1] != pytest.approx(
        light.weight_air[-1] * (1 - rho_f / 2800), rel=1e-6)


def test_density_override_with_linear_mass_given_keeps_the_inertia():
    """With linear_mass given, J = m' I_p L / A: the density cancels; the buoyancy
    factor still follows it."""
    overrides = ["string.collar.linear_mass=160"]
    loaded, base, _ = _bundle(VERTICAL, overrides)
    _, light, _ = _bundle(VERTICAL, overrides + ["string.collar.density=4430"])
    collar = _collar_rows(base)
    np.testing.assert_allclose(light.inertia, base.inertia, rtol=1e-13)
    assert np.array_equal(light.mass, base.mass)
    rho_f = loaded.plan.fluid.density
    tube = collar.copy()
    tube[-1] = False
    np.testing.assert_allclose(light.weight_buoyed[tube],
                               light.weight_air[tube] * (1 - rho_f / 4430), rtol=1e-13)


# --------------------------------------------------------------------------- the model
def test_model_carries_the_normal_force_model_and_the_new_resolved_parameters():
    loaded, bundle, trajectory = _bundle(VERTICAL, ["string.collar.density=8000"])
    model = build_model(loaded.plan, trajectory, bundle, base_dir=loaded.base_dir)
    assert model.normal_force_model == "soft_string"
    resolved = json.loads(json.dumps(model.resolved_parameters()))
    assert resolved["normal_force_model"] == "soft_string"
    assert resolved["friction_law_codes"] == {"element": 0.0, "stribeck": 1.0,
                                              "threshold": 2.0}
    for key in ("segment_friction_law", "segment_stribeck_speed",
                "segment_stribeck_exponent", "segment_threshold_speed",
                "segment_youngs_modulus", "segment_shear_modulus", "segment_density"):
        assert len(resolved[key]) == bundle.n, key
    assert [s["law"] for s in resolved["section_friction_laws"]] == ["element", "element"]
    materials = resolved["component_materials"]
    assert [m["type"] for m in materials] == ["drill_pipe", "collar", "bit"]
    assert materials[1]["density"] == 8000.0 and materials[0]["density"] == 7850.0


def test_the_laws_reach_the_kernel_rows():
    """NP_LAW / NP_LAW_SPEED / NP_LAW_EXP per node from the plan; weight_only clears the
    curvature rows NP_DINC / NP_DAZI (N = |W sin a|)."""
    from drillsim import layout as L

    for overrides, code, speed, exponent in (
            (OPEN_STRIBECK, FRICTION_LAW_STRIBECK, 0.02, 1.5),
            (OPEN_THRESHOLD, FRICTION_LAW_THRESHOLD, None, 0.0)):
        loaded, bundle, trajectory = _bundle(HORIZONTAL, overrides)
        model = build_model(loaded.plan, trajectory, bundle, base_dir=loaded.base_dir)
        open_hole = bundle.md_bottom > 1100.0 + 1e-9
        assert np.all(model.NP[L.NP_LAW][open_hole] == code)
        assert np.all(model.NP[L.NP_LAW][~open_hole] == FRICTION_LAW_ELEMENT)
        expected_speed = speed if speed is not None else bundle.threshold_speed[open_hole][0]
        assert expected_speed > 0
        assert np.all(model.NP[L.NP_LAW_SPEED][open_hole] == expected_speed)
        assert np.all(model.NP[L.NP_LAW_SPEED][~open_hole] == 0.0)
        assert np.all(model.NP[L.NP_LAW_EXP][open_hole] == exponent)
        assert np.any(model.NP[L.NP_DINC] != 0.0)
    loaded, bundle, trajectory = _bundle(HORIZONTAL, ["simulation.normal_force_model=weight_only"])
    model = build_model(loaded.plan, trajectory, bundle, base_dir=loaded.base_dir)
    assert np.all(model.NP[L.NP_DINC] == 0.0) and np.all(model.NP[L.NP_DAZI] == 0.0)
    assert np.array_equal(model.NP[L.NP_SIN], np.sin(bundle.inc_mean))


@pytest.mark.parametrize("law", ["stribeck, stribeck_speed: 0.01", "threshold"])
def test_cli_runs_a_plan_with_a_law(law, tmp_path):
    text = HORIZONTAL.read_text(encoding="utf-8").replace(
        "friction: {static: 0.30, kinetic: 0.25}",
        f"friction: {{static: 0.30, kinetic: 0.25, law: {law}}}")
    assert f"law: {law}" in text
    plan = tmp_path / "plan.yaml"
    plan.write_text(text, encoding="utf-8")
    out = tmp_path / "out.h5"
    invoke_cli(["run", plan, "-o", out, "--duration", "0.5", "--quiet"])
    with h5py.File(out, "r") as f:
        assert f.attrs["complete"]
        assert np.all(np.isfinite(f["string/friction_force"][()]))


def test_run_with_a_material_override_records_it(tmp_path):
    out = tmp_path / "run.h5"
    invoke_cli(["run", VERTICAL, "-o", out, "--duration", "0.2", "--quiet",
                "--set", UNLUMPED[0], "--set", "string.collar.density=8000",
                "--set", "string.collar.youngs_modulus=196e9"])
    with h5py.File(out, "r") as f:
        resolved = json.loads(f.attrs["resolved_parameters"])
    assert 8000.0 in resolved["segment_density"]
    assert 196e9 in resolved["segment_youngs_modulus"]
    assert resolved["component_materials"][1]["youngs_modulus"] == 196e9
