"""operation.program in the plan: carry-over of unset values, and exit 2 with the YAML line
for an unknown mode, a negative duration, `program` together with `mode`."""

from __future__ import annotations

import pytest

from drillsim.errors import ConfigError
from drillsim.program import program_duration, program_phases
from drillsim.units import RPM_TO_RAD_S

from .plans import load, with_operation

SIM = "simulation: {output: {interval: 0.1}}"
PROGRAM = """
operation:
  flow_rate: 0.02
  program:
    - {name: spin, mode: rotating_off_bottom, duration: 2, surface_rpm: 60}
    - {name: faster, duration: 3, surface_rpm: 90, ramp_time: 1}
    - {name: drill, mode: drilling, duration: 4, wob_setpoint: "50 kN", control: pi}
"""


def _problems(text: str) -> list:
    with pytest.raises(ConfigError) as info:
        load(text)
    return info.value.problems


def test_unset_values_carry_over_from_the_previous_phase():
    plan = load(with_operation("vertical_well.yaml", PROGRAM, SIM)).plan
    phases = program_phases(plan)
    assert [p.name for p in phases] == ["spin", "faster", "drill"]
    assert [p.operation.mode for p in phases] == ["rotating_off_bottom", "rotating_off_bottom",
                                                  "drilling"]
    assert [p.operation.surface_rpm for p in phases] == [60.0, 90.0, 90.0]
    assert [p.operation.flow_rate for p in phases] == [0.02, 0.02, 0.02]
    assert [p.operation.ramp_time for p in phases] == [2.0, 1.0, 1.0]  # 2.0: the default
    assert phases[2].operation.wob_setpoint == 50e3
    assert [p.control for p in phases] == ["none", "none", "pi"]
    assert [(p.start, p.end) for p in phases] == [(0.0, 2.0), (2.0, 5.0), (5.0, 9.0)]
    assert program_duration(plan, phases) == 9.0
    # the first phase is the operation: the initial state and the single-mode checks
    assert plan.operation.mode == "rotating_off_bottom"
    assert plan.operation.surface_rpm * RPM_TO_RAD_S == pytest.approx(2 * 3.141592653589793)


def test_a_given_duration_overrides_the_program_total():
    plan = load(with_operation("vertical_well.yaml", PROGRAM,
                               "simulation: {duration: 4, output: {interval: 0.1}}")).plan
    assert program_duration(plan, program_phases(plan)) == 4.0


def test_unknown_mode_and_negative_duration_are_reported_with_their_line():
    text = with_operation("vertical_well.yaml", PROGRAM.replace(
        "{name: faster, duration: 3,", "{name: faster, mode: rotate, duration: -3,"), SIM)
    problems = {p.path: p for p in _problems(text)}
    line = text.splitlines().index(
        "    - {name: faster, mode: rotate, duration: -3, surface_rpm: 90, ramp_time: 1}") + 1
    assert "must be one of drilling" in problems["operation.program.1.mode"].message
    assert problems["operation.program.1.mode"].line == line
    assert problems["operation.program.1.duration"].message == "must be > 0, got -3"
    assert problems["operation.program.1.duration"].line == line


def test_program_and_mode_together_is_an_error_at_the_mode_line():
    text = with_operation("vertical_well.yaml", PROGRAM.replace(
        "  flow_rate: 0.02\n", "  flow_rate: 0.02\n  mode: drilling\n"), SIM)
    (problem,) = _problems(text)
    assert problem.path == "operation.mode"
    assert "not both" in problem.message
    assert problem.line == text.splitlines().index("  mode: drilling") + 1


def test_the_first_phase_needs_a_mode_and_names_are_unique():
    text = with_operation("vertical_well.yaml", PROGRAM.replace(
        "{name: spin, mode: rotating_off_bottom,", "{name: faster,"), SIM)
    problems = {p.path: p.message for p in _problems(text)}
    assert "the first phase needs a mode" in problems["operation.program.0.mode"]
    assert "make them unique" in problems["operation.program.1.name"]


def test_a_phase_field_is_a_set_path():
    loaded = load(with_operation("vertical_well.yaml", PROGRAM, SIM),
                  overrides=["operation.program.1.surface_rpm=120"])
    assert program_phases(loaded.plan)[1].operation.surface_rpm == 120.0
    assert program_phases(loaded.plan)[2].operation.surface_rpm == 120.0  # carried over
    with pytest.raises(ConfigError, match="no item 3"):
        load(with_operation("vertical_well.yaml", PROGRAM, SIM),
             overrides=["operation.program.3.surface_rpm=120"])
