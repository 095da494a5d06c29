"""Time-step limit of the fixed-step integrator (drillsim.kernels.step).

The structural chains are explicit (symplectic Euler), so the step must satisfy
h < (2 / omega_max) (sqrt(1 + zeta^2) - zeta), the limit of symplectic Euler for a
damped oscillator of frequency omega_max and damping ratio zeta, where omega_max is the
highest natural frequency of the axial chain (hook on the drill line, string nodes) or
of the torsional chain (quill held at its prescribed speed). The stiff local elements
(asperity springs, bit contact, bit-torque slope, motor rotor) are implicit and do not
enter. The default step is `simulation.integrator.safety` (SAFETY) x the limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drillsim.modes import highest_angular_frequency
from drillsim.parameters.string_chain import damping_scale

# default dt as a fraction of the stability limit (simulation.integrator.safety): the
# limit estimate is at most 2 % optimistic (docs/verification/lumping.md section 4), so
# the fraction is an accuracy choice: 0.8 keeps drilling statistics within the drift
# the agitator rule (STEPS_PER_AGITATOR_PERIOD) accepts, but not the stick-slip of a
# narrow threshold-law band (docs/verification/safety.md), so 0.5 stays the default
SAFETY = 0.5


@dataclass
class StepLimit:
    stable_time_step: float  # s
    omega_max_axial: float  # rad/s
    omega_max_torsional: float  # rad/s
    default_dt: float  # s

    def as_dict(self) -> dict:
        return self.__dict__.copy()


def step_limit(bundle, hook_mass: float, drill_line_stiffness: float,
               material_damping_ratio: float,
               material_damping_length: float | None = None,
               safety: float = SAFETY) -> StepLimit:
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
    # the most damped spring (simulation.material_damping_length; 1 when unset)
    scale = float(np.max(damping_scale(material_damping_length, bundle)))
    if scale != 1.0:
        # dampers scaled by L_ref / L (simulation.material_damping_length): the largest
        # scale, unclipped (above 1 the limit keeps falling, as 1 / (2 zeta))
        zeta = 2.0 * material_damping_ratio * max(scale, 1.0)
    factor = math.sqrt(1.0 + zeta * zeta) - zeta
    limit = 2.0 / max(w_ax, w_t) * factor
    return StepLimit(limit, w_ax, w_t, safety * limit)


def model_step_limit(model) -> StepLimit:
    plan = model.plan
    return step_limit(model.bundle, plan.rig.hook_mass, plan.rig.drill_line_stiffness,
                      plan.simulation.material_damping_ratio,
                      plan.simulation.material_damping_length,
                      plan.simulation.integrator.safety)


STEPS_PER_AGITATOR_PERIOD = 40  # accuracy: the default dt resolves the agitator sine


def choose_step(requested: float | None, limit: StepLimit, output_interval: float,
                force: bool = False, agitator_frequency: float = 0.0) -> tuple[float, int]:
    """(dt, steps per output sample): dt divides the output interval exactly.

    The default is safety x the stability limit, and at most 1/40 of the agitator period.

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
    requested dt, or safety x the limit, or 1/40 of the agitator period when that is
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


# --------------------------------------------------------------------------- step budget
# A plan is refused (exit 2) when the fixed-step integrator would need more steps than
# any run can take: below MIN_TIME_STEP a simulated second costs more than 10 million
# steps (hours of wall time for the shipped examples), and a sample of more than
# MAX_STEPS_PER_SAMPLE steps leaves the run without output or progress for minutes.
MIN_TIME_STEP = 1.0e-7  # s
MAX_STEPS_PER_SAMPLE = 100_000_000


def stiffest_segment(bundle) -> int:
    """Index of the segment with the highest local natural frequency, the one whose
    spring and mass set the stable step: omega_i = 2 sqrt(k_i / m_i), axial and
    torsional."""
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        # omega_i = 2 sqrt(k_i / m_i): the highest frequency of a chain of equal cells
        omega_axial = 2.0 * np.sqrt(bundle.k_axial / bundle.mass)
        omega_torsion = 2.0 * np.sqrt(bundle.k_torsion / bundle.inertia)
    omega = np.fmax(np.nan_to_num(omega_axial, nan=np.inf),
                    np.nan_to_num(omega_torsion, nan=np.inf))
    return int(np.argmax(omega))


def step_budget_problem(plan, bundle, limit: StepLimit, dt: float, every: int,
                        agitator_frequency: float = 0.0) -> tuple[str, str] | None:
    """(YAML path, message) when the fixed step `dt` (every `every` steps a sample) is
    beyond what a run can take, else None. The message names what forces the step: the
    plan's dt, the agitator frequency, or the component whose segment is stiffest (its
    length, the step it forces, and the smallest length that keeps dt >= MIN_TIME_STEP).
    """
    integ = plan.simulation.integrator
    if dt >= MIN_TIME_STEP and every <= MAX_STEPS_PER_SAMPLE:
        return None
    per_second = 1.0 / dt if dt > 0 else math.inf
    cost = (f"dt = {dt:.3g} s means {per_second:.3g} steps per simulated second and "
            f"{every:.3g} steps per output sample (limits: dt >= {MIN_TIME_STEP:g} s, "
            f"{MAX_STEPS_PER_SAMPLE:.0e} steps per sample); no run could finish")
    if dt >= MIN_TIME_STEP:  # a sample interval far longer than the step
        return ("simulation.output.interval",
                f"{cost}; use a shorter simulation.output.interval "
                f"(at most {MAX_STEPS_PER_SAMPLE * dt:.3g} s)")
    if integ.dt is not None and integ.dt <= limit.stable_time_step:
        return ("simulation.integrator.dt",
                f"{cost}; use dt >= {MIN_TIME_STEP:g} s (the stable limit of this string is "
                f"{limit.stable_time_step:.3g} s)")
    agitator_step = (1.0 / (STEPS_PER_AGITATOR_PERIOD * agitator_frequency)
                     if agitator_frequency > 0 else math.inf)
    if agitator_step < limit.default_dt and agitator_step < MIN_TIME_STEP:
        return ("string", f"{cost}: the agitator frequency {agitator_frequency:.3g} Hz needs "
                          f"{STEPS_PER_AGITATOR_PERIOD} steps per period; check its frequency "
                          "or frequency_per_flow and the flow rate")
    i = stiffest_segment(bundle)
    index = int(bundle.component_index[i])
    component = plan.string[index]
    length = float(getattr(component, "length", bundle.length[i]) or bundle.length[i])
    label = component.type + (f" '{component.name}'" if getattr(component, "name", None) else "")
    # the stable step of a uniform segment grows with its length (omega ~ c / L)
    shortest = length * MIN_TIME_STEP / dt
    return (f"string.{index}",
            f"{cost}: the {label} (string[{index}]), {length:.3g} m long, forces a stable "
            f"step of {limit.stable_time_step:.3g} s; make it at least {shortest:.3g} m long "
            "(or merge it into its neighbour), or check its linear_mass, od, id and material")


# --------------------------------------------------------------------------- implicit step
# simulation.integrator.method: implicit (drillsim.kernels.implicit_step) has no chain
# stability limit; its default step is set by accuracy (docs/verification/implicit.md):
IMPLICIT_DT_TARGET = 2.0e-3  # s: the accuracy target of the trapezoidal chains
# the asperity element over one step: h omega_a <= 0.7 keeps its breakaway and re-stick
# within a few per cent (tests/verification/test_friction_element.py, time-step robustness)
IMPLICIT_ASPERITY_LIMIT = 0.7


def asperity_step_limit(model) -> float:
    """0.7 / omega_a,max (s): omega_a = sqrt(k_a / m) of the stiffest asperity, k_a =
    mu_s N / delta0, with N estimated as the node's buoyed weight across the hole
    |W sin a| (the tension's curvature term adds to it in bends) and m the smaller of
    the node's mass and its tangential mass J / r_c^2; inf without wall friction."""
    from drillsim import layout as L

    NP, SP = model.NP, model.SP
    normal = np.abs(NP[L.NP_W] * NP[L.NP_SIN])
    # k_a = mu_s N / delta0
    k_a = NP[L.NP_MUS] * normal / SP[L.SP_DELTA0]
    mass = np.minimum(NP[L.NP_M], NP[L.NP_MT])
    # omega_a = sqrt(k_a / m)
    omega = float(np.max(np.sqrt(k_a / mass))) if len(mass) else 0.0
    return IMPLICIT_ASPERITY_LIMIT / omega if omega > 0 else math.inf


def implicit_step_of_run(requested: float | None, model, output_interval: float,
                         agitator_frequency: float = 0.0) -> dict:
    """The step of method implicit and why: the requested dt, or the smallest of the
    accuracy target IMPLICIT_DT_TARGET, the asperity limit (asperity_step_limit) and
    1/40 of the agitator period, rounded DOWN so that a whole number of steps fills the
    output interval. Keys as `step_of_run`; time_step_source is 'requested',
    'accuracy', 'friction' or 'agitator'."""
    if requested is not None:
        target, source = requested, "requested"
    else:
        target, source = IMPLICIT_DT_TARGET, "accuracy"
        friction = asperity_step_limit(model)
        if friction < target:
            target, source = friction, "friction"
        if agitator_frequency > 0:
            agitator_step = 1.0 / (STEPS_PER_AGITATOR_PERIOD * agitator_frequency)
            if agitator_step < target:
                target, source = agitator_step, "agitator"
    every = max(1, int(math.ceil(output_interval / target - 1e-9)))
    return {"run_time_step": output_interval / every, "steps_per_output_sample": every,
            "time_step_target": target, "time_step_source": source}
