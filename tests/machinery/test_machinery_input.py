"""Bad machinery input (bit-rock, top drive, mud motor, agitator, operating point): exit
code 2 from `drillsim validate` and from `drillsim run`, with a message that names the
field and says what to change, never a traceback; `run` writes no output file.

Everything goes through the CLI (typer's CliRunner on drillsim.cli.app) with `--set`
overrides of the shipped plans, plus one plan file edited on disk to check that a line
number is reported."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from drillsim.cli import app

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"
ROTARY = ROOT / "configs" / "horizontal_well_rotary.yaml"
VERTICAL = ROOT / "configs" / "vertical_well.yaml"

COMMANDS = ["validate", "run"]


def invoke(command: str, plan: Path, overrides, tmp_path: Path, code: int = 2):
    """Run `drillsim COMMAND PLAN --set ...`; check the exit code; return stderr."""
    args = [command, str(plan)]
    for o in overrides:
        args += ["--set", o]
    out = tmp_path / "out.h5"
    if command == "run":
        args += ["-o", str(out), "--duration", "1", "--quiet"]
    result = CliRunner().invoke(app, args)
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"{args}: {type(result.exception).__name__}: {result.exception}")
    assert result.exit_code == code, (
        f"{args}: exit {result.exit_code}, expected {code}\nstdout: {result.stdout}\n"
        f"stderr: {result.stderr}")
    assert "Traceback" not in result.stderr
    if command == "run" and code == 2:
        assert not out.exists(), "a rejected plan must not leave an output file"
    return result.stderr


# --------------------------------------------------------------------------- unknown names
UNKNOWN = [
    ("bit_rock.model", "coulomb", ["yigit", "detournay", "spring"]),
    ("top_drive.model", "dc_motor", ["prescribed", "induction"]),
    ("top_drive.control", "pid", ["none", "pi", "soft_torque"]),
]


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("field, bad, valid", UNKNOWN, ids=[u[0] for u in UNKNOWN])
def test_unknown_model_names_list_the_valid_ones(command, field, bad, valid, tmp_path):
    err = invoke(command, HORIZONTAL, [f"{field}={bad}"], tmp_path)
    assert field in err
    assert repr(bad) in err or bad in err
    for name in valid:
        assert name in err, f"{name!r} missing from the valid choices: {err}"


def test_unknown_bit_model_in_the_file_has_its_line(tmp_path):
    text = ROTARY.read_text()
    old = "bit_rock: {model: yigit}"
    assert old in text
    line = text[: text.index(old)].count("\n") + 1
    plan = tmp_path / "plan.yaml"
    plan.write_text(text.replace(old, "bit_rock: {model: yigitt}"))
    err = invoke("validate", plan, [], tmp_path)
    assert "bit_rock.model" in err and f"line {line}" in err
    assert "did you mean 'yigit'" in err


# --------------------------------------------------------------------------- mud motor
@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("mode", ["drilling", "sliding"])
def test_mud_motor_on_bottom_without_flow(command, mode, tmp_path):
    err = invoke(command, HORIZONTAL, [f"operation.mode={mode}", "operation.flow_rate=0"],
                 tmp_path)
    assert "operation.flow_rate" in err
    assert "mud motor" in err and "flow rate > 0" in err


def test_mud_motor_off_bottom_without_flow_is_allowed(tmp_path):
    """Off bottom the motor carries no load: no flow is a valid (if idle) plan."""
    invoke("validate", HORIZONTAL, ["operation.flow_rate=0"], tmp_path, code=0)


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("value", ["0", "-0.01", "0 gal"])
def test_motor_displacement_must_be_positive(command, value, tmp_path):
    err = invoke(command, HORIZONTAL, ["operation.mode=drilling",
                                       f"string.mud_motor.displacement_per_rev={value}"],
                 tmp_path)
    assert "displacement_per_rev" in err and "must be > 0" in err


# --------------------------------------------------------------------------- WOB set point
@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("mode, wob", [
    ("drilling", "800 kN"),  # above the whole buoyed string weight (773.6 kN)
    ("drilling", "400 kN"),  # above the off-bottom hookload (374.0 kN), the reachable limit
    ("sliding", "400 kN"),
])
def test_wob_setpoint_above_the_string_weight(command, mode, wob, tmp_path):
    err = invoke(command, HORIZONTAL, [f"operation.mode={mode}",
                                       f"operation.wob_setpoint={wob}"], tmp_path)
    assert "operation.wob_setpoint" in err
    assert "374.0 kN" in err  # what the string can put on the bit
    assert "lower the set point" in err


def test_wob_setpoint_below_the_string_weight_is_allowed(tmp_path):
    invoke("validate", HORIZONTAL, ["operation.mode=drilling", "operation.wob_setpoint=300 kN"],
           tmp_path, code=0)


# --------------------------------------------------------------------------- agitator
@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("plan, extra", [
    (VERTICAL, []),
    # the rotary plan with its agitator (string.3) turned into a collar
    (ROTARY, ["string.3.type=collar"]),
], ids=["vertical_well", "rotary_without_agitator"])
def test_agitator_override_without_an_agitator(command, plan, extra, tmp_path):
    err = invoke(command, plan, [*extra, "string.agitator.frequency=5"], tmp_path)
    assert "string.agitator.frequency" in err
    assert "no item of type 'agitator'" in err
    assert "types present" in err


# --------------------------------------------------------------------------- top drive
@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("plan, overrides", [
    (HORIZONTAL, ["top_drive.rated_power=10 kW"]),
    (ROTARY, ["top_drive.rated_power=50 kW"]),  # drilling: the bit torque counts too
    (ROTARY, ["top_drive.rated_power=50 kW", "top_drive.control=pi"]),
    (HORIZONTAL, ["operation.surface_rpm=600"]),  # 255 Hz: field weakening to 5.5 % T_b
], ids=["tiny_power", "tiny_power_drilling", "tiny_power_pi", "field_weakening"])
def test_induction_without_an_operating_point(command, plan, overrides, tmp_path):
    err = invoke(command, plan, overrides, tmp_path)
    assert "no stable operating point" in err
    assert "top_drive.rated_power" in err and "operation.surface_rpm" in err


@pytest.mark.parametrize("command", COMMANDS)
def test_induction_torque_limit_below_the_load(command, tmp_path):
    """A quill torque limit below the string's torque: rejected, the limit named."""
    err = invoke(command, ROTARY, ["top_drive.torque_limit=2 kN*m"], tmp_path)
    assert "no stable operating point" in err
    assert "at most 2.0 kN m" in err and "torque limit" in err


def test_tiny_power_is_fine_when_the_speed_is_prescribed(tmp_path):
    """The operating-point check is the induction motor's: a prescribed quill has none."""
    invoke("validate", ROTARY, ["top_drive.rated_power=50 kW", "top_drive.model=prescribed"],
           tmp_path, code=0)
