"""The top drive: AC induction motor (Kloss curve) through a gearbox, and its control.

MODEL.md 6; docs/theory/top_drive.md.
"""

from __future__ import annotations

import math

import numpy as np

from drillsim import layout as L
from drillsim.config.schema import WellPlan
from drillsim.segments import SegmentBundle


def characteristic_impedance(bundle: SegmentBundle) -> float:
    """Z_c = J' c_t = sqrt(k_t L * J / L) of the top segment, N m s/rad (torsional waves)."""
    return float(math.sqrt(bundle.k_torsion[0] * bundle.length[0] * bundle.inertia[0]
                           / bundle.length[0]))


def top_drive_parameters(plan: WellPlan, bundle: SegmentBundle, SP: np.ndarray,
                         td_model: float, td_control: float) -> None:
    """Inertia, motor, gearbox and control of the top drive. `td_model` and `td_control`
    are the kernel's codes of the motor model (prescribed while sliding) and the control."""
    td = plan.top_drive
    SP[L.SP_J_TD] = td.inertia
    SP[L.SP_TD_MODEL] = td_model
    SP[L.SP_TD_CONTROL] = td_control
    pole_pairs = td.poles / 2
    SP[L.SP_TD_POLE_PAIRS] = pole_pairs
    SP[L.SP_TD_FBASE] = td.base_frequency
    # rated torque at synchronous speed of the base frequency: T_r = P / (2 pi f / p)
    rated_torque = td.rated_power / (2.0 * math.pi * td.base_frequency / pole_pairs)
    SP[L.SP_TD_TB] = td.breakdown_torque_ratio * rated_torque
    SP[L.SP_TD_SLIP_B] = td.breakdown_slip_speed
    SP[L.SP_TD_NG] = td.gear_ratio
    SP[L.SP_TD_TLIM] = td.torque_limit or 0.0
    SP[L.SP_TD_KP] = td.kp
    SP[L.SP_TD_KI] = td.ki
    SP[L.SP_TD_TAU_E] = td.torque_lag
    SP[L.SP_TD_Z] = td.soft_torque_impedance or characteristic_impedance(bundle)
    SP[L.SP_TD_TF] = td.soft_torque_filter
    SP[L.SP_TD_CUT] = td.soft_torque_max_cut


def available_quill_torque(SP: np.ndarray, quill_speed: float) -> float:
    """Breakdown torque at the quill for the VFD frequency of `quill_speed` (rad/s), N m."""
    # f_s = p n_g |omega| / (2 pi)
    f_s = SP[L.SP_TD_POLE_PAIRS] * SP[L.SP_TD_NG] * abs(quill_speed) / (2.0 * math.pi)
    t_b = SP[L.SP_TD_TB]
    if f_s > SP[L.SP_TD_FBASE]:
        # field weakening above the base frequency: T_b (f_base / f_s)^2
        t_b *= (SP[L.SP_TD_FBASE] / f_s) ** 2
    limit = SP[L.SP_TD_NG] * t_b
    if SP[L.SP_TD_TLIM] > 0:
        limit = min(limit, SP[L.SP_TD_TLIM])
    return float(limit)
