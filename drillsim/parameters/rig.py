"""The rig above the string: hook (travelling block) mass and the drill line.

MODEL.md 3.3 (top boundary, axial); docs/theory/boundaries.md. The drill line is a spring-damper
from the block (moved by the drawworks) to the hook, which carries the string.
"""

from __future__ import annotations

import math

import numpy as np

from drillsim import layout as L
from drillsim.config.schema import WellPlan


def rig_parameters(plan: WellPlan, SP: np.ndarray) -> None:
    """Hook mass, drill-line stiffness and damping, and the block weight of the hookload."""
    rig = plan.rig
    SP[L.SP_M_HOOK] = rig.hook_mass
    SP[L.SP_K_DL] = rig.drill_line_stiffness
    # c_dl = 2 zeta_dl sqrt(k_dl m_hook)
    SP[L.SP_C_DL] = 2.0 * rig.drill_line_damping_ratio * math.sqrt(
        rig.drill_line_stiffness * rig.hook_mass)
    SP[L.SP_BLOCK_WEIGHT] = rig.block_weight
