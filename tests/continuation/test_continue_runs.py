"""A run continued from the state of an earlier run is that run going on: with the
fixed step, a run of T seconds equals a run of T/2 continued for T/2 to the last bit
(every carried state restored, the steps on the same global step numbers); with LSODA,
to the solver tolerance."""

from __future__ import annotations

import os
import signal

import h5py
import numpy as np
import pytest

from drillsim.errors import SimulationInterrupted
from drillsim.summary import summarize
from tests.continuation.conftest import (
    HORIZONTAL,
    ROTARY,
    TOTAL,
    histories,
    run_plan,
    tail,
)


def assert_continues(whole, more) -> None:
    """Every time history of `more` is the tail of `whole`, to the bit, and the final
    state is the same."""
    a, b = histories(whole), histories(more)
    assert sorted(a) == sorted(b)
    rows = len(b["time"])
    for key in a:
        assert np.array_equal(tail(a[key], rows), b[key],
                              equal_nan=a[key].dtype.kind == "f"), key
    with h5py.File(whole, "r") as fa, h5py.File(more, "r") as fb:
        for name in fa["state"]:
            assert np.array_equal(fa["state"][name][()], fb["state"][name][()]), name
        for key in ("time", "samples", "identity", "references"):
            assert fa["state"].attrs[key] == fb["state"].attrs[key], key


def test_rotating_run_continued_is_the_whole_run_to_the_bit(rotating):
    with h5py.File(rotating["more"], "r") as f:
        t = f["time"][:]
        # time goes on from the last sample of the run continued, which is sample zero
        assert t[0] == pytest.approx(TOTAL / 2) and t[-1] == pytest.approx(TOTAL)
        assert f.attrs["complete"]
        assert f.attrs["initial_time_s"] == pytest.approx(TOTAL / 2)
        # the string sticks and slips at the wall: the check is not of a smooth run
        assert f["string/stuck"][:].any() and not f["string/stuck"][:].all()
    assert_continues(rotating["whole"], rotating["more"])


def test_the_energy_audit_goes_on_from_the_first_run(rotating):
    with h5py.File(rotating["whole"], "r") as fa, h5py.File(rotating["more"], "r") as fb:
        assert fa.attrs["energy_audit"] == fb.attrs["energy_audit"]


def test_drilling_with_motor_and_agitator_continues_to_the_bit(tmp_path):
    plan = ["operation.mode=drilling"]
    whole = run_plan(HORIZONTAL, plan, tmp_path / "whole.h5", TOTAL)
    half = run_plan(HORIZONTAL, plan, tmp_path / "half.h5", TOTAL / 2)
    more = run_plan(HORIZONTAL, plan, tmp_path / "more.h5", TOTAL / 2, initial_state=half.path)
    with h5py.File(more.path, "r") as f:
        assert "motor/differential_pressure" in f and "agitator/force" in f
        assert np.ptp(f["agitator/force"][:]) > 0
        assert f["bit/rate_of_penetration"][-1] > 0
    assert_continues(whole.path, more.path)


def test_soft_torque_continues_to_the_bit(tmp_path):
    # the low-pass of the soft-torque loop and the speed-loop integral are carried
    plan = ["top_drive.control=soft_torque", "operation.mode=drilling"]
    whole = run_plan(HORIZONTAL, plan, tmp_path / "whole.h5", 2.0)
    half = run_plan(HORIZONTAL, plan, tmp_path / "half.h5", 1.0)
    more = run_plan(HORIZONTAL, plan, tmp_path / "more.h5", 1.0, initial_state=half.path)
    assert_continues(whole.path, more.path)


def test_an_interrupted_run_continues(rotating, tmp_path):
    # SIGINT after the first chunks: the file is kept with its state at the last sample
    calls = []

    def interrupt(t, total):
        calls.append(t)
        if len(calls) == 3:
            os.kill(os.getpid(), signal.SIGINT)

    from drillsim import simulation
    from drillsim.config.loader import load_plan
    from tests.continuation.conftest import SHORT

    loaded = load_plan(HORIZONTAL, SHORT)
    cut = tmp_path / "cut.h5"
    with pytest.raises(SimulationInterrupted):
        simulation.run(loaded, cut, duration=TOTAL, progress=interrupt, chunk_wall_target=1e-9)
    with h5py.File(cut, "r") as f:
        assert not f.attrs["complete"]
        t_cut = float(f["time"][-1])
    assert 0 < t_cut < TOTAL
    more = run_plan(HORIZONTAL, [], tmp_path / "more.h5", TOTAL - t_cut, initial_state=cut)
    assert_continues(rotating["whole"], more.path)


def test_a_continued_run_can_be_continued(rotating, tmp_path):
    quarter = TOTAL / 4
    first = run_plan(HORIZONTAL, [], tmp_path / "q1.h5", quarter,
                     initial_state=rotating["half"])
    second = run_plan(HORIZONTAL, [], tmp_path / "q2.h5", quarter, initial_state=first.path)
    assert_continues(rotating["whole"], second.path)


def test_summary_of_a_continued_run_is_over_the_second_half_of_its_span(rotating):
    s = summarize(rotating["more"])
    assert s["from"] == pytest.approx(0.75 * TOTAL)
    assert s["to"] == pytest.approx(TOTAL)
    # a run from t = 0 keeps its window
    assert summarize(rotating["whole"])["from"] == 0.5 * TOTAL


def test_a_changed_set_point_acts_from_the_restored_time(rotating, tmp_path):
    # the start-up ramp is over: the new speed applies at once, not ramped from zero
    more = run_plan(HORIZONTAL, ["operation.surface_rpm=120"], tmp_path / "fast.h5", 0.5,
                    initial_state=rotating["half"])
    with h5py.File(more.path, "r") as f, h5py.File(rotating["half"], "r") as g:
        w = f["surface/top_drive_angular_velocity"][:]
        w0 = g["surface/top_drive_angular_velocity"][-1]
        assert w[0] == w0
        assert w[-1] > 1.2 * w0


# LSODA restarts its history (step size, order) at the restored state, so the two runs
# are two integrations of the same equations, each within the error the tolerances
# allow: they agree to a small multiple of it, here 1e-3 of each channel's range (the
# float32 along-string channels and the tanh friction, whose force turns with the slip
# speed over the smoothing speed, magnify it most), plus the absolute tolerance of the
# channel's integration (the energies: energy_atol 1e-3 J; the rest: 1e-6 SI).
LSODA_RANGE_TOLERANCE = 1e-3


def test_lsoda_continues_to_the_solver_tolerance(tmp_path):
    plan = ["simulation.integrator.method=lsoda", "simulation.output.interval=0.05"]
    whole = run_plan(ROTARY, plan, tmp_path / "whole.h5", 0.4)
    half = run_plan(ROTARY, plan, tmp_path / "half.h5", 0.2)
    more = run_plan(ROTARY, plan, tmp_path / "more.h5", 0.2, initial_state=half.path)
    a, b = histories(whole.path), histories(more.path)
    assert sorted(a) == sorted(b)
    rows = len(b["time"])
    assert np.array_equal(tail(a["time"], rows), b["time"])
    for key in a:
        x = tail(a[key], rows).astype(float)
        y = b[key].astype(float)
        floor = 1e-3 if key.startswith("energy/") else 1e-6
        limit = LSODA_RANGE_TOLERANCE * float(np.max(np.abs(a[key]))) + floor
        assert float(np.max(np.abs(x - y))) <= limit, key


def test_implicit_drilling_continues_to_the_bit(tmp_path):
    # method implicit carries the same state as the fixed step (its scratch rows are
    # rebuilt every step), so a continued run is the whole run to the bit
    plan = ["operation.mode=drilling", "simulation.integrator.method=implicit"]
    whole = run_plan(HORIZONTAL, plan, tmp_path / "whole.h5", TOTAL)
    half = run_plan(HORIZONTAL, plan, tmp_path / "half.h5", TOTAL / 2)
    more = run_plan(HORIZONTAL, plan, tmp_path / "more.h5", TOTAL / 2, initial_state=half.path)
    assert_continues(whole.path, more.path)
