"""What every cross-field check of a plan shares: problems with their path and line,
and values read from the raw mapping in their plan unit (best-effort: a value that is
missing, of the wrong type or unreadable is unknown, None).

`drillsim.config.checks` assembles the checks; this is their common base.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from pathlib import Path

from drillsim.paths import resolve_relative

from drillsim.config.yamlpos import PositionMap, join_path, split_path
from drillsim.errors import Problem
from drillsim.units import UnitParseError, to_plan_unit


def fmt(x: float) -> str:
    """A number in a message: six significant digits."""
    return f"{x:.6g}"


def resolve_file(name: str, base_dir: Path | str | None) -> Path:
    """A file named in a plan: relative names resolve against the plan's folder
    (`base_dir`; None: the current folder), by the one rule of `drillsim.paths`."""
    return resolve_relative(name, base_dir)


class CheckerBase:
    """The raw plan mapping, where it came from, and the problems found so far."""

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
