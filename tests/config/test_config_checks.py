"""Cross-field checks: each bad plan names the path, the line and what is wrong."""

from __future__ import annotations

import sys
import types
from pathlib import Path

import numpy as np
import pytest
import yaml

from drillsim.config.checks import cross_checks
from drillsim.config.loader import load_plan_text

SURVEY = "survey: {md: [0, 1100, 1370, 2870], inclination: [0, 0, 90, 90], azimuth: [0, 0, 0, 0]}"
BIT = "  - {type: bit, diameter: 0.2223}"
COLLAR = "  - {type: collar, length: 30, od: 0.1715, id: 0.0714}"


def _survey(plans, survey: str) -> str:
    return plans.edit(plans.sample, SURVEY, survey)


# --------------------------------------------------------------------------- trajectory
def test_trajectory_needs_one_source(plans):
    text = plans.edit(plans.sample, SURVEY, SURVEY + "\n  survey_file: s.csv")
    problem = plans.problem(text, "trajectory")
    assert problem.line == 2
    assert "exactly one of survey, survey_file, sections" in problem.message
    assert "survey and survey_file" in problem.message


def test_trajectory_with_no_source(plans):
    text = plans.edit(plans.sample, SURVEY, "survey: null")
    problem = plans.problem(text, "trajectory")
    assert problem.line == 2
    assert "found none" in problem.message


def test_survey_arrays_of_equal_length(plans):
    text = _survey(
        plans, "survey: {md: [0, 1100, 1370, 2870], inclination: [0, 0, 90], azimuth: [0, 0, 0, 0]}"
    )
    problem = plans.problem(text, "trajectory.survey.inclination")
    assert problem.line == 3
    assert "3 value(s) but md has 4" in problem.message


def test_survey_needs_two_stations(plans):
    text = _survey(plans, "survey: {md: [2870], inclination: [0], azimuth: [0]}")
    problem = plans.problem(text, "trajectory.survey.md")
    assert problem.line == 3
    assert "at least 2 stations, got 1" in problem.message


def test_survey_md_strictly_increasing(plans):
    text = _survey(
        plans,
        "survey:\n    md: [0, 1100, 1100, 2870]\n"
        "    inclination: [0, 0, 90, 90]\n    azimuth: [0, 0, 0, 0]",
    )
    problems = plans.problems(text)
    assert [p.path for p in problems] == ["trajectory.survey.md.2"]
    assert problems[0].line == plans.line(text, "md: [0, 1100, 1100")
    assert "increase strictly" in problems[0].message
    assert "1100 m after 1100 m" in problems[0].message


def test_survey_first_md_not_negative(plans):
    text = _survey(
        plans,
        "survey: {md: [-5, 1100, 1370, 2870], inclination: [0, 0, 90, 90], azimuth: [0, 0, 0, 0]}",
    )
    problem = plans.problem(text, "trajectory.survey.md.0")
    assert problem.line == 3
    assert "first md must be >= 0" in problem.message


def test_survey_angles_in_range(plans):
    text = _survey(
        plans,
        "survey:\n    md: [0, 1100, 1370, 2870]\n"
        "    inclination: [0, 0, 190, 90]\n    azimuth: [0, 0, 0, 400]",
    )
    problems = {p.path: p for p in plans.problems(text)}
    inc = problems["trajectory.survey.inclination.2"]
    assert inc.line == plans.line(text, "inclination:")
    assert "[0, 180]" in inc.message and "190" in inc.message
    azi = problems["trajectory.survey.azimuth.3"]
    assert azi.line == plans.line(text, "azimuth:")
    assert "[0, 360]" in azi.message and "400" in azi.message


def test_survey_must_reach_hole_depth(plans):
    text = _survey(
        plans,
        "survey: {md: [0, 1100, 1370, 2000], inclination: [0, 0, 90, 90], azimuth: [0, 0, 0, 0]}",
    )
    problems = plans.problems(text)
    short = [p for p in problems if p.path == "trajectory.survey.md.3"]
    assert len(short) == 1
    assert short[0].line == 3
    assert "ends at md 2000 m, short of the hole depth 2870 m" in short[0].message


# --------------------------------------------------------------------------- survey file
def _file_plan(plans, name: str) -> str:
    return _survey(plans, f"survey_file: {name}")


def test_survey_file_must_exist(plans, tmp_path):
    text = _file_plan(plans, "missing.csv")
    problem = plans.problem(text, "trajectory.survey_file", base_dir=tmp_path)
    assert problem.line == 3
    assert "survey file not found" in problem.message
    assert str(tmp_path / "missing.csv") in problem.message


@pytest.fixture
def fake_reader(monkeypatch):
    """Stand-in for drillsim.trajectory.read_survey_csv (written elsewhere)."""

    def read_survey_csv(path):
        rows = [line.split(",") for line in Path(path).read_text().split("\n")[1:] if line]
        if not rows or any(len(r) != 3 for r in rows):
            raise ValueError(f"{path}: expected columns md_m, inc_deg, azi_deg")
        md, inc, azi = (np.array([float(r[i]) for r in rows]) for i in range(3))
        return md, inc, azi

    module = types.ModuleType("drillsim.trajectory")
    module.read_survey_csv = read_survey_csv
    monkeypatch.setitem(sys.modules, "drillsim.trajectory", module)
    return read_survey_csv


def test_survey_file_unreadable(plans, tmp_path, fake_reader):
    (tmp_path / "s.csv").write_text("md_m;inc_deg\n0;0\n")
    text = _file_plan(plans, "s.csv")
    problem = plans.problem(text, "trajectory.survey_file", base_dir=tmp_path)
    assert problem.line == 3
    assert "cannot read survey file" in problem.message
    assert "expected columns md_m, inc_deg, azi_deg" in problem.message


def test_survey_file_readable_and_checked(plans, tmp_path, fake_reader):
    (tmp_path / "s.csv").write_text("md_m,inc_deg,azi_deg\n0,0,0\n1100,0,0\n2870,90,0\n")
    loaded = load_plan_text(_file_plan(plans, "s.csv"), base_dir=tmp_path)
    assert loaded.survey_path() == (tmp_path / "s.csv").resolve()
    # a file that stops short of the hole depth
    (tmp_path / "short.csv").write_text("md_m,inc_deg,azi_deg\n0,0,0\n2000,0,0\n")
    problem = plans.problem(
        _file_plan(plans, "short.csv"), "trajectory.survey_file", base_dir=tmp_path
    )
    assert problem.line == 3
    assert "short of the hole depth 2870 m" in problem.message
    # a file whose md goes backwards
    (tmp_path / "back.csv").write_text("md_m,inc_deg,azi_deg\n0,0,0\n3000,0,0\n2900,0,0\n")
    problem = plans.problem(
        _file_plan(plans, "back.csv"), "trajectory.survey_file", base_dir=tmp_path
    )
    assert "survey file" in problem.message and "increase strictly" in problem.message


def test_survey_file_with_the_real_reader(plans, tmp_path):
    (tmp_path / "s.csv").write_text("md_m,inc_deg,azi_deg\n0,0,0\n1100,0,0\n1370,90,0\n2870,90,0\n")
    loaded = load_plan_text(_file_plan(plans, "s.csv"), base_dir=tmp_path)
    assert loaded.survey_path() == (tmp_path / "s.csv").resolve()
    (tmp_path / "bad.csv").write_text("nothing useful here\n")
    problem = plans.problem(
        _file_plan(plans, "bad.csv"), "trajectory.survey_file", base_dir=tmp_path
    )
    assert "cannot read survey file" in problem.message


# --------------------------------------------------------------------------- sections
SECTIONS = """sections:
    - {vertical: 1100}
    - {build: {rate: "10 deg/30m", to_inclination: 90}}
    - {hold: 1500}"""


def test_sections_reaching_the_hole_load(plans):
    plan = load_plan_text(_survey(plans, SECTIONS)).plan  # 1100 + 270 + 1500 = 2870 m
    assert plan.trajectory.sections[1].build.to_inclination == 90.0


def test_section_needs_exactly_one_kind(plans):
    text = _survey(plans, SECTIONS.replace("{hold: 1500}", "{hold: 1500, vertical: 10}"))
    problem = plans.problem(text, "trajectory.sections.2")
    assert problem.line == plans.line(text, "{hold: 1500")
    assert "exactly one of vertical, hold, build, turn" in problem.message
    assert "vertical and hold" in problem.message


def test_build_needs_target_or_length_not_both(plans):
    text = _survey(plans, SECTIONS.replace("to_inclination: 90", "to_inclination: 90, length: 270"))
    problem = plans.problem(text, "trajectory.sections.1.build")
    assert problem.line == plans.line(text, "build:")
    assert "exactly one of to_inclination or length; found both" in problem.message
    text = _survey(plans, SECTIONS.replace(", to_inclination: 90", ""))
    problem = plans.problem(text, "trajectory.sections.1.build")
    assert "found neither" in problem.message


def test_build_rate_nonzero(plans):
    text = _survey(plans, SECTIONS.replace('"10 deg/30m"', "0"))
    problem = plans.problem(text, "trajectory.sections.1.build.rate")
    assert problem.line == plans.line(text, "build:")
    assert "nonzero" in problem.message


def test_build_rate_in_the_wrong_direction(plans):
    text = _survey(plans, SECTIONS.replace('"10 deg/30m"', '"-10 deg/30m"'))
    problem = plans.problem(text, "trajectory.sections.1.build.rate")
    assert "never be reached" in problem.message


def test_turn_needs_target_or_length_and_rate(plans):
    turn = SECTIONS + "\n    - {turn: {rate: 0, to_azimuth: 45, length: 100}}"
    text = _survey(plans, turn)
    problems = {p.path: p for p in plans.problems(text)}
    line = plans.line(text, "turn:")
    assert problems["trajectory.sections.3.turn.rate"].line == line
    assert "nonzero" in problems["trajectory.sections.3.turn.rate"].message
    both = problems["trajectory.sections.3.turn"]
    assert both.line == line
    assert "exactly one of to_azimuth or length; found both" in both.message


def test_sections_must_reach_hole_depth(plans):
    text = _survey(plans, SECTIONS.replace("{hold: 1500}", "{hold: 1000}"))
    problem = plans.problem(text, "trajectory.sections")
    assert problem.line == plans.line(text, "sections:")
    assert "ends at md 2370 m, short of the hole depth 2870 m" in problem.message


def test_turn_length_counts(plans):
    # 1100 + 270 + 1000 + a 45 deg turn at 3 deg/30 m (450 m) = 2820 m: short by 50 m
    turn = SECTIONS.replace("{hold: 1500}", "{hold: 1000}") + (
        "\n    - {turn: {rate: 3, to_azimuth: 45}}"
    )
    problem = plans.problem(_survey(plans, turn), "trajectory.sections")
    assert "ends at md 2820 m" in problem.message


# --------------------------------------------------------------------------- wellbore
def test_wellbore_bottom_md_increasing(plans):
    text = plans.edit(
        plans.sample,
        "{type: open, bottom_md: 2870",
        "{type: open, bottom_md: 2870}\n  - {type: open, bottom_md: 2000",
    )
    problem = plans.problem(text, "wellbore.2.bottom_md")
    assert problem.line == plans.line(text, "bottom_md: 2000")
    assert "increase strictly from top to bottom" in problem.message


def test_cased_needs_inner_diameter(plans):
    text = plans.edit(plans.sample, ", inner_diameter: 0.2245", "")
    problem = plans.problem(text, "wellbore.0")
    assert problem.line == plans.line(text, "type: cased")
    assert "cased section needs inner_diameter" in problem.message


def test_cased_may_use_diameter(plans):
    """A cased section given `diameter` instead of `inner_diameter`: accepted, and that
    diameter is the hole of the segments above the shoe (not the open hole's)."""
    from drillsim.params import bundle_from_loaded

    loaded = load_plan_text(plans.edit(plans.sample, "inner_diameter: 0.2245",
                                       "diameter: 0.2245"))
    assert loaded.plan.wellbore[0].inner_diameter is None
    bundle, _ = bundle_from_loaded(loaded)
    cased = bundle.cased > 0.5
    assert cased.any() and (~cased).any()
    np.testing.assert_array_equal(bundle.hole_diameter[cased], 0.2245)
    np.testing.assert_array_equal(bundle.hole_diameter[~cased], 0.2223)


def test_open_needs_diameter(plans):
    text = plans.edit(
        plans.sample, "bottom_md: 2870, diameter: 0.2223", "bottom_md: 2870, inner_diameter: 0.2223"
    )
    problem = plans.problem(text, "wellbore.1")
    assert problem.line == plans.line(text, "type: open")
    assert "open section needs diameter" in problem.message
    assert "inner_diameter is for cased sections" in problem.message


def test_static_friction_at_least_kinetic(plans):
    text = plans.edit(
        plans.sample,
        "inner_diameter: 0.2245}",
        "inner_diameter: 0.2245, friction: {static: 0.2, kinetic: 0.3}}",
    )
    problem = plans.problem(text, "wellbore.0.friction.static")
    assert problem.line == plans.line(text, "friction:")
    assert "static must be >= kinetic" in problem.message


# --------------------------------------------------------------------------- string
def test_string_needs_a_bit(plans):
    text = plans.edit(plans.sample, BIT + "\n", "")
    problem = plans.problem(text, "string")
    assert problem.line == plans.line(text, "string:")
    assert "no bit" in problem.message


def test_bit_must_be_last(plans):
    text = plans.edit(plans.sample, COLLAR + "\n" + BIT, BIT + "\n" + COLLAR)
    problem = plans.problem(text, "string.2.type")
    assert problem.line == plans.line(text, "type: bit")
    assert "bit must be the last component" in problem.message


def test_exactly_one_bit(plans):
    text = plans.edit(plans.sample, COLLAR, COLLAR + "\n" + BIT)
    problems = {p.path: p for p in plans.problems(text)}
    assert "exactly one bit allowed, found 2" in problems["string"].message
    assert problems["string"].line == plans.line(text, "string:")
    assert "last component" in problems["string.3.type"].message


MOTOR = "  - {type: mud_motor, length: 8, od: 0.1715, id: 0.0714}"


def test_mud_motor_directly_above_bit(plans):
    load_plan_text(plans.edit(plans.sample, BIT, MOTOR + "\n" + BIT))
    text = plans.edit(plans.sample, COLLAR, MOTOR + "\n" + COLLAR)
    problem = plans.problem(text, "string.2.type")
    assert problem.line == plans.line(text, "type: mud_motor")
    assert "directly above the bit" in problem.message
    assert "collar is below it" in problem.message


def test_at_most_one_mud_motor(plans):
    text = plans.edit(plans.sample, BIT, MOTOR + "\n" + MOTOR + "\n" + BIT)
    problems = {p.path: p for p in plans.problems(text)}
    assert "at most one mud_motor" in problems["string.4.type"].message
    assert problems["string.4.type"].line == plans.line(text, "type: bit") - 1
    assert "directly above the bit" in problems["string.3.type"].message


def test_id_smaller_than_od(plans):
    text = plans.edit(plans.sample, "od: 0.1715, id: 0.0714", "od: 0.1715, id: 0.1715")
    problem = plans.problem(text, "string.2.id")
    assert problem.line == plans.line(text, "type: collar")
    assert "id 0.1715 m must be smaller than od 0.1715 m" in problem.message


def test_id_smaller_than_od_across_units(plans):
    text = plans.edit(plans.sample, "od: 0.1715, id: 0.0714", "od: 6.75 in, id: 7 in")
    problem = plans.problem(text, "string.2.id")
    assert "must be smaller than od 0.17145 m" in problem.message


def test_tool_joint_at_least_od(plans):
    text = plans.edit(plans.sample, "tool_joint_od: 0.1588", "tool_joint_od: 0.1")
    problem = plans.problem(text, "string.0.tool_joint_od")
    assert problem.line == plans.line(text, "type: drill_pipe")
    assert "tool_joint_od 0.1 m must be >= od 0.1143 m" in problem.message


def test_string_longer_than_hole(plans):
    text = plans.edit(plans.sample, "length: 2565", "length: 2600")
    problem = plans.problem(text, "string")
    assert problem.line == plans.line(text, "string:")
    # 2600 + 250 + 30 + 0.3 (default bit length) = 2880.3 m
    assert "string longer than the hole" in problem.message
    assert "2880.3 m" in problem.message and "2870 m" in problem.message


def test_bit_depth_within_hole(plans):
    text = plans.edit(
        plans.sample, "{mode: rotating_off_bottom}", "{mode: rotating_off_bottom, bit_depth: 2900}"
    )
    problem = plans.problem(text, "operation.bit_depth")
    assert problem.line == plans.line(text, "operation:")
    assert "below the hole depth 2870 m" in problem.message


def test_bottom_components_fit_above_bit_depth(plans):
    # below the drill pipe: 250 + 30 + 0.3 = 280.3 m, more than a bit depth of 200 m
    text = plans.edit(
        plans.sample, "{mode: rotating_off_bottom}", "{mode: rotating_off_bottom, bit_depth: 200}"
    )
    problem = plans.problem(text, "operation.bit_depth")
    assert "280.3 m long" in problem.message and "above the surface" in problem.message
    # the drill pipe alone may reach past the surface
    load_plan_text(
        plans.edit(
            plans.sample,
            "{mode: rotating_off_bottom}",
            "{mode: rotating_off_bottom, bit_depth: 1500}",
        )
    )


def test_tubular_must_be_smaller_than_the_hole(plans):
    text = plans.edit(plans.sample, "od: 0.1715, id: 0.0714", "od: 0.2223, id: 0.0714")
    problem = plans.problem(text, "string.2.od")
    assert problem.line == plans.line(text, "type: collar")
    assert "does not fit in wellbore.1" in problem.message
    assert "must be smaller than the hole" in problem.message


def test_tool_joint_must_pass_the_casing(plans):
    text = plans.edit(plans.sample, "tool_joint_od: 0.1588", "tool_joint_od: 0.23")
    problems = {p.path: p for p in plans.problems(text)}
    problem = problems["string.0.tool_joint_od"]
    assert problem.line == plans.line(text, "type: drill_pipe")
    # the tightest section it crosses (the open hole, 0.2223 m) is named
    assert "wellbore.1" in problem.message and "0.23 m" in problem.message


def test_bit_full_gauge_allowed_larger_not(plans):
    load_plan_text(plans.sample)  # bit diameter == hole diameter
    # 0.2223 m is 8-3/4 in rounded to 0.1 mm: still full gauge in an "8.75 in" hole
    load_plan_text(plans.edit(plans.sample, "diameter: 0.2223}", 'diameter: "8.75 in"}'))
    text = plans.edit(plans.sample, BIT, "  - {type: bit, diameter: 0.23}")
    problem = plans.problem(text, "string.3.diameter")
    assert problem.line == plans.line(text, "type: bit")
    assert "must not be larger than the hole" in problem.message


def test_bit_in_the_casing(plans):
    # bit at 1000 m, inside the 0.2245 m casing: a 0.25 m bit does not pass
    text = plans.edit(plans.sample, BIT, "  - {type: bit, diameter: 0.25}")
    text = plans.edit(text, "{mode: rotating_off_bottom}", "{mode: pick_up, bit_depth: 1000}")
    problem = plans.problem(text, "string.3.diameter")
    assert "wellbore.0 (cased" in problem.message


STAB = "  - {type: stabilizer, od: 0.1715, id: 0.0714, blade_diameter: BLADE}"


def test_stabilizer_blade_full_gauge(plans):
    load_plan_text(plans.edit(plans.sample, BIT, STAB.replace("BLADE", "0.2223") + "\n" + BIT))
    text = plans.edit(plans.sample, BIT, STAB.replace("BLADE", "0.225") + "\n" + BIT)
    problem = plans.problem(text, "string.3.blade_diameter")
    assert problem.line == plans.line(text, "type: stabilizer")
    assert "must not be larger than the hole" in problem.message


def test_agitator_force_table_must_exist(plans, tmp_path):
    agitator = "  - {type: agitator, length: 6, od: 0.1715, id: 0.0714, force_table: table.csv}"
    text = plans.edit(plans.sample, COLLAR, agitator + "\n" + COLLAR)
    text = plans.edit(text, "length: 2565", "length: 2559")
    problem = plans.problem(text, "string.2.force_table", base_dir=tmp_path)
    assert problem.line == plans.line(text, "type: agitator")
    assert "force table not found" in problem.message
    (tmp_path / "table.csv").write_text("flow,force\n0,0\n")
    load_plan_text(text, base_dir=tmp_path)


# --------------------------------------------------------------------------- robustness
@pytest.mark.parametrize(
    "data",
    [
        {},
        {"trajectory": 3, "wellbore": "x", "string": {"a": 1}, "operation": []},
        {"trajectory": {"survey": {"md": "x", "inclination": None}}},
        {"trajectory": {"survey": {"md": [None, "a", [1]], "inclination": [{}], "azimuth": [1]}}},
        {"trajectory": {"sections": [3, {"build": 3}, {"turn": {"rate": "x"}}, {"hold": [1]}]}},
        {
            "wellbore": [
                None,
                {"type": "cased", "bottom_md": "deep", "friction": 3},
                {"type": "open", "bottom_md": 10, "friction": {"static": "a"}},
            ],
            "string": [None, 5, {"type": "bit", "length": "long"}, {"type": 3, "od": {}}],
            "operation": {"bit_depth": "x"},
        },
        {
            "wellbore": [{"type": "open", "bottom_md": 100, "diameter": 0.2}],
            "string": [{"type": "collar", "length": 50, "od": 0.3}, {"type": "bit", "diameter": 1}],
            "operation": "fast",
        },
    ],
)
def test_cross_checks_never_crash_on_bad_types(data, tmp_path):
    problems = cross_checks(data, tmp_path)
    assert all(p.path is not None and p.message for p in problems)


def test_cross_checks_on_a_validated_plan(plans, tmp_path):
    plan = load_plan_text(plans.sample).plan
    assert cross_checks(plan, tmp_path) == []
    data = yaml.safe_load(plans.edit(plans.sample, "length: 2565", "length: 2600"))
    problems = cross_checks(data, tmp_path)
    assert [p.path for p in problems] == ["string"]
    assert problems[0].line is None  # no positions given
