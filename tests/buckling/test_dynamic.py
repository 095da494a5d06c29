"""The dynamic model with `simulation.buckling: helical_contact` against the static one.

V10c (tests/verification/test_dynamics.py) at steady slack-off, with buckling: the
horizontal well without agitator and motor slacking off at 0.1 m/s. The kick-off end
of the vertical string carries the lateral's drag in compression and the lower 130 m
of the HWDP above the KOP is a helix (vertical limit 5.55 (E I w_b²)^(1/3)), so the
contact force raises the drag by about 1.4 kN (0.6 % of the hookload). The dynamic
model uses the same k_h T² with its instantaneous spring forces.
"""

from __future__ import annotations

import numpy as np
import pytest

from drillsim import layout as L
from drillsim.buckling import BUCKLED_HELICAL
from drillsim.torque_drag import torque_drag
from tests.verification import dyn_helpers as dh

V = 0.1  # m/s


@pytest.fixture(scope="module")
def slack_off_run():
    return dh.simulate(dh.HORIZONTAL_WELL, 40.0, "operation.mode=slack_off",
                       "operation.surface_rpm=0", f"operation.trip_speed={V}",
                       "simulation.buckling=helical_contact")


def _axial_damping(model) -> float:
    """c_h' L v: the axial mud damping of the string sliding rigidly, N."""
    return model.plan.simulation.axial_damping_per_length * float(model.bundle.length.sum()) * V


def test_steady_slack_off_matches_the_static_model_with_buckling(slack_off_run):
    r = slack_off_run
    model = r.model
    bw = model.plan.rig.block_weight
    with_buckling = torque_drag(model.bundle, block_weight=bw, buckling="helical_contact")
    without = torque_drag(model.bundle, block_weight=bw)
    ref = with_buckling.slack_off_hookload - _axial_damping(model)
    plain = without.slack_off_hookload - _axial_damping(model)
    # the contact force is worth 0.57 % of the hookload here
    assert (plain - ref) / ref == pytest.approx(0.0057, abs=0.001)
    w = r.window(20.0, 40.0)
    assert r.onode[L.ON_STUCK][w].mean() < 0.005
    hl = r.mean(L.O_HOOKLOAD, 20.0, 40.0)
    # Window 20-40 s as V10c. Its remaining axial oscillation biases the mean by about
    # 0.02-0.03 % (V10c measured +0.022 % without buckling); measured -0.028 % against
    # the static model with buckling, +0.59 % against the one without. 0.2 % tells the
    # two apart by more than 3x.
    assert hl == pytest.approx(ref, rel=0.002)
    assert abs(hl - plain) / plain > 0.004


def test_buckled_state_along_the_string(slack_off_run):
    r = slack_off_run
    w = r.window(20.0, 40.0)
    code = r.onode[L.ON_BUCKLING][w]
    md = r.model.bundle.md_bottom
    static = torque_drag(r.model.bundle, buckling="helical_contact").buckling
    (top, bottom), = static.helical_intervals
    # the nodes inside the static helix are helical, those well outside it never; the
    # axial oscillation left in the window (hookload std ~6 kN) moves the ends, so a node
    # next to an end leaves the helix in some samples: measured helical in 91.7 % of the
    # samples at 1006.7 m (30 m inside the static end), 100 % further in
    inside = (md > top + 30.0) & (md < bottom - 1.0)
    outside = (md < top - 60.0) | (md > bottom + 60.0)
    assert inside.any()
    assert (code[:, inside] == BUCKLED_HELICAL).mean(axis=0).min() > 0.85
    assert np.all(code[:, outside] == 0)
    # the normal force of a helical node is the soft string plus k_h T²
    i = int(np.flatnonzero(inside)[0])
    assert r.onode[L.ON_NORMAL][w][:, i].mean() > 0.0


def test_normal_force_output_is_soft_string_plus_mitchell(slack_off_run):
    r = slack_off_run
    NP = r.model.NP
    w = r.window(30.0, 30.5)
    T = r.onode[L.ON_AXIAL_FORCE][w]
    N = r.onode[L.ON_NORMAL][w]
    soft = np.hypot(T * NP[L.NP_DAZI] * NP[L.NP_SIN], T * NP[L.NP_DINC] - NP[L.NP_W] * NP[L.NP_SIN])
    helix = -T >= NP[L.NP_FHEL]
    expected = soft + np.where(helix, NP[L.NP_KHEL] * T * T, 0.0)
    # outputs are float32 (7 digits): 1e-5 relative
    np.testing.assert_allclose(N, expected, rtol=1e-5, atol=1e-3)
    assert helix.any()
