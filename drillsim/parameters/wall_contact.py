"""Wall contact: the stick-slip friction element and the settings of the normal force.

MODEL.md 1.2, 1.3 and 2; docs/theory/friction.md and docs/theory/normal_force.md. The
per-segment coefficients and contact radii come from the bundle (drillsim.params).
"""

from __future__ import annotations

import numpy as np

from drillsim import layout as L
from drillsim.config.schema import WellPlan
from drillsim.segments import SegmentBundle


def wall_contact_parameters(plan: WellPlan, bundle: SegmentBundle, NP: np.ndarray,
                            SP: np.ndarray) -> None:
    """Contact radius and friction coefficients per node; stick band, asperity and
    coupling of the element; which tension the normal force uses."""
    sim = plan.simulation
    NP[L.NP_RC] = bundle.contact_radius
    NP[L.NP_MUS] = bundle.mu_static
    NP[L.NP_MUK] = bundle.mu_kinetic
    SP[L.SP_V_B] = sim.stick_band
    SP[L.SP_DELTA0] = sim.asperity_deflection
    SP[L.SP_ZETA_A] = sim.asperity_damping_ratio
    SP[L.SP_COUPLING] = 0.0 if sim.friction_coupling == "resultant" else 1.0
    SP[L.SP_NF_AVG] = 1.0 if sim.normal_force_tension == "average" else 0.0
