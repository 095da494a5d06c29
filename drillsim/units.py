"""Unit parsing at the edge of the program (pint).

Every scalar in a well plan may be a plain number or a string with units. Plain numbers
are read in the field's *plan unit*: SI for everything, except survey angles (deg),
rotary speeds (rpm) and build/turn rates (deg/30 m), which follow drilling practice.
`to_plan_unit` returns a float in that plan unit; the parameter builders
(`drillsim.params`, `drillsim.parameters`) convert the plan units to strict SI (rad,
rad/s) with the factors below, once, when the model is built.

A unit string read before is not parsed again: `drillsim.unit_memo` keeps pint's value
for it on disk, so a plan whose strings are all known starts without importing pint
(about 0.2 s of every command's start). The values are pint's to the bit.

The conversion factors of the program live here and nowhere else. Each name says which
way it converts (`RPM_TO_RAD_S` multiplies a value in rpm to give rad/s), so no module
needs a private `RPM` whose direction the reader has to guess.
"""

from __future__ import annotations

import math
import re
import sys
import warnings
from functools import lru_cache

from drillsim import unit_memo


def _import_pint():
    """import pint, without the dask it would import for its dask-array support (pint
    .compat does `from dask import array` when dask is installed, as it is with the
    [cluster] extra; drillsim never gives pint a dask array). Hiding dask for that one
    import saves 0.13 s of every command's start; dask imports normally afterwards, and
    if it is loaded already pint sees it as usual."""
    if "dask" in sys.modules:
        import pint
        return pint
    sys.modules["dask"] = None  # `import dask` raises ImportError while this is set
    try:
        import pint
    finally:
        if sys.modules.get("dask", 0) is None:
            del sys.modules["dask"]
    return pint


@lru_cache(maxsize=1)
def _pint():
    """pint, imported on first use: a plan whose unit strings were all read before
    (drillsim.unit_memo) never needs it, and its import with the registry is about
    0.2 s of every command's start."""
    return _import_pint()

# --------------------------------------------------------------------------- factors
# rad per deg:  a [rad] = a [deg] * pi / 180
DEG_TO_RAD = math.pi / 180.0
# (rad/s) per rpm:  omega [rad/s] = N [rpm] * 2 pi / 60
RPM_TO_RAD_S = 2.0 * math.pi / 60.0
# rpm per (rad/s):  N [rpm] = omega [rad/s] * 60 / (2 pi)  (for display)
RAD_S_TO_RPM = 60.0 / (2.0 * math.pi)

_DEFINITIONS = [
    "ppg = pound / gallon",
    "gpm = gallon / minute",
    "bpm = barrel / minute",
    "sg = 1000 kg / m**3 = SG",
    "lbf_ft = foot * force_pound = ftlbf",
    "klbf = 1000 * force_pound",
    # field units of mud weight and rotary speed
    "pcf = pound / foot ** 3",
    "rev = revolution",
]


@lru_cache(maxsize=1)
def registry() -> pint.UnitRegistry:
    pint = _pint()
    try:
        # the parsed definitions are cached on disk: 0.05 s to build instead of 0.15 s
        ureg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except Exception:  # no writable cache folder: build from the definitions file
        ureg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    for line in _DEFINITIONS:
        ureg.define(line)
    return ureg


class UnitParseError(ValueError):
    """A value could not be read as a quantity of the expected dimension."""


# "10 deg/30m" -> "10 deg/(30 m)": pint would otherwise read it as (10 deg/30)*m.
_PER_NUMBER = re.compile(r"/\s*([0-9.]+(?:[eE][-+]?[0-9]+)?)\s*([A-Za-z_][A-Za-z_0-9]*)")

# plan unit of each quantity kind, and a human example for error messages
PLAN_UNITS: dict[str, tuple[str, str]] = {
    "length": ("m", "'4.5 in', '30 ft' or a number in m"),
    "angle": ("deg", "'90 deg' or a number in deg"),
    "dogleg": ("deg / m", "'3 deg/30m', '1 deg/100ft' or a number in deg/30 m"),
    "linear_mass": ("kg / m", "'16.6 lb/ft' or a number in kg/m"),
    "mass": ("kg", "'20 t', '40000 lb' or a number in kg"),
    "density": ("kg / m**3", "'9.6 ppg', '1.15 sg' or a number in kg/m3"),
    "viscosity": ("Pa * s", "'20 cP' or a number in Pa s"),
    "pressure": ("Pa", "'580 psi', '4 MPa' or a number in Pa"),
    "modulus": ("Pa", "'207 GPa' or a number in Pa"),
    "force": ("N", "'60 kN', '13.5 klbf' or a number in N"),
    "torque": ("N * m", "'10 kN*m', '7000 ft*lbf' or a number in N m"),
    "time": ("s", "'30 s', '2 min' or a number in s"),
    "speed": ("m / s", "'0.2 m/s', '20 m/h' or a number in m/s"),
    "rotary_speed": ("rpm", "'60 rpm' or a number in rpm"),
    "flow_rate": ("m**3 / s", "'400 gpm', '1500 L/min' or a number in m3/s"),
    "frequency": ("Hz", "'16 Hz' or a number in Hz"),
    "stiffness": ("N / m", "'5e7 N/m' or a number in N/m"),
    "torsional_stiffness": ("N * m / rad", "a number in N m/rad"),
    "inertia": ("kg * m**2", "a number in kg m2"),
    "power": ("W", "'600 kW', '800 hp' or a number in W"),
    "frequency_per_flow": ("Hz / (m**3 / s)", "'0.032 Hz/gpm' or a number in Hz/(m3/s)"),
    "force_per_flow_squared": ("N / (m**3 / s)**2", "a number in N/(m3/s)^2"),
    "damping_axial_per_length": ("N * s / m**2", "a number in N s/m per m"),
    "damping_torsional_per_length": ("N * m * s / rad / m", "a number in N m s/rad per m"),
    "rop_coefficient": ("m / N / rad", "a number in m/(N rad)"),
    "hydraulic_resistance": ("Pa * s / m**3", "a number in Pa s/m3"),
    "displacement_per_rev": ("m**3", "'4 gal' or a number in m3 per revolution"),
    "angular_speed": ("rad / s", "'7.5 rad/s' or a number in rad/s"),
    "torsional_impedance": ("N * m * s / rad", "a number in N m s/rad"),
}


# plan units that are a multiple of a pint unit: deg/30 m is 30 x deg/m
_PLAN_SCALE = {"dogleg": 30.0}


# kinds counted in turns of an angle (rpm, rad/s) and kinds counted in cycles (Hz). pint
# holds the radian dimensionless, so it converts 1 Hz = 1/s to 1/(2 pi) rpm; a rotary
# speed and a frequency are one number of cycles per time: 1 Hz = 1 rev/s = 60 rpm.
_ANGULAR_KINDS = {"rotary_speed", "angular_speed"}
_CYCLE_KINDS = {"frequency", "frequency_per_flow"}


def _through_cycles(quantity, kind: str, ureg):
    """`quantity` made convertible to `kind` through cycles: times one revolution when a
    frequency (no angle in its units) is given for an angular kind, over one revolution
    when an angular speed is given for a frequency kind."""
    angular = any(name == "radian" for name, _ in quantity.to_base_units().unit_items())
    if kind in _ANGULAR_KINDS and not angular:
        # omega = 2 pi f: one cycle is one revolution
        return quantity * ureg.revolution
    if kind in _CYCLE_KINDS and angular:
        # f = omega / (2 pi)
        return quantity / ureg.revolution
    return quantity


def _article(kind: str) -> str:
    words = kind.replace("_", " ")
    return ("an " if words[0] in "aeiou" else "a ") + words


# --------------------------------------------------------------------------- field spellings
class UnitNotice(UserWarning):
    """A value was read in a way the user may not have meant (a mass given for a force);
    the CLI prints it as a note on stderr."""


# "ft3", "in2", "m3" -> "ft**3": the powers drillers write without "**"
_UNIT_POWER = re.compile(r"\b(ft|in|m|cm|mm|yd|gal)([23])\b")
# "cp" is pint's cup (a volume); in a plan it is always centipoise
_CENTIPOISE = re.compile(r"\bcp\b")


def _field_spelling(text: str) -> str:
    """Field spellings pint does not read: lb/ft3 -> lb/ft**3, 20 cp -> 20 cP."""
    text = _UNIT_POWER.sub(lambda m: f"{m.group(1)}**{m.group(2)}", text)
    return _CENTIPOISE.sub("cP", text)


def _weight_if_mass(quantity, kind: str, value: object):
    """A pound mass where a force is expected ('13.5 klb', '40000 lb' for a WOB or a
    hookload) is the weight of that mass at standard gravity, as drillers mean it:
    W = m g_n, so 1 klb reads as 1 klbf. Says so in a UnitNotice. Other masses (kg, t)
    stay a wrong dimension; any other quantity is returned unchanged. Returns
    (quantity, whether it noticed)."""
    pint = _pint()
    if kind != "force" or not isinstance(quantity, pint.Quantity):
        return quantity, False
    mass = pint.util.UnitsContainer({"[mass]": 1})
    if quantity.dimensionality != mass or not str(quantity.units).endswith("pound"):
        return quantity, False  # pound, kilopound only
    # W = m g_n  (g_n = 9.80665 m/s2, the standard gravity that defines lbf)
    weight = (quantity * registry().Quantity(1, "standard_gravity")).to("N")
    as_force = f"{quantity.magnitude:g} {quantity.units:~}f"  # lb -> lbf, klb -> klbf
    warnings.warn(UnitNotice(
        f"{value!r} is a mass where a force is expected: read as the weight of that mass, "
        f"{as_force} ({weight.magnitude / 1e3:.4g} kN); write '{as_force}' to say so"),
        stacklevel=4)
    return weight, True


def to_plan_unit(value: object, kind: str) -> float:
    """Read `value` (number or unit string) as a quantity of `kind`, in its plan unit.

    Raises UnitParseError with a message that says what would be valid.
    """
    unit, example = PLAN_UNITS[kind]
    if isinstance(value, bool):
        raise UnitParseError(f"expected {_article(kind)} ({example}), got {value!r}")
    if isinstance(value, (int, float)):
        result = float(value)
    elif isinstance(value, str):
        # a string read before gives pint's value again without pint (drillsim.unit_memo)
        known = unit_memo.memo().get(kind, value)
        if known is not None:
            return known
        if "," in value:  # pint drops the comma: '1,5 m' would be read as 15 m
            raise UnitParseError(
                f"cannot read {value!r} as {_article(kind)}: use a decimal point, not a "
                f"comma; use {example}"
            )
        text = _PER_NUMBER.sub(lambda m: f"/({m.group(1)} {m.group(2)})", value.strip())
        text = _field_spelling(text)
        ureg = registry()
        pint = _pint()
        try:
            quantity = ureg.Quantity(text)
        except Exception as exc:  # pint raises several types for unparsable text
            raise UnitParseError(
                f"cannot read {value!r} as {_article(kind)}: {exc}; use {example}"
            ) from None
        quantity, noticed = _weight_if_mass(quantity, kind, value)
        try:
            if not isinstance(quantity, pint.Quantity):
                result = float(quantity)
            elif quantity.dimensionless and not ureg.Quantity(1, unit).dimensionless:
                # a bare number given as a string, e.g. "0.2": read in the plan unit
                result = float(quantity.to("dimensionless").magnitude)
            else:
                quantity = _through_cycles(quantity, kind, ureg)
                result = float(quantity.to(unit).magnitude) * _PLAN_SCALE.get(kind, 1.0)
        except pint.DimensionalityError:
            raise UnitParseError(
                f"{value!r} has the wrong dimension for {_article(kind)} "
                f"({quantity.dimensionality}); use {example}"
            ) from None
        except OverflowError:  # an integer beyond float range, e.g. '10**400 m'
            raise UnitParseError(f"{value!r} is too large to be a number") from None
    else:
        raise UnitParseError(f"expected {_article(kind)} ({example}), got {value!r}")
    if not math.isfinite(result):
        raise UnitParseError(f"{value!r} is not a finite number")
    if isinstance(value, str) and not noticed:  # a note is shown each time: not kept
        unit_memo.memo().put(kind, value, result)
    return result


def si_factor(unit: str) -> float:
    """Factor that converts a number in `unit` to SI base units (used for field data)."""
    ureg = registry()
    return float(ureg.Quantity(1.0, unit).to_base_units().magnitude)
