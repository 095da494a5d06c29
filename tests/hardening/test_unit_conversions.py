"""Issue 18.7: every kind of plan quantity converts across units to the hand-worked
value; frequency and rotary speed go through cycles (1 Hz = 1 rev/s = 60 rpm).

Before: "1 Hz" as a rotary speed became 9.549 rpm (pint holds the radian dimensionless,
so 1/s became 1 rad/s) and "600 rpm" as an agitator frequency became 62.8 Hz.
Each expected value below is worked from the definitions (1 in = 0.0254 m,
1 lb = 0.45359237 kg, 1 lbf = 4.4482216152605 N, 1 gal = 3.785411784e-3 m3,
1 psi = 6894.757293168 Pa, 1 hp = 745.69987158227 W), not from pint.
"""

from __future__ import annotations

import math

import pytest

from drillsim.units import PLAN_UNITS, UnitParseError, to_plan_unit

IN = 0.0254
FT = 0.3048
LB = 0.45359237
LBF = 4.4482216152605
GAL = 3.785411784e-3
PSI = 6894.757293168
HP = 745.69987158227

# kind -> [(text, value in the plan unit)], two units or more per kind
CASES: dict[str, list[tuple[str, float]]] = {
    "length": [("4.5 in", 4.5 * IN), ("30 ft", 30 * FT), ("2 km", 2000.0)],
    "angle": [("90 deg", 90.0), (f"{math.pi / 2} rad", 90.0)],
    "dogleg": [("3 deg/30m", 3.0), ("1 deg/100ft", 30.0 / (100 * FT))],
    "linear_mass": [("16.6 lb/ft", 16.6 * LB / FT), ("27.4 kg/m", 27.4)],
    "mass": [("20 t", 20000.0), ("40000 lb", 40000 * LB)],
    "density": [("9.6 ppg", 9.6 * LB / GAL), ("1.15 sg", 1150.0), ("1.2 g/cm**3", 1200.0)],
    "viscosity": [("20 cP", 0.02), ("0.5 Pa*s", 0.5)],
    "pressure": [("580 psi", 580 * PSI), ("4 MPa", 4e6), ("2 bar", 2e5)],
    "modulus": [("207 GPa", 207e9), ("30e6 psi", 30e6 * PSI)],
    "force": [("60 kN", 60e3), ("13.5 klbf", 13500 * LBF), ("1000 lbf", 1000 * LBF)],
    "torque": [("10 kN*m", 1e4), ("7000 ft*lbf", 7000 * FT * LBF)],
    "time": [("30 s", 30.0), ("2 min", 120.0), ("1 h", 3600.0)],
    "speed": [("0.2 m/s", 0.2), ("20 m/h", 20 / 3600), ("60 ft/min", 60 * FT / 60)],
    "rotary_speed": [("60 rpm", 60.0), ("1 Hz", 60.0), ("2 rad/s", 2 * 60 / (2 * math.pi)),
                     ("10 Hz", 600.0), ("1 turn/s", 60.0), ("360 deg/s", 60.0)],
    "flow_rate": [("400 gpm", 400 * GAL / 60), ("1500 L/min", 0.025), ("0.02 m**3/s", 0.02)],
    "frequency": [("16 Hz", 16.0), ("600 rpm", 10.0), ("60 rpm", 1.0),
                  (f"{2 * math.pi} rad/s", 1.0), ("120 1/min", 2.0), ("1 kHz", 1000.0)],
    "stiffness": [("5e7 N/m", 5e7), ("1000 lbf/in", 1000 * LBF / IN)],
    "torsional_stiffness": [("1e5 N*m/rad", 1e5), ("1000 N*m/deg", 1000 * 180 / math.pi)],
    "inertia": [("10 kg*m**2", 10.0), ("1 lb*ft**2", LB * FT ** 2)],
    "power": [("600 kW", 6e5), ("800 hp", 800 * HP)],
    "frequency_per_flow": [("0.032 Hz/gpm", 0.032 / (GAL / 60)), ("508 Hz/(m**3/s)", 508.0),
                           ("1.92 rpm/gpm", 1.92 / 60 / (GAL / 60))],
    "force_per_flow_squared": [("4e7 N/(m**3/s)**2", 4e7),
                               ("1 kN/(m**3/s)**2", 1e3)],
    "damping_axial_per_length": [("10 N*s/m**2", 10.0), ("1 kN*s/m**2", 1e3)],
    "damping_torsional_per_length": [("2 N*m*s/rad/m", 2.0), ("1 kN*m*s/rad/m", 1e3)],
    "rop_coefficient": [("1e-8 m/N/rad", 1e-8), ("1e-5 mm/N/rad", 1e-8)],
    "hydraulic_resistance": [("1e9 Pa*s/m**3", 1e9), ("1 GPa*s/m**3", 1e9)],
    "displacement_per_rev": [("4 gal", 4 * GAL), ("15 L", 0.015)],
    "angular_speed": [("7.5 rad/s", 7.5), ("60 rpm", 2 * math.pi), ("1 Hz", 2 * math.pi),
                      ("180 deg/s", math.pi)],
    "torsional_impedance": [("100 N*m*s/rad", 100.0), ("1 kN*m*s/rad", 1e3)],
}


def test_every_kind_has_cases():
    assert set(CASES) == set(PLAN_UNITS)


@pytest.mark.parametrize("kind,text,expected",
                         [(k, t, v) for k, pairs in CASES.items() for t, v in pairs])
def test_conversion(kind, text, expected):
    assert to_plan_unit(text, kind) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("kind", sorted(PLAN_UNITS))
def test_a_plain_number_is_the_plan_unit(kind):
    assert to_plan_unit(2.5, kind) == 2.5


@pytest.mark.parametrize("kind,text", [("rotary_speed", "1 m"), ("frequency", "3 kg"),
                                       ("angular_speed", "1 N"), ("length", "1 Hz")])
def test_the_wrong_dimension_is_still_refused(kind, text):
    with pytest.raises(UnitParseError, match="wrong dimension"):
        to_plan_unit(text, kind)


def test_in_a_plan_the_agitator_frequency_and_the_rpm_agree(tmp_path):
    """The issue's two cases through a whole plan: surface_rpm '1 Hz' is 60 rpm and the
    agitator's frequency '600 rpm' is 10 Hz."""
    from drillsim.config.loader import load_plan
    from tests.hardening.conftest import HORIZONTAL

    loaded = load_plan(HORIZONTAL, ["operation.surface_rpm=1 Hz",
                                    "string.agitator.frequency=600 rpm"])
    assert loaded.plan.operation.surface_rpm == pytest.approx(60.0)
    agitator = next(c for c in loaded.plan.string if c.type == "agitator")
    assert agitator.frequency == pytest.approx(10.0)
