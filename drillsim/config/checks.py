"""Cross-field checks of a well plan: what one field alone cannot tell.

`cross_checks` works on the raw mapping (as loaded from YAML, after overrides) as well
as on a validated `WellPlan`. On the raw mapping it is best-effort: a value that is
missing, of the wrong type, or not readable in its unit is treated as unknown, and the
checks that need it are skipped. It never raises for a bad plan; pydantic reports those
values. Defaults (bit length, stabilizer length, bit depth) come from the schema.

Every problem has the dotted YAML path of the value to change, and its line when a
position map is given. The trajectory checks are in `trajectory_checks`, the shared
helpers in `checker_base`.
"""

from __future__ import annotations

from collections.abc import Collection
from pathlib import Path

from pydantic import BaseModel

from drillsim.config import schema
from drillsim.config.checker_base import fmt as _fmt
from drillsim.config.checker_base import resolve_file
from drillsim.config.trajectory_checks import SECTION_KINDS, TRAJECTORY_SOURCES, TrajectoryChecks
from drillsim.config.yamlpos import PositionMap
from drillsim.errors import Problem

__all__ = ["COMPONENT_MODELS", "SECTION_KINDS", "TRAJECTORY_SOURCES", "cross_checks",
           "resolve_file"]

# the component model of each `type`, for defaults
COMPONENT_MODELS: dict[str, type[BaseModel]] = {
    "drill_pipe": schema.DrillPipe,
    "hwdp": schema.HWDP,
    "collar": schema.Collar,
    "stabilizer": schema.Stabilizer,
    "agitator": schema.Agitator,
    "shock_tool": schema.ShockTool,
    "mud_motor": schema.MudMotor,
    "bit": schema.Bit,
}

# depths are compared with this slack, m (sections are summed in floating point)
DEPTH_TOLERANCE = 1e-6
# a full-gauge bit or blade may exceed the hole by this much, m: the rounding of a size
# quoted in mm to one decimal (8-3/4 in = 222.25 mm is often written 222.3 mm)
GAUGE_TOLERANCE = 1e-4


def _default(model: type[BaseModel] | None, name: str) -> object:
    """The schema default of `model.name`, or None when it is required or unknown."""
    if model is None:
        return None
    info = model.model_fields.get(name)
    if info is None or info.is_required():
        return None
    return info.get_default(call_default_factory=True)


class _Checker(TrajectoryChecks):
    """Every cross-field check: trajectory (TrajectoryChecks), wellbore, string."""

    # ------------------------------------------------------------------ wellbore
    def wellbore(self) -> list[tuple[int, str, float, float, float | None]]:
        """Checks the wellbore; returns its sections as (index, type, top md, bottom md,
        diameter) when every bottom_md is known and increasing, else []."""
        sections = self.data.get("wellbore")
        if not isinstance(sections, list):
            return []
        out = []
        ordered = True
        previous: tuple[int, float] | None = None
        for i, sec in enumerate(sections):
            where = ("wellbore", i)
            if not isinstance(sec, dict):
                ordered = False
                continue
            kind = sec.get("type")
            bottom = self.num(sec, "bottom_md", where, "length")
            if bottom is None:
                ordered = False
            elif previous is not None and not bottom > previous[1]:
                self.add(
                    where + ("bottom_md",),
                    f"bottom_md must increase strictly from top to bottom: "
                    f"{_fmt(bottom)} m is not below wellbore.{previous[0]}'s "
                    f"{_fmt(previous[1])} m",
                )
                ordered = False
            if bottom is not None:
                previous = (i, bottom)
            inner = self.num(sec, "inner_diameter", where, "length")
            diameter = self.num(sec, "diameter", where, "length")
            hole: float | None = None
            if kind == "cased":
                if not (self.present(sec, "inner_diameter") or self.present(sec, "diameter")):
                    self.add(where, "a cased section needs inner_diameter (the casing ID)")
                elif inner is not None and diameter is not None and abs(inner - diameter) > 1e-12:
                    self.add(
                        where + ("diameter",),
                        f"give inner_diameter or diameter, not both with different values "
                        f"({_fmt(inner)} m and {_fmt(diameter)} m)",
                    )
                hole = inner if inner is not None else diameter
            elif kind == "open":
                if not self.present(sec, "diameter"):
                    hint = (
                        "; inner_diameter is for cased sections"
                        if self.present(sec, "inner_diameter")
                        else ""
                    )
                    self.add(where, f"an open section needs diameter (the hole diameter){hint}")
                hole = diameter
            else:
                hole = inner if inner is not None else diameter
            friction = sec.get("friction")
            if isinstance(friction, dict):
                fw = where + ("friction",)
                mu_s = self.num(friction, "static", fw)
                mu_k = self.num(friction, "kinetic", fw)
                if mu_s is not None and mu_k is not None and mu_s < mu_k:
                    self.add(
                        fw + ("static",),
                        f"static friction {_fmt(mu_s)} is below kinetic friction "
                        f"{_fmt(mu_k)}; static must be >= kinetic",
                    )
            if bottom is not None:
                out.append((i, kind, bottom, hole))
        if not ordered or not out:
            return []
        result = []
        top = 0.0
        for i, kind, bottom, hole in out:
            result.append((i, kind, top, bottom, hole))
            top = bottom
        return result

    def hole_depth(self) -> tuple[float | None, int | None]:
        sections = self.data.get("wellbore")
        if not isinstance(sections, list) or not sections:
            return None, None
        last = len(sections) - 1
        return self.num(sections[last], "bottom_md", ("wellbore", last), "length"), last

    # ------------------------------------------------------------------ string
    def string(self, hole: list, depth: float | None, depth_index: int | None) -> None:
        items = self.data.get("string")
        if not isinstance(items, list) or not items:
            return
        # a type that is not text (a list, a mapping) is unknown here; pydantic reports it
        types = [item.get("type") if isinstance(item, dict)
                 and isinstance(item.get("type"), str) else None for item in items]
        n = len(items)
        bits = [i for i, t in enumerate(types) if t == "bit"]
        if not bits:
            self.add(("string",), "the string has no bit; its last component must be a bit")
        if len(bits) > 1:
            self.add(
                ("string",),
                "exactly one bit allowed, found "
                f"{len(bits)} (" + ", ".join(f"string.{i}" for i in bits) + ")",
            )
        for b in bits:
            if b != n - 1:
                self.add(
                    ("string", b, "type"),
                    f"the bit must be the last component of the string; string.{b} has "
                    f"{n - 1 - b} component(s) below it",
                )
        motors = [i for i, t in enumerate(types) if t == "mud_motor"]
        for m in motors[1:]:
            self.add(
                ("string", m, "type"),
                f"at most one mud_motor allowed; string.{motors[0]} is already one",
            )
        for m in motors[:1]:
            below = types[m + 1] if m + 1 < n else None
            if below != "bit":
                what = f"a {below}" if below else "nothing"
                self.add(
                    ("string", m, "type"),
                    f"the mud_motor must be directly above the bit (its rotor drives the "
                    f"bit); {what} is below it",
                )

        lengths: list[float | None] = []
        for i, item in enumerate(items):
            where = ("string", i)
            if not isinstance(item, dict):
                lengths.append(None)
                continue
            model = COMPONENT_MODELS.get(types[i])
            lengths.append(self.num(item, "length", where, "length", _default(model, "length")))
            if types[i] == "bit":
                continue
            od = self.num(item, "od", where, "length")
            bore = self.num(item, "id", where, "length")
            joint = self.num(item, "tool_joint_od", where, "length")
            if od is not None and bore is not None and not bore < od:
                self.add(where + ("id",), f"id {_fmt(bore)} m must be smaller than od {_fmt(od)} m")
            if od is not None and joint is not None and joint < od:
                self.add(
                    where + ("tool_joint_od",),
                    f"tool_joint_od {_fmt(joint)} m must be >= od {_fmt(od)} m",
                )
            if types[i] == "stabilizer":
                blade = self.num(item, "blade_diameter", where, "length")
                if od is not None and blade is not None and blade < od:
                    self.add(
                        where + ("blade_diameter",),
                        f"blade_diameter {_fmt(blade)} m must be >= od {_fmt(od)} m",
                    )
            if types[i] == "agitator":
                table = item.get("force_table")
                if isinstance(table, str) and self.known(where + ("force_table",)):
                    path = resolve_file(table, self.base_dir)
                    if not path.is_file():
                        self.add(
                            where + ("force_table",),
                            f"force table not found: {path} (a relative path is read "
                            f"from the plan's folder {self.base_dir})",
                        )

        if depth is None:
            return
        depth_path = f"wellbore.{depth_index}.bottom_md"
        if all(v is not None for v in lengths):
            total = sum(lengths)
            if total > depth + DEPTH_TOLERANCE:
                self.add(
                    ("string",),
                    f"string longer than the hole: the components add up to "
                    f"{_fmt(total)} m (bit included), the hole depth is {_fmt(depth)} m "
                    f"({depth_path}); shorten string.0 by {_fmt(total - depth)} m",
                )
        operation = self.data.get("operation")
        given = self.present(operation, "bit_depth")
        bit_depth = self.num(operation, "bit_depth", ("operation",), "length") if given else depth
        if bit_depth is None:
            return
        if bit_depth > depth + DEPTH_TOLERANCE:
            self.add(
                ("operation", "bit_depth"),
                f"bit_depth {_fmt(bit_depth)} m is below the hole depth {_fmt(depth)} m "
                f"({depth_path})",
            )
            return
        if given and n > 1 and all(v is not None for v in lengths[1:]):
            below_top = sum(lengths[1:])
            if below_top > bit_depth + DEPTH_TOLERANCE:
                self.add(
                    ("operation", "bit_depth"),
                    f"with the bit at {_fmt(bit_depth)} m the components below string.0 "
                    f"({_fmt(below_top)} m long) would stick out above the surface; "
                    "only the top component may reach past it",
                )
        if hole:
            self.fit(items, types, lengths, hole, bit_depth)

    def fit(self, items: list, types: list, lengths: list, hole: list, bit_depth: float) -> None:
        """Every component must pass through every wellbore section it overlaps, with the
        bit at `bit_depth` and the components stacked above it."""
        bottom = bit_depth
        for i in range(len(items) - 1, -1, -1):
            length = lengths[i]
            if length is None or bottom <= 0:
                break
            top = bottom - length
            item = items[i]
            where = ("string", i)
            span = (max(top, 0.0), bottom)
            bottom = top
            # (key, value, full gauge allowed)
            if types[i] == "bit":
                sizes = [("diameter", self.num(item, "diameter", where, "length"), True)]
            else:
                sizes = [
                    ("od", self.num(item, "od", where, "length"), False),
                    ("tool_joint_od", self.num(item, "tool_joint_od", where, "length"), False),
                ]
                if types[i] == "stabilizer":
                    sizes.append(
                        ("blade_diameter", self.num(item, "blade_diameter", where, "length"), True)
                    )
            overlapped = [
                (j, kind, t, b, d)
                for j, kind, t, b, d in hole
                if d is not None and t < span[1] and b > span[0]
            ]
            if not overlapped:
                continue
            j, kind, sec_top, sec_bottom, hole_d = min(overlapped, key=lambda s: s[4])
            for key, size, gauge in sizes:
                if size is None:
                    continue
                too_big = size > hole_d + GAUGE_TOLERANCE if gauge else size >= hole_d
                if not too_big:
                    continue
                bound = "larger than" if gauge else "smaller than"
                self.add(
                    where + (key,),
                    f"{types[i] or 'component'} {key} {_fmt(size)} m does not fit in "
                    f"wellbore.{j} ({kind or 'section'}, diameter {_fmt(hole_d)} m, md "
                    f"{_fmt(sec_top)}-{_fmt(sec_bottom)} m), where it sits at md "
                    f"{_fmt(span[0])}-{_fmt(span[1])} m with the bit at "
                    f"{_fmt(bit_depth)} m; it must {'not be ' if gauge else 'be '}"
                    f"{bound} the hole",
                )

    # ------------------------------------------------------------------ all
    def run(self) -> list[Problem]:
        end = self.trajectory()
        hole = self.wellbore()
        depth, depth_index = self.hole_depth()
        if end is not None and depth is not None and end + DEPTH_TOLERANCE < depth:
            traj = self.data.get("trajectory", {})
            if traj.get("survey") is not None:
                md = traj["survey"].get("md")
                where: tuple = ("trajectory", "survey", "md", len(md) - 1)
            elif traj.get("survey_file") is not None:
                where = ("trajectory", "survey_file")
            else:
                where = ("trajectory", "sections")
            self.add(
                where,
                f"the trajectory ends at md {_fmt(end)} m, short of the hole depth "
                f"{_fmt(depth)} m (wellbore.{depth_index}.bottom_md); it must reach it",
            )
        self.string(hole, depth, depth_index)
        return self.problems


def cross_checks(
    data_or_plan: dict | schema.WellPlan,
    base_dir: Path | str,
    positions: PositionMap | None = None,
    invalid_paths: Collection[str] = (),
) -> list[Problem]:
    """Every cross-field problem of a plan, each with its path (and line, given
    `positions`).

    `data_or_plan` is the raw mapping (values may still be unit strings) or a validated
    WellPlan. `base_dir` is the plan's folder, for relative file names. Values at
    `invalid_paths` (already reported by validation) are treated as unknown, so a bad
    value is not reported twice.
    """
    if isinstance(data_or_plan, schema.WellPlan):
        data = data_or_plan.model_dump()
    elif isinstance(data_or_plan, dict):
        data = data_or_plan
    else:
        return []
    return _Checker(data, Path(base_dir), positions, invalid_paths).run()
