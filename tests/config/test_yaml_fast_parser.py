"""parse_yaml reads a document with libyaml's parser when it can (about 8x faster than
PyYAML's own) and must give what the pure-Python parser gives: the same values, the same
line and column of every key and value, the same duplicate-key problems; anything the
fast parser cannot read, and every document with line breaks editors do not show, goes
through the pure-Python parser, so every error keeps its message and position."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from drillsim.config import yamlpos
from drillsim.config.yamlpos import parse_yaml

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(p for p in (ROOT / "configs").rglob("*.yaml"))

pytestmark = pytest.mark.skipif(not getattr(yaml, "__with_libyaml__", False),
                                reason="PyYAML built without libyaml: one parser only")

TRICKY = [
    # anchors and aliases, flow and block styles, quoting, unicode, a duplicate key
    "a: &x {b: 1, c: [1, 2, {d: e}]}\nf: *x\ng: 'it''s'\nh: \"caf\\u00e9\"\n",
    "name: Brønnøysund – µ\nlist:\n  - 1.5e3\n  - ~\n  - yes\n  - 0x1f\nname: twice\n",
    "text: |\n  line one\n  line two\nfolded: >\n  a\n  b\nafter: 3\n",
    "string:\n  - {type: drill_pipe, length: 820, od: \"4.5 in\"}\n  -   {type: bit}\n",
    "# only a comment\n",
    "",
]


def _both(text: str):
    fast = yamlpos._parse_with(yaml.CSafeLoader, text, "t.yaml", 3)
    slow = yamlpos._parse_with(yaml.SafeLoader, text, "t.yaml", 3)
    return fast, slow


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_shipped_plan_and_study_reads_the_same(path):
    fast, slow = _both(path.read_text(encoding="utf-8"))
    assert fast[0] == slow[0]
    assert fast[1].positions == slow[1].positions and len(slow[1].positions) > 5
    assert [(p.path, p.message, p.line, p.column) for p in fast[2]] == \
        [(p.path, p.message, p.line, p.column) for p in slow[2]]


@pytest.mark.parametrize("text", TRICKY)
def test_tricky_documents_read_the_same(text):
    fast, slow = _both(text)
    assert fast[0] == slow[0]
    assert fast[1].positions == slow[1].positions
    assert [(p.path, p.message, p.line, p.column) for p in fast[2]] == \
        [(p.path, p.message, p.line, p.column) for p in slow[2]]


def test_parse_yaml_takes_the_fast_parser_for_a_plain_document(monkeypatch):
    used = []
    real = yamlpos._parse_with
    monkeypatch.setattr(yamlpos, "_parse_with",
                        lambda cls, *a: used.append(cls) or real(cls, *a))
    parse_yaml("a: 1\n")
    assert used == [yaml.CSafeLoader]
    used.clear()
    parse_yaml("a: 1\u2028b: 2\n")  # a LINE SEPARATOR: the pure-Python parser alone
    assert used == [yaml.SafeLoader]


@pytest.mark.parametrize("text", ["a: [1, 2\nb: 3\n", "a: 1\n  b: 2\n", "a: \x07\n"])
def test_an_error_is_the_pure_python_parsers(text, monkeypatch):
    with pytest.raises(Exception) as fast_path:
        parse_yaml(text)
    monkeypatch.setattr(yamlpos, "_FAST_LOADER", None)
    with pytest.raises(Exception) as slow_path:
        parse_yaml(text)
    assert type(fast_path.value) is type(slow_path.value)
    assert str(fast_path.value) == str(slow_path.value)
    problems = getattr(fast_path.value, "problems", None)
    if problems is not None:
        assert [(p.message, p.line, p.column) for p in problems] == \
            [(p.message, p.line, p.column) for p in slow_path.value.problems]
