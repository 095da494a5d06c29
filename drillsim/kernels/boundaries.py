"""Surface boundary sources: prescribed top-drive speed, drawworks block motion, agitator.

MODEL.md 3.3 (hook on the drill-line spring to a prescribed block motion), 7.1 (agitator).
"""

from __future__ import annotations

import math

from drillsim.kernels.enums import RAMP_LINEAR
from drillsim.kernels.jit import kernel
from drillsim.layout import (
    N_SP,
    SP_AG_F0,
    SP_AG_FA,
    SP_AG_FREQ,
    SP_AG_PHASE,
    SP_AG_TABLE_N,
    SP_PHASE_RAMP,
    SP_PHASE_T0,
    SP_RAMP,
    SP_RAMP_SHAPE,
)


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
def linear_ramp(t, ramp_time):
    """0 -> 1 linearly over ramp_time: s = t / T_ramp, clipped to [0, 1]."""
    if ramp_time <= 0.0 or t >= ramp_time:
        return 1.0
    if t <= 0.0:
        return 0.0
    return t / ramp_time


@kernel
def ramped(previous, target, ramp):
    """A set point on its way from `previous` to `target` at ramp progress r (0..1):
    x(t) = x_prev + (x_set - x_prev) r."""
    return previous + (target - previous) * ramp


@kernel
def phase_ramp(t, SP):
    """Progress 0 -> 1 of the current set-point change of a program: r(t - t_0) over
    T = SP_PHASE_RAMP (SP_RAMP, the start-up ramp, in the first phase, t_0 = 0), smooth
    (3 s^2 - 2 s^3) or linear (replay). A run of one mode is its first phase: r is the
    start-up ramp."""
    t0 = SP[SP_PHASE_T0]
    # the first phase (t_0 = 0) changes over the start-up ramp
    ramp_time = SP[SP_PHASE_RAMP] if t0 > 0.0 else SP[SP_RAMP]
    if SP[SP_RAMP_SHAPE] == RAMP_LINEAR:
        return linear_ramp(t - t0, ramp_time)
    return smooth_ramp(t - t0, ramp_time)


@kernel
def agitator_force(t, f0, fa, freq, ramp_time, phase):
    """F_ag = F_0 + F_a sin(2 pi f t + phi), amplitude ramped in with the start-up ramp
    (N); phi keeps the force continuous where a program changes f."""
    return f0 + smooth_ramp(t, ramp_time) * fa * math.sin(2.0 * math.pi * freq * t + phase)


@kernel
def table_force(t, SP):
    """Periodic linear interpolation of the force table stored after the scalars (N)."""
    m = int(SP[SP_AG_TABLE_N])
    t0 = SP[N_SP]
    period = SP[N_SP + m - 1] - t0
    tau = t0 + (t - t0) % period if period > 0.0 else t0
    lo = 0
    hi = m - 1
    while hi - lo > 1:  # bisection on the sorted times
        mid = (lo + hi) // 2
        if SP[N_SP + mid] <= tau:
            lo = mid
        else:
            hi = mid
    ta = SP[N_SP + lo]
    tb = SP[N_SP + hi]
    fa = SP[N_SP + m + lo]
    fb = SP[N_SP + m + hi]
    if tb <= ta:
        return fa
    return fa + (fb - fa) * (tau - ta) / (tb - ta)


@kernel
def agitator_force_at(t, SP):
    """The agitator force of the plan at time t (N): the sine F_0 + F_a sin(2 pi f t), or
    a replayed table; its oscillating part ramped in with the start-up ramp."""
    if SP[SP_AG_TABLE_N] >= 2.0:
        # F = F_mean + ramp (F_table(t) - F_mean), F_mean stored in SP_AG_F0
        return SP[SP_AG_F0] + smooth_ramp(t, SP[SP_RAMP]) * (table_force(t, SP) - SP[SP_AG_F0])
    return agitator_force(t, SP[SP_AG_F0], SP[SP_AG_FA], SP[SP_AG_FREQ], SP[SP_RAMP],
                          SP[SP_AG_PHASE])


@kernel
def autodriller_feed(wob_error, integral, kp, ki, feed_max):
    """Block feed speed (m/s, downhole +) from a PI loop on the surface-WOB error (N).

    v = K_p e + K_i int(e), limited to +-feed_max (the drawworks' feed-rate limit).
    """
    v = kp * wob_error + ki * integral
    if v > feed_max:
        v = feed_max
    elif v < -feed_max:
        v = -feed_max
    return v


@kernel
def autodriller_integrates(wob_error, integral, kp, ki, feed_max):
    """Anti-windup: the integral only runs while the feed is inside its limits, or when
    the error drives it back inside."""
    v = kp * wob_error + ki * integral
    if v >= feed_max and wob_error > 0.0:
        return False
    if v <= -feed_max and wob_error < 0.0:
        return False
    return True
