"""The agitator: an axial force F = F0 + Fa sin(2 pi f t) at its node, or a replayed
force table.

MODEL.md 7.1; docs/theory/agitator.md and docs/theory/boundaries.md section 4. The
frequency and the amplitude follow the flow rate (f = c_f Q, F_a = c_F Q^2) unless the
plan gives them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drillsim import layout as L
from drillsim.config.checks import resolve_file
from drillsim.config.operating_point import check_agitator_drive
from drillsim.config.schema import Agitator, WellPlan
from drillsim.segments import SegmentBundle


def component_node(bundle: SegmentBundle, component_index: int) -> int:
    """The lowest node of a component (its last segment), or -1 when it has none."""
    nodes = np.nonzero(bundle.component_index == component_index)[0]
    return int(nodes[-1]) if nodes.size else -1


def first_agitator(plan: WellPlan) -> tuple[int, Agitator] | None:
    """(index in plan.string, component) of the first agitator, or None."""
    for index, component in enumerate(plan.string):
        if component.type == "agitator":
            return index, component
    return None


def agitator_parameters(plan: WellPlan, bundle: SegmentBundle, NP: np.ndarray,
                        SP: np.ndarray) -> tuple[int, Agitator | None]:
    """Node, mean force, amplitude and frequency of the first agitator; returns its node
    (-1 without one) and the component (for its force table)."""
    found = first_agitator(plan)
    if found is None:
        return -1, None
    index, component = found
    op = plan.operation
    node = component_node(bundle, index)
    freq = component.frequency
    if freq is None:
        # f = c_f Q
        freq = component.frequency_per_flow * op.flow_rate
    amplitude = component.force_amplitude
    if amplitude is None:
        # F_a = c_F Q^2
        amplitude = component.force_per_flow_squared * op.flow_rate * op.flow_rate
    check_agitator_drive(index, freq, amplitude, op.flow_rate)
    NP[L.NP_AG, node] = 1.0
    SP[L.SP_AG_F0] = component.mean_force
    SP[L.SP_AG_FA] = amplitude
    SP[L.SP_AG_FREQ] = freq
    return node, component


def force_table_path(component: Agitator, base_dir: Path | str | None) -> Path:
    """Where the agitator's force table is: a relative name is read from the plan's
    folder (the current folder without one)."""
    return resolve_file(component.force_table, base_dir)


def with_force_table(SP: np.ndarray, times: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """SP with a replayed force table (times in s, forces in N) appended; the table's
    mean over its span becomes the mean force F_0."""
    # one period of the table: the mean is F_0, the ramp scales the rest
    period = times[-1] - times[0]
    mean = float(np.trapezoid(forces, times) / period) if period > 0 else float(forces[0])
    SP[L.SP_AG_F0] = mean
    SP[L.SP_AG_TABLE_N] = times.size
    return np.concatenate([SP, times, forces])
