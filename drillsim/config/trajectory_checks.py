"""Cross-field checks of the trajectory: one source, survey stations (inline or from a
file), and vertical/hold/build/turn sections whose targets can be reached.

Each check returns what the later checks need (the trajectory's end md) when it can be
known; see `drillsim.config.checks` for the whole set.
"""

from __future__ import annotations

from drillsim.config.checker_base import CheckerBase, resolve_file
from drillsim.config.checker_base import fmt as _fmt

SECTION_KINDS = ("vertical", "hold", "build", "turn")
TRAJECTORY_SOURCES = ("survey", "survey_file", "sections")


class TrajectoryChecks(CheckerBase):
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
