"""Bit-rock interaction (MODEL.md 4).

Two families share one unilateral contact spring and damper against the rock face, so
the bit can lose contact (bit bounce) with either:

* `yigit_contact` + `linear_rop`, after Yigit & Christoforou (1998, 2000): a formation
  surface with undulation s0 sin(n_b theta_b), velocity-weakening torque on bit
  mu_b(Omega) = mu_b0 [tanh(b1 Omega) + b2 Omega / (1 + b3 Omega^2)] (shape from the
  public LAVI/COPPE-UFRJ `fun_Tbit.m`, MODEL.md LIT-6) and the rate of penetration
  ROP = K_r WOB Omega_b, so the bit drills.
* `detournay_contact` (built on `detournay_law`): the depth-of-cut model of a drag (PDC)
  bit, Detournay & Defourny (1992), in the quasi-static form used for drillstring
  dynamics by Richard, Germay & Detournay (2007) and Germay et al. (2009): cutting and
  wear-flat friction components of WOB and TOB, the depth of cut set by the weight in
  excess of what the wear flats carry.

Theory, symbols and the tests that verify each law: docs/theory/bit_rock.md.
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
def bit_friction_peak(b1, b2, b3):
    """Speed W_p (rad/s) and value of the maximum of tanh(b1 W) + b2 W / (1 + b3 W^2), W > 0.

    The hump alone peaks at 1/sqrt(b3); the rising tanh moves the peak of the sum higher
    (LIT-6: 0.542 rad/s, factor 2.543, against 0.428 rad/s for the hump). Bisection on the
    slope, which is b1 + b2 > 0 at W = 0. Returns (inf, nan) when the slope stays >= 0 up
    to 1e6 rad/s (no interior peak, e.g. b2 = 0).
    """
    lo = 0.0
    hi = 1.0 / math.sqrt(b3) if b3 > 0.0 else 1.0
    # the peak lies where the slope first turns negative (a zero slope from tanh underflow
    # at high speed is not a peak)
    while bit_friction_factor(hi, b1, b2, b3)[1] >= 0.0:
        lo = hi
        hi *= 2.0
        if hi > 1.0e6:
            return math.inf, math.nan
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if bit_friction_factor(mid, b1, b2, b3)[1] >= 0.0:
            lo = mid
        else:
            hi = mid
    w_peak = 0.5 * (lo + hi)
    return w_peak, bit_friction_factor(w_peak, b1, b2, b3)[0]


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


@kernel
def detournay_law(wob, omega_bit, a, eps, zeta, sigma, ell, mu, gamma, omega_s):
    """Depth-of-cut law of a drag bit under a given WOB (Detournay & Defourny 1992).

    Arguments (SI): wob (N), omega_bit (rad/s), a bit radius (m), eps intrinsic specific
    energy (Pa), zeta cutting-force ratio (-), sigma contact stress under the wear flats
    (Pa), ell total wear-flat length (m), mu wear-flat friction coefficient (-), gamma
    bit geometry number (-), omega_s speed of the sign regularisation (rad/s, > 0).
    Returns (TOB (N m), dTOB/dOmega at fixed WOB (N m s/rad), ROP (m/s),
    d depth of cut (m/rev), W_f wear-flat share of the WOB (N)).

    Equations (d and ROP per revolution; H, S the regularised step and sign):
        W_f* = a ell sigma                                  frictional-contact capacity
        WOB <= W_f*:  W_f = WOB,   d = 0                    (nothing is cut)
        WOB >  W_f*:  W_f = W_f*,  d = (WOB - W_f*) / (zeta a eps)
        TOB = 1/2 a^2 eps d H(Omega) + 1/2 mu gamma a W_f S(Omega)
        S(Omega) = tanh(Omega / omega_s),   H(Omega) = max(S(Omega), 0)
        ROP = d max(Omega, 0) / (2 pi)
    Assumptions: quasi-static cutting (d follows the current WOB, not the history of the
    bit motion: no regenerative delay); the wear flats are fully mobilised beyond W_f*
    (the short transitional phase of the 1992 model is omitted); a drag bit cuts only
    when it turns forward, so the cutting term is switched by H, which is zero at and
    below Omega = 0 (a bit at rest carries no cutting torque, and nothing drives it
    backwards); the friction term is odd in Omega. H is continuous; its slope jumps from
    0 to 1/omega_s at Omega = 0, harmless because the slope is only used in the
    implicit bit-node update and is >= 0 on both sides.
    """
    # W_f* = a l sigma
    wf_star = a * ell * sigma
    if wob <= wf_star:
        wf = wob
        d = 0.0
    else:
        wf = wf_star
        # d = (WOB - W_f*) / (zeta a eps)
        d = (wob - wf_star) / (zeta * a * eps)
    # S = tanh(W / w_s),  dS/dW = (1 - S^2) / w_s
    s = math.tanh(omega_bit / omega_s)
    ds = (1.0 - s * s) / omega_s
    if omega_bit > 0.0:
        hc = s
        dhc = ds
    else:
        hc = 0.0
        dhc = 0.0
    # T_c = 1/2 a^2 eps d,   T_f = 1/2 mu gamma a W_f
    t_cut = 0.5 * a * a * eps * d
    t_fric = 0.5 * mu * gamma * a * wf
    # TOB = T_c H(W) + T_f S(W)
    tob = t_cut * hc + t_fric * s
    slope = t_cut * dhc + t_fric * ds
    # ROP = d W / (2 pi) for W > 0
    rop = d * omega_bit / (2.0 * math.pi) if omega_bit > 0.0 else 0.0
    return tob, slope, rop, d, wf


@kernel
def detournay_contact(x_bit, v_bit, theta_bit, omega_bit, x_rock, rop_prev, kc, cc, a, eps,
                      zeta, sigma, ell, mu, gamma, omega_s):
    """Bit-rock forces of a drag bit at one instant: contact + `detournay_law`.

    x_bit, v_bit: axial bit position (m) and velocity (m/s), downhole +; theta_bit (rad,
    unused: the face is flat, kept so both contact kernels take the bit state alike);
    omega_bit: bit speed (rad/s); x_rock: rock-face position (m); rop_prev: rock-face
    advance speed (m/s), the ROP of the previous step; kc (N/m), cc (N s/m): contact
    spring and damper; a, eps, zeta, sigma, ell, mu, gamma, omega_s: see `detournay_law`.
    Returns (WOB (N), TOB (N m), dTOB/dOmega (N m s/rad), in_contact (0/1), ROP (m/s)).

    The WOB is the force of the unilateral contact (as in `yigit_contact`, no
    undulation); all of the depth-of-cut law then follows from that WOB. Reference:
    Detournay & Defourny (1992), Int. J. Rock Mech. Min. Sci. 29(1):13-23; Richard,
    Germay & Detournay (2007), J. Sound Vib. 305:432-456.
    """
    # penetration delta = x_b - x_f
    delta = x_bit - x_rock
    if delta <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    # WOB = k_c delta + c_c (v_b - ROP), unilateral
    wob = kc * delta + cc * (v_bit - rop_prev)
    if wob <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    tob, slope, rop, _d, _wf = detournay_law(wob, omega_bit, a, eps, zeta, sigma, ell, mu,
                                             gamma, omega_s)
    return wob, tob, slope, 1.0, rop
