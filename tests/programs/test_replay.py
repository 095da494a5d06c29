"""Replay: a synthetic surface log made by running a program drives a second run that
reproduces the program's hookload and surface torque; bad logs are exit 2 with the
file line.

The source program (horizontal well, mud motor): rotate off bottom 3 s, drill 10 s (the
autodriller tags bottom), pick up 5 s. Its log has a row every 0.1 s. The replay moves
the block through the logged heights (positions linear between rows), ramps the quill
set point linearly between rows and holds flow and WOB set point; the mode column keeps
the top drive and the bit as in the program. Tolerances, RMS of simulated - recorded
over the whole run: hookload within 2 % of its mean (measured 0.98 %; 1.36 % with rows
every 0.5 s), surface torque within 1 % of its mean (measured 0.21 %; 0.52 % at 0.5 s).
Nearly all the hookload difference is at the start of the pick-up (13-15 s, up to
14 kN for a moment): the block's velocity is constant within each 0.1 s row instead of
the program's smooth ramp, and the moment the string breaks free of the wall, to
which the hookload is most sensitive, moves with it.
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from drillsim.errors import FieldDataError
from drillsim.replay import write_surface_log
from drillsim.simulation import run
from drillsim.summary import summarize
from tests.cli_runner import invoke_cli

from .plans import load, with_operation

SIM = "simulation: {output: {interval: 0.05}}"
SOURCE = """
operation:
  flow_rate: "400 gpm"
  ramp_time: 1
  bit_depth: 2869.9
  program:
    - {name: spin, mode: rotating_off_bottom, duration: 3, surface_rpm: 60}
    - {name: drill, mode: drilling, duration: 10, wob_setpoint: "40 kN"}
    - {name: pick_up, mode: pick_up, duration: 5, trip_speed: 0.1}
"""


def _replay_plan(log, max_gap=60):
    return with_operation("horizontal_well.yaml", f"""
operation:
  mode: rotating_off_bottom
  flow_rate: "400 gpm"
  bit_depth: 2869.9
  replay: {{file: {log}, max_gap: {max_gap}}}
""", SIM)


@pytest.fixture(scope="module")
def replayed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("replay")
    source = folder / "source.h5"
    run(load(with_operation("horizontal_well.yaml", SOURCE, SIM)), source)
    log = folder / "log.csv"
    rows = write_surface_log(source, log, every=0.1)
    out = folder / "replay.h5"
    run(load(_replay_plan(log), folder), out)
    return source, log, out, rows


def test_replaying_a_programs_own_log_reproduces_hookload_and_torque(replayed):
    source, log, out, rows = replayed
    assert rows == 181
    metrics = summarize(out, start=0.0)
    with h5py.File(source) as f:
        hookload = f["surface/hookload"][:]
        torque = f["surface/torque"][:]
    with h5py.File(out) as f:
        assert f["time"].shape == (361,)
        recorded = f["field/hookload"][:]
        assert f["field/hookload"].attrs["units"] == "N"
    # the recording stored beside the simulation is the source, interpolated
    assert np.allclose(recorded[::2], hookload[::2], rtol=1e-6)
    assert metrics["hookload_residual_rms"] < 0.02 * np.mean(hookload)
    assert metrics["surface_torque_residual_rms"] < 0.01 * np.mean(torque)
    assert abs(metrics["hookload_residual_mean"]) <= metrics["hookload_residual_rms"]


def test_the_summary_of_a_replay_names_the_residuals(replayed):
    *_, out, _ = replayed
    result = invoke_cli(["summary", out, "--json"])
    assert '"surface_torque_residual_rms"' in result.stdout


@pytest.mark.parametrize("content, message", [
    ("t_s,surface_rpm\n0,0\n1,10\n", "line 1: unknown column 't_s'"),
    ("surface_rpm\n0\n10\n", "line 1: no time column"),
    ("time_s,surface_rpm\n0,0\n1,10\n1,20\n", "line 4: time 1 s does not increase"),
    ("time_s,surface_rpm\n0,0\n1,10\n80,20\n", "line 4: 79 s since the row before"),
    ("time_s,hookload\n0,1\n1,1\n", "line 1: column 'hookload' has no unit"),
    ("time,surface_rpm\n0,0\n1,10\n", "line 1: column 'time' has no unit"),
    ("# comment\ntime_s,surface_rpm\n0,0\n1,x\n", "line 4: surface_rpm = 'x' is not a number"),
])
def test_a_bad_log_is_exit_2_with_its_line(tmp_path, content, message):
    log = tmp_path / "log.csv"
    log.write_text(content)
    with pytest.raises(FieldDataError, match=message):
        run(load(_replay_plan(log), tmp_path), tmp_path / "x.h5")
    plan = tmp_path / "plan.yaml"
    plan.write_text(_replay_plan(log))
    result = invoke_cli(["run", plan, "-o", tmp_path / "y.h5", "--quiet"], code=2)
    assert message in result.stderr


def test_max_gap_is_the_plans(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text("time_s,surface_rpm\n0,0\n1,10\n5,20\n")
    with pytest.raises(FieldDataError, match="more than operation.replay.max_gap \\(2 s\\)"):
        run(load(_replay_plan(log, max_gap=2), tmp_path), tmp_path / "x.h5")


LAS = """~Version
 VERS.   2.0 :
 WRAP.   NO  :
~Well
 NULL.  -999.25 :
~Curve
 TIME.s      : elapsed time
 RPM .rpm    : rotary speed
 BPOS.m      : block height
 HKLD.kN     : hookload
~A
 0.0  0.0  0.0  370
 0.5  20   0.0  371
 1.0  40   -0.01  372
"""


def test_a_las_log_is_read_with_its_curve_units(tmp_path):
    from drillsim.replay import read_replay

    log_file = tmp_path / "log.las"
    log_file.write_text(LAS)
    log = read_replay(load(_replay_plan(log_file), tmp_path).plan, tmp_path)
    assert list(log.time) == [0.0, 0.5, 1.0]
    assert list(log.values["surface_rpm"]) == [0.0, 20.0, 40.0]
    assert list(log.values["hookload"]) == [370e3, 371e3, 372e3]
    log_file.write_text(LAS.replace(" 1.0  40", " 0.5  40"))
    with pytest.raises(FieldDataError, match="line 3: time 0.5 s does not increase"):
        read_replay(load(_replay_plan(log_file), tmp_path).plan, tmp_path)
