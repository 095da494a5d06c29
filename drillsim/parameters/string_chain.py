"""The lumped string chain: masses, inertias, springs, dampers and weights per node.

MODEL.md 3.1-3.3; docs/theory/string.md. Node i is the bottom of segment i, spring i
joins node i-1 to node i (drillsim.segments).
"""

from __future__ import annotations

import numpy as np

from drillsim import layout as L
from drillsim.config.schema import WellPlan
from drillsim.segments import SegmentBundle


def node_parameters(plan: WellPlan, bundle: SegmentBundle) -> np.ndarray:
    """The node parameter rows NP (N_NP, n) of the chain; the wall-contact rows and the
    agitator row are left zero for their own builders."""
    sim = plan.simulation
    n = bundle.n
    NP = np.zeros((L.N_NP, n))
    NP[L.NP_M] = bundle.mass
    NP[L.NP_J] = bundle.inertia
    NP[L.NP_KA] = bundle.k_axial
    NP[L.NP_KT] = bundle.k_torsion
    zeta_m = sim.material_damping_ratio
    # c_m = 2 zeta sqrt(k m) on each spring (MODEL.md 3.2)
    NP[L.NP_CA] = 2.0 * zeta_m * np.sqrt(bundle.k_axial * bundle.mass)
    NP[L.NP_CT] = 2.0 * zeta_m * np.sqrt(bundle.k_torsion * bundle.inertia)
    if sim.material_damping_length is not None:
        # c_m = 2 zeta sqrt(k m) L_ref / L: the viscosity c_m L / A of a segment of L_ref
        # on every segment, so the damping does not change with the mesh
        scale = damping_scale(sim.material_damping_length, bundle)
        NP[L.NP_CA] *= scale
        NP[L.NP_CT] *= scale
    NP[L.NP_W] = bundle.weight_buoyed
    NP[L.NP_COS] = np.cos(bundle.inc_mean)
    NP[L.NP_SIN] = np.sin(bundle.inc_mean)
    NP[L.NP_DINC] = bundle.dinc
    NP[L.NP_DAZI] = bundle.dazi
    # per-length mud damping times the segment length
    NP[L.NP_CH] = sim.axial_damping_per_length * bundle.length
    NP[L.NP_CV] = sim.torsional_damping_per_length * bundle.length
    return NP


def damping_scale(reference_length: float | None, bundle: SegmentBundle) -> np.ndarray:
    """L_ref / L of every segment (L_ref: simulation.material_damping_length); ones when
    unset."""
    if reference_length is None:
        return np.ones(bundle.n)
    return reference_length / bundle.length


def chain_scalars(bundle: SegmentBundle, SP: np.ndarray) -> None:
    """Node count and gravity."""
    SP[L.SP_N] = bundle.n
    SP[L.SP_GRAV] = bundle.gravity
