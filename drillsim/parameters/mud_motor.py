"""The positive-displacement mud motor above the bit.

MODEL.md 5; docs/theory/mud_motor.md.
"""

from __future__ import annotations

import math

import numpy as np

from drillsim import layout as L
from drillsim.kernels.enums import MOTOR_PDM
from drillsim.config.schema import WellPlan


def mud_motor_parameters(plan: WellPlan, SP: np.ndarray) -> bool:
    """Displacement, efficiency, leakage, stall pressure and rotor inertia of the motor;
    True when the string has one (its rotor is then a state of the model)."""
    motor = False
    for component in plan.string:
        if component.type == "mud_motor":
            motor = True
            SP[L.SP_MOTOR] = MOTOR_PDM
            SP[L.SP_PDM_VR] = component.displacement_per_rev
            SP[L.SP_PDM_ETA] = component.efficiency
            SP[L.SP_PDM_RLEAK] = component.leakage_resistance
            SP[L.SP_PDM_DPMAX] = component.stall_pressure
            SP[L.SP_PDM_JR] = component.rotor_inertia
    return motor


def rotor_no_load_speed(flow_rate: float, displacement_per_rev: float) -> float:
    """Speed of the rotor relative to the stator with no torque, rad/s."""
    # w_rel = 2 pi Q / V_r
    return 2.0 * math.pi * flow_rate / displacement_per_rev
