"""The starter plan of `drillsim init`: every field of the schema, written out.

The text is generated from the pydantic models of `schema.py` each time, so it cannot
go stale: a field added there appears here with its default, its unit (from the unit
kind its validator reads, `schema._kind`) and its description. Only the values the
schema cannot supply, those of required fields, come from `STARTER`, a small
horizontal well like `configs/horizontal_well.yaml` (MODEL.md section 9). A required
field added to the schema without a starter value makes `plan_template` fail, and with
it the test that writes, validates and runs both unit systems.

Each line reads `key: value  # unit; where the value comes from`:
- `default X (schema.py Model)`: the schema's default, written out as the value;
- `required, starter value`: no default exists; the value is the starter well's;
- a commented-out key: an optional field whose default is worked out when the plan is
  built (its description says how), or a part of the schema the starter does not use
  (another trajectory form, another component type); remove the `# ` to use it.
`--units field` writes lengths in ft (diameters in in), mud weight in ppg, forces in
klbf and the other drilling quantities in their field units; the comments keep the SI
default, the plan unit a plain number is read in.
"""

from __future__ import annotations

import json
import re
import textwrap
import types
import typing

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from drillsim.config.schema import COMPONENT_TYPES, WellPlan
from drillsim.config.schemainfo import Node, node_for
from drillsim.units import PLAN_UNITS, to_plan_unit

UNIT_SYSTEMS = ("si", "field")

# The values of the required fields (plan units: SI, deg, rpm): a 2870 m horizontal
# well, vertical to 1100 m, built to 90 deg by 1370 m (10 deg/30 m), a 1500 m lateral
# in 8-3/4 in hole; 4-1/2 in drill pipe, HWDP above the kick-off, collars, a PDC bit.
# The components below the top one and the bit (0.3 m, its default) are 2050 m long;
# the top drill pipe is 819 m, a metre short of the surface: drillsim lengthens the
# top component to reach it (params.place_string), so rounding to field units cannot
# make the string longer than the hole.
_PIPE = {"od": 0.1143, "id": 0.09718, "linear_mass": 27.4, "tool_joint_od": 0.15875}
STARTER: dict = {
    "name": "Starter horizontal well (drillsim init)",
    "description": "Written by drillsim init: every field of the plan with its default. "
                   "Replace the well, the string and the operation with yours.",
    "trajectory": {"survey": {"md": [0.0, 1100.0, 1370.0, 2870.0],
                              "inclination": [0.0, 0.0, 90.0, 90.0],
                              "azimuth": [0.0, 0.0, 0.0, 0.0]}},
    "wellbore": [
        {"type": "cased", "bottom_md": 1100.0, "inner_diameter": 0.224409,
         "friction": {"static": 0.24, "kinetic": 0.20}},
        {"type": "open", "bottom_md": 2870.0, "diameter": 0.22225,
         "friction": {"static": 0.30, "kinetic": 0.25}},
    ],
    "string": [
        {"type": "drill_pipe", "length": 819.0, **_PIPE},
        {"type": "hwdp", "length": 280.0, "od": 0.1143, "id": 0.0714, "linear_mass": 62.5},
        {"type": "drill_pipe", "length": 1737.7, **_PIPE},
        {"type": "collar", "length": 32.0, "od": 0.17145, "id": 0.0714, "linear_mass": 150.0},
        {"type": "bit", "diameter": 0.22225},
    ],
    "operation": {"mode": "rotating_off_bottom"},
}

# field units by unit kind (a kind not listed keeps its SI plan unit)
FIELD_UNITS = {
    "length": "ft",
    "dogleg": "deg/100ft",
    "linear_mass": "lb/ft",
    "mass": "lb",
    "density": "ppg",
    "viscosity": "cP",
    "pressure": "psi",
    "force": "klbf",
    "torque": "ft*lbf",
    "speed": "ft/min",
    "flow_rate": "gpm",
    "power": "hp",
    "displacement_per_rev": "gal",
    "frequency_per_flow": "Hz/gpm",
}
# lengths that are diameters (or small) read in inches in field units
INCH_FIELDS = {"od", "id", "tool_joint_od", "diameter", "inner_diameter", "blade_diameter",
               "undulation_amplitude", "wear_flat_length", "asperity_deflection"}
# the steel's density reads better in lb/ft3 than in ppg
FIELD_UNIT_OF = {("Material", "density"): "lb/ft3", ("_Tubular", "density"): "lb/ft3"}
# the plan unit of each kind as the comments write it
_SI_TEXT = {"dogleg": "deg/30m"}

_MODEL_REF = re.compile(r"MODEL\.md(?: section)? \d+(?:\.\d+)*")


class TemplateError(ValueError):
    """The schema has a field the template cannot write (no starter value for a
    required field): a bug to fix in STARTER."""


# --------------------------------------------------------------------------- the schema
def unit_kind(annotation: object, metadata: list | tuple = ()) -> str | None:
    """The unit kind a field's validator reads (`schema._kind`), or None (no unit).
    pydantic moves the Annotated metadata of a plain field into FieldInfo.metadata; an
    Optional field keeps it inside its annotation."""
    for item in metadata:
        kind = getattr(getattr(item, "func", None), "unit_kind", None)
        if kind is not None:
            return kind
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        base, *meta = typing.get_args(annotation)
        return unit_kind(base, meta)
    if origin in (typing.Union, types.UnionType, list):
        for arg in typing.get_args(annotation):
            kind = unit_kind(arg)
            if kind is not None:
                return kind
    return None


def _choices(annotation: object) -> tuple[str, ...]:
    if typing.get_origin(annotation) is typing.Literal:
        return tuple(str(v) for v in typing.get_args(annotation))
    if typing.get_origin(annotation) in (typing.Union, types.UnionType, typing.Annotated):
        for arg in typing.get_args(annotation):
            found = _choices(arg)
            if found:
                return found
    return ()


def _owner(model: type[BaseModel], name: str) -> str:
    """The class that declares field `name` (a component's tubular fields: _Tubular)."""
    for cls in model.__mro__:
        if name in getattr(cls, "__annotations__", {}):
            return cls.__name__
    return model.__name__


def _model_reference(model: type[BaseModel]) -> str:
    found = _MODEL_REF.search(model.__doc__ or "")
    return f", {found.group(0)}" if found else ""


# --------------------------------------------------------------------------- values
class _Units:
    def __init__(self, system: str):
        if system not in UNIT_SYSTEMS:
            raise ValueError(f"units must be one of {', '.join(UNIT_SYSTEMS)}, got {system!r}")
        self.system = system

    def field_unit(self, kind: str | None, owner: str, name: str) -> str | None:
        if self.system != "field" or kind is None:
            return None
        if (owner, name) in FIELD_UNIT_OF:
            return FIELD_UNIT_OF[(owner, name)]
        if kind == "length" and name in INCH_FIELDS:
            return "in"
        return FIELD_UNITS.get(kind)

    @staticmethod
    def si_text(kind: str | None) -> str:
        if kind is None:
            return ""
        return _SI_TEXT.get(kind, PLAN_UNITS[kind][0].replace(" ", "").replace("**", "^"))

    def write(self, value: object, kind: str | None, unit: str | None) -> str:
        """One YAML scalar (or flow list) in the plan unit, or as a field-unit string."""
        if isinstance(value, list):
            return "[" + ", ".join(self.write(v, kind, unit) for v in value) + "]"
        if isinstance(value, bool):
            return "true" if value else "false"
        if isinstance(value, str):
            return json.dumps(value)
        if unit is None or not isinstance(value, (int, float)):
            return _number(value)
        # value [unit] = value [plan unit] / (plan units per unit), read as the plan reads
        per_unit = to_plan_unit(f"1 {unit}", kind)
        return json.dumps(f"{_number(float(value) / per_unit, 7)} {unit}")


def _number(value: object, digits: int = 17) -> str:
    """A number YAML reads back as the same number (to `digits` significant digits):
    the shortest form, in exponent form from 1e6 up and below 1e-3, and a float always
    with a '.' before its exponent (PyYAML reads '1e-06' as a string)."""
    if isinstance(value, int):
        return str(value)
    x = float(value)
    for precision in range(1, digits + 1):  # the fewest digits that give x back
        text = f"{x:.{precision - 1}e}"
        if float(text) == x or precision == digits:
            break
    mantissa, exponent = text.split("e")
    power = int(exponent)
    if x != 0 and (abs(x) >= 1e6 or abs(x) < 1e-3):
        if "." not in mantissa:
            mantissa += ".0"
        return f"{mantissa}e{power:+03d}"
    fixed = f"{float(text):.{max(precision - 1 - power, 1)}f}" if power < precision \
        else f"{float(text):.1f}"
    return fixed


# --------------------------------------------------------------------------- writing
_MISSING = object()


class _Writer:
    def __init__(self, units: _Units):
        self.units = units
        self.lines: list[str] = []
        self.key_lines: list[int] = []  # indices of the lines that hold a key

    def emit(self, indent: int, text: str, commented: bool, note: str = "") -> None:
        pad = " " * indent
        body = f"{pad}# {text}" if commented else f"{pad}{text}"
        self.key_lines.append(len(self.lines))
        self.lines.append(f"{body:<40} # {note}" if note else body)

    def describe(self, indent: int, info) -> None:
        if info.description:
            pad = " " * indent + "# "
            self.lines += textwrap.wrap(info.description, 88, initial_indent=pad,
                                        subsequent_indent=pad)

    def model(self, model: type[BaseModel], given: dict, indent: int, commented: bool,
              path: str) -> None:
        names = list(model.model_fields)
        if "type" in names:  # a list item's type first: it says what the item is
            names.remove("type")
            names.insert(0, "type")
        for name in names:
            self.field(model, name, given, indent, commented, f"{path}.{name}".lstrip("."))

    def field(self, model: type[BaseModel], name: str, given: dict, indent: int,
              commented: bool, path: str) -> None:
        info = model.model_fields[name]
        node = node_for(info.annotation)
        owner = _owner(model, name)
        default = info.default if info.default is not PydanticUndefined else _MISSING
        if info.default_factory is not None:
            default = info.default_factory()
        value = given.get(name, default)
        if isinstance(value, BaseModel):
            value = value.model_dump()
        self.describe(indent, info)
        if node.kind in ("model", "union") or (
                node.kind == "list" and node.item.kind in ("model", "union")):
            self.block(model, name, node, value, indent, commented, path)
            return
        kind = unit_kind(info.annotation, info.metadata)
        unit = self.units.field_unit(kind, owner, name)
        starter = name in given and given[name] is not None and not commented
        note = self.note(model, name, info, kind, starter, default)
        if value is _MISSING or value is None:
            if info.is_required() and not commented:
                raise TemplateError(f"{path}: required, and STARTER has no value for it")
            self.emit(indent, f"{name}:", True, note)
            return
        if isinstance(value, dict):  # a mapping field (operation.replay.columns)
            text = ", ".join(f"{k}: {v}" for k, v in value.items())
            self.emit(indent, f"{name}: {{{text}}}", commented, note)
            return
        self.emit(indent, f"{name}: {self.units.write(value, kind, unit)}", commented, note)

    def note(self, model, name, info, kind, starter: bool, default) -> str:
        si = self.units.si_text(kind)
        parts = [si] if si else []
        choices = _choices(info.annotation)
        if len(choices) > 1:
            parts.append(" | ".join(choices))
        source = f"schema.py {_owner(model, name)}{_model_reference(model)}"
        if info.is_required():
            parts.append("required" + (", starter value" if starter else ""))
        elif default is _MISSING or default is None:
            parts.append("optional" + (", starter value" if starter else ""))
        elif isinstance(default, (bool, int, float, str)):
            shown = self.units.write(default, kind, None)
            shown = shown.strip('"') if shown != '""' else shown
            parts.append(f"default {shown}{' ' + si if si else ''} ({source})")
        return "; ".join(parts)

    def block(self, model, name, node: Node, value, indent: int, commented: bool,
              path: str) -> None:
        """A nested model, or a list of models (each item a block)."""
        active = not commented and value is not _MISSING and value is not None
        self.emit(indent, f"{name}:", not active, "" if active else "optional")
        if node.kind == "list":
            items = value if active else [None]
            for k, item in enumerate(items):
                self.item(node.item, item or {}, indent + 2, not active, f"{path}.{k}")
            if active and node.item.kind == "union":
                self.catalogue(node.item, items, indent + 2, path)
            return
        sub = node.member_for(value) if node.kind == "union" else node.model
        self.model(sub, value if active else {}, indent + 2, not active, path)

    def item(self, node: Node, given: dict, indent: int, commented: bool, path: str) -> None:
        model = node.member_for(given) or node.models()[0]
        start = len(self.key_lines)
        self.model(model, given, indent + 2, commented, path)
        # the first key of the item carries the "- " of the list entry
        k = self.key_lines[start]
        text = self.lines[k][indent + 2:]
        self.lines[k] = " " * indent + ("# - " + text[2:] if commented else "- " + text)

    def catalogue(self, node: Node, items: list, indent: int, path: str) -> None:
        """The component types the starter string does not use, commented out."""
        used = {item.get("type") for item in items}
        for tag in COMPONENT_TYPES:
            if tag in used:
                continue
            self.lines.append(" " * indent + f"# another component type: {tag} "
                              "(insert it above the bit)")
            self.item(node, {"type": tag}, indent, True, f"{path}.{tag}")


def plan_template(units: str = "si") -> str:
    """The starter plan as YAML text: every field of `WellPlan`, its default, unit and
    source; `units` 'si' (plain numbers in plan units) or 'field' (ft, in, ppg, klbf)."""
    system = _Units(units)
    writer = _Writer(system)
    writer.model(WellPlan, STARTER, 0, False, "")
    head = [
        "# drillsim well plan written by `drillsim init"
        + (" --units field`" if units == "field" else "`") + ".",
        "# Every field of the schema with its default: `key: value  # unit; source`.",
        "# Plain numbers are read in the unit of the comment (SI, deg, rpm); any value",
        "# may carry its own unit ('4.5 in', '9.6 ppg', '13.5 klbf', '400 gpm').",
        "# A commented-out key is optional: its default is worked out from the plan",
        "# (the line above says how); remove the '# ' to give a value.",
        "# Check it with `drillsim validate PLAN` and run it with `drillsim run PLAN`.",
        "",
    ]
    return "\n".join(head + writer.lines) + "\n"
