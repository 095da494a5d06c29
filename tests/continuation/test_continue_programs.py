"""An operation program can continue another run (`--initial-state`, issue 16's shared
spin-up for programs): the program starts at the restored time, its phases last as
long as they say from there, and its first phase ramps its set points from the restored
state (the quill speed, the drawworks' block velocity) over its ramp_time, as a phase
that follows another does.

- a program of one phase with the set points of the run it continues is that run going
  on, to the bit (prescribed quill: its restored speed is its set point exactly);
- a two-phase program after a spin-up: time goes on from the spin-up, phase 1 holds the
  restored speed, phase 2 ramps to its own; the phases' times in the file are absolute;
- a program whose first phase cannot take the saved state (on bottom after an off-bottom
  spin-up) is refused with exit 2 naming what differs;
- a study whose base is a program shares one spin-up (`base_spin_up:`): every case runs
  its whole program from the spin-up's last sample.
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from drillsim import simulation
from drillsim.config.loader import load_plan_text
from drillsim.continuation import InitialStateError
from drillsim.errors import EXIT_INVALID_INPUT
from drillsim.summary import summarize
from drillsim.units import RPM_TO_RAD_S
from tests.continuation.conftest import ROOT, histories, tail
from tests.programs.plans import with_operation

PRESCRIBED = "top_drive: {model: prescribed}\n"
SIM = "simulation: {output: {interval: 0.1}}"
ONE_MODE = """
operation: {mode: rotating_off_bottom, surface_rpm: 60, flow_rate: "400 gpm", ramp_time: 0.5}
"""


def _run(text: str, out, duration=None, initial_state=None):
    loaded = load_plan_text(text, ROOT, "plan.yaml", [])
    return simulation.run(loaded, out, overwrite=True, duration=duration,
                          initial_state=initial_state)


@pytest.fixture(scope="module")
def spin_up(tmp_path_factory):
    folder = tmp_path_factory.mktemp("program_continuation")
    one_mode = with_operation("horizontal_well.yaml", ONE_MODE, SIM, extra=PRESCRIBED)
    whole = _run(one_mode, folder / "whole.h5", duration=4.0)
    half = _run(one_mode, folder / "half.h5", duration=2.0)
    return {"folder": folder, "whole": whole.path, "half": half.path}


def test_a_program_of_the_same_set_points_continues_the_run_to_the_bit(spin_up):
    program = with_operation("horizontal_well.yaml", """
operation:
  surface_rpm: 60
  flow_rate: "400 gpm"
  ramp_time: 0.5
  program: [{name: go_on, mode: rotating_off_bottom, duration: 2}]
""", SIM, extra=PRESCRIBED)
    more = _run(program, spin_up["folder"] / "more.h5", initial_state=spin_up["half"]).path
    a, b = histories(spin_up["whole"]), histories(more)
    assert set(b) - set(a) == {name for name in b if name.startswith("operation/")}
    rows = len(b["time"])
    assert b["time"][0] == pytest.approx(2.0) and b["time"][-1] == pytest.approx(4.0)
    for key in a:
        assert np.array_equal(tail(a[key], rows), b[key], equal_nan=True), key


def test_a_continued_program_goes_on_from_the_restored_time_and_speed(spin_up):
    program = with_operation("horizontal_well.yaml", """
operation:
  surface_rpm: 60
  flow_rate: "400 gpm"
  ramp_time: 0.5
  program:
    - {name: hold, mode: rotating_off_bottom, duration: 1}
    - {name: faster, duration: 1.5, surface_rpm: 90, ramp_time: 0.5}
""", SIM, extra=PRESCRIBED)
    out = _run(program, spin_up["folder"] / "steps.h5", initial_state=spin_up["half"]).path
    with h5py.File(out) as f:
        t = f["time"][:]
        phase = f["operation/phase"][:]
        w_set = f["operation/top_drive_speed_setpoint"][:]
        quill = f["surface/top_drive_angular_velocity"][:]
    assert t[0] == pytest.approx(2.0) and t[-1] == pytest.approx(4.5)
    hold, faster = phase == 1, phase == 2
    # a boundary sample ends its phase: phase 1 to t = 3 s, phase 2 after it
    assert t[hold][-1] == pytest.approx(3.0) and t[faster][0] == pytest.approx(3.1)
    w60, w90 = 60 * RPM_TO_RAD_S, 90 * RPM_TO_RAD_S
    # phase 1 ramps from the restored quill speed (60 rpm) to its own 60 rpm: no dip
    assert np.allclose(w_set[hold], w60, rtol=1e-12)
    assert np.allclose(quill[hold], w60, rtol=1e-12)
    # phase 2: the smooth ramp from 60 to 90 rpm over 0.5 s, then 90 rpm
    assert np.allclose(w_set[faster & (t >= 3.5 - 1e-9)], w90, rtol=1e-12)
    assert w60 < w_set[faster][0] < w90
    phases = summarize(out)["phases"]
    assert [(p["start"], p["end"]) for p in phases] == [pytest.approx((2.0, 3.0)),
                                                        pytest.approx((3.0, 4.5))]


def test_a_program_that_cannot_take_the_state_is_refused(spin_up):
    drilling = with_operation("horizontal_well.yaml", """
operation:
  surface_rpm: 60
  flow_rate: "400 gpm"
  program: [{mode: drilling, duration: 1, wob_setpoint: "40 kN"}]
""", SIM, extra=PRESCRIBED)
    with pytest.raises(InitialStateError, match="on bottom") as raised:
        _run(drilling, spin_up["folder"] / "drill.h5", initial_state=spin_up["half"])
    assert raised.value.exit_code == EXIT_INVALID_INPUT


def test_a_study_of_programs_shares_its_spin_up(tmp_path):
    """base_spin_up with a program as the base: the base (with the overrides every case
    shares) runs once for the spin-up; every case runs its whole program from there."""
    from drillsim.sweep import STATUS_OK, load_study
    from drillsim.sweep.runner import SPIN_UP_FILE, execute_study

    base = tmp_path / "program.yaml"
    base.write_text(with_operation("horizontal_well.yaml", """
operation:
  surface_rpm: 60
  flow_rate: "400 gpm"
  ramp_time: 0.5
  program:
    - {name: hold, mode: rotating_off_bottom, duration: 0.5}
    - {name: step, duration: 0.5, ramp_time: 0.2}
""", SIM, extra=PRESCRIBED))
    study = tmp_path / "study.yaml"
    study.write_text(f"base: {base}\noutput: out\nbase_spin_up: 1 s\ngrid:\n"
                     "  operation.program.1.surface_rpm: [90, 120]\n")
    report = execute_study(load_study(study), workers=1)
    assert [r.status for r in report.rows] == [STATUS_OK, STATUS_OK]
    with h5py.File(tmp_path / "out" / SPIN_UP_FILE) as f:
        assert f["time"][-1] == pytest.approx(1.0)
    for row in report.rows:
        rpm = row.case.overrides["operation.program.1.surface_rpm"]
        with h5py.File(row.path) as f:
            t = f["time"][:]
            phase = f["operation/phase"][:]
            quill = f["surface/top_drive_angular_velocity"][:]
        assert t[0] == pytest.approx(1.0) and t[-1] == pytest.approx(2.0)
        assert list(np.unique(phase)) == [1, 2]
        assert quill[-1] == pytest.approx(rpm * RPM_TO_RAD_S, rel=1e-12)
