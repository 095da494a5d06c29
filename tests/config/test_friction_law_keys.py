"""The plan side of the wall-friction laws (issue 11 item 1): `wellbore[i].friction.law`
and its keys. A bad value names its dotted path and its line; defaults change nothing."""

from __future__ import annotations

import pytest

from drillsim.config.loader import load_plan_text
from drillsim.config.schema import DEFAULT_STRIBECK_EXPONENT, DEFAULT_THRESHOLD_SPEED

OPEN = "  - {type: open, bottom_md: 2870, diameter: 0.2223}"
FRICTION = "wellbore.1.friction"


def _open_friction(plans, keys: str = "") -> str:
    """The sample with the open-hole section's friction in block style, one key a line;
    `keys` adds comma-separated `key: value` items after static and kinetic."""
    lines = "".join(f"\n      {item.strip()}" for item in keys.split(",") if item.strip())
    block = (f"  - type: open\n    bottom_md: 2870\n    diameter: 0.2223\n    friction:\n"
             f"      static: 0.3\n      kinetic: 0.25{lines}")
    return plans.edit(plans.sample, OPEN, block)


def _friction(text: str):
    return load_plan_text(text).plan.wellbore[1].friction


def test_default_law_is_the_element_with_no_law_parameters(plans):
    friction = _friction(_open_friction(plans))
    assert friction.law == "element"
    assert friction.stribeck_speed is None
    assert friction.stribeck_exponent is None
    assert friction.threshold_speed is None


def test_stribeck_reads_units_and_defaults_its_exponent(plans):
    friction = _friction(_open_friction(plans, "law: stribeck, stribeck_speed: 1 cm/s"))
    assert friction.law == "stribeck"
    assert friction.stribeck_speed == pytest.approx(0.01, rel=1e-12)
    assert friction.stribeck_exponent == DEFAULT_STRIBECK_EXPONENT == 1.0
    assert friction.threshold_speed is None


def test_stribeck_exponent_given(plans):
    text = _open_friction(plans, "law: stribeck, stribeck_speed: 0.02, stribeck_exponent: 2")
    assert _friction(text).stribeck_exponent == 2.0


def test_threshold_defaults_its_speed(plans):
    friction = _friction(_open_friction(plans, "law: threshold"))
    assert friction.threshold_speed == DEFAULT_THRESHOLD_SPEED == 1.0e-3
    assert friction.stribeck_speed is None and friction.stribeck_exponent is None


def test_threshold_speed_given_with_units(plans):
    text = _open_friction(plans, "law: threshold, threshold_speed: 18 m/h")
    assert _friction(text).threshold_speed == pytest.approx(0.005, rel=1e-12)


def test_unknown_law_lists_the_laws(plans):
    text = _open_friction(plans, "law: strybeck")
    problem = plans.problem(text, f"{FRICTION}.law")
    assert problem.line == plans.line(text, "law: strybeck")
    assert "element, stribeck, threshold" in problem.message
    assert "did you mean 'stribeck'" in problem.message


def test_stribeck_without_its_speed_is_refused(plans):
    text = _open_friction(plans, "law: stribeck")
    problem = plans.problem(text, f"{FRICTION}.stribeck_speed")
    # the key is missing: the line of the friction mapping it belongs in
    assert problem.line == plans.line(text, "friction:")
    assert "needs stribeck_speed" in problem.message
    assert "no default" in problem.message


@pytest.mark.parametrize("key, value", [
    ("stribeck_speed", "0"), ("stribeck_speed", "-0.01 m/s"), ("stribeck_exponent", "0"),
    ("stribeck_exponent", "-1"),
])
def test_stribeck_values_must_be_positive(plans, key, value):
    extra = "" if key == "stribeck_speed" else ", stribeck_speed: 0.01"
    text = _open_friction(plans, f"law: stribeck, {key}: {value}{extra}")
    problem = plans.problem(text, f"{FRICTION}.{key}")
    assert problem.line == plans.line(text, f"{key}:")
    assert "must be > 0" in problem.message


@pytest.mark.parametrize("value", ["0", "-1 mm/s"])
def test_threshold_speed_must_be_positive(plans, value):
    text = _open_friction(plans, f"law: threshold, threshold_speed: {value}")
    problem = plans.problem(text, f"{FRICTION}.threshold_speed")
    assert problem.line == plans.line(text, "threshold_speed:")
    assert "must be > 0" in problem.message


MISPLACED = [
    # (keys of the section, the misplaced key, the section's law, the law the key is of)
    ("law: threshold, stribeck_speed: 0.01", "stribeck_speed", "threshold", "stribeck"),
    ("law: threshold, stribeck_exponent: 2", "stribeck_exponent", "threshold", "stribeck"),
    ("law: stribeck, stribeck_speed: 0.01, threshold_speed: 0.01", "threshold_speed",
     "stribeck", "threshold"),
    ("law: element, stribeck_speed: 0.01", "stribeck_speed", "element", "stribeck"),
    ("law: element, stribeck_exponent: 1", "stribeck_exponent", "element", "stribeck"),
    ("law: element, threshold_speed: 0.01", "threshold_speed", "element", "threshold"),
    ("threshold_speed: 0.01", "threshold_speed", "element", "threshold"),  # default law
]


@pytest.mark.parametrize("keys, key, law, owner", MISPLACED,
                         ids=[f"{m[2]}-{m[1]}" for m in MISPLACED])
def test_a_key_of_another_law_is_refused(plans, keys, key, law, owner):
    text = _open_friction(plans, keys)
    problem = plans.problem(text, f"{FRICTION}.{key}")
    assert problem.line == plans.line(text, f"{key}:")
    assert f"belongs to law: {owner}" in problem.message
    assert f"this section has law: {law}" in problem.message


def test_every_misplaced_key_is_reported(plans):
    text = _open_friction(plans, "law: threshold, stribeck_speed: 0.01, stribeck_exponent: 2")
    paths = {p.path for p in plans.problems(text)}
    assert paths == {f"{FRICTION}.stribeck_speed", f"{FRICTION}.stribeck_exponent"}


def test_a_misplaced_key_from_the_command_line_names_the_override(plans):
    problems = plans.problems(plans.sample.replace(
        OPEN, OPEN.replace("}", ", friction: {static: 0.3, kinetic: 0.25}}")),
        overrides=["wellbore.1.friction.threshold_speed=0.01"])
    (problem,) = [p for p in problems if p.path == f"{FRICTION}.threshold_speed"]
    assert problem.line is None
    assert "--set wellbore.1.friction.threshold_speed=0.01" in problem.message


def test_law_in_flow_style_on_the_sample(plans):
    text = plans.edit(plans.sample, OPEN, OPEN.replace(
        "}", ", friction: {static: 0.3, kinetic: 0.25, law: threshold, "
             "threshold_speed: 0.002}}"))
    friction = _friction(text)
    assert (friction.law, friction.threshold_speed) == ("threshold", 0.002)
