"""Model + solver + output stream: one simulation run (STYLE.md item 1, middle layer).

The run is chunked: the jitted solver advances a chunk of output samples, Python
writes them to HDF5, reports progress and checks for interruption. Memory does not
grow with the duration. SIGINT/SIGTERM, a non-finite state or an I/O failure close
the file readable with complete = false.
"""

from __future__ import annotations

import json
import math
import signal
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Self

import numpy as np

from drillsim import layout as L
from drillsim.continuation import check_match, fresh_references, read_state
from drillsim.continuation import identity as state_identity
from drillsim.errors import (
    ConfigError,
    DrillsimError,
    OutputError,
    Problem,
    SimulationInterrupted,
    SolverError,
)
from drillsim.model import Model, build_model
from drillsim.output import RunWriter, check_writable
from drillsim.output import string_every as output_string_every
from drillsim.output_guard import WriterLock
from drillsim.params import build_bundle
from drillsim.plausibility import warn_absurd
from drillsim.program import (
    ProgramRunner,
    check_phases,
    phase_plan,
    prepare_program,
    program_duration,
    program_phases,
)
from drillsim.solvers.fixed import Chunk, FixedStepSolver
from drillsim.stability import choose_step, model_step_limit, step_budget_problem
from drillsim.trajectory import trajectory_from_config

CHUNK_WALL_TARGET = 0.25  # s of wall time per chunk (progress and interrupt latency)


@dataclass
class RunResult:
    path: Path
    complete: bool
    simulated_time: float
    wall_time: float
    dt: float
    n_nodes: int
    energy: dict = field(default_factory=dict)

    @property
    def realtime_factor(self) -> float:
        return self.simulated_time / self.wall_time if self.wall_time > 0 else math.inf


class _StopSignals:
    """SIGINT/SIGTERM during a run. A signal only sets `signum`: the set-up checks it
    between its steps and the run loop between chunks, so an HDF5 write is never cut in
    half and no exception is raised inside library code, where it may be swallowed (a
    weakref or an llvmlite callback) or break numba's compiler. Only a second signal
    during the set-up (before `armed`; JIT compilation may take a while) raises
    KeyboardInterrupt at once."""

    def __init__(self):
        self.signum: int | None = None
        self.armed = False
        self._old: dict = {}
        # 1-element int arrays the kernels read while they run (FixedStepSolver.stop_flag)
        self.flags: list[np.ndarray] = []

    def _handler(self, signum, frame):
        again = self.signum is not None
        self.signum = signum
        for flag in self.flags:
            flag[0] = 1
        if again and not self.armed:
            raise KeyboardInterrupt

    def check(self) -> None:
        """A set-up checkpoint: stop if a signal came."""
        if self.signum is not None:
            raise KeyboardInterrupt

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name if self.signum is not None else ""

    def __enter__(self) -> Self:
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[sig] = signal.signal(sig, self._handler)
            except ValueError:  # not in the main thread
                pass
        return self

    def __exit__(self, *exc) -> None:
        for sig, handler in self._old.items():
            signal.signal(sig, handler)


def run_phases_of(loaded) -> tuple[list, dict] | None:
    """(phases, recordings) of a plan with an operation program or a replay
    (drillsim.program, drillsim.replay); None for one mode. Reading a replay log may
    raise FieldDataError (exit code 2)."""
    plan = loaded.plan
    if plan.operation.program is not None:
        return program_phases(plan), {}
    if plan.operation.replay is not None:
        from drillsim.replay import read_replay, recorded_channels, replay_phases

        log = read_replay(plan, loaded.base_dir)
        return replay_phases(plan, log), recorded_channels(log)
    return None


def prepare(loaded) -> Model:
    """Trajectory, bundle and kernel arrays of a loaded plan."""
    plan = loaded.plan
    try:
        trajectory = trajectory_from_config(plan.trajectory, loaded.base_dir)
        bundle = build_bundle(plan, trajectory)
        found = run_phases_of(loaded)
        if found is not None:  # a program or a replay: built as its first phase
            phases = found[0]
            model = build_model(phase_plan(plan, phases[0]), trajectory, bundle,
                                base_dir=loaded.base_dir)
            check_phases(plan, phases)
            prepare_program(model, plan, phases)
            return model
        return build_model(plan, trajectory, bundle, base_dir=loaded.base_dir)
    except ConfigError as exc:
        raise loaded.annotate(exc) from None
    except ValueError as exc:
        raise ConfigError([Problem("", str(exc))], str(loaded.path)) from None


def make_solver(model: Model):
    plan = model.plan
    integ = plan.simulation.integrator
    try:
        limit = model_step_limit(model)
    except ValueError as exc:  # a string whose modes cannot be computed
        raise ConfigError([Problem("string", str(exc))]) from None
    interval = plan.simulation.output.interval
    if integ.method == "lsoda":
        from drillsim.solvers.lsoda import LsodaSolver

        return LsodaSolver(model, interval, rtol=integ.rtol, atol=integ.atol,
                           smoothing_speed=integ.smoothing_speed), limit
    if integ.method == "implicit":
        from drillsim.solvers.implicit import make_implicit_solver

        return make_implicit_solver(model, interval), limit
    try:
        agitator_hz = model.agitator_frequency
        dt, every = choose_step(integ.dt, limit, interval, force=integ.force,
                                agitator_frequency=agitator_hz)
    except ValueError as exc:
        raise ConfigError([Problem("simulation.integrator.dt", str(exc))]) from None
    # a step count no run could take (a component of micrometres): refused, exit code 2
    refused = step_budget_problem(plan, model.bundle, limit, dt, every, agitator_hz)
    if refused is not None:
        raise ConfigError([Problem(*refused)]) from None
    return FixedStepSolver(model, dt, every), limit


def energy_audit(energy_row: np.ndarray, mech0: float) -> dict:
    """Energy balance (MODEL.md V14) from the cumulative work terms at one sample.

    residual = delta(KE + U) - (W_td + W_block + W_ag + W_grav + W_motor
                                - D_friction - D_damping - W_bit)
    """
    e = np.asarray(energy_row, dtype=float)
    with np.errstate(invalid="ignore", over="ignore"):  # a failed run: inf/nan, no warning
        inputs = e[L.E_TOP_DRIVE] + e[L.E_BLOCK] + e[L.E_AGITATOR] + e[L.E_GRAVITY] + e[L.E_MOTOR]
        losses = e[L.E_FRICTION] + e[L.E_DAMPING] + e[L.E_BIT]
        delta = e[L.N_E] - mech0
        residual = delta - (inputs - losses)
        scale = sum(abs(e[k]) for k in (L.E_TOP_DRIVE, L.E_BLOCK, L.E_AGITATOR, L.E_GRAVITY,
                                        L.E_MOTOR))
        return {
            "input_work": float(scale),
            "dissipated": float(losses),
            "mechanical_energy_change": float(delta),
            "residual": float(residual),
            "relative_residual": float(abs(residual) / scale) if scale > 0 else 0.0,
        }


def run(loaded, output: Path, overwrite: bool = False,
        progress: Callable[[float, float], None] | None = None,
        duration: float | None = None, chunk_wall_target: float | None = None,
        initial_state: Path | str | None = None) -> RunResult:
    """Simulate the loaded plan and stream the histories to `output` (HDF5).

    `chunk_wall_target`: s of wall time per output chunk (default CHUNK_WALL_TARGET);
    math.inf gives the longest chunks, for runs that report no progress. The results do
    not depend on it (time comes from the global step count).
    `initial_state`: a run file of the same string and discretisation to continue from
    its last sample, for `duration` more seconds (drillsim.continuation); InitialStateError
    (exit 2) when it cannot."""
    output = Path(output)
    if initial_state is not None and Path(initial_state).resolve() == output.resolve():
        raise OutputError(f"{output} is the initial state it would continue; write the "
                          f"continuation to another file")
    # one writer per output file for the whole run: a second run is refused (exit 2)
    with WriterLock(output):
        return _run_locked(loaded, output, overwrite, progress, duration, chunk_wall_target,
                           initial_state)


def _run_locked(loaded, output: Path, overwrite: bool, progress, duration,
                chunk_wall_target, initial_state) -> RunResult:
    try:
        check_writable(output, overwrite)
    except FileExistsError as exc:
        raise OutputError(str(exc)) from None
    except OSError as exc:
        raise OutputError(f"cannot write {output}: {exc}") from None
    with _StopSignals() as stop:
        try:
            target = CHUNK_WALL_TARGET if chunk_wall_target is None else chunk_wall_target
            return _run(loaded, output, progress, duration, stop, target, initial_state)
        except (KeyboardInterrupt, Exception) as exc:
            # a failure after a signal during the set-up (e.g. numba's compiler, whose
            # callback swallowed the KeyboardInterrupt of a second signal) is the interrupt
            if stop.signum is None or stop.armed or isinstance(exc, DrillsimError):
                raise
            raise SimulationInterrupted(f"interrupted ({stop.name}) before the simulation "
                                        f"started; {output} not written") from None


def _run(loaded, output: Path, progress, duration, stop: _StopSignals,
         chunk_wall_target: float, initial_state=None) -> RunResult:
    # the state to continue from, read before the model is built: a bad file fails at once
    saved = read_state(initial_state) if initial_state is not None else None
    try:
        model = prepare(loaded)
    except ValueError as exc:  # as drillsim.api: a plan the builders reject
        raise ConfigError([Problem("", str(exc))], str(loaded.path)) from None
    warn_absurd(model.bundle)  # mud denser than steel: warned, not refused
    stop.check()
    try:
        solver, limit = make_solver(model)
    except ConfigError as exc:
        raise loaded.annotate(exc) from None
    identity = state_identity(model, solver)
    if saved is not None:
        check_match(saved, identity)
        solver.restore(saved.carried)
    if hasattr(solver, "stop_flag"):  # the fixed-step loop stops inside a chunk too
        stop.flags.append(solver.stop_flag)
    plan = model.plan
    found = run_phases_of(loaded)
    program = found is not None
    if program and solver.name == "lsoda":
        raise loaded.annotate(ConfigError([Problem(
            "simulation.integrator.method", "an operation program runs with the fixed-step "
            "or the implicit integrator (method: fixed or implicit); lsoda cannot take its "
            "set-point changes yet")]))
    if duration is None:
        duration = program_duration(loaded.plan, found[0]) if program else plan.simulation.duration
    duration = float(duration)
    interval = solver.sample_interval
    n_total = int(round(duration / interval))
    # a continued program starts at the restored time, its first phase ramping from
    # the restored state (ProgramRunner.continue_from)
    runner = (ProgramRunner(model, found[0], interval, n_total, recorded=found[1],
                            offset=solver.samples_done if saved is not None else 0)
              if program else None)
    if runner is not None and saved is not None:
        runner.continue_from(solver)
    settings = {
        "method": solver.name,
        "dt": getattr(solver, "dt", None),
        "output_interval": interval,
        "stable_time_step": limit.stable_time_step,
        "rtol": plan.simulation.integrator.rtol if solver.name == "lsoda" else None,
        "atol": plan.simulation.integrator.atol if solver.name == "lsoda" else None,
        "friction_coupling": plan.simulation.friction_coupling,
    }
    # the along-string histories every `string_every` samples (output.string_every)
    string_every = output_string_every(interval, plan.simulation.output.string_interval)
    settings["string_output_interval"] = string_every * interval
    settings["precision"] = plan.simulation.output.precision
    resolved = model.resolved_parameters()
    resolved["integrator"] = settings
    resolved["static_torque_drag"] = static_torque_drag(model)
    if runner is not None:
        resolved["program"] = runner.describe()
    # the first calls compile the kernels (seconds, more on a cold cache): done before the
    # output file exists, so that a signal meanwhile ends the run without leaving a file
    stop.check()
    first = solver.initial_sample()
    solver.run_chunk(0)
    stop.check()
    stop.armed = True  # from here on: stop between chunks, the file kept, incomplete
    try:
        writer = RunWriter.create(output, model.bundle.md_node, loaded.text, resolved, settings,
                                  motor=model.motor, agitator=model.agitator_node >= 0,
                                  every=string_every,
                                  precision=plan.simulation.output.precision,
                                  series=runner.series() if runner is not None else ())
    except OSError as exc:
        raise OutputError(f"cannot create {output}: {exc}") from None

    bit_md0 = model.bundle.bit_depth
    x_bit0 = model.y0[model.n - 1]
    references = fresh_references(model, float(first.energy[0, -1]))
    if saved is not None:  # bit depth and energy audit go on from the run continued
        references = dict(saved.references)
        bit_md0, x_bit0 = references["bit_md0"], references["x_bit0"]

    on_bottom = model.bit_model != "off_bottom"
    deepest = [-np.inf]  # largest penetration of the bit into the rock face, m

    def write(chunk: Chunk) -> None:
        if on_bottom and len(chunk.time):
            deepest[0] = max(deepest[0], float(np.max(chunk.out[L.O_PENETRATION])))
        bit_depth = bit_md0 + (chunk.out[L.O_BIT_POS] - x_bit0)
        # the state of the last sample, for a continuation (none after a failed chunk)
        state = (dict(carried=solver.carried_state(), ident=identity, references=references)
                 if chunk.status == 0 else None)
        # a program's phase and set points (and a replay's recordings) at these samples
        series = (runner.channels(np.rint(chunk.time / interval).astype(np.int64))
                  if runner is not None else None)
        writer.append(chunk.time, chunk.out, chunk.onode, chunk.energy, chunk.energy[:, -1],
                      bit_depth, state, series)

    mech0 = float(first.energy[0, -1]) if saved is None else references["mech0"]
    wall0 = _time.perf_counter()
    done = 0
    # the first chunk is one sample, then sized from its wall time: a plan that needs an
    # absurd number of steps per sample still answers SIGINT/SIGTERM after one sample
    chunk_samples = 1
    last_energy = first.energy[0]
    status_error: SolverError | None = None
    try:
        write(first)  # a full disk or a vanished folder may strike at the first sample
        while done < n_total and stop.signum is None:
            m = min(chunk_samples, n_total - done)
            # a chunk ends on the writer's next block boundary if it would cross it: each
            # block written then ends at a chunk's last sample, whose solver state goes
            # into /state with it (chunk ends change no result)
            boundary = (writer.rows // writer.block + 1) * writer.block
            m = min(m, boundary - writer.rows)
            if runner is not None:  # a chunk ends on the boundary of its phase
                m = min(m, runner.samples_left(done) or m)
            t_chunk = _time.perf_counter()
            # the along-string channels only at the samples the writer keeps
            chunk = solver.run_chunk(m, node_rows=(writer.rows, writer.every))
            computed = _time.perf_counter() - t_chunk
            write(chunk)
            done += len(chunk.time)
            if len(chunk.time):
                last_energy = chunk.energy[-1]
                if runner is not None and chunk.status == 0:
                    runner.advance_if_due(done, solver, float(chunk.out[L.O_SURF_TORQUE, -1]))
            if chunk.status == 2:  # the stop flag: a signal came inside the chunk
                break
            if chunk.status != 0:
                t_fail = float(chunk.time[-1]) if len(chunk.time) else 0.0
                md = (f" at node {chunk.node} (MD {model.bundle.md_node[chunk.node]:.1f} m)"
                      if chunk.node >= 0 else " in a surface state")
                reason = getattr(solver, "message", "") or ""
                if reason:  # LSODA says why it stopped
                    status_error = SolverError(
                        f"the LSODA integration failed at t = {t_fail:.4f} s: {reason}; "
                        f"try looser simulation.integrator.rtol/atol or method: fixed",
                        time=t_fail, node=chunk.node)
                else:
                    status_error = SolverError(
                        f"the state became non-finite at t = {t_fail:.4f} s{md}; "
                        f"try a smaller simulation.integrator.dt", time=t_fail,
                        node=chunk.node)
                break
            # the rate of the computation alone: an append costs milliseconds whatever its
            # size, so a rate that counted it would keep the first chunks small and many;
            # at most 64 x the last chunk, as a tiny first chunk times the rate roughly
            elapsed = computed
            if elapsed > 0:
                # aim for chunk_wall_target of wall time per chunk
                rate = m / elapsed
                chunk_samples = int(min(max(1, rate * chunk_wall_target), 5000, 64 * m))
            if progress is not None:
                progress(done * interval, duration)
    except OSError as exc:
        wall = _time.perf_counter() - wall0
        try:
            writer.finish(False, {"error": f"I/O error: {exc}", "wall_time_s": wall})
        except Exception:
            pass
        raise SolverError(f"writing {output} failed: {exc}") from None
    interrupted = status_error is None and stop.signum is not None and done < n_total
    audit = energy_audit(last_energy, mech0)
    complete = status_error is None and not interrupted
    walls = []

    def timing() -> dict:
        # called by the last write once every sample is written: a run's wall time
        # includes its writing (the writer thread overlaps it with the computation
        # meanwhile); the samples and these attributes go to the file in one rewrite
        walls.append(_time.perf_counter() - wall0)
        return {"wall_time_s": walls[-1],
                "realtime_factor": (done * interval / walls[-1]) if walls[-1] > 0 else 0.0}

    attrs = {
        "simulated_time_s": done * interval,
        "energy_audit": json.dumps(audit),
        "warnings": json.dumps(_warnings(audit, deepest[0], _penetration_limit(model))),
    }
    if status_error is not None:
        attrs["error"] = str(status_error)
    if interrupted:
        attrs["error"] = f"interrupted ({stop.name})"
    if saved is not None:
        attrs["initial_state"] = str(saved.path)
        attrs["initial_time_s"] = saved.time
    try:
        writer.finish(complete, attrs, timing)
    except OSError as exc:  # a full disk at the last write, or the folder vanished
        raise SolverError(f"writing {output} failed: {exc}") from None
    wall = walls[-1] if walls else _time.perf_counter() - wall0
    if status_error is not None:
        raise status_error
    if interrupted:
        raise SimulationInterrupted(f"interrupted ({stop.name}) at t = {done * interval:.3f} s; "
                                    f"{output} kept with complete = false")
    return RunResult(output, complete, done * interval, wall, getattr(solver, "dt", 0.0),
                     model.n, audit)


def static_torque_drag(model: Model) -> dict | None:
    """The static soft-string hookloads and off-bottom torque of the run's string at its
    starting bit depth (drillsim.torque_drag, kinetic friction, no WOB): the reference a
    trip or off-bottom summary compares the run with. None on bottom (the static model
    would need the WOB) or when it cannot be computed."""
    if model.mode in ("drilling", "sliding"):
        return None
    from drillsim.params import normal_force_bundle
    from drillsim.torque_drag import torque_drag

    try:
        r = torque_drag(normal_force_bundle(model.plan, model.bundle),
                        block_weight=model.plan.rig.block_weight)
    except (ValueError, ArithmeticError):
        return None
    return {"pick_up_hookload": r.pick_up_hookload, "slack_off_hookload": r.slack_off_hookload,
            "rotating_hookload": r.rotating_hookload, "off_bottom_torque": r.off_bottom_torque}


ENERGY_TOLERANCE = 0.005  # relative residual of the energy audit (MODEL.md V14)


PENETRATION_LIMIT = 0.01  # m: a bit 1 cm "inside" the rock face has passed through it


def _penetration_limit(model: Model) -> float:
    """Largest believable bit penetration into the mean rock face, m (the default contact
    spring carries 60 kN at 0.6 mm)."""
    return PENETRATION_LIMIT


def _warnings(audit: dict, penetration: float = -np.inf, limit: float = np.inf) -> list[str]:
    """Physical sanity guards: a run that breaks one warns in the summary and the file."""
    out = []
    if audit["relative_residual"] > ENERGY_TOLERANCE:
        out.append(f"energy residual {audit['relative_residual']:.2%} of the input work exceeds "
                   f"{ENERGY_TOLERANCE:.1%}: the step may be too large")
    if penetration > limit:
        out.append(f"the bit went {penetration * 1e3:.1f} mm into the rock face (more than "
                   f"{limit * 1e3:.1f} mm): the contact is too soft for the load or the step "
                   f"too large; check bit_rock.contact_stiffness and the time step")
    return out
