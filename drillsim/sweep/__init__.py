"""Batch studies: many cases of one well plan, on local cores or a Dask cluster.

A study file (YAML) names a base well plan and the overrides of every case::

    description: agitator frequency x amplitude     # optional
    base: ../horizontal_well.yaml                   # relative to the study file, or absolute
    grid:                                           # the product of these value lists
      string.agitator.frequency: [8, 12, 16]
      string.agitator.force_amplitude: ["10 kN", "30 kN"]
    cases:                                          # and/or an explicit list of override maps
      - {operation.surface_rpm: 100, wellbore.1.friction.kinetic: 0.3}
    output: ../../runs/agitator_demo                # relative to the study file, or absolute

Keys are plan paths as for ``--set`` (list items by index, ``wellbore.0.friction.kinetic``,
or by component type, ``string.agitator.frequency``); values may carry units. The grid's
cases are every combination of its values (the last key varies fastest); with both
``grid:`` and ``cases:``, every case of ``cases:`` runs at every point of the grid (a
one-value grid list thus sets a value for all the cases).

`run_study` validates every case (its plan with its overrides) before anything runs,
reuses cases whose HDF5 file is complete and carries the case's configuration hash,
runs the rest in a process pool (each worker imports and compiles the kernels once) or
on a Dask distributed cluster, and writes one HDF5 file per case and ``summary.csv``
(and ``summary.parquet`` when pyarrow is installed), one row per case in case order.

Modules, one job each: `study` (the study file), `naming` (case names, configuration
hash), `locking` (one sweep per output folder), `case` (one case in a worker),
`executors` (local process pool, Dask), `table` (summary.csv / .parquet), `runner`
(`execute_study`, `run_study`). Every name below is importable from `drillsim.sweep`.
"""

from drillsim.sweep.case import (
    HASH_ATTR,
    NAME_ATTR,
    OVERRIDES_ATTR,
    finished_metrics,
    run_case,
)
from drillsim.sweep.executors import CONNECT_TIMEOUT, SchedulerError, usable_cores
from drillsim.sweep.locking import LOCK_NAME
from drillsim.sweep.naming import MAX_NAME, case_names, config_hash
from drillsim.sweep.runner import Progress, StudyReport, execute_study, format_duration, run_study
from drillsim.sweep.study import STUDY_KEYS, Case, Study, load_study
from drillsim.sweep.table import (
    METRICS,
    STATUS_FAILED,
    STATUS_INTERRUPTED,
    STATUS_OK,
    SUMMARY_CSV,
    SUMMARY_PARQUET,
    TIMING_METRICS,
    CaseRow,
    read_summary,
    summary_columns,
    write_summary,
)

__all__ = [
    "CONNECT_TIMEOUT", "HASH_ATTR", "LOCK_NAME", "MAX_NAME", "METRICS", "NAME_ATTR",
    "OVERRIDES_ATTR", "STATUS_FAILED", "STATUS_INTERRUPTED", "STATUS_OK", "STUDY_KEYS",
    "SUMMARY_CSV", "SUMMARY_PARQUET", "TIMING_METRICS",
    "Case", "CaseRow", "Progress", "SchedulerError", "Study", "StudyReport",
    "case_names", "config_hash", "execute_study", "finished_metrics", "format_duration",
    "load_study", "read_summary", "run_case", "run_study", "summary_columns", "usable_cores",
    "write_summary",
]
