"""Assembly: a validated plan becomes the flat arrays of the kernels (STYLE.md items 1, 4).

`build_model` binds the chosen sub-models to their parameters once: node parameters NP
(see `drillsim.layout`), scalars SP, and the initial state from static equilibrium.
Everything here is SI; plan units are converted in `drillsim.params`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from drillsim import layout as L
from drillsim.config.schema import WellPlan
from drillsim.kernels.friction import N_FRICTION_STATES
from drillsim.params import RPM, build_bundle
from drillsim.segments import SegmentBundle
from drillsim.trajectory import Trajectory

BHA_EXCLUDED = ("drill_pipe", "hwdp")

# autodriller defaults [DEF]: 10 kN of surface-WOB error feeds the block at 2 mm/s
AUTODRILLER_KP = 2.0e-7  # m/s per N
AUTODRILLER_KI = 4.0e-8  # m/s per N s
AUTODRILLER_FEED_MAX = 0.02  # m/s

BIT_MODELS = {"off_bottom": 0.0, "yigit": 1.0, "spring": 2.0}
BLOCK_HOLD, BLOCK_VELOCITY, BLOCK_AUTODRILLER = 0.0, 1.0, 2.0

REFERENCES = {
    "string": "Sarker, Rideout & Butt (2017), J. Petroleum Sci. Eng. 150:272-287",
    "friction": "Margolis (2004) self-contained stick-slip element; Karnopp (1985)",
    "normal_force": "Johancsik et al. (1984) SPE-11380-PA; Sheppard et al. (1987)",
    "bit_rock": "Yigit & Christoforou (1998, 2000); bit torque shape after LAVI/COPPE fun_Tbit.m",
    "mud_motor": "positive-displacement motor with leakage (MODEL.md 5)",
}


@dataclass
class Model:
    """Everything a solver needs, as SI float64 arrays, plus what the writer reports."""

    plan: WellPlan
    bundle: SegmentBundle
    trajectory: Trajectory
    NP: np.ndarray  # (N_NP, n)
    SP: np.ndarray  # (N_SP,)
    y0: np.ndarray  # initial state
    fs0: np.ndarray  # (n, 8) initial friction states
    mode: str
    bit_model: str
    agitator_node: int = -1
    motor: bool = False
    static_wob: float = 0.0
    off_bottom_hookload: float = 0.0
    notes: list[str] = field(default_factory=list)

    @property
    def n(self) -> int:
        return self.bundle.n

    def resolved_parameters(self) -> dict:
        """SI parameters actually used, for the HDF5 root attribute."""
        sp = {name: float(self.SP[getattr(L, name)]) for name in dir(L)
              if name.startswith("SP_") and name != "SP_N"}
        return {
            "n_nodes": self.n,
            "mode": self.mode,
            "bit_model": self.bit_model,
            "agitator_node": self.agitator_node,
            "motor": self.motor,
            "scalars": sp,
            "static_wob": self.static_wob,
            "off_bottom_hookload": self.off_bottom_hookload,
            "segment_md_bottom": self.bundle.md_bottom.tolist(),
            "segment_mass": self.bundle.mass.tolist(),
            "segment_k_axial": self.bundle.k_axial.tolist(),
            "segment_k_torsion": self.bundle.k_torsion.tolist(),
            "segment_mu_kinetic": self.bundle.mu_kinetic.tolist(),
            "references": REFERENCES,
            "notes": self.notes,
        }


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


def node_parameters(plan: WellPlan, bundle: SegmentBundle) -> np.ndarray:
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
    NP[L.NP_W] = bundle.weight_buoyed
    NP[L.NP_COS] = np.cos(bundle.inc_mean)
    NP[L.NP_SIN] = np.sin(bundle.inc_mean)
    NP[L.NP_DINC] = bundle.dinc
    NP[L.NP_DAZI] = bundle.dazi
    NP[L.NP_RC] = bundle.contact_radius
    NP[L.NP_MUS] = bundle.mu_static
    NP[L.NP_MUK] = bundle.mu_kinetic
    # per-length mud damping times the segment length
    NP[L.NP_CH] = sim.axial_damping_per_length * bundle.length
    NP[L.NP_CV] = sim.torsional_damping_per_length * bundle.length
    return NP


def _component_node(bundle: SegmentBundle, component_index: int) -> int:
    nodes = np.nonzero(bundle.component_index == component_index)[0]
    return int(nodes[-1]) if nodes.size else -1


def build_model(plan: WellPlan, trajectory: Trajectory, bundle: SegmentBundle | None = None) -> Model:
    """Bind the plan's sub-models to SI arrays and compute the static initial state."""
    bundle = bundle if bundle is not None else build_bundle(plan, trajectory)
    n = bundle.n
    op = plan.operation
    rig = plan.rig
    br = plan.bit_rock
    sim = plan.simulation
    NP = node_parameters(plan, bundle)
    SP = np.zeros(L.N_SP)
    SP[L.SP_N] = n
    SP[L.SP_M_HOOK] = rig.hook_mass
    SP[L.SP_K_DL] = rig.drill_line_stiffness
    SP[L.SP_C_DL] = 2.0 * rig.drill_line_damping_ratio * math.sqrt(rig.drill_line_stiffness * rig.hook_mass)
    SP[L.SP_GRAV] = bundle.gravity
    SP[L.SP_J_TD] = plan.top_drive.inertia
    sliding = op.mode == "sliding"
    SP[L.SP_OMEGA_SET] = 0.0 if sliding else op.surface_rpm * RPM
    SP[L.SP_RAMP] = op.ramp_time
    SP[L.SP_V_B] = sim.stick_band
    SP[L.SP_DELTA0] = sim.asperity_deflection
    SP[L.SP_ZETA_A] = sim.asperity_damping_ratio
    SP[L.SP_COUPLING] = 0.0 if sim.friction_coupling == "resultant" else 1.0
    SP[L.SP_NF_AVG] = 1.0 if sim.normal_force_tension == "average" else 0.0
    SP[L.SP_BLOCK_WEIGHT] = rig.block_weight
    notes: list[str] = []

    on_bottom = op.mode in ("drilling", "sliding")
    if op.mode == "pick_up":
        SP[L.SP_BLOCK_MODE] = BLOCK_VELOCITY
        SP[L.SP_BLOCK_SPEED] = -op.trip_speed
    elif op.mode == "slack_off":
        SP[L.SP_BLOCK_MODE] = BLOCK_VELOCITY
        SP[L.SP_BLOCK_SPEED] = op.trip_speed
    elif on_bottom:
        SP[L.SP_BLOCK_MODE] = BLOCK_AUTODRILLER
    else:
        SP[L.SP_BLOCK_MODE] = BLOCK_HOLD

    bit_model = br.model if on_bottom else "off_bottom"
    if bit_model == "detournay":
        raise NotImplementedError("bit_rock.model 'detournay' is not implemented yet")
    SP[L.SP_BIT_MODEL] = BIT_MODELS[bit_model]
    SP[L.SP_KC] = br.contact_stiffness
    types = bundle.component_types
    bha_mass = float(sum(m for m, ci in zip(bundle.mass, bundle.component_index)
                         if types[ci] not in BHA_EXCLUDED))
    bha_mass = bha_mass if bha_mass > 0 else float(bundle.mass[-1])
    # c_c = 2 zeta_c sqrt(k_c m_BHA)
    SP[L.SP_CC] = 2.0 * br.contact_damping_ratio * math.sqrt(br.contact_stiffness * bha_mass)
    SP[L.SP_MUB_RB] = br.torque_coefficient
    SP[L.SP_B1], SP[L.SP_B2], SP[L.SP_B3] = br.b1, br.b2, br.b3
    SP[L.SP_KR] = br.rop_coefficient
    SP[L.SP_S0] = br.undulation_amplitude
    SP[L.SP_NB] = br.undulation_lobes
    SP[L.SP_WOB_SET] = op.wob_setpoint
    SP[L.SP_KP_AD] = AUTODRILLER_KP
    SP[L.SP_KI_AD] = AUTODRILLER_KI
    SP[L.SP_FEED_MAX] = AUTODRILLER_FEED_MAX

    # agitator: F = F0 + Fa sin(2 pi f t); direct values override the flow laws
    agitator_node = -1
    motor = False
    for index, component in enumerate(plan.string):
        if component.type == "agitator" and agitator_node < 0:
            agitator_node = _component_node(bundle, index)
            freq = component.frequency
            if freq is None:
                # f = c_f Q
                freq = component.frequency_per_flow * op.flow_rate
            amplitude = component.force_amplitude
            if amplitude is None:
                # F_a = c_F Q^2
                amplitude = component.force_per_flow_squared * op.flow_rate**2
            NP[L.NP_AG, agitator_node] = 1.0
            SP[L.SP_AG_F0] = component.mean_force
            SP[L.SP_AG_FA] = amplitude
            SP[L.SP_AG_FREQ] = freq
        if component.type == "mud_motor":
            motor = True
            SP[L.SP_MOTOR] = 1.0
            SP[L.SP_PDM_VR] = component.displacement_per_rev
            SP[L.SP_PDM_ETA] = component.efficiency
            SP[L.SP_PDM_RLEAK] = component.leakage_resistance
            SP[L.SP_PDM_DPMAX] = component.stall_pressure
            SP[L.SP_PDM_JR] = component.rotor_inertia
    SP[L.SP_FLOW] = op.flow_rate

    # ---- static initial state (friction-free equilibrium, springs pre-stretched)
    static_wob = op.wob_setpoint if on_bottom else 0.0
    f = static_tension(bundle, static_wob)
    f_free = static_tension(bundle, 0.0)
    off_bottom_hookload = float(f_free[0] + rig.block_weight)
    SP[L.SP_HL_ZERO] = off_bottom_hookload
    y0 = L.empty_state(n)
    b = 4 * n
    # k_dl (x_0 - x_blk) = m_0 g + f_0, with x_blk = 0
    x_hook = (rig.hook_mass * bundle.gravity + f[0]) / rig.drill_line_stiffness
    y0[b + L.X_HOOK] = x_hook
    # x_i = x_{i-1} + f_i / k_a,i
    y0[:n] = x_hook + np.cumsum(f[:-1] / bundle.k_axial)
    if on_bottom:
        # rock face where the contact spring carries the static WOB
        y0[b + L.X_ROCK] = y0[n - 1] - static_wob / br.contact_stiffness
    if motor and op.flow_rate > 0:
        # the rotor starts at its no-load speed, w_rel = 2 pi Q / V_r (no torque at rest)
        y0[b + L.W_ROTOR] = 2.0 * math.pi * op.flow_rate / SP[L.SP_PDM_VR]
    fs0 = np.zeros((n, N_FRICTION_STATES))
    return Model(plan=plan, bundle=bundle, trajectory=trajectory, NP=NP, SP=SP, y0=y0,
                 fs0=fs0, mode=op.mode, bit_model=bit_model, agitator_node=agitator_node,
                 motor=motor, static_wob=static_wob, off_bottom_hookload=off_bottom_hookload,
                 notes=notes)
