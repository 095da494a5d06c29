"""The agitator inside a simulation (MODEL.md 7.1): flow laws, direct overrides, and the
replay of a measured force-time table (issue 8)."""

import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from drillsim import simulation
from drillsim.config.loader import load_plan
from drillsim.summary import summarize

PLAN = Path(__file__).resolve().parents[2] / "configs" / "horizontal_well.yaml"
SLIDING = ["operation.mode=sliding", "operation.wob_setpoint=60 kN", "simulation.duration=20"]


def _run(tmp_path, name, overrides):
    out = tmp_path / f"{name}.h5"
    simulation.run(load_plan(PLAN, overrides), out, overwrite=True)
    return out


def _sine_table(path: Path, frequency: float, amplitude: float, points: int = 201) -> Path:
    t = np.linspace(0.0, 1.0 / frequency, points)
    rows = ["time_s,force_kN"] + [f"{ti:.12f},{amplitude * math.sin(2 * math.pi * frequency * ti) / 1e3:.12f}"
                                  for ti in t]
    path.write_text("\n".join(rows) + "\n")
    return path


# no wall friction: see the test below
FRICTIONLESS = [f"wellbore.{i}.friction.{k}=0" for i in (0, 1) for k in ("static", "kinetic")]


def test_replayed_sine_table_matches_the_builtin_sine(tmp_path):
    """One period of 40 kN at 5 Hz sampled at 200 intervals: linear interpolation between
    samples differs from the sine by at most 40 kN (pi/200)^2/8 = 12 N (3e-4 of the
    amplitude). That is what the replay must get right, and it is checked on the force.

    The run summaries are compared on a string without wall friction. With friction the
    wall contacts switch between stick and slip, and a 12 N difference in the forcing
    changes which contacts stick when (2.6 % of the stuck flags differ after 20 s), so a
    10 s mean of WOB drifts by 0.1-0.7 % whatever the replay does: a chaotic quantity,
    not a test of the replay. Without wall stick-slip the response is smooth in the
    forcing: measured agreement 1e-7 .. 8e-5 (wob_std); 1e-3 is three times the relative
    forcing difference. Both runs take the same step: left to the default rules they do
    not on the lumped mesh, where the agitator sets the step (the built-in 5 Hz sine
    2.5 ms, the table 1.667 ms), and the summaries would compare two steps."""
    same_step = ["simulation.integrator.dt=1 ms"]
    builtin = _run(tmp_path, "sine", SLIDING + FRICTIONLESS + same_step + [
        "string.agitator.frequency=5", "string.agitator.force_amplitude=40 kN"])
    table = _sine_table(tmp_path / "sine.csv", 5.0, 40e3)
    replay = _run(tmp_path, "table", SLIDING + FRICTIONLESS + same_step + [
        f"string.agitator.force_table={table}"])
    a, b = summarize(builtin), summarize(replay)
    for key in ("wob_mean", "wob_std", "surface_wob_mean", "rop_mean", "hookload_mean",
                "bit_rpm_mean", "tob_mean"):
        assert b[key] == pytest.approx(a[key], rel=1e-3, abs=1e-9), key
    with h5py.File(builtin) as fa, h5py.File(replay) as fb:
        fa_force = fa["agitator/force"][:]
        fb_force = fb["agitator/force"][:]
        work_a = fa["energy/agitator_work"][-1]
        work_b = fb["energy/agitator_work"][-1]
    assert np.max(np.abs(fa_force - fb_force)) < 40.0  # N, interpolation + rounding
    assert np.max(np.abs(fa_force)) == pytest.approx(40e3, rel=1e-3)  # the tool is on
    assert work_b == pytest.approx(work_a, rel=1e-3)


def test_table_is_repeated_periodically(tmp_path):
    table = _sine_table(tmp_path / "sine.csv", 2.0, 10e3)
    out = _run(tmp_path, "periodic", ["simulation.duration=3", "operation.ramp_time=0",
                                      f"string.agitator.force_table={table}"])
    with h5py.File(out) as f:
        t = f["time"][:]
        force = f["agitator/force"][:]
    expected = 10e3 * np.sin(2 * math.pi * 2.0 * t)
    assert np.max(np.abs(force - expected)) < 10e3 * (math.pi / 200) ** 2  # interpolation


def test_flow_laws_and_direct_override(tmp_path):
    # f = c_f Q, F_a = c_F Q^2 at 400 gpm with the defaults 508 Hz/(m3/s), 4e7 N/(m3/s)^2
    q = 400 * 3.785411784e-3 / 60
    out = _run(tmp_path, "flow", ["simulation.duration=2", "operation.ramp_time=0"])
    with h5py.File(out) as f:
        t = f["time"][:]
        force = f["agitator/force"][:]
    spectrum = np.abs(np.fft.rfft(force - force.mean()))
    freq = np.fft.rfftfreq(force.size, t[1] - t[0])
    assert freq[np.argmax(spectrum)] == pytest.approx(508 * q, abs=0.5)  # 1/T resolution
    assert np.max(np.abs(force)) == pytest.approx(4.0e7 * q**2, rel=0.02)
    # a direct amplitude of 0 switches the tool off whatever the flow law says
    off = _run(tmp_path, "off", ["simulation.duration=1", "string.agitator.force_amplitude=0"])
    with h5py.File(off) as f:
        assert np.max(np.abs(f["agitator/force"][:])) == 0.0


def test_bad_force_table_is_an_input_error(tmp_path):
    from drillsim.errors import ConfigError

    bad = tmp_path / "bad.csv"
    bad.write_text("time,force\n0,1\n")
    with pytest.raises(ConfigError) as info:
        simulation.run(load_plan(PLAN, [f"string.agitator.force_table={bad}"]),
                       tmp_path / "x.h5", overwrite=True)
    assert "time_s" in str(info.value)


def test_mean_force_pushes_downhole(tmp_path):
    """The sign of the agitator force (downhole positive, MODEL.md 7.1 F_0): a steady
    push on the string hanging off bottom is carried by the hook, so +20 kN raises the
    hookload and -20 kN lowers it, by at most 20 kN (the wall friction takes some: the
    string rotates at 60 rpm but the push also moves it axially; measured 78 %). A zero
    mean sine cannot show the sign; this can, wherever in the force path it is lost."""
    common = ["simulation.duration=10", "string.agitator.force_amplitude=0"]
    hookload = {}
    for f0 in (0.0, 20e3, -20e3):
        out = _run(tmp_path, f"mean{f0:+.0f}", common + [f"string.agitator.mean_force={f0}"])
        hookload[f0] = summarize(out)["hookload_mean"]
        with h5py.File(out) as f:
            # as recorded, from the first step on (sample 0 is the static initial state)
            np.testing.assert_array_equal(f["agitator/force"][1:], f0)
    up = hookload[20e3] - hookload[0.0]
    down = hookload[-20e3] - hookload[0.0]
    assert 10e3 < up <= 20e3, up
    assert -20e3 <= down < -10e3, down
