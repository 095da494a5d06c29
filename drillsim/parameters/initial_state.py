"""The state a run starts from: friction-free static equilibrium, springs pre-stretched.

MODEL.md 3.3; docs/theory/string.md. Every contact starts stuck and unloaded (fs = 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drillsim import layout as L
from drillsim.config.schema import WellPlan
from drillsim.kernels.friction import N_FRICTION_STATES
from drillsim.parameters.mud_motor import rotor_no_load_speed
from drillsim.segments import SegmentBundle


@dataclass
class InitialState:
    y0: np.ndarray  # the state vector (drillsim.layout)
    fs0: np.ndarray  # (n, N_FRICTION_STATES) friction states
    static_wob: float  # N, the WOB of the equilibrium (the set point on bottom, else 0)
    off_bottom_hookload: float  # N, hookload of the string hanging free, block included


def static_tension(bundle: SegmentBundle, wob: float) -> np.ndarray:
    """Friction-free static spring tensions f_i (n+1; index n is the bit boundary, -wob).

    Node equilibrium f_{i+1} - f_i + W_i cos(a_i) = 0, from the bit up.
    """
    w_axial = bundle.weight_buoyed * np.cos(bundle.inc_mean)
    f = np.empty(bundle.n + 1)
    f[-1] = -wob
    # f_i = f_{i+1} + W_i cos(a_i)
    f[:-1] = -wob + np.cumsum(w_axial[::-1])[::-1]
    return f


def initial_state(plan: WellPlan, bundle: SegmentBundle, SP: np.ndarray, on_bottom: bool,
                  motor: bool) -> InitialState:
    """Hook, node and rock-face positions of the static equilibrium at the set WOB (on
    bottom) or hanging free; the motor rotor at its no-load speed."""
    op = plan.operation
    rig = plan.rig
    n = bundle.n
    static_wob = op.wob_setpoint if on_bottom else 0.0
    f = static_tension(bundle, static_wob)
    f_free = static_tension(bundle, 0.0)
    off_bottom_hookload = float(f_free[0] + rig.block_weight)
    y0 = L.empty_state(n)
    b = 4 * n
    # k_dl (x_0 - x_blk) = m_0 g + f_0, with x_blk = 0
    x_hook = (rig.hook_mass * bundle.gravity + f[0]) / rig.drill_line_stiffness
    y0[b + L.X_HOOK] = x_hook
    # x_i = x_{i-1} + f_i / k_a,i
    y0[:n] = x_hook + np.cumsum(f[:-1] / bundle.k_axial)
    if on_bottom:
        # rock face where the contact spring carries the static WOB
        y0[b + L.X_ROCK] = y0[n - 1] - static_wob / plan.bit_rock.contact_stiffness
    if motor and op.flow_rate > 0:
        # the rotor starts at its no-load speed (no torque at rest)
        y0[b + L.W_ROTOR] = rotor_no_load_speed(op.flow_rate, SP[L.SP_PDM_VR])
    fs0 = np.zeros((n, N_FRICTION_STATES))
    return InitialState(y0=y0, fs0=fs0, static_wob=static_wob,
                        off_bottom_hookload=off_bottom_hookload)
