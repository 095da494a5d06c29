"""Positive-displacement (Moineau) mud motor (MODEL.md 5).

Ideal gyrator with leakage: dp = R_leak (Q - V_r w_rel / 2 pi), limited to
[-dp_stall, dp_stall]; T_m = eta dp V_r / (2 pi). No-load speed 2 pi Q / V_r, stall torque
eta dp_stall V_r/(2 pi), a straight torque-speed line between them.

Deviation from MODEL.md 5, which clips dp at 0: a rotor driven faster than its no-load
speed (by the housing swinging back, or at start-up) pumps mud and is braked, dp < 0.
With dp clipped at 0 such a rotor would spin free with no torque at all and keep any
overspeed forever.
"""

from __future__ import annotations

import math

from drillsim.kernels.jit import kernel

TWO_PI = 2.0 * math.pi


@kernel
def pdm_torque(flow, omega_rel, v_r, eta, r_leak, dp_stall):
    """(dp (Pa), T_m (N m), dT_m/dw_rel (N m s/rad)) at flow Q (m3/s), w_rel (rad/s)."""
    # dp = R_leak (Q - V_r w_rel / 2 pi)
    dp = r_leak * (flow - v_r * omega_rel / TWO_PI)
    ddp = -r_leak * v_r / TWO_PI
    if dp < -dp_stall:
        dp = -dp_stall
        ddp = 0.0
    elif dp > dp_stall:
        dp = dp_stall
        ddp = 0.0
    # T_m = eta dp V_r / (2 pi)
    k = eta * v_r / TWO_PI
    return dp, k * dp, k * ddp
