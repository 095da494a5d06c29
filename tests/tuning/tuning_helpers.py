"""Shared bits of the friction-tuning tests: paths, the CLI runner, the shared Volve data."""

from __future__ import annotations

import os
from pathlib import Path

from drillsim.cli import app
from drillsim.cli.tune_friction import COMMAND_NAME, register
from tests.cli_runner import invoke_cli

register(app)  # a no-op: drillsim.cli registers the command itself

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"
FIELD = ROOT / "fielddata"
TWIN_PLAN = CONFIGS / "twin_well.yaml"
TWIN_BROOM = FIELD / "twin_broomstick.csv"
TWIN_DRILL = FIELD / "twin_drilling_log.csv"
TRUTH = {"mu_cased": 0.18, "mu_open": 0.28, "block_weight": 300e3, "bit_torque_coefficient": 0.35}


def shared_fielddata() -> Path:
    """`<parent of the repo>/shared/fielddata`, or `$DRILLSIM_SHARED_DIR/fielddata`."""
    shared = os.environ.get("DRILLSIM_SHARED_DIR")
    if shared:
        return Path(shared) / "fielddata"
    return Path(__file__).resolve().parents[2].parent / "shared" / "fielddata"


def invoke(*args, code: int = 0):
    """Run `drillsim tune-friction ARGS` in-process (tests/cli_runner.py)."""
    return invoke_cli([COMMAND_NAME, *args], code)
