"""Real-data regression: minimum curvature against the Volve vendor surveys.

The Equinor Volve surveys live in the shared field-data folder beside the repository
(`<parent of repo>/shared/fielddata/`, or `$DRILLSIM_SHARED_DIR/fielddata/`); they are
never copied into the repository. See that folder's README.md for sources and licences.
"Contains data from the Volve data village, made available by Equinor and the Volve
licence partners."
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np
import pytest

from drillsim.trajectory import Trajectory, read_survey_csv

POSITION_TOL = 1e-3  # m
DLS_TOL = 1e-3  # deg/30 m
WELLS = ["volve_F9A_survey.csv", "volve_F7_survey.csv", "volve_F4_survey.csv"]
VENDOR_COLUMNS = ("tvd_m_vendor", "north_m_vendor", "east_m_vendor", "dls_deg_per_30m_vendor")


def _fielddata_dir() -> Path:
    shared = os.environ.get("DRILLSIM_SHARED_DIR")
    if shared:
        return Path(shared) / "fielddata"
    return Path(__file__).resolve().parents[2].parent / "shared" / "fielddata"


def _vendor_columns(path: Path) -> dict[str, np.ndarray]:
    with path.open(newline="", encoding="utf-8-sig") as handle:
        rows = list(csv.DictReader(handle))
    return {c: np.array([float(r[c]) for r in rows]) for c in VENDOR_COLUMNS}


@pytest.mark.parametrize("name", WELLS)
def test_minimum_curvature_reproduces_vendor(name):
    path = _fielddata_dir() / name
    if not path.is_file():
        pytest.skip(f"Volve survey {path} not available (set DRILLSIM_SHARED_DIR to the "
                    f"folder holding fielddata/)")
    traj = Trajectory(*read_survey_csv(path))
    vendor = _vendor_columns(path)
    assert vendor["tvd_m_vendor"].size == traj.n_stations
    for ours, column in ((traj.tvd, "tvd_m_vendor"), (traj.north, "north_m_vendor"),
                         (traj.east, "east_m_vendor")):
        np.testing.assert_allclose(ours, vendor[column], rtol=0, atol=POSITION_TOL,
                                   err_msg=f"{name}: {column}")
    np.testing.assert_allclose(traj.dls_deg_per_30m, vendor["dls_deg_per_30m_vendor"],
                               rtol=0, atol=DLS_TOL, err_msg=f"{name}: DLS")
    # the interpolation passes through every station
    at = traj.at(traj.md)
    np.testing.assert_allclose(at.tvd, traj.tvd, atol=1e-9)
    np.testing.assert_allclose(at.north, traj.north, atol=1e-9)
    np.testing.assert_allclose(at.inc_deg, traj.inc_deg, atol=1e-9)
