"""Closed-form and identity checks of programs run end to end (short runs of the vertical
and horizontal wells; a few seconds each).

- the prescribed quill follows the smooth ramp between phases exactly (to rounding:
  1e-12 relative), with the fixed and the implicit integrator;
- a program of two identical phases, and a program of one phase, give every dataset of
  the one-mode run of the same duration to the bit (a boundary where nothing changes
  rewrites nothing), with either integrator;
- sliding holds the quill; pumps off stop the agitator; rotating off bottom to drilling
  lowers the block at the autodriller's feed limit until the bit tags bottom.
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from drillsim.simulation import run
from drillsim.units import RPM_TO_RAD_S

from .plans import datasets, load, with_operation

SIM = "simulation: {output: {interval: 0.05}}"


def _smooth(s):
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


@pytest.mark.parametrize("method", ["fixed", "implicit"])
def test_the_quill_speed_follows_the_ramp_between_phases(tmp_path, method):
    sim = "simulation: {integrator: {method: %s}, output: {interval: 0.05}}" % method
    text = with_operation("vertical_well.yaml", """
operation:
  bit_depth: 1499
  program:
    - {name: a, mode: rotating_off_bottom, duration: 2, surface_rpm: 60, ramp_time: 0.5}
    - {name: b, duration: 3, surface_rpm: 90, ramp_time: 1.5}
    - {name: c, duration: 2, surface_rpm: 30, ramp_time: 0}
""", sim, extra="top_drive: {model: prescribed}\n")
    out = tmp_path / "ramp.h5"
    run(load(text), out)
    with h5py.File(out) as f:
        t = f["time"][:]
        w = f["surface/top_drive_angular_velocity"][:]
        w_set = f["operation/top_drive_speed_setpoint"][:]
        phase = f["operation/phase"][:]
    w1, w2, w3 = (rpm * RPM_TO_RAD_S for rpm in (60.0, 90.0, 30.0))
    # omega(t) = w_prev + (w_set - w_prev) r((t - t0) / T)
    # (a boundary sample ends its phase; sample times are step counts times dt)
    expected = np.where(t <= 2.0 + 1e-9, w1 * _smooth(t / 0.5),
                        np.where(t <= 5.0 + 1e-9, w1 + (w2 - w1) * _smooth((t - 2.0) / 1.5),
                                 w3))
    assert np.allclose(w, expected, rtol=1e-12, atol=1e-12)
    assert np.allclose(w_set, expected, rtol=1e-12, atol=1e-12)
    assert list(np.unique(phase)) == [1, 2, 3]
    assert phase[np.searchsorted(t, 2.0)] == 1 and phase[np.searchsorted(t, 2.0) + 1] == 2


ONE_MODE = """
operation:
  mode: rotating_off_bottom
  surface_rpm: 70
  bit_depth: 1499
  ramp_time: 0.5
"""


@pytest.mark.parametrize("method", ["fixed", "implicit"])
@pytest.mark.parametrize("program", [
    "[{mode: rotating_off_bottom, duration: 1.5}, {duration: 1.5}]",
    "[{mode: rotating_off_bottom, duration: 3}]",
])
def test_identical_phases_equal_one_mode_to_the_bit(tmp_path, program, method):
    integrator = "integrator: {method: %s}, " % method
    plain = with_operation("vertical_well.yaml", ONE_MODE,
                           "simulation: {duration: 3, %soutput: {interval: 0.05}}" % integrator)
    prog = with_operation("vertical_well.yaml", f"""
operation:
  surface_rpm: 70
  bit_depth: 1499
  ramp_time: 0.5
  program: {program}
""", "simulation: {%soutput: {interval: 0.05}}" % integrator)
    run(load(plain), tmp_path / "plain.h5")
    run(load(prog), tmp_path / "prog.h5")
    a, b = datasets(tmp_path / "plain.h5"), datasets(tmp_path / "prog.h5")
    assert set(b) - set(a) == {name for name in b if name.startswith("operation/")}
    for name, values in a.items():
        assert np.array_equal(values, b[name]), name


HW_SLIDE = """
operation:
  ramp_time: 1
  bit_depth: 2869.9
  program:
    - {name: spin, mode: rotating_off_bottom, duration: 2, surface_rpm: 60, flow_rate: "400 gpm"}
    - {name: drill, mode: drilling, duration: 10, wob_setpoint: "40 kN"}
    - {name: slide, mode: sliding, duration: 3, ramp_time: 1}
    - {name: pumps_off, duration: 3, flow_rate: 0}
"""


def test_transitions_tag_bottom_hold_the_quill_and_stop_the_agitator(tmp_path):
    out = tmp_path / "slide.h5"
    run(load(with_operation("horizontal_well.yaml", HW_SLIDE, SIM)), out)
    with h5py.File(out) as f:
        t = f["time"][:]
        phase = f["operation/phase"][:]
        wob = f["bit/weight_on_bit"][:]
        block = f["surface/block_position"][:]
        quill = f["surface/top_drive_angular_velocity"][:]
        agitator = f["agitator/force"][:]
        flow = f["operation/flow_rate"][:]
    spin, drill, slide, off = (phase == k for k in (1, 2, 3, 4))
    assert np.all(wob[spin] == 0.0) and np.all(block[spin] == 0.0)
    # the autodriller lowers the block at its feed limit (0.02 m/s) until the bit tags
    tag = t[drill][np.argmax(wob[drill] > 1e3)]
    assert wob[drill].max() > 20e3
    lowering = drill & (t < tag - 0.5)
    speed = np.diff(block[lowering]) / np.diff(t[lowering])
    assert np.allclose(speed[5:], 0.02, rtol=1e-6)
    # sliding holds the quill after the ramp down
    assert np.all(quill[slide & (t > t[slide][0] + 1.0)] == 0.0)
    # pumps off: no flow and no agitator force
    assert np.all(flow[off] == 0.0) and np.all(agitator[off & (t > t[off][0])] == 0.0)
