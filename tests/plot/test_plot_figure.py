"""The standard figure (issue 14 part 6), read through matplotlib's objects: which panels
exist, their titles and line labels, the window, the set points, the envelope."""

from __future__ import annotations

import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from drillsim import api, plot
from tests.cli_runner import invoke_cli

HORIZONTAL = Path(__file__).resolve().parents[2] / "configs" / "horizontal_well.yaml"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("plot")
    off = folder / "off_bottom.h5"
    drilling = folder / "drilling.h5"
    api.run(HORIZONTAL, off, duration="3 s")
    api.run(HORIZONTAL, drilling, ["operation.mode=drilling"], duration="3 s")
    return {"off": off, "drilling": drilling}


def labels(fig):
    return [ax.get_ylabel() for ax in fig.axes]


def line_labels(ax):
    return [line.get_label() for line in ax.get_lines()]


def axis(fig, ylabel):
    return next(ax for ax in fig.axes if ax.get_ylabel() == ylabel)


def test_off_bottom_run_has_no_zero_panels(runs):
    fig = plot.make_figure(runs["off"])
    assert "WOB (kN)" not in labels(fig)
    assert "TOB (kN m)" not in labels(fig)
    assert "ROP (m/h)" not in labels(fig)
    assert {"bit speed (rpm)", "hookload (kN)", "surface torque (kN m)"} <= set(labels(fig))
    assert len(fig.axes) == 3 + 2  # three time panels, two along the string


def test_title_gives_well_mode_and_set_points(runs):
    title = plot.make_figure(runs["drilling"])._suptitle.get_text()
    assert "Canadian-style horizontal well" in title
    assert "drilling" in title and "60 rpm" in title and "WOB set point 60 kN" in title
    assert "400 gpm" in title and "INCOMPLETE" not in title
    off = plot.make_figure(runs["off"])._suptitle.get_text()
    assert "rotating off bottom" in off and "WOB set point" not in off


def test_running_means_and_set_point_lines(runs):
    fig = plot.make_figure(runs["drilling"])
    assert len(fig.axes) == 6 + 2
    for ax in fig.axes[:6]:
        assert any(x.startswith("running mean") for x in line_labels(ax)), ax.get_ylabel()
    assert "surface WOB set point 60 kN" in line_labels(axis(fig, "WOB (kN)"))
    assert "surface set point 60 rpm" in line_labels(axis(fig, "bit speed (rpm)"))
    wob = next(line for line in axis(fig, "WOB (kN)").get_lines()
               if line.get_label() == "surface WOB set point 60 kN")
    assert np.allclose(wob.get_ydata(), 60.0)


def test_the_running_mean_spans_whole_agitator_periods():
    span = plot.mean_span(20.0, 12.8)
    assert span * 12.8 == pytest.approx(round(span * 12.8))
    t = np.arange(0, 5, 0.01)
    mean = plot.running_mean(t, np.full(t.size, 3.0), 0.5)
    assert np.allclose(mean[np.isfinite(mean)], 3.0)
    assert np.isnan(mean[0]) and np.isfinite(mean[t.size // 2])


def test_along_string_envelope_over_the_window(runs):
    fig = plot.make_figure(runs["drilling"], 1.0, 2.5)
    ax = next(a for a in fig.axes if a.get_title() == "along the string: axial force")
    fill = ax.collections[0]
    assert fill.get_label().startswith("min - max, 1.00 - 2.50 s")
    assert "mean" in line_labels(ax) and "at t = 2.50 s" in line_labels(ax)
    with h5py.File(runs["drilling"]) as f:
        t = f["string/time"][:]  # the along-string histories have their own time
        sel = (t >= 1.0 - 1e-12) & (t <= 2.5 + 1e-12)
        force = f["string/axial_force"][:][sel] * 1e-3
    top = fill.get_paths()[0].vertices[:, 1]
    assert top.max() == pytest.approx(force.max()) and top.min() == pytest.approx(force.min())
    assert next(a for a in fig.axes if a.get_title() == "along the string: torque")


def test_window_from_to_with_units(runs, tmp_path):
    fig = plot.make_figure(runs["drilling"], 1.0, 2.0)
    for ax in fig.axes[:6]:
        assert ax.get_xlim() == (1.0, 2.0)
    out = tmp_path / "w.png"
    invoke_cli(["plot", runs["drilling"], "-o", out, "--from", "1 s", "--to", "0.03 min"])
    assert out.stat().st_size > 10_000


@pytest.mark.parametrize("args, message", [
    (["--from", "5 kg"], "--from"),
    (["--to", "soon"], "--to"),
    (["--from", "100"], "after the end of the run"),
    (["--from", "2", "--to", "1"], "after --to"),
])
def test_bad_window_exits_2(runs, tmp_path, args, message):
    result = invoke_cli(["plot", runs["drilling"], "-o", tmp_path / "x.png", *args], code=2)
    assert message in result.stderr


def test_incomplete_run_is_flagged(runs, tmp_path):
    copy = tmp_path / "cut.h5"
    shutil.copy(runs["off"], copy)
    with h5py.File(copy, "a") as f:
        f.attrs["complete"] = False
    assert "INCOMPLETE" in plot.make_figure(copy)._suptitle.get_text()


def test_time_axes_hooks_get_the_panels_and_the_window(runs, monkeypatch):
    seen = []
    monkeypatch.setattr(plot, "TIME_AXES_HOOKS",
                        [*plot.TIME_AXES_HOOKS, lambda axes, window, path: seen.append(
                            (len(axes), window, path))])
    plot.make_figure(runs["off"], 0.5, 2.0)
    assert seen == [(3, (0.5, 2.0), runs["off"])]
