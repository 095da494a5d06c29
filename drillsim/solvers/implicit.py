"""Implicit solver for fine meshes: drives `drillsim.kernels.implicit_step.advance_implicit`.

The same chunks, carried state, stop flag and worker thread as the fixed step
(`FixedStepSolver`); only the kernel differs (trapezoidal chains, O(N) per step, see
the kernel's module doc), and the step is chosen for accuracy, not stability
(`drillsim.stability.implicit_step_choice`).
"""

from __future__ import annotations

import numpy as np

from drillsim import layout as L
from drillsim.kernels.implicit_step import advance_implicit
from drillsim.solvers import sample_times
from drillsim.solvers.fixed import Chunk, FixedStepSolver, _in_worker_thread


class ImplicitSolver(FixedStepSolver):
    name = "implicit"

    def run_chunk(self, n_samples: int, node_rows: tuple[int, int] = (0, 1)) -> Chunk:
        n = self.model.n
        out = np.zeros((L.N_OUT, n_samples))
        onode = np.zeros((L.N_ONODE, n_samples, n))
        energy = np.zeros((n_samples, L.N_E + 1))
        k0 = self.samples_done * self.every
        written, status, node = _in_worker_thread(
            advance_implicit, self.y, self.fs, self.model.NP, self.model.SP, self.E, k0,
            self.dt, n_samples, self.every, out, onode, self.aux, energy, self.stop_flag,
            int(node_rows[0]), max(1, int(node_rows[1])))
        start = self.samples_done
        self.samples_done += written
        time = sample_times(start + 1, written, self.sample_interval)
        return Chunk(time, out[:, :written], onode[:, :written], energy[:written], status, node)


def make_implicit_solver(model, output_interval: float) -> ImplicitSolver:
    """The solver of `simulation.integrator.method: implicit` with its step
    (stability.implicit_step_of_run); ConfigError for a step no run could take."""
    from drillsim.errors import ConfigError, Problem
    from drillsim.stability import MAX_STEPS_PER_SAMPLE, MIN_TIME_STEP, implicit_step_of_run

    integ = model.plan.simulation.integrator
    chosen = implicit_step_of_run(integ.dt, model, output_interval, model.agitator_frequency)
    dt, every = chosen["run_time_step"], chosen["steps_per_output_sample"]
    if dt < MIN_TIME_STEP or every > MAX_STEPS_PER_SAMPLE:
        raise ConfigError([Problem(
            "simulation.integrator.dt",
            f"dt = {dt:.3g} s ({every} steps per output sample) is beyond what a run can "
            f"take (dt >= {MIN_TIME_STEP:g} s, at most {MAX_STEPS_PER_SAMPLE:.0e} steps per "
            f"sample)")])
    return ImplicitSolver(model, dt, every)
