"""Field spellings of units (issue 14 part 8): pcf, lb/ft3, cp, rev/s, and a mass given
where a force is expected (klb, lb) read as the weight of that mass, with a note."""

import warnings
from pathlib import Path

import pytest

from drillsim.units import UnitNotice, UnitParseError, to_plan_unit
from tests.cli_runner import invoke_cli

LB = 0.45359237  # kg, exact by definition
FT = 0.3048  # m, exact
G_N = 9.80665  # m/s2, standard gravity, exact
HORIZONTAL = Path(__file__).resolve().parents[2] / "configs" / "horizontal_well.yaml"


@pytest.mark.parametrize("text", ["76 pcf", "76 lb/ft3", "76 lb/ft**3"])
def test_pounds_per_cubic_foot(text):
    assert to_plan_unit(text, "density") == pytest.approx(76 * LB / FT**3, rel=1e-12)


@pytest.mark.parametrize("text", ["20 cp", "20 cP"])
def test_centipoise_not_cup(text):
    assert to_plan_unit(text, "viscosity") == pytest.approx(0.02, rel=1e-12)


def test_revolutions_per_second_in_rpm():
    assert to_plan_unit("1 rev/s", "rotary_speed") == pytest.approx(60.0, rel=1e-12)


def test_cubic_metres_per_second_written_m3():
    assert to_plan_unit("0.03 m3/s", "flow_rate") == pytest.approx(0.03, rel=1e-12)


@pytest.mark.parametrize("mass, force, newtons", [
    ("13.5 klb", "13.5 klbf", 13.5e3 * LB * G_N),
    ("40000 lb", "40000 lbf", 40000 * LB * G_N),
])
def test_pound_mass_for_a_force_is_its_weight(mass, force, newtons):
    with pytest.warns(UnitNotice, match=r"mass where a force is expected.*" + force):
        value = to_plan_unit(mass, "force")
    assert value == pytest.approx(newtons, rel=1e-12)
    assert value == to_plan_unit(force, "force")


@pytest.mark.parametrize("text", ["40 kg", "20 t"])
def test_other_masses_are_still_wrong_for_a_force(text):
    with pytest.raises(UnitParseError, match="wrong dimension for a force"):
        to_plan_unit(text, "force")


def test_a_force_gives_no_notice_and_a_mass_field_stays_a_mass():
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnitNotice)
        assert to_plan_unit("13.5 klbf", "force") == pytest.approx(13.5e3 * LB * G_N)
        assert to_plan_unit("20 t", "mass") == 20000.0
        assert to_plan_unit("40000 lb", "mass") == pytest.approx(40000 * LB)


def test_a_mass_is_still_wrong_for_a_length():
    with pytest.raises(UnitParseError, match="wrong dimension"):
        to_plan_unit("4.5 lb", "length")


def test_cli_prints_the_note_on_stderr_and_runs():
    result = invoke_cli(["validate", HORIZONTAL, "--set", "operation.wob_setpoint=13.5 klb",
                         "--set", "fluid.density=76 pcf", "--set", "fluid.viscosity=20 cp",
                         "--set", "operation.surface_rpm=1 rev/s", "--json"])
    assert "note: '13.5 klb' is a mass where a force is expected" in result.stderr
    assert "13.5 klbf" in result.stderr
    assert result.stdout.lstrip().startswith("{")  # stdout stays one JSON object
