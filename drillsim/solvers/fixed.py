"""Fixed-step solver: drives `drillsim.kernels.step.advance` chunk by chunk."""

from __future__ import annotations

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
    status: int  # 0 ok, 1 non-finite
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

    @property
    def sample_interval(self) -> float:
        return self.dt * self.every

    def run_chunk(self, n_samples: int) -> Chunk:
        n = self.model.n
        out = np.zeros((L.N_OUT, n_samples))
        onode = np.zeros((L.N_ONODE, n_samples, n))
        energy = np.zeros((n_samples, L.N_E + 1))
        k0 = self.samples_done * self.every  # global step number of the chunk's start
        written, status, node = advance(self.y, self.fs, self.model.NP, self.model.SP, self.E,
                                        k0, self.dt, n_samples, self.every, out, onode,
                                        self.aux, energy)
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
