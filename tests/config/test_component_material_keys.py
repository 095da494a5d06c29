"""Per-component material (issue 11 item 2) and the normal-force model (item 3) in the
plan: what the schema accepts, and the bad input it refuses with path and line."""

from __future__ import annotations

import pytest

from drillsim.config.loader import load_plan_text

COLLAR = "  - {type: collar, length: 30, od: 0.1715, id: 0.0714}"
BIT = "  - {type: bit, diameter: 0.2223}"


def _collar(plans, keys: str) -> str:
    return plans.edit(plans.sample, COLLAR, COLLAR.replace("}", f", {keys}}}"))


def test_material_defaults_to_the_plan_material(plans):
    plan = load_plan_text(plans.sample).plan
    for component in plan.string[:-1]:
        assert (component.youngs_modulus, component.shear_modulus, component.density) == (
            None, None, None)


def test_a_tubular_overrides_its_material_with_units(plans):
    text = _collar(plans, "youngs_modulus: 196 GPa, shear_modulus: '75 GPa', "
                          "density: '8.0 g/cm**3'")
    collar = load_plan_text(text).plan.string[2]
    assert collar.youngs_modulus == pytest.approx(196e9, rel=1e-12)
    assert collar.shear_modulus == pytest.approx(75e9, rel=1e-12)
    assert collar.density == pytest.approx(8000.0, rel=1e-12)


@pytest.mark.parametrize("key", ["youngs_modulus", "shear_modulus", "density"])
def test_material_override_must_be_positive(plans, key):
    text = _collar(plans, f"{key}: 0")
    problem = plans.problem(text, f"string.2.{key}")
    assert problem.line == plans.line(text, "type: collar")
    assert "must be > 0" in problem.message


def test_material_override_needs_its_dimension(plans):
    problem = plans.problem(_collar(plans, "density: 7.85 m"), "string.2.density")
    assert "wrong dimension" in problem.message


@pytest.mark.parametrize("key", ["youngs_modulus", "shear_modulus", "density"])
def test_material_override_on_the_bit_is_refused(plans, key):
    text = plans.edit(plans.sample, BIT, BIT.replace("}", f", {key}: 8000}}"))
    problem = plans.problem(text, f"string.3.{key}")
    assert problem.line == plans.line(text, "type: bit")
    assert "a bit takes no material override" in problem.message
    assert "no section of its own" in problem.message


def test_normal_force_model_default_and_choice(plans):
    assert load_plan_text(plans.sample).plan.simulation.normal_force_model == "soft_string"
    text = plans.sample + "simulation: {normal_force_model: weight_only}\n"
    assert load_plan_text(text).plan.simulation.normal_force_model == "weight_only"


def test_unknown_normal_force_model_lists_the_models(plans):
    text = plans.sample + "simulation: {normal_force_model: weight}\n"
    problem = plans.problem(text, "simulation.normal_force_model")
    assert problem.line == plans.line(text, "normal_force_model")
    assert "soft_string, weight_only" in problem.message
    assert "did you mean 'weight_only'" in problem.message
