"""Field-data readers for friction tuning: CSV and LAS files to canonical SI channels.

The CSV rows come from `drillsim.fieldfile` (the reader of every table: comments, the
delimiter, line numbers, unit-suffixed headers); this module maps their columns to the
canonical channels and converts the values.

A field file is a table of rows (one per bit depth or time sample) whose columns are
recognised by name. A column whose header is a *canonical name* followed by a *unit
suffix* loads directly (the convention of the Volve extracts): ``md_m``,
``bit_depth_ft``, ``hookload_kN``, ``wob_klbf``, ``surface_torque_kNm``,
``off_bottom_torque_ftlbf``, ``rop_m_per_h``, ``surface_rpm`` (rpm implied). Any other
header is mapped with ``--column CANONICAL=HEADER[:UNIT]``; in a LAS file the curve's
unit field is used when it has one, and a few common mnemonics (DEPT, BDEP, HKLD, WOB,
TQA, RPM, ROP) are recognised.

Values are converted once, here, to SI (m, N, N m, m/s, kg/m3), except rotary speeds
which stay in rpm (the plan unit). Missing cells (empty, ``NA``, ``NaN``, ``null``,
``-999.25`` and the LAS NULL value) become NaN; what to do with them is the caller's
choice (`drillsim.tuning` drops them and counts them). Every problem with the file
raises `FieldDataError` (exit code 2) with a message that says what to change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drillsim.errors import FieldDataError
from drillsim.fieldfile import TableFileError, _check_regular, column, read_table, split_unit_suffix

# canonical name -> quantity kind
CANONICAL: dict[str, str] = {
    "bit_depth": "length",
    "md": "length",
    "hookload": "force",
    "wob": "force",
    "surface_torque": "torque",
    "surface_rpm": "rotary_speed",
    "rop": "speed",
    "pick_up_hookload": "force",
    "slack_off_hookload": "force",
    "rotating_hookload": "force",
    "off_bottom_torque": "torque",
    "bit_diameter": "length",
    "mud_density": "density",
    # time logs (tripping): drillsim.tuning.timelog
    "time": "time",
    "block_position": "length",
    "flow_rate": "flow_rate",
}
# other headers of the same channels in rig time logs (CSV and LAS), lower case
HEADER_ALIASES = {"block_pos": "block_position", "blockcomp": "block_position",
                  "flow_in": "flow_rate", "flowin": "flow_rate"}
# a `time` column in one of these units holds ISO 8601 stamps (stored as s since 1970 UTC)
ISO_TIME_UNITS = ("utc", "iso")
DEPTH_NAMES = ("bit_depth", "md")  # bit_depth wins when both are present

# the unit every kind is stored in
TARGET_UNIT = {
    "length": "m",
    "force": "N",
    "torque": "N*m",
    "rotary_speed": "rpm",
    "speed": "m/s",
    "density": "kg/m**3",
    "time": "s",
    "flow_rate": "m**3/s",
}
KIND_WORDS = {
    "length": "a length",
    "force": "a force",
    "torque": "a torque",
    "rotary_speed": "a rotary speed",
    "speed": "a speed",
    "density": "a density",
    "time": "a time",
    "flow_rate": "a flow rate",
}

# unit suffixes (lower case) -> pint unit, per kind
SUFFIXES: dict[str, dict[str, str]] = {
    "length": {"m": "m", "ft": "ft", "mm": "mm", "in": "inch", "cm": "cm"},
    "force": {"n": "N", "kn": "kN", "mn": "MN", "dan": "daN", "lbf": "lbf", "klbf": "klbf",
              "kip": "klbf", "kips": "klbf"},
    "torque": {"nm": "N*m", "knm": "kN*m", "n_m": "N*m", "kn_m": "kN*m", "ftlbf": "ft*lbf",
               "lbfft": "ft*lbf", "ft_lbf": "ft*lbf", "kftlbf": "1000*ft*lbf",
               "klbfft": "1000*ft*lbf", "kft_lbf": "1000*ft*lbf"},
    "rotary_speed": {"rpm": "rpm", "rad_per_s": "rad/s"},
    "speed": {"m_per_h": "m/h", "m_per_hr": "m/h", "ft_per_h": "ft/h", "ft_per_hr": "ft/h",
              "m_per_s": "m/s", "mph": "m/h", "fph": "ft/h"},
    "density": {"sg": "sg", "kg_per_m3": "kg/m**3", "kgm3": "kg/m**3", "ppg": "ppg",
                "g_per_cm3": "g/cm**3"},
    "time": {"s": "s", "min": "min", "h": "hour", "utc": "s", "iso": "s"},
    "flow_rate": {"l_per_min": "L/min", "lpm": "L/min", "gpm": "gallon/minute",
                  "m3_per_s": "m**3/s", "m3_per_min": "m**3/min", "m3_per_h": "m**3/hour",
                  "bpm": "42*gallon/minute"},
}
# canonical names whose bare header carries an implied unit
IMPLIED_UNIT = {"surface_rpm": "rpm"}

# common LAS / WITSML mnemonics (upper case) -> canonical name
LAS_MNEMONICS = {
    "DEPT": "md", "DEPTH": "md", "MD": "md", "DMEA": "md", "HDTH": "md", "TDEP": "md",
    "BDEP": "bit_depth", "BITDEP": "bit_depth", "BIT_DEPTH": "bit_depth", "DBTM": "bit_depth",
    "BDTI": "bit_depth",
    "HKLD": "hookload", "HKLA": "hookload", "HKL": "hookload", "HOOKLOAD": "hookload",
    "WOB": "wob", "SWOB": "wob", "WOBA": "wob",
    "TQA": "surface_torque", "TORQUE": "surface_torque", "STOR": "surface_torque",
    "TORQ": "surface_torque", "TQ": "surface_torque",
    "RPM": "surface_rpm", "SRPM": "surface_rpm", "RPMA": "surface_rpm",
    "ROP": "rop", "ROPA": "rop",
    "TIME": "time", "BLOCKCOMP": "block_position", "BPOS": "block_position",
    "FLOWIN": "flow_rate", "TFLO": "flow_rate",
}

MISSING_TOKENS = {"", "na", "n/a", "nan", "null", "none", "-", "--", "-999.25", "-999.250"}
# the LAS convention's null, missing in any file however it is written (-999.2500,
# -9.9925E+02), and in a LAS file whose header declares another NULL
STANDARD_NULL = -999.25


@dataclass(frozen=True)
class ColumnSpec:
    """Where a canonical channel comes from: the header (or LAS mnemonic) and its unit."""

    canonical: str
    header: str
    unit: str  # as written (suffix or --column unit)
    factor: float  # multiply file values by this to get the target unit


@dataclass
class FieldData:
    """A field-data file read into canonical channels.

    `values[name]` are float64 arrays (one per row, NaN where missing) in SI units (m,
    N, N m, m/s, kg/m3; rotary speed in rpm). `lines[i]` is the file line of row i
    (LAS: the data line counted from the ~A section), for messages.
    """

    path: Path
    format: str  # "csv" | "las"
    headers: list[str]  # every column header / curve mnemonic in the file
    columns: dict[str, ColumnSpec]
    values: dict[str, np.ndarray]
    lines: np.ndarray
    notes: list[str] = field(default_factory=list)

    @property
    def n_rows(self) -> int:
        return int(self.lines.size)

    @property
    def depth_name(self) -> str:
        for name in DEPTH_NAMES:
            if name in self.values:
                return name
        raise FieldDataError(f"{self.path}: no depth column")  # checked at read time

    @property
    def depth(self) -> np.ndarray:
        return self.values[self.depth_name]

    def has(self, name: str) -> bool:
        return name in self.values

    def describe(self, name: str) -> str:
        spec = self.columns[name]
        return f"{spec.header} [{spec.unit}]"


# ------------------------------------------------------------------------------ units
def _pint_factor(unit: str, kind: str) -> float:
    from drillsim.units import registry

    ureg = registry()
    try:
        q = ureg.parse_expression(unit)
        if not hasattr(q, "to"):
            raise ValueError(unit)  # a bare number
        return float(q.to(TARGET_UNIT[kind]).magnitude)
    except Exception:  # pint raises several types for unknown or mismatched units
        raise ValueError(unit) from None


def unit_factor(unit: str, kind: str) -> float:
    """Factor from `unit` (a suffix such as 'kNm' or a pint unit such as 'kN*m') to the
    stored unit of `kind`. Raises ValueError(unit) when unknown or of another dimension."""
    text = unit.strip()
    key = text.lower().replace(".", "_").replace(" ", "_").replace("/", "_per_")
    if key in SUFFIXES[kind]:
        return _pint_factor(SUFFIXES[kind][key], kind)
    return _pint_factor(text, kind)


def known_suffixes(kind: str) -> str:
    seen = []
    for name in ("m", "ft", "mm", "in", "N", "kN", "klbf", "lbf", "Nm", "kNm", "ftlbf",
                 "kftlbf", "rpm", "m_per_h", "ft_per_h", "m_per_s", "sg", "kg_per_m3", "ppg",
                 "s", "min", "utc", "L_per_min", "gpm", "m3_per_s"):
        if name.lower() in SUFFIXES[kind]:
            seen.append(name)
    return ", ".join(seen)


def _split_header(header: str) -> tuple[str, str | None] | None:
    """(canonical, suffix or None) when `header` is a canonical name with an optional
    unit suffix; None when it names no canonical channel. Longest names match first.
    Time-log headers of HEADER_ALIASES (``block_pos_m``, ``flow_in_L_per_min``) count."""
    split = split_unit_suffix(header, CANONICAL)
    if split is None:
        alias = split_unit_suffix(header, HEADER_ALIASES)
        if alias is not None:
            return HEADER_ALIASES[alias[0]], alias[1]
    return split


# ------------------------------------------------------------------------------ mapping
@dataclass(frozen=True)
class ColumnMap:
    """One ``--column CANONICAL=HEADER[:UNIT]`` option."""

    canonical: str
    header: str
    unit: str | None


def parse_column_option(text: str) -> ColumnMap:
    """Parse ``CANONICAL=HEADER[:UNIT]``; FieldDataError with the fix when malformed."""
    if "=" not in text:
        raise FieldDataError(
            f"--column {text!r}: expected CANONICAL=HEADER[:UNIT], e.g. "
            "--column hookload=HKLD:klbf")
    name, rest = text.split("=", 1)
    name = name.strip().lower()
    if name not in CANONICAL:
        raise FieldDataError(
            f"--column {text!r}: unknown channel {name!r}; channels are "
            + ", ".join(CANONICAL))
    header, unit = (rest.rsplit(":", 1) + [None])[:2] if ":" in rest else (rest, None)
    header = header.strip()
    if not header:
        raise FieldDataError(f"--column {text!r}: the header after '=' is empty")
    if unit is not None:
        unit = unit.strip()
        if not unit:
            raise FieldDataError(f"--column {text!r}: the unit after ':' is empty")
    return ColumnMap(name, header, unit)


def _resolve_columns(headers: list[str], maps: list[ColumnMap], path: Path,
                     header_units: dict[str, str] | None = None,
                     aliases: dict[str, str] | None = None) -> dict[str, tuple[int, ColumnSpec]]:
    """canonical -> (column index, spec). `header_units` gives a unit per header (LAS
    curve units); `aliases` maps upper-case mnemonics to canonical names (LAS)."""
    header_units = header_units or {}
    by_lower: dict[str, int] = {}
    for i, h in enumerate(headers):
        by_lower.setdefault(h.strip().lower(), i)
    found: dict[str, tuple[int, ColumnSpec]] = {}
    mapped_headers: set[int] = set()

    def spec_for(name: str, index: int, unit: str | None, how: str) -> tuple[int, ColumnSpec]:
        kind = CANONICAL[name]
        header = headers[index]
        if unit is None:
            raise FieldDataError(
                f"{path}: column {header!r} ({how} {name}, {KIND_WORDS[kind]}) has no unit; "
                f"add a suffix to the header ({name}_{known_suffixes(kind).split(', ')[0]}) "
                f"or give it: --column {name}={header}:UNIT (UNIT one of "
                f"{known_suffixes(kind)}, or any unit pint reads)")
        try:
            factor = unit_factor(unit, kind)
        except ValueError:
            raise FieldDataError(
                f"{path}: column {header!r}: unknown unit {unit!r} for {name} "
                f"({KIND_WORDS[kind]}); known suffixes: {known_suffixes(kind)}; or map it "
                f"with --column {name}={header}:UNIT using a unit like "
                f"{TARGET_UNIT[kind]!r}") from None
        return index, ColumnSpec(name, header, unit, factor)

    # explicit maps first
    for m in maps:
        index = by_lower.get(m.header.lower())
        if index is None:
            raise FieldDataError(
                f"{path}: --column {m.canonical}={m.header}: no column {m.header!r} in the "
                f"file; columns found: {', '.join(headers)}")
        unit = m.unit
        if unit is None:
            split = _split_header(headers[index])
            if split is not None and split[0] == m.canonical and split[1]:
                unit = split[1]
            elif header_units.get(headers[index]):
                unit = header_units[headers[index]]
            else:
                unit = IMPLIED_UNIT.get(m.canonical)
        if m.canonical in found:
            raise FieldDataError(f"{path}: --column {m.canonical} is given twice")
        found[m.canonical] = spec_for(m.canonical, index, unit, "mapped to")
        mapped_headers.add(index)

    # then headers that name a canonical channel themselves
    for i, header in enumerate(headers):
        if i in mapped_headers:
            continue
        split = _split_header(header)
        name = suffix = None
        if split is not None:
            name, suffix = split
            unit = suffix or header_units.get(header) or IMPLIED_UNIT.get(name)
        elif aliases and header.strip().upper() in aliases:
            name = aliases[header.strip().upper()]
            unit = header_units.get(header) or IMPLIED_UNIT.get(name)
        if name is None:
            continue
        if name in found:
            previous = headers[found[name][0]]
            if any(m.canonical == name for m in maps):
                continue  # the explicit map wins over a look-alike header
            raise FieldDataError(
                f"{path}: two columns give {name}: {previous!r} and {header!r}; keep one, or "
                f"choose with --column {name}=HEADER")
        if unit is None and split is not None and suffix is None:
            kind = CANONICAL[name]
            raise FieldDataError(
                f"{path}: column {header!r} has no unit suffix; rename it "
                f"{name}_UNIT (UNIT one of {known_suffixes(kind)}) or map it with "
                f"--column {name}={header}:UNIT")
        found[name] = spec_for(name, i, unit, "read as")
    return found


def _require_depth(found: dict, headers: list[str], path: Path, las_index: str | None = None,
                   header_line: int | None = None):
    if "block_position" in found and "bit_depth" not in found:
        where = f" line {header_line}" if header_line else ""
        raise FieldDataError(
            f"{path}{where}: a block position ({found['block_position'][1].header!r}) without a "
            "bit depth: a time log needs the bit depth of the pipe tally (bit_depth_m, or "
            "--column bit_depth=HEADER:UNIT); the block position alone does not say where "
            f"the bit is; columns found: {', '.join(headers)}")
    if any(name in found for name in DEPTH_NAMES):
        return
    if las_index is not None:
        raise FieldDataError(
            f"{path}: the LAS file has no depth curve: its index curve is {las_index} and no "
            f"curve is a bit depth or measured depth; curves found: {', '.join(headers)}. "
            "Map one with --column bit_depth=CURVE:UNIT (or md=CURVE:UNIT), or export the "
            "log against depth")
    raise FieldDataError(
        f"{path}: no depth column; expected one of md_m / md_ft or bit_depth_m / "
        f"bit_depth_ft (or map one with --column bit_depth=HEADER:UNIT); columns found: "
        f"{', '.join(headers)}")


# ------------------------------------------------------------------------------ values
def _parse_cell(text: str, path: Path, line: int, header: str, null: float | None = None) -> float:
    t = text.strip()
    if t.lower() in MISSING_TOKENS:
        return math.nan
    try:
        value = float(t)
    except ValueError:
        raise FieldDataError(
            f"{path} line {line}, column {header!r}: {t!r} is not a number; fix the value "
            "or leave the cell empty (a missing value is dropped and counted)") from None
    if not math.isfinite(value):
        if math.isnan(value):
            return math.nan
        raise FieldDataError(
            f"{path} line {line}, column {header!r}: {t!r} is not finite; fix the value or "
            "leave the cell empty")
    if value == STANDARD_NULL or (null is not None and value == null):
        return math.nan
    return value


def is_iso_time(spec: ColumnSpec) -> bool:
    """True for a `time` column of ISO 8601 stamps (unit suffix utc or iso)."""
    return spec.canonical == "time" and spec.unit.strip().lower() in ISO_TIME_UNITS


def _parse_iso_cell(text: str, path: Path, line: int, header: str) -> float:
    """An ISO 8601 stamp -> s since 1970-01-01T00:00:00Z (a stamp without a zone is UTC)."""
    from datetime import UTC, datetime

    t = text.strip()
    if t.lower() in MISSING_TOKENS:
        return math.nan
    try:
        stamp = datetime.fromisoformat(t.replace("Z", "+00:00").replace("z", "+00:00"))
    except ValueError:
        raise FieldDataError(
            f"{path} line {line}, column {header!r}: {t!r} is not an ISO 8601 time such as "
            "2016-10-04T17:25:05Z; fix the value or map a time column in seconds with "
            "--column time=HEADER:s") from None
    if stamp.tzinfo is None:
        stamp = stamp.replace(tzinfo=UTC)
    return stamp.timestamp()


def _scaled(values: np.ndarray, spec: ColumnSpec, path: Path, lines: np.ndarray,
            what: str = "line") -> np.ndarray:
    """values * spec.factor, refusing a value that overflows in the stored unit."""
    with np.errstate(over="ignore"):
        out = values * spec.factor
    bad = np.isinf(out) & np.isfinite(values)
    if bad.any():
        r = int(np.flatnonzero(bad)[0])
        raise FieldDataError(
            f"{path} {what} {int(lines[r])}, column {spec.header!r}: {values[r]:.6g} "
            f"{spec.unit} is too large to convert to {TARGET_UNIT[CANONICAL[spec.canonical]]}; "
            "fix the value or leave the cell empty")
    return out


CSV_READ_MESSAGES = {
    "missing": "field data file not found: {path}",
    "folder": "{path} is a folder, not a field data file",
    "encoding": "{path} is not UTF-8 text ({cause}); save it as UTF-8 CSV",
    "unreadable": "cannot read {path}: {cause}",
}


def read_csv(path: Path | str, columns: list[ColumnMap] | None = None) -> FieldData:
    """Read a CSV field file (comma, semicolon or tab separated; '#' comment lines and
    blank lines skipped; the first other line is the header: drillsim.fieldfile)."""
    p = Path(path)
    try:
        table = read_table(p)
    except TableFileError as exc:
        raise FieldDataError(exc.message(CSV_READ_MESSAGES)) from None
    if table.empty:
        raise FieldDataError(f"{p} is empty: expected a header row and data rows")
    headers = table.header
    found = _resolve_columns(headers, list(columns or []), p)
    _require_depth(found, headers, p, header_line=table.header_line)
    line_no = np.array([line for line, _ in table.rows], dtype=np.int64)
    values: dict[str, np.ndarray] = {}
    for name, (index, spec) in found.items():
        out = np.empty(len(table.rows))
        parse = _parse_iso_cell if is_iso_time(spec) else _parse_cell
        for r, (line, cell) in enumerate(column(table, index)):
            out[r] = parse(cell, p, line, spec.header)
        values[name] = _scaled(out, spec, p, line_no)
    return FieldData(p, "csv", headers, {k: v[1] for k, v in found.items()}, values, line_no)


def read_las(path: Path | str, columns: list[ColumnMap] | None = None) -> FieldData:
    """Read a LAS 1.2/2.0 file with lasio. Curves are matched by mnemonic (canonical
    names with or without a unit suffix, and the common mnemonics of LAS_MNEMONICS);
    the unit comes from the curve's unit field or the suffix."""
    p = Path(path)
    if not p.is_file():
        if p.exists():
            raise FieldDataError(f"{p} is not a regular file (a folder, device or FIFO)")
        raise FieldDataError(f"field data file not found: {p}")
    try:
        _check_regular(p)
    except OSError as exc:
        raise FieldDataError(str(exc)) from None
    try:
        import lasio
    except ImportError:  # pragma: no cover - a declared dependency
        raise FieldDataError("reading LAS files needs lasio: pip install lasio") from None
    try:
        las = lasio.read(str(p), ignore_header_errors=False)
    except Exception as exc:  # lasio raises many types for malformed files
        raise FieldDataError(
            f"{p} cannot be read as LAS: {type(exc).__name__}: {exc}; check the ~V, ~C and "
            "~A sections (or export the log as CSV)") from None
    curves = list(las.curves)
    if not curves:
        raise FieldDataError(f"{p}: the LAS file has no curves (~C section empty)")
    headers = [c.mnemonic for c in curves]
    units = {c.mnemonic: (c.unit or "").strip() for c in curves}
    found = _resolve_columns(headers, list(columns or []), p, header_units=units,
                             aliases=LAS_MNEMONICS)
    index_curve = curves[0]
    index_kind_is_length = False
    if index_curve.unit:
        try:
            unit_factor(index_curve.unit, "length")
            index_kind_is_length = True
        except ValueError:
            index_kind_is_length = False
    if not any(n in found for n in DEPTH_NAMES) and index_kind_is_length \
            and index_curve.mnemonic.upper() not in ("TIME", "ETIM", "INDEX"):
        found["md"] = (0, ColumnSpec("md", index_curve.mnemonic, index_curve.unit,
                                     unit_factor(index_curve.unit, "length")))
    _require_depth(found, headers, p,
                   las_index=f"{index_curve.mnemonic} [{index_curve.unit or 'no unit'}]")
    try:
        null = float(las.well["NULL"].value)
    except Exception:
        null = None
    n = None
    values: dict[str, np.ndarray] = {}
    for name, (index, spec) in found.items():
        raw = curves[index].data
        try:
            arr = np.asarray(raw, dtype=float)
        except (TypeError, ValueError):
            bad = next((str(v) for v in raw if _not_number(v)), "?")
            raise FieldDataError(
                f"{p}: curve {spec.header!r} holds a non-numeric value {bad!r}; fix it or use "
                f"the NULL value {null if null is not None else -999.25}") from None
        arr = arr.copy()
        if null is not None:
            arr[arr == null] = np.nan
        arr[arr == STANDARD_NULL] = np.nan  # the usual null, also under another NULL
        bad = np.isinf(arr)
        if bad.any():
            raise FieldDataError(
                f"{p}: curve {spec.header!r} row {int(np.flatnonzero(bad)[0]) + 1} is not finite")
        values[name] = _scaled(arr, spec, p, np.arange(1, arr.size + 1), "row")
        n = arr.size
    lines = np.arange(1, (n or 0) + 1, dtype=np.int64)
    return FieldData(p, "las", headers, {k: v[1] for k, v in found.items()}, values, lines,
                     notes=["LAS rows are numbered from the first line of the ~A section"])


def _not_number(v) -> bool:
    try:
        float(v)
        return False
    except (TypeError, ValueError):
        return True


def read_field_data(path: Path | str, columns: list[ColumnMap] | list[str] | None = None) -> FieldData:
    """Read a CSV or LAS field file (by its extension: .las is LAS, anything else CSV).

    `columns` are ``--column`` maps, as ColumnMap or as the option text.
    """
    maps = [c if isinstance(c, ColumnMap) else parse_column_option(c) for c in (columns or [])]
    p = Path(path)
    if p.suffix.lower() == ".las":
        return read_las(p, maps)
    if p.is_file():
        with p.open("rb") as handle:
            head = handle.read(64).lstrip()
        if head.startswith(b"~V") or head.startswith(b"~v"):
            return read_las(p, maps)
    return read_csv(p, maps)
