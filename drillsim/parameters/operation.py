"""The operating point: surface speed, start-up ramp, block motion and the autodriller.

MODEL.md 3.3 and 9; docs/theory/boundaries.md sections 1-3. The plan gives the surface
speed in rpm; it becomes rad/s here, once.
"""

from __future__ import annotations

import numpy as np

from drillsim import layout as L
from drillsim.config.schema import Operation, WellPlan
from drillsim.units import RPM_TO_RAD_S


def surface_speed(op: Operation) -> float:
    """The surface (top-drive) speed set point, rad/s."""
    # omega_set = N [rpm] 2 pi / 60
    return op.surface_rpm * RPM_TO_RAD_S


def block_speed(op: Operation) -> float:
    """The drawworks block speed of a trip, m/s, downhole positive (0 otherwise)."""
    if op.mode == "pick_up":
        return -op.trip_speed
    if op.mode == "slack_off":
        return op.trip_speed
    return 0.0


def operation_parameters(plan: WellPlan, SP: np.ndarray, block_mode: float,
                         sliding: bool) -> None:
    """Set points of the top drive and the block, the ramp, the flow and the autodriller
    gains. `block_mode` is the kernel's code of the block motion (drillsim.model)."""
    op = plan.operation
    # sliding: the top drive holds the string still, only the motor turns the bit
    SP[L.SP_OMEGA_SET] = 0.0 if sliding else surface_speed(op)
    SP[L.SP_RAMP] = op.ramp_time
    # one mode is a program of one phase: its set points change from 0 at t = 0 over
    # the start-up ramp (drillsim.program rewrites these at each later phase)
    SP[L.SP_PHASE_RAMP] = op.ramp_time
    SP[L.SP_BLOCK_MODE] = block_mode
    SP[L.SP_BLOCK_SPEED] = block_speed(op)
    SP[L.SP_WOB_SET] = op.wob_setpoint
    ad = op.autodriller
    SP[L.SP_KP_AD] = ad.wob_gain
    SP[L.SP_KI_AD] = ad.integral_gain
    SP[L.SP_FEED_MAX] = ad.max_feed_rate
    SP[L.SP_FLOW] = op.flow_rate
