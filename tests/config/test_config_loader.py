"""Loading a well plan: YAML positions, schema errors with lines, units, defaults."""

from __future__ import annotations

import pytest

from drillsim.config.loader import LoadedPlan, load_plan, load_plan_text
from drillsim.errors import ConfigError

MINIMAL = """\
trajectory:
  survey: {md: [0, 1000], inclination: [0, 0], azimuth: [0, 0]}
wellbore:
  - {type: open, bottom_md: 1000, diameter: 0.2223}
string:
  - {type: drill_pipe, length: 900, od: 0.1143, id: 0.09718}
  - {type: bit, diameter: 0.2223}
operation: {mode: rotating_off_bottom}
"""


# --------------------------------------------------------------------------- valid plans
def test_minimal_plan_loads_with_defaults(tmp_path):
    loaded = load_plan_text(MINIMAL, base_dir=tmp_path)
    plan = loaded.plan
    assert isinstance(loaded, LoadedPlan)
    assert plan.name == "unnamed well"
    assert plan.fluid.density == 1150.0
    assert plan.material.youngs_modulus == 207e9
    assert plan.simulation.duration == 30.0
    assert plan.operation.surface_rpm == 60.0
    assert plan.operation.bit_depth is None  # on bottom
    assert plan.string[-1].length == 0.3  # the bit's default length
    assert loaded.text == MINIMAL
    assert loaded.data["string"][0]["od"] == 0.1143
    assert loaded.base_dir == tmp_path.resolve()
    assert loaded.survey_path() is None
    assert loaded.line_of("string.1.diameter") == 7


def test_sample_plan_loads(plans):
    loaded = load_plan_text(plans.sample)
    assert [c.type for c in loaded.plan.string] == ["drill_pipe", "hwdp", "collar", "bit"]
    assert loaded.plan.wellbore[1].diameter == 0.2223


def test_load_plan_from_a_file_resolves_paths(tmp_path, plans):
    folder = tmp_path / "wells"
    folder.mkdir()
    (folder / "survey.csv").write_text("md_m,inc_deg,azi_deg\n0,0,0\n2870,0,0\n")
    text = plans.edit(
        plans.sample,
        "survey: {md: [0, 1100, 1370, 2870], inclination: [0, 0, 90, 90], azimuth: [0, 0, 0, 0]}",
        "survey_file: survey.csv",
    )
    (folder / "plan.yaml").write_text(text)
    loaded = load_plan(folder / "plan.yaml", overrides=["fluid.density=1200"])
    assert loaded.path == (folder / "plan.yaml").resolve()
    assert loaded.path.is_absolute()
    assert loaded.base_dir == folder.resolve()
    assert loaded.survey_path() == (folder / "survey.csv").resolve()
    assert loaded.overrides == ["fluid.density=1200"]
    assert loaded.plan.fluid.density == 1200.0
    assert loaded.text == text


def test_unit_strings_are_converted():
    text = """\
trajectory:
  sections:
    - {vertical: 1100}
    - {build: {rate: "10 deg/30m", to_inclination: 90}}
    - {hold: "4921.26 ft"}
wellbore:
  - {type: cased, bottom_md: 1100, inner_diameter: "8.835 in"}
  - {type: open, bottom_md: 2870, diameter: "8.75 in"}
fluid: {density: "9.6 ppg"}
string:
  - {type: drill_pipe, length: 2565, od: "4.5 in", id: 0.09718}
  - {type: bit, diameter: "8.75 in"}
operation: {mode: drilling, flow_rate: "400 gpm", surface_rpm: "60 rpm"}
"""
    plan = load_plan_text(text).plan
    assert plan.string[0].od == pytest.approx(0.1143)  # 4.5 in, exact by definition
    assert plan.fluid.density == pytest.approx(9.6 * 119.8264, rel=1e-6)  # 1 ppg = 119.83 kg/m3
    assert plan.operation.flow_rate == pytest.approx(400 * 3.785411784e-3 / 60)  # US gal/min
    assert plan.operation.surface_rpm == pytest.approx(60.0)  # rpm is the plan unit
    assert plan.trajectory.sections[1].build.rate == pytest.approx(10.0)  # deg/30 m
    assert plan.trajectory.sections[2].hold == pytest.approx(1500.0, abs=1e-3)


# --------------------------------------------------------------------------- YAML level
def test_yaml_syntax_error_has_line_and_column(plans):
    text = plans.edit(plans.sample, "  - {type: hwdp, length: 250,", "  - {type: hwdp length: 250,")
    problems = plans.problems(text)
    assert len(problems) == 1
    assert problems[0].line == plans.line(text, "type: hwdp length")
    assert problems[0].column is not None
    assert "YAML syntax error" in problems[0].message


def test_bad_indentation_is_a_syntax_error():
    problems = _problems("trajectory:\n  survey: 1\n bad: 2\n")
    assert problems[0].line == 3
    assert "YAML syntax error" in problems[0].message


@pytest.mark.parametrize("text", ["", "# only a comment\n", "---\n"])
def test_empty_plan(text):
    problems = _problems(text)
    assert len(problems) == 1
    assert "empty" in problems[0].message
    assert "trajectory" in problems[0].message


def test_top_level_must_be_a_mapping():
    problems = _problems("- a\n- b\n")
    assert problems[0].line == 1
    assert "must be a mapping" in problems[0].message
    assert "list" in problems[0].message


def test_duplicate_key_is_reported(plans):
    text = plans.edit(
        plans.sample,
        "operation: {mode: rotating_off_bottom}",
        "operation: {mode: rotating_off_bottom, mode: drilling}",
    )
    problem = plans.problem(text, "operation.mode")
    assert problem.line == plans.line(text, "operation:")
    assert "duplicate key 'mode'" in problem.message


def test_missing_file():
    with pytest.raises(ConfigError) as info:
        load_plan("/nonexistent/plan.yaml")
    assert "not found" in str(info.value)
    assert info.value.exit_code == 2


# --------------------------------------------------------------------------- schema level
def test_unknown_key_did_you_mean(plans):
    text = plans.edit(
        plans.sample,
        "{type: collar, length: 30, od: 0.1715",
        "{type: collar, length: 30, odd: 0.1715",
    )
    problems = plans.problems(text)
    unknown = [p for p in problems if p.path == "string.2.odd"]
    assert len(unknown) == 1
    assert unknown[0].line == plans.line(text, "type: collar")
    assert "unknown key 'odd'" in unknown[0].message
    assert "did you mean 'od'?" in unknown[0].message
    # and the od it replaced is missing; the tag 'collar' is not in the path
    missing = [p for p in problems if p.path == "string.2.od"]
    assert missing and missing[0].message == "missing required field 'od'"


def test_unknown_key_without_close_match_lists_allowed(plans):
    text = plans.edit(
        plans.sample,
        "operation: {mode: rotating_off_bottom}",
        "operation: {mode: rotating_off_bottom, zzzz: 1}",
    )
    problem = plans.problem(text, "operation.zzzz")
    assert problem.line == plans.line(text, "operation:")
    assert "allowed keys:" in problem.message
    assert "surface_rpm" in problem.message and "bit_depth" in problem.message


def test_unknown_top_level_key(plans):
    text = plans.edit(plans.sample, "name: test", "name: test\nflud: {density: 1200}")
    problem = plans.problem(text, "flud")
    assert problem.line == 2
    assert "did you mean 'fluid'?" in problem.message


def test_missing_required_section(plans):
    text = plans.edit(plans.sample, "operation: {mode: rotating_off_bottom}\n", "")
    problem = plans.problem(text, "operation")
    assert problem.message == "missing required field 'operation'"
    assert problem.line == 1  # nearest existing parent: the document


def test_missing_required_field_points_at_parent(plans):
    text = plans.edit(
        plans.sample, "operation: {mode: rotating_off_bottom}", "operation:\n  surface_rpm: 60"
    )
    problem = plans.problem(text, "operation.mode")
    assert problem.message == "missing required field 'mode'"
    assert problem.line == plans.line(text, "operation:")  # the nearest existing parent


def test_unknown_component_type_lists_valid_types(plans):
    text = plans.edit(plans.sample, "{type: hwdp,", "{type: hwd,")
    problem = plans.problem(text, "string.1.type")
    assert problem.line == plans.line(text, "type: hwd,")
    assert "unknown component type 'hwd'" in problem.message
    assert "did you mean 'hwdp'?" in problem.message
    for kind in ("drill_pipe", "collar", "agitator", "shock_tool", "mud_motor", "stabilizer"):
        assert kind in problem.message


def test_component_without_type(plans):
    text = plans.edit(plans.sample, "{type: hwdp, length: 250", "{length: 250")
    problem = plans.problem(text, "string.1.type")
    assert problem.line == plans.line(text, "{length: 250")
    assert "missing required field 'type'" in problem.message


def test_bad_literal_suggests(plans):
    text = plans.edit(plans.sample, "{type: open,", "{type: opn,")
    problem = plans.problem(text, "wellbore.1.type")
    assert problem.line == plans.line(text, "type: opn")
    assert "cased, open" in problem.message and "did you mean 'open'?" in problem.message


def test_length_in_kg_is_wrong_dimension(plans):
    text = plans.edit(
        plans.sample, "{type: collar, length: 30, od: 0.1715", "{type: collar, length: 30, od: 3 kg"
    )
    problem = plans.problem(text, "string.2.od")
    assert problem.line == plans.line(text, "type: collar")
    assert "wrong dimension" in problem.message
    assert "length" in problem.message and "in" in problem.message  # says what is valid


def test_unreadable_unit(plans):
    text = plans.sample + "fluid: {density: 9.6 pgg}\n"
    problem = plans.problem(text, "fluid.density")
    assert problem.line == plans.line(text, "fluid:")
    assert "9.6 pgg" in problem.message and "ppg" in problem.message


@pytest.mark.parametrize(
    "old, new, path, needle",
    [
        (
            "operation: {mode: rotating_off_bottom}",
            "operation: {mode: rotating_off_bottom}\nfluid: {density: -1}",
            "fluid.density",
            "fluid:",
        ),
        (
            "{type: collar, length: 30,",
            "{type: collar, length: 0,",
            "string.2.length",
            "type: collar",
        ),
        (
            "inner_diameter: 0.2245",
            "inner_diameter: -0.2245",
            "wellbore.0.inner_diameter",
            "type: cased",
        ),
    ],
)
def test_bounds_say_the_bound(plans, old, new, path, needle):
    text = plans.edit(plans.sample, old, new)
    problem = plans.problem(text, path)
    assert problem.line == plans.line(text, needle)
    assert "must be > 0" in problem.message


def test_upper_bound(plans):
    text = plans.edit(
        plans.sample,
        "{type: open, bottom_md: 2870, diameter: 0.2223}",
        "{type: open, bottom_md: 2870, diameter: 0.2223,\n"
        "     friction: {static: 3, kinetic: 0.25}}",
    )
    problem = plans.problem(text, "wellbore.1.friction.static")
    assert problem.line == plans.line(text, "friction: {static: 3")
    assert "must be <= 2" in problem.message


def test_wrong_type_of_section(plans):
    text = plans.sample + "simulation: 3\n"
    problem = plans.problem(text, "simulation")
    assert problem.line == plans.line(text, "simulation:")
    assert "expected a mapping" in problem.message


def test_survey_value_position_in_flow_list(plans):
    text = plans.edit(plans.sample, "md: [0, 1100, 1370, 2870]", "md: [0, 1100, 1370 kg, 2870]")
    problem = plans.problem(text, "trajectory.survey.md.2")
    assert problem.line == 3
    assert problem.column == plans.sample.splitlines()[2].index("1370") + 1
    assert "wrong dimension" in problem.message


def test_every_problem_at_once(plans):
    text = """\
trajectory:
  survey: {md: [0, 1100, 1000], inclination: [0, 0, 90], azimuth: [0, 0, 0]}
  bogus: 1
wellbore:
  - {type: cased, bottom_md: 1100, inner_diameter: 3 kg}
  - {type: open, bottom_md: 2870, diameter: 0.2223, friction: {static: 0.2, kinetic: 0.3}}
fluid: {density: -1}
string:
  - {type: drill_pipe, length: 2565, odd: 0.1143, id: 0.09718}
  - {type: hwd, length: 250, od: 0.1143, id: 0.0714}
  - {type: collar, length: 30, od: 0.1715, id: 0.2}
  - {type: bit, diameter: 0.2223}
  - {type: mud_motor, length: 8, od: 0.1715, id: 0.0714}
operation: {}
"""
    problems = plans.problems(text)
    found = {p.path: p for p in problems}
    expected = {
        "trajectory.survey.md.2": (2, "increase strictly"),
        "trajectory.bogus": (3, "unknown key 'bogus'"),
        "wellbore.0.inner_diameter": (5, "wrong dimension"),
        "wellbore.1.friction.static": (6, "static must be >= kinetic"),
        "fluid.density": (7, "must be > 0"),
        "string.0.odd": (9, "did you mean 'od'"),
        "string.0.od": (9, "missing required field 'od'"),
        "string.1.type": (10, "unknown component type 'hwd'"),
        "string.2.id": (11, "smaller than od"),
        "string.3.type": (12, "the bit must be the last component"),
        "string.4.type": (13, "directly above the bit"),
        "operation.mode": (14, "missing required field 'mode'"),
    }
    for path, (line, text_part) in expected.items():
        assert path in found, f"{path} not reported; got {[str(p) for p in problems]}"
        assert found[path].line == line, str(found[path])
        assert text_part in found[path].message, str(found[path])
    # sorted by line, and the message of the error lists them all
    lines = [p.line for p in problems if p.line is not None]
    assert lines == sorted(lines)


def test_error_text_names_source_and_lines(plans):
    text = plans.edit(plans.sample, "{type: hwdp,", "{type: hwd,")
    with pytest.raises(ConfigError) as info:
        load_plan_text(text, source_name="well.yaml")
    message = str(info.value)
    assert "well.yaml" in message
    assert "string.1.type (line 9)" in message


def test_line_offset_for_embedded_plans(plans):
    text = plans.edit(plans.sample, "{type: hwdp,", "{type: hwd,")
    with pytest.raises(ConfigError) as info:
        load_plan_text(text, source_name="study.yaml", line_offset=10)
    (problem,) = info.value.problems
    assert problem.line == plans.line(text, "type: hwd,") + 10
    with pytest.raises(ConfigError) as info:
        load_plan_text("a: [1\n", line_offset=10)
    assert info.value.problems[0].line == 12


def test_no_duplicate_of_a_schema_problem(plans):
    # a negative od is a schema error; the cross checks must not report it again
    text = plans.edit(
        plans.sample,
        "{type: collar, length: 30, od: 0.1715",
        "{type: collar, length: 30, od: -0.1715",
    )
    problems = plans.problems(text)
    assert [p.path for p in problems] == ["string.2.od"]
    assert "must be > 0" in problems[0].message


def _problems(text: str) -> list:
    with pytest.raises(ConfigError) as info:
        load_plan_text(text)
    return info.value.problems
