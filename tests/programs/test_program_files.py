"""A program's run file with the compact, block-wise writer (issues 13 and 14 together):
the phase and set-point series sit in /operation with their own time axis, xarray opens
the tree, the summary's --phase and --from exclude each other, and the plot shades the
phases (a program continuing another run: tests/continuation/test_continue_programs.py)."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from drillsim import api
from drillsim.errors import ConfigError
from drillsim.simulation import run

from .plans import load, with_operation

PROGRAM = """
operation:
  program:
    - {name: spin, mode: rotating_off_bottom, duration: 1.0, surface_rpm: 40}
    - {name: faster, duration: 1.0, surface_rpm: 80, ramp_time: 0.5}
    - {name: pumps_off, duration: 0.5, flow_rate: 0}
"""
SIM = "simulation: {output: {interval: 0.01, string_interval: 0.05}}"


@pytest.fixture(scope="module")
def program_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("files") / "program.h5"
    run(load(with_operation("horizontal_well.yaml", PROGRAM, SIM)), path)
    return path


def test_the_series_have_the_operation_time_axis(program_run):
    with h5py.File(program_run, "r") as f:
        t = f["time"][:]
        assert np.array_equal(f["operation/time"][:], t)
        phase = f["operation/phase"][:]
        assert phase.shape == t.shape
        # a boundary sample belongs to the phase it ends
        assert set(np.unique(phase)) == {1, 2, 3}
        assert phase[np.searchsorted(t, 0.5)] == 1 and phase[np.searchsorted(t, 1.5)] == 2
        assert phase[-1] == 3
        assert f["operation/phase"].dims[0][0].name == "/operation/time"


def test_xarray_opens_the_program_tree(program_run):
    xr = pytest.importorskip("xarray")
    tree = xr.open_datatree(program_run, engine="h5netcdf", phony_dims="sort")
    operation = tree["operation"].ds
    assert "phase" in operation and "time" in operation.coords
    assert float(operation.sel(time=1.5, method="nearest")["phase"]) == 2


def test_phase_and_window_exclude_each_other(program_run):
    with pytest.raises(ConfigError, match="--phase"):
        api.summary(program_run, start=0.2, phase=2)
    whole = api.summary(program_run)
    assert [p["name"] for p in whole["phases"]] == ["spin", "faster", "pumps_off"]
    second = api.summary(program_run, phase="faster")
    assert (second["from"], second["to"]) == pytest.approx((1.5, 2.0))
    assert second["units"]["bit_rpm_mean"] == "rpm"


def test_the_plot_shades_the_phases(program_run):
    from drillsim.plot import make_figure

    fig = make_figure(program_run)
    names = {text.get_text() for ax in fig.axes for text in ax.texts}
    assert {"spin", "faster", "pumps_off"} <= names
    shaded = [p for ax in fig.axes for p in ax.patches]
    assert shaded  # every other phase behind the time panels
    assert "program of 3 phases" in fig._suptitle.get_text()
