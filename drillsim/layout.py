"""The state vector and the parameter arrays: which slice is which (STYLE.md item 7).

State `y` (float64, length 4 n + N_EXTRA), n = number of string nodes (segment bottoms):
    y[X]  = x_i       axial displacement of node i from the unstretched reference, m (downhole +)
    y[V]  = dx_i/dt   m/s
    y[TH] = theta_i   rotation, rad
    y[W]  = omega_i   angular velocity, rad/s
then the extra states, in this order, at 4 n + k:
"""

from __future__ import annotations

import numpy as np

# extra states (offset from 4 n)
X_HOOK = 0  # hook / top-drive axial position, m
V_HOOK = 1  # m/s
TH_TD = 2  # top-drive (quill) rotation, rad
W_TD = 3  # rad/s
X_BLOCK = 4  # travelling-block position set by the drawworks, m (downhole +)
X_ROCK = 5  # rock-face position in the bit's coordinate, m
FEED_INT = 6  # autodriller integral of the surface-WOB error, N s
TH_ROTOR = 7  # mud-motor rotor (and bit) rotation, rad
W_ROTOR = 8  # rad/s
TD_INT = 9  # top-drive speed-loop integral of the speed error, rad
TD_TORQUE = 10  # top-drive drive torque at the quill (lag state of pi/soft_torque), N m
TD_TLP = 11  # low-pass of the surface torque (soft_torque), N m
N_EXTRA = 12

EXTRA_NAMES = ("hook_position", "hook_velocity", "top_drive_rotation",
               "top_drive_angular_velocity", "block_position", "rock_face_position",
               "autodriller_integral", "rotor_rotation", "rotor_angular_velocity",
               "top_drive_speed_integral", "top_drive_torque", "surface_torque_lowpass")

# node parameter rows: NP[row, i]
NP_M = 0  # axial mass, kg
NP_J = 1  # rotational inertia, kg m2
NP_KA = 2  # axial spring of segment i (node i-1 to i), N/m
NP_KT = 3  # torsional spring, N m/rad
NP_CA = 4  # material damper parallel to the axial spring, N s/m
NP_CT = 5  # material damper parallel to the torsional spring, N m s/rad
NP_W = 6  # buoyed weight, N
NP_COS = 7  # cos of the mean inclination
NP_SIN = 8  # sin of the mean inclination
NP_DINC = 9  # inclination change across the segment, rad
NP_DAZI = 10  # azimuth change across the segment, rad
NP_RC = 11  # contact radius, m
NP_MUS = 12  # static friction coefficient
NP_MUK = 13  # kinetic friction coefficient
NP_CH = 14  # axial hydrodynamic damping to the hole, N s/m
NP_CV = 15  # torsional viscous damping, N m s/rad
NP_AG = 16  # 1 at the agitator node, else 0
N_NP = 17

# scalar parameters SP[k]
SP_N = 0
SP_M_HOOK = 1  # kg
SP_K_DL = 2  # drill-line stiffness, N/m
SP_C_DL = 3  # drill-line damping, N s/m
SP_GRAV = 4  # m/s2
SP_J_TD = 5  # top-drive inertia at the quill, kg m2
SP_OMEGA_SET = 6  # top-drive speed set point, rad/s
SP_RAMP = 7  # ramp time of speed and block velocity, s
SP_BLOCK_MODE = 8  # 0 hold, 1 constant velocity, 2 autodriller
SP_BLOCK_SPEED = 9  # m/s (downhole +) for mode 1
SP_V_B = 10  # stick band, m/s
SP_DELTA0 = 11  # asperity deflection at the static limit, m
SP_ZETA_A = 12  # asperity damping ratio
SP_COUPLING = 13  # 0 resultant, 1 independent
SP_NF_AVG = 14  # 1: tension = average of the springs around the node, 0: spring above
SP_BIT_MODEL = 15  # 0 off bottom (free), 1 yigit, 2 spring only (no cutting torque), 3 detournay
SP_KC = 16  # formation contact stiffness, N/m
SP_CC = 17  # formation contact damping, N s/m
SP_MUB_RB = 18  # mu_b0 R_b, m
SP_B1 = 19
SP_B2 = 20
SP_B3 = 21
SP_KR = 22  # ROP coefficient, m/(N rad)
SP_S0 = 23  # formation undulation amplitude, m
SP_NB = 24  # undulation lobes
SP_WOB_SET = 25  # surface WOB set point, N
SP_KP_AD = 26  # autodriller proportional gain, m/s per N
SP_KI_AD = 27  # autodriller integral gain, m/s per N s
SP_FEED_MAX = 28  # autodriller max feed speed, m/s
SP_HL_ZERO = 29  # off-bottom hookload (the WOB meter's zero), N
SP_AG_F0 = 30  # agitator mean force, N
SP_AG_FA = 31  # agitator force amplitude, N
SP_AG_FREQ = 32  # agitator frequency, Hz
SP_BLOCK_WEIGHT = 33  # N, added to the reported hookload
SP_TD_MODEL = 34  # 0 prescribed speed
SP_MOTOR = 35  # 1 when a mud motor drives the bit (rotor DOF active)
SP_PDM_VR = 36  # displacement per revolution, m3
SP_PDM_ETA = 37
SP_PDM_RLEAK = 38  # Pa s/m3
SP_PDM_DPMAX = 39  # Pa
SP_PDM_JR = 40  # rotor + bit inertia, kg m2
SP_FLOW = 41  # m3/s
SP_T_START = 42  # not used by kernels; reserved
SP_TD_CONTROL = 43  # 0 none (open-loop V/f), 1 pi, 2 soft_torque
SP_TD_POLE_PAIRS = 44
SP_TD_FBASE = 45  # base (rated) supply frequency, Hz
SP_TD_TB = 46  # breakdown torque at the motor shaft, N m
SP_TD_SLIP_B = 47  # breakdown slip speed, rad/s (mechanical, motor shaft)
SP_TD_NG = 48  # gearbox ratio motor : quill
SP_TD_TLIM = 49  # torque limit at the quill, N m (0: none)
SP_TD_KP = 50  # speed-loop proportional gain at the quill, N m s/rad
SP_TD_KI = 51  # speed-loop integral gain, N m/rad
SP_TD_TAU_E = 52  # drive torque lag, s
SP_TD_Z = 53  # characteristic torsional impedance of the top pipe, N m s/rad
SP_TD_TF = 54  # soft_torque low-pass time constant, s
SP_AG_TABLE_N = 55  # points of a replayed agitator force table (0: the sine is used)
SP_TD_CUT = 56  # soft_torque: largest speed reduction as a fraction of the set speed
SP_DT_A = 57  # detournay: bit radius, m
SP_DT_EPS = 58  # intrinsic specific energy, Pa
SP_DT_ZETA = 59  # cutting-force ratio
SP_DT_SIGMA = 60  # contact stress, Pa
SP_DT_ELL = 61  # total wear-flat length, m
SP_DT_MU = 62  # contact friction coefficient
SP_DT_GAMMA = 63  # bit geometry factor
SP_DT_OMEGA_S = 64  # sign regularisation speed, rad/s
N_SP = 65
# a force table of m points follows the scalars: SP[N_SP : N_SP+m] times (s),
# SP[N_SP+m : N_SP+2m] forces (N), one period, repeated

# energy accumulators E[k] (J), integrated in the kernel
E_TOP_DRIVE = 0  # work of the top drive on the string
E_BLOCK = 1  # work of the drawworks through the drill line
E_AGITATOR = 2
E_GRAVITY = 3  # work of gravity (= -delta potential energy)
E_FRICTION = 4  # dissipated at the wall contacts (incl. the asperity store)
E_DAMPING = 5  # viscous, material and drill-line dampers
E_BIT = 6  # work of WOB and TOB on the rock (dissipated)
E_MOTOR = 7  # hydraulic power into the mud motor
N_E = 8

# output channels per sample (scalars) OUT[k, sample]
O_WOB = 0
O_TOB = 1
O_BIT_OMEGA = 2
O_BIT_POS = 3  # bit axial displacement, m
O_ROP = 4
O_HOOKLOAD = 5
O_SURF_TORQUE = 6
O_TD_OMEGA = 7
O_BLOCK_POS = 8
O_AG_FORCE = 9
O_MOTOR_DP = 10  # differential pressure, Pa
O_MOTOR_TORQUE = 11
O_ROTOR_REL = 12  # rotor speed relative to the housing, rad/s
O_CONTACT = 13  # 1 when the bit touches the rock
O_PENETRATION = 14  # bit position minus the mean rock face, m (~ WOB / k_c in contact)
N_OUT = 15

# per-node output channels ONODE[k, sample, i]
ON_AXIAL_FORCE = 0
ON_TORQUE = 1
ON_AXIAL_VEL = 2
ON_ANG_VEL = 3
ON_NORMAL = 4
ON_FRICTION = 5  # axial component of the wall friction on the pipe, N
ON_FRICTION_TORQUE = 6  # friction torque on the pipe, N m
ON_STUCK = 7
N_ONODE = 8


def n_state(n: int) -> int:
    return 4 * n + N_EXTRA


def slices(n: int) -> dict[str, slice]:
    return {"x": slice(0, n), "v": slice(n, 2 * n), "theta": slice(2 * n, 3 * n),
            "omega": slice(3 * n, 4 * n)}


def empty_state(n: int) -> np.ndarray:
    return np.zeros(n_state(n))
