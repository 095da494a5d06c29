"""Plan checks that need the built model: inputs that validate field by field but
cannot run (ConfigError, exit 2).

`drillsim.model.build_model` calls them while it builds the parameters, at the point
where the values they compare are known: the agitator's drive once its flow laws are
evaluated, the operating point once every scalar is in place. Each problem names the
dotted path of the value to change; the loader adds its line.
"""

from __future__ import annotations

import math

import numpy as np

from drillsim.config.schema import WellPlan
from drillsim.errors import ConfigError, Problem
from drillsim.segments import SegmentBundle


def check_agitator_drive(index: int, frequency: float, amplitude: float,
                         flow_rate: float) -> None:
    """The frequency (Hz) and force amplitude (N) of the agitator at string.`index`,
    from its flow laws at `flow_rate` (m3/s), must be finite numbers."""
    if math.isfinite(frequency) and math.isfinite(amplitude):
        return
    raise ConfigError([Problem(
        "operation.flow_rate",
        f"the agitator (string.{index}) gets a frequency of {frequency:.6g} Hz and a "
        f"force amplitude of {amplitude:.6g} N from its flow laws at "
        f"{flow_rate:.6g} m3/s; lower the flow rate or give "
        f"string.{index}.frequency and force_amplitude")])


def check_operating_point(plan: WellPlan, bundle: SegmentBundle, SP: np.ndarray,
                          on_bottom: bool, motor: bool, induction: bool) -> None:
    """The set WOB below the hanging weight, a motor to turn the bit when sliding and
    flow to drive it, and an induction top drive strong enough for the surface speed.

    SP: the scalars of the built model (drillsim.layout), for the top drive's torque;
    induction: the top drive runs the induction motor model (not while sliding).
    """
    from drillsim.parameters.operation import surface_speed
    from drillsim.parameters.top_drive import available_quill_torque
    from drillsim.params import normal_force_bundle
    from drillsim.torque_drag import torque_drag

    op = plan.operation
    problems = []
    static = torque_drag(normal_force_bundle(plan, bundle))
    hanging = float(static.rotating_hookload)
    if on_bottom and op.wob_setpoint >= hanging:
        problems.append(Problem(
            "operation.wob_setpoint",
            f"{op.wob_setpoint / 1e3:.1f} kN is not below the string's buoyed hanging weight "
            f"{hanging / 1e3:.1f} kN (the off-bottom hookload without the block); "
            f"lower the set point"))
    if op.mode == "sliding" and not motor:
        problems.append(Problem(
            "operation.mode",
            "sliding locks the top drive, so only a mud motor can turn the bit: add a "
            "mud_motor above the bit, or drill with mode: drilling"))
    if on_bottom and motor and op.flow_rate <= 0:
        problems.append(Problem(
            "operation.flow_rate",
            "a mud motor drives the bit only with flow: give a flow rate > 0 (e.g. '400 gpm') "
            "or replace the mud_motor by a collar"))
    if induction and op.surface_rpm != 0:
        omega = surface_speed(op)
        need = float(static.off_bottom_torque)
        if on_bottom and not motor:
            # torque on bit at the set WOB, at the peak of the bit friction law
            need += op.wob_setpoint * plan.bit_rock.torque_coefficient * 2.5
        # mud damping of the whole string at the surface speed
        need += (plan.simulation.torsional_damping_per_length * float(bundle.length.sum())
                 * abs(omega))
        have = available_quill_torque(SP, omega)
        if need >= have:
            problems.append(Problem(
                "top_drive",
                f"no stable operating point at {op.surface_rpm:g} rpm: the string needs about "
                f"{need / 1e3:.1f} kN m at the quill, the induction top drive gives at most "
                f"{have / 1e3:.1f} kN m there (breakdown torque x gear ratio, field weakening "
                f"above the base frequency, torque limit); raise top_drive.rated_power, "
                f"breakdown_torque_ratio, gear_ratio or torque_limit, or lower "
                f"operation.surface_rpm"))
    if problems:
        raise ConfigError(problems)
