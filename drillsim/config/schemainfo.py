"""What the pydantic schema allows at each dotted path.

The loader uses this to turn pydantic error locations into YAML paths and to suggest
keys; the overrides use it to check `--set` paths and to list every valid path. All of
it is derived from the models in `schema.py`, so a field added there is known here.
"""

from __future__ import annotations

import types
import typing
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache

from pydantic import BaseModel

from drillsim.config.schema import WellPlan


@dataclass(frozen=True)
class Node:
    """One place in the schema: a model, a list, a union of models chosen by `type`, or a
    scalar (anything else: numbers, strings, literals)."""

    kind: str  # "model" | "list" | "union" | "scalar"
    model: type[BaseModel] | None = None
    item: Node | None = None
    members: tuple[tuple[str, type[BaseModel]], ...] = field(default=())

    # ------------------------------------------------------------------ models
    def models(self) -> list[type[BaseModel]]:
        if self.kind == "model":
            return [self.model]
        if self.kind == "union":
            return list(dict.fromkeys(m for _, m in self.members))
        return []

    def member_for(self, item: object) -> type[BaseModel] | None:
        """The model that validates `item` (a union member chosen by its `type`)."""
        if self.kind == "model":
            return self.model
        if self.kind == "union" and isinstance(item, dict):
            return dict(self.members).get(item.get("type"))
        return None

    def fields(self, item: object = None) -> dict[str, Node]:
        """Allowed keys -> schema node. For a union, the keys of the member chosen by the
        item's `type`, or of every member when the type is unknown."""
        chosen = self.member_for(item)
        models = [chosen] if chosen is not None else self.models()
        out: dict[str, Node] = {}
        for model in models:
            for name, node in _fields_of(model).items():
                out.setdefault(name, node)
        return out

    def type_tags(self) -> tuple[str, ...]:
        """Values of the `type` key that select a list item (component or section type)."""
        if self.kind == "union":
            return tuple(tag for tag, _ in self.members)
        if self.kind == "model":
            return _literal_values(self.model, "type")
        return ()


@lru_cache(maxsize=None)
def _fields_of(model: type[BaseModel]) -> dict[str, Node]:
    """A model's keys -> schema node (the schema does not change while the program runs:
    worked out once per model, not at every override; do not modify the result)."""
    return {name: node_for(info.annotation) for name, info in model.model_fields.items()}


def _literal_values(model: type[BaseModel], name: str) -> tuple[str, ...]:
    info = model.model_fields.get(name)
    if info is None:
        return ()
    if typing.get_origin(info.annotation) is typing.Literal:
        return tuple(str(v) for v in typing.get_args(info.annotation))
    return ()


def _is_model(tp: object) -> bool:
    return isinstance(tp, type) and issubclass(tp, BaseModel)


def node_for(annotation: object) -> Node:
    """Schema node of a type annotation (Optional and Annotated are seen through)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return node_for(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1:
            return node_for(args[0])
        if args and all(_is_model(a) for a in args):
            members = tuple((tag, m) for m in args for tag in _literal_values(m, "type"))
            return Node("union", members=members)
        return Node("scalar")
    if origin in (list, tuple, Sequence):
        args = typing.get_args(annotation)
        return Node("list", item=node_for(args[0]) if args else Node("scalar"))
    if _is_model(annotation):
        return Node("model", model=annotation)
    return Node("scalar")


ROOT = node_for(WellPlan)


@dataclass
class Location:
    """A pydantic error location read against the schema."""

    path: tuple[object, ...]  # the YAML path (keys and list indices)
    parent: Node | None  # schema node holding the last key (for key suggestions)
    union: Node | None = None  # the tagged union the path went through last, if any
    tag: str | None = None  # the union tag pydantic chose (the component type)


def clean_loc(loc: Sequence[object]) -> Location:
    """A pydantic error location -> the YAML path and the schema around it.

    Drops what pydantic inserts that is not in the YAML: the discriminator tag of a
    tagged union (``('string', 0, 'drill_pipe', 'od')`` -> ``('string', 0, 'od')``) and
    internal validator names below scalars.
    """
    out = Location(path=(), parent=None)
    path: list[object] = []
    node: Node | None = ROOT
    for part in loc:
        if node is None:  # below a key the schema does not know: keep the rest verbatim
            path.append(part)
            continue
        if node.kind == "union" and isinstance(part, str) and part in dict(node.members):
            out.union, out.tag = node, part
            node = Node("model", model=dict(node.members)[part])
            continue
        if node.kind in ("model", "union"):
            out.parent = node
            path.append(part)
            node = node.fields().get(part) if isinstance(part, str) else None
            continue
        if node.kind == "list":
            out.parent = node
            path.append(part)
            node = node.item if isinstance(part, int) else None
            continue
        break  # a scalar: whatever pydantic adds below it is internal
    out.path = tuple(path)
    return out


def allowed_keys(parent: Node | None) -> list[str]:
    if parent is None or parent.kind not in ("model", "union"):
        return []
    return list(parent.fields())


def types_with_key(node: Node | None, key: str) -> list[str]:
    """The `type` values of the union members that accept `key` (for hints)."""
    if node is None or node.kind != "union":
        return []
    return [tag for tag, model in node.members if key in model.model_fields]
