"""Section properties of the segment bundle against hand values (MODEL.md 2.1, 3.1).

Every other verification test reads masses, stiffnesses and weights from the bundle the
code builds; this file is where those numbers themselves are checked. The expected
values are computed here from the plan's own numbers with the textbook formulas, not
with drillsim's helpers:

    A      = pi/4 (OD^2 - ID^2)                 steel (axial) area
    A_bore = pi/4 ID^2                          bore (mud) area
    I_p    = pi/32 (OD^4 - ID^4)                polar moment
    m      = m' L + rho_f A_bore L              m' includes the tool joints; the mud in
                                                the bore moves with the pipe (axial)
    J      = m' L (OD^2 + ID^2) / 8             = rho_s I_p L m'/(rho_s A): the tool-joint
                                                mass spread over the body's radius of
                                                gyration r_g^2 = (r_o^2 + r_i^2)/2
    k_a    = E A / L,   k_t = G I_p / L         (a shock tool: its spring rate instead)
    W_air  = m' g L,    W_b = W_air (1 - rho_f/rho_s)  (same mud inside and outside)
    r_c    = tool-joint OD/2, stabilizer blade (default: hole) diameter/2, else OD/2

Two plans: the shipped horizontal well (SI with a few inch and ppg strings) and a plan
written entirely in field units (ft, in, ppg, lb/ft, ksi, lbf/in, lb) with every
component type. Then the plan-level values of `drillsim validate --json` (string weight
in air and buoyed, static hookload, lowest axial and torsional modes), each against an
independent computation.

Both plans are built with every component on segments of its own
(`simulation.lump_short_components: false`), the discretisation these hand values
describe; the default mesh, short components lumped into the segment above, is checked
against this one in tests/verification/test_lumping.py.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from drillsim.config.loader import load_plan, load_plan_text
from drillsim.params import bundle_from_loaded
from tests.cli_runner import invoke_cli

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"

# unit factors written out by hand (exact definitions)
IN = 0.0254  # m
FT = 0.3048  # m
LB = 0.45359237  # kg
GAL = 3.785411784e-3  # m3, US gallon
PPG = LB / GAL  # kg/m3 per lb/gal
LB_PER_FT = LB / FT  # kg/m per lb/ft
LBF = LB * 9.80665  # N
PSI = LBF / IN**2  # Pa
G = 9.80665  # m/s2, standard gravity

# rounding only: every expected value is a handful of products of the plan's numbers
RTOL = 1e-12


@dataclass
class Part:
    """One string component as the plan states it, converted by hand to SI."""

    type: str
    length: float | None  # m; None for the top component (filled up to the bit)
    od: float
    bore: float
    linear_mass: float | None = None  # kg/m; None: the steel tube rho_s A
    tool_joint_od: float | None = None
    blade_diameter: float | None = None  # stabilizer; None: the hole diameter
    stiffness: float | None = None  # shock tool spring rate, N/m


@dataclass
class Well:
    """A plan's numbers in SI, as written by hand from its YAML."""

    parts: list[Part]
    bit_diameter: float
    bit_length: float
    bit_mass: float | None  # None: half a solid steel cylinder
    depth: float  # bit (= hole) depth, m
    segment_length: float
    rho_f: float
    rho_s: float
    E: float
    G_shear: float
    kop: float  # vertical to here, then a circular build
    build_rate: float  # rad/m
    final_inclination: float  # rad, then a hold
    casing_shoe: float  # m: cased above, open below
    casing_id: float
    hole_diameter: float
    internal_mud: bool = True

    def inclination(self, md: np.ndarray) -> np.ndarray:
        """alpha(s) of vertical - constant-rate build - hold, rad."""
        return np.clip((np.asarray(md) - self.kop) * self.build_rate, 0.0,
                       self.final_inclination)


HORIZONTAL_WELL = Well(
    parts=[
        Part("drill_pipe", None, 4.5 * IN, 0.09718, 27.4, tool_joint_od=6.25 * IN),
        Part("hwdp", 280.0, 4.5 * IN, 0.0714, 62.5),
        Part("drill_pipe", 1517.7, 4.5 * IN, 0.09718, 27.4, tool_joint_od=6.25 * IN),
        Part("agitator", 6.0, 6.75 * IN, 0.0714, 150.0),
        Part("drill_pipe", 220.0, 4.5 * IN, 0.09718, 27.4, tool_joint_od=6.25 * IN),
        Part("collar", 18.0, 6.75 * IN, 0.0714, 150.0),
        Part("mud_motor", 8.0, 6.75 * IN, 0.0714, 150.0),
    ],
    bit_diameter=8.75 * IN, bit_length=0.3, bit_mass=None, depth=2870.0,
    segment_length=30.0, rho_f=9.6 * PPG, rho_s=7850.0, E=207e9, G_shear=79.3e9,
    kop=1100.0, build_rate=math.radians(10.0) / 30.0, final_inclination=math.pi / 2,
    casing_shoe=1100.0, casing_id=8.835 * IN, hole_diameter=8.75 * IN,
)

# A plan in field units with every component type (MODEL.md 9 sizes for an 8-1/2 in
# hole): vertical to 3500 ft, 4 deg/100 ft to 60 deg, hold to 9000 ft.
FIELD_YAML = """\
name: field-unit plan of the section tests
trajectory:
  sections:
    - {vertical: "3500 ft"}
    - {build: {rate: "4 deg/100ft", to_inclination: 60}}
    - {hold: "4000 ft"}
wellbore:
  - {type: cased, bottom_md: "3500 ft", inner_diameter: "8.835 in"}
  - {type: open, bottom_md: "9000 ft", diameter: "8.5 in"}
fluid: {density: "10.5 ppg", viscosity: "25 cP"}
material: {youngs_modulus: "30000 ksi", shear_modulus: "11500 ksi", density: "490 lb/ft**3"}
string:
  - {type: drill_pipe, length: "7500 ft", od: "5 in", id: "4.276 in", linear_mass: "22.6 lb/ft", tool_joint_od: "6.625 in"}
  - {type: hwdp, length: "600 ft", od: "5 in", id: "3 in", linear_mass: "49.3 lb/ft"}
  - {type: shock_tool, length: "18 ft", od: "6.5 in", id: "2.5 in", linear_mass: "100 lb/ft", stiffness: "10000 lbf/in"}
  - {type: agitator, length: "20 ft", od: "6.75 in", id: "2.8125 in"}
  - {type: drill_pipe, length: "700 ft", od: "5 in", id: "4.276 in", linear_mass: "22.6 lb/ft", tool_joint_od: "6.625 in"}
  - {type: stabilizer, length: "5 ft", od: "6.75 in", id: "2.8125 in", blade_diameter: "8.25 in"}
  - {type: collar, length: "90 ft", od: "6.75 in", id: "2.8125 in", linear_mass: "108 lb/ft"}
  - {type: stabilizer, length: "4 ft", od: "6.75 in", id: "2.8125 in"}
  - {type: mud_motor, length: "26 ft", od: "6.75 in", id: "3.5 in", linear_mass: "95 lb/ft"}
  - {type: bit, diameter: "8.5 in", length: "1 ft", mass: "250 lb"}
operation: {mode: rotating_off_bottom, flow_rate: "350 gpm"}
simulation: {segment_length: "100 ft"}
"""

FIELD_WELL = Well(
    parts=[
        Part("drill_pipe", None, 5 * IN, 4.276 * IN, 22.6 * LB_PER_FT, tool_joint_od=6.625 * IN),
        Part("hwdp", 600 * FT, 5 * IN, 3 * IN, 49.3 * LB_PER_FT),
        Part("shock_tool", 18 * FT, 6.5 * IN, 2.5 * IN, 100 * LB_PER_FT,
             stiffness=10000 * LBF / IN),
        Part("agitator", 20 * FT, 6.75 * IN, 2.8125 * IN),
        Part("drill_pipe", 700 * FT, 5 * IN, 4.276 * IN, 22.6 * LB_PER_FT,
             tool_joint_od=6.625 * IN),
        Part("stabilizer", 5 * FT, 6.75 * IN, 2.8125 * IN, blade_diameter=8.25 * IN),
        Part("collar", 90 * FT, 6.75 * IN, 2.8125 * IN, 108 * LB_PER_FT),
        Part("stabilizer", 4 * FT, 6.75 * IN, 2.8125 * IN),
        Part("mud_motor", 26 * FT, 6.75 * IN, 3.5 * IN, 95 * LB_PER_FT),
    ],
    bit_diameter=8.5 * IN, bit_length=1 * FT, bit_mass=250 * LB, depth=9000 * FT,
    segment_length=100 * FT, rho_f=10.5 * PPG, rho_s=490 * LB / FT**3,
    E=30000e3 * PSI, G_shear=11500e3 * PSI,
    kop=3500 * FT, build_rate=math.radians(4.0) / (100 * FT), final_inclination=math.radians(60),
    casing_shoe=3500 * FT, casing_id=8.835 * IN, hole_diameter=8.5 * IN,
)


def hand_segments(well: Well) -> dict[str, np.ndarray]:
    """Every per-segment property from the formulas of the module docstring."""
    below_top = sum(p.length for p in well.parts[1:]) + well.bit_length
    lengths = [well.depth - below_top] + [p.length for p in well.parts[1:]]
    rows: dict[str, list] = {k: [] for k in (
        "component", "md_top", "md_bottom", "stiff_len", "area", "bore_area", "polar",
        "mass_steel", "mud", "inertia", "k_axial", "k_torsion", "contact_radius")}
    md = 0.0
    for index, (part, length) in enumerate(zip(well.parts, lengths)):
        n = max(1, int(round(length / well.segment_length)))
        seg = length / n
        area = math.pi / 4 * (part.od**2 - part.bore**2)
        polar = math.pi / 32 * (part.od**4 - part.bore**4)
        linear_mass = part.linear_mass if part.linear_mass is not None else well.rho_s * area
        if part.type == "stabilizer":
            mid = md + length / 2
            hole = well.casing_id if mid <= well.casing_shoe else well.hole_diameter
            radius = (part.blade_diameter or hole) / 2
        elif part.tool_joint_od is not None:
            radius = part.tool_joint_od / 2
        else:
            radius = part.od / 2
        k_axial = n * part.stiffness if part.stiffness else well.E * area / seg
        for j in range(n):
            rows["component"].append(index)
            rows["md_top"].append(md + j * seg)
            rows["md_bottom"].append(md + (j + 1) * seg)
            rows["stiff_len"].append(seg)
            rows["area"].append(area)
            rows["bore_area"].append(math.pi / 4 * part.bore**2)
            rows["polar"].append(polar)
            rows["mass_steel"].append(linear_mass * seg)
            rows["mud"].append(well.rho_f * math.pi / 4 * part.bore**2 * seg
                               if well.internal_mud else 0.0)
            rows["inertia"].append(linear_mass * seg * (part.od**2 + part.bore**2) / 8)
            rows["k_axial"].append(k_axial)
            rows["k_torsion"].append(well.G_shear * polar / seg)
            rows["contact_radius"].append(radius)
        md += length
    out = {k: np.array(v, dtype=float) for k, v in rows.items()}
    # the bit: rigid, its mass and inertia join the last node, its length the last span
    bit_mass = well.bit_mass
    if bit_mass is None:
        bit_mass = 0.5 * well.rho_s * math.pi / 4 * well.bit_diameter**2 * well.bit_length
    out["md_bottom"][-1] = well.depth
    out["mass_steel"][-1] += bit_mass
    out["inertia"][-1] += 0.5 * bit_mass * (well.bit_diameter / 2) ** 2
    out["mass"] = out["mass_steel"] + out["mud"]
    out["weight_air"] = out["mass_steel"] * G
    out["weight_buoyed"] = out["weight_air"] * (1.0 - well.rho_f / well.rho_s)
    return out


UNLUMPED = ["simulation.lump_short_components=false"]


def field_plan(**simulation):
    simulation.setdefault("lump_short_components", "false")
    text = FIELD_YAML
    for key, value in simulation.items():
        text = text.replace("simulation: {", f"simulation: {{{key}: {value}, ")
    return load_plan_text(text)


def bundles():
    return {
        "horizontal_well": (bundle_from_loaded(load_plan(HORIZONTAL, UNLUMPED))[0],
                            HORIZONTAL_WELL),
        "field_units": (bundle_from_loaded(field_plan())[0], FIELD_WELL),
    }


@pytest.fixture(scope="module", params=["horizontal_well", "field_units"])
def case(request):
    bundle, well = bundles()[request.param]
    return bundle, well, hand_segments(well)


# --------------------------------------------------------------------------- per segment
def test_the_plans_are_read_as_written():
    """The hand conversions of the field plan agree with the loader (so the expected
    values below start from the same numbers as the code)."""
    plan = field_plan().plan
    assert plan.fluid.density == pytest.approx(10.5 * PPG, rel=RTOL)
    assert plan.material.youngs_modulus == pytest.approx(30000e3 * PSI, rel=RTOL)
    assert plan.material.density == pytest.approx(490 * LB / FT**3, rel=RTOL)
    assert plan.string[2].stiffness == pytest.approx(10000 * LBF / IN, rel=RTOL)
    assert plan.string[-1].mass == pytest.approx(250 * LB, rel=RTOL)
    # 10.5 ppg is 1258.18 kg/m3; 490 lb/ft3 is 7849.0 kg/m3 (hand arithmetic)
    assert 10.5 * PPG == pytest.approx(1258.18, abs=0.01)
    assert 490 * LB / FT**3 == pytest.approx(7849.05, abs=0.01)


def test_segments_of_each_component(case):
    bundle, well, hand = case
    assert bundle.n == hand["component"].size
    np.testing.assert_array_equal(bundle.component_index, hand["component"])
    np.testing.assert_allclose(bundle.md_top, hand["md_top"], rtol=RTOL, atol=1e-9)
    np.testing.assert_allclose(bundle.md_bottom, hand["md_bottom"], rtol=RTOL, atol=1e-9)
    assert bundle.bit_depth == pytest.approx(well.depth, rel=RTOL)
    # every component type of the plan is there (the field plan has all of them)
    types = {bundle.component_types[i] for i in bundle.component_index}
    assert types == {p.type for p in well.parts}


@pytest.mark.parametrize("field, hand_key", [
    ("area", "area"), ("polar_moment", "polar"), ("k_axial", "k_axial"),
    ("k_torsion", "k_torsion"), ("contact_radius", "contact_radius"),
])
def test_section_and_stiffness(case, field, hand_key):
    bundle, _, hand = case
    np.testing.assert_allclose(getattr(bundle, field), hand[hand_key], rtol=RTOL)


@pytest.mark.parametrize("field", ["mass_steel", "mass", "inertia", "weight_air",
                                   "weight_buoyed"])
def test_mass_inertia_and_weight(case, field):
    bundle, _, hand = case
    np.testing.assert_allclose(getattr(bundle, field), hand[field], rtol=RTOL)


def test_bore_area_and_internal_mud(case):
    bundle, well, hand = case
    np.testing.assert_allclose(math.pi / 4 * bundle.id**2, hand["bore_area"], rtol=RTOL)
    # the mud in the bore is axial inertia, not weight: rho_f A_bore L per segment
    np.testing.assert_allclose(bundle.mass - bundle.mass_steel, hand["mud"], rtol=1e-9,
                               atol=1e-9)
    assert np.all(hand["mud"] > 0.0)  # every component of both plans has a bore


def test_internal_mud_can_be_switched_off():
    bundle = bundle_from_loaded(field_plan(internal_mud_inertia="false"))[0]
    hand = hand_segments(FIELD_WELL.__class__(**{**FIELD_WELL.__dict__,
                                                 "internal_mud": False}))
    np.testing.assert_array_equal(bundle.mass, bundle.mass_steel)
    np.testing.assert_allclose(bundle.mass, hand["mass"], rtol=RTOL)


def test_spot_values_of_the_shipped_drill_pipe():
    """MODEL.md 9: 4-1/2 in 16.60 lb/ft pipe, A = 2.844e-3 m2, I_p = 8.00e-6 m4, and a
    buoyancy factor 0.8535 in 9.6 ppg mud; tool-joint contact radius 6-1/4 in / 2."""
    bundle, *_ = bundles()["horizontal_well"]
    top = 0  # a drill-pipe segment
    assert bundle.area[top] == pytest.approx(2.844e-3, abs=5e-7)  # printed to 4 digits
    assert bundle.polar_moment[top] == pytest.approx(8.00e-6, abs=5e-9)
    assert bundle.weight_buoyed[top] / bundle.weight_air[top] == pytest.approx(0.8535,
                                                                               abs=5e-5)
    assert bundle.contact_radius[top] == pytest.approx(0.079375, rel=RTOL)
    # torsional wave speed sqrt(G/rho) = 3178 m/s is that of the bare tube: k_t L / J
    # times m'/(rho A) (the tool-joint mass slows the wave, the stiffness is the body's)
    length = bundle.md_bottom[top] - bundle.md_top[top]
    c_t2 = bundle.k_torsion[top] * length**2 / bundle.inertia[top]
    tube = 7850.0 * bundle.area[top]
    assert math.sqrt(c_t2 * 27.4 / tube) == pytest.approx(3178.0, abs=0.5)


# --------------------------------------------------------------------------- plan level
def validate_json(source) -> dict:
    pinned = ["--set", UNLUMPED[0]]
    return json.loads(invoke_cli(["validate", str(source), "--json", *pinned]).stdout)


@pytest.fixture(scope="module", params=["horizontal_well", "field_units"])
def reported(request, tmp_path_factory):
    if request.param == "horizontal_well":
        path, well = HORIZONTAL, HORIZONTAL_WELL
    else:
        path = tmp_path_factory.mktemp("field") / "field.yaml"
        path.write_text(FIELD_YAML)
        well = FIELD_WELL
    return validate_json(path), well, hand_segments(well)


def test_string_weight_in_air_and_buoyed(reported):
    data, well, _ = reported
    # sum of m' L over the components plus the bit, times g: not from the segments
    below_top = sum(p.length for p in well.parts[1:]) + well.bit_length
    lengths = [well.depth - below_top] + [p.length for p in well.parts[1:]]
    steel = 0.0
    for part, length in zip(well.parts, lengths):
        area = math.pi / 4 * (part.od**2 - part.bore**2)
        steel += (part.linear_mass or well.rho_s * area) * length
    bit = well.bit_mass or 0.5 * well.rho_s * math.pi / 4 * well.bit_diameter**2 * well.bit_length
    air = (steel + bit) * G
    assert data["string_weight_air"] == pytest.approx(air, rel=1e-10)
    assert data["string_weight_buoyed"] == pytest.approx(air * (1 - well.rho_f / well.rho_s),
                                                         rel=1e-10)


def test_static_hookload(reported):
    """Rotating off bottom the wall friction is all tangential (soft string), so the
    hookload is the buoyed weight along the hole: sum W_b,i cos(alpha at mid-segment)."""
    data, well, hand = reported
    mid = 0.5 * (hand["md_top"] + hand["md_bottom"])
    lumped = float(np.sum(hand["weight_buoyed"] * np.cos(well.inclination(mid))))
    # geometry from the sections is exact on the arc (minimum curvature of a constant-rate
    # build is the circular arc), so only rounding separates the two
    assert data["static_hookload"] == pytest.approx(lumped, rel=1e-9)
    # and the continuous string: the integral of w_b cos(alpha) ds over each segment
    # (Simpson on a fine grid of the hand inclination). Lumping at the midpoint is off by
    # at most W (L kappa)^2 / 8 per segment that bends (kappa the build rate; a segment
    # across the end of the build included): 0.4 % of the build's weight at 30 m and
    # 10 deg/30 m, and nothing in the straight parts
    lo, hi = hand["md_top"], hand["md_bottom"]
    s = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, 401)[None, :]
    cos_alpha = np.cos(well.inclination(s))
    mean_cos = (cos_alpha[:, 0:-1:2] + 4 * cos_alpha[:, 1::2] + cos_alpha[:, 2::2]).sum(
        axis=1) / (3 * 400)
    exact = float(np.sum(hand["weight_buoyed"] * mean_cos))
    bends = well.inclination(hi) > well.inclination(lo)
    bound = float(np.sum(hand["weight_buoyed"][bends]
                         * ((hi - lo)[bends] * well.build_rate) ** 2 / 8))
    assert bound > 0.0
    assert abs(data["static_hookload"] - exact) <= bound


def _hand_chain_frequencies(mass, k, n_modes=5):
    """Fixed top, free bottom: K phi = w^2 M phi with the dense matrices, numpy only."""
    n = mass.size
    K = np.zeros((n, n))
    for i in range(n):
        # spring i joins node i-1 (the fixed top for i = 0) to node i
        K[i, i] += k[i]
        if i > 0:
            K[i - 1, i - 1] += k[i]
            K[i - 1, i] -= k[i]
            K[i, i - 1] -= k[i]
    scale = 1.0 / np.sqrt(mass)
    A = K * scale[:, None] * scale[None, :]
    omega2 = np.sort(np.linalg.eigvalsh(A))[:n_modes]
    return np.sqrt(omega2) / (2 * math.pi)


def test_lowest_axial_and_torsional_modes(reported):
    data, _, hand = reported
    axial = _hand_chain_frequencies(hand["mass"], hand["k_axial"])
    torsional = _hand_chain_frequencies(hand["inertia"], hand["k_torsion"])
    # dense eigvalsh is accurate to ~eps |A|: |A| ~ 1e8 1/s2 (short stiff BHA segments)
    # against w1^2 ~ 1-10 1/s2, so ~1e-7 relative on the lowest mode at worst
    np.testing.assert_allclose(data["natural_frequencies_axial"], axial, rtol=1e-6)
    np.testing.assert_allclose(data["natural_frequencies_torsional"], torsional, rtol=1e-6)


def test_lowest_modes_near_the_uniform_bar():
    """The horizontal well is mostly 4-1/2 in pipe: the fixed-free bar of its length
    (f1 = c/4L) with the wave speeds slowed by the tool-joint and mud mass per length
    is a second, closed-form estimate. The heavier BHA and HWDP pull the real modes
    lower; the lumping lowers them by ~1/(2N) (V6). Measured: axial 2.0 % and torsional
    6.7 % below the bar; 10 % bounds both, and both must be below it."""
    data = validate_json(HORIZONTAL)
    pipe = HORIZONTAL_WELL.parts[0]
    area = math.pi / 4 * (pipe.od**2 - pipe.bore**2)
    mass_per_length = pipe.linear_mass + HORIZONTAL_WELL.rho_f * math.pi / 4 * pipe.bore**2
    c_axial = math.sqrt(HORIZONTAL_WELL.E * area / mass_per_length)
    # torsion: G I_p / (m' I_p / A) = G A / m'
    c_torsion = math.sqrt(HORIZONTAL_WELL.G_shear * area / pipe.linear_mass)
    length = HORIZONTAL_WELL.depth
    f_axial = c_axial / (4 * length)
    f_torsion = c_torsion / (4 * length)
    assert data["natural_frequencies_axial"][0] == pytest.approx(f_axial, rel=0.10)
    assert data["natural_frequencies_torsional"][0] == pytest.approx(f_torsion, rel=0.10)
    assert data["natural_frequencies_axial"][0] < f_axial
    assert data["natural_frequencies_torsional"][0] < f_torsion
