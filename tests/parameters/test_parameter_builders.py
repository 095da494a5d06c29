"""The small pieces build_model is made of: unit factors, parameter builders and the
plan checks that need built values (drillsim.units, drillsim.parameters,
drillsim.config.operating_point)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from drillsim import layout as L
from drillsim import params
from drillsim.config.checks import resolve_file
from drillsim.config.loader import load_plan
from drillsim.config.operating_point import check_agitator_drive
from drillsim.errors import ConfigError
from drillsim.parameters.initial_state import static_tension
from drillsim.parameters.mud_motor import rotor_no_load_speed
from drillsim.parameters.operation import block_speed, surface_speed
from drillsim.parameters.top_drive import available_quill_torque
from drillsim.units import DEG_TO_RAD, RAD_S_TO_RPM, RPM_TO_RAD_S

ROOT = Path(__file__).resolve().parents[2]
VERTICAL = ROOT / "configs" / "vertical_well.yaml"


def test_unit_factors_say_their_direction():
    assert RPM_TO_RAD_S == 2.0 * math.pi / 60.0  # 60 rpm is 2 pi rad/s
    assert 60.0 * RPM_TO_RAD_S == pytest.approx(2.0 * math.pi, rel=1e-15)
    assert RAD_S_TO_RPM == 60.0 / (2.0 * math.pi)
    assert RPM_TO_RAD_S * RAD_S_TO_RPM == pytest.approx(1.0, rel=1e-15)
    assert DEG_TO_RAD == math.pi / 180.0
    assert params.RPM is RPM_TO_RAD_S  # the older name, kept for existing imports


def test_surface_speed_is_the_set_rpm_in_rad_s():
    op = load_plan(VERTICAL, ["operation.surface_rpm=75"]).plan.operation
    assert surface_speed(op) == 75.0 * RPM_TO_RAD_S


@pytest.mark.parametrize("mode, sign", [("pick_up", -1.0), ("slack_off", 1.0),
                                        ("rotating_off_bottom", 0.0), ("drilling", 0.0)])
def test_block_speed_of_each_mode(mode, sign):
    op = load_plan(VERTICAL, [f"operation.mode={mode}", "operation.trip_speed=0.3"]
                   ).plan.operation
    assert block_speed(op) == sign * 0.3


def _top_drive_scalars(breakdown=10e3, gear=8.0, pole_pairs=3.0, base=60.0, limit=0.0):
    SP = np.zeros(L.N_SP)
    SP[L.SP_TD_TB], SP[L.SP_TD_NG], SP[L.SP_TD_POLE_PAIRS] = breakdown, gear, pole_pairs
    SP[L.SP_TD_FBASE], SP[L.SP_TD_TLIM] = base, limit
    return SP


def test_quill_torque_below_and_above_the_base_frequency():
    SP = _top_drive_scalars()
    # f_s = p n_g |omega| / (2 pi) = 60 Hz at omega = 2 pi 60 / (3 x 8) = 15.708 rad/s
    base_speed = 2.0 * math.pi * 60.0 / 24.0
    assert available_quill_torque(SP, 0.5 * base_speed) == pytest.approx(80e3, rel=1e-15)
    # field weakening: T_b (f_base / f_s)^2 at twice the base frequency
    assert available_quill_torque(SP, -2.0 * base_speed) == pytest.approx(20e3, rel=1e-12)
    limited = _top_drive_scalars(limit=30e3)
    assert available_quill_torque(limited, 0.5 * base_speed) == 30e3


def test_rotor_no_load_speed():
    # w_rel = 2 pi Q / V_r: 0.015 m3 per revolution at 0.025 m3/s is 1.667 rev/s
    assert rotor_no_load_speed(0.025, 0.015) == pytest.approx(2 * math.pi * 0.025 / 0.015)


def test_static_tension_adds_the_axial_weight_from_the_bit_up():
    loaded = load_plan(VERTICAL)
    bundle, _ = params.bundle_from_loaded(loaded)
    f = static_tension(bundle, 50e3)
    assert f[-1] == -50e3
    assert f[0] == pytest.approx(bundle.weight_buoyed.sum() - 50e3, rel=1e-12)
    np.testing.assert_allclose(f[:-1] - f[1:], bundle.weight_buoyed, rtol=1e-9)


def test_resolve_file_with_and_without_a_plan_folder(tmp_path):
    assert resolve_file("t.csv", tmp_path) == tmp_path / "t.csv"
    assert resolve_file("t.csv", None) == Path("t.csv")
    assert resolve_file(str(tmp_path / "t.csv"), "/elsewhere") == tmp_path / "t.csv"
    assert resolve_file("~/t.csv", tmp_path) == Path.home() / "t.csv"


def test_agitator_drive_must_be_finite():
    check_agitator_drive(2, 16.0, 1e5, 0.03)  # finite: no problem
    with pytest.raises(ConfigError) as info:
        check_agitator_drive(2, math.inf, 1e5, 1e300)
    (problem,) = info.value.problems
    assert problem.path == "operation.flow_rate"
    assert "string.2.frequency and force_amplitude" in problem.message
