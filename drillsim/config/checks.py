"""Cross-field checks of a well plan: what one field alone cannot tell.

`cross_checks` works on the raw mapping (as loaded from YAML, after overrides) as well
as on a validated `WellPlan`. On the raw mapping it is best-effort: a value that is
missing, of the wrong type, or not readable in its unit is treated as unknown, and the
checks that need it are skipped. It never raises for a bad plan; pydantic reports those
values. Defaults (bit length, stabilizer length, bit depth) come from the schema.

Every problem has the dotted YAML path of the value to change, and its line when a
position map is given.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from pathlib import Path

from pydantic import BaseModel

from drillsim.config import schema
from drillsim.config.yamlpos import PositionMap, join_path, split_path
from drillsim.errors import Problem
from drillsim.units import UnitParseError, to_plan_unit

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
SECTION_KINDS = ("vertical", "hold", "build", "turn")
TRAJECTORY_SOURCES = ("survey", "survey_file", "sections")

# depths are compared with this slack, m (sections are summed in floating point)
DEPTH_TOLERANCE = 1e-6
# a full-gauge bit or blade may exceed the hole by this much, m: the rounding of a size
# quoted in mm to one decimal (8-3/4 in = 222.25 mm is often written 222.3 mm)
GAUGE_TOLERANCE = 1e-4


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _default(model: type[BaseModel] | None, name: str) -> object:
    """The schema default of `model.name`, or None when it is required or unknown."""
    if model is None:
        return None
    info = model.model_fields.get(name)
    if info is None or info.is_required():
        return None
    return info.get_default(call_default_factory=True)


def resolve_file(name: str, base_dir: Path | str | None) -> Path:
    """A file named in a plan: relative names resolve against the plan's folder
    (`base_dir`; None: the current folder)."""
    path = Path(name).expanduser()
    return path if path.is_absolute() or base_dir is None else Path(base_dir) / path


class _Checker:
    def __init__(
        self,
        data: dict,
        base_dir: Path,
        positions: PositionMap | None,
        invalid_paths: Collection[str],
    ):
        self.data = data
        self.base_dir = Path(base_dir)
        self.positions = positions
        self.invalid = {join_path(split_path(p)) for p in invalid_paths}
        self.problems: list[Problem] = []

    # ------------------------------------------------------------------ helpers
    def add(self, path: tuple | str, message: str) -> None:
        dotted = path if isinstance(path, str) else join_path(path)
        line = column = None
        if self.positions is not None:
            found = self.positions.locate(dotted)
            if found is not None:
                line, column = found
        self.problems.append(Problem(path=dotted, message=message, line=line, column=column))

    def known(self, path: tuple) -> bool:
        return join_path(path) not in self.invalid

    def num(
        self,
        mapping: object,
        key: str | int,
        path: tuple,
        kind: str | None = None,
        default: object = None,
    ) -> float | None:
        """The value at `mapping[key]` in its plan unit, or None when it is unknown."""
        value = None
        if isinstance(mapping, dict):
            value = mapping.get(key)
        elif isinstance(mapping, list) and isinstance(key, int) and 0 <= key < len(mapping):
            value = mapping[key]
        if value is None:
            value = default
        if value is None or isinstance(value, bool) or not self.known(path + (key,)):
            return None
        if kind is None:  # a plain number (friction factor ...)
            try:
                result = float(value)
            except (TypeError, ValueError):
                return None
            return result if math.isfinite(result) else None
        try:
            return to_plan_unit(value, kind)
        except (UnitParseError, KeyError, TypeError, ValueError):
            return None

    @staticmethod
    def present(mapping: object, key: str) -> bool:
        return isinstance(mapping, dict) and mapping.get(key) is not None

    # ------------------------------------------------------------------ trajectory
    def trajectory(self) -> float | None:
        """Checks the trajectory; returns its end md, m, when it can be known."""
        traj = self.data.get("trajectory")
        if not isinstance(traj, dict):
            return None
        given = [k for k in TRAJECTORY_SOURCES if traj.get(k) is not None]
        if len(given) != 1:
            found = " and ".join(given) if given else "none"
            self.add(
                ("trajectory",), f"give exactly one of survey, survey_file, sections; found {found}"
            )
        end: list[float | None] = []
        if "survey" in given:
            end.append(self.survey(traj["survey"]))
        if "survey_file" in given:
            end.append(self.survey_file(traj["survey_file"]))
        if "sections" in given:
            end.append(self.sections(traj["sections"]))
        return end[0] if len(end) == 1 else None

    def stations(self, md: list, inc: list, azi: list, where: tuple, file: bool) -> None:
        """Station checks shared by an inline survey and a survey file."""

        def at(name: str, i: int) -> tuple:
            return where if file else where + (name, i)

        prefix = "survey file: " if file else ""
        if len(md) < 2:
            self.add(
                where if file else where + ("md",),
                f"{prefix}a survey needs at least 2 stations, got {len(md)}",
            )
        mds = [
            self.num(md, i, where + ("md",), "length") if not file else float(md[i])
            for i in range(len(md))
        ]
        if mds and mds[0] is not None and mds[0] < 0:
            self.add(at("md", 0), f"{prefix}the first md must be >= 0, got {_fmt(mds[0])} m")
        for i in range(1, len(mds)):
            a, b = mds[i - 1], mds[i]
            if a is not None and b is not None and not b > a:
                self.add(
                    at("md", i),
                    f"{prefix}md must increase strictly from station to station: station "
                    f"{i} has md {_fmt(b)} m after {_fmt(a)} m",
                )
        for name, values, low, high in (
            ("inclination", inc, 0.0, 180.0),
            ("azimuth", azi, 0.0, 360.0),
        ):
            for i in range(len(values)):
                v = float(values[i]) if file else self.num(values, i, where + (name,), "angle")
                if v is not None and not low <= v <= high:
                    self.add(
                        at(name, i),
                        f"{prefix}{name} must be within [{_fmt(low)}, {_fmt(high)}] deg; "
                        f"station {i} has {_fmt(v)} deg",
                    )

    def survey(self, survey: object) -> float | None:
        where = ("trajectory", "survey")
        if not isinstance(survey, dict):
            return None
        md, inc, azi = (survey.get(k) for k in ("md", "inclination", "azimuth"))
        if not all(isinstance(v, list) for v in (md, inc, azi)):
            return None
        for name, values in (("inclination", inc), ("azimuth", azi)):
            if len(values) != len(md):
                self.add(
                    where + (name,),
                    f"{name} has {len(values)} value(s) but md has {len(md)}; md, "
                    "inclination and azimuth need one value per station",
                )
        before = len(self.problems)
        self.stations(md, inc, azi, where, file=False)
        if len(self.problems) > before or not md:
            return None  # the end of a broken survey means little: no reach check
        return self.num(md, len(md) - 1, where + ("md",), "length")

    def survey_file(self, name: object) -> float | None:
        where = ("trajectory", "survey_file")
        if not isinstance(name, str) or not self.known(where):
            return None
        path = resolve_file(name, self.base_dir)
        if not path.exists():
            self.add(
                where,
                f"survey file not found: {path} (a relative path is read from "
                f"the plan's folder {self.base_dir})",
            )
            return None
        if not path.is_file():
            self.add(where, f"survey file {path} is not a file")
            return None
        try:
            from drillsim.trajectory import read_survey_csv
        except ImportError as exc:
            # the reader is not written yet: check that the file exists, nothing more
            missing = getattr(exc, "name", None) == "drillsim.trajectory" or (
                "read_survey_csv" in str(exc)
            )
            if missing:
                return None
            raise
        try:
            md, inc, azi = read_survey_csv(path)
        except (ValueError, OSError) as exc:
            self.add(where, f"cannot read survey file {path}: {exc}")
            return None
        md, inc, azi = list(md), list(inc), list(azi)
        before = len(self.problems)
        self.stations(md, inc, azi, where, file=True)
        if len(self.problems) > before or not md:
            return None
        return float(md[-1])

    def sections(self, sections: object) -> float | None:
        """Checks the vertical/hold/build/turn list; returns its total length, m."""
        if not isinstance(sections, list):
            return None
        if not sections:
            self.add(("trajectory", "sections"), "sections is empty; give at least one section")
            return None
        total: float | None = 0.0
        inc, azi = 0.0, 0.0  # deg, at the top of the current section
        for i, section in enumerate(sections):
            where = ("trajectory", "sections", i)
            if not isinstance(section, dict):
                total = None
                continue
            kinds = [k for k in SECTION_KINDS if section.get(k) is not None]
            if len(kinds) != 1:
                found = " and ".join(kinds) if kinds else "none"
                self.add(
                    where,
                    f"each section needs exactly one of vertical, hold, build, turn; found {found}",
                )
                total = None
                continue
            kind = kinds[0]
            length: float | None = None
            if kind in ("vertical", "hold"):
                length = self.num(section, kind, where, "length")
                if kind == "vertical":
                    inc = 0.0
            elif kind == "build":
                length, inc, azi = self.build(section["build"], where + ("build",), inc, azi)
            else:
                length, azi = self.turn(section["turn"], where + ("turn",), azi)
            if total is not None and length is not None:
                total += length
            else:
                total = None
        return total

    def _rate_and_end(
        self, spec: dict, where: tuple, target: str, kind: str
    ) -> tuple[float | None, float | None, float | None]:
        """Common part of build and turn: (rate, target value, given length)."""
        rate = self.num(spec, "rate", where, "dogleg")
        if rate is not None and rate == 0:
            self.add(where + ("rate",), f"a {kind} rate must be nonzero (deg/30 m)")
            rate = None
        has_target = self.present(spec, target)
        has_length = self.present(spec, "length")
        if has_target == has_length:
            found = "both" if has_target else "neither"
            self.add(where, f"a {kind} needs exactly one of {target} or length; found {found}")
            return rate, None, None
        goal = self.num(spec, target, where, "angle") if has_target else None
        length = self.num(spec, "length", where, "length") if has_length else None
        return rate, goal, length

    def build(self, spec: object, where: tuple, inc: float, azi: float):
        if not isinstance(spec, dict):
            return None, inc, azi
        rate, goal, length = self._rate_and_end(spec, where, "to_inclination", "build")
        plane = self.num(spec, "azimuth", where, "angle")
        if plane is not None:
            if not 0 <= plane <= 360:
                self.add(
                    where + ("azimuth",),
                    f"azimuth must be within [0, 360] deg, got {_fmt(plane)} deg",
                )
            azi = plane
        if goal is not None:
            if not 0 <= goal <= 180:
                self.add(
                    where + ("to_inclination",),
                    f"to_inclination must be within [0, 180] deg, got {_fmt(goal)} deg",
                )
                return None, goal, azi
            if rate is None:
                return None, goal, azi
            change = goal - inc
            if change * rate < 0:
                way = "drops" if rate < 0 else "builds"
                self.add(
                    where + ("rate",),
                    f"rate {_fmt(rate)} deg/30 m {way}, but to_inclination {_fmt(goal)} "
                    f"deg is {'above' if change > 0 else 'below'} the inclination at the "
                    f"start of this section ({_fmt(inc)} deg); it would never be reached",
                )
                return None, goal, azi
            return abs(change) / abs(rate) * 30.0, goal, azi
        if length is not None and rate is not None:
            end = inc + rate * length / 30.0
            if not 0 <= end <= 180:
                self.add(
                    where + ("length",),
                    f"this build ends at inclination {_fmt(end)} deg, outside [0, 180] deg "
                    f"(start {_fmt(inc)} deg, rate {_fmt(rate)} deg/30 m, length "
                    f"{_fmt(length)} m)",
                )
            return length, min(max(end, 0.0), 180.0), azi
        return length, inc, azi

    def turn(self, spec: object, where: tuple, azi: float):
        if not isinstance(spec, dict):
            return None, azi
        rate, goal, length = self._rate_and_end(spec, where, "to_azimuth", "turn")
        if goal is not None:
            if not 0 <= goal <= 360:
                self.add(
                    where + ("to_azimuth",),
                    f"to_azimuth must be within [0, 360] deg, got {_fmt(goal)} deg",
                )
                return None, azi
            if rate is None:
                return None, goal
            # the turn goes the way the rate says, wrapping through north
            change = (goal - azi) % 360.0 if rate > 0 else (azi - goal) % 360.0
            return change / abs(rate) * 30.0, goal
        if length is not None and rate is not None:
            return length, (azi + rate * length / 30.0) % 360.0
        return length, azi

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
