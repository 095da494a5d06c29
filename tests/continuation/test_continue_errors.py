"""An initial state that cannot start the run is exit 2 saying why: another string,
another segmentation or integrator, on/off bottom, a file without a state (an older
drillsim), a run that failed, not a run file. And the CLI option."""

from __future__ import annotations

import shutil

import h5py
import pytest

from drillsim.continuation import InitialStateError, differences, read_state
from drillsim.errors import EXIT_INVALID_INPUT
from tests.cli_runner import invoke_cli
from tests.continuation.conftest import CONFIGS, HORIZONTAL, SHORT, TOTAL, run_plan


def refused(rotating, tmp_path, plan, overrides) -> str:
    with pytest.raises(InitialStateError) as caught:
        run_plan(plan, overrides, tmp_path / "x.h5", 0.2, initial_state=rotating["half"])
    assert caught.value.exit_code == EXIT_INVALID_INPUT
    assert not (tmp_path / "x.h5").exists()
    return str(caught.value)


def test_another_string_is_refused(rotating, tmp_path):
    message = refused(rotating, tmp_path, CONFIGS / "vertical_well.yaml", [])
    assert "another string" in message and "number of nodes" in message


def test_another_segment_property_is_named(rotating, tmp_path):
    # the same nodes, heavier drill pipe: the masses and the stiffnesses differ, by node
    message = refused(rotating, tmp_path, HORIZONTAL, ["string.0.id=4.0 in"])
    assert "segment masses" in message and "first at node" in message
    assert "node measured depths" not in message


def test_another_time_step_is_refused(rotating, tmp_path):
    message = refused(rotating, tmp_path, HORIZONTAL, ["simulation.integrator.dt=2e-5"])
    assert "time step" in message


def test_another_integrator_is_refused(rotating, tmp_path):
    message = refused(rotating, tmp_path, HORIZONTAL, ["simulation.integrator.method=lsoda"])
    assert "simulation.integrator.method: 'fixed' in the file, 'lsoda' here" in message


def test_off_bottom_state_on_bottom_is_refused(rotating, tmp_path):
    message = refused(rotating, tmp_path, HORIZONTAL, ["operation.mode=drilling"])
    assert "off bottom" in message


def test_a_file_without_state_is_refused(rotating, tmp_path):
    old = tmp_path / "old.h5"
    shutil.copy(rotating["half"], old)
    with h5py.File(old, "r+") as f:
        del f["state"]
    with pytest.raises(InitialStateError, match="holds no /state group"):
        read_state(old)


def test_a_state_behind_the_last_sample_is_refused(rotating, tmp_path):
    # what a run that failed leaves: its last chunk's state was not finite, not written
    failed = tmp_path / "failed.h5"
    shutil.copy(rotating["half"], failed)
    with h5py.File(failed, "r+") as f:
        f["state"].attrs["time"] = 1.0
    with pytest.raises(InitialStateError, match="the run failed"):
        read_state(failed)


def test_the_output_may_not_be_the_initial_state(rotating):
    from drillsim.errors import OutputError

    with pytest.raises(OutputError, match="is the initial state"):
        run_plan(HORIZONTAL, [], rotating["half"], 0.2, initial_state=rotating["half"])
    assert read_state(rotating["half"]).time == TOTAL / 2  # untouched


def test_not_a_run_file(tmp_path):
    text = tmp_path / "plan.h5"
    text.write_text("not hdf5")
    with pytest.raises(InitialStateError, match="not an HDF5 file"):
        read_state(text)
    with pytest.raises(InitialStateError, match="not found"):
        read_state(tmp_path / "missing.h5")


def test_differences_names_every_entry():
    saved = {"n_nodes": 3, "node_md": [1.0, 2.0, 3.0], "method": "fixed", "dt": 1e-4}
    same = dict(saved)
    assert differences(saved, same) == []
    other = {**saved, "node_md": [1.0, 2.5, 3.5], "dt": 2e-4}
    found = differences(saved, other)
    assert len(found) == 2
    assert "differ at 2 of 3 nodes, first at node 1: 2.0 in the file, 2.5 here" in found[0]
    assert "time step" in found[1]
    assert "another segmentation" in differences(saved, {**saved, "n_nodes": 4})[0]


def test_cli_initial_state(rotating, tmp_path):
    overrides = [a for s in SHORT for a in ("--set", s)]
    out = tmp_path / "cli.h5"
    result = invoke_cli(["run", HORIZONTAL, "-o", out, "--duration", "0.3", "--quiet",
                         "--initial-state", rotating["half"], *overrides])
    assert result.stdout == ""
    with h5py.File(out, "r") as f:
        assert f["time"][0] == pytest.approx(TOTAL / 2)
        assert f["time"][-1] == pytest.approx(TOTAL / 2 + 0.3)
    bad = invoke_cli(["run", HORIZONTAL, "-o", tmp_path / "bad.h5", "--duration", "0.3",
                      "--initial-state", rotating["half"], "--set", "operation.mode=drilling",
                      *overrides], code=EXIT_INVALID_INPUT)
    assert "off bottom" in bad.stderr
    missing = invoke_cli(["run", HORIZONTAL, "-o", tmp_path / "m.h5", "--initial-state",
                          tmp_path / "none.h5"], code=EXIT_INVALID_INPUT)
    assert "not found" in missing.stderr
