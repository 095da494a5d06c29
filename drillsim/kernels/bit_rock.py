"""Bit-rock interaction (MODEL.md 4), after Yigit & Christoforou (1998, 2000).

A unilateral contact spring and damper against a formation surface with undulation
s0 sin(n_b theta_b); the bit can lose contact (bit bounce). Velocity-weakening torque on
bit mu_b(Omega) = mu_b0 [tanh(b1 Omega) + b2 Omega / (1 + b3 Omega^2)] (shape from the
public LAVI/COPPE-UFRJ `fun_Tbit.m`, MODEL.md LIT-6). The rock face advances at the rate
of penetration ROP = K_r WOB Omega_b while in contact, so the bit drills.
"""

from __future__ import annotations

import math

from drillsim.kernels.jit import kernel


@kernel
def bit_friction_factor(omega, b1, b2, b3):
    """tanh(b1 W) + b2 W / (1 + b3 W^2) and its derivative d/dW; W in rad/s."""
    th = math.tanh(b1 * omega)
    den = 1.0 + b3 * omega * omega
    value = th + b2 * omega / den
    slope = b1 * (1.0 - th * th) + b2 * (1.0 - b3 * omega * omega) / (den * den)
    return value, slope


@kernel
def yigit_contact(x_bit, v_bit, theta_bit, omega_bit, x_rock, rop, kc, cc, s0, nb, mub_rb,
                  b1, b2, b3, cutting):
    """Bit-rock forces at one instant.

    x_bit, v_bit: axial bit position (m) and velocity (m/s), downhole +; theta_bit,
    omega_bit: bit rotation (rad) and speed (rad/s); x_rock: mean rock-face position (m);
    rop: rock-face advance speed (m/s); kc (N/m), cc (N s/m): contact spring and damper;
    s0 (m), nb: undulation amplitude and lobes; mub_rb = mu_b0 R_b (m); cutting: 1 for
    the velocity-weakening cutting torque, 0 for a frictionless contact spring.
    Returns (WOB (N), TOB (N m), dTOB/dOmega (N m s/rad), in_contact (0/1)).
    """
    # x_r = x_f + s0 sin(n_b theta_b)
    x_face = x_rock + s0 * math.sin(nb * theta_bit)
    v_face = rop + s0 * nb * omega_bit * math.cos(nb * theta_bit)
    # penetration delta = x_b - x_r
    delta = x_bit - x_face
    if delta <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    # WOB = k_c delta + c_c (v_b - v_r), unilateral
    wob = kc * delta + cc * (v_bit - v_face)
    if wob <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    if cutting == 0.0:
        return wob, 0.0, 0.0, 1.0
    # TOB = WOB mu_b0 R_b [tanh(b1 W) + b2 W/(1 + b3 W^2)]
    factor, slope = bit_friction_factor(omega_bit, b1, b2, b3)
    return wob, wob * mub_rb * factor, wob * mub_rb * slope, 1.0


@kernel
def linear_rop(wob, omega_bit, kr):
    """ROP = K_r WOB Omega_b (m/s) for a cutting bit turning forward; 0 otherwise."""
    if wob <= 0.0 or omega_bit <= 0.0:
        return 0.0
    return kr * wob * omega_bit
