"""`--set PATH=VALUE` overrides: by index, by type, with units; errors that suggest."""

from __future__ import annotations

import copy

import pytest
import yaml

from drillsim.config.loader import load_plan_text
from drillsim.config.overrides import apply_overrides, parse_value, valid_paths
from drillsim.errors import ConfigError

AGITATOR = "  - {type: agitator, length: 6, od: 0.1715, id: 0.0714}\n"


@pytest.fixture
def data(plans) -> dict:
    return yaml.safe_load(plans.sample)


def _error(data: dict, *overrides: str):
    with pytest.raises(ConfigError) as info:
        apply_overrides(data, overrides)
    assert info.value.exit_code == 2
    return info.value.problems


def test_override_by_index(data):
    out = apply_overrides(data, ["string.0.od=0.127", "trajectory.survey.md.3=2900"])
    assert out["string"][0]["od"] == 0.127
    assert out["trajectory"]["survey"]["md"] == [0, 1100, 1370, 2900]


def test_override_is_a_deep_copy(data):
    before = copy.deepcopy(data)
    out = apply_overrides(data, ["string.0.od=0.127", "simulation.duration=5"])
    assert data == before
    assert out["string"][1] == data["string"][1] and out["string"][1] is not data["string"][1]


def test_override_by_component_type(data):
    out = apply_overrides(data, ["string.collar.od=6.5 in", "string.bit.diameter=0.2159"])
    assert out["string"][2]["od"] == "6.5 in"
    assert out["string"][3]["diameter"] == 0.2159


def test_override_by_type_picks_the_first(data):
    data["string"].insert(2, {"type": "hwdp", "length": 10, "od": 0.1143})
    out = apply_overrides(data, ["string.hwdp.length=100"])
    assert out["string"][1]["length"] == 100
    assert out["string"][2]["length"] == 10


def test_override_wellbore_by_type(data):
    out = apply_overrides(
        data, ["wellbore.open.diameter=0.2159", "wellbore.cased.friction.static=0.3"]
    )
    assert out["wellbore"][1]["diameter"] == 0.2159
    assert out["wellbore"][0]["friction"] == {"static": 0.3}  # mapping created: schema has it


def test_override_values_are_yaml(data):
    out = apply_overrides(
        data,
        [
            "operation.surface_rpm=80",
            "operation.flow_rate=450 gpm",
            'fluid.density="9.6 ppg"',
            "trajectory.survey.azimuth=[0, 0, 10, 10]",
            "simulation.integrator.dt=1e-4",
            "simulation.integrator.force=true",
        ],
    )
    assert out["operation"]["surface_rpm"] == 80 and isinstance(
        out["operation"]["surface_rpm"], int
    )
    assert out["operation"]["flow_rate"] == "450 gpm"
    assert out["fluid"]["density"] == "9.6 ppg"
    assert out["trajectory"]["survey"]["azimuth"] == [0, 0, 10, 10]
    assert out["simulation"]["integrator"]["dt"] == 1e-4  # YAML 1.1 would say "1e-4"
    assert out["simulation"]["integrator"]["force"] is True


def test_parse_value():
    assert parse_value("80") == 80
    assert parse_value("2.5e7") == 2.5e7
    assert parse_value("450 gpm") == "450 gpm"
    assert parse_value("[1, 2]") == [1, 2]
    assert parse_value("{a: 1}") == {"a": 1}
    assert parse_value("a: b: c") == "a: b: c"  # not YAML: kept as text


def test_overrides_with_units_load(plans):
    text = plans.edit(plans.sample, "  - {type: collar", AGITATOR + "  - {type: collar")
    text = plans.edit(text, "length: 2565", "length: 2559")
    loaded = load_plan_text(
        text,
        overrides=[
            "operation.flow_rate=450 gpm",
            "string.agitator.frequency=16 Hz",
            "string.0.od=4.5 in",
            "fluid.density=9.6 ppg",
            "wellbore.open.diameter=8.75 in",
        ],
    )
    plan = loaded.plan
    assert plan.operation.flow_rate == pytest.approx(450 * 3.785411784e-3 / 60)
    assert plan.string[2].frequency == pytest.approx(16.0)
    assert plan.string[0].od == pytest.approx(0.1143)
    assert plan.wellbore[1].diameter == pytest.approx(0.22225)
    assert loaded.data["string"][2]["frequency"] == "16 Hz"
    assert loaded.overrides[0] == "operation.flow_rate=450 gpm"


def test_unknown_path_suggests_nearest(data):
    problems = _error(data, "string.0.odd=0.1")
    assert len(problems) == 1
    assert problems[0].path == "string.0.odd"
    assert problems[0].line is None
    assert "--set string.0.odd=0.1" in problems[0].message
    assert "did you mean string.0.od" in problems[0].message


def test_unknown_top_level_path_suggests(data):
    problem = _error(data, "flud.density=1200")[0]
    assert "did you mean fluid.density" in problem.message


def test_unknown_type_name_suggests(data):
    problem = _error(data, "string.colar.od=0.2")[0]
    assert "did you mean string.collar.od" in problem.message


def test_missing_component_type_lists_types_present(data):
    problem = _error(data, "string.agitator.frequency=16")[0]
    assert problem.path == "string.agitator.frequency"
    assert "no item of type 'agitator'" in problem.message
    assert "types present: drill_pipe, hwdp, collar, bit" in problem.message


def test_index_out_of_range(data):
    problem = _error(data, "string.7.od=0.1")[0]
    assert "4 item(s) (indices 0-3), no item 7" in problem.message


def test_path_below_a_value(data):
    problem = _error(data, "fluid.density.x=1")[0]
    assert "fluid.density is a single value" in problem.message


def test_missing_list_is_not_created(data):
    problem = _error(data, "trajectory.sections.0.hold=10")[0]
    assert "trajectory.sections is not in the plan" in problem.message
    assert "trajectory.sections=[...]" in problem.message


def test_bad_override_syntax(data):
    problems = _error(data, "fluid.density", "=3", "a..b=1")
    assert len(problems) == 3
    assert all("--set" in p.message for p in problems)
    assert "expected PATH=VALUE" in problems[0].message


def test_every_bad_override_reported_and_nothing_half_applied(data):
    problems = _error(data, "string.0.odd=1", "simulation.integrator.zzz=1", "string.9.od=1")
    assert [p.path for p in problems] == [
        "string.0.odd",
        "simulation.integrator.zzz",
        "string.9.od",
    ]
    assert "simulation" not in data


def test_invalid_override_value_has_no_line(plans):
    problems = plans.problems(plans.sample, overrides=["string.1.od=-1", "fluid.density=3 kg"])
    by_path = {p.path: p for p in problems}
    assert by_path["string.1.od"].line is None
    assert "must be > 0" in by_path["string.1.od"].message
    assert "(from --set string.1.od=-1)" in by_path["string.1.od"].message
    assert by_path["fluid.density"].line is None
    assert "wrong dimension" in by_path["fluid.density"].message
    assert "--set fluid.density=3 kg" in by_path["fluid.density"].message


def test_override_cross_check_problem_has_no_line(plans):
    problem = plans.problem(plans.sample, "string.2.od", overrides=["string.collar.od=0.25"])
    assert problem.line is None
    assert "does not fit" in problem.message
    assert "--set string.collar.od=0.25" in problem.message


def test_bad_override_and_bad_file_reported_together(plans):
    text = plans.edit(plans.sample, "{type: hwdp,", "{type: hwd,")
    problems = plans.problems(text, overrides=["string.0.odd=1"])
    paths = {p.path: p for p in problems}
    assert paths["string.1.type"].line == plans.line(text, "type: hwd,")
    assert paths["string.0.odd"].line is None


def test_valid_paths(data):
    paths = valid_paths(data)
    for path in (
        "name",
        "fluid.density",
        "string.0.od",
        "string.3.diameter",
        "string.collar.od",
        "string.bit.diameter",
        "wellbore.open.diameter",
        "wellbore.0.friction.kinetic",
        "trajectory.survey.md.3",
        "simulation.integrator.dt",
        "operation.bit_depth",
        "top_drive.kp",
    ):
        assert path in paths
    assert "string.4.od" not in paths  # no fifth component
    assert "string.bit.od" not in paths  # a bit has no od
    assert "string.agitator.frequency" not in paths  # no agitator in this string
    assert "string.0.frequency" not in paths  # drill pipe fields only
    assert len(paths) == len(set(paths))
    # every listed path can be set
    for path in paths:
        apply_overrides(data, [f"{path}=1"])
