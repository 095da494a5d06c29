"""Issue 18.1: a valid plan that no run can finish is refused, and a run is stopped by
SIGINT/SIGTERM even inside a chunk of millions of steps.

An 8e-12 m collar (or motor, or agitator) before the motor of the horizontal example
forced a femtosecond step: `validate` said "stable time step 0.000 ms" and `run` needed
6.6e12 steps for its first sample, deaf to every signal but SIGKILL. Now both exit 2,
naming the component, its length, the step it forces and a sensible length
(drillsim.stability.step_budget_problem); and the fixed-step kernel reads a stop flag
every few thousand steps (drillsim.solvers.fixed runs it in a worker thread so the
signal handler can raise the flag while it computes).
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys

import h5py
import pytest
import yaml

from tests.cli_runner import invoke_cli
from tests.hardening.conftest import HORIZONTAL
from tests.run_probe import WAIT_LIMIT, wait_for_file


def _plan_with_tiny(tmp_path, kind: str, length: float = 8e-12, lump: bool = False):
    """The horizontal example with a `length` m component of `kind`; on the unlumped mesh
    (each component its own segment, where such a component sets the step) unless
    `lump`."""
    data = yaml.safe_load(HORIZONTAL.read_text())
    data["simulation"]["lump_short_components"] = lump
    string = data["string"]
    motor = [c["type"] for c in string].index("mud_motor")
    if kind == "collar":  # a new collar just above the motor
        string.insert(motor, {"type": kind, "length": length, "od": "6.75 in", "id": 0.0714,
                              "linear_mass": 150})
    else:  # the example's own motor or agitator (one of each is allowed), made tiny
        next(c for c in string if c["type"] == kind)["length"] = length
    path = tmp_path / f"tiny_{kind}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path, motor


@pytest.mark.parametrize("kind", ["collar", "mud_motor", "agitator"])
def test_validate_refuses_a_component_that_forces_an_absurd_step(tmp_path, kind):
    plan, _ = _plan_with_tiny(tmp_path, kind)
    result = invoke_cli(["validate", plan], code=2)
    text = result.stderr
    assert kind in text and "8e-12 m long" in text, text
    assert "steps per simulated second" in text and "forces a stable step" in text
    assert "make it at least" in text


def test_run_refuses_it_before_writing_anything(tmp_path):
    plan, _ = _plan_with_tiny(tmp_path, "collar")
    out = tmp_path / "never.h5"
    result = invoke_cli(["run", plan, "-o", out, "--duration", "2"], code=2)
    assert "string." in result.stderr and "collar" in result.stderr
    assert not out.exists()


@pytest.mark.parametrize("kind", ["collar", "mud_motor", "agitator"])
def test_the_default_mesh_lumps_it_and_runs(tmp_path, kind):
    """Lumped into the segment above (the default), the tiny component sets no step: the
    run takes the step of the 30 m mesh."""
    plan, _ = _plan_with_tiny(tmp_path, kind, lump=True)
    out = tmp_path / "lumped.h5"
    invoke_cli(["run", plan, "-o", out, "--duration", "0.1", "--quiet"])
    with h5py.File(out, "r") as f:
        assert bool(f.attrs["complete"])
        assert json.loads(f.attrs["integrator"])["dt"] > 1e-3


def test_a_sensible_short_component_still_runs(tmp_path):
    plan, _ = _plan_with_tiny(tmp_path, "agitator", length=0.5)
    invoke_cli(["validate", plan])


def test_an_explicit_absurd_dt_or_sample_interval_is_refused():
    result = invoke_cli(["validate", HORIZONTAL, "--set", "simulation.integrator.dt=1e-12"],
                        code=2)
    assert "simulation.integrator.dt" in result.stderr
    result = invoke_cli(["validate", HORIZONTAL, "--set", "simulation.output.interval=1e6",
                         "--set", "simulation.duration=2e6"], code=2)
    assert "simulation.output.interval" in result.stderr


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_a_run_inside_a_sample_of_1e8_steps(tmp_path, drillsim_exe, signum):
    """One output sample is 1e8 steps (minutes of compute). The signal comes once the file
    exists (the kernel is compiled, the loop about to start): the run must end with 130
    holding only the t = 0 sample, i.e. it stopped inside the first chunk."""
    out = tmp_path / "long_sample.h5"
    proc = subprocess.Popen(
        [str(drillsim_exe), "run", str(HORIZONTAL), "-o", str(out), "-q", "--duration", "1000",
         "--set", "simulation.integrator.dt=1e-6", "--set", "simulation.output.interval=100"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_file(out, proc)
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=WAIT_LIMIT)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    with h5py.File(out, "r") as f:
        assert bool(f.attrs["complete"]) is False
        assert f["time"].shape[0] == 1  # stopped inside the first 1e8-step sample
        assert "interrupted" in str(f.attrs["error"])
