"""Where the shared Volve field data are: ../shared/fielddata beside the clone, or
$DRILLSIM_SHARED_DIR/fielddata. Tests that need them skip, with the reason, when absent."""

from __future__ import annotations

import os
from pathlib import Path

import pytest


def shared_fielddata() -> Path:
    shared = os.environ.get("DRILLSIM_SHARED_DIR")
    if shared:
        return Path(shared) / "fielddata"
    return Path(__file__).resolve().parents[1].parent / "shared" / "fielddata"


def shared_fielddata_or_skip() -> Path:
    folder = shared_fielddata()
    if not (folder / "volve_F9A_survey.csv").is_file():
        pytest.skip(f"Volve field data not found in {folder} (set DRILLSIM_SHARED_DIR to the "
                    f"folder holding fielddata/)")
    return folder


def shared_fielddata_available() -> bool:
    return (shared_fielddata() / "volve_F9A_survey.csv").is_file()
