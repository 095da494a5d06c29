"""The one table reader (drillsim.fieldfile) and the one rule for relative file names
(drillsim.paths): rows with their file lines, comments, delimiters, unit suffixes, the
errors each caller words, and the agitator force table read as the run reads it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drillsim.errors import ConfigError
from drillsim.fieldfile import (
    TableFileError,
    read_force_table,
    read_survey,
    read_table,
    split_rows,
    split_unit_suffix,
)
from drillsim.paths import resolve_relative

ROOT = Path(__file__).resolve().parents[1]
FORCE_TABLE = ROOT / "fielddata" / "agitator_force_table.csv"


# --------------------------------------------------------------------------- rows
def test_rows_keep_their_file_lines_and_skip_comments_and_blank_lines():
    text = "# exported by a rig\n\nmd_m;hookload_kN\n  # a note\n1;2\n\n3 ; 4\n"
    assert split_rows(text) == [(3, ["md_m", "hookload_kN"]), (5, ["1", "2"]),
                                (7, ["3", "4"])]


@pytest.mark.parametrize("header,delimiter", [("a,b;c", ","), ("a;b\tc", ";"),
                                              ("a\tb", "\t"), ("a b", ",")])
def test_the_delimiter_is_the_first_the_header_has(header, delimiter):
    rows = split_rows(f"{header}\n1{delimiter}2\n")
    assert rows[1][1] == ["1", "2"]


def test_a_stray_quote_does_not_swallow_the_lines_after_it():
    rows = split_rows('md_m,x\n"1,2\n3,4\n')
    assert [line for line, _ in rows] == [1, 2, 3]
    assert rows[2][1] == ["3", "4"]


def test_read_table_header_rows_and_empty_files(tmp_path):
    p = tmp_path / "t.csv"
    p.write_bytes(b"\xef\xbb\xbfmd_m,wob_kN\r\n1,2\r\n")  # a BOM and CRLF
    table = read_table(p)
    assert (table.header_line, table.header, table.rows) == (1, ["md_m", "wob_kN"],
                                                             [(2, ["1", "2"])])
    p.write_text("\n# nothing\n")
    assert read_table(p).empty


@pytest.mark.parametrize("make,reason", [
    (lambda d: d / "none.csv", "missing"),
    (lambda d: d, "folder"),
    (lambda d: (d / "bin.csv").write_bytes(b"\xff\xfe\x00\x81") and d / "bin.csv", "encoding"),
])
def test_file_errors_carry_a_reason_that_callers_word(tmp_path, make, reason):
    with pytest.raises(TableFileError) as info:
        read_table(make(tmp_path))
    assert info.value.reason == reason
    text = info.value.message({reason: "{path}: {strerror} | {cause}"})
    assert text.startswith(str(info.value.path))


@pytest.mark.parametrize("header,expected", [
    ("hookload_kN", ("hookload", "kN")),
    ("pick_up_hookload_klbf", ("pick_up_hookload", "klbf")),  # the longer name wins
    (" Hookload_KN ", ("hookload", "KN")),  # case-insensitive, suffix as written
    ("hookload", ("hookload", None)),
    ("hookload_", ("hookload", "")),
    ("hook_kN", None),
])
def test_unit_suffixed_headers(header, expected):
    assert split_unit_suffix(header, ["hookload", "pick_up_hookload", "md"]) == expected


# --------------------------------------------------------------------------- survey
def test_survey_with_comments_and_semicolons(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text("# from the directional report\nazi_deg;md_m;inc_deg\n0;0;0\n;;\n45;900;30\n")
    md, inc, azi = read_survey(p)
    assert md.tolist() == [0.0, 900.0] and inc.tolist() == [0.0, 30.0]
    assert azi.tolist() == [0.0, 45.0]


def test_survey_bad_value_names_its_line(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text("md_m,inc_deg,azi_deg\n0,0,0\n\n900,x,0\n")
    with pytest.raises(ValueError, match="line 4: column inc_deg has non-numeric value 'x'"):
        read_survey(p)


# --------------------------------------------------------------------------- force table
def test_force_table_is_read_in_seconds_and_newtons():
    t, f = read_force_table(FORCE_TABLE)
    assert t.size >= 2 and np.all(np.diff(t) > 0)
    header = FORCE_TABLE.read_text().splitlines()[0]
    first = FORCE_TABLE.read_text().splitlines()[1].split(",")
    scale = 1e3 if "force_kN" in header else 1.0
    assert t[0] == float(first[0]) and f[0] == float(first[1]) * scale
    t1, f1 = read_force_table(FORCE_TABLE.name, FORCE_TABLE.parent)  # relative to the plan
    assert np.array_equal(t1, t) and np.array_equal(f1, f)


@pytest.mark.parametrize("text, message", [
    ("time_s,force_kN\n", "has no rows"),
    ("time_s,thrust_kN\n0,1\n1,2\n", "needs columns time_s and force_kN (or force_N); "
                                       "found time_s, thrust_kN"),
    ("time_s,force_N\n0,1\n0.1,abc\n", "non-numeric value"),
    ("time_s,force_kN\n0,1\n0,2\n", "strictly increasing time_s"),
    ("time_s,force_kN\n0,1\n", "need at least 2 rows"),
    (None, "cannot read"),
])
def test_bad_force_tables_name_the_field_and_the_problem(tmp_path, text, message):
    path = tmp_path / "table.csv"
    if text is not None:
        path.write_text(text)
    with pytest.raises(ConfigError) as caught:
        read_force_table(path)
    problem = caught.value.problems[0]
    assert problem.path == "string.agitator.force_table"
    assert message in problem.message and str(path) in problem.message


# --------------------------------------------------------------------------- paths
def test_relative_names_resolve_against_the_naming_file_folder(tmp_path):
    assert resolve_relative("a/b.csv", tmp_path) == tmp_path / "a" / "b.csv"
    assert resolve_relative(tmp_path / "x.csv", "/elsewhere") == tmp_path / "x.csv"
    assert resolve_relative("~/x.csv", tmp_path) == Path.home() / "x.csv"
    assert resolve_relative("x.csv", None) == Path("x.csv")
    assert resolve_relative("../x.csv", tmp_path) == tmp_path / ".." / "x.csv"  # as joined
