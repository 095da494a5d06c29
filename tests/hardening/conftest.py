"""Shared paths and fixtures of the hardening tests (fuzzing, faults, determinism)."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"
FIELDDATA = ROOT / "fielddata"
HORIZONTAL = CONFIGS / "horizontal_well.yaml"


# a survey with a build, a turn and a near-horizontal end, for plans with survey_file:
SURVEY_CSV = "md_m,inc_deg,azi_deg\n0,0,0\n500,0,0\n800,30,45\n1200,60,60\n1800,88,70\n"


@pytest.fixture(scope="session")
def drillsim_exe() -> Path:
    """The `drillsim` console script of this Python (the venv's), else the one on PATH."""
    exe = Path(sys.executable).with_name("drillsim")
    return exe if exe.exists() else Path(shutil.which("drillsim") or "drillsim")


@pytest.fixture(scope="module")
def plan_folder(tmp_path_factory) -> Path:
    """A folder with a survey file and an agitator force table: the base folder of the
    fuzzed plans (their relative file names resolve here)."""
    folder = tmp_path_factory.mktemp("plans")
    (folder / "survey.csv").write_text(SURVEY_CSV)
    shutil.copy(FIELDDATA / "agitator_force_table.csv", folder / "agitator_force_table.csv")
    return folder
