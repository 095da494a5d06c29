"""`python -m drillsim` is the command line too (the console script's app, its exit codes)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_python_m_drillsim_runs_the_command_line(tmp_path):
    help_text = subprocess.run([sys.executable, "-m", "drillsim", "--help"], cwd=tmp_path,
                               capture_output=True, text=True)
    assert help_text.returncode == 0
    assert "Usage: drillsim" in help_text.stdout and "validate" in help_text.stdout
    missing = subprocess.run([sys.executable, "-m", "drillsim", "validate", "absent.yaml"],
                             cwd=tmp_path, capture_output=True, text=True)
    assert missing.returncode == 2
    assert "plan file not found" in missing.stderr and "Traceback" not in missing.stderr
