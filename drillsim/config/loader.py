"""Load a well plan: YAML with positions -> overrides -> pydantic -> cross-field checks.

Every problem is collected before anything is raised, so one ConfigError lists them
all, each with its dotted path, its line and a hint (STYLE.md 9). Problems caused by a
``--set PATH=VALUE`` override have no line and say which override it was.
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from pydantic import ValidationError

from drillsim.config.checks import cross_checks
from drillsim.config.overrides import AppliedOverride, apply_overrides_collect
from drillsim.config.schema import COMPONENT_TYPES, MATERIAL_OVERRIDE_KEYS, WellPlan
from drillsim.config.schemainfo import allowed_keys, clean_loc, types_with_key
from drillsim.config.yamlpos import PositionMap, join_path, parse_yaml, split_path
from drillsim.errors import ConfigError, Problem
from drillsim.paths import resolve_relative

REQUIRED_SECTIONS = ("trajectory", "wellbore", "string", "operation")


@dataclass
class LoadedPlan:
    """A validated well plan and where it came from."""

    plan: WellPlan
    text: str  # the plan file, verbatim
    data: dict  # the raw mapping after overrides (values may still be unit strings)
    path: Path  # absolute
    base_dir: Path  # the plan's folder: relative file names resolve against it
    overrides: list[str] = field(default_factory=list)
    positions: PositionMap = field(default_factory=PositionMap, repr=False)

    def survey_path(self) -> Path | None:
        """The absolute path of `trajectory.survey_file`, or None for an inline survey."""
        name = self.plan.trajectory.survey_file
        if name is None:
            return None
        return resolve_relative(name, self.base_dir).resolve()

    def annotate(self, error: ConfigError) -> ConfigError:
        """The same error with the plan's name and, where missing, each problem's line."""
        for problem in error.problems:
            if problem.line is None and problem.path and not problem.path.startswith("-"):
                found = self.positions.exact(split_path(problem.path))
                if found:
                    problem.line, problem.column = found[0], found[1]
        return ConfigError(error.problems, error.source or str(self.path))

    def line_of(self, path: str) -> int | None:
        """Line of a dotted path in the plan file (of its nearest parent when absent)."""
        return self.positions.line_of(path)


# --------------------------------------------------------------------------- messages
def _show(value: object, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _bound(value: object) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)


_BOUNDS = {
    "greater_than": ("gt", ">"),
    "greater_than_equal": ("ge", ">="),
    "less_than": ("lt", "<"),
    "less_than_equal": ("le", "<="),
}

_TYPE_MESSAGES = {
    "float_type": "expected a number",
    "float_parsing": "expected a number",
    "int_type": "expected a whole number",
    "int_parsing": "expected a whole number",
    "int_from_float": "expected a whole number",
    "bool_type": "expected true or false",
    "bool_parsing": "expected true or false",
    "string_type": "expected text",
    "list_type": "expected a list",
    "dict_type": "expected a mapping (key: value pairs)",
    "model_type": "expected a mapping (key: value pairs)",
    "model_attributes_type": "expected a mapping (key: value pairs)",
}


def _did_you_mean(word: str, choices: Sequence[str]) -> str | None:
    lowered = {c.lower(): c for c in choices}
    close = difflib.get_close_matches(str(word).lower(), list(lowered), n=1, cutoff=0.6)
    return lowered[close[0]] if close else None


def _problem_from_error(error: dict, positions: PositionMap) -> Problem:
    """One pydantic error -> one Problem with a YAML path, a line and a readable message."""
    where = clean_loc(error.get("loc", ()))
    path = list(where.path)
    kind = error.get("type", "")
    ctx = error.get("ctx") or {}
    value = error.get("input")
    message = error.get("msg", "invalid value")

    if kind == "extra_forbidden":
        key = str(path[-1]) if path else ""
        allowed = allowed_keys(where.parent)
        owner = f" for a {where.tag}" if where.tag else ""
        guess = _did_you_mean(key, allowed)
        others = [t for t in types_with_key(where.union, key) if t != where.tag]
        if where.tag == "bit" and key in MATERIAL_OVERRIDE_KEYS:
            message = (f"a bit takes no material override ('{key}'): it is the boundary at "
                       "the end of the string, with no section of its own; remove it (the "
                       "bit's weight is its 'mass'; material overrides belong on the "
                       "tubular components)")
        elif guess:
            message = f"unknown key '{key}'{owner}; did you mean '{guess}'?"
        else:
            message = f"unknown key '{key}'{owner}; allowed keys: " + ", ".join(allowed)
            if others:
                message += f" ('{key}' is a key of " + ", ".join(others) + ")"
    elif kind == "missing":
        message = f"missing required field '{path[-1]}'" if path else "missing required field"
    elif kind == "union_tag_invalid":
        tag = ctx.get("tag", value.get("type") if isinstance(value, dict) else value)
        valid = list(COMPONENT_TYPES)
        guess = _did_you_mean(str(tag), valid)
        hint = f"did you mean '{guess}'? " if guess else ""
        message = f"unknown component type {tag!r}; {hint}valid types: " + ", ".join(valid)
        path.append("type")
    elif kind == "union_tag_not_found":
        message = "missing required field 'type'; valid component types: " + ", ".join(
            COMPONENT_TYPES
        )
        path.append("type")
    elif kind == "literal_error":
        expected = str(ctx.get("expected", ""))
        options = [o.strip().strip("'\"") for o in expected.replace(" or ", ",").split(",")]
        options = [o for o in options if o]
        guess = _did_you_mean(str(value), options) if isinstance(value, str) else None
        hint = f"; did you mean '{guess}'?" if guess else ""
        message = f"must be one of {', '.join(options)}; got {_show(value)}{hint}"
    elif kind in _BOUNDS:
        key, op = _BOUNDS[kind]
        message = f"must be {op} {_bound(ctx.get(key))}, got {_show(value)}"
    elif kind == "too_short":
        need = ctx.get("min_length", 1)
        message = f"needs at least {need} item(s), got {ctx.get('actual_length', 0)}"
    elif kind == "value_error":
        message = message.removeprefix("Value error, ")
    elif kind == "finite_number":
        message = f"must be a finite number, got {_show(value)}"
    elif kind in _TYPE_MESSAGES:
        message = f"{_TYPE_MESSAGES[kind]}, got {_show(value)}"

    dotted = join_path(path)
    found = positions.locate(dotted)
    line, column = found if found else (None, None)
    return Problem(path=dotted, message=message, line=line, column=column)


# --------------------------------------------------------------------------- loading
def _is_under(path: str, root: tuple) -> bool:
    parts = split_path(path)
    prefix = split_path(root)
    return len(parts) >= len(prefix) and parts[: len(prefix)] == prefix


def _mark_overrides(problems: list[Problem], applied: list[AppliedOverride]) -> None:
    """A problem inside what an override set came from the command line, not the file:
    it loses its line and names the override (the most specific one, then the latest)."""
    for problem in problems:
        covering = [
            (len(o.root), n, o) for n, o in enumerate(applied) if _is_under(problem.path, o.root)
        ]
        if covering:
            override = max(covering, key=lambda c: (c[0], c[1]))[2]
            problem.line = problem.column = None
            problem.message += f" (from --set {override.text})"


def _sort(problems: list[Problem]) -> list[Problem]:
    unique: dict[tuple, Problem] = {}
    for p in problems:
        unique.setdefault((p.path, p.message), p)
    return sorted(
        unique.values(),
        key=lambda p: (p.line is None, p.line or 0, p.column or 0),
    )


def load_plan_text(
    text: str,
    base_dir: Path | str | None = None,
    source_name: str = "<plan>",
    overrides: Sequence[str] = (),
    *,
    line_offset: int = 0,
) -> LoadedPlan:
    """Load a well plan from YAML text (tests, plans embedded in a study file).

    `base_dir` (default: the current folder) is where relative file names resolve;
    `source_name` names the text in error messages and, resolved against `base_dir`,
    becomes `LoadedPlan.path`. `line_offset` is added to every line number (a plan that
    starts on line ``line_offset + 1`` of an enclosing file). Raises ConfigError with
    every problem found.
    """
    base = Path(base_dir if base_dir is not None else Path.cwd()).expanduser().resolve()
    overrides = [str(o) for o in overrides]
    data, positions, problems = parse_yaml(text, source_name, line_offset)
    if data is None:
        raise ConfigError(
            [
                Problem(
                    "",
                    "the plan is empty; a well plan needs at least " + ", ".join(REQUIRED_SECTIONS),
                    line=1 + line_offset,
                )
            ],
            source_name,
        )
    if not isinstance(data, dict):
        found = positions.exact(())
        raise ConfigError(
            [
                Problem(
                    "",
                    "the top level of a well plan must be a mapping (key: value pairs) "
                    f"with {', '.join(REQUIRED_SECTIONS)}; got a {type(data).__name__}",
                    line=found[0] if found else 1 + line_offset,
                    column=found[1] if found else None,
                )
            ],
            source_name,
        )

    data, applied, override_problems = apply_overrides_collect(data, overrides)
    problems += override_problems

    plan: WellPlan | None = None
    schema_problems: list[Problem] = []
    try:
        plan = WellPlan.model_validate(data)
    except ValidationError as exc:
        schema_problems = [_problem_from_error(e, positions) for e in exc.errors()]
    problems += schema_problems

    reported = {p.path for p in schema_problems}
    for problem in cross_checks(data, base, positions, invalid_paths=reported):
        if problem.path not in reported:
            problems.append(problem)
    from drillsim.program import program_problems  # operation.mode / program / replay

    problems += [p for p in program_problems(data, positions) if p.path not in reported]

    _mark_overrides(problems, applied)
    if problems or plan is None:
        raise ConfigError(_sort(problems) or [Problem("", "invalid plan")], source_name)
    path = Path(source_name).expanduser()
    return LoadedPlan(
        plan=plan,
        text=text,
        data=data,
        path=path if path.is_absolute() else base / path,
        base_dir=base,
        overrides=overrides,
        positions=positions,
    )


def read_input_file(path: Path, kind: str, source: str) -> str:
    """The UTF-8 text of a plan or study file; ConfigError (exit code 2) saying what is
    wrong: not found, a folder, not UTF-8, or unreadable. `kind`: "plan", "study"."""
    try:
        return _read_bounded(path, kind).decode("utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{kind} file not found: {path.resolve()}", source) from None
    except IsADirectoryError:
        raise ConfigError(f"{path.resolve()} is a folder, not a {kind} file", source) from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"the {kind} file is not UTF-8 text: {exc}", source) from None
    except OSError as exc:
        raise ConfigError(f"cannot read the {kind} file: {exc}", source) from None


MAX_INPUT_BYTES = 8 * 1024 * 1024  # a plan or study file; the largest shipped is 5 kB


def _read_bounded(path: Path, kind: str) -> bytes:
    """The bytes of a regular file of at most MAX_INPUT_BYTES; OSError otherwise (a FIFO
    would block the read, a device or a huge file would fill the memory)."""
    import stat

    mode = path.stat().st_mode
    if stat.S_ISDIR(mode):
        raise IsADirectoryError(str(path))
    if not stat.S_ISREG(mode):
        raise OSError(f"{path} is not a regular file (a device, FIFO or socket)")
    with open(path, "rb") as handle:
        data = handle.read(MAX_INPUT_BYTES + 1)
    if len(data) > MAX_INPUT_BYTES:
        raise OSError(f"the {kind} file is larger than {MAX_INPUT_BYTES // (1024 * 1024)} MB; "
                      "a well plan is a few kB (long surveys belong in survey_file)")
    return data


def load_plan(path: Path | str, overrides: Sequence[str] = ()) -> LoadedPlan:
    """Load and validate the well plan at `path`, with ``PATH=VALUE`` overrides applied.

    Relative file names inside the plan (``trajectory.survey_file``, an agitator
    ``force_table``) are read from the plan's folder. Raises ConfigError (exit code 2)
    listing every problem, each with its dotted path and line.
    """
    given = Path(path).expanduser()
    source = str(path)
    text = read_input_file(given, "plan", source)
    absolute = given.resolve()
    loaded = load_plan_text(text, absolute.parent, source, overrides)
    loaded.path = absolute
    return loaded
