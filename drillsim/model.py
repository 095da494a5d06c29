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
from drillsim.kernels.enums import (
    BIT_MODELS,
    BLOCK_AUTODRILLER,
    BLOCK_HOLD,
    BLOCK_VELOCITY,
    COUPLINGS,
    MOTOR_PDM,
    NF_TENSIONS,
    TD_CONTROLS,
    TD_INDUCTION,
    TD_MODELS,
    TD_PRESCRIBED,
)
from drillsim.kernels.friction import N_FRICTION_STATES
from drillsim.params import RPM, build_bundle
from drillsim.segments import SegmentBundle
from drillsim.trajectory import Trajectory

BHA_EXCLUDED = ("drill_pipe", "hwdp")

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
            "bit_stuck_speed": self.bit_stuck_speed,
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


def characteristic_impedance(bundle: SegmentBundle) -> float:
    """Z_c = J' c_t = sqrt(k_t L * J / L) of the top segment, N m s/rad (torsional waves)."""
    return float(math.sqrt(bundle.k_torsion[0] * bundle.length[0] * bundle.inertia[0]
                           / bundle.length[0]))


def _top_drive_parameters(plan: WellPlan, bundle: SegmentBundle, SP: np.ndarray,
                          sliding: bool) -> None:
    td = plan.top_drive
    # sliding: the top drive is locked (prescribed zero speed)
    SP[L.SP_TD_MODEL] = TD_PRESCRIBED if sliding else TD_MODELS[td.model]
    SP[L.SP_TD_CONTROL] = TD_CONTROLS[td.control]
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
    """Breakdown torque at the quill for the VFD frequency of `quill_speed`, N m."""
    f_s = SP[L.SP_TD_POLE_PAIRS] * SP[L.SP_TD_NG] * abs(quill_speed) / (2.0 * math.pi)
    t_b = SP[L.SP_TD_TB]
    if f_s > SP[L.SP_TD_FBASE]:
        t_b *= (SP[L.SP_TD_FBASE] / f_s) ** 2
    limit = SP[L.SP_TD_NG] * t_b
    if SP[L.SP_TD_TLIM] > 0:
        limit = min(limit, SP[L.SP_TD_TLIM])
    return float(limit)


def _component_node(bundle: SegmentBundle, component_index: int) -> int:
    nodes = np.nonzero(bundle.component_index == component_index)[0]
    return int(nodes[-1]) if nodes.size else -1


def _check_operating_point(plan: WellPlan, bundle: SegmentBundle, SP: np.ndarray,
                           on_bottom: bool, motor: bool) -> None:
    """Inputs that validate field by field but cannot run: ConfigError (exit 2)."""
    from drillsim.errors import ConfigError, Problem
    from drillsim.torque_drag import torque_drag

    op = plan.operation
    problems = []
    static = torque_drag(bundle)
    hanging = float(static.rotating_hookload)
    if on_bottom and op.wob_setpoint >= hanging:
        problems.append(Problem(
            "operation.wob_setpoint",
            f"{op.wob_setpoint / 1e3:.1f} kN is not below the string's buoyed hanging weight "
            f"{hanging / 1e3:.1f} kN (the off-bottom hookload without the block); "
            f"lower the set point"))
    if op.mode == "sliding" and not motor:
        problems.append(Problem(
            "operation.mode",
            "sliding locks the top drive, so only a mud motor can turn the bit: add a "
            "mud_motor above the bit, or drill with mode: drilling"))
    if on_bottom and motor and op.flow_rate <= 0:
        problems.append(Problem(
            "operation.flow_rate",
            "a mud motor drives the bit only with flow: give a flow rate > 0 (e.g. '400 gpm') "
            "or replace the mud_motor by a collar"))
    if SP[L.SP_TD_MODEL] == TD_INDUCTION and op.surface_rpm != 0:
        omega = op.surface_rpm * RPM
        need = float(static.off_bottom_torque)
        if on_bottom and not motor:
            # torque on bit at the set WOB, at the peak of the bit friction law
            need += op.wob_setpoint * plan.bit_rock.torque_coefficient * 2.5
        need += plan.simulation.torsional_damping_per_length * float(bundle.length.sum()) * abs(omega)
        have = available_quill_torque(SP, omega)
        if need >= have:
            problems.append(Problem(
                "top_drive",
                f"no stable operating point at {op.surface_rpm:g} rpm: the string needs about "
                f"{need / 1e3:.1f} kN m at the quill, the induction top drive gives at most "
                f"{have / 1e3:.1f} kN m there (breakdown torque x gear ratio, field weakening "
                f"above the base frequency, torque limit); raise top_drive.rated_power, "
                f"breakdown_torque_ratio, gear_ratio or torque_limit, or lower "
                f"operation.surface_rpm"))
    if problems:
        raise ConfigError(problems)


def read_force_table(path) -> tuple[np.ndarray, np.ndarray]:
    """An agitator force-time table: CSV with `time_s` and `force_kN` (or `force_N`).

    One period (or several), times increasing; returned in s and N.
    """
    import csv

    from drillsim.errors import ConfigError, Problem

    where = "string.agitator.force_table"
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except OSError as exc:
        raise ConfigError([Problem(where, f"cannot read {path}: {exc}")]) from None
    if not rows:
        raise ConfigError([Problem(where, f"{path} has no rows")])
    header = list(rows[0].keys())
    scale = {"force_kN": 1e3, "force_N": 1.0}
    force_col = next((c for c in scale if c in header), None)
    if "time_s" not in header or force_col is None:
        raise ConfigError([Problem(where, f"{path} needs columns time_s and force_kN (or force_N); "
                                          f"found {', '.join(header)}")])
    try:
        t = np.array([float(r["time_s"]) for r in rows])
        f = np.array([float(r[force_col]) for r in rows]) * scale[force_col]
    except (TypeError, ValueError) as exc:
        raise ConfigError([Problem(where, f"{path}: non-numeric value ({exc})")]) from None
    if t.size < 2 or np.any(np.diff(t) <= 0) or not np.all(np.isfinite(f)):
        raise ConfigError([Problem(where, f"{path}: need at least 2 rows with strictly "
                                          f"increasing time_s and finite forces")])
    return t, f


def build_model(plan: WellPlan, trajectory: Trajectory, bundle: SegmentBundle | None = None,
                base_dir=None) -> Model:
    """Bind the plan's sub-models to SI arrays and compute the static initial state.

    base_dir: the plan's folder, for relative file names (an agitator force table).
    """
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
    SP[L.SP_COUPLING] = COUPLINGS[sim.friction_coupling]
    SP[L.SP_NF_AVG] = NF_TENSIONS[sim.normal_force_tension]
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
    SP[L.SP_DT_A] = bundle.bit_diameter / 2.0
    SP[L.SP_DT_EPS] = br.specific_energy
    SP[L.SP_DT_ZETA] = br.cutting_force_ratio
    SP[L.SP_DT_SIGMA] = br.contact_stress
    SP[L.SP_DT_ELL] = br.wear_flat_length
    SP[L.SP_DT_MU] = br.contact_friction
    SP[L.SP_DT_GAMMA] = br.bit_geometry
    SP[L.SP_DT_OMEGA_S] = br.stick_speed
    SP[L.SP_WOB_SET] = op.wob_setpoint
    ad = op.autodriller
    SP[L.SP_KP_AD] = ad.wob_gain
    SP[L.SP_KI_AD] = ad.integral_gain
    SP[L.SP_FEED_MAX] = ad.max_feed_rate
    _top_drive_parameters(plan, bundle, SP, sliding)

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
                amplitude = component.force_per_flow_squared * op.flow_rate * op.flow_rate
            if not (math.isfinite(freq) and math.isfinite(amplitude)):
                from drillsim.errors import ConfigError, Problem

                raise ConfigError([Problem(
                    "operation.flow_rate",
                    f"the agitator (string.{index}) gets a frequency of {freq:.6g} Hz and a "
                    f"force amplitude of {amplitude:.6g} N from its flow laws at "
                    f"{op.flow_rate:.6g} m3/s; lower the flow rate or give "
                    f"string.{index}.frequency and force_amplitude")])
            NP[L.NP_AG, agitator_node] = 1.0
            SP[L.SP_AG_F0] = component.mean_force
            SP[L.SP_AG_FA] = amplitude
            SP[L.SP_AG_FREQ] = freq
            if component.force_table:
                from pathlib import Path

                table_path = Path(component.force_table)
                if not table_path.is_absolute() and base_dir is not None:
                    table_path = Path(base_dir) / table_path
                times, forces = read_force_table(table_path)
                # one period of the table: the mean is F_0, the ramp scales the rest
                period = times[-1] - times[0]
                mean = float(np.trapezoid(forces, times) / period) if period > 0 else float(forces[0])
                SP[L.SP_AG_F0] = mean
                SP[L.SP_AG_TABLE_N] = times.size
                SP = np.concatenate([SP, times, forces])
        if component.type == "mud_motor":
            motor = True
            SP[L.SP_MOTOR] = MOTOR_PDM
            SP[L.SP_PDM_VR] = component.displacement_per_rev
            SP[L.SP_PDM_ETA] = component.efficiency
            SP[L.SP_PDM_RLEAK] = component.leakage_resistance
            SP[L.SP_PDM_DPMAX] = component.stall_pressure
            SP[L.SP_PDM_JR] = component.rotor_inertia
    SP[L.SP_FLOW] = op.flow_rate

    _check_operating_point(plan, bundle, SP, on_bottom, motor)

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
                 bit_stuck_speed=_stuck_speed(plan), notes=notes)


def _stuck_speed(plan: WellPlan) -> float:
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
