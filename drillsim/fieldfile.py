"""The one reader of the CSV tables drillsim is given: survey stations, agitator force
tables, agitator bench data, and (through `drillsim.fielddata`) field data for friction
tuning.

Conventions shared by every table
---------------------------------
- UTF-8 text, a byte-order mark allowed; blank lines and lines starting with ``#`` are
  skipped; the first other line is the header.
- The delimiter is the first of ``,`` ``;`` and tab that the header contains (``,`` when
  it has none); every line is split on its own, so a stray quote cannot swallow the
  lines after it. Cells and headers are stripped of surrounding blanks.
- Every row keeps its file line number, for messages.
- A column named ``<quantity>_<unit>`` carries its unit in the suffix (``md_m``,
  ``hookload_klbf``, ``flow_rate_gpm``, ``time_s``): `split_unit_suffix`.
- A relative file name is resolved against the folder of the file that names it
  (`drillsim.paths.resolve_relative`).

Each kind of table words its own messages (they name its options and fixes), so
`read_table` raises `TableFileError` and the caller renders it from its own templates.
"""

from __future__ import annotations

import csv
import difflib
import io
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drillsim.errors import ConfigError, FieldDataError, Problem
from drillsim.paths import resolve_relative
from drillsim.units import si_factor

DELIMITERS = (",", ";", "\t")


# --------------------------------------------------------------------------- text and rows
class TableFileError(Exception):
    """A table file that cannot be read as text.

    `reason` is "missing" (no such file), "folder" (a directory), "encoding" (not UTF-8)
    or "unreadable" (any other OS or CSV error); `cause` is the original exception.
    """

    def __init__(self, path: Path, reason: str, cause: Exception):
        super().__init__(f"{path}: {cause}")
        self.path = path
        self.reason = reason
        self.cause = cause

    def message(self, templates: Mapping[str, str]) -> str:
        """The caller's text for this reason. Fields: {path}, {cause} (the exception's
        text), {strerror} (the OS error text without the errno and file name)."""
        strerror = getattr(self.cause, "strerror", None) or self.cause
        return templates[self.reason].format(path=str(self.path), cause=self.cause,
                                             strerror=strerror)


@dataclass
class Table:
    """The rows of a table file: the header and the data rows, with their file lines."""

    path: Path
    header_line: int  # 0 when the file has no line that is not blank or a comment
    header: list[str]
    rows: list[tuple[int, list[str]]]  # (file line, cells) of every data row

    @property
    def empty(self) -> bool:
        return self.header_line == 0


MAX_TABLE_BYTES = 256 * 1024 * 1024  # a 1e6-row field log is about 60 MB


def _check_regular(p: Path) -> None:
    """OSError unless `p` is a regular file of at most MAX_TABLE_BYTES: a FIFO would
    block the read until a writer comes, a device (/dev/zero) or a sparse file of
    gigabytes would be read into memory. A missing file or a folder pass through (the
    read says so)."""
    import stat

    try:
        st = p.stat()
    except OSError:
        return
    if stat.S_ISDIR(st.st_mode):
        return
    if not stat.S_ISREG(st.st_mode):
        raise OSError(f"{p} is not a regular file (a device, FIFO or socket)")
    if st.st_size > MAX_TABLE_BYTES:
        raise OSError(f"{p} is {st.st_size / 1e6:.0f} MB, more than the "
                      f"{MAX_TABLE_BYTES // (1024 * 1024)} MB a table file may be")


def read_text(path: Path | str) -> str:
    """The file as text (UTF-8, a byte-order mark dropped); TableFileError otherwise."""
    p = Path(path)
    try:
        _check_regular(p)
        return p.read_text(encoding="utf-8-sig")
    except FileNotFoundError as exc:
        raise TableFileError(p, "missing", exc) from None
    except IsADirectoryError as exc:
        raise TableFileError(p, "folder", exc) from None
    except UnicodeDecodeError as exc:
        raise TableFileError(p, "encoding", exc) from None
    except OSError as exc:
        raise TableFileError(p, "unreadable", exc) from None


def split_rows(text: str) -> list[tuple[int, list[str]]]:
    """(file line, stripped cells) of every line that is neither blank nor a comment;
    the first is the header, whose delimiter splits every line."""
    lines = [(number, line) for number, line in enumerate(text.splitlines(), start=1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        return []
    header_text = lines[0][1]
    delimiter = next((d for d in DELIMITERS if d in header_text), ",")
    rows = []
    for number, line in lines:
        try:
            cells = next(csv.reader(io.StringIO(line), delimiter=delimiter))
        except csv.Error as exc:  # a field beyond csv's size limit
            raise csv.Error(f"line {number}: {exc}") from None
        rows.append((number, [cell.strip() for cell in cells]))
    return rows


def read_table(path: Path | str) -> Table:
    """Read a table file into its header and data rows; TableFileError when the file
    cannot be read (an empty file gives a Table with `empty` True)."""
    p = Path(path)
    text = read_text(p)
    try:
        rows = split_rows(text)
    except csv.Error as exc:
        raise TableFileError(p, "unreadable", exc) from None
    if not rows:
        return Table(p, 0, [], [])
    header_line, header = rows[0]
    return Table(p, header_line, header, rows[1:])


def split_unit_suffix(header: str, names: Iterable[str]) -> tuple[str, str | None] | None:
    """(name, suffix) when `header` is one of `names` followed by ``_<unit>``; (name, None)
    when it is the bare name; None when it names none of them. Case-insensitive; the
    suffix is returned as written; longer names match first (``hookload`` does not take
    ``hookload_kN`` from ``pick_up_hookload_kN``)."""
    text = header.strip()
    low = text.lower()
    for name in sorted(names, key=len, reverse=True):
        if low == name:
            return name, None
        if low.startswith(name + "_"):
            return name, text[len(name) + 1:]
    return None


def column(table: Table, index: int) -> list[tuple[int, str]]:
    """(file line, cell) of one column; a short row gives an empty cell."""
    return [(line, cells[index] if index < len(cells) else "") for line, cells in table.rows]


# --------------------------------------------------------------------------- survey stations
SURVEY_COLUMNS = ("md_m", "inc_deg", "azi_deg")


def read_survey(path: Path | str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Survey stations from a CSV file with a header row: (md m, inclination deg,
    azimuth deg) as float64 arrays.

    Required columns (any order, extra columns ignored): md_m, inc_deg, azi_deg. Raises
    ValueError for a missing file, missing columns, a non-numeric or non-finite value
    (with its line number) and fewer than 2 stations.
    """
    p = Path(path)
    name = repr(str(p))
    if not p.is_file():
        raise ValueError(f"survey file {name} does not exist or is not a file")
    try:
        table = read_table(p)
    except TableFileError as exc:
        raise ValueError(f"survey file {name} cannot be read: {exc.cause}") from None
    if table.empty:
        raise ValueError(f"survey file {name} is empty (expected a header row)")
    names = table.header
    missing = [c for c in SURVEY_COLUMNS if c not in names]
    if missing:
        raise ValueError(
            f"survey file {name}: missing column(s) {missing}; found columns {names}, "
            f"expected {list(SURVEY_COLUMNS)} (extra columns are ignored)"
        )
    duplicated = [c for c in SURVEY_COLUMNS if names.count(c) > 1]
    if duplicated:
        raise ValueError(f"survey file {name}: column(s) {duplicated} appear more than once")
    index = [names.index(c) for c in SURVEY_COLUMNS]
    values = []
    for line, cells in table.rows:
        if not any(cells):
            continue  # a row of empty cells
        record = []
        for col, k in zip(SURVEY_COLUMNS, index):
            text = cells[k] if k < len(cells) else ""
            try:
                value = float(text)
            except ValueError:
                raise ValueError(
                    f"survey file {name} line {line}: column {col} has non-numeric "
                    f"value {text!r}"
                ) from None
            if not math.isfinite(value):
                raise ValueError(
                    f"survey file {name} line {line}: column {col} is not finite ({text!r})"
                )
            record.append(value)
        values.append(record)
    if len(values) < 2:
        raise ValueError(
            f"survey file {name}: at least 2 stations are needed, found {len(values)}"
        )
    stations = np.array(values, dtype=np.float64)
    return stations[:, 0].copy(), stations[:, 1].copy(), stations[:, 2].copy()


# --------------------------------------------------------------------------- force table
FORCE_TABLE_WHERE = "string.agitator.force_table"
FORCE_COLUMNS = {"force_kN": 1e3, "force_N": 1.0}  # header -> N per unit of the column


def read_force_table(path: Path | str, base_folder: Path | str | None = None
                     ) -> tuple[np.ndarray, np.ndarray]:
    """An agitator force-time table: CSV with `time_s` and `force_kN` (or `force_N`).

    One period (or several), times strictly increasing; returned as (times s, forces N).
    A relative `path` is read from `base_folder` (the plan's folder) when given. Raises
    ConfigError at string.agitator.force_table, with the messages of the run's own
    reader (drillsim/model.py), which this replaces.
    """
    path = resolve_relative(path, base_folder) if base_folder is not None else path

    def problem(text: str) -> ConfigError:
        return ConfigError([Problem(FORCE_TABLE_WHERE, text)])

    try:
        table = read_table(path)
    except TableFileError as exc:
        raise problem(f"cannot read {path}: {exc.cause}") from None
    if table.empty or not table.rows:
        raise problem(f"{path} has no rows")
    header = table.header
    force_col = next((c for c in FORCE_COLUMNS if c in header), None)
    if "time_s" not in header or force_col is None:
        raise problem(f"{path} needs columns time_s and force_kN (or force_N); "
                      f"found {', '.join(header)}")
    try:
        t = np.array([float(cell) for _, cell in column(table, header.index("time_s"))])
        f = np.array([float(cell) for _, cell in column(table, header.index(force_col))]) \
            * FORCE_COLUMNS[force_col]
    except ValueError as exc:
        raise problem(f"{path}: non-numeric value ({exc})") from None
    if t.size < 2 or np.any(np.diff(t) <= 0) or not np.all(np.isfinite(f)):
        raise problem(f"{path}: need at least 2 rows with strictly increasing time_s and "
                      f"finite forces")
    return t, f


# --------------------------------------------------------------------------- agitator bench data
# quantity -> (pint unit of each accepted column suffix, SI unit, required)
QUANTITIES: dict[str, tuple[dict[str, str], str, bool]] = {
    "flow_rate": ({"gpm": "gpm", "L_per_min": "L/min", "L_per_s": "L/s",
                   "m3_per_s": "m**3/s", "m3_per_min": "m**3/min", "m3_per_h": "m**3/hour"},
                  "m3/s", True),
    "frequency": ({"Hz": "Hz"}, "Hz", True),
    "force_amplitude": ({"kN": "kN", "N": "N", "lbf": "lbf", "klbf": "klbf"}, "N", True),
    "pressure_drop": ({"kPa": "kPa", "psi": "psi", "Pa": "Pa", "MPa": "MPa", "bar": "bar"},
                      "Pa", False),
}
MAX_LISTED = 8  # bad rows named in one message
BENCH_READ_MESSAGES = {
    "missing": "{path}: no such file",
    "folder": "{path} is a directory, not a CSV file",
    "encoding": "{path} is not a UTF-8 text (CSV) file",
    "unreadable": "cannot read {path}: {strerror}",
}


def _expected_text() -> str:
    parts = []
    for name, (units, _, required) in QUANTITIES.items():
        text = f"{name}_{{{'|'.join(units)}}}" if len(units) > 1 else f"{name}_{next(iter(units))}"
        parts.append(text if required else f"optional {text}")
    return ", ".join(parts)



@dataclass
class BenchData:
    """Bench measurements in SI (m3/s, Hz, N, Pa), one entry per row of the file."""

    source: str
    flow_rate: np.ndarray
    frequency: np.ndarray
    force_amplitude: np.ndarray
    pressure_drop: np.ndarray | None
    columns: dict[str, str]  # quantity -> column name used
    units: dict[str, str]  # quantity -> unit suffix of that column (e.g. "gpm")
    lines: list[int] = field(default_factory=list)  # file line of each row

    @property
    def n_points(self) -> int:
        return int(self.flow_rate.size)

    def unit_label(self, quantity: str) -> str:
        """The unit of the file's column, for people: 'gpm', 'L/min', 'm3/s', 'kN'."""
        return QUANTITIES[quantity][0][self.units[quantity]].replace("**", "").replace("hour", "h")

    def display(self, quantity: str, values_si) -> np.ndarray:
        """`values_si` converted back to the unit of the file's column."""
        unit = QUANTITIES[quantity][0][self.units[quantity]]
        return np.asarray(values_si, dtype=float) / si_factor(unit)


def _match_columns(header: list[str]) -> tuple[dict[str, tuple[int, str]], list[str]]:
    """quantity -> (column index, unit suffix as written in the table); and problems."""
    found: dict[str, list[tuple[int, str, str]]] = {q: [] for q in QUANTITIES}
    problems: list[str] = []
    for index, name in enumerate(header):
        split = split_unit_suffix(name, QUANTITIES)
        if split is None:
            continue
        quantity, suffix = split[0], split[1] or ""
        units = QUANTITIES[quantity][0]
        by_lower = {u.lower(): u for u in units}
        if suffix.lower() in by_lower:
            found[quantity].append((index, name, by_lower[suffix.lower()]))
        elif not suffix:
            problems.append(
                f"column {name!r} has no unit suffix; rename it to one of "
                + ", ".join(f"{quantity}_{u}" for u in units))
            found[quantity].append((index, name, ""))  # present, but unusable
        else:
            problems.append(
                f"column {name!r}: unknown unit {suffix!r} for {quantity}; "
                f"use one of " + ", ".join(f"{quantity}_{u}" for u in units)
                + " (convert the values if needed)")
            found[quantity].append((index, name, ""))  # present, but unusable
    chosen: dict[str, tuple[int, str]] = {}
    missing = []
    for quantity, (units, _, required) in QUANTITIES.items():
        hits = found[quantity]
        if len(hits) > 1:
            problems.append(
                f"{len(hits)} columns give {quantity} ("
                + ", ".join(repr(h[1]) for h in hits) + "); keep one")
        elif len(hits) == 1 and hits[0][2]:
            chosen[quantity] = (hits[0][0], hits[0][2])
        elif not hits and required:
            missing.append(quantity)
    matched = {h[0] for hits in found.values() for h in hits}
    hints = _rename_hints([(i, h) for i, h in enumerate(header) if i not in matched and h],
                          missing)
    for quantity in missing:
        names = [f"{quantity}_{u}" for u in QUANTITIES[quantity][0]]
        hint = f"; rename {hints[quantity]!r}?" if quantity in hints else ""
        problems.append(f"missing a {quantity} column: expected one of {', '.join(names)}{hint}")
    if missing:
        shown = ", ".join(repr(h) for h in header) if any(header) else "none"
        problems.append(f"found columns: {shown}; expected: {_expected_text()}")
    return chosen, problems


def _rename_hints(columns: list[tuple[int, str]], missing: list[str]) -> dict[str, str]:
    """Missing quantity -> the unmatched column that looks most like it (each column
    suggested once): 'freq_Hz' for frequency, 'force_kgf' for force_amplitude."""
    scored = []
    for _, name in columns:
        lower = name.lower()
        stem = lower.rsplit("_", 1)[0] if "_" in lower else lower
        for quantity in missing:
            score = difflib.SequenceMatcher(None, stem, quantity).ratio()
            first = lower.split("_")[0]
            if len(first) >= 3 and quantity.split("_")[0].startswith(first):
                score = max(score, 0.8 + 0.01 * len(first))
            if score >= 0.6:
                scored.append((score, name, quantity))
    hints: dict[str, str] = {}
    used: set[str] = set()
    for score, name, quantity in sorted(scored, reverse=True):
        if quantity not in hints and name not in used:
            hints[quantity] = name
            used.add(name)
    return hints



def read_bench(path: Path | str) -> BenchData:
    """Read an agitator bench CSV file; every value converted to SI.

    Columns (any order, names case-insensitive, extra columns ignored):
    flow_rate_{gpm|L_per_min|L_per_s|m3_per_s|m3_per_min|m3_per_h}, frequency_Hz,
    force_amplitude_{kN|N|lbf|klbf} and optionally pressure_drop_{kPa|psi|Pa|MPa|bar}.
    Blank lines and lines starting with '#' are skipped.
    """
    path = Path(path)
    source = str(path)
    try:
        table = read_table(path)
    except TableFileError as exc:
        raise FieldDataError(exc.message(BENCH_READ_MESSAGES)) from None
    if table.empty:
        raise FieldDataError(
            f"{source}: the file is empty; expected a header line with the columns "
            f"{_expected_text()} and one row per measurement")
    header_line, header = table.header_line, table.header
    chosen, problems = _match_columns(header)
    if problems:
        raise FieldDataError(_format(source, "cannot use the columns", problems))

    values: dict[str, list[float]] = {q: [] for q in chosen}
    lines: list[int] = []
    bad: list[str] = []
    for number, cells in table.rows:
        row: dict[str, float] = {}
        for quantity, (index, _) in chosen.items():
            name = header[index]
            cell = cells[index] if index < len(cells) else ""
            if cell == "" and not QUANTITIES[quantity][2]:
                row[quantity] = math.nan  # optional column: this row is left out of its fit
                continue
            if cell == "":
                bad.append(f"line {number}: {name} is empty")
                continue
            try:
                value = float(cell)
            except ValueError:
                bad.append(f"line {number}: {name} = {cell!r} is not a number")
                continue
            if not math.isfinite(value):
                bad.append(f"line {number}: {name} = {cell!r} is not finite")
                continue
            row[quantity] = value
        if len(row) == len(chosen):
            for quantity, value in row.items():
                values[quantity].append(value)
            lines.append(number)
    if bad:
        raise FieldDataError(_format(source, "bad values", bad, "fix or delete these rows"))
    if not lines:
        raise FieldDataError(f"{source}: the header (line {header_line}) is followed by no data "
                             "rows; add one row per measured flow rate")

    si = {q: np.asarray(v, dtype=float) * si_factor(QUANTITIES[q][0][chosen[q][1]])
          for q, v in values.items()}
    flow_col = header[chosen["flow_rate"][0]]
    nonpos = [f"line {n}: {flow_col} = {v:g}" for n, v, s in
              zip(lines, values["flow_rate"], si["flow_rate"]) if s <= 0.0]
    if nonpos:
        raise FieldDataError(_format(
            source, "non-positive flow rate", nonpos,
            "every row must be a test at a positive flow rate; delete the rows at zero "
            "or negative flow (the flow laws pass through the origin by construction)"))
    negative = []
    for quantity in ("frequency", "force_amplitude", "pressure_drop"):
        if quantity in si:
            col = header[chosen[quantity][0]]
            negative += [f"line {n}: {col} = {v:g}" for n, v in
                         zip(lines, values[quantity]) if v < 0.0]
    if negative:
        raise FieldDataError(_format(
            source, "negative frequency, force amplitude or pressure drop", negative,
            "these are magnitudes; give them as non-negative numbers"))
    distinct = np.unique(np.round(si["flow_rate"] / np.max(si["flow_rate"]), 9))
    if distinct.size < 3:
        shown = ", ".join(f"{v:g}" for v in np.unique(values["flow_rate"]))
        raise FieldDataError(
            f"{source}: {distinct.size} distinct flow rate(s) ({shown} "
            f"{chosen['flow_rate'][1]}) in {len(lines)} row(s); the fit needs at least three "
            "distinct flow rates, spread over the operating range, to fit the laws and "
            "estimate their uncertainty")
    return BenchData(
        source=source,
        flow_rate=si["flow_rate"],
        frequency=si["frequency"],
        force_amplitude=si["force_amplitude"],
        pressure_drop=si.get("pressure_drop"),
        columns={q: header[i] for q, (i, _) in chosen.items()},
        units={q: u for q, (_, u) in chosen.items()},
        lines=lines,
    )


def _format(source: str, what: str, items: list[str], advice: str = "") -> str:
    shown = items[:MAX_LISTED]
    more = len(items) - len(shown)
    text = f"{source}: {what}:\n" + "\n".join(f"  - {item}" for item in shown)
    if more:
        text += f"\n  - ... and {more} more"
    if advice:
        text += f"\n  {advice}"
    return text
