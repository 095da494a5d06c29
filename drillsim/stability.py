"""Time-step limit of the fixed-step integrator (drillsim.kernels.step).

The structural chains are explicit (symplectic Euler), so the step must satisfy
h < (2 / omega_max) (sqrt(1 + zeta^2) - zeta), the limit of symplectic Euler for a
damped oscillator of frequency omega_max and damping ratio zeta, where omega_max is the
highest natural frequency of the axial chain (hook on the drill line, string nodes) or
of the torsional chain (quill held at its prescribed speed). The stiff local elements
(asperity springs, bit contact, bit-torque slope, motor rotor) are implicit and do not
enter. The default step is SAFETY x the limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drillsim.modes import highest_angular_frequency

SAFETY = 0.5  # default dt as a fraction of the stability limit


@dataclass
class StepLimit:
    stable_time_step: float  # s
    omega_max_axial: float  # rad/s
    omega_max_torsional: float  # rad/s
    default_dt: float  # s

    def as_dict(self) -> dict:
        return self.__dict__.copy()


def step_limit(bundle, hook_mass: float, drill_line_stiffness: float,
               material_damping_ratio: float) -> StepLimit:
    mass = np.concatenate([[hook_mass], bundle.mass])
    k = np.concatenate([[drill_line_stiffness], bundle.k_axial])
    # masses and stiffnesses far apart (each valid alone) overflow k/m or stall LAPACK
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        try:
            w_ax = highest_angular_frequency(mass, k)
        except ValueError as exc:  # LinAlgError included
            raise ValueError(
                f"the highest axial natural frequency cannot be computed ({exc}); check "
                "rig.hook_mass, rig.drill_line_stiffness and the string's linear_mass, od, "
                "id and material (a mass too small or a stiffness too large)") from None
        try:
            w_t = highest_angular_frequency(bundle.inertia, bundle.k_torsion)
        except ValueError as exc:
            raise ValueError(
                f"the highest torsional natural frequency cannot be computed ({exc}); check "
                "the string's linear_mass, od, id and material (an inertia too small or a "
                "stiffness too large)") from None
    if not (math.isfinite(w_ax) and math.isfinite(w_t)):
        raise ValueError(
            f"the highest natural frequency is not finite (axial {w_ax:.6g} rad/s, "
            f"torsional {w_t:.6g} rad/s); check the string's masses and stiffnesses")
    # a spring damper c = 2 zeta sqrt(k m) damps the highest chain mode with at most 2 zeta
    zeta = min(2.0 * material_damping_ratio, 1.0)
    factor = math.sqrt(1.0 + zeta * zeta) - zeta
    limit = 2.0 / max(w_ax, w_t) * factor
    return StepLimit(limit, w_ax, w_t, SAFETY * limit)


def model_step_limit(model) -> StepLimit:
    plan = model.plan
    return step_limit(model.bundle, plan.rig.hook_mass, plan.rig.drill_line_stiffness,
                      plan.simulation.material_damping_ratio)


STEPS_PER_AGITATOR_PERIOD = 40  # accuracy: the default dt resolves the agitator sine


def choose_step(requested: float | None, limit: StepLimit, output_interval: float,
                force: bool = False, agitator_frequency: float = 0.0) -> tuple[float, int]:
    """(dt, steps per output sample): dt divides the output interval exactly.

    The default is SAFETY x the stability limit, and at most 1/40 of the agitator period.

    Raises ValueError when `requested` exceeds the stable limit and force is False.
    """
    if requested is not None and requested > limit.stable_time_step and not force:
        raise ValueError(
            f"simulation.integrator.dt = {requested:.3g} s is above the stable limit "
            f"{limit.stable_time_step:.3g} s of this string (highest chain frequency "
            f"{max(limit.omega_max_axial, limit.omega_max_torsional) / (2 * math.pi):.0f} Hz); "
            f"use dt <= {limit.stable_time_step:.3g} s (default {limit.default_dt:.3g} s) "
            f"or set simulation.integrator.force: true"
        )
    target = requested if requested is not None else limit.default_dt
    if requested is None and agitator_frequency > 0:
        target = min(target, 1.0 / (STEPS_PER_AGITATOR_PERIOD * agitator_frequency))
    every = max(1, int(math.ceil(output_interval / target - 1e-9)))
    return output_interval / every, every


def step_of_run(requested: float | None, limit: StepLimit, output_interval: float,
                force: bool = False, agitator_frequency: float = 0.0) -> dict:
    """The step `drillsim run` takes and why (for `drillsim validate`): the target (the
    requested dt, or SAFETY x the limit, or 1/40 of the agitator period when that is
    shorter) rounded DOWN so that a whole number of steps fills the output interval.
    Keys: run_time_step, steps_per_output_sample, time_step_target, time_step_source
    ('requested' | 'default' | 'agitator'); the step is None when the requested dt is
    above the stable limit (run refuses it)."""
    source = "requested" if requested is not None else "default"
    target = requested if requested is not None else limit.default_dt
    if requested is None and agitator_frequency > 0:
        agitator_step = 1.0 / (STEPS_PER_AGITATOR_PERIOD * agitator_frequency)
        if agitator_step < target:
            target, source = agitator_step, "agitator"
    try:
        dt, every = choose_step(requested, limit, output_interval, force=force,
                                agitator_frequency=agitator_frequency)
    except ValueError:
        dt, every = None, None
    return {"run_time_step": dt, "steps_per_output_sample": every,
            "time_step_target": target, "time_step_source": source}
