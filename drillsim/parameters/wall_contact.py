"""Wall contact: the stick-slip friction element and the settings of the normal force.

MODEL.md 1.2, 1.3 and 2; docs/theory/friction.md and docs/theory/normal_force.md. The
per-segment coefficients, contact radii and friction laws come from the bundle
(drillsim.params).
"""

from __future__ import annotations

import numpy as np

from drillsim import layout as L
from drillsim.config.schema import WellPlan
from drillsim.errors import ConfigError, Problem
from drillsim.kernels.enums import COUPLINGS, NF_TENSIONS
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
    SP[L.SP_COUPLING] = COUPLINGS[sim.friction_coupling]
    SP[L.SP_NF_AVG] = NF_TENSIONS[sim.normal_force_tension]
    refuse_unwired_laws(plan)


def refuse_unwired_laws(plan: WellPlan) -> None:
    """The friction laws `stribeck` and `threshold` and the normal-force model
    `weight_only` are in the plan and the bundle (`SegmentBundle.friction_law` ...,
    `Model.normal_force_model`) but not yet in the kernels: a plan that asks for them
    is refused (ConfigError, exit 2) instead of running with the element and the soft
    string."""
    # WIRE: kernels -- replace this refusal by the NP rows / SP entries of the new laws
    # (bundle.friction_law, stribeck_speed, stribeck_exponent, threshold_speed;
    # plan.simulation.normal_force_model) once the kernels implement them.
    problems = []
    for index, section in enumerate(plan.wellbore):
        law = section.friction.law if section.friction is not None else "element"
        if law != "element":
            problems.append(Problem(
                f"wellbore.{index}.friction.law",
                f"the {law} friction law is not implemented yet in the dynamic model "
                f"(the schema accepts it, the kernels do not run it); use law: element"))
    if plan.simulation.normal_force_model != "soft_string":
        problems.append(Problem(
            "simulation.normal_force_model",
            f"the {plan.simulation.normal_force_model} normal-force model is not "
            f"implemented yet in the dynamic model; use normal_force_model: soft_string"))
    if problems:
        raise ConfigError(problems)
