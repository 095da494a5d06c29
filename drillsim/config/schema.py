"""The well plan schema (PRODUCT.md "The well plan").

Values are stored in *plan units*: SI, except survey angles (deg), rotary speeds (rpm)
and build/turn rates (deg/30 m). Any scalar may be given as a unit string; it is
converted here, once. `drillsim.params` turns a validated plan into the SI bundle.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Union

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationInfo,
    field_validator,
    model_validator,
)

from drillsim.units import UnitParseError, to_plan_unit


def _kind(kind: str):
    def parse(value):
        if value is None:
            return value
        try:
            return to_plan_unit(value, kind)
        except UnitParseError as exc:
            raise ValueError(str(exc)) from None

    parse.unit_kind = kind  # read by drillsim.config.template (the unit of each field)
    return BeforeValidator(parse)


def _q(kind: str, *constraints):
    return Annotated[float, _kind(kind), *constraints]


Length = _q("length")
PositiveLength = _q("length", Field(gt=0))
NonNegLength = _q("length", Field(ge=0))
Angle = _q("angle")
Dogleg = _q("dogleg")
PositiveLinearMass = _q("linear_mass", Field(gt=0))
PositiveMass = _q("mass", Field(gt=0))
NonNegMass = _q("mass", Field(ge=0))
PositiveDensity = _q("density", Field(gt=0))
PositiveViscosity = _q("viscosity", Field(gt=0))
PositivePressure = _q("pressure", Field(gt=0))
PositiveModulus = _q("modulus", Field(gt=0))
Force = _q("force")
NonNegForce = _q("force", Field(ge=0))
PositiveTime = _q("time", Field(gt=0))
NonNegTime = _q("time", Field(ge=0))
NonNegSpeed = _q("speed", Field(ge=0))
PositiveSpeed = _q("speed", Field(gt=0))
RotarySpeed = _q("rotary_speed")
NonNegFlow = _q("flow_rate", Field(ge=0))
NonNegFrequency = _q("frequency", Field(ge=0))
PositiveStiffness = _q("stiffness", Field(gt=0))
PositiveInertia = _q("inertia", Field(gt=0))
PositivePower = _q("power", Field(gt=0))
AngularSpeedPos = _q("angular_speed", Field(gt=0))
NonNegTorque = _q("torque", Field(ge=0))
Fraction = Annotated[float, Field(ge=0, le=1)]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_default=True)


# --------------------------------------------------------------------------- trajectory
class Survey(Strict):
    md: list[Length]
    inclination: list[Angle]
    azimuth: list[Angle]


class BuildSection(Strict):
    rate: Dogleg = Field(description="build rate, deg/30 m (negative to drop)")
    to_inclination: Angle | None = None
    length: PositiveLength | None = None
    azimuth: Angle | None = Field(None, description="azimuth of the build plane, deg")


class TurnSection(Strict):
    rate: Dogleg = Field(description="azimuth change per length, deg/30 m")
    to_azimuth: Angle | None = None
    length: PositiveLength | None = None


class Section(Strict):
    """One of vertical / hold / build / turn."""

    vertical: PositiveLength | None = None
    hold: PositiveLength | None = None
    build: BuildSection | None = None
    turn: TurnSection | None = None


class Trajectory(Strict):
    survey: Survey | None = None
    survey_file: str | None = None
    sections: list[Section] | None = None


# --------------------------------------------------------------------------- wellbore
FRICTION_LAWS = ("element", "stribeck", "threshold")
# the keys that belong to each law, beyond static and kinetic
FRICTION_LAW_KEYS: dict[str, tuple[str, ...]] = {
    "element": (),
    "stribeck": ("stribeck_speed", "stribeck_exponent"),
    "threshold": ("threshold_speed",),
}
DEFAULT_STRIBECK_EXPONENT = 1.0  # delta = 1: the exponential Stribeck curve
# v_t [DEF]: 1 mm/s. Below the slowest sliding the model must resolve (slide drilling
# advances the string at the ROP, 3-10 mm/s, MODEL.md 1.2), so a sliding string is not
# held; above the speed change of one time step at wall-friction accelerations
# (mu g ~ 3 m/s2 x dt 1e-4 s = 3e-4 m/s), so a step cannot jump across the band; and ten
# times the element's stick band v_b = 1e-4 m/s, the width of a Karnopp band. At the
# tool-joint radius (0.08 m) it is 0.0125 rad/s of rotation; a rotary 0.1 rad/s band
# (8 mm/s at that radius) would hold a string sliding at a typical ROP.
DEFAULT_THRESHOLD_SPEED = 1.0e-3


class Friction(Strict):
    """Wall friction of a section: coefficients and the low-speed law
    (docs/theory/friction.md section 11).

    `element` (default): the self-contained stick-slip element of MODEL.md 1.2/1.3.
    `stribeck`: sliding friction falls from mu_s to mu_k as the sliding speed v grows,
    mu(v) = mu_k + (mu_s - mu_k) exp(-(|v| / v_s)^delta), with v_s = stribeck_speed
    (required: no value is known for a drillstring against rock or casing) and
    delta = stribeck_exponent (default 1).
    `threshold`: below threshold_speed v_t the contact can hold up to mu_s N (the force
    needed to keep it at rest); above it the force is mu_k N. Default v_t = 1 mm/s
    (DEFAULT_THRESHOLD_SPEED: below the ROP of slide drilling, above the speed change of
    one time step). A key of another law is an error.
    """

    static: Annotated[float, Field(ge=0, le=2)]
    kinetic: Annotated[float, Field(ge=0, le=2)]
    law: Literal["element", "stribeck", "threshold"] = Field(
        "element", description="low-speed law: element (stick-slip element, default), "
        "stribeck (mu falls from mu_s to mu_k with speed) or threshold (holds below "
        "threshold_speed)")
    stribeck_speed: PositiveSpeed | None = Field(
        None, description="stribeck: Stribeck speed v_s, m/s (required with law: stribeck)")
    stribeck_exponent: Annotated[float, Field(gt=0)] | None = Field(
        None, description="stribeck: exponent delta of (|v|/v_s)^delta; default 1")
    threshold_speed: PositiveSpeed | None = Field(
        None, description="threshold: speed below which friction holds up to mu_s N, "
        "m/s; default 1e-3 (1 mm/s, below the ROP of slide drilling)")

    @field_validator("stribeck_speed", "stribeck_exponent", "threshold_speed")
    @classmethod
    def _key_of_the_law(cls, value: float | None, info: ValidationInfo) -> float | None:
        """A key of another law is an error; a missing key of this law gets its default
        (or, for stribeck_speed, which has none, an error)."""
        law = info.data.get("law")
        key = info.field_name
        if law is None:  # the law itself is invalid and reported: nothing to compare
            return value
        if key not in FRICTION_LAW_KEYS[law]:
            if value is None:
                return None
            owner = next(name for name, keys in FRICTION_LAW_KEYS.items() if key in keys)
            raise ValueError(f"{key} belongs to law: {owner}, but this section has law: "
                             f"{law}; remove {key} or set law: {owner}")
        if value is not None:
            return value
        if key == "stribeck_exponent":
            return DEFAULT_STRIBECK_EXPONENT
        if key == "threshold_speed":
            return DEFAULT_THRESHOLD_SPEED
        raise ValueError("law: stribeck needs stribeck_speed, the speed v_s of "
                         "mu(v) = mu_k + (mu_s - mu_k) exp(-(|v| / v_s)^delta), e.g. "
                         "'0.01 m/s' or '36 m/h'; it has no default")


class WellboreSection(Strict):
    type: Literal["cased", "open"]
    bottom_md: PositiveLength
    inner_diameter: PositiveLength | None = Field(None, description="casing ID (cased)")
    diameter: PositiveLength | None = Field(None, description="hole diameter (open)")
    friction: Friction | None = Field(
        None, description="default cased 0.24/0.20, open 0.30/0.25 (static/kinetic)"
    )


class Fluid(Strict):
    density: PositiveDensity = 1150.0
    viscosity: PositiveViscosity = 0.02


class Material(Strict):
    """The string's material; a tubular component may override each value for itself."""

    youngs_modulus: PositiveModulus = 207e9
    shear_modulus: PositiveModulus = 79.3e9
    density: PositiveDensity = 7850.0


# the material keys a tubular component may give for itself (never the bit)
MATERIAL_OVERRIDE_KEYS = ("youngs_modulus", "shear_modulus", "density")


# --------------------------------------------------------------------------- string
class _Tubular(Strict):
    length: PositiveLength
    od: PositiveLength
    id: PositiveLength | None = Field(None, description="bore; None for a solid body")
    linear_mass: PositiveLinearMass | None = Field(
        None, description="kg/m including tool joints; default steel tube mass"
    )
    tool_joint_od: PositiveLength | None = None
    name: str | None = None
    # per-component material (non-magnetic collars, aluminium or titanium pipe)
    youngs_modulus: PositiveModulus | None = Field(
        None, description="overrides material.youngs_modulus for this component: its "
        "axial stiffness E A / L")
    shear_modulus: PositiveModulus | None = Field(
        None, description="overrides material.shear_modulus for this component: its "
        "torsional stiffness G I_p / L")
    density: PositiveDensity | None = Field(
        None, description="overrides material.density for this component: its default "
        "linear mass rho A, its rotational inertia rho I_p L (times m' / (rho A)) and its "
        "buoyancy factor 1 - rho_mud / rho")


class DrillPipe(_Tubular):
    type: Literal["drill_pipe"]


class HWDP(_Tubular):
    type: Literal["hwdp"]


class Collar(_Tubular):
    type: Literal["collar"]


class Stabilizer(_Tubular):
    type: Literal["stabilizer"]
    length: PositiveLength = 1.5
    blade_diameter: PositiveLength | None = Field(None, description="default: hole diameter")


class Agitator(_Tubular):
    type: Literal["agitator"]
    frequency: NonNegFrequency | None = Field(None, description="overrides the flow law")
    force_amplitude: NonNegForce | None = Field(None, description="overrides the flow law")
    frequency_per_flow: _q("frequency_per_flow", Field(ge=0)) = 508.0
    force_per_flow_squared: _q("force_per_flow_squared", Field(ge=0)) = 4.0e7
    mean_force: Force = 0.0
    force_table: str | None = None


class ShockTool(_Tubular):
    type: Literal["shock_tool"]
    stiffness: PositiveStiffness | None = Field(None, description="spring rate, N/m")


class MudMotor(_Tubular):
    type: Literal["mud_motor"]
    displacement_per_rev: _q("displacement_per_rev", Field(gt=0)) = 0.015
    efficiency: Annotated[float, Field(gt=0, le=1)] = 0.8
    stall_pressure: PositivePressure = 4.0e6
    leakage_resistance: _q("hydraulic_resistance", Field(gt=0)) = 6.35e8
    rotor_inertia: PositiveInertia = 2.0


class Bit(Strict):
    type: Literal["bit"]
    diameter: PositiveLength
    length: PositiveLength = 0.3
    mass: PositiveMass | None = Field(None, description="default: half a solid steel cylinder")
    name: str | None = None


Component = Annotated[
    Union[DrillPipe, HWDP, Collar, Stabilizer, Agitator, ShockTool, MudMotor, Bit],
    Field(discriminator="type"),
]
COMPONENT_TYPES = (
    "drill_pipe", "hwdp", "collar", "agitator", "shock_tool", "mud_motor", "stabilizer", "bit",
)


# --------------------------------------------------------------------------- machinery
class BitRock(Strict):
    """MODEL.md 4. `yigit`: contact spring on an undulating face, velocity-weakening torque
    and ROP = K_r WOB Omega; `detournay`: the same contact with the depth-of-cut law."""

    model: Literal["yigit", "detournay", "spring"] = "yigit"
    contact_stiffness: PositiveStiffness = 1.0e8
    contact_damping_ratio: Annotated[float, Field(ge=0)] = 0.2
    undulation_amplitude: NonNegLength = 0.0
    undulation_lobes: Annotated[int, Field(ge=0)] = 3
    torque_coefficient: NonNegLength = Field(0.0239, description="mu_b0 * R_b, m")
    b1: Annotated[float, Field(ge=0)] = 1.91
    b2: Annotated[float, Field(ge=0)] = 8.5
    b3: Annotated[float, Field(ge=0)] = 5.47
    rop_coefficient: _q("rop_coefficient", Field(ge=0)) = 5.9e-9
    # detournay (depth of cut; illustrative PDC values in medium-hard rock [DEF])
    specific_energy: PositivePressure = Field(150e6, description="intrinsic specific energy, Pa")
    cutting_force_ratio: Annotated[float, Field(gt=0)] = 0.7
    contact_stress: PositivePressure = Field(60e6, description="Pa")
    wear_flat_length: NonNegLength = Field(0.002, description="total over the blades, m")
    contact_friction: Annotated[float, Field(ge=0)] = 0.3
    bit_geometry: Annotated[float, Field(gt=0)] = 1.0
    stick_speed: AngularSpeedPos = Field(0.05, description="sign regularisation, rad/s")


class TopDrive(Strict):
    """MODEL.md 6. `prescribed`: the quill follows the ramped set speed exactly;
    `induction`: AC motor (Kloss curve) through a gearbox, with a drive control."""

    model: Literal["prescribed", "induction"] = "induction"
    control: Literal["none", "pi", "soft_torque"] = "none"
    inertia: PositiveInertia = Field(1000.0, description="at the quill, kg m2 [DEF]")
    rated_power: PositivePower = 600e3
    poles: Annotated[int, Field(ge=2, multiple_of=2)] = 6
    base_frequency: _q("frequency", Field(gt=0)) = 60.0
    breakdown_torque_ratio: Annotated[float, Field(gt=1)] = 2.2
    breakdown_slip_speed: AngularSpeedPos = Field(7.5, description="at the motor shaft, rad/s")
    gear_ratio: Annotated[float, Field(gt=0)] = 8.5
    torque_limit: NonNegTorque | None = Field(None, description="at the quill, N m")
    kp: Annotated[float, Field(ge=0)] = Field(2.0e4, description="pi: N m s/rad at the quill")
    ki: Annotated[float, Field(ge=0)] = Field(1.0e4, description="pi: N m/rad")
    torque_lag: PositiveTime = Field(0.02, description="drive torque response, s")
    soft_torque_impedance: _q("torsional_impedance", Field(gt=0)) | None = Field(
        None, description="N m s/rad; default sqrt(k_t L J / L) of the top segment: "
        "sqrt(G rho) I_p times the tool-joint factor sqrt(m' / (rho A))")
    soft_torque_filter: PositiveTime = Field(2.0, description="low-pass time constant, s")
    soft_torque_max_cut: Annotated[float, Field(gt=0, le=1)] = Field(
        0.5, description="largest speed reduction, fraction of the set speed")


class Autodriller(Strict):
    """PI loop from the surface-WOB error to the block feed speed, rate-limited."""

    wob_gain: Annotated[float, Field(ge=0)] = Field(1.0e-6, description="m/s per N")
    integral_gain: Annotated[float, Field(ge=0)] = Field(1.0e-7, description="m/s per N s")
    max_feed_rate: _q("speed", Field(gt=0)) = Field(0.02, description="m/s")


class Rig(Strict):
    block_weight: NonNegForce = 0.0
    hook_mass: PositiveMass = 20000.0
    drill_line_stiffness: PositiveStiffness = 5.0e7
    drill_line_damping_ratio: Annotated[float, Field(ge=0)] = 0.05


MODES = ("drilling", "rotating_off_bottom", "pick_up", "slack_off", "sliding")
Mode = Literal["drilling", "rotating_off_bottom", "pick_up", "slack_off", "sliding"]
# the set points a phase of a program may change; unset ones carry over
PHASE_SET_POINTS = ("surface_rpm", "wob_setpoint", "flow_rate", "trip_speed", "ramp_time")


class Phase(Strict):
    """One phase of `operation.program`: a mode held for `duration` seconds, its set
    points reached from the previous phase's over `ramp_time` (drillsim.program)."""

    name: str | None = None
    mode: Mode | None = Field(None, description="default: the previous phase's mode")
    duration: PositiveTime
    surface_rpm: RotarySpeed | None = None
    wob_setpoint: NonNegForce | None = None
    flow_rate: NonNegFlow | None = None
    trip_speed: NonNegSpeed | None = None
    ramp_time: NonNegTime | None = Field(None, description="change from the previous phase, s")
    control: Literal["none", "pi", "soft_torque"] | None = Field(
        None, description="top_drive.control from this phase on")


class Replay(Strict):
    """`operation.replay`: recorded surface channels against time drive the set points
    (drillsim.replay)."""

    file: str
    columns: dict[str, str] = Field(default_factory=dict, description=(
        "channel -> HEADER[:UNIT], as tune-friction's --column CANONICAL=HEADER[:UNIT]"))
    max_gap: PositiveTime = Field(60.0, description="longest time step between rows, s")


class Operation(Strict):
    mode: Mode | None = Field(None, description="required unless operation.program is given")
    surface_rpm: RotarySpeed = 60.0
    flow_rate: NonNegFlow = 0.0252
    wob_setpoint: NonNegForce = 60000.0
    trip_speed: NonNegSpeed = 0.2
    bit_depth: PositiveLength | None = Field(None, description="default: hole depth")
    ramp_time: NonNegTime = Field(2.0, description="start-up ramp of speed and block, s")
    autodriller: Autodriller = Autodriller()
    program: list[Phase] | None = Field(None, min_length=1, description=(
        "phases run in order in one simulation, instead of one mode"))
    replay: Replay | None = None

    @model_validator(mode="after")
    def _first_phase_is_the_operation(self):
        """A program's first phase sets the operation's mode and set points (the
        initial state and every single-phase check read them); `mode` is required
        without a program and refused with one (drillsim.program.program_problems
        words those two with their lines)."""
        if self.program is None:
            if self.mode is None:
                raise ValueError("missing required field 'mode' (or give operation.program)")
            return self
        first = self.program[0]
        if self.mode is not None or first.mode is None:
            return self  # reported with its line by drillsim.program.program_problems
        self.mode = first.mode
        for key in PHASE_SET_POINTS:
            value = getattr(first, key)
            if value is not None:
                setattr(self, key, value)
        return self


# --------------------------------------------------------------------------- simulation
class Integrator(Strict):
    method: Literal["fixed", "lsoda", "implicit"] = Field(
        "fixed", description="fixed: explicit chains, dt below the stability limit; lsoda: "
        "smooth verification mode; implicit: implicit chains for fine meshes, O(N) per "
        "step, dt set by accuracy (docs/numerics.md section 8)")
    dt: PositiveTime | None = Field(None, description="default: a safe fraction of the limit "
                                    "(fixed), the accuracy target (implicit)")
    force: bool = Field(False, description="run a dt above the stable limit anyway")
    safety: Annotated[float, Field(gt=0, le=1)] = Field(
        0.5, description="fixed: the default dt as a fraction of the stability limit (and "
        "at most 1/40 of the agitator period); 0.8 takes 1.5-1.6x fewer steps, with the "
        "drilling statistics within 4.5 % of a 4x finer step but a narrow threshold-law "
        "band no longer resolved (docs/verification/safety.md)")
    rtol: Annotated[float, Field(gt=0)] = 1e-6
    atol: Annotated[float, Field(gt=0)] = 1e-8
    smoothing_speed: _q("speed", Field(gt=0)) | None = Field(
        None, description="lsoda: tanh friction smoothing speed, m/s; default the stick band")


class Output(Strict):
    interval: PositiveTime = 0.01
    string_interval: PositiveTime | None = Field(
        None, description="s between the samples of the along-string histories (/string); "
        "a whole multiple of interval; default 0.1 s (the nearest multiple of interval, "
        "and interval itself when that is coarser)")
    precision: Literal["float64", "float32"] = Field(
        "float64", description="storage of the bit, surface, motor, agitator and energy "
        "channels; float32 halves them (7 digits). Time and bit depth stay float64, the "
        "along-string histories are float32 either way")

    @field_validator("string_interval")
    @classmethod
    def _whole_multiple_of_interval(cls, value: float | None,
                                    info: ValidationInfo) -> float | None:
        """Never finer than `interval`, and a whole number of output samples."""
        interval = info.data.get("interval")
        if value is None or interval is None:  # unset, or interval itself is invalid
            return value
        ratio = value / interval
        if ratio < 1.0 - 1e-9:
            raise ValueError(f"{value:g} s is finer than simulation.output.interval "
                             f"({interval:g} s); it must be at least that")
        if abs(ratio - round(ratio)) > 1e-6 * ratio:
            below, above = math.floor(ratio) * interval, math.ceil(ratio) * interval
            raise ValueError(f"{value:g} s is not a whole multiple of "
                             f"simulation.output.interval ({interval:g} s); use e.g. "
                             f"{below:g} or {above:g} s")
        return value


class Simulation(Strict):
    duration: PositiveTime = 30.0
    segment_length: PositiveLength = 30.0
    integrator: Integrator = Integrator()
    output: Output = Output()
    friction_coupling: Literal["resultant", "independent"] = "resultant"
    stick_band: _q("speed", Field(gt=0)) = 1.0e-4
    asperity_deflection: PositiveLength = 5.0e-4
    asperity_damping_ratio: Annotated[float, Field(ge=0)] = 1.0
    material_damping_ratio: Annotated[float, Field(ge=0, le=1)] = 0.03
    material_damping_length: PositiveLength | None = Field(
        None, description="the segment length at which material_damping_ratio holds: "
        "each spring's damper is 2 zeta sqrt(k m) x (this length / its segment's length), "
        "a damping that does not change with the mesh (its viscosity c L / A is that of "
        "a segment of this length); unset: 2 zeta sqrt(k m) on every spring (MODEL.md "
        "3.2), whose viscosity grows with the segment length")
    axial_damping_per_length: _q("damping_axial_per_length", Field(ge=0)) = 2.0
    torsional_damping_per_length: _q("damping_torsional_per_length", Field(ge=0)) = 0.05
    internal_mud_inertia: bool = True
    normal_force_tension: Literal["average", "above"] = "average"
    normal_force_model: Literal["soft_string", "weight_only"] = Field(
        "soft_string", description="soft_string: wall force from the tension x curvature "
        "terms and the buoyed weight (MODEL.md 2.1); weight_only: the buoyed weight "
        "component W sin(a) alone, no tension x curvature term, the simplification of "
        "several published models, for side-by-side comparisons")
    lump_short_components: bool = Field(
        True, description="components shorter than segment_length join the segment above "
        "(mass and inertia at its node, compliance in series) instead of a short segment of "
        "their own, so the step is set by segment_length; force points (agitator, "
        "stabilizer, mud motor, bit) keep their node (drillsim.lumping)")

    buckling: Literal["none", "helical_contact"] = Field(
        "helical_contact", description="none: soft-string normal force only; helical_contact: "
        "Mitchell's contact force r F^2 / (4 E I) added to the normal force where the "
        "compression F exceeds the helical critical load (docs/theory/buckling.md)")


# --------------------------------------------------------------------------- string changes
class StringChange(Strict):
    """From `from_time` on (until the next change) the string in the hole is `string`
    (top to bottom, ending with a bit or the lower end of the pipe, like `string`).
    Used by tune-friction on time logs: the string at each sample. As on a rig, the top
    component follows the bit depth (pipe run or pulled at the top); the components
    below it are fixed, so a sample shallower than their length is not covered.
    Samples before the first change use the plan's `string`."""

    from_time: Annotated[float | str, Field(
        description="ISO 8601 time (e.g. 2016-10-05T00:15:00Z, UTC unless a zone is given) "
        "or s on the log's time axis")]
    string: list[Component] = Field(min_length=1)
    description: str = ""

    @field_validator("from_time", mode="before")
    @classmethod
    def _readable_time(cls, value):
        import datetime as dt

        if isinstance(value, dt.datetime):  # YAML reads an unquoted stamp as a datetime
            if value.tzinfo is None:
                value = value.replace(tzinfo=dt.UTC)
            return value.isoformat()
        if isinstance(value, str):
            from datetime import datetime

            try:
                datetime.fromisoformat(value.strip().replace("Z", "+00:00"))
            except ValueError:
                raise ValueError(f"from_time {value!r}: expected an ISO 8601 time such as "
                                 "2016-10-05T00:15:00Z, or a number of s") from None
        return value

    @field_validator("string")
    @classmethod
    def _ends_with_one_bit(cls, value):
        bits = [i for i, c in enumerate(value) if c.type == "bit"]
        if bits != [len(value) - 1]:
            raise ValueError("the string must end with exactly one bit (or a short 'bit' "
                             "standing for the lower end of the pipe)")
        return value


def change_time(change: StringChange) -> float:
    """`from_time` as s: an ISO stamp as s since 1970-01-01T00:00:00Z, a number as is."""
    value = change.from_time
    if isinstance(value, str):
        from datetime import UTC, datetime

        stamp = datetime.fromisoformat(value.strip().replace("Z", "+00:00"))
        if stamp.tzinfo is None:
            stamp = stamp.replace(tzinfo=UTC)
        return stamp.timestamp()
    return float(value)


class WellPlan(Strict):
    name: str = "unnamed well"
    description: str = ""
    trajectory: Trajectory
    wellbore: list[WellboreSection] = Field(min_length=1)
    fluid: Fluid = Fluid()
    material: Material = Material()
    string: list[Component] = Field(min_length=1)
    bit_rock: BitRock = BitRock()
    top_drive: TopDrive = TopDrive()
    rig: Rig = Rig()
    operation: Operation
    simulation: Simulation = Simulation()
    string_changes: list[StringChange] | None = Field(
        None, description="tune-friction time logs: the string in the hole from a time on "
        "(StringChange); times must increase")

    @field_validator("string_changes")
    @classmethod
    def _changes_in_time_order(cls, value):
        if value:
            times = [change_time(c) for c in value]
            for i in range(1, len(times)):
                if not times[i] > times[i - 1]:
                    raise ValueError(f"string_changes.{i}.from_time must be later than "
                                     f"string_changes.{i - 1}.from_time")
        return value
