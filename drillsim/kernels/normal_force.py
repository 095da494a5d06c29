"""Wall normal force per segment from the instantaneous axial force (MODEL.md 2.1, 2.2).

Soft-string (Johancsik et al. 1984, SPE-11380-PA; Sheppard et al. 1987): the string is a
cable in continuous contact with the low or high side of the hole. In the dynamic model
the static tension is replaced by the axial force carried by the lumped springs at the
node (Sarker, Rideout & Butt 2017, Sec. 3).
"""

from __future__ import annotations

import math

from drillsim.kernels.jit import kernel


@kernel
def soft_string_normal_force(T, W, sin_inc, dinc, dazi):
    """N = sqrt((T dphi sin a)^2 + (T da - W sin a)^2), N.

    T: effective axial force, tension positive (N); W: buoyed weight of the segment (N);
    sin_inc: sine of the mean inclination; dinc = a_lower - a_upper (rad, positive in a
    build); dazi = phi_lower - phi_upper (rad). In a build under tension the curvature
    term T da and the weight term W sin a subtract (physical sign convention).
    """
    a = T * dazi * sin_inc
    b = T * dinc - W * sin_inc
    return math.sqrt(a * a + b * b)
