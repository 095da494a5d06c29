"""The forward model of the fit: a prediction of every observation for given friction
factors and nuisance parameters (SI), from the static soft-string model at each depth.

    hookloads:          T_top(mode, T_bit) + B
    off-bottom torque:  mu_c A_c + mu_o A_o
    on-bottom torque:   mu_c A_c(WOB) + mu_o A_o(WOB) + c_b WOB D_bit / 3 + M_0

The rotating tops and the torque integrals A_c, A_o do not depend on mu (eq. 2.1-2.2
with the rotating normal force), so they are computed once; the trip tops per call.
"""

from __future__ import annotations

import numpy as np

from drillsim.tuning.depths import DepthSet
from drillsim.tuning.observations import CHANNELS, HOOKLOAD_CHANNELS, Observations

# Up to this many distinct bit depths, every observation has the string at its own depth
# (rounded to 1 um). Beyond it (a long high-rate log), the depths are rounded to the
# finest grid of DEPTH_GRID_STEPS that leaves at most this many: a bundle costs about
# 1 ms and holds the string's segments, so 1e6 distinct depths would take 15 min and
# gigabytes. The hookload error of a depth moved by h/2 is about w h / 2 (w the buoyed
# weight per metre, ~400 N/m: 20 N on a 0.1 m grid), far below field scatter.
MAX_EXACT_DEPTHS = 5000
DEPTH_GRID_STEPS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0)


def depth_grid(depth: np.ndarray) -> float | None:
    """The grid step (m) the observed depths are rounded to, None when each is kept."""
    if np.unique(np.round(depth, 6)).size <= MAX_EXACT_DEPTHS:
        return None
    for step in DEPTH_GRID_STEPS:
        if np.unique(np.round(depth / step)).size <= MAX_EXACT_DEPTHS:
            return step
    return DEPTH_GRID_STEPS[-1]


class ForwardModel:
    """Predictions of every observation for given parameters (SI)."""

    def __init__(self, plan, trajectory, obs: Observations, segment_length=None,
                 progress=None):
        self.plan = plan
        self.obs = obs
        self.segment_length = segment_length
        self.depth_grid = depth_grid(obs.depth)
        if self.depth_grid is None:
            depths, inverse = np.unique(np.round(obs.depth, 6), return_inverse=True)
        else:
            # d_k = h round(d / h): the string at the nearest grid depth
            cells, inverse = np.unique(np.round(obs.depth / self.depth_grid),
                                       return_inverse=True)
            depths = cells * self.depth_grid
        self.depth_set = DepthSet(plan, trajectory, depths, segment_length, progress)
        self.index = inverse.astype(np.int64)
        ch = obs.channel
        self.masks = {c: ch == c for c in CHANNELS}
        plan_bit = self.depth_set.bit_diameter[self.index]
        self.bit_diameter = np.where(np.isfinite(obs.bit_diameter), obs.bit_diameter, plan_bit)
        # rotating channels: mu-independent tops and torque integrals, once
        rot = self.masks["rotating_hookload"] | self.masks["off_bottom_torque"] \
            | self.masks["hookload"] | self.masks["surface_torque"]
        self.T_rot = np.zeros(obs.n)
        self.A_c = np.zeros(obs.n)
        self.A_o = np.zeros(obs.n)
        if rot.any():
            T, ac, ao = self.depth_set.rotating(self.index[rot], -obs.wob[rot])
            self.T_rot[rot], self.A_c[rot], self.A_o[rot] = T, ac, ao
        self.pu = self.masks["pick_up_hookload"]
        self.so = self.masks["slack_off_hookload"]
        self.hook = np.zeros(obs.n, dtype=bool)
        for c in HOOKLOAD_CHANNELS:
            self.hook |= self.masks[c]
        self.bit_lever = np.where(self.masks["surface_torque"],
                                  obs.wob * self.bit_diameter / 3.0, 0.0)
        self.has_cased = bool(np.any(self.depth_set.cased > 0.5))
        self.has_open = bool(np.any(self.depth_set.cased < 0.5))

    def predict(self, mu_c: float, mu_o: float, block: float, c_bit: float,
                torque_offset: float = 0.0) -> np.ndarray:
        obs = self.obs
        y = np.zeros(obs.n)
        if self.pu.any():
            y[self.pu] = self.depth_set.trip(self.index[self.pu], -obs.wob[self.pu],
                                             mu_c, mu_o, +1.0)
        if self.so.any():
            y[self.so] = self.depth_set.trip(self.index[self.so], -obs.wob[self.so],
                                             mu_c, mu_o, -1.0)
        rot_hl = self.masks["rotating_hookload"] | self.masks["hookload"]
        y[rot_hl] = self.T_rot[rot_hl]
        y[self.hook] += block
        tq = self.masks["off_bottom_torque"] | self.masks["surface_torque"]
        y[tq] = (mu_c * self.A_c[tq] + mu_o * self.A_o[tq] + c_bit * self.bit_lever[tq]
                 + torque_offset)
        return y

    def friction_torque(self, mu_c: float, mu_o: float) -> np.ndarray:
        return mu_c * self.A_c + mu_o * self.A_o
