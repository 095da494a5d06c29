"""`drillsim validate` says which step `run` takes and why (issue 14 part 7: it printed
a default dt of 0.812 ms where run used 0.769 ms without a word)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.cli_runner import invoke_cli

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
HORIZONTAL = CONFIGS / "horizontal_well.yaml"
# the mesh of the earlier versions, each short component on a segment of its own: there
# the 6 m agitator's segment sets the stable step, which the tests of that limit need
# (on the default mesh the agitator's 40 steps per period set it)
UNLUMPED = ("--set", "simulation.lump_short_components=false")


def validate_json(*extra):
    return json.loads(invoke_cli(["validate", HORIZONTAL, "--json", *extra]).stdout)


def test_the_default_step_is_rounded_down_to_divide_the_output_interval():
    data = validate_json(*UNLUMPED)
    interval, every = data["output_interval"], data["steps_per_output_sample"]
    assert data["time_step_source"] == "default"
    assert data["time_step_target"] == data["default_time_step"]
    # the fewest whole steps per sample that are no longer than the default dt
    assert data["run_time_step"] == interval / every <= data["default_time_step"]
    assert interval / (every - 1) > data["default_time_step"]
    text = invoke_cli(["validate", HORIZONTAL, *UNLUMPED]).stdout
    assert f"{data['run_time_step'] * 1e3:.3f} ms = 10 ms output interval / {every} steps" in text
    assert "divides simulation.output.interval" in text
    assert max(len(line) for line in text.splitlines()) <= 80


@pytest.mark.parametrize("extra, source", [
    (["--set", "string.agitator.frequency=40"], "agitator"),
    (["--set", "simulation.integrator.dt=3e-4"], "requested"),
])
def test_the_other_targets(extra, source):
    data = validate_json(*extra)
    assert data["time_step_source"] == source
    assert data["run_time_step"] <= data["time_step_target"]


def test_validate_gives_the_step_run_takes(tmp_path):
    data = validate_json()
    out = tmp_path / "r.h5"
    run = json.loads(invoke_cli(["run", HORIZONTAL, "-o", out, "--duration", "0.02",
                                 "--json"]).stdout)
    assert run["dt"] == data["run_time_step"]


def test_lsoda_has_no_fixed_step():
    data = validate_json("--set", "simulation.integrator.method=lsoda")
    assert data["run_time_step"] is None and data["time_step_source"] == "lsoda"


def test_implicit_step_is_explained_and_is_the_one_run_takes(tmp_path):
    # method implicit: no stability limit; the shipped plan's agitator binds (40 steps
    # per period of 12.8 Hz -> 1.95 ms, rounded down to 1.667 ms), above the fixed
    # step's limit on the unlumped mesh
    implicit = ("--set", "simulation.integrator.method=implicit", *UNLUMPED)
    data = validate_json(*implicit)
    assert data["time_step_source"] == "agitator"
    assert data["run_time_step"] == pytest.approx(0.01 / 6, rel=1e-12)
    assert data["run_time_step"] > data["stable_time_step"]
    text = invoke_cli(["validate", HORIZONTAL, *implicit]).stdout
    assert "method implicit     no stability limit" in text
    assert max(len(line) for line in text.splitlines()) <= 80
    out = tmp_path / "r.h5"
    run = json.loads(invoke_cli(["run", HORIZONTAL, "-o", out, "--duration", "0.02",
                                 "--json", *implicit]).stdout)
    assert run["dt"] == data["run_time_step"]
    # a requested dt far above the fixed limit is taken, not refused
    data = validate_json(*implicit, "--set", "simulation.integrator.dt=0.004")
    assert data["time_step_source"] == "requested"
    assert data["run_time_step"] == pytest.approx(0.01 / 3, rel=1e-12)


def test_a_short_component_that_sets_the_step_gets_the_lumping_hint():
    """The 6 m agitator of the 30 m mesh sets the stable step (issue 16): validate names
    it and gives the step with lump_short_components, which the lumped plan (the default)
    then has."""
    data = validate_json(*UNLUMPED)
    setter = data["step_set_by"]
    assert setter["type"] == "agitator" and setter["length"] == pytest.approx(6.0)
    lumped = data["lumped_stable_time_step"]
    assert lumped > 3 * data["stable_time_step"]
    text = invoke_cli(["validate", HORIZONTAL, *UNLUMPED]).stdout
    assert "the 6 m agitator (string[3]) sets the stable step" in text
    assert f"simulation.lump_short_components: true gives {lumped * 1e3:.3f} ms" in text
    assert max(len(line) for line in text.splitlines()) <= 80
    # lumped: no hint, and the stable step is the one the hint announced
    on = validate_json()
    assert on == validate_json("--set", "simulation.lump_short_components=true")
    assert on["lumped_stable_time_step"] is None
    assert on["stable_time_step"] == pytest.approx(lumped, rel=1e-12)
    assert "hint" not in invoke_cli(["validate", HORIZONTAL]).stdout


def test_no_hint_where_the_segments_set_the_step():
    data = json.loads(invoke_cli(["validate", CONFIGS / "vertical_well.yaml", "--json"]).stdout)
    assert data["lumped_stable_time_step"] is None


def test_a_fine_mesh_gets_the_implicit_hint_with_the_step_implicit_takes():
    """At 2.87 m (1001 nodes) the fixed step is 0.217 ms, the implicit one 1.667 ms
    (the agitator's 40 steps per period): validate suggests method implicit, with the
    step a run with it then has."""
    fine = ("--set", "simulation.segment_length=2.87")
    data = validate_json(*fine)
    implicit = data["implicit_time_step"]
    assert implicit == pytest.approx(0.01 / 6, rel=1e-12)
    assert implicit >= 4 * data["run_time_step"]
    text = invoke_cli(["validate", HORIZONTAL, *fine]).stdout
    assert f"simulation.integrator.method: implicit takes {implicit * 1e3:.3f} ms" in text
    assert f"{implicit / data['run_time_step']:.1f}x the fixed step" in text
    assert max(len(line) for line in text.splitlines()) <= 80
    other = validate_json(*fine, "--set", "simulation.integrator.method=implicit")
    assert other["run_time_step"] == implicit and other["implicit_time_step"] is None


@pytest.mark.parametrize("extra", [
    (),  # 30 m: the implicit step is 2.2x the fixed one, not worth its cost
    ("--set", "simulation.segment_length=2.87", "--set", "simulation.integrator.dt=1e-4"),
])
def test_no_implicit_hint_for_a_coarse_mesh_or_a_requested_step(extra):
    data = validate_json(*extra)
    assert data["implicit_time_step"] is None
    assert "method: implicit" not in invoke_cli(["validate", HORIZONTAL, *extra]).stdout


# --------------------------------------------------------------------------- safety
def test_the_default_step_is_the_safety_fraction_of_the_limit(tmp_path):
    """simulation.integrator.safety (docs/verification/safety.md): 0.5 is the default
    and the step drillsim always took; 0.8 takes 1.25 ms on the shipped 30 m example
    unlumped (0.8 x 1.624 ms, rounded down to divide 10 ms), and run takes what validate
    says."""
    default = validate_json(*UNLUMPED)
    half = validate_json(*UNLUMPED, "--set", "simulation.integrator.safety=0.5")
    assert half == default
    assert default["default_time_step"] == pytest.approx(0.5 * default["stable_time_step"],
                                                         rel=1e-12)
    faster = validate_json(*UNLUMPED, "--set", "simulation.integrator.safety=0.8")
    assert faster["stable_time_step"] == default["stable_time_step"]
    assert faster["default_time_step"] == pytest.approx(0.8 * faster["stable_time_step"],
                                                        rel=1e-12)
    assert faster["run_time_step"] == pytest.approx(0.01 / 8, rel=1e-12)
    assert default["run_time_step"] == pytest.approx(0.01 / 13, rel=1e-12)
    out = tmp_path / "r.h5"
    run = json.loads(invoke_cli(["run", HORIZONTAL, "-o", out, "--duration", "0.02",
                                 "--json", *UNLUMPED, "--set",
                                 "simulation.integrator.safety=0.8"]).stdout)
    assert run["dt"] == faster["run_time_step"]


def test_the_agitator_rule_still_caps_a_larger_fraction():
    lumped = validate_json("--set", "simulation.integrator.safety=0.8")
    assert lumped["time_step_source"] == "agitator"
    assert lumped["run_time_step"] == pytest.approx(0.01 / 6, rel=1e-12)


@pytest.mark.parametrize("value", ["0", "-0.5", "1.5"])
def test_a_safety_outside_0_1_is_refused_with_its_name(value):
    result = invoke_cli(["validate", HORIZONTAL, "--set",
                         f"simulation.integrator.safety={value}"], code=2)
    assert "simulation.integrator.safety" in result.stderr
    assert "Traceback" not in result.stderr


def test_validate_names_the_fraction_of_the_stable_step():
    text = invoke_cli(["validate", HORIZONTAL, *UNLUMPED, "--set",
                       "simulation.integrator.safety=0.8"]).stdout
    assert "(default dt 1.299 ms, 0.8 x)" in text
    assert "(default dt 0.812 ms, 0.5 x)" in invoke_cli(["validate", HORIZONTAL,
                                                        *UNLUMPED]).stdout
    # the default mesh: 0.5 x the 6.06 ms limit, above the agitator's cap
    assert "(default dt 3.028 ms, 0.5 x)" in invoke_cli(["validate", HORIZONTAL]).stdout



# --------------------------------------------------------------------------- lumping
def test_validate_names_the_components_the_default_mesh_lumps():
    """The 30 m default mesh lumps the 6 m agitator, the 18 m MWD collar and the 8 m
    motor into the segment above (97 -> 95 segments); validate lists them, and nothing
    with lumping off."""
    data = validate_json()
    assert [(c["index"], c["type"], c["length"]) for c in data["lumped_components"]] == [
        (3, "agitator", 6.0), (5, "collar", 18.0), (6, "mud_motor", 8.0)]
    assert data["lumped_components"][1]["name"] == "MWD / NMDC"
    text = invoke_cli(["validate", HORIZONTAL]).stdout
    assert "lumped              6 m agitator (string[3]), 18 m collar (string[5])," in text
    assert "into the segment above (simulation.lump_short_components)" in text
    assert max(len(line) for line in text.splitlines()) <= 80
    off = validate_json(*UNLUMPED)
    assert off["lumped_components"] == [] and off["n_segments"] == data["n_segments"] + 2
    assert "lumped " not in invoke_cli(["validate", HORIZONTAL, *UNLUMPED]).stdout
    # 10 m segments: the 18 m collar is two segments of its own, not lumped
    fine = validate_json("--set", "simulation.segment_length=10")
    assert [c["type"] for c in fine["lumped_components"]] == ["agitator", "mud_motor"]
