"""Study files: a base well plan and the overrides of every case (see drillsim.sweep).

`load_study` reads and checks the file, reporting every problem with its line, and
expands the grid and the explicit cases into named cases.
"""

from __future__ import annotations

import difflib
import itertools
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

from drillsim.errors import ConfigError, Problem
from drillsim.paths import resolve_relative
from drillsim.sweep.naming import canonical_json, case_names

STUDY_KEYS = ("description", "base", "grid", "cases", "output", "initial_state",
              "base_spin_up")


@dataclass(frozen=True)
class Case:
    """One case of a study: its file-safe name and its overrides by plan path."""

    name: str
    overrides: dict[str, object]

    def override_strings(self) -> list[str]:
        """``PATH=VALUE`` strings for `load_plan` (values as JSON, which YAML reads back)."""
        return [f"{k}={override_text(v)}" for k, v in self.overrides.items()]


@dataclass
class Study:
    path: Path  # the study file, absolute
    base: Path  # the base well plan, absolute
    cases: list[Case]
    output: Path  # the folder of the case files and the summary, absolute
    description: str = ""
    columns: list[str] = field(default_factory=list)  # override paths, in study order
    positions: object = field(default=None, repr=False)  # PositionMap of the study file
    grid_keys: list[str] = field(default_factory=list)
    source: str = ""  # the study file as named (error messages)
    case_origins: list = field(default_factory=list, repr=False)  # index in cases: or None
    # every case starts from the last sample of this run file (drillsim.continuation)
    initial_state: Path | None = None
    # s: run the base plan this long once, and start every case from its last sample
    spin_up: float | None = None


_FLOAT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def _normalise(value: object) -> object:
    """PyYAML reads 1e-4 as text; a number is meant (as for --set)."""
    if isinstance(value, str) and _FLOAT.fullmatch(value.strip()):
        return float(value)
    if isinstance(value, list):
        return [_normalise(v) for v in value]
    if isinstance(value, dict):
        return {k: _normalise(v) for k, v in value.items()}
    return value


def override_text(value: object) -> str:
    """A value as override text: JSON, which YAML reads back as the same value."""
    return json.dumps(value, ensure_ascii=False)


def study_problem(positions, where: tuple, message: str) -> Problem:
    found = positions.locate(where) if positions is not None else None
    return Problem(".".join(str(p) for p in where), message,
                   line=found[0] if found else None, column=found[1] if found else None)


def load_study(path: Path | str, output: Path | str | None = None) -> Study:
    """Read and check a study file; `output` (relative to the current folder) replaces
    the file's ``output:``. Raises ConfigError (exit code 2) listing every problem."""
    from drillsim.config.loader import read_input_file
    from drillsim.config.yamlpos import parse_yaml

    path = Path(path).expanduser()
    source = str(path)
    text = read_input_file(path, "study", source)
    data, positions, problems = parse_yaml(text, source)
    folder = path.resolve().parent
    if not isinstance(data, dict):
        raise ConfigError([Problem("", "a study file is a mapping with base:, grid: and/or "
                                   "cases:, and output:", line=1)], source)
    for key in data:
        if key not in STUDY_KEYS:
            guess = difflib.get_close_matches(str(key), STUDY_KEYS, n=1, cutoff=0.6)
            hint = f"did you mean '{guess[0]}'?" if guess else "allowed keys: " + ", ".join(
                STUDY_KEYS)
            problems.append(study_problem(positions, (key,), f"unknown key '{key}'; {hint}"))

    base = data.get("base")
    base_path = None
    if base is None:
        problems.append(study_problem(positions, (), "missing required key 'base' (the well "
                                       "plan the cases change, e.g. base: "
                                       "../horizontal_well.yaml)"))
    elif not isinstance(base, str) or not base.strip():
        problems.append(study_problem(positions, ("base",),
                                       f"expected the path of a well plan, got {base!r}"))
    else:
        base_path = resolve_relative(base, folder).resolve()
        if not base_path.is_file():
            problems.append(study_problem(positions, ("base",),
                                           f"well plan not found: {base_path}"))

    out = data.get("output")
    out_path = None
    if output is not None:
        out_path = Path(output).expanduser().resolve()
    elif out is None:
        problems.append(study_problem(positions, (), "missing required key 'output' (the "
                                       "folder for the case files and summary.csv, e.g. "
                                       "output: ../../runs/my_study)"))
    elif not isinstance(out, str) or not out.strip():
        problems.append(study_problem(positions, ("output",),
                                       f"expected a folder path, got {out!r}"))
    else:
        out_path = resolve_relative(out, folder).resolve()

    initial_state, spin_up = _starting_state(data, folder, positions, problems)

    description = data.get("description") or ""
    if not isinstance(description, str):
        description = str(description)

    grid_keys: list[str] = []
    combos: list[dict] = []
    explicit: list[tuple[int, dict]] = []
    grid = data.get("grid")
    cases = data.get("cases")
    if grid is not None:
        if not isinstance(grid, dict):
            problems.append(study_problem(positions, ("grid",), "expected a mapping of plan "
                                           "paths to lists of values, e.g. grid: "
                                           "{operation.surface_rpm: [40, 80]}"))
        elif not grid:
            problems.append(study_problem(positions, ("grid",), "the grid is empty; give at "
                                           "least one plan path with a list of values"))
        else:
            lists = []
            for key, values in grid.items():
                key = str(key)
                if not isinstance(values, list):
                    problems.append(study_problem(
                        positions, ("grid", key),
                        f"expected a list of values, e.g. {key}: [{override_text(values)}]; "
                        f"got {values!r}"))
                    continue
                if not values:
                    problems.append(study_problem(positions, ("grid", key),
                                                   "the list of values is empty"))
                    continue
                values = [_normalise(v) for v in values]
                texts = [canonical_json(v) for v in values]
                for j, t in enumerate(texts):
                    if t in texts[:j]:
                        problems.append(study_problem(
                            positions, ("grid", key, j),
                            f"value {values[j]!r} repeats value {texts.index(t) + 1} of the "
                            "list; the same case would run twice"))
                grid_keys.append(key)
                lists.append(values)
            if lists and len(lists) == len(grid):
                combos = [dict(zip(grid_keys, combo)) for combo in itertools.product(*lists)]
    if cases is not None:
        if not isinstance(cases, list):
            problems.append(study_problem(positions, ("cases",), "expected a list of override "
                                           "maps, e.g. cases: [{operation.surface_rpm: 40}]"))
        elif not cases:
            problems.append(study_problem(positions, ("cases",), "the list of cases is empty"))
        else:
            seen: dict[str, int] = {}
            for i, item in enumerate(cases):
                if not isinstance(item, dict) or not item:
                    problems.append(study_problem(
                        positions, ("cases", i),
                        f"expected a mapping of plan paths to values, got {item!r}"))
                    continue
                m = {str(k): _normalise(v) for k, v in item.items()}
                for k in m:
                    if k in grid_keys:
                        problems.append(study_problem(
                            positions, ("cases", i, k),
                            f"'{k}' is also a grid key; a case of cases: runs at every point "
                            "of the grid, so give each path in one of them"))
                text = canonical_json(m)
                if text in seen:
                    problems.append(study_problem(positions, ("cases", i),
                                                   f"case {i + 1} repeats case {seen[text] + 1}"))
                seen.setdefault(text, i)
                explicit.append((i, m))
    if grid is None and cases is None:
        problems.append(study_problem(positions, (), "the study has no cases: give grid: "
                                       "(plan paths with lists of values) and/or cases: (a list "
                                       "of override maps)"))
    if problems:
        raise ConfigError(problems, source)
    keys = list(grid_keys)
    for _, m in explicit:
        keys += [k for k in m if k not in keys]
    # grid only, cases only, or every case of cases: at every point of the grid
    maps: list[dict] = []
    origins: list[int | None] = []
    for i, m in explicit or [(None, {})]:
        for combo in combos or [{}]:
            maps.append({**combo, **m})
            origins.append(i)
    names = case_names(maps, keys)
    return Study(
        path=path.resolve(), base=base_path, output=out_path, description=description,
        cases=[Case(name, m) for name, m in zip(names, maps)], columns=keys,
        positions=positions, case_origins=origins, grid_keys=grid_keys, source=source,
        initial_state=initial_state, spin_up=spin_up,
    )


def _starting_state(data: dict, folder: Path, positions,
                    problems: list) -> tuple[Path | None, float | None]:
    """`initial_state:` (a run file, relative to the study file) or `base_spin_up:` (a
    duration): where the cases start instead of the static state; problems appended."""
    from drillsim.units import UnitParseError, to_plan_unit

    initial = data.get("initial_state")
    spin = data.get("base_spin_up")
    path = None
    duration = None
    if initial is not None and spin is not None:
        problems.append(study_problem(positions, ("base_spin_up",), "give initial_state: (a "
                                       "run file to start from) or base_spin_up: (a "
                                       "duration to run the base for), not both"))
        return None, None
    if initial is not None:
        if not isinstance(initial, str) or not initial.strip():
            problems.append(study_problem(positions, ("initial_state",),
                                           f"expected the path of a run file (HDF5), got "
                                           f"{initial!r}"))
        else:
            path = resolve_relative(initial, folder).resolve()
            if not path.is_file():
                problems.append(study_problem(positions, ("initial_state",),
                                               f"run file not found: {path}"))
    if spin is not None:
        try:
            duration = to_plan_unit(spin, "time")
        except (UnitParseError, ValueError) as exc:
            problems.append(study_problem(positions, ("base_spin_up",), str(exc)))
        else:
            if not duration > 0:
                problems.append(study_problem(positions, ("base_spin_up",),
                                               f"must be positive, got {spin!r}"))
                duration = None
    return path, duration
