"""Operation programs with the implicit integrator (`simulation.integrator.method:
implicit`, issue 16's fine meshes), and the default step of a program. (The ramp and
identity checks of tests/programs/test_program_run.py run with both integrators.)

- the shipped connection program (connection, pumps on, rotate, drill) with the implicit
  integrator agrees with the fixed step phase by phase: the two schemes discretise time
  differently (trapezoidal chains at 1.9 ms against symplectic Euler at 0.8 ms), so
  means within 0.5 % and the WOB standard deviation within 2 % (measured 0.005-0.02 %
  and 0.4 %); the energy audit closes as in a one-mode run;
- LSODA still refuses a program (exit 2 with the field);
- the default step of a program resolves the agitator of its fastest phase (the flow
  sets the frequency), for both integrators, and `validate` reports the step the run
  takes.
"""

from __future__ import annotations

import json

import h5py
import pytest

from drillsim import api
from drillsim.config.loader import load_plan
from drillsim.errors import ConfigError
from drillsim.simulation import run
from drillsim.stability import STEPS_PER_AGITATOR_PERIOD
from drillsim.summary import summarize

from .plans import CONFIGS, load, with_operation


@pytest.fixture(scope="module")
def connection_runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("connection")
    plan = CONFIGS / "programs" / "connection_to_drilling.yaml"
    runs = {}
    for method in ("fixed", "implicit"):
        out = folder / f"{method}.h5"
        result = run(load_plan(plan, [f"simulation.integrator.method={method}"]), out)
        runs[method] = (out, result)
    return runs


def test_an_implicit_program_agrees_with_the_fixed_step_phase_by_phase(connection_runs):
    fixed = summarize(connection_runs["fixed"][0])["phases"]
    implicit = summarize(connection_runs["implicit"][0])["phases"]
    assert [p["name"] for p in implicit] == ["connection", "pumps_on", "rotate", "drill"]
    for a, b in zip(fixed, implicit):
        assert (a["start"], a["end"]) == pytest.approx((b["start"], b["end"]))
        ma, mb = a["metrics"], b["metrics"]
        for key in ("hookload_mean", "surface_torque_mean", "bit_rpm_mean", "wob_mean"):
            assert mb[key] == pytest.approx(ma[key], rel=5e-3, abs=1.0), (a["name"], key)
    drill_fixed, drill_implicit = fixed[-1]["metrics"], implicit[-1]["metrics"]
    assert drill_implicit["wob_mean"] > 50e3  # the drill phase does drill
    assert drill_implicit["wob_std"] == pytest.approx(drill_fixed["wob_std"], rel=0.02)
    for method in ("fixed", "implicit"):
        with h5py.File(connection_runs[method][0]) as f:
            audit = json.loads(f.attrs["energy_audit"])
            assert f.attrs["complete"]
        assert audit["relative_residual"] < 1e-4, method


def test_lsoda_still_refuses_a_program(tmp_path):
    text = with_operation("vertical_well.yaml", """
operation:
  program: [{mode: rotating_off_bottom, duration: 0.2}]
""", "simulation: {integrator: {method: lsoda}, output: {interval: 0.1}}")
    with pytest.raises(ConfigError, match="fixed-step or the implicit integrator"):
        run(load(text), tmp_path / "x.h5")


FAST_LATER = """
operation:
  bit_depth: 2869.7
  program:
    - {name: still, mode: rotating_off_bottom, duration: 0.3, surface_rpm: 0, flow_rate: 0}
    - {name: pumps_on, duration: 0.3, flow_rate: "400 gpm"}
"""


@pytest.mark.parametrize("method", ["fixed", "implicit"])
def test_the_default_step_resolves_the_fastest_phases_agitator(tmp_path, method):
    """The first phase has no flow (no agitator); the second runs it at 400 gpm: the
    lumped 30 m mesh would take 3 ms from its structure (2 ms implicit), but 40 steps per
    period of the second phase's agitator cap it, as in a one-mode run at that flow."""
    sim = ("simulation: {lump_short_components: true, integrator: {method: %s}, "
           "output: {interval: 0.05}}" % method)
    text = with_operation("horizontal_well.yaml", FAST_LATER, sim)
    one_mode = with_operation("horizontal_well.yaml", """
operation: {mode: rotating_off_bottom, bit_depth: 2869.7, flow_rate: "400 gpm"}
""", sim)
    out = tmp_path / "p.h5"
    run(load(text), out)
    with h5py.File(out) as f:
        dt = json.loads(f.attrs["integrator"])["dt"]
        frequency = json.loads(f.attrs["resolved_parameters"])["scalars"]["SP_AG_FREQ"]
    expected = api.validate(load(one_mode))["run_time_step"]
    assert frequency == 0.0  # the scalars of the first phase: pumps off
    assert dt == pytest.approx(expected, rel=1e-12)
    # 40 steps per period of the agitator at 400 gpm (12.8 Hz), rounded to the sample
    assert dt <= 1.0 / (STEPS_PER_AGITATOR_PERIOD * 12.8) + 1e-12
    assert api.validate(load(text))["run_time_step"] == pytest.approx(dt, rel=1e-12)
