"""The summary table of a study: one row per case in case order, summary.csv (and
summary.parquet when pyarrow is installed), written atomically."""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from drillsim.sweep.study import Case, Study

# PRODUCT.md "Summary metrics", in its order: the metric columns of summary.csv
METRICS = (
    "wob_mean", "wob_std", "tob_mean", "rop_mean", "hookload_mean", "surface_torque_mean",
    "bit_rpm_mean", "bit_rpm_min", "bit_rpm_max", "stick_slip_severity", "bit_stuck_fraction",
    "bounce_fraction", "surface_wob_mean", "weight_transfer_ratio", "wall_time_s",
    "realtime_factor",
)
TIMING_METRICS = ("wall_time_s", "realtime_factor")  # differ between runs of the same case
STUDY_KEYS = ("description", "base", "grid", "cases", "output")
SUMMARY_CSV = "summary.csv"
SUMMARY_PARQUET = "summary.parquet"

STATUS_OK = "ok"
STATUS_FAILED = "failed"
STATUS_INTERRUPTED = "interrupted"


@dataclass
class CaseRow:
    """One row of the summary."""

    case: Case
    path: Path
    status: str = STATUS_INTERRUPTED
    error: str = "not run"
    metrics: dict = field(default_factory=dict)
    reused: bool = False


def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (int, str)):
        return str(value)
    return json.dumps(value, ensure_ascii=False)


def summary_columns(study: Study) -> list[str]:
    return ["case", *study.columns, *METRICS, "status", "error"]


def _table(study: Study, rows: list[CaseRow]) -> list[list[object]]:
    table = []
    for row in rows:
        table.append([row.case.name, *(row.case.overrides.get(k) for k in study.columns),
                      *(row.metrics.get(k) for k in METRICS), row.status, row.error])
    return table


def _replace(path: Path, write: Callable[[Path], None]) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_summary(study: Study, rows: list[CaseRow]) -> tuple[Path, Path | None]:
    """summary.csv (and summary.parquet when pyarrow is installed), atomically."""
    columns = summary_columns(study)
    table = _table(study, rows)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for values in table:
        writer.writerow([_cell(v) for v in values])
    csv_path = study.output / SUMMARY_CSV
    _replace(csv_path, lambda p: p.write_text(buf.getvalue(), encoding="utf-8"))
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return csv_path, None
    arrays = {}
    for j, name in enumerate(columns):
        values = [r[j] for r in table]
        present = [v for v in values if v is not None]
        if name in METRICS:
            arrays[name] = pa.array([None if v is None else float(v) for v in values],
                                    pa.float64())
        elif present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
            arrays[name] = pa.array(values, pa.int64())
        elif present and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                             for v in present):
            arrays[name] = pa.array([None if v is None else float(v) for v in values],
                                    pa.float64())
        else:
            arrays[name] = pa.array([None if v is None else _cell(v) for v in values],
                                    pa.string())
    parquet_path = study.output / SUMMARY_PARQUET
    _replace(parquet_path, lambda p: pq.write_table(pa.table(arrays), p))
    return csv_path, parquet_path


def read_summary(path: Path | str) -> list[dict[str, str]]:
    """The rows of a summary.csv as dicts of text (tests, scripts)."""
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))
