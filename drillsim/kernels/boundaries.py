"""Surface boundary sources: prescribed top-drive speed, drawworks block motion, agitator.

MODEL.md 3.3 (hook on the drill-line spring to a prescribed block motion), 7.1 (agitator).
"""

from __future__ import annotations

import math

from drillsim.kernels.jit import kernel


@kernel
def smooth_ramp(t, ramp_time):
    """0 -> 1 over ramp_time with zero slope at both ends (3 s^2 - 2 s^3)."""
    if ramp_time <= 0.0 or t >= ramp_time:
        return 1.0
    if t <= 0.0:
        return 0.0
    s = t / ramp_time
    return s * s * (3.0 - 2.0 * s)


@kernel
def agitator_force(t, f0, fa, freq, ramp_time):
    """F_ag = F_0 + F_a sin(2 pi f t), amplitude ramped in with the start-up ramp (N)."""
    return f0 + smooth_ramp(t, ramp_time) * fa * math.sin(2.0 * math.pi * freq * t)


@kernel
def autodriller_feed(wob_error, integral, kp, ki, feed_max):
    """Block feed speed (m/s, downhole +) from a PI loop on the surface-WOB error (N)."""
    v = kp * wob_error + ki * integral
    if v > feed_max:
        v = feed_max
    elif v < -feed_max:
        v = -feed_max
    return v
