"""Fixed-step solver: drives `drillsim.kernels.step.advance` chunk by chunk.

The kernel runs in a worker thread with the GIL released, while the main thread waits
on it: a SIGINT/SIGTERM handler (drillsim.simulation) can then run at once and raise
`stop_flag`, which the kernel reads every few thousand steps. Without the thread the
handler would wait for the kernel to return, which for a plan of millions of steps per
sample is never. The arithmetic is the kernel's alone, whichever thread runs it.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from drillsim import layout as L
from drillsim.kernels.step import advance
from drillsim.solvers import sample_time, sample_times


@dataclass
class Chunk:
    time: np.ndarray  # (m,)
    out: np.ndarray  # (N_OUT, m)
    onode: np.ndarray  # (N_ONODE, m, n)
    energy: np.ndarray  # (m, N_E + 1)
    status: int  # 0 ok, 1 non-finite, 2 stopped by the stop flag (a signal)
    node: int  # where it became non-finite


class FixedStepSolver:
    name = "fixed"

    def __init__(self, model, dt: float, every: int):
        self.model = model
        self.dt = dt
        self.every = every
        self.y = model.y0.copy()
        self.fs = model.fs0.copy()
        self.E = np.zeros(L.N_E)
        self.aux = np.zeros(L.N_AUX)
        self.samples_done = 0  # global sample count (sample_times gives their times)
        self.restored = False
        self.stop_flag = np.zeros(1, dtype=np.int64)  # non-zero: the kernel stops

    @property
    def sample_interval(self) -> float:
        return self.dt * self.every

    def run_chunk(self, n_samples: int, node_rows: tuple[int, int] = (0, 1)) -> Chunk:
        """The next n_samples samples. node_rows = (row of the first, every): the
        along-string channels are computed only for rows that are multiples of every
        (the samples the writer keeps); the default computes them for every sample."""
        n = self.model.n
        out = np.zeros((L.N_OUT, n_samples))
        onode = np.zeros((L.N_ONODE, n_samples, n))
        energy = np.zeros((n_samples, L.N_E + 1))
        k0 = self.samples_done * self.every  # global step number of the chunk's start
        written, status, node = _in_worker_thread(
            advance, self.y, self.fs, self.model.NP, self.model.SP, self.E, k0, self.dt,
            n_samples, self.every, out, onode, self.aux, energy, self.stop_flag,
            int(node_rows[0]), max(1, int(node_rows[1])))
        start = self.samples_done
        self.samples_done += written
        time = sample_times(start + 1, written, self.sample_interval)
        return Chunk(time, out[:, :written], onode[:, :written], energy[:written], status, node)

    def carried_state(self) -> dict:
        """Everything the steps carry from one sample to the next (copies): the state
        vector, the friction states, the energy accumulators, the aux values (the ROP of
        the last step advances the rock face in the next) and the global sample count.
        `restore` with it continues the run exactly where it stands."""
        return {"y": self.y.copy(), "friction": self.fs.copy(), "energy": self.E.copy(),
                "aux": self.aux.copy(), "samples": self.samples_done,
                "time": sample_time(self.samples_done, self.sample_interval)}

    def restore(self, state: dict) -> None:
        """Continue from a `carried_state` of a run of the same model and step: the next
        chunk starts at global step samples * every, so its steps fall where they fell
        in the uninterrupted run."""
        self.y[:] = state["y"]
        self.fs[:] = state["friction"]
        self.E[:] = state["energy"]
        self.aux[:] = state["aux"]
        self.samples_done = int(state["samples"])
        self.restored = True

    def initial_sample(self) -> Chunk:
        """The state at t = 0 as sample zero (no step taken); after `restore`, the
        restored sample recorded again, as `advance` recorded it."""
        from drillsim.kernels.sampling import mechanical_energy, record, sample_springs

        if self.restored:
            return self._restored_sample()

        n = self.model.n
        out = np.zeros((L.N_OUT, 1))
        onode = np.zeros((L.N_ONODE, 1, n))
        f = np.zeros(n + 1)
        tau = np.zeros(n + 1)
        aux = self.aux.copy()
        aux[L.A_WOB] = self.model.static_wob
        sample_springs(self.y, self.model.NP, self.model.SP, f, tau, aux)
        record(self.y, self.fs, self.model.NP, self.model.SP, f, tau, aux, out, onode, 0, True)
        energy = np.zeros((1, L.N_E + 1))
        energy[0, -1] = mechanical_energy(self.y, self.model.NP, self.model.SP)
        return Chunk(np.zeros(1), out, onode, energy, 0, 0)

    def _restored_sample(self) -> Chunk:
        """Sample zero of a continued run: the last sample of the run it continues, made
        as `advance` makes a sample (agitator force at the sample time, spring forces of
        the state, the aux values of the last step), so it is that sample to the bit."""
        from drillsim.kernels.boundaries import agitator_force_at
        from drillsim.kernels.sampling import mechanical_energy, record, sample_springs

        n = self.model.n
        NP, SP = self.model.NP, self.model.SP
        k = self.samples_done * self.every
        out = np.zeros((L.N_OUT, 1))
        onode = np.zeros((L.N_ONODE, 1, n))
        f = np.zeros(n + 1)
        tau = np.zeros(n + 1)
        aux = self.aux.copy()
        aux[L.A_AG] = agitator_force_at(k * self.dt, SP)
        sample_springs(self.y, NP, SP, f, tau, aux)
        record(self.y, self.fs, NP, SP, f, tau, aux, out, onode, 0, True)
        energy = np.zeros((1, L.N_E + 1))
        energy[0, :L.N_E] = self.E
        energy[0, -1] = mechanical_energy(self.y, NP, SP)
        time = np.array([sample_time(self.samples_done, self.sample_interval)])
        return Chunk(time, out, onode, energy, 0, 0)


def _in_worker_thread(function, *args):
    """function(*args) in a daemon thread; the calling thread waits in short joins, which
    signals interrupt, so their Python handlers run while the kernel computes."""
    result: list = []
    failure: list = []

    def target():
        try:
            result.append(function(*args))
        except BaseException as exc:  # noqa: BLE001 - re-raised in the caller's thread
            failure.append(exc)

    worker = threading.Thread(target=target, name="drillsim-kernel", daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(0.05)
    if failure:
        raise failure[0]
    return result[0]
