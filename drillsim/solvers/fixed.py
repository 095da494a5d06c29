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
        self.samples_done = 0
        self.stop_flag = np.zeros(1, dtype=np.int64)  # non-zero: the kernel stops

    @property
    def sample_interval(self) -> float:
        return self.dt * self.every

    def run_chunk(self, n_samples: int) -> Chunk:
        n = self.model.n
        out = np.zeros((L.N_OUT, n_samples))
        onode = np.zeros((L.N_ONODE, n_samples, n))
        energy = np.zeros((n_samples, L.N_E + 1))
        k0 = self.samples_done * self.every  # global step number of the chunk's start
        written, status, node = _in_worker_thread(
            advance, self.y, self.fs, self.model.NP, self.model.SP, self.E, k0, self.dt,
            n_samples, self.every, out, onode, self.aux, energy, self.stop_flag)
        start = self.samples_done
        self.samples_done += written
        time = ((np.arange(start, start + written) + 1) * self.every) * self.dt
        return Chunk(time, out[:, :written], onode[:, :written], energy[:written], status, node)

    def initial_sample(self) -> Chunk:
        """The state at t = 0 as sample zero (no step taken)."""
        from drillsim.kernels.sampling import mechanical_energy, record, sample_springs

        n = self.model.n
        out = np.zeros((L.N_OUT, 1))
        onode = np.zeros((L.N_ONODE, 1, n))
        f = np.zeros(n + 1)
        tau = np.zeros(n + 1)
        aux = self.aux.copy()
        aux[L.A_WOB] = self.model.static_wob
        sample_springs(self.y, self.model.NP, self.model.SP, f, tau, aux)
        record(self.y, self.fs, self.model.NP, self.model.SP, f, tau, aux, out, onode, 0)
        energy = np.zeros((1, L.N_E + 1))
        energy[0, -1] = mechanical_energy(self.y, self.model.NP, self.model.SP)
        return Chunk(np.zeros(1), out, onode, energy, 0, 0)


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
