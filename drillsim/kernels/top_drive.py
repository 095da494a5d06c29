"""Top drive: AC induction motor through a gearbox, with its drive control (MODEL.md 6).

Motor (6a): quasi-static Kloss torque-slip curve, the synchronous speed set by the VFD
frequency f_s (V/f control keeps the breakdown torque T_b and slip speed dw_b constant up
to the base frequency; above it, field weakening lowers T_b as (f_base/f_s)^2):
    w_sync = 2 pi f_s / p,   w_m = n_g w_q,   dw = w_sync - w_m
    T_m = 2 T_b / (dw/dw_b + dw_b/dw) = 2 T_b dw dw_b / (dw^2 + dw_b^2)
    T_q = n_g T_m               (torque at the quill)
Controls:
    none         open-loop V/f: f_s = p n_g W_set / (2 pi), Kloss curve (the motor's own
                 slip gives a very stiff speed source, slope ~ 2 n_g^2 T_b / dw_b)
    pi           vector drive, speed PI (6b): T_cmd = K_p e + K_i int(e), e = W_ref - w_q,
                 torque lag tau_e dT/dt = T_cmd - T, |T| <= T_max
    soft_torque  the same stiff speed loop, its reference lowered by the high-pass
                 filtered string torque over the pipe's characteristic impedance Z_c:
                 W_ref = W_set - (tau_0 - tau_lp) / Z_c, tau_lp a low-pass of tau_0.
                 The quill then looks like a matched impedance to torsional waves above
                 the filter corner and absorbs them (SoftTorque, Shell/NOV; the impedance
                 matching of Aarsnes, di Meglio & Shor 2018).
"""

from __future__ import annotations

import math

from drillsim.kernels.jit import kernel

TWO_PI = 2.0 * math.pi


@kernel
def kloss_torque(slip, t_b, slip_b):
    """(T_m, dT_m/dslip): Kloss curve, N m and N m s/rad; odd in the slip speed (rad/s)."""
    den = slip * slip + slip_b * slip_b
    # T_m = 2 T_b dw dw_b / (dw^2 + dw_b^2)
    torque = 2.0 * t_b * slip * slip_b / den
    slope = 2.0 * t_b * slip_b * (slip_b * slip_b - slip * slip) / (den * den)
    return torque, slope


@kernel
def breakdown_torque(f_s, t_b0, f_base):
    """T_b at supply frequency f_s: constant under V/f, (f_base/f_s)^2 above f_base."""
    if f_s > f_base:
        r = f_base / f_s
        return t_b0 * r * r
    return t_b0


@kernel
def induction_quill_torque(w_quill, f_s, pole_pairs, t_b0, slip_b, f_base, n_g, t_limit):
    """(T_q, dT_q/dw_q) of the open-loop V/f drive at quill speed w_q (rad/s)."""
    w_sync = TWO_PI * f_s / pole_pairs
    slip = w_sync - n_g * w_quill
    t_m, dtm = kloss_torque(slip, breakdown_torque(f_s, t_b0, f_base), slip_b)
    t_q = n_g * t_m
    # dT_q/dw_q = n_g dT_m/dslip dslip/dw_q = -n_g^2 dT_m/dslip
    slope = -n_g * n_g * dtm
    if t_limit > 0.0 and abs(t_q) > t_limit:
        return math.copysign(t_limit, t_q), 0.0
    return t_q, slope


@kernel
def steady_slip(t_load, t_b, slip_b):
    """Small root of the Kloss equation T_L = 2 T_b/(s/s_b + s_b/s), rad/s (V13).

    s = s_b (T_b/T_L - sqrt((T_b/T_L)^2 - 1)) = s_b / (T_b/T_L + sqrt((T_b/T_L)^2 - 1))
    (the second form keeps its precision at light load); NaN when T_L >= T_b: at the
    breakdown torque the slope is zero, no stable operating point.
    """
    if t_load <= 0.0:
        return 0.0
    r = t_b / t_load
    if r <= 1.0:
        return math.nan
    return slip_b / (r + math.sqrt(r * r - 1.0))


@kernel
def speed_loop_torque(error, integral, kp, ki, t_max):
    """PI torque command, saturated at +-t_max; returns (T_cmd, saturated 0/1)."""
    t_cmd = kp * error + ki * integral
    if t_max > 0.0 and abs(t_cmd) > t_max:
        return math.copysign(t_max, t_cmd), 1.0
    return t_cmd, 0.0


@kernel
def vf_supply_frequency(omega_ref, pole_pairs, n_g):
    """VFD frequency that puts the synchronous speed at the quill speed omega_ref (Hz):
    f_s = p n_g W / (2 pi)."""
    return pole_pairs * n_g * omega_ref / TWO_PI


@kernel
def drive_torque_ceiling(omega_ref, pole_pairs, n_g, t_b0, f_base, t_limit):
    """Largest quill torque of the drive at speed omega_ref (N m): n_g T_b(f_s), field
    weakened above the base frequency, capped by the torque limit when one is set."""
    t_max = n_g * breakdown_torque(vf_supply_frequency(abs(omega_ref), pole_pairs, n_g),
                                   t_b0, f_base)
    if t_limit > 0.0 and t_limit < t_max:
        return t_limit
    return t_max


@kernel
def soft_torque_cut(tau0, tau_lp, impedance, max_cut, omega_set):
    """Speed-reference reduction of the soft-torque loop (rad/s):
    (tau_0 - tau_lp) / Z_c, limited to +-max_cut x |W_set| so the quill never stalls."""
    cut = (tau0 - tau_lp) / impedance
    limit = max_cut * abs(omega_set)
    if cut > limit:
        return limit
    if cut < -limit:
        return -limit
    return cut
