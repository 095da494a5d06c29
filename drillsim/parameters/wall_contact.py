"""Wall contact: the friction element or law of each node and the normal-force settings.

MODEL.md 1.2, 1.3 and 2; docs/theory/friction.md and docs/theory/normal_force.md. The
per-segment coefficients, contact radii and friction laws come from the bundle
(drillsim.params).
"""

from __future__ import annotations

import numpy as np

from drillsim import layout as L
from drillsim.buckling import buckling_limits
from drillsim.config.schema import WellPlan
from drillsim.kernels.enums import BUCKLINGS, COUPLINGS, NF_TENSIONS
from drillsim.kernels.friction_laws import FRICTION_LAW_STRIBECK, FRICTION_LAW_THRESHOLD
from drillsim.segments import SegmentBundle


def wall_contact_parameters(plan: WellPlan, bundle: SegmentBundle, NP: np.ndarray,
                            SP: np.ndarray) -> None:
    """Contact radius, friction coefficients and friction law per node; stick band,
    asperity and coupling of the element; the normal-force model and its tension.
    Runs after the string chain (`node_parameters`), whose curvature rows it may clear.
    The critical loads of every node are set whatever the buckling model (the output's
    string/buckling code uses them); Mitchell's coefficient only with helical_contact."""
    sim = plan.simulation
    NP[L.NP_RC] = bundle.contact_radius
    # m_tan = J / r_c^2: the node's inertia seen by the tangential friction element
    NP[L.NP_MT] = NP[L.NP_J] / (NP[L.NP_RC] * NP[L.NP_RC])
    NP[L.NP_MUS] = bundle.mu_static
    NP[L.NP_MUK] = bundle.mu_kinetic
    law = np.asarray(bundle.friction_law, dtype=float)
    NP[L.NP_LAW] = law
    # the law's speed: v_s of the Stribeck curve or v_t of the threshold band (m/s)
    NP[L.NP_LAW_SPEED] = np.where(law == FRICTION_LAW_STRIBECK, bundle.stribeck_speed,
                                  np.where(law == FRICTION_LAW_THRESHOLD,
                                           bundle.threshold_speed, 0.0))
    NP[L.NP_LAW_EXP] = np.where(law == FRICTION_LAW_STRIBECK, bundle.stribeck_exponent, 0.0)
    SP[L.SP_V_B] = sim.stick_band
    SP[L.SP_DELTA0] = sim.asperity_deflection
    SP[L.SP_ZETA_A] = sim.asperity_damping_ratio
    SP[L.SP_COUPLING] = COUPLINGS[sim.friction_coupling]
    SP[L.SP_NF_AVG] = NF_TENSIONS[sim.normal_force_tension]
    if sim.normal_force_model == "weight_only":
        # N = |W sin a| (the simplification of several published models): the soft-string
        # formula without the segments' curvature, so no tension x curvature term
        NP[L.NP_DINC] = 0.0
        NP[L.NP_DAZI] = 0.0
    # buckling (drillsim.buckling): critical loads and Mitchell's k_h = r L / (4 E I)
    limits = buckling_limits(bundle)
    NP[L.NP_FSIN] = limits.sinusoidal_critical_load
    NP[L.NP_FHEL] = limits.helical_critical_load
    SP[L.SP_BUCKLING] = BUCKLINGS[sim.buckling]
    if sim.buckling == "helical_contact":
        NP[L.NP_KHEL] = limits.helical_contact_coefficient
    else:
        NP[L.NP_KHEL] = 0.0
