"""Fuzzing the field-data readers (issue 7.1): every generated CSV or LAS file either
reads or fails with FieldDataError (exit code 2) whose message names the file (and,
for a bad cell, the column and line); never another exception.

Files: random tables with canonical, unit-suffixed, unknown and duplicated headers,
shuffled columns, NaN tokens, text and huge or tiny numbers in numeric cells, short and
long rows, other delimiters, BOMs, CRLF, comment lines, truncation, empty and binary
files; mutations of the shipped twin files; small LAS files; random ``--column`` maps.
A file that reads also goes through `tuning.select_observations`; a handful of mutated
files go through `drillsim tune-friction`. All derandomized.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from drillsim import tuning
from drillsim.cli import app
from drillsim.errors import FieldDataError
from drillsim.fielddata import CANONICAL, SUFFIXES, FieldData, read_field_data

ROOT = Path(__file__).resolve().parents[2]
FIELDDATA = ROOT / "fielddata"
TWIN_PLAN = ROOT / "configs" / "twin_well.yaml"
TWIN_FILES = {name: (FIELDDATA / f"{name}.csv").read_text()
              for name in ("twin_broomstick", "twin_drilling_log")}

N_RANDOM = 400
N_BAD_CELL = 100
N_TWIN = 150
N_LAS = 60
N_FIT = 100
N_TUNE = 12
MIN_TOTAL = 500

COUNTS: Counter = Counter()

SETTINGS = {
    "deadline": None,
    "derandomize": True,  # the same cases on every CI run
    "database": None,
    "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large,
                              HealthCheck.filter_too_much],
}

# --------------------------------------------------------------------------- pieces
MISSING = ["", "NaN", "nan", "NA", "n/a", "null", "None", "-", "--", "-999.25", "-999.250",
           " ", "NAN"]
TEXT_CELLS = ["abc", "1.2.3", "12 kN", "1,5", "0x1F", "1e", "e5", "--1", "1e400", "-1e400",
              "inf", "-inf", "Infinity", "+", "TRUE", "#", "\"3\"", "'4'", "1_000", "١٢٣",
              "\u00a012", "12\u00a0", "½", "1e-400", "9" * 400, "nan(0x1)"]
BAD_SUFFIXES = ["tonnes", "kg", "psi", "degC", "furlong", "", "m_m", "per_h", "kN_m_s", "x",
                "KN", "KNM", "FT", "M", "m/s", "ft.lbf", "kN*m", "lbf*ft", "in", "mm"]
# cells that are not numbers for sure (TEXT_CELLS also holds cells that float() reads:
# '1_000', Arabic digits, a no-break space, a quoted number, and a comment mark '#')
NOT_NUMBERS = ["abc", "1.2.3", "12 kN", "0x1F", "1e", "e5", "--1", "1e400", "-1e400", "inf",
               "-inf", "Infinity", "+", "TRUE", "'4'", "9" * 400, "½", "nan(0x1)", "1..2"]
EXTRA_HEADERS = ["depth", "tvd_m", "time_s", "spp_kPa", "Depth", "HKLD", "WOB", "RPM", "TQA",
                 "md", "bit_depth", "hookload", "", " ", "md_m ", " md_m", "MD_M", "Md_m",
                 "hookload_kN.1", "surface_rpm_rpm", "wob", "rop", "comment"]

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
numbers = st.one_of(finite, st.floats(-1e4, 1e4), st.integers(-10**6, 10**6),
                    st.sampled_from([0.0, -0.0, 1e-300, 5e-324, 1e300, 1.7976931348623157e308,
                                     -1e300]))


def _number_text(x) -> str:
    return repr(x) if isinstance(x, float) else str(x)


clean_cells = st.one_of(numbers.map(_number_text), st.floats(0, 5e3).map(repr),
                        st.sampled_from(MISSING))
sane_cells = st.one_of(st.floats(0, 5e3).map(repr), st.integers(0, 5000).map(str),
                       st.floats(0, 5e3).map(lambda x: f"{x:.2f}"), st.sampled_from(MISSING))
cells = st.one_of(clean_cells, st.sampled_from(TEXT_CELLS), st.text(max_size=6))


@st.composite
def headers(draw, sane: bool = False) -> list[str]:
    """Column headers; `sane`: canonical names with suffixes of the right kind, once each."""
    names = []
    if sane or draw(st.integers(0, 9)) > 0:  # usually a depth column
        names.append(draw(st.sampled_from(["md", "bit_depth"])) + "_"
                     + draw(st.sampled_from(["m", "ft", "mm", "in", "cm"])))
    if sane:
        channels = draw(st.lists(st.sampled_from(sorted(set(CANONICAL) - {"md", "bit_depth"})),
                                 unique=True, min_size=1, max_size=7))
        names += [f"{c}_{draw(st.sampled_from(sorted(SUFFIXES[CANONICAL[c]])))}"
                  for c in channels]
        return draw(st.permutations(names))
    for _ in range(draw(st.integers(0, 7))):
        name = draw(st.sampled_from(sorted(CANONICAL)))
        kind = CANONICAL[name]
        choice = draw(st.integers(0, 9))
        if choice < 6:  # a suffix of the right kind
            names.append(f"{name}_{draw(st.sampled_from(sorted(SUFFIXES[kind])))}")
        elif choice < 8:  # a suffix of another kind, or garbage: wrong units
            other = draw(st.sampled_from(sorted(SUFFIXES)))
            suffix = draw(st.one_of(st.sampled_from(sorted(SUFFIXES[other])),
                                    st.sampled_from(BAD_SUFFIXES), st.text(max_size=5)))
            names.append(f"{name}_{suffix}")
        else:  # no suffix
            names.append(name)
    names += draw(st.lists(st.one_of(st.sampled_from(EXTRA_HEADERS), st.text(max_size=8)),
                           max_size=3))
    if names and draw(st.integers(0, 5)) == 0:  # a duplicated header
        names.append(draw(st.sampled_from(names)))
    return draw(st.permutations(names))  # shuffled columns


column_options = st.lists(st.one_of(
    st.sampled_from(["hookload=HKLD:klbf", "bit_depth=Depth:ft", "md=depth:m", "wob=WOB:kN",
                     "surface_torque=TQA:kN*m", "surface_rpm=RPM", "hookload=HKLD",
                     "md=md_m", "x", "=", "hookload=", "hookload=HKLD:", "nope=HKLD:kN",
                     "md=nothere:m", "hookload=HKLD:furlong", "hookload=HKLD:kN:kN",
                     "md=Depth:ft", "md=md_m:ft", "pick_up_hookload=hookload_kN:kN"]),
    st.builds(lambda c, h, u: f"{c}={h}:{u}", st.sampled_from(sorted(CANONICAL)),
              st.text(max_size=6), st.text(max_size=4)),
), max_size=3)


def _render(header: list[str], rows: list[list[str]], delimiter: str) -> str:
    lines = [delimiter.join(header)] + [delimiter.join(r) for r in rows]
    return "\n".join(lines) + "\n"


@st.composite
def csv_bytes(draw) -> tuple[bytes, str]:
    """(file contents, extension) of a random field table: a sane one (right units,
    numbers and missing cells) or one damaged in any way."""
    sane = draw(st.booleans())
    header = draw(headers(sane))
    n_rows = draw(st.integers(0, 25))
    width = len(header)
    cell = sane_cells if sane else draw(st.sampled_from([clean_cells, cells]))
    rows = []
    for _ in range(n_rows):
        row = [draw(cell) for _ in range(width)]
        shape = draw(st.integers(0, 19)) if not sane else 19
        if shape == 0 and row:
            row = row[:draw(st.integers(0, len(row) - 1))]  # a short row
        elif shape == 1:
            row = row + [draw(cells)]  # a long row
        rows.append(row)
    delimiter = draw(st.sampled_from([",", ";", "\t"] if sane else
                                     [",", ",", ",", ";", "\t", " ", "|"]))
    text = _render(header, rows, delimiter)
    if draw(st.integers(0, 7)) == 0:
        text = "# exported by a rig\n#\n\n" + text
    if draw(st.integers(0, 7)) == 0:
        text = text.replace("\n", "\r\n")
    if not sane and draw(st.integers(0, 4)) == 0:  # truncated: cut anywhere
        text = text[:draw(st.integers(0, len(text)))]
    data = text.encode("utf-8")
    damage = draw(st.integers(0, 19)) if not sane else 19
    if damage == 0:
        data = b"\xef\xbb\xbf" + data  # UTF-8 BOM
    elif damage == 1:
        data = data + b"\xff\xfe\x00bad"  # not UTF-8
    elif damage == 2:
        data = draw(st.binary(max_size=64))
    elif damage == 3:
        data = b""
    elif damage == 4:
        data = b"\n\n  \n# only comments\n"
    elif damage == 5:
        data = text.encode("utf-16")
    extension = draw(st.sampled_from([".csv", ".txt", ".CSV"] if sane else
                                     [".csv"] * 8 + [".txt", ".CSV", ".las", ""]))
    return data, extension


@st.composite
def bad_cell_files(draw) -> tuple[str, str, int]:
    """A valid broomstick table with one bad (non-numeric) cell: (text, header, line)."""
    header = ["bit_depth_m", "pick_up_hookload_kN", "slack_off_hookload_kN",
              "rotating_hookload_kN", "off_bottom_torque_kNm"]
    header = draw(st.permutations(header))
    n_rows = draw(st.integers(1, 20))
    rows = [[repr(300.0 + 10 * i)] + [_number_text(draw(st.floats(1, 1e3)))
                                      for _ in range(4)] for i in range(n_rows)]
    order = [["bit_depth_m", "pick_up_hookload_kN", "slack_off_hookload_kN",
              "rotating_hookload_kN", "off_bottom_torque_kNm"].index(h) for h in header]
    rows = [[r[j] for j in order] for r in rows]
    bad_row = draw(st.integers(0, n_rows - 1))
    bad_col = draw(st.integers(0, len(header) - 1))
    bad = draw(st.sampled_from(NOT_NUMBERS))
    rows[bad_row][bad_col] = bad
    return _render(header, rows, ","), header[bad_col], bad_row + 2


@st.composite
def twin_mutations(draw) -> str:
    """One of the shipped twin files, changed: shuffled columns, NaN and text injected,
    a column renamed to another unit, rows dropped or duplicated, truncated."""
    text = TWIN_FILES[draw(st.sampled_from(sorted(TWIN_FILES)))]
    lines = text.splitlines()
    table = [line.split(",") for line in lines]
    width = len(table[0])
    start = draw(st.integers(1, max(1, len(table) - 30)))
    table = [table[0]] + table[start:start + draw(st.integers(0, 30))]  # keep it short
    perm = draw(st.permutations(range(width)))
    table = [[row[j] if j < len(row) else "" for j in perm] for row in table]
    for _ in range(draw(st.integers(0, 6))):
        op = draw(st.sampled_from(["nan", "text", "unit", "drop_col", "dup_row", "huge",
                                   "negative"]))
        r = draw(st.integers(1, max(1, len(table) - 1))) if len(table) > 1 else 0
        c = draw(st.integers(0, len(table[0]) - 1)) if table[0] else 0
        if not table[0]:
            break
        if op == "nan" and r:
            table[r][c] = draw(st.sampled_from(MISSING))
        elif op == "text" and r:
            table[r][c] = draw(st.sampled_from(TEXT_CELLS))
        elif op == "unit":
            name = table[0][c].rsplit("_", 1)[0] if "_" in table[0][c] else table[0][c]
            table[0][c] = f"{name}_{draw(st.sampled_from(BAD_SUFFIXES + ['kN', 'klbf', 'ft']))}"
        elif op == "drop_col":
            table = [row[:c] + row[c + 1:] for row in table]
        elif op == "dup_row" and r:
            table.insert(r, list(table[r]))
        elif op == "huge" and r:
            table[r][c] = draw(st.sampled_from(["1e308", "-1e308", "1e-308", "0", "1e300"]))
        elif op == "negative" and r:
            table[r][c] = "-" + table[r][c].lstrip("-")
    text = "\n".join(",".join(row) for row in table) + "\n"
    if draw(st.integers(0, 4)) == 0:
        text = text[:draw(st.integers(0, len(text)))]
    return text


@st.composite
def las_files(draw) -> str:
    """A small LAS 2.0 file: random curves (mnemonics, units), rows, NULL values; or a
    sane one (a depth index, known mnemonics with units, numbers and NULLs)."""
    sane = draw(st.booleans())
    if sane:
        curves = ["DEPT"] + draw(st.lists(st.sampled_from(["HKLD", "WOB", "TQA", "RPM", "ROP"]),
                                          unique=True, min_size=1, max_size=5))
        unit_of = {"DEPT": ["M", "FT"], "HKLD": ["KLBF", "kN"], "WOB": ["KLBF", "kN"],
                   "TQA": ["kN.m", "KFT.LBF"], "RPM": ["RPM", ""], "ROP": ["M/HR", "FT/HR"]}
        units = [draw(st.sampled_from(unit_of[c])) for c in curves]
    else:
        curves = draw(st.lists(st.one_of(
            st.sampled_from(["DEPT", "BDEP", "HKLD", "WOB", "TQA", "RPM", "ROP", "TIME", "GR",
                             "md_m", "hookload_kN", "DEPTH"]),
            st.text(alphabet="ABCDEFGHXYZ_", min_size=1, max_size=5)), min_size=1, max_size=6))
        units = [draw(st.sampled_from(["M", "m", "FT", "ft", "KLBF", "klbf", "kN", "KNM",
                                       "kN.m", "RPM", "M/HR", "S", "", "furlong", "API",
                                       "kkk"])) for _ in curves]
    null = draw(st.sampled_from(["-999.25"] if sane else ["-999.25", "-9999", "0", "abc"]))
    value = (st.one_of(st.floats(0, 5e3).map(lambda x: f"{x:.3f}"), st.just(null)) if sane
             else st.one_of(numbers.map(_number_text),
                            st.sampled_from([null, "abc", "nan", "1e400"])))
    width = (len(curves), len(curves)) if sane else (len(curves), len(curves) + 1)
    rows = draw(st.lists(st.lists(value, min_size=width[0], max_size=width[1]),
                         min_size=2 if sane else 0, max_size=12))
    start = rows[0][0] if rows else "0"
    text = ("~Version\n VERS. 2.0 : CWLS LOG ASCII STANDARD\n WRAP. NO : one line per step\n"
            f"~Well\n STRT.M {start} : start\n STOP.M 1 : stop\n STEP.M 0 : step\n"
            f" NULL. {null} : null value\n WELL. FUZZ : well\n~Curve\n")
    text += "".join(f" {c}.{u} : curve {i}\n" for i, (c, u) in enumerate(zip(curves, units)))
    text += "~A\n" + "".join(" ".join(r) + "\n" for r in rows)
    if not sane and draw(st.integers(0, 4)) == 0:
        text = text[:draw(st.integers(0, len(text)))]
    return text


# --------------------------------------------------------------------------- the check
def check_file(path: Path, columns=()) -> str:
    """Read one field file (and select observations from it): FieldDataError or data,
    nothing else."""
    try:
        data = read_field_data(path, list(columns))
    except FieldDataError as exc:
        message = str(exc)
        assert message.strip(), "an error without a message"
        assert exc.exit_code == 2
        assert str(path) in message or "--column" in message, (
            f"the message does not name the file or the option: {message}")
        return "refused (read)"
    assert isinstance(data, FieldData)
    n = data.n_rows
    assert data.depth_name in ("bit_depth", "md")
    for name, values in data.values.items():
        assert values.shape == (n,) and values.dtype == np.float64, name
        assert not np.isinf(values).any(), f"{name}: an infinite value was read"
    try:
        obs = tuning.select_observations(data)
    except FieldDataError as exc:
        assert str(exc).strip()
        return "read, no observations"
    assert obs.n > 0
    return "read, observations"


def _write(folder: Path, name: str, data: bytes | str) -> Path:
    path = folder / name
    if isinstance(data, str):
        path.write_text(data, encoding="utf-8")
    else:
        path.write_bytes(data)
    return path


def _count(kind: str, outcome: str) -> None:
    COUNTS[kind] += 1
    COUNTS[f"{kind}: {outcome}"] += 1
    event(outcome)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fielddata")


# --------------------------------------------------------------------------- the tests
@settings(max_examples=N_RANDOM, **SETTINGS)
@given(case=csv_bytes(), columns=st.one_of(st.just([]), st.just([]), column_options))
def test_random_tables(case, columns, folder):
    data, extension = case
    path = _write(folder, f"random{extension}", data)
    _count("random", check_file(path, columns))


@settings(max_examples=N_BAD_CELL, **SETTINGS)
@given(case=bad_cell_files())
def test_bad_cell_is_named(case, folder):
    """Text in a numeric cell: the message names the column and the line."""
    text, header, line = case
    path = _write(folder, "bad_cell.csv", text)
    with pytest.raises(FieldDataError) as info:
        read_field_data(path)
    message = str(info.value)
    assert f"column {header!r}" in message and f"line {line}" in message, message
    _count("bad cell", "refused (read)")


@settings(max_examples=N_TWIN, **SETTINGS)
@given(text=twin_mutations())
def test_mutated_twin_files(text, folder):
    path = _write(folder, "twin.csv", text)
    _count("twin", check_file(path))


@settings(max_examples=N_LAS, **SETTINGS)
@given(text=las_files(), columns=st.one_of(st.just([]), column_options))
def test_las_files(text, columns, folder):
    path = _write(folder, "log.las", text)
    _count("las", check_file(path, columns))


@pytest.fixture(scope="module")
def twin():
    from drillsim.config.loader import load_plan
    from drillsim.trajectory import trajectory_from_config

    loaded = load_plan(TWIN_PLAN)
    return loaded.plan, trajectory_from_config(loaded.plan.trajectory, loaded.base_dir)


@settings(max_examples=N_FIT, **SETTINGS)
@given(text=twin_mutations())
def test_friction_fit(text, folder, twin):
    """The whole fit (select, check depths, fit, report) on mutated twin files: a
    result or FieldDataError."""
    plan, trajectory = twin
    path = _write(folder, "fit.csv", text)
    try:
        outcome = tuning.tune(plan, trajectory, read_field_data(path))
        report = tuning.result_dict(outcome)
    except FieldDataError as exc:
        assert str(exc).strip()
        COUNTS["fit: refused"] += 1
        return
    assert 0.0 <= report["mu_open"] <= 2.0 if report.get("mu_open") is not None else True
    COUNTS["fit: fitted"] += 1


# the cases the fuzzing found (each raised an unhandled exception before its fix)
REGRESSIONS = {
    "a value that overflows in SI": (
        "md_m,hookload_dan\n0.0,1.797693134862316e+307\n", "too large to convert"),
    "an implausible hookload": (
        "bit_depth_m,pick_up_hookload_kN\n2480,1e300\n2490,700\n", "not a plausible"),
    "an implausible bit diameter": (
        ("md_m,hookload_klbf,wob_klbf,surface_torque_kftlbf,bit_diameter_in\n"
         "2482,129.9,21.8,8.3,8.75\n2486,127.7,21.3,8.2,1e300\n"), "not a plausible"),
}


@pytest.mark.parametrize("name", sorted(REGRESSIONS))
def test_found_cases(name, folder, twin):
    text, needle = REGRESSIONS[name]
    path = _write(folder, "found.csv", text)
    plan, trajectory = twin
    with pytest.raises(FieldDataError, match=needle) as info:
        tuning.tune(plan, trajectory, read_field_data(path))
    assert str(path) in str(info.value) and "line" in str(info.value)


@settings(max_examples=N_TUNE, **SETTINGS)
@given(text=twin_mutations())
def test_tune_friction_command(text, folder):
    """`drillsim tune-friction` on mutated twin files: exit 0 or 2, never a traceback."""
    path = _write(folder, "tune.csv", text)
    result = CliRunner().invoke(app, ["tune-friction", str(TWIN_PLAN), str(path), "--json"])
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"{type(result.exception).__name__}: {result.exception}\n{text}")
    assert result.exit_code in (0, 2), (
        f"exit {result.exit_code}\nstderr: {result.stderr}\n{text}")
    assert "Traceback" not in result.output and "Traceback" not in result.stderr
    if result.exit_code == 2:
        assert result.stderr.startswith("drillsim: "), result.stderr
    COUNTS["tune"] += 1
    COUNTS[f"tune: exit {result.exit_code}"] += 1


def test_zz_enough_files():
    kinds = ("random", "bad cell", "twin", "las")
    if not all(COUNTS[k] for k in kinds):
        pytest.skip("only part of the module ran")
    total = sum(COUNTS[k] for k in kinds)
    summary = ", ".join(f"{k}: {v}" for k, v in sorted(COUNTS.items()))
    print(f"\nfuzzed field files: {total} ({summary})")
    assert total >= MIN_TOTAL, summary
    assert COUNTS["twin: read, observations"] > 10, summary  # mutations that still read
    assert COUNTS["random: refused (read)"] > 50, summary
    assert COUNTS["random: read, observations"] > 20, summary
    assert COUNTS["las: refused (read)"] < COUNTS["las"], summary  # some LAS files read

