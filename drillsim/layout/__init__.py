"""The state vector and the parameter arrays: which slice is which (STYLE.md item 7).

State `y` (float64, length 4 n + N_EXTRA), n = number of string nodes (segment bottoms):
    y[X]  = x_i       axial displacement of node i from the unstretched reference, m (downhole +)
    y[V]  = dx_i/dt   m/s
    y[TH] = theta_i   rotation, rad
    y[W]  = omega_i   angular velocity, rad/s
then the extra states at 4 n + k (X_HOOK, V_HOOK, ...).

Every index constant of this module (X_HOOK ... TD_TLP, NP_*, SP_*, A_*, the friction
columns Q_AX ..., E_*, O_*, ON_*) and every count (N_EXTRA, N_NP, N_SP, ...) is assigned
from the declaration in `drillsim.layout.tables`: one row per index, with its unit and
description (and its HDF5 dataset when it is written). The names are ordinary module
globals, so `from drillsim.layout import SP_KC` works, in numba kernels too (a global int
is a compile-time constant there).
"""

from __future__ import annotations

import numpy as np

from drillsim.layout.tables import EXTRA_STATES, TABLES, Table


def _assign(table: Table, into: dict) -> None:
    for index, row in enumerate(table.rows):
        if row.constant in into:
            raise ValueError(f"{row.constant} is declared twice")
        into[row.constant] = index
    into[table.count] = len(table.rows)


_constants: dict[str, int] = {}
for _table in TABLES:
    _assign(_table, _constants)
globals().update(_constants)
del _table

EXTRA_NAMES = tuple(row.name for row in EXTRA_STATES.rows)


def rows_of(table: Table, prefix: str = "") -> list[tuple[str, int, str, str]]:
    """(dataset, index, unit, description) of the rows of `table` written to HDF5, in
    index order; `prefix` keeps only the datasets whose path starts with it."""
    return [(row.dataset, k, row.unit, row.description) for k, row in enumerate(table.rows)
            if row.dataset is not None and row.dataset.startswith(prefix)]


def n_state(n: int) -> int:
    return 4 * n + N_EXTRA  # noqa: F821 - assigned from the declaration above


def slices(n: int) -> dict[str, slice]:
    return {"x": slice(0, n), "v": slice(n, 2 * n), "theta": slice(2 * n, 3 * n),
            "omega": slice(3 * n, 4 * n)}


def empty_state(n: int) -> np.ndarray:
    return np.zeros(n_state(n))
