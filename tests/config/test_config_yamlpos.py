"""Positions of YAML paths."""

from __future__ import annotations

import pytest

from drillsim.config.yamlpos import parse_yaml
from drillsim.errors import ConfigError

TEXT = """\
# a comment
a: 1
b:
  - {x: 1, y: [10, 20,
      30]}
  - z: 2
    w:
      deep: true
1: number key
"""


def test_positions_of_nested_paths():
    data, positions, duplicates = parse_yaml(TEXT)
    assert data["b"][0]["y"] == [10, 20, 30]
    assert duplicates == []
    assert positions.exact("a") == (2, 1)
    assert positions.exact("b.0") == (4, 5)
    assert positions.exact("b.0.x") == (4, 6)
    assert positions.exact("b.0.y.1") == (4, 20)
    assert positions.exact("b.0.y.2") == (5, 7)
    assert positions.exact("b.1.w.deep") == (8, 7)
    assert positions.exact(("b", 1, "z")) == (6, 5)
    assert positions.exact("1") == (9, 1)


def test_missing_path_falls_back_to_parent():
    _, positions, _ = parse_yaml(TEXT)
    assert positions.exact("b.1.w.missing") is None
    assert positions.line_of("b.1.w.missing") == 7
    assert positions.line_of("nothing.at.all") == 2  # the document itself


def test_duplicate_keys():
    _, _, duplicates = parse_yaml("a: 1\nb: 2\na: 3\n")
    assert len(duplicates) == 1
    assert duplicates[0].path == "a" and duplicates[0].line == 3
    assert "first given on line 1" in duplicates[0].message


def test_anchors_and_merge_keys():
    data, positions, duplicates = parse_yaml(
        "base: &b {od: 0.1, id: 0.05}\nitem:\n  <<: *b\n  od: 0.2\n"
    )
    assert data["item"] == {"od": 0.2, "id": 0.05}
    assert duplicates == []
    assert positions.line_of("item.od") == 4
    assert positions.line_of("item.id") == 2  # merged: the item itself


def test_recursive_alias_does_not_hang():
    _, positions, _ = parse_yaml("a: &x [1, *x]\n")
    assert positions.line_of("a.1") == 1


@pytest.mark.parametrize(
    "text, line",
    [("a: [1, 2\nb: 3\n", 2), ("a: 1\n  b: 2\n", 2), ("a: 'open\n", 2), ("? [a]\n: 1\n", 1)],
)
def test_syntax_errors_have_lines(text, line):
    with pytest.raises(ConfigError) as info:
        parse_yaml(text, "x.yaml")
    problem = info.value.problems[0]
    assert problem.line == line
    assert problem.message.startswith("YAML syntax error")
    assert "x.yaml" in str(info.value)


def test_lines_are_counted_as_an_editor_counts_them():
    """PyYAML also breaks lines at NEL (U+0085) and the Unicode line and paragraph
    separators; an editor shows them inside a line, so the line of a problem counts only
    '\\n' (found by tests/hardening/test_fuzz_plans: a key holding NEL put `string` on
    line 11 of a 10-line file)."""
    from drillsim.config.loader import load_plan_text
    from drillsim.errors import ConfigError

    for odd in ("\x85", "\u2028", "\u2029"):
        text = (f"name: '{odd}x'\ntrajectory: []\nwellbore:\n  ? '{odd} a'\n  : ? '{odd} b'\n"
                "    : null\nstring: 0\n")
        with pytest.raises(ConfigError) as caught:
            load_plan_text(text, "odd.yaml")
        lines = {p.path: (p.line, p.column) for p in caught.value.problems}
        assert lines["string"] == (7, 1), lines
        assert lines["wellbore"] == (3, 1), lines
