"""The top-drive control law, once, for both integrators (MODEL.md 6).

The plan's top drive (SP_TD_MODEL, SP_TD_CONTROL) bound to its parameters in SP; the
motor and controller physics are the plain kernels of `drillsim.kernels.top_drive`.

* prescribed: the quill speed is the set point on the start-up ramp,
  `speed_set_point`, a known function of time (its derivative
  `prescribed_quill_acceleration` for the continuous form);
* induction, control none: open-loop V/f, the Kloss torque `open_loop_torque`;
* induction, pi / soft_torque: the speed loop on the set point (for soft_torque lowered
  after the ramp by `top_drive.soft_torque_cut`, the high-passed surface torque over the
  pipe impedance) through `speed_loop_command` (torque command with the drive's
  ceiling, anti-windup flag).

The controller *states* (TD_INT, TD_TORQUE, TD_TLP) are advanced by the time scheme:
`step.top_drive_update` in discrete form (exact torque lag, implicit Kloss slope),
`rhs.quill_rates` as ODEs. Both call the pieces here, so the law cannot drift apart.
"""

from __future__ import annotations

from drillsim.kernels.boundaries import phase_ramp
from drillsim.kernels.enums import RAMP_LINEAR
from drillsim.kernels.jit import kernel
from drillsim.kernels.top_drive import (
    drive_torque_ceiling,
    induction_quill_torque,
    speed_loop_torque,
    vf_supply_frequency,
)
from drillsim.layout import (
    SP_OMEGA_PREV,
    SP_OMEGA_SET,
    SP_PHASE_RAMP,
    SP_PHASE_T0,
    SP_RAMP,
    SP_RAMP_SHAPE,
    SP_TD_FBASE,
    SP_TD_KI,
    SP_TD_KP,
    SP_TD_POLE_PAIRS,
    SP_TD_SLIP_B,
    SP_TD_TB,
)


@kernel
def speed_set_point(t, SP):
    """Quill speed set point (rad/s) on the ramp of the current phase; the prescribed
    quill turns at it. One mode: w_prev = 0, t_0 = 0, the start-up ramp."""
    ramp = phase_ramp(t, SP)
    w_prev = SP[SP_OMEGA_PREV]
    if w_prev == 0.0:
        return SP[SP_OMEGA_SET] * ramp
    # omega_set(t) = w_prev + (w_set - w_prev) r(t - t_0)
    return w_prev + (SP[SP_OMEGA_SET] - w_prev) * ramp


@kernel
def smooth_ramp_rate(t, ramp_time):
    """d/dt of `boundaries.smooth_ramp`: 6 s (1 - s) / T_ramp, s = t / T_ramp (1/s)."""
    if ramp_time <= 0.0 or t >= ramp_time or t <= 0.0:
        return 0.0
    s = t / ramp_time
    return 6.0 * s * (1.0 - s) / ramp_time


@kernel
def phase_ramp_rate(t, SP):
    """d/dt of `boundaries.phase_ramp` (1/s)."""
    t0 = SP[SP_PHASE_T0]
    tau = t - t0
    ramp_time = SP[SP_PHASE_RAMP] if t0 > 0.0 else SP[SP_RAMP]
    if SP[SP_RAMP_SHAPE] == RAMP_LINEAR:
        if ramp_time <= 0.0 or tau >= ramp_time or tau <= 0.0:
            return 0.0
        return 1.0 / ramp_time
    return smooth_ramp_rate(tau, ramp_time)


@kernel
def prescribed_quill_acceleration(t, SP):
    """d omega_td / dt of the prescribed quill speed (rad/s2)."""
    # d omega_set/dt = (w_set - w_prev) dr/dt
    return (SP[SP_OMEGA_SET] - SP[SP_OMEGA_PREV]) * phase_ramp_rate(t, SP)


@kernel
def open_loop_torque(w_quill, omega_ref, SP, n_g, t_lim):
    """(T_q (N m), dT_q/dw_q (N m s/rad)) of the V/f drive at quill speed w_quill (rad/s),
    its supply frequency putting the synchronous speed at the quill speed omega_ref.

    n_g = SP[SP_TD_NG], t_lim = SP[SP_TD_TLIM], read once by the caller for the step.
    """
    # V/f: the supply frequency puts the synchronous speed at the set quill speed
    f_s = vf_supply_frequency(omega_ref, SP[SP_TD_POLE_PAIRS], n_g)
    return induction_quill_torque(w_quill, f_s, SP[SP_TD_POLE_PAIRS], SP[SP_TD_TB],
                                  SP[SP_TD_SLIP_B], SP[SP_TD_FBASE], n_g, t_lim)


@kernel(inline=True)
def speed_loop_command(ref, w_quill, integral, SP, n_g, t_lim):
    """(e (rad/s), T_cmd (N m), saturated 0/1) of the speed PI loop: e = ref - w_q,
    T_cmd = K_p e + K_i int(e) limited by the drive's torque at ref (n_g, t_lim as in
    `open_loop_torque`)."""
    error = ref - w_quill
    t_max = drive_torque_ceiling(ref, SP[SP_TD_POLE_PAIRS], n_g, SP[SP_TD_TB], SP[SP_TD_FBASE],
                                 t_lim)
    t_cmd, saturated = speed_loop_torque(error, integral, SP[SP_TD_KP], SP[SP_TD_KI], t_max)
    return error, t_cmd, saturated
