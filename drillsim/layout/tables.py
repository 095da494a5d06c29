"""The one declaration of every index of the kernels' arrays (STYLE.md items 7 and 16).

Each table is a list of rows in index order: row k of `SCALARS` is SP[k], and so on.
A row is (constant, unit, description), for what the HDF5 file carries (constant,
unit, description, dataset), for a state with a word name (constant, unit,
description, None, name). `drillsim.layout` assigns the integer constants from these
rows (SP_KC = its row number), the HDF5 writer takes its dataset names, units and
descriptions from them, and the generated section of docs/glossary.md is rendered from
them (a test keeps it in step). To add a state, parameter or channel, add its row here:
nothing else is numbered by hand.

Units are SI; "1" is dimensionless, "-" a code or flag (see `drillsim.kernels.enums`).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Row:
    constant: str  # the Python name of the index, e.g. "SP_KC"
    unit: str
    description: str
    dataset: str | None = None  # HDF5 dataset path, when the value is written
    name: str | None = None  # the state's name in words (extra states)


@dataclass(frozen=True)
class Table:
    title: str  # heading in the glossary
    array: str  # how the kernels index it, e.g. "SP[k]"
    count: str  # the constant holding the number of rows, e.g. "N_SP"
    rows: tuple[Row, ...]


def _table(title: str, array: str, count: str, rows: list[tuple]) -> Table:
    return Table(title, array, count, tuple(Row(*row) for row in rows))


# y[4 n + k], after the node blocks x, v, theta, omega (each of length n)
EXTRA_STATES = _table("Extra states", "y[4 n + k]", "N_EXTRA", [
    ("X_HOOK", "m", "hook / top-drive axial position, downhole positive", None,
     "hook_position"),
    ("V_HOOK", "m/s", "hook axial velocity", None, "hook_velocity"),
    ("TH_TD", "rad", "top-drive (quill) rotation", None, "top_drive_rotation"),
    ("W_TD", "rad/s", "top-drive (quill) angular velocity", None,
     "top_drive_angular_velocity"),
    ("X_BLOCK", "m", "travelling-block position set by the drawworks, downhole positive",
     None, "block_position"),
    ("X_ROCK", "m", "rock-face position in the bit's coordinate", None,
     "rock_face_position"),
    ("FEED_INT", "N s", "autodriller integral of the surface-WOB error", None,
     "autodriller_integral"),
    ("TH_ROTOR", "rad", "mud-motor rotor (and bit) rotation", None, "rotor_rotation"),
    ("W_ROTOR", "rad/s", "mud-motor rotor (and bit) angular velocity", None,
     "rotor_angular_velocity"),
    ("TD_INT", "rad", "top-drive speed-loop integral of the speed error", None,
     "top_drive_speed_integral"),
    ("TD_TORQUE", "N m", ("top-drive drive torque at the quill (lag state of pi / "
                          "soft_torque)"), None, "top_drive_torque"),
    ("TD_TLP", "N m", "low-pass of the surface torque (soft_torque)", None,
     "surface_torque_lowpass"),
])

NODE_PARAMETERS = _table("Node parameters", "NP[row, i]", "N_NP", [
    ("NP_M", "kg", "axial mass"),
    ("NP_J", "kg m2", "rotational inertia"),
    ("NP_KA", "N/m", "axial spring of segment i (node i-1 to i)"),
    ("NP_KT", "N m/rad", "torsional spring of segment i"),
    ("NP_CA", "N s/m", "material damper parallel to the axial spring"),
    ("NP_CT", "N m s/rad", "material damper parallel to the torsional spring"),
    ("NP_W", "N", "buoyed weight"),
    ("NP_COS", "1", "cos of the mean inclination"),
    ("NP_SIN", "1", "sin of the mean inclination"),
    ("NP_DINC", "rad", "inclination change across the segment (0 with normal_force_model "
                       "weight_only)"),
    ("NP_DAZI", "rad", "azimuth change across the segment (0 with weight_only)"),
    ("NP_RC", "m", "contact radius"),
    ("NP_MT", "kg", "tangential mass at the contact radius, J / r_c^2 (NP_J / NP_RC^2)"),
    ("NP_MUS", "1", "static friction coefficient"),
    ("NP_MUK", "1", "kinetic friction coefficient"),
    ("NP_CH", "N s/m", "axial hydrodynamic damping to the hole"),
    ("NP_CV", "N m s/rad", "torsional viscous damping"),
    ("NP_AG", "-", "1 at the agitator node, else 0"),
    ("NP_LAW", "-", "wall-friction law: FRICTION_LAW_ELEMENT, FRICTION_LAW_STRIBECK, "
                    "FRICTION_LAW_THRESHOLD"),
    ("NP_LAW_SPEED", "m/s", "the law's speed: stribeck_speed, or threshold_speed (0 for "
                            "the element)"),
    ("NP_LAW_EXP", "1", "stribeck: the exponent delta of the Stribeck curve"),
    ("NP_FSIN", "N", "sinusoidal critical load (compression, +inf: cannot buckle)"),
    ("NP_FHEL", "N", "helical critical load (compression, +inf: cannot buckle)"),
    ("NP_KHEL", "1/N", ("Mitchell coefficient k_h = r L / (4 E I): helical contact force "
                        "k_h T^2 (0 with simulation.buckling none)")),
])

# SP[k]; a force table of m points follows the scalars: SP[N_SP : N_SP+m] times (s),
# SP[N_SP+m : N_SP+2m] forces (N), one period, repeated
SCALARS = _table("Scalar parameters", "SP[k]", "N_SP", [
    ("SP_N", "-", "number of nodes"),
    ("SP_M_HOOK", "kg", "hook / top-drive mass"),
    ("SP_K_DL", "N/m", "drill-line stiffness"),
    ("SP_C_DL", "N s/m", "drill-line damping"),
    ("SP_GRAV", "m/s2", "gravity"),
    ("SP_J_TD", "kg m2", "top-drive inertia at the quill"),
    ("SP_OMEGA_SET", "rad/s", "top-drive speed set point"),
    ("SP_RAMP", "s", "ramp time of speed and block velocity"),
    ("SP_BLOCK_MODE", "-", "block mode: BLOCK_HOLD, BLOCK_VELOCITY, BLOCK_AUTODRILLER"),
    ("SP_BLOCK_SPEED", "m/s", "block velocity of BLOCK_VELOCITY, downhole positive"),
    ("SP_V_B", "m/s", "stick band"),
    ("SP_DELTA0", "m", "asperity deflection at the static limit"),
    ("SP_ZETA_A", "1", "asperity damping ratio"),
    ("SP_COUPLING", "-", "friction coupling: COUPLING_RESULTANT, COUPLING_INDEPENDENT"),
    ("SP_NF_AVG", "-", ("tension for the normal force: NF_TENSION_AVERAGE (mean of the "
                        "springs around the node), NF_TENSION_ABOVE (the spring above)")),
    ("SP_BIT_MODEL", "-", ("bit model: BIT_OFF_BOTTOM, BIT_YIGIT, BIT_SPRING (no cutting "
                           "torque), BIT_DETOURNAY")),
    ("SP_KC", "N/m", "formation contact stiffness"),
    ("SP_CC", "N s/m", "formation contact damping"),
    ("SP_MUB_RB", "m", "yigit: mu_b0 R_b"),
    ("SP_B1", "s/rad", "yigit: b1 of the bit friction law"),
    ("SP_B2", "s/rad", "yigit: b2 of the bit friction law"),
    ("SP_B3", "s2/rad2", "yigit: b3 of the bit friction law"),
    ("SP_KR", "m/(N rad)", "yigit: ROP coefficient"),
    ("SP_S0", "m", "formation undulation amplitude"),
    ("SP_NB", "1", "undulation lobes"),
    ("SP_WOB_SET", "N", "surface WOB set point"),
    ("SP_KP_AD", "m/(s N)", "autodriller proportional gain"),
    ("SP_KI_AD", "m/(s2 N)", "autodriller integral gain"),
    ("SP_FEED_MAX", "m/s", "autodriller max feed speed"),
    ("SP_HL_ZERO", "N", "off-bottom hookload (the WOB meter's zero)"),
    ("SP_AG_F0", "N", "agitator mean force"),
    ("SP_AG_FA", "N", "agitator force amplitude"),
    ("SP_AG_FREQ", "Hz", "agitator frequency"),
    ("SP_BLOCK_WEIGHT", "N", "block weight, added to the reported hookload"),
    ("SP_TD_MODEL", "-", "top-drive model: TD_PRESCRIBED, TD_INDUCTION"),
    ("SP_MOTOR", "-", "mud motor: MOTOR_NONE, MOTOR_PDM (rotor DOF active)"),
    ("SP_PDM_VR", "m3", "mud motor: displacement per revolution"),
    ("SP_PDM_ETA", "1", "mud motor: efficiency"),
    ("SP_PDM_RLEAK", "Pa s/m3", "mud motor: leakage resistance"),
    ("SP_PDM_DPMAX", "Pa", "mud motor: stall pressure"),
    ("SP_PDM_JR", "kg m2", "mud motor: rotor + bit inertia"),
    ("SP_FLOW", "m3/s", "flow rate"),
    ("SP_TD_CONTROL", "-", ("top-drive control: CONTROL_NONE (open-loop V/f), CONTROL_PI, "
                            "CONTROL_SOFT_TORQUE")),
    ("SP_TD_POLE_PAIRS", "1", "top-drive motor pole pairs"),
    ("SP_TD_FBASE", "Hz", "base (rated) supply frequency"),
    ("SP_TD_TB", "N m", "breakdown torque at the motor shaft"),
    ("SP_TD_SLIP_B", "rad/s", "breakdown slip speed (mechanical, motor shaft)"),
    ("SP_TD_NG", "1", "gearbox ratio motor : quill"),
    ("SP_TD_TLIM", "N m", "torque limit at the quill (0: none)"),
    ("SP_TD_KP", "N m s/rad", "speed-loop proportional gain at the quill"),
    ("SP_TD_KI", "N m/rad", "speed-loop integral gain"),
    ("SP_TD_TAU_E", "s", "drive torque lag"),
    ("SP_TD_Z", "N m s/rad", "characteristic torsional impedance of the top pipe"),
    ("SP_TD_TF", "s", "soft_torque low-pass time constant"),
    ("SP_AG_TABLE_N", "1", "points of a replayed agitator force table (0: the sine is used)"),
    ("SP_TD_CUT", "1", "soft_torque: largest speed reduction as a fraction of the set speed"),
    ("SP_DT_A", "m", "detournay: bit radius"),
    ("SP_DT_EPS", "Pa", "detournay: intrinsic specific energy"),
    ("SP_DT_ZETA", "1", "detournay: cutting-force ratio"),
    ("SP_DT_SIGMA", "Pa", "detournay: contact stress"),
    ("SP_DT_ELL", "m", "detournay: total wear-flat length"),
    ("SP_DT_MU", "1", "detournay: contact friction coefficient"),
    ("SP_DT_GAMMA", "1", "detournay: bit geometry factor"),
    ("SP_DT_OMEGA_S", "rad/s", "detournay: sign regularisation speed"),
    ("SP_BUCKLING", "-", ("buckling contact force: BUCKLING_NONE, "
                          "BUCKLING_HELICAL_CONTACT (Mitchell)")),
    ("SP_PHASE_T0", "s", "program: start of the current set-point change (0: the start-up)"),
    ("SP_PHASE_RAMP", "s", "program: duration of the current set-point change after the "
                           "first phase (which takes SP_RAMP)"),
    ("SP_OMEGA_PREV", "rad/s", "program: quill speed set point before the current change"),
    ("SP_BLOCK_SPEED_PREV", "m/s", "program: block velocity before the current change"),
    ("SP_RAMP_SHAPE", "-", "program: shape of the set-point change: RAMP_SMOOTH, "
                           "RAMP_LINEAR (replay interpolation)"),
    ("SP_AG_PHASE", "rad", "agitator phase offset that keeps its force continuous when the "
                           "flow changes its frequency"),
])

# instantaneous values of the last step (fixed step) or evaluation (rhs)
AUX = _table("Auxiliary values", "aux[k]", "N_AUX", [
    ("A_WOB", "N", "weight on bit"),
    ("A_TOB", "N m", "torque on bit"),
    ("A_ROP", "m/s", "rate of penetration (the fixed step advances the rock face with it)"),
    ("A_HOOKLOAD", "N", "hookload as measured"),
    ("A_AG", "N", "agitator force"),
    ("A_DP", "Pa", "mud-motor differential pressure"),
    ("A_TM", "N m", "mud-motor torque"),
    ("A_CONTACT", "-", "1 when the bit touches the rock"),
    ("A_VBLK", "m/s", "block velocity"),
])

# one row fs[j, :] per wall contact (drillsim.kernels.friction)
FRICTION_STATES = _table("Friction states", "fs[j, k]", "N_FRICTION_STATES", [
    ("Q_AX", "m", "axial asperity deflection"),
    ("Q_TAN", "m", "tangential asperity deflection"),
    ("MODE_AX", "-", "STICK / SLIP (resultant coupling: the only mode)"),
    ("ARMED_AX", "-", "1 once |u| has left the stick band after breakaway"),
    ("G_AX", "1", "last slip direction, axial component (resultant) or sign"),
    ("G_TAN", "1", "last slip direction, tangential component (resultant) or sign"),
    ("MODE_TAN", "-", "STICK / SLIP of the tangential element (independent coupling only)"),
    ("ARMED_TAN", "-", "armed flag of the tangential element (independent coupling only)"),
    ("F_AX", "N", "stribeck, threshold: axial friction force of the last step"),
    ("F_TAN", "N", "stribeck, threshold: tangential friction force of the last step"),
])

# cumulative work terms, integrated in the kernels
ENERGY = _table("Energy accumulators", "E[k]", "N_E", [
    ("E_TOP_DRIVE", "J", "cumulative work of the top drive on the string",
     "energy/top_drive_work"),
    ("E_BLOCK", "J", "cumulative work of the drawworks through the drill line",
     "energy/block_work"),
    ("E_AGITATOR", "J", "cumulative work of the agitator force", "energy/agitator_work"),
    ("E_GRAVITY", "J", "cumulative work of buoyed gravity", "energy/gravity_work"),
    ("E_FRICTION", "J", "cumulative energy dissipated at the wall contacts",
     "energy/friction_dissipation"),
    ("E_DAMPING", "J", "cumulative energy dissipated in dampers", "energy/damping_dissipation"),
    ("E_BIT", "J", "cumulative work of the bit on the rock", "energy/bit_work"),
    ("E_MOTOR", "J", "cumulative mechanical work of the mud motor", "energy/motor_work"),
])

# per-sample scalars OUT[k, sample]; those under motor/ are written only with a mud
# motor, those under agitator/ only with an agitator
OUTPUTS = _table("Output channels", "OUT[k, sample]", "N_OUT", [
    ("O_WOB", "N", "weight on bit: contact force of the rock on the bit", "bit/weight_on_bit"),
    ("O_TOB", "N m", "torque on bit from the rock", "bit/torque_on_bit"),
    ("O_BIT_OMEGA", "rad/s", "bit rotary speed (rotor with a mud motor)",
     "bit/angular_velocity"),
    ("O_BIT_POS", "m", "bit axial displacement (bit/depth is the initial MD plus its change)"),
    ("O_ROP", "m/s", "rate at which the rock face advances", "bit/rate_of_penetration"),
    ("O_HOOKLOAD", "N", ("hookload as measured: drill-line force - hook weight + "
                         "rig.block_weight"), "surface/hookload"),
    ("O_SURF_TORQUE", "N m", "torque transmitted by the quill into the string",
     "surface/torque"),
    ("O_TD_OMEGA", "rad/s", "quill rotary speed", "surface/top_drive_angular_velocity"),
    ("O_BLOCK_POS", "m", "travelling-block displacement, downhole positive",
     "surface/block_position"),
    ("O_AG_FORCE", "N", "axial force of the agitator on the string, downhole positive",
     "agitator/force"),
    ("O_MOTOR_DP", "Pa", "pressure drop across the power section",
     "motor/differential_pressure"),
    ("O_MOTOR_TORQUE", "N m", "torque of the power section on the rotor", "motor/torque"),
    ("O_ROTOR_REL", "rad/s", "rotor speed relative to the housing",
     "motor/rotor_relative_speed"),
    ("O_CONTACT", "1", "1 while the bit touches the rock, 0 bouncing/off bottom",
     "bit/in_contact"),
    ("O_PENETRATION", "m", ("bit position minus the mean rock face (on bottom: about WOB / "
                            "contact stiffness)"), "bit/penetration"),
])

# per-node channels ONODE[k, sample, i]
NODE_OUTPUTS = _table("Along-string output channels", "ONODE[k, sample, i]", "N_ONODE", [
    ("ON_AXIAL_FORCE", "N", ("effective axial force at the node (mean of the springs around "
                             "it), tension positive"), "string/axial_force"),
    ("ON_TORQUE", "N m", "torque at the node (mean of the springs around it)",
     "string/torque"),
    ("ON_AXIAL_VEL", "m/s", "axial velocity, downhole positive", "string/axial_velocity"),
    ("ON_ANG_VEL", "rad/s", "rotary speed", "string/angular_velocity"),
    ("ON_NORMAL", "N", "wall normal force on the segment (soft-string, instantaneous)",
     "string/normal_force"),
    ("ON_FRICTION", "N", ("axial component of the wall friction force on the pipe, downhole "
                          "positive"), "string/friction_force"),
    ("ON_FRICTION_TORQUE", "N m", "wall friction torque on the pipe", "string/friction_torque"),
    ("ON_STUCK", "1", "1 where the wall contact is sticking", "string/stuck"),
    ("ON_BUCKLING", "-", ("buckled state from the axial force of the normal force: 0 none, "
                          "1 sinusoidal, 2 helical"), "string/buckling"),
])

# the datasets computed from the arrays above rather than copied from one of them
BIT_DEPTH = Row("O_BIT_POS", "m", "measured depth of the bit", "bit/depth")
MECHANICAL_ENERGY = Row("N_E", "J", "kinetic + elastic energy of the string, hook and rotor",
                        "energy/mechanical_energy")

TABLES = (EXTRA_STATES, NODE_PARAMETERS, SCALARS, AUX, FRICTION_STATES, ENERGY, OUTPUTS,
          NODE_OUTPUTS)
