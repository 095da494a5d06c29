"""`--set PATH=VALUE` overrides of a well plan, checked against the schema.

PATH is dotted: mapping keys (``fluid.density``), list indices (``string.0.od``,
``trajectory.survey.md.3``), or, in a list whose items have a ``type`` (``string``,
``wellbore``), a type name that selects the first item of that type
(``string.agitator.frequency``, ``wellbore.open.diameter``). VALUE is read as YAML, so
``80`` is a number, ``450 gpm`` a string (a unit string), ``[1, 2]`` a list.
"""

from __future__ import annotations

import copy
import difflib
import re
from collections.abc import Sequence
from dataclasses import dataclass

import yaml

from drillsim.config.schemainfo import ROOT, Node
from drillsim.config.yamlpos import join_path, safe_load_limited
from drillsim.errors import ConfigError, Problem


@dataclass
class AppliedOverride:
    """One override that was applied: its text, the resolved path it set, and the
    highest path it touched (a mapping it had to create, or the set path itself)."""

    text: str
    path: tuple[object, ...]
    root: tuple[object, ...]


class _OverrideFailure(Exception):
    def __init__(self, message: str):
        super().__init__(message)
        self.message = message


# --------------------------------------------------------------------------- valid paths
def _collect(node: Node, data: object, prefix: tuple, out: list[tuple]) -> None:
    if node.kind in ("model", "union"):
        here = data if isinstance(data, dict) else {}
        for name, child in node.fields(here if node.kind == "union" else None).items():
            path = prefix + (name,)
            out.append(path)
            _collect(child, here.get(name), path, out)
    elif node.kind == "list" and isinstance(data, list):
        item_node = node.item
        seen_types: set[str] = set()
        for index, item in enumerate(data):
            out.append(prefix + (index,))
            _collect(item_node, item, prefix + (index,), out)
        tags = item_node.type_tags()
        for item in data:
            kind = item.get("type") if isinstance(item, dict) else None
            if isinstance(kind, str) and kind in tags and kind not in seen_types:
                seen_types.add(kind)
                out.append(prefix + (kind,))
                _collect(item_node, item, prefix + (kind,), out)


def valid_paths(data: dict | None) -> list[str]:
    """Every dotted path a `--set` may name for this plan, in schema order.

    Mapping paths come from the schema (so optional sections not in the plan are
    included); list paths from the data: one index per existing item and, for lists of
    typed items, the type of the first item of each type (``string.agitator.length``).
    """
    out: list[tuple] = []
    _collect(ROOT, data if isinstance(data, dict) else {}, (), out)
    return [join_path(p) for p in out]


# --------------------------------------------------------------------------- resolution
def _suggest(path: str, data: dict, fallback_prefix: tuple, fallback_keys: Sequence[str]) -> str:
    candidates = valid_paths(data)
    close = difflib.get_close_matches(path, candidates, n=3, cutoff=0.6)
    if close:
        return "did you mean " + ", ".join(close) + "?"
    if fallback_keys:
        where = join_path(fallback_prefix) if fallback_prefix else "the top level"
        return f"valid keys under {where}: " + ", ".join(fallback_keys)
    return "it names nothing in the plan"


# PyYAML (YAML 1.1) reads 1e-4 as a string; a number is meant.
_FLOAT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def parse_value(text: str) -> object:
    """VALUE of PATH=VALUE: YAML (80 -> int, 450 gpm -> str, [1, 2] -> list)."""
    try:
        # the plan's input limits (aliases, nesting, integer size): ConfigError beyond
        value = safe_load_limited(text)
    except yaml.YAMLError:
        return text  # not YAML: keep the text and let validation judge it
    if isinstance(value, str) and _FLOAT.fullmatch(value.strip()):
        return float(value)
    return value


def _describe(value: object) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return f"the value {value!r}"


def _resolve_and_set(data: dict, parts: list[str], value: object) -> tuple[tuple, tuple]:
    """Set `value` at `parts` in `data`, a fresh shallow copy: every container on the way
    down is copied before it is changed. Returns (resolved path, root touched).

    Raises _OverrideFailure with a message naming what is wrong.
    """
    dotted = ".".join(parts)
    node: Node = ROOT
    container: object = data
    resolved: list[object] = []
    root: tuple | None = None
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        here = tuple(resolved)
        if node.kind in ("model", "union"):
            if not isinstance(container, dict):
                raise _OverrideFailure(
                    f"cannot set {dotted}: {join_path(here) or 'the plan'} is "
                    f"{_describe(container)} in the plan, not a mapping"
                )
            allowed = node.fields(container if node.kind == "union" else None)
            if part not in allowed:
                hint = _suggest(dotted, data, here, list(allowed))
                raise _OverrideFailure(f"unknown path '{dotted}'; {hint}")
            child = allowed[part]
            resolved.append(part)
            if last:
                container[part] = value
                break
            if child.kind == "scalar":
                raise _OverrideFailure(
                    f"unknown path '{dotted}'; {join_path(resolved)} is a single value and has "
                    "no keys"
                )
            if container.get(part) is None:
                if child.kind != "model":
                    raise _OverrideFailure(
                        f"cannot set {dotted}: {join_path(resolved)} is not in the plan and is a "
                        f"list; set it whole instead (--set '{join_path(resolved)}=[...]')"
                    )
                container[part] = {}  # the schema allows this mapping: create it
                if root is None:
                    root = tuple(resolved)
            # copy on the way down: a failure later leaves the caller's data untouched
            container[part] = copy.copy(container[part])
            container = container[part]
            node = child
        elif node.kind == "list":
            if not isinstance(container, list):
                raise _OverrideFailure(
                    f"cannot set {dotted}: {join_path(here)} is {_describe(container)} in the "
                    "plan, not a list"
                )
            tags = node.item.type_tags()
            if part.lstrip("-").isdigit():
                index = int(part)
                if not 0 <= index < len(container):
                    span = f"0-{len(container) - 1}" if container else "none"
                    raise _OverrideFailure(
                        f"cannot set {dotted}: {join_path(here)} has {len(container)} item(s) "
                        f"(indices {span}), no item {index}"
                    )
            elif part in tags:
                present = [item.get("type") for item in container if isinstance(item, dict)]
                if part not in present:
                    kinds = ", ".join(dict.fromkeys(str(t) for t in present)) or "none"
                    raise _OverrideFailure(
                        f"cannot set {dotted}: {join_path(here)} has no item of type '{part}'; "
                        f"types present: {kinds}"
                    )
                index = next(
                    i
                    for i, item in enumerate(container)
                    if isinstance(item, dict) and item.get("type") == part
                )
            else:
                choices = [f"an index 0-{len(container) - 1}"] if container else []
                if tags:
                    choices.append("a type (" + ", ".join(tags) + ")")
                close = difflib.get_close_matches(dotted, valid_paths(data), n=3, cutoff=0.6)
                hint = (
                    "did you mean " + ", ".join(close) + "?"
                    if close
                    else f"after {join_path(here)} give " + " or ".join(choices or ["an index"])
                )
                raise _OverrideFailure(f"unknown path '{dotted}'; {hint}")
            resolved.append(index)
            if last:
                container[index] = value
                break
            container[index] = copy.copy(container[index])
            container = container[index]
            node = node.item
        else:
            close = difflib.get_close_matches(dotted, valid_paths(data), n=3, cutoff=0.6)
            hint = (
                "did you mean " + ", ".join(close) + "?"
                if close
                else (f"{join_path(here)} is a single value and has no keys")
            )
            raise _OverrideFailure(f"unknown path '{dotted}'; {hint}")
    path = tuple(resolved)
    return path, root if root is not None else path


def apply_overrides_collect(
    data: dict, overrides: Sequence[str]
) -> tuple[dict, list[AppliedOverride], list[Problem]]:
    """Apply what can be applied; return (new data, applied overrides, problems).

    Overrides are applied in order, so a later one sees what an earlier one set. A
    problem has the override's path, ``line=None`` and a message naming the ``--set``.
    """
    new = copy.deepcopy(data)
    applied: list[AppliedOverride] = []
    problems: list[Problem] = []
    for text in overrides:
        text = str(text)
        path_text, sep, value_text = text.partition("=")
        path_text = path_text.strip()
        if not sep or not path_text:
            problems.append(
                Problem(
                    path=path_text,
                    message=f"--set {text}: expected PATH=VALUE, e.g. --set fluid.density=1200",
                )
            )
            continue
        parts = path_text.split(".")
        if any(p == "" for p in parts):
            problems.append(
                Problem(path=path_text, message=f"--set {text}: empty key in path '{path_text}'")
            )
            continue
        try:
            value = parse_value(value_text.strip())
        except ConfigError as exc:  # beyond the input limits
            problems.append(Problem(path=path_text, message=f"--set {text[:80]}: "
                                    f"{exc.problems[0].message}"))
            continue
        trial = copy.copy(new)  # _resolve_and_set copies what it walks through
        try:
            path, root = _resolve_and_set(trial, parts, value)
        except _OverrideFailure as exc:
            problems.append(Problem(path=path_text, message=f"--set {text}: {exc.message}"))
            continue
        new = trial
        applied.append(AppliedOverride(text=text, path=path, root=root))
    return new, applied, problems


def apply_overrides(data: dict, overrides: Sequence[str]) -> dict:
    """A deep copy of `data` with every ``PATH=VALUE`` override applied.

    Raises ConfigError listing every override that names no valid path (with the
    nearest valid paths) or that cannot be applied.
    """
    new, _, problems = apply_overrides_collect(data, overrides)
    if problems:
        raise ConfigError(problems, source="--set")
    return new
