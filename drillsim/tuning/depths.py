"""The string at each observed bit depth, and its segment bundle, flattened for the
batch kernels of drillsim/kernels/broomstick.py.

At each bit depth the string is the plan's string with pipe added or removed at the top
(`string_at_depth`): deeper than the plan, the top component is lengthened; shallower,
components are taken off the top, the first one kept cut to length. Each depth's segment
bundle is built once; the pick-up and slack-off tops are integrated per evaluation by one
numba kernel over all depths, with the same exact per-segment step as
`drillsim.torque_drag`.
"""

from __future__ import annotations

import numpy as np

from drillsim.kernels.broomstick import rotating_tops, trip_tops
from drillsim.params import build_bundle
from drillsim.segments import SegmentBundle


def string_at_depth(plan, depth: float):
    """The plan with its string as it is with the bit at `depth` (m): pipe added or
    removed at the top. Raises ValueError when `depth` is not below the bit."""
    comps = list(plan.string)
    lengths = [float(c.length) for c in comps]
    if depth > sum(lengths[1:]) + 1e-9:
        return plan  # place_string lengthens or shortens the top component
    acc = 0.0
    for j in range(len(comps) - 1, -1, -1):
        if acc + lengths[j] >= depth - 1e-9:
            break
        acc += lengths[j]
    if j >= len(comps) - 1 or comps[j].type == "bit":
        raise ValueError(f"bit depth {depth:g} m leaves no pipe above the bit")
    return plan.model_copy(update={"string": comps[j:]})


def bundle_at_depth(plan, trajectory, depth: float, segment_length: float | None = None
                    ) -> SegmentBundle:
    """The segment bundle of `string_at_depth(plan, depth)` with its bit at `depth` (m)."""
    return build_bundle(string_at_depth(plan, depth), trajectory, depth=depth,
                        segment_length=segment_length)


class DepthSet:
    """Segment bundles of the string at a set of bit depths, flattened for the kernels."""

    def __init__(self, plan, trajectory, depths, segment_length: float | None = None,
                 progress=None):
        """`progress(done, total)`, when given, is called as the bundles are built (about
        1 ms each: a long field file shows a bar, drillsim.cli.tune_friction)."""
        self.depths = np.asarray(depths, dtype=float)
        bundles = []
        total = self.depths.size
        for k, d in enumerate(self.depths):
            bundles.append(bundle_at_depth(plan, trajectory, float(d), segment_length))
            if progress is not None and (k % 256 == 255 or k == total - 1):
                progress(k + 1, total)
        self.bundles = bundles
        counts = np.array([b.n for b in bundles], dtype=np.int64)
        self.stop = np.cumsum(counts)
        self.start = self.stop - counts

        def cat(name):
            return np.ascontiguousarray(np.concatenate([getattr(b, name) for b in bundles]),
                                        dtype=np.float64)

        self.W = cat("weight_buoyed")
        self.inc = cat("inc_mean")
        self.dinc = cat("dinc")
        self.dazi = cat("dazi")
        self.r_c = cat("contact_radius")
        self.cased = cat("cased")
        self.bit_diameter = np.array([b.bit_diameter for b in bundles])
        self.string_length = np.array([b.md_bottom[-1] - b.md_top[0] for b in bundles])

    def trip(self, index, T_bit, mu_c: float, mu_o: float, sign: float) -> np.ndarray:
        idx = np.asarray(index, dtype=np.int64)
        out = np.empty(idx.size)
        trip_tops(self.W, self.inc, self.dinc, self.dazi, self.cased,
                   self.start[idx], self.stop[idx],
                   np.ascontiguousarray(T_bit, dtype=np.float64), float(mu_c), float(mu_o),
                   float(sign), out)
        return out

    def rotating(self, index, T_bit) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        idx = np.asarray(index, dtype=np.int64)
        T_top = np.empty(idx.size)
        A_c = np.empty(idx.size)
        A_o = np.empty(idx.size)
        rotating_tops(self.W, self.inc, self.dinc, self.dazi, self.r_c, self.cased,
                       self.start[idx], self.stop[idx],
                       np.ascontiguousarray(T_bit, dtype=np.float64), T_top, A_c, A_o)
        return T_top, A_c, A_o
