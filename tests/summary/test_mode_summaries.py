"""Issue 14 part 3: the summary knows the mode, says when a run is incomplete, carries a
`units` map for every key, and takes its window as times with units.

- a pick-up without rotation reports its hookload and drag against the static
  soft-string model (they agree within a few per cent once the trip is steady), and no
  "bit stuck" or surface WOB;
- drilling reports WOB, ROP and the mechanical specific energy at the bit;
- rotating off bottom reports the surface torque against the static model;
- an incomplete run's text begins with INCOMPLETE;
- `--from/--to` accept "2 s", "0.05 min"; bad values exit 2 naming the option.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import pytest

from drillsim.config.loader import load_plan
from drillsim.simulation import run as simulate
from drillsim.summary import UNITS, summarize
from drillsim.summary_text import summary_text
from tests.cli_runner import invoke_cli

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"
HORIZONTAL = CONFIGS / "horizontal_well.yaml"
ROTARY = CONFIGS / "horizontal_well_rotary.yaml"  # no mud motor: no rotation on a trip

# PRODUCT.md "Summary metrics": every key keeps its meaning
PRODUCT_KEYS = {"wob_mean", "wob_std", "tob_mean", "rop_mean", "hookload_mean",
                "surface_torque_mean", "bit_rpm_mean", "bit_rpm_min", "bit_rpm_max",
                "stick_slip_severity", "bit_stuck_fraction", "bounce_fraction",
                "surface_wob_mean", "weight_transfer_ratio", "wall_time_s",
                "realtime_factor"}


def _run(out: Path, plan: Path, duration: float, *overrides: str) -> Path:
    simulate(load_plan(plan, list(overrides)), out, overwrite=True, duration=duration)
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("modes")
    return {
        "pick_up": _run(folder / "pick_up.h5", ROTARY, 10.0, "operation.mode=pick_up",
                        "operation.surface_rpm=0"),
        "drilling": _run(folder / "drilling.h5", HORIZONTAL, 6.0, "operation.mode=drilling"),
        "rotating_off_bottom": _run(folder / "rotating.h5", HORIZONTAL, 6.0),
    }


@pytest.mark.parametrize("mode", ["pick_up", "drilling", "rotating_off_bottom"])
def test_units_map_names_every_key(runs, mode):
    data = summarize(runs[mode])
    assert data["mode"] == mode
    assert PRODUCT_KEYS <= set(data)
    units = data["units"]
    assert set(units) == set(data) - {"units"}
    assert units["rop_mean"] == "m/s" and units["bit_rpm_mean"] == "rpm"
    assert units["hookload_mean"] == "N" and units["surface_torque_mean"] == "N m"
    assert all(UNITS[key] == unit for key, unit in units.items())
    json.dumps(data)  # the --json object


def test_pick_up_reports_hookload_and_drag_against_the_static_model(runs):
    data = summarize(runs["pick_up"])
    with h5py.File(runs["pick_up"], "r") as f:
        static = json.loads(f.attrs["resolved_parameters"])["static_torque_drag"]
    assert data["static_trip_hookload"] == static["pick_up_hookload"]
    assert data["static_free_hookload"] == static["rotating_hookload"]
    assert data["trip_drag"] == pytest.approx(data["hookload_mean"] - static["rotating_hookload"])
    # steady pick-up without rotation: the dynamic hookload is the static model's
    assert data["drag_ratio"] == pytest.approx(1.0, abs=0.08)
    assert data["trip_speed"] == pytest.approx(0.2)
    # MD falls at about the block speed (the first seconds of the trip stick and slip)
    assert data["bit_axial_speed_mean"] == pytest.approx(-0.2, rel=0.15)
    assert data["bit_axial_stuck_fraction"] < 0.5
    text = summary_text(data)
    assert "pick-up" in text and "drag" in text and "static model" in text
    assert "surface WOB" not in text and "bit stuck" not in text
    assert "not rotating" in text


def test_drilling_reports_wob_rop_and_mse(runs):
    data = summarize(runs["drilling"])
    with h5py.File(runs["drilling"], "r") as f:
        t = f["time"][:]
        sel = t >= 0.5 * t[-1] - 1e-12
        wob = f["bit/weight_on_bit"][:][sel]
        tob = f["bit/torque_on_bit"][:][sel]
        omega = f["bit/angular_velocity"][:][sel]
        rop = f["bit/rate_of_penetration"][:][sel]
        radius = json.loads(f.attrs["resolved_parameters"])["scalars"]["SP_DT_A"]
    area = math.pi * radius**2
    # Teale: MSE = WOB / A + TOB omega / (A ROP)
    expected = wob.mean() / area + (tob * omega).mean() / (area * rop.mean())
    assert data["mse"] == pytest.approx(expected, rel=1e-12)
    assert 1e7 < data["mse"] < 1e10  # tens to thousands of MPa
    text = summary_text(data)
    for row in ("WOB mean", "ROP mean", "MSE at the bit", "surface WOB mean"):
        assert row in text, row


def test_off_bottom_reports_torque_against_the_static_model(runs):
    data = summarize(runs["rotating_off_bottom"])
    assert data["static_off_bottom_torque"] > 0
    assert data["torque_ratio"] == pytest.approx(
        data["surface_torque_mean"] / data["static_off_bottom_torque"])
    text = summary_text(data)
    assert "static model" in text and "stick-slip severity" in text
    assert "off bottom" in text


def test_incomplete_run_says_so(tmp_path):
    out = tmp_path / "blowup.h5"
    invoke_cli(["run", HORIZONTAL, "-o", out, "--duration", "3", "--quiet",
                "--set", "simulation.integrator.dt=0.01",
                "--set", "simulation.integrator.force=true",
                # without the helical contact force the forced step blows up inside 3 s
                "--set", "simulation.buckling=none"], code=3)
    result = invoke_cli(["summary", out])
    first = result.stdout.splitlines()[0]
    assert "INCOMPLETE" in first and "non-finite" in first, result.stdout
    data = json.loads(invoke_cli(["summary", out, "--json"]).stdout)
    assert data["complete"] is False and "non-finite" in data["error"]


def test_window_with_units(runs):
    path = runs["drilling"]
    data = json.loads(invoke_cli(["summary", path, "--json", "--from", "2 s",
                                  "--to", "0.05 min"]).stdout)
    assert data["from"] == pytest.approx(2.0) and data["to"] == pytest.approx(3.0)
    with h5py.File(path, "r") as f:
        t = f["time"][:]
        hookload = f["surface/hookload"][:]
    sel = (t >= 2.0 - 1e-12) & (t <= 3.0 + 1e-12)
    assert data["hookload_mean"] == pytest.approx(float(hookload[sel].mean()), rel=1e-12)
    # the API takes the same: numbers in s or times with units
    assert summarize(path, "2 s", 3.0)["hookload_mean"] == data["hookload_mean"]
    assert summarize(path, 2.0, "3000 ms")["to"] == pytest.approx(3.0)


@pytest.mark.parametrize("args, option", [
    (["--from", "ten"], "--from"),
    (["--from", "5 kg"], "--from"),
    (["--to", "3 m"], "--to"),
    (["--from", "4", "--to", "3"], "--to"),
    (["--from", "50"], "--from"),  # after the end of the run
])
def test_bad_window_exits_2(runs, args, option):
    result = invoke_cli(["summary", runs["drilling"], "--json", *args], code=2)
    assert result.stdout == ""
    assert option in result.stderr, result.stderr


def test_run_json_carries_the_summary_units(tmp_path):
    """`drillsim run --json` is the summary plus output, n_nodes (a count) and dt (s): the
    summary's units map names every summary key."""
    data = json.loads(invoke_cli(["run", HORIZONTAL, "-o", tmp_path / "r.h5", "--duration",
                                  "0.5", "--json"]).stdout)
    assert set(data["units"]) == set(data) - {"units", "output", "n_nodes", "dt"}
