"""The commands of PRODUCT.md through the typer app: validate, torque-drag, run, summary,
plot and --help. Runs are short (0.5-2 s simulated) so the file stays fast.

`--json` must print one JSON object on stdout and nothing else there; messages go to
stderr (PRODUCT.md "Commands")."""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
import typer.main
from typer.testing import CliRunner

from drillsim.cli import app
from tests.cli_runner import invoke_cli

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"
HORIZONTAL = CONFIGS / "horizontal_well.yaml"
PLANS = ["vertical_well", "build_and_hold_well", "horizontal_well"]

VALIDATE_KEYS = {
    "hole_depth_md", "tvd_at_hole_depth", "north_at_hole_depth", "east_at_hole_depth",
    "max_dogleg_severity", "n_segments", "string_weight_air", "string_weight_buoyed",
    "natural_frequencies_axial", "natural_frequencies_torsional", "stable_time_step",
}
TORQUE_DRAG_KEYS = {
    "pick_up_hookload", "slack_off_hookload", "rotating_hookload", "off_bottom_torque", "md",
    "axial_force_pick_up", "axial_force_slack_off", "axial_force_rotating", "torque_rotating",
}
SUMMARY_KEYS = {
    "wob_mean", "wob_std", "tob_mean", "rop_mean", "hookload_mean", "surface_torque_mean",
    "bit_rpm_mean", "bit_rpm_min", "bit_rpm_max", "stick_slip_severity", "bit_stuck_fraction",
    "bounce_fraction", "surface_wob_mean", "weight_transfer_ratio", "wall_time_s",
    "realtime_factor",
}


def invoke(*args, code: int = 0):
    """Run `drillsim ARGS` in-process (tests/cli_runner.py)."""
    return invoke_cli(args, code)


def json_of(result) -> dict:
    """stdout must be exactly one JSON object."""
    data = json.loads(result.stdout)
    assert isinstance(data, dict)
    return data


@pytest.fixture(scope="module")
def run_file(tmp_path_factory) -> Path:
    """One 2 s run of the horizontal well, shared by the summary and plot tests."""
    out = tmp_path_factory.mktemp("run") / "horizontal.h5"
    invoke("run", HORIZONTAL, "-o", out, "--duration", "2", "--quiet")
    return out


# --------------------------------------------------------------------------- validate
@pytest.mark.parametrize("name", PLANS)
def test_validate_each_config(name):
    result = invoke("validate", CONFIGS / f"{name}.yaml")
    assert "valid" in result.stdout
    assert "stable time step" in result.stdout


@pytest.mark.parametrize("name", PLANS)
def test_validate_json_keys_and_values(name):
    result = invoke("validate", CONFIGS / f"{name}.yaml", "--json")
    data = json_of(result)  # stdout is pure JSON
    assert VALIDATE_KEYS <= set(data), VALIDATE_KEYS - set(data)
    assert data["n_segments"] > 10
    assert data["string_weight_air"] > data["string_weight_buoyed"] > 0
    assert 0 < data["stable_time_step"] < 0.1
    assert 0 < data["tvd_at_hole_depth"] <= data["hole_depth_md"] + 1e-6
    assert data["max_dogleg_severity"] >= 0
    for key in ("natural_frequencies_axial", "natural_frequencies_torsional"):
        freqs = data[key]
        assert len(freqs) == 5, key
        assert all(f > 0 and math.isfinite(f) for f in freqs), freqs
        assert freqs == sorted(freqs), f"{key} not ascending: {freqs}"
        assert freqs[0] < freqs[-1]


def test_validate_geometry_of_the_three_wells():
    vertical = json_of(invoke("validate", CONFIGS / "vertical_well.yaml", "--json"))
    assert vertical["hole_depth_md"] == pytest.approx(1500.0)
    assert vertical["tvd_at_hole_depth"] == pytest.approx(1500.0, abs=1e-6)
    assert vertical["max_dogleg_severity"] == pytest.approx(0.0, abs=1e-9)
    assert abs(vertical["north_at_hole_depth"]) < 1e-6
    assert abs(vertical["east_at_hole_depth"]) < 1e-6

    horizontal = json_of(invoke("validate", HORIZONTAL, "--json"))
    assert horizontal["hole_depth_md"] == pytest.approx(2870.0)
    # 1100 m vertical + a 10 deg/30 m build to 90 deg: R = 30 / (10 deg in rad) = 171.9 m
    assert horizontal["tvd_at_hole_depth"] == pytest.approx(1271.9, abs=0.1)
    assert horizontal["north_at_hole_depth"] == pytest.approx(171.887 + 1500.0, abs=0.1)
    assert horizontal["max_dogleg_severity"] == pytest.approx(10.0, abs=1e-6)

    deviated = json_of(invoke("validate", CONFIGS / "build_and_hold_well.yaml", "--json"))
    assert deviated["hole_depth_md"] == pytest.approx(2400.0)
    assert deviated["north_at_hole_depth"] > 0 and deviated["east_at_hole_depth"] > 0
    assert 1500.0 < deviated["tvd_at_hole_depth"] < 2400.0
    assert deviated["max_dogleg_severity"] == pytest.approx(3.0, abs=1e-6)


def test_validate_json_messages_go_to_stderr():
    result = invoke("validate", "no-such-plan.yaml", "--json", code=2)
    assert result.stdout == ""
    assert "no-such-plan.yaml" in result.stderr and "not found" in result.stderr


# --------------------------------------------------------------------------- torque-drag
def test_torque_drag_json():
    data = json_of(invoke("torque-drag", HORIZONTAL, "--json"))
    assert TORQUE_DRAG_KEYS <= set(data), TORQUE_DRAG_KEYS - set(data)
    assert data["pick_up_hookload"] > data["rotating_hookload"] > data["slack_off_hookload"]
    assert data["off_bottom_torque"] > 0
    n = len(data["md"])
    assert n > 10
    for key in ("axial_force_pick_up", "axial_force_slack_off", "axial_force_rotating",
                "torque_rotating"):
        assert len(data[key]) == n, key
    assert data["md"] == sorted(data["md"])


def test_torque_drag_friction_override_raises_pick_up():
    base = json_of(invoke("torque-drag", HORIZONTAL, "--json"))
    # the plan's open-hole static factor is 0.30, so a kinetic 0.35 needs a static >= it
    high = json_of(invoke("torque-drag", HORIZONTAL, "--json",
                          "--set", "wellbore.1.friction.static=0.40",
                          "--set", "wellbore.1.friction.kinetic=0.35"))
    assert high["pick_up_hookload"] > base["pick_up_hookload"] + 1e3
    assert high["slack_off_hookload"] < base["slack_off_hookload"]
    assert high["off_bottom_torque"] > base["off_bottom_torque"]


def test_torque_drag_kinetic_above_static_is_invalid():
    result = invoke("torque-drag", HORIZONTAL, "--json",
                    "--set", "wellbore.1.friction.kinetic=0.35", code=2)
    assert result.stdout == ""
    assert "wellbore.1.friction" in result.stderr and "kinetic" in result.stderr


def test_torque_drag_wob_with_units():
    base = json_of(invoke("torque-drag", HORIZONTAL, "--json"))
    data = json_of(invoke("torque-drag", HORIZONTAL, "--json", "--wob", "60 kN"))
    assert data["wob"] == pytest.approx(60e3)
    assert data["rotating_hookload"] == pytest.approx(base["rotating_hookload"] - 60e3, rel=1e-3)
    text = invoke("torque-drag", HORIZONTAL, "--wob", "60 kN").stdout
    assert "pick-up hookload" in text and "kN" in text


def test_torque_drag_bad_wob_unit():
    result = invoke("torque-drag", HORIZONTAL, "--wob", "60 kPa", code=2)
    assert "--wob" in result.stderr and "kPa" in result.stderr


# --------------------------------------------------------------------------- run
def test_run_json_summary(tmp_path):
    out = tmp_path / "r.h5"
    result = invoke("run", HORIZONTAL, "-o", out, "--duration", "1", "--json")
    data = json_of(result)
    assert SUMMARY_KEYS <= set(data), SUMMARY_KEYS - set(data)
    assert data["output"] == str(out)
    assert data["complete"] is True
    assert data["wall_time_s"] > 0 and data["realtime_factor"] > 0
    assert data["hookload_mean"] > 0
    assert data["bit_rpm_min"] <= data["bit_rpm_mean"] <= data["bit_rpm_max"]
    assert 0.0 <= data["bit_stuck_fraction"] <= 1.0
    assert 0.0 <= data["bounce_fraction"] <= 1.0
    assert "simulating" not in result.stderr  # no progress bar with --json
    with h5py.File(out, "r") as f:
        assert f["time"][-1] == pytest.approx(1.0)


def test_run_set_override_reaches_the_simulation(tmp_path):
    out = tmp_path / "r.h5"
    data = json_of(invoke("run", CONFIGS / "vertical_well.yaml", "-o", out, "--duration", "1.5",
                          "--json", "--set", "operation.surface_rpm=40",
                          "--set", "operation.ramp_time=0.2"))
    with h5py.File(out, "r") as f:
        omega = f["surface/top_drive_angular_velocity"][-1]
        resolved = json.loads(f.attrs["resolved_parameters"])
    # the plan says 80 rpm; the override 40 rpm is what the top drive reaches
    assert omega * 60 / (2 * math.pi) == pytest.approx(40.0, rel=0.02)
    assert data["complete"] is True
    assert isinstance(resolved, dict) and resolved


def test_run_text_output(tmp_path):
    out = tmp_path / "r.h5"
    result = invoke("run", HORIZONTAL, "-o", out, "--duration", "0.5")
    assert "hookload mean" in result.stdout and "window" in result.stdout
    assert f"wrote {out}" in result.stderr


def test_run_quiet_prints_nothing(tmp_path):
    out = tmp_path / "r.h5"
    result = invoke("run", HORIZONTAL, "-o", out, "--duration", "0.5", "--quiet")
    assert result.stdout == ""
    assert result.stderr == ""
    assert out.is_file()


def test_run_default_output_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    invoke("run", HORIZONTAL, "--duration", "0.5", "--quiet")
    out = tmp_path / "horizontal_well.h5"
    assert out.is_file()
    with h5py.File(out, "r") as f:
        assert bool(f.attrs["complete"]) is True


# --------------------------------------------------------------------------- summary
def test_summary_json_default_window(run_file):
    data = json_of(invoke("summary", run_file, "--json"))
    assert SUMMARY_KEYS <= set(data), SUMMARY_KEYS - set(data)
    assert data["from"] == pytest.approx(1.0)  # the last half of a 2 s run
    assert data["to"] == pytest.approx(2.0)
    assert data["complete"] is True


def test_summary_from(run_file):
    data = json_of(invoke("summary", run_file, "--json", "--from", "0.5"))
    assert data["from"] == pytest.approx(0.5)
    with h5py.File(run_file, "r") as f:
        t = f["time"][:]
        hookload = f["surface/hookload"][:]
        omega = f["bit/angular_velocity"][:]
    sel = t >= 0.5 - 1e-12
    assert data["hookload_mean"] == pytest.approx(float(np.mean(hookload[sel])), rel=1e-9)
    rpm = omega[sel] * 60 / (2 * math.pi)
    assert data["bit_rpm_min"] == pytest.approx(float(rpm.min()), rel=1e-9, abs=1e-9)
    assert data["bit_rpm_max"] == pytest.approx(float(rpm.max()), rel=1e-9, abs=1e-9)


def test_summary_text(run_file):
    result = invoke("summary", run_file)
    assert "WOB mean" in result.stdout and "stick-slip severity" in result.stdout


def test_summary_from_after_the_end(run_file):
    result = invoke("summary", run_file, "--from", "50", "--json", code=2)
    assert result.stdout == ""
    assert "--from" in result.stderr and "after the end" in result.stderr


# --------------------------------------------------------------------------- plot
def test_plot_png(run_file, tmp_path):
    fig = tmp_path / "fig.png"
    result = invoke("plot", run_file, "-o", fig)
    assert fig.is_file() and fig.stat().st_size > 10_000
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert str(fig) in result.stderr


def test_plot_default_name(tmp_path, run_file):
    copy = tmp_path / "copy.h5"
    copy.write_bytes(run_file.read_bytes())
    invoke("plot", copy)
    assert (tmp_path / "copy.png").stat().st_size > 10_000


# --------------------------------------------------------------------------- help
COMMANDS = sorted(typer.main.get_command(app).commands)


def test_app_help_lists_commands_with_an_example():
    result = invoke("--help")
    for name in COMMANDS:
        assert name in result.stdout
    assert "Example" in result.stdout and "drillsim run" in result.stdout


def test_no_arguments_shows_help():
    result = CliRunner().invoke(app, [])
    assert "Usage" in result.stdout + result.stderr
    assert not isinstance(result.exception, Exception) or isinstance(result.exception, SystemExit)


@pytest.mark.parametrize("command", COMMANDS)
def test_command_help_has_an_example(command):
    result = invoke(command, "--help")
    assert "Usage" in result.stdout
    assert "Example" in result.stdout
    assert f"drillsim {command}" in result.stdout


def test_version():
    from drillsim import __version__

    assert __version__ in invoke("--version").stdout
