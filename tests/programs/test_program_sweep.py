"""A sweep sets phase fields by their path (operation.program.1.surface_rpm), like any
other field: each case runs its own program."""

from __future__ import annotations

import csv

import h5py
import numpy as np
import pytest

from drillsim.sweep import load_study, run_study
from drillsim.units import RPM_TO_RAD_S

from .plans import with_operation


def test_a_sweep_over_a_phase_field(tmp_path):
    plan = tmp_path / "plan.yaml"
    plan.write_text(with_operation("vertical_well.yaml", """
operation:
  bit_depth: 1499
  ramp_time: 0.3
  program:
    - {name: slow, mode: rotating_off_bottom, duration: 0.6, surface_rpm: 40}
    - {name: fast, duration: 0.6, surface_rpm: 80, ramp_time: 0.2}
""", "simulation: {output: {interval: 0.05}}"))
    study = tmp_path / "study.yaml"
    study.write_text("description: rpm of the second phase\nbase: plan.yaml\n"
                     "grid:\n  operation.program.1.surface_rpm: [60, 120]\n"
                     "output: runs\n")
    summary = run_study(load_study(study), workers=1)
    rows = list(csv.DictReader(open(summary)))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    finals = []
    for path in sorted((tmp_path / "runs").rglob("*.h5")):
        with h5py.File(path) as f:
            assert f["time"][-1] == pytest.approx(1.2)
            finals.append(f["operation/top_drive_speed_setpoint"][-1] / RPM_TO_RAD_S)
    assert np.allclose(sorted(finals), [60.0, 120.0])
