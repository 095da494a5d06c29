"""YAML parsing that remembers where every value came from.

PyYAML's safe loader builds plain Python objects and forgets the positions. Here the
document is composed into nodes first, every dotted path (``string.2.od``,
``trajectory.survey.md.3``) is mapped to the 1-based line and column where it appears,
and only then is the node tree constructed into Python objects with the safe
constructor. One parse gives both the data and the positions.

For a mapping entry the position is that of its key (the line a user would look at);
for a list item it is the start of the item.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import yaml
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from drillsim.errors import ConfigError, Problem

PathLike = str | Sequence[object]

_MERGE_TAG = "tag:yaml.org,2002:merge"


def split_path(path: PathLike) -> tuple[str, ...]:
    """Normalise a dotted string or a sequence of keys/indices to a tuple of strings."""
    if isinstance(path, str):
        return tuple(part for part in path.split(".") if part != "") if path else ()
    return tuple(str(part) for part in path)


def join_path(path: Iterable[object]) -> str:
    """``("string", 2, "od")`` -> ``"string.2.od"``."""
    return ".".join(str(part) for part in path)


@dataclass
class PositionMap:
    """1-based (line, column) of every dotted path of one YAML document."""

    positions: dict[tuple[str, ...], tuple[int, int]] = field(default_factory=dict)

    def exact(self, path: PathLike) -> tuple[int, int] | None:
        """Position of `path` itself, or None when the document does not contain it."""
        return self.positions.get(split_path(path))

    def locate(self, path: PathLike) -> tuple[int, int] | None:
        """Position of `path`, or of its nearest parent that exists (missing keys)."""
        parts = split_path(path)
        for n in range(len(parts), -1, -1):
            found = self.positions.get(parts[:n])
            if found is not None:
                return found
        return None

    def line_of(self, path: PathLike) -> int | None:
        found = self.locate(path)
        return found[0] if found else None

    def column_of(self, path: PathLike) -> int | None:
        found = self.locate(path)
        return found[1] if found else None


def _mark(node: Node, line_offset: int = 0) -> tuple[int, int]:
    line, column = editor_position(node.start_mark)
    return line + line_offset, column


@lru_cache(maxsize=4)
def _newlines(buffer: str) -> list[int]:
    return [k for k, char in enumerate(buffer) if char == "\n"]


def editor_position(mark) -> tuple[int, int]:
    """(line, column), 1-based, of a PyYAML mark as an editor shows it: only '\n' breaks
    a line. PyYAML also breaks lines at NEL (U+0085), LINE SEPARATOR and PARAGRAPH
    SEPARATOR, which editors show inside a line, so its own line numbers can point
    past the end of the file."""
    buffer, index = getattr(mark, "buffer", None), getattr(mark, "index", None)
    if not isinstance(buffer, str) or index is None:
        return mark.line + 1, mark.column + 1
    breaks = _newlines(buffer)
    before = bisect.bisect_left(breaks, index)  # line breaks before the mark
    start = breaks[before - 1] + 1 if before else 0
    return before + 1, index - start + 1


def _key_text(node: Node, constructor: SafeConstructor) -> str | None:
    """The key of a mapping entry as it will appear in a dotted path."""
    if isinstance(node, ScalarNode):
        # resolve like the constructor will ("1" -> 1, "true" -> True), then str()
        try:
            return str(constructor.construct_object(node, deep=True))
        except yaml.YAMLError:
            return node.value
    return None  # a complex key: no dotted path can name it


def _walk(
    node: Node,
    path: tuple[str, ...],
    out: dict[tuple[str, ...], tuple[int, int]],
    duplicates: list[Problem],
    active: set[int],
    constructor: SafeConstructor,
    offset: int,
) -> None:
    if id(node) in active:  # a recursive alias (&a [*a]): stop
        return
    active.add(id(node))
    try:
        if isinstance(node, MappingNode):
            seen: dict[str, int] = {}
            for key_node, value_node in node.value:
                if key_node.tag == _MERGE_TAG:
                    continue  # merged keys keep no position of their own; parents stand in
                key = _key_text(key_node, constructor)
                if key is None:
                    continue
                child = path + (key,)
                line, column = _mark(key_node, offset)
                if key in seen:
                    duplicates.append(
                        Problem(
                            path=join_path(child),
                            message=f"duplicate key '{key}' (first given on line {seen[key]}); "
                            "YAML keeps only the last one",
                            line=line,
                            column=column,
                        )
                    )
                seen[key] = line
                out[child] = (line, column)
                _walk(value_node, child, out, duplicates, active, constructor, offset)
        elif isinstance(node, SequenceNode):
            for index, item in enumerate(node.value):
                child = path + (str(index),)
                out[child] = _mark(item, offset)
                _walk(item, child, out, duplicates, active, constructor, offset)
    finally:
        active.discard(id(node))


# --------------------------------------------------------------------------- input limits
# A hostile document must be refused before it is expanded: aliases repeat a node by
# reference, so a 400-byte file can name 10**9 values ("billion laughs") that the walk
# below, pydantic and the model would each expand. The limits are far above any plan
# (the largest shipped plan has a few hundred values; a survey belongs in survey_file).
MAX_NODES = 200_000  # values in the document with every alias expanded
MAX_DEPTH = 64  # nesting of mappings and lists
MAX_INTEGER_DIGITS = 308  # more cannot become a float (1.8e308): a typo, not a quantity
_INT_TAG = "tag:yaml.org,2002:int"


def limit_problem(node: Node, line_offset: int = 0) -> Problem | None:
    """A Problem when the composed document exceeds MAX_NODES (aliases expanded),
    MAX_DEPTH or MAX_INTEGER_DIGITS, else None; its path is where the limit was met.
    Linear in the number of distinct nodes (each alias target is sized once)."""

    def problem(at: Node, path: tuple[str, ...], message: str) -> Problem:
        line, column = _mark(at, line_offset)
        return Problem(join_path(path), message, line=line, column=column)

    sizes: dict[int, int] = {}  # expanded size of every node finished
    open_nodes: set[int] = set()  # nodes whose children are being sized (the ancestors)
    # an explicit stack, not recursion: the depth is what is being checked
    stack: list[tuple[Node, int, bool, tuple[str, ...]]] = [(node, 1, False, ())]
    while stack:
        current, depth, children_done, path = stack.pop()
        key = id(current)
        if children_done:
            open_nodes.discard(key)
            sizes[key] = 1 + sum(sizes.get(id(child), 1) for child, _ in _children(current))
            if sizes[key] > MAX_NODES:
                return problem(current, path, f"the document expands to more than "
                               f"{MAX_NODES:,} values here (aliases repeat what they name); "
                               "write the values out or use fewer aliases")
            continue
        if key in sizes or key in open_nodes:  # sized already, or a recursive alias
            continue
        if depth > MAX_DEPTH:
            return problem(current, path, f"nested more than {MAX_DEPTH} levels deep")
        if isinstance(current, ScalarNode):
            digits = sum(ch.isdigit() for ch in str(current.value))
            if current.tag == _INT_TAG and digits > MAX_INTEGER_DIGITS:
                return problem(current, path, f"an integer of {digits} digits (more than "
                               f"{MAX_INTEGER_DIGITS}) is beyond any number")
            sizes[key] = 1
            continue
        open_nodes.add(key)
        stack.append((current, depth, True, path))
        stack.extend((child, depth + 1, False, path + step)
                     for child, step in _children(current))
    return None


def _children(node: Node) -> list[tuple[Node, tuple[str, ...]]]:
    """(child, the path step to it) of a mapping (keys and values) or a sequence."""
    if isinstance(node, MappingNode):
        out: list[tuple[Node, tuple[str, ...]]] = []
        for key_node, value_node in node.value:
            name = str(key_node.value) if isinstance(key_node, ScalarNode) else "?"
            out += [(key_node, (name,)), (value_node, (name,))]
        return out
    if isinstance(node, SequenceNode):
        return [(item, (str(i),)) for i, item in enumerate(node.value)]
    return []


def _compose_checked(loader: yaml.SafeLoader, source: str | None, line_offset: int):
    """The composed root node of one document, refused (ConfigError) beyond the limits."""
    try:
        node = loader.get_single_node()
    except RecursionError:  # PyYAML composes recursively: far beyond MAX_DEPTH
        raise ConfigError([Problem("", f"YAML syntax error: the document is nested more "
                                       f"than {MAX_DEPTH} levels deep")], source) from None
    if node is not None:
        problem = limit_problem(node, line_offset)
        if problem is not None:
            raise ConfigError([problem], source)
    return node


def safe_load_limited(text: str, source: str | None = None) -> object:
    """yaml.safe_load with the input limits (a --set value); ConfigError beyond them,
    yaml.YAMLError for text that is not YAML."""
    loader = yaml.SafeLoader(text)
    try:
        node = _compose_checked(loader, source, 0)
        return None if node is None else loader.construct_document(node)
    finally:
        loader.dispose()


def yaml_error_problem(exc: yaml.YAMLError) -> Problem:
    """A Problem with the line and column of a YAML syntax error."""
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    parts = [
        getattr(exc, "context", None),
        getattr(exc, "problem", None),
    ]
    text = "; ".join(str(p) for p in parts if p) or str(exc)
    line, column = editor_position(mark) if mark is not None else (None, None)
    return Problem(path="", message=f"YAML syntax error: {text}", line=line, column=column)


# libyaml's parser (PyYAML's C extension), when PyYAML was built with it: about 8x
# faster than the pure-Python one (10 against 1.2 ms for the shipped plan, a sizeable part
# of a short sweep case). Used for documents it reads without an error and without the
# line breaks editors do not show (NEL, LINE and PARAGRAPH SEPARATOR, CR), where its
# marks (line, column) are what editor_position gives for PyYAML's: anything else, every
# error included, goes through the pure-Python parser, whose messages the error tests
# know. The values are built by the same SafeConstructor either way.
_FAST_LOADER = getattr(yaml, "CSafeLoader", None)
_EDITOR_INVISIBLE_BREAKS = ("\x85", "\u2028", "\u2029", "\r")


def parse_yaml(
    text: str, source: str | None = None, line_offset: int = 0
) -> tuple[object, PositionMap, list[Problem]]:
    """Parse one YAML document safely.

    Returns ``(data, positions, problems)``; `problems` holds duplicate keys (YAML would
    silently keep the last one). A syntax error raises ConfigError with its line and
    column. `line_offset` is added to every line: the line of the text's first line in
    an enclosing file, less one (a plan embedded in a study file as a block scalar).
    """
    if _FAST_LOADER is not None and not any(ch in text for ch in _EDITOR_INVISIBLE_BREAKS):
        try:
            return _parse_with(_FAST_LOADER, text, source, line_offset)
        except Exception:  # noqa: BLE001 - the pure-Python parser reports it as before
            pass
    return _parse_with(yaml.SafeLoader, text, source, line_offset)


def _parse_with(loader_class, text: str, source: str | None,
                line_offset: int) -> tuple[object, PositionMap, list[Problem]]:
    """parse_yaml with the given PyYAML loader class."""
    try:
        # the reader checks the characters at once: a control character raises here
        loader = loader_class(text)
    except yaml.YAMLError as exc:
        problem = yaml_error_problem(exc)
        position, character = getattr(exc, "position", None), getattr(exc, "character", None)
        if isinstance(position, int) and isinstance(character, int):  # a ReaderError
            start = text.rfind("\n", 0, position) + 1
            problem = Problem(
                path="",
                message=f"YAML syntax error: character #x{character:04x} is not allowed "
                "in a YAML file (control characters must be removed)",
                line=text.count("\n", 0, position) + 1 + line_offset,
                column=position - start + 1,
            )
        raise ConfigError([problem], source) from None
    try:
        try:
            node = _compose_checked(loader, source, line_offset)
            positions = PositionMap()
            duplicates: list[Problem] = []
            if node is None:
                return None, positions, duplicates
            positions.positions[()] = _mark(node, line_offset)
            _walk(node, (), positions.positions, duplicates, set(), SafeConstructor(), line_offset)
            data = loader.construct_document(node)
        except yaml.YAMLError as exc:
            problem = yaml_error_problem(exc)
            if problem.line is not None:
                problem.line += line_offset
            raise ConfigError([problem], source) from None
    finally:
        loader.dispose()
    return data, positions, duplicates
