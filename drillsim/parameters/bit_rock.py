"""The bit-rock law: formation contact, bit torque and rate of penetration.

MODEL.md 4; docs/theory/bit_rock.md. `yigit`: Yigit & Christoforou (1998, 2000), the
torque shape after LAVI/COPPE fun_Tbit.m; `detournay`: the depth-of-cut law of
Detournay & Defourny (1992); `spring`: the contact alone.
"""

from __future__ import annotations

import math

import numpy as np

from drillsim import layout as L
from drillsim.config.schema import WellPlan
from drillsim.segments import SegmentBundle

# component types that are not part of the BHA, whose mass damps the formation contact
BHA_EXCLUDED = ("drill_pipe", "hwdp")


def bha_mass(bundle: SegmentBundle) -> float:
    """Mass of the BHA (every node not of BHA_EXCLUDED; the bit node if there is none), kg."""
    if bundle.segment_bha_mass is not None:
        # lumped segments: the BHA pieces of each node
        mass = float(np.sum(bundle.segment_bha_mass))
        return mass if mass > 0 else float(bundle.mass[-1])
    types = bundle.component_types
    mass = float(sum(m for m, ci in zip(bundle.mass, bundle.component_index)
                     if types[ci] not in BHA_EXCLUDED))
    return mass if mass > 0 else float(bundle.mass[-1])


def bit_rock_parameters(plan: WellPlan, bundle: SegmentBundle, SP: np.ndarray,
                        bit_model: float) -> None:
    """Contact spring and damper, the yigit and detournay coefficients. `bit_model` is
    the kernel's code of the law in use (off bottom when the bit is off bottom)."""
    br = plan.bit_rock
    SP[L.SP_BIT_MODEL] = bit_model
    SP[L.SP_KC] = br.contact_stiffness
    # c_c = 2 zeta_c sqrt(k_c m_BHA)
    SP[L.SP_CC] = 2.0 * br.contact_damping_ratio * math.sqrt(br.contact_stiffness
                                                             * bha_mass(bundle))
    SP[L.SP_MUB_RB] = br.torque_coefficient
    SP[L.SP_B1], SP[L.SP_B2], SP[L.SP_B3] = br.b1, br.b2, br.b3
    SP[L.SP_KR] = br.rop_coefficient
    SP[L.SP_S0] = br.undulation_amplitude
    SP[L.SP_NB] = br.undulation_lobes
    SP[L.SP_DT_A] = bundle.bit_diameter / 2.0
    SP[L.SP_DT_EPS] = br.specific_energy
    SP[L.SP_DT_ZETA] = br.cutting_force_ratio
    SP[L.SP_DT_SIGMA] = br.contact_stress
    SP[L.SP_DT_ELL] = br.wear_flat_length
    SP[L.SP_DT_MU] = br.contact_friction
    SP[L.SP_DT_GAMMA] = br.bit_geometry
    SP[L.SP_DT_OMEGA_S] = br.stick_speed


def bit_stuck_speed(plan: WellPlan) -> float:
    """Bit speed below which the bit is on the static (rising) branch of its law, rad/s."""
    from drillsim.kernels.bit_rock import bit_friction_peak

    br = plan.bit_rock
    if br.model == "yigit":
        # the speed of the peak of tanh(b1 W) + b2 W/(1 + b3 W^2) (0.54 rad/s by default)
        speed, _ = bit_friction_peak(br.b1, br.b2, br.b3)
        if math.isfinite(speed):
            return float(speed)
        return 0.05
    # detournay: the friction term is stuck within a few regularisation speeds
    return 2.0 * br.stick_speed
