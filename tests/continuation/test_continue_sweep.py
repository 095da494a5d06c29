"""A study whose cases start from a common state: `initial_state:` (a run file, relative
to the study file) or `base_spin_up:` (the base run once for that long)."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from drillsim.continuation import InitialStateError
from drillsim.errors import ConfigError
from drillsim.sweep import STATUS_OK, load_study
from drillsim.sweep.runner import SPIN_UP_FILE, execute_study
from tests.continuation.conftest import HORIZONTAL, TOTAL, histories

# as the runs of conftest (SHORT): the same output interval, so the same discretisation
SHARED = """  operation.ramp_time: [0.5]
  simulation.output.interval: [0.1]
  simulation.duration: [0.3]
"""


def study_file(folder, body: str):
    path = folder / "study.yaml"
    path.write_text(f"base: {HORIZONTAL}\noutput: out\n{body}")
    return path


def test_cases_start_from_the_initial_state(rotating, tmp_path):
    (tmp_path / "states").mkdir()
    state = tmp_path / "states" / "spun.h5"
    state.write_bytes(rotating["half"].read_bytes())
    path = study_file(tmp_path, "initial_state: states/spun.h5\ngrid:\n" + SHARED
                      + "  operation.surface_rpm: [60, 90]\n")
    study = load_study(path)
    assert study.initial_state == state.resolve()
    report = execute_study(study, workers=1)
    assert [r.status for r in report.rows] == [STATUS_OK, STATUS_OK]
    same = next(r for r in report.rows if r.case.overrides["operation.surface_rpm"] == 60)
    with h5py.File(same.path, "r") as f:
        assert f["time"][0] == pytest.approx(TOTAL / 2)
        assert f.attrs["initial_state"] == str(state.resolve())
    # the case at the base's own speed is the base run going on, to the bit
    a, b = histories(rotating["whole"]), histories(same.path)
    rows = len(b["time"])
    start = int(np.flatnonzero(a["time"] == b["time"][0])[0])
    for key in b:
        assert np.array_equal(a[key][start:start + rows], b[key]), key
    # run again: every case reused; a new state makes them run again
    again = execute_study(load_study(path), workers=1)
    assert len(again.reused) == 2
    with h5py.File(state, "r+") as f:
        f["state"]["y"][0] += 1e-9
    third = execute_study(load_study(path), workers=1)
    assert len(third.reused) == 0 and len(third.ran) == 2


def test_a_case_that_does_not_fit_the_state_stops_the_study(rotating, tmp_path):
    (tmp_path / "s.h5").write_bytes(rotating["half"].read_bytes())
    path = study_file(tmp_path, "initial_state: s.h5\ngrid:\n" + SHARED
                      + "  operation.mode: [rotating_off_bottom, drilling]\n")
    with pytest.raises(ConfigError) as caught:
        execute_study(load_study(path), workers=1)
    assert caught.value.exit_code == 2
    (problem,) = caught.value.problems
    assert problem.path == "initial_state" and problem.line == 3
    assert "case mode=drilling" in problem.message and "off bottom" in problem.message
    assert not list((tmp_path / "out").glob("*.h5"))  # nothing ran


def test_base_spin_up_runs_once(tmp_path):
    path = study_file(tmp_path, "base_spin_up: 1 s\ngrid:\n" + SHARED
                      + "  operation.surface_rpm: [60, 90]\n")
    study = load_study(path)
    assert study.spin_up == 1.0
    report = execute_study(study, workers=1)
    assert [r.status for r in report.rows] == [STATUS_OK, STATUS_OK]
    spin = study.output / SPIN_UP_FILE
    with h5py.File(spin, "r") as f:
        assert f.attrs["complete"]
        assert f["time"][-1] == pytest.approx(1.0)
    for row in report.rows:
        with h5py.File(row.path, "r") as f:
            assert f["time"][0] == pytest.approx(1.0)
            assert f["time"][-1] == pytest.approx(1.3)
    made = spin.stat().st_mtime_ns
    again = execute_study(load_study(path), workers=1)
    assert len(again.reused) == 2
    assert spin.stat().st_mtime_ns == made  # the spin-up is reused too


@pytest.mark.parametrize("body, message", [
    ("initial_state: missing.h5\n", "run file not found"),
    ("initial_state: 3\n", "expected the path of a run file"),
    ("base_spin_up: 3 kg\n", "wrong dimension for a time"),
    ("base_spin_up: -1\n", "must be positive"),
    ("initial_state: x.h5\nbase_spin_up: 2\n", "not both"),
])
def test_bad_starting_state_keys(tmp_path, body, message):
    path = study_file(tmp_path, body + "grid:\n  operation.surface_rpm: [60, 90]\n")
    with pytest.raises(ConfigError, match=message) as caught:
        load_study(path)
    assert caught.value.problems[0].line is not None


def test_a_state_file_without_state_stops_the_study(rotating, tmp_path):
    old = tmp_path / "old.h5"
    old.write_bytes(rotating["half"].read_bytes())
    with h5py.File(old, "r+") as f:
        del f["state"]
    path = study_file(tmp_path, "initial_state: old.h5\ngrid:\n" + SHARED
                      + "  operation.surface_rpm: [60, 90]\n")
    with pytest.raises(InitialStateError, match="no /state group"):
        execute_study(load_study(path), workers=1)
