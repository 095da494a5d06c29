"""Assembly: a validated plan becomes the flat arrays of the kernels (STYLE.md items 1, 4).

`build_model` chooses the variant of each sub-model (the codes below), then calls the
builders of `drillsim.parameters` in order: node parameters NP (see `drillsim.layout`),
scalars SP, and the initial state from static equilibrium; the plan checks that need
the built values run from `drillsim.config.operating_point`. Everything here is SI;
plan units are converted with the factors of `drillsim.units`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drillsim import layout as L
from drillsim.config.operating_point import check_operating_point
from drillsim.config.schema import WellPlan
from drillsim.fieldfile import read_force_table
from drillsim.kernels.enums import (  # noqa: F401 - the dicts are importable from here
    BIT_MODELS,
    BLOCK_AUTODRILLER,
    BLOCK_HOLD,
    BLOCK_VELOCITY,
    TD_CONTROLS,
    TD_INDUCTION,
    TD_MODELS,
    TD_PRESCRIBED,
)
from drillsim.parameters.agitator import agitator_parameters, force_table_path, with_force_table
from drillsim.parameters.bit_rock import bit_rock_parameters, bit_stuck_speed
from drillsim.parameters.initial_state import initial_state
from drillsim.parameters.mud_motor import mud_motor_parameters
from drillsim.parameters.operation import operation_parameters
from drillsim.parameters.rig import rig_parameters
from drillsim.parameters.string_chain import chain_scalars, node_parameters
from drillsim.parameters.top_drive import top_drive_parameters
from drillsim.parameters.wall_contact import wall_contact_parameters
from drillsim.params import (
    FRICTION_LAW_CODES,
    build_bundle,
    component_material,
    section_friction_law,
)
from drillsim.segments import SegmentBundle
from drillsim.trajectory import Trajectory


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
    bit_stuck_speed: float = 0.05  # rad/s, below which the bit counts as stuck
    notes: list[str] = field(default_factory=list)
    # simulation.normal_force_model: "soft_string" (MODEL.md 2.1) or "weight_only"
    # (N = W sin a); not yet read by the kernels (drillsim.parameters.wall_contact)
    normal_force_model: str = "soft_string"
    # the highest agitator frequency of an operation program's phases (Hz; the flow sets
    # it), 0 for one mode: the default step resolves the fastest phase's agitator
    program_agitator_frequency: float = 0.0

    @property
    def n(self) -> int:
        return self.bundle.n

    @property
    def agitator_frequency(self) -> float:
        """The agitator frequency the default step must resolve (Hz; 0: no agitator):
        the plan's, or the highest of its program's phases."""
        if self.agitator_node < 0:
            return 0.0
        return max(float(self.SP[L.SP_AG_FREQ]), self.program_agitator_frequency)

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
            "bit_stuck_speed": self.bit_stuck_speed,
            "off_bottom_hookload": self.off_bottom_hookload,
            "segment_md_bottom": self.bundle.md_bottom.tolist(),
            "segment_mass": self.bundle.mass.tolist(),
            "segment_k_axial": self.bundle.k_axial.tolist(),
            "segment_k_torsion": self.bundle.k_torsion.tolist(),
            "segment_mu_kinetic": self.bundle.mu_kinetic.tolist(),
            "friction_law_codes": dict(FRICTION_LAW_CODES),
            "segment_friction_law": self.bundle.friction_law.tolist(),
            "segment_stribeck_speed": self.bundle.stribeck_speed.tolist(),
            "segment_stribeck_exponent": self.bundle.stribeck_exponent.tolist(),
            "segment_threshold_speed": self.bundle.threshold_speed.tolist(),
            "segment_youngs_modulus": self.bundle.segment_youngs_modulus.tolist(),
            "segment_shear_modulus": self.bundle.segment_shear_modulus.tolist(),
            "segment_density": self.bundle.segment_density.tolist(),
            **resolved_variants(self.plan),
            "references": REFERENCES,
            "notes": self.notes,
        }


def resolved_variants(plan: WellPlan) -> dict:
    """The wall-friction law of each wellbore section, the normal-force model and the
    material of each component, with every default filled in, SI (for the HDF5
    resolved parameters and `drillsim validate --json`)."""
    sections = []
    for index, section in enumerate(plan.wellbore):
        _, v_s, delta, v_t = section_friction_law(section)
        law = section.friction.law if section.friction is not None else "element"
        sections.append({"section": index, "law": law, "stribeck_speed": v_s,
                         "stribeck_exponent": delta, "threshold_speed": v_t})
    materials = []
    for index, component in enumerate(plan.string):
        E, G, rho = component_material(plan, component)
        materials.append({"component": index, "type": component.type, "youngs_modulus": E,
                          "shear_modulus": G, "density": rho})
    return {
        "normal_force_model": plan.simulation.normal_force_model,
        "section_friction_laws": sections,
        "component_materials": materials,
    }




def build_model(plan: WellPlan, trajectory: Trajectory, bundle: SegmentBundle | None = None,
                base_dir=None) -> Model:
    """Bind the plan's sub-models to SI arrays and compute the static initial state.

    base_dir: the plan's folder, for relative file names (an agitator force table).
    Raises ConfigError for a plan that validates but cannot run.
    """
    bundle = bundle if bundle is not None else build_bundle(plan, trajectory)
    op = plan.operation
    sliding = op.mode == "sliding"
    on_bottom = op.mode in ("drilling", "sliding")
    bit_model = plan.bit_rock.model if on_bottom else "off_bottom"
    # sliding: the top drive is locked (prescribed zero speed)
    td_model = TD_PRESCRIBED if sliding else TD_MODELS[plan.top_drive.model]

    NP = node_parameters(plan, bundle)
    SP = np.zeros(L.N_SP)
    chain_scalars(bundle, SP)
    rig_parameters(plan, SP)
    wall_contact_parameters(plan, bundle, NP, SP)
    operation_parameters(plan, SP, _block_mode(op.mode), sliding)
    bit_rock_parameters(plan, bundle, SP, BIT_MODELS[bit_model])
    top_drive_parameters(plan, bundle, SP, td_model, TD_CONTROLS[plan.top_drive.control])
    agitator_node, agitator = agitator_parameters(plan, bundle, NP, SP)
    if agitator is not None and agitator.force_table:
        times, forces = read_force_table(force_table_path(agitator, base_dir))
        SP = with_force_table(SP, times, forces)
    motor = mud_motor_parameters(plan, SP)

    check_operating_point(plan, bundle, SP, on_bottom, motor,
                          induction=td_model == TD_INDUCTION)

    start = initial_state(plan, bundle, SP, on_bottom, motor)
    # the WOB meter's zero: the hookload with the string hanging free
    SP[L.SP_HL_ZERO] = start.off_bottom_hookload
    return Model(plan=plan, bundle=bundle, trajectory=trajectory, NP=NP, SP=SP, y0=start.y0,
                 fs0=start.fs0, mode=op.mode, bit_model=bit_model, agitator_node=agitator_node,
                 motor=motor, static_wob=start.static_wob,
                 off_bottom_hookload=start.off_bottom_hookload,
                 bit_stuck_speed=bit_stuck_speed(plan), notes=[],
                 normal_force_model=plan.simulation.normal_force_model)


def _block_mode(mode: str) -> float:
    """The kernel's code of the block motion in an operating mode."""
    if mode in ("pick_up", "slack_off"):
        return BLOCK_VELOCITY
    if mode in ("drilling", "sliding"):
        return BLOCK_AUTODRILLER
    return BLOCK_HOLD
