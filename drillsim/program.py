"""Operation programs: a sequence of phases (mode, duration, set points) in one run.

`operation.program` lists the phases; unset values carry over from the previous phase
(the first phase from the operation's own values, which it sets: the initial state and
every single-mode check read `plan.operation`). A plan without a program is a program
of one phase, and runs exactly as it always did.

At a phase boundary the run loop (drillsim.simulation) ends its chunk on the boundary
sample and `ProgramRunner.enter` rewrites the scalars SP of the kernels there; the state
carries over. Set points change from their value at the boundary to the phase's over
its `ramp_time` (drillsim.kernels.boundaries.phase_ramp):

    x(t) = x_prev + (x_set - x_prev) r(t - t_0),   r: 0 -> 1 over T_ramp

for the quill speed (kernels.drive_law.speed_set_point) and the block velocity
(kernels.assembly.block_velocity). Transitions behave as on a rig:

* into drilling or sliding the autodriller takes the block (from a zero integral): off
  bottom its error is the whole WOB set point, so it lowers the block at its feed
  limit (operation.autodriller.max_feed_rate) until the bit tags bottom, then holds
  the WOB;
* into pick-up or slack-off the block velocity ramps from the block's last velocity to
  the trip speed (off bottom for a pick-up);
* sliding holds the quill: the top drive becomes the prescribed quill, its speed ramped
  from the quill's actual speed to zero; back to rotary, the induction drive starts
  from the quill's speed and the torque it carries;
* the flow rate, the WOB set point, the top-drive control and the agitator (whose
  frequency and amplitude follow the flow) change at the boundary; with flow at zero
  the mud motor has no pressure to drive it and the agitator stops. The agitator's
  phase is kept continuous.

Boundaries fall on output samples: each phase end is rounded to the nearest multiple
of simulation.output.interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drillsim import layout as L
from drillsim.config.schema import MODES, PHASE_SET_POINTS, Operation, WellPlan
from drillsim.config.yamlpos import PositionMap
from drillsim.errors import ConfigError, Problem
from drillsim.kernels.enums import (
    BIT_MODELS,
    BLOCK_AUTODRILLER,
    BLOCK_HOLD,
    BLOCK_VELOCITY,
    RAMP_LINEAR,
    RAMP_SMOOTH,
    TD_CONTROLS,
    TD_MODELS,
    TD_PRESCRIBED,
)
from drillsim.parameters.agitator import agitator_parameters
from drillsim.parameters.bit_rock import bit_rock_parameters
from drillsim.parameters.operation import block_speed, surface_speed

ON_BOTTOM_MODES = ("drilling", "sliding")

# the per-phase scalars a boundary rewrites (the ramp bookkeeping is set apart)
PHASE_SCALARS = (L.SP_TD_MODEL, L.SP_TD_CONTROL, L.SP_OMEGA_SET, L.SP_BLOCK_MODE,
                 L.SP_BLOCK_SPEED, L.SP_WOB_SET, L.SP_FLOW, L.SP_PHASE_RAMP, L.SP_AG_FA,
                 L.SP_AG_FREQ, L.SP_RAMP_SHAPE)


# --------------------------------------------------------------------------- input checks
def program_problems(data: dict, positions: PositionMap | None = None) -> list[Problem]:
    """What the schema alone cannot say about `operation.mode`, `program` and `replay`
    (raw mapping, as loaded): each problem with its path and line."""
    op = data.get("operation") if isinstance(data, dict) else None
    if not isinstance(op, dict):
        return []
    problems: list[Problem] = []

    def add(path: str, message: str) -> None:
        found = positions.locate(path) if positions is not None else None
        problems.append(Problem(path, message, *(found or (None, None))))

    program = op.get("program")
    mode = op.get("mode")
    if program is None:
        if mode is None:
            add("operation.mode", "missing required field 'mode'")
        return problems
    if mode is not None:
        add("operation.mode", "give operation.mode or operation.program, not both: each phase "
                              "of a program has its own mode (move this one to the first phase)")
    if op.get("replay") is not None:
        add("operation.replay", "give operation.program or operation.replay, not both")
    if isinstance(program, list) and program and isinstance(program[0], dict) \
            and program[0].get("mode") is None and mode is None:
        add("operation.program.0.mode", "the first phase needs a mode: one of "
                                        + ", ".join(MODES))
    seen: dict[str, int] = {}
    for index, phase in enumerate(program if isinstance(program, list) else []):
        name = phase.get("name") if isinstance(phase, dict) else None
        if isinstance(name, str):
            if name in seen:
                add(f"operation.program.{index}.name",
                    f"phase name {name!r} is also the name of operation.program.{seen[name]}; "
                    "names select phases (drillsim summary --phase NAME): make them unique")
            seen.setdefault(name, index)
    return problems


# --------------------------------------------------------------------------- the phases
@dataclass(frozen=True)
class ProgramPhase:
    """One phase with every value resolved (carried over where the plan leaves it)."""

    number: int  # from 1
    name: str  # the plan's name, or the mode
    operation: Operation  # the phase's mode and set points
    control: str  # top_drive.control during the phase
    start: float  # s
    end: float  # s, as planned (the run rounds it to a sample)
    # a replayed interval: the block's velocity (m/s, downhole +) and linear set points
    block_velocity: float | None = None
    linear: bool = False

    @property
    def on_bottom(self) -> bool:
        return self.operation.mode in ON_BOTTOM_MODES

    def as_dict(self) -> dict:
        op = self.operation
        return {"number": self.number, "name": self.name, "mode": op.mode,
                "start": self.start, "end": self.end, "surface_rpm": op.surface_rpm,
                "wob_setpoint": op.wob_setpoint, "flow_rate": op.flow_rate,
                "trip_speed": op.trip_speed, "ramp_time": op.ramp_time,
                "control": self.control, "block_velocity": self.block_velocity}


def has_program(plan: WellPlan) -> bool:
    return plan.operation.program is not None


def program_phases(plan: WellPlan, duration: float | None = None) -> list[ProgramPhase]:
    """The phases of the plan in order; a plan without a program is one phase of
    `duration` (default simulation.duration)."""
    op = plan.operation
    control = plan.top_drive.control
    if op.program is None:
        end = float(duration if duration is not None else plan.simulation.duration)
        return [ProgramPhase(1, op.mode, op, control, 0.0, end)]
    phases = []
    current = op
    start = 0.0
    for index, phase in enumerate(op.program):
        update = {key: getattr(phase, key) for key in PHASE_SET_POINTS
                  if getattr(phase, key) is not None}
        if phase.mode is not None:
            update["mode"] = phase.mode
        current = current.model_copy(update=update)
        control = phase.control or control
        end = start + phase.duration
        phases.append(ProgramPhase(index + 1, phase.name or current.mode, current, control,
                                   start, end))
        start = end
    return phases


def program_duration(plan: WellPlan, phases: list[ProgramPhase]) -> float:
    """Simulated time of a program or replay: the phases' total, unless
    simulation.duration is given (then the run ends there: the last phase is held on,
    or the program is cut short)."""
    if "duration" in plan.simulation.model_fields_set:
        return float(plan.simulation.duration)
    return float(phases[-1].end)


def phase_plan(plan: WellPlan, phase: ProgramPhase) -> WellPlan:
    """The plan as if it were the one mode of `phase`."""
    top_drive = plan.top_drive.model_copy(update={"control": phase.control})
    return plan.model_copy(update={"operation": phase.operation, "top_drive": top_drive})


def check_phases(plan: WellPlan, phases: list[ProgramPhase]) -> None:
    """The single-mode checks that a later phase can break (the first phase is checked
    by build_model as the operation). ConfigError with the phase's path."""
    motor = any(c.type == "mud_motor" for c in plan.string)
    problems = []
    for phase in phases[1:]:
        if phase.operation.mode == "sliding" and not motor:
            problems.append(Problem(
                f"operation.program.{phase.number - 1}.mode",
                "sliding needs a mud motor to turn the bit: add a mud_motor above the bit, "
                "or drill with mode: drilling"))
    if problems:
        raise ConfigError(problems)


# --------------------------------------------------------------------------- kernel scalars
def _block_mode(mode: str) -> float:
    if mode in ("pick_up", "slack_off"):
        return BLOCK_VELOCITY
    if mode in ON_BOTTOM_MODES:
        return BLOCK_AUTODRILLER
    return BLOCK_HOLD


def phase_scalars(plan: WellPlan, bundle, phase: ProgramPhase) -> dict[int, float]:
    """The values of PHASE_SCALARS in `phase` (SI; drillsim.parameters' conversions)."""
    op = phase.operation
    sliding = op.mode == "sliding"
    values = {
        # sliding: the top drive holds the string still (prescribed zero speed)
        L.SP_TD_MODEL: TD_PRESCRIBED if sliding else TD_MODELS[plan.top_drive.model],
        L.SP_TD_CONTROL: TD_CONTROLS[phase.control],
        L.SP_OMEGA_SET: 0.0 if sliding else surface_speed(op),
        L.SP_BLOCK_MODE: _block_mode(op.mode),
        L.SP_BLOCK_SPEED: block_speed(op),
        L.SP_WOB_SET: op.wob_setpoint,
        L.SP_FLOW: op.flow_rate,
        L.SP_PHASE_RAMP: op.ramp_time,
        L.SP_RAMP_SHAPE: RAMP_LINEAR if phase.linear else RAMP_SMOOTH,
    }
    if phase.block_velocity is not None:  # a replayed block
        values[L.SP_BLOCK_MODE] = BLOCK_VELOCITY
        values[L.SP_BLOCK_SPEED] = phase.block_velocity
    # the agitator's frequency and amplitude follow the flow (its own laws)
    SP = np.zeros(L.N_SP)
    NP = np.zeros((L.N_NP, bundle.n))
    node, _ = agitator_parameters(phase_plan(plan, phase), bundle, NP, SP)
    values[L.SP_AG_FA] = float(SP[L.SP_AG_FA]) if node >= 0 else 0.0
    values[L.SP_AG_FREQ] = float(SP[L.SP_AG_FREQ]) if node >= 0 else 0.0
    return values


def highest_agitator_frequency(plan: WellPlan, bundle, phases: list[ProgramPhase]) -> float:
    """The highest agitator frequency of the phases (Hz; the flow sets it, 0 without an
    agitator): the default step resolves the agitator of the fastest phase."""
    return max(phase_scalars(plan, bundle, phase)[L.SP_AG_FREQ] for phase in phases)


def prepare_program(model, plan: WellPlan, phases: list[ProgramPhase]) -> None:
    """Adjust a model built from the first phase for the phases that follow: a program
    that reaches bottom (and a replay, whose block may take it there) keeps the plan's
    bit-rock model throughout, the rock face at the hole depth below a bit that starts
    off bottom; the model keeps the highest agitator frequency of the phases, for the
    default step."""
    model.program_agitator_frequency = highest_agitator_frequency(plan, model.bundle, phases)
    reaches_bottom = any(p.on_bottom or p.block_velocity is not None for p in phases)
    if not reaches_bottom or phases[0].on_bottom:
        return
    bundle = model.bundle
    bit_rock_parameters(plan, bundle, model.SP, BIT_MODELS[plan.bit_rock.model])
    n = model.n
    # the rock face (bit coordinate) lies (hole depth - bit depth) below the bit
    model.y0[4 * n + L.X_ROCK] = model.y0[n - 1] + (bundle.hole_depth - bundle.bit_depth)
    model.bit_model = plan.bit_rock.model


# --------------------------------------------------------------------------- the run
class ProgramRunner:
    """Phase boundaries in samples and the scalar rewrites at each boundary."""

    def __init__(self, model, phases: list[ProgramPhase], interval: float, n_total: int,
                 recorded: dict | None = None, offset: int = 0):
        self.model = model
        self.recorded = recorded or {}  # /field/<name> -> (time, values) of a replay
        self.phases = phases
        self.interval = interval
        # samples before the program starts: those of the run it continues
        # (--initial-state); the phases' times are relative to the program's start
        self.offset = int(offset)
        ends = [int(round(p.end / interval)) for p in phases]
        ends[-1] = max(ends[-1], n_total)  # the last phase lasts to the end of the run
        self.ends = ends  # sample number at which each phase ends
        self.current = 0
        self.scalars = [phase_scalars(model.plan, model.bundle, p) for p in phases]

    def describe(self) -> list[dict]:
        """The phases as run (start and end on samples), for the HDF5 file."""
        out = []
        for k, phase in enumerate(self.phases):
            entry = phase.as_dict()
            entry["start"] = (self.offset + (self.ends[k - 1] if k else 0)) * self.interval
            entry["end"] = (self.offset + self.ends[k]) * self.interval
            out.append(entry)
        return out

    def series(self) -> tuple:
        """The per-sample series the writer adds (drillsim.output.RunWriter)."""
        return tuple(SET_POINT_CHANNELS) + tuple(
            (name, FIELD_UNITS[name], f"recorded {name[6:].replace('_', ' ')}, interpolated "
             "to the samples (operation.replay)", "f8") for name in self.recorded)

    def channels(self, sample_numbers: np.ndarray) -> dict:
        """Their values at these samples, all in the current phase."""
        out = set_point_channels(self, sample_numbers)
        t = (sample_numbers - self.offset) * self.interval  # a replay's log time
        for name, (times, values) in self.recorded.items():
            out[name] = np.interp(t, times, values, left=np.nan, right=np.nan)
        return out

    def samples_left(self, done: int) -> int:
        """Samples from `done` to the end of the current phase."""
        return max(self.ends[self.current] - done, 0)

    def phase_index(self, sample_numbers: np.ndarray) -> np.ndarray:
        """Phase (from 1) of each sample number (sample s is at t = s * interval; a
        boundary sample belongs to the phase it ends)."""
        ends = np.asarray(self.ends[:-1])
        return (np.searchsorted(ends, sample_numbers - self.offset, side="left")
                + 1).astype(np.int32)

    def advance_if_due(self, done: int, solver, surface_torque: float) -> bool:
        """Enter the next phase when `done` samples end the current one."""
        if self.current + 1 >= len(self.phases) or done < self.ends[self.current]:
            return False
        self.current += 1
        self.enter(self.current, solver, (self.offset + done) * self.interval, surface_torque)
        return True

    def continue_from(self, solver) -> None:
        """A program that continues another run (--initial-state): its first phase starts
        at the restored time and ramps its set points from the restored state, the quill
        speed and the drawworks' block velocity, over its ramp_time (as a phase that
        follows another does)."""
        SP = self.model.SP
        y = solver.y
        b = 4 * self.model.n
        SP[L.SP_PHASE_T0] = self.offset * self.interval
        SP[L.SP_OMEGA_PREV] = float(y[b + L.W_TD])
        velocity = SP[L.SP_BLOCK_MODE] == BLOCK_VELOCITY
        SP[L.SP_BLOCK_SPEED_PREV] = float(solver.aux[L.A_VBLK]) if velocity else 0.0

    def enter(self, k: int, solver, t_b: float, surface_torque: float) -> None:
        """Rewrite SP for phase k at time t_b; the state carries over (solver.y, aux)."""
        from drillsim.kernels.drive_law import speed_set_point

        SP = self.model.SP
        new = self.scalars[k]
        if all(SP[i] == v for i, v in new.items()):
            return  # nothing changes: the run goes on as one phase
        y = solver.y
        b = 4 * self.model.n
        was_prescribed = SP[L.SP_TD_MODEL] == TD_PRESCRIBED
        now_prescribed = new[L.SP_TD_MODEL] == TD_PRESCRIBED
        # the quill speed the change starts from
        if was_prescribed != now_prescribed:
            w_prev = float(y[b + L.W_TD])  # the quill's own speed
        elif SP[L.SP_OMEGA_SET] == new[L.SP_OMEGA_SET] and \
                float(speed_set_point(t_b, SP)) == SP[L.SP_OMEGA_SET]:
            w_prev = float(SP[L.SP_OMEGA_SET])  # no change: no ramp
        else:
            w_prev = float(speed_set_point(t_b, SP))
        if was_prescribed != now_prescribed:
            # the quill's inertia enters (or leaves) the mechanical energy with the
            # induction drive: the drive's work spins it up (or brakes it), 1/2 J w^2
            e_quill = 0.5 * SP[L.SP_J_TD] * y[b + L.W_TD] ** 2
            solver.E[L.E_TOP_DRIVE] += e_quill if was_prescribed else -e_quill
        if was_prescribed and not now_prescribed:
            # the drive takes over the torque the quill carries, its loop from rest
            y[b + L.TD_TORQUE] = surface_torque
            y[b + L.TD_TLP] = surface_torque
            y[b + L.TD_INT] = 0.0
        # the block velocity the change starts from: the drawworks' last (a replayed
        # block steps to the mean velocity of its interval)
        v_prev = float(solver.aux[L.A_VBLK]) if new[L.SP_BLOCK_MODE] == BLOCK_VELOCITY else 0.0
        if self.phases[k].block_velocity is not None:
            v_prev = new[L.SP_BLOCK_SPEED]
        if new[L.SP_BLOCK_MODE] == BLOCK_AUTODRILLER and SP[L.SP_BLOCK_MODE] != BLOCK_AUTODRILLER:
            y[b + L.FEED_INT] = 0.0
        # phi' = phi + 2 pi (f_old - f_new) t_b keeps sin(2 pi f t + phi) continuous
        SP[L.SP_AG_PHASE] += 2.0 * math.pi * (SP[L.SP_AG_FREQ] - new[L.SP_AG_FREQ]) * t_b
        for index, value in new.items():
            SP[index] = value
        SP[L.SP_PHASE_T0] = t_b
        SP[L.SP_OMEGA_PREV] = w_prev
        SP[L.SP_BLOCK_SPEED_PREV] = v_prev


def set_point_channels(runner: ProgramRunner, sample_numbers: np.ndarray) -> dict:
    """The active set points at the given samples, SI: quill speed (rad/s), block
    velocity of the drawworks' set point (m/s, downhole +), WOB set point (N), flow
    (m3/s), and the phase. Ramps as the kernels take them (smooth or linear)."""
    from drillsim.kernels.boundaries import phase_ramp

    SP = runner.model.SP
    t = sample_numbers * runner.interval
    r = np.array([phase_ramp(float(ti), SP) for ti in t]) if t.size else np.zeros(0)
    w_prev = SP[L.SP_OMEGA_PREV]
    v_prev = SP[L.SP_BLOCK_SPEED_PREV]
    velocity = SP[L.SP_BLOCK_MODE] == BLOCK_VELOCITY
    return {
        "operation/phase": runner.phase_index(sample_numbers),
        "operation/top_drive_speed_setpoint": w_prev + (SP[L.SP_OMEGA_SET] - w_prev) * r,
        "operation/block_speed_setpoint": (v_prev + (SP[L.SP_BLOCK_SPEED] - v_prev) * r
                                           if velocity else np.full(t.size, np.nan)),
        "operation/wob_setpoint": np.full(t.size, SP[L.SP_WOB_SET]),
        "operation/flow_rate": np.full(t.size, SP[L.SP_FLOW]),
    }


FIELD_UNITS = {"field/hookload": "N", "field/surface_torque": "N m"}

SET_POINT_CHANNELS = [
    ("operation/phase", "1", "phase of the program (from 1) of each sample", "i4"),
    ("operation/top_drive_speed_setpoint", "rad/s", "quill speed set point on its ramp "
     "(0 while sliding: the quill is held)", "f8"),
    ("operation/block_speed_setpoint", "m/s", "block velocity set point of a trip or a "
     "replayed block, downhole positive (NaN while the autodriller or the brake holds "
     "the block)", "f8"),
    ("operation/wob_setpoint", "N", "surface WOB set point of the autodriller", "f8"),
    ("operation/flow_rate", "m3/s", "flow rate", "f8"),
]

