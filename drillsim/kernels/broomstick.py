"""Soft-string tops over many bit depths at once: the forward model of friction tuning
(MODEL.md 8, a "broomstick" of hookload and torque against bit depth).

The segments of every depth's string are concatenated; depth k owns the segments
start[k] .. stop[k]-1 (index 0 at the top of that string). Each depth is integrated
bottom-up from its own bit force with the per-segment step of
`drillsim.kernels.torque_drag`, so a depth here gives the same numbers as
`drillsim.torque_drag.torque_drag` on that depth's bundle. Compiled with `exact_kernel`
(IEEE arithmetic, see drillsim/kernels/jit.py).
"""

from __future__ import annotations

import math

from drillsim.kernels.jit import exact_kernel
from drillsim.kernels.torque_drag import normal_integral_linear_T, segment_step


@exact_kernel
def trip_tops(W, inc, dinc, dazi, cased, start, stop, T_bit, mu_c, mu_o, sign, out):
    """Axial force at the top for pick-up (sign +1) or slack-off (sign -1), N.

    Per depth k, bottom-up over its segments start[k] .. stop[k]-1 from T = T_bit[k]:
    the exact frozen-geometry step (dT = W cos a +- mu N).

    Args: W (N, buoyed segment weight), inc, dinc, dazi (rad), cased (1 cased, 0 open),
    start, stop (int64, per depth), T_bit (N, = -WOB per depth), mu_c, mu_o (cased and
    open-hole friction coefficients), sign (+1 pick-up, -1 slack-off); out (N, per depth).
    """
    for k in range(start.shape[0]):
        T = T_bit[k]
        for i in range(stop[k] - 1, start[k] - 1, -1):
            mu = mu_c if cased[i] > 0.5 else mu_o
            # dT = W cos a + sign mu N
            T = segment_step(T, W[i], inc[i], dinc[i], dazi[i], sign * mu)
        out[k] = T


@exact_kernel
def rotating_tops(W, inc, dinc, dazi, r_c, cased, start, stop, T_bit, T_top, A_c, A_o):
    """Rotating string: top axial force (N) and the friction-torque integrals
    A = sum N r_c (N m per unit mu) over the cased and the open segments.

    dT = W cos a;  N from eq. 2.1 with T linear over the segment (closed form, as in
    drillsim.torque_drag);  M = mu_c A_c + mu_o A_o.

    Args as `trip_tops`, with r_c (m, contact radius); outputs T_top (N), A_c, A_o (N m
    per unit friction coefficient), per depth.
    """
    for k in range(start.shape[0]):
        T = T_bit[k]
        ac = 0.0
        ao = 0.0
        for i in range(stop[k] - 1, start[k] - 1, -1):
            # dT = W cos a
            T_up = T + W[i] * math.cos(inc[i])
            N = normal_integral_linear_T(T, T_up, W[i], inc[i], dinc[i], dazi[i])
            # A += N r_c, on the side of the segment's hole
            if cased[i] > 0.5:
                ac += N * r_c[i]
            else:
                ao += N * r_c[i]
            T = T_up
        T_top[k] = T
        A_c[k] = ac
        A_o[k] = ao
