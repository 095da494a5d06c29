"""The plain-Python face of drillsim: one function per command (STYLE.md items 1 and 17).

Every `drillsim` command is a thin call into this module, so a notebook and a shell get
the same results and the same messages. Documented with an example in docs/api.md.

- Arguments are plain values: paths (str or Path), numbers in SI, or strings with units
  where the command line takes them ('60 kN'), and lists of ``PATH=VALUE`` overrides
  (the CLI's ``--set``). A plan is a path or a LoadedPlan (`load`).
- Returns are dicts (the command's ``--json`` object) or small result dataclasses whose
  `as_dict()` is that object.
- Failures raise DrillsimError subclasses, each with its `exit_code`. A message about an
  argument names it as the command line spells it (``--wob``, ``--loss``), since the CLI
  passes the message on unchanged. Nothing here prints, exits or installs a signal
  handler (a run does handle SIGINT/SIGTERM while it runs: drillsim.simulation).

The heavy parts (simulation, fitting, batch runs) are imported where they are used, so
importing this module, and `drillsim --help`, stay quick.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from drillsim.config.loader import LoadedPlan, load_plan, load_plan_text
from drillsim.errors import ConfigError, DrillsimError, FieldDataError, OutputError, Problem
from drillsim.model import resolved_variants
from drillsim.modes import axial_frequencies, torsional_frequencies
from drillsim.params import build_bundle, hole_depth, normal_force_bundle
from drillsim.stability import model_step_limit, step_limit
from drillsim.torque_drag import buckling_for_operation, buckling_json, lockup_wob
from drillsim.torque_drag import torque_drag as soft_string_torque_drag
from drillsim.trajectory import trajectory_from_config
from drillsim.units import UnitNotice, UnitParseError, to_plan_unit

if TYPE_CHECKING:
    from drillsim.agitator_fit import AgitatorFit
    from drillsim.simulation import RunResult
    from drillsim.sweep import CaseRow, Study, StudyReport

PlanLike = str | Path | LoadedPlan


# =========================================================================== plans
def load(plan: PlanLike, overrides: Sequence[str] | None = None) -> LoadedPlan:
    """The validated plan at path `plan` with ``PATH=VALUE`` `overrides` applied.

    A LoadedPlan is returned as it is, or, with overrides, loaded again from its text
    with its own overrides followed by these. Raises ConfigError (exit code 2) listing
    every problem with its dotted path and line.
    """
    extra = [str(o) for o in (overrides or [])]
    if isinstance(plan, LoadedPlan):
        if not extra:
            return plan
        return load_plan_text(plan.text, plan.base_dir, str(plan.path), [*plan.overrides, *extra])
    return load_plan(plan, extra)


def _bundle(loaded: LoadedPlan):
    plan = loaded.plan
    try:
        trajectory = trajectory_from_config(plan.trajectory, loaded.base_dir)
        bundle = build_bundle(plan, trajectory)
    except ValueError as exc:
        raise ConfigError([Problem("", str(exc))], str(loaded.path)) from None
    return trajectory, bundle


def validate(plan: PlanLike, overrides: Sequence[str] | None = None) -> dict:
    """Derived quantities of a plan (PRODUCT.md `drillsim validate`), SI units.

    Keys: name, hole_depth_md, tvd/north/east_at_hole_depth, max_dogleg_severity
    (deg/30 m), bit_depth, string_length, n_segments, string_weight_air/_buoyed,
    static_hookload, natural_frequencies_axial/_torsional (Hz, lowest five),
    stable_time_step, default_time_step, buckling (the buckled intervals of the static
    case of the plan's operation: `torque_drag.buckling_for_operation`).

    Builds the dynamic model too, so inputs that validate field by field but cannot run
    (a motor without flow, an unreachable WOB set point, a top drive without an operating
    point, an unreadable force table) are reported here as at `run`.
    """
    from drillsim.model import build_model
    from drillsim.program import has_program, highest_agitator_frequency, program_phases

    loaded = load(plan, overrides)
    plan = loaded.plan
    trajectory, bundle = _bundle(loaded)
    try:
        model = build_model(plan, trajectory, bundle, base_dir=loaded.base_dir)
    except ConfigError as exc:
        raise loaded.annotate(exc) from None
    if has_program(plan):  # the step resolves the agitator of the fastest phase, as at run
        model.program_agitator_frequency = highest_agitator_frequency(
            plan, bundle, program_phases(plan))
    depth = hole_depth(plan)
    end = trajectory.at(depth)
    try:
        limit = model_step_limit(model)  # the limit and default step `run` uses
        axial = axial_frequencies(bundle, 5).tolist()
        torsional = torsional_frequencies(bundle, 5).tolist()
    except ValueError as exc:  # a string whose modes cannot be computed (as at `run`)
        raise ConfigError([Problem("string", str(exc))], str(loaded.path)) from None
    _refuse_absurd_step(loaded, model, limit)
    static = soft_string_torque_drag(normal_force_bundle(plan, bundle),
                                     block_weight=plan.rig.block_weight)
    buckling = buckling_for_operation(normal_force_bundle(plan, bundle),
                                      plan.operation.mode, plan.operation.wob_setpoint,
                                      plan.rig.block_weight, plan.simulation.buckling)
    from drillsim.plausibility import warn_absurd

    absurd = warn_absurd(bundle, float(static.rotating_hookload))
    return {
        "name": plan.name,
        "hole_depth_md": depth,
        "tvd_at_hole_depth": float(end.tvd),
        "north_at_hole_depth": float(end.north),
        "east_at_hole_depth": float(end.east),
        "max_dogleg_severity": float(np.max(trajectory.dls_deg_per_30m)),
        "bit_depth": bundle.bit_depth,
        "string_length": float(bundle.md_bottom[-1] - bundle.md_top[0]),
        "n_segments": bundle.n,
        "lumped_components": _lumped_components(plan),
        "string_weight_air": float(bundle.weight_air.sum()),
        "string_weight_buoyed": float(bundle.weight_buoyed.sum()),
        "static_hookload": float(static.rotating_hookload),
        "natural_frequencies_axial": axial,
        "natural_frequencies_torsional": torsional,
        "stable_time_step": limit.stable_time_step,
        "default_time_step": limit.default_dt,
        **(step := _step_of_run(plan, model, limit)),
        **_step_setter(loaded, bundle, limit),
        "implicit_time_step": _implicit_alternative(plan, model, step),
        "buckling": buckling,
        **resolved_variants(plan),
        "warnings": absurd,  # physically absurd but valid inputs (drillsim.plausibility)
    }


def _lumped_components(plan) -> list[dict]:
    """The string components the mesh lumps into the segment above
    (simulation.lump_short_components, drillsim.lumping): index, type, name and length
    in m of each; empty when lumping is off."""
    from drillsim.lumping import groups_of
    from drillsim.params import place_string

    sim = plan.simulation
    if not sim.lump_short_components:
        return []
    tubulars = [c for c in place_string(plan) if c.type != "bit"]  # as params lumps them
    # each group: a component with segments of its own, then those lumped below it
    return [{"index": c.index, "type": c.type,
             "name": getattr(plan.string[c.index], "name", None),
             "length": float(c.md_bottom - c.md_top)}
            for group in groups_of(tubulars, sim.segment_length) for c in group[1:]]


def _step_setter(loaded, bundle, limit) -> dict:
    """What sets the stable step: `step_set_by` (the component of the stiffest segment:
    index, type, name, length in m); and where that component is shorter than
    segment_length and lumping is off, `lumped_stable_time_step` (s), the limit with
    simulation.lump_short_components: true (drillsim.lumping), else None."""
    from drillsim.stability import stiffest_segment

    plan = loaded.plan
    i = stiffest_segment(bundle)
    index = int(bundle.component_index[i])
    component = plan.string[index]
    length = float(getattr(component, "length", None) or bundle.length[i])
    setter = {"index": index, "type": component.type,
              "name": getattr(component, "name", None), "length": length}
    lumped = None
    sim = plan.simulation
    if (not sim.lump_short_components and sim.integrator.method == "fixed"
            and length < sim.segment_length):
        try:
            _, other = _bundle(load(loaded.path, list(loaded.overrides)
                                    + ["simulation.lump_short_components=true"]))
            lumped = step_limit(other, plan.rig.hook_mass, plan.rig.drill_line_stiffness,
                                sim.material_damping_ratio,
                                sim.material_damping_length).stable_time_step
        except (ConfigError, ValueError, AttributeError, TypeError):
            lumped = None  # the hint is optional: a plan that cannot be lumped gets none
        if lumped is not None and lumped <= limit.stable_time_step * 1.01:
            lumped = None  # lumping would not lengthen the step
    return {"step_set_by": setter, "lumped_stable_time_step": lumped}


# an implicit step costs about twice a fixed one per node (docs/verification/implicit.md:
# 64-88 against 30-40 ns per node-step): the implicit method pays from a step ratio of 2,
# and validate suggests it where its step is at least IMPLICIT_HINT_RATIO times longer
IMPLICIT_HINT_RATIO = 4.0


def _implicit_alternative(plan, model, step: dict) -> float | None:
    """The step method implicit would take (s) where it is at least IMPLICIT_HINT_RATIO
    times the fixed method's default run step (a fine mesh), else None: also for method
    implicit or lsoda, or a requested dt."""
    from drillsim.stability import implicit_step_of_run

    integ = plan.simulation.integrator
    dt = step.get("run_time_step")
    if integ.method != "fixed" or integ.dt is not None or not dt:
        return None
    chosen = implicit_step_of_run(None, model, plan.simulation.output.interval,
                                  model.agitator_frequency)["run_time_step"]
    return chosen if chosen >= IMPLICIT_HINT_RATIO * dt else None


def _step_of_run(plan, model, limit) -> dict:
    """The step `run` will take and why (stability.step_of_run; implicit_step_of_run for
    method implicit); None for LSODA."""
    from drillsim.stability import step_of_run

    integ = plan.simulation.integrator
    interval = plan.simulation.output.interval
    if integ.method == "implicit":
        from drillsim.stability import implicit_step_of_run

        return {**implicit_step_of_run(integ.dt, model, interval, model.agitator_frequency),
                "output_interval": interval, "method": "implicit"}
    if integ.method != "fixed":
        return {"run_time_step": None, "steps_per_output_sample": None,
                "time_step_target": None, "time_step_source": integ.method,
                "output_interval": interval}
    return {**step_of_run(integ.dt, limit, interval, force=integ.force,
                          agitator_frequency=model.agitator_frequency),
            "output_interval": interval}


def _refuse_absurd_step(loaded: LoadedPlan, model, limit) -> None:
    """ConfigError (as at `run`) when the fixed-step integrator would need a step count
    no run can take (drillsim.stability.step_budget_problem)."""
    from drillsim.stability import choose_step, step_budget_problem

    plan = loaded.plan
    integ = plan.simulation.integrator
    if integ.method != "fixed":
        return
    agitator_hz = model.agitator_frequency
    dt, every = choose_step(integ.dt, limit, plan.simulation.output.interval, force=True,
                            agitator_frequency=agitator_hz)
    refused = step_budget_problem(plan, model.bundle, limit, dt, every, agitator_hz)
    if refused is not None:
        raise loaded.annotate(ConfigError([Problem(*refused)]))


def torque_drag(plan: PlanLike, overrides: Sequence[str] | None = None, *,
                wob: float | str = 0.0, tob: float | str = 0.0) -> dict:
    """Static soft-string torque and drag (PRODUCT.md `drillsim torque-drag`), SI units.

    `wob` (N) and `tob` (N m) are the weight and torque on bit of the on-bottom case,
    numbers or strings with units ('60 kN', '3 kN*m'). Keys: pick_up_hookload,
    slack_off_hookload, rotating_hookload, off_bottom_torque, wob, tob, and along the
    string md, axial_force_pick_up, axial_force_slack_off, axial_force_rotating,
    torque_rotating (lists, top to bottom), and `buckling` (the slack-off, or sliding
    on bottom with `wob`, against the critical loads: `torque_drag.buckling_json`).
    A negative `wob`, or one above the lock-up WOB, raises ConfigError naming --wob.
    """
    try:
        wob_n = to_plan_unit(wob, "force")
        tob_nm = to_plan_unit(tob, "torque")
    except UnitParseError as exc:
        raise ConfigError([Problem("--wob/--tob", str(exc))]) from None
    if not wob_n >= 0.0:
        raise ConfigError([Problem("--wob", f"must be >= 0 (compression at the bit), got "
                                            f"{wob_n / 1e3:g} kN")])
    loaded = load(plan, overrides)
    _, bundle = _bundle(loaded)
    model = normal_force_bundle(loaded.plan, bundle)
    buckling = loaded.plan.simulation.buckling
    block_weight = loaded.plan.rig.block_weight
    lockup = lockup_wob(model, block_weight, buckling=buckling)
    if wob_n > lockup:
        raise ConfigError([Problem("--wob", (
            f"{wob_n / 1e3:.1f} kN is more than the string can deliver by slacking off: "
            f"it locks up at {lockup / 1e3:.1f} kN on the bit (simulation.buckling: "
            f"{buckling})"))])
    r = soft_string_torque_drag(model, wob=wob_n, tob=tob_nm, block_weight=block_weight,
                                buckling=buckling)
    return {
        "pick_up_hookload": float(r.pick_up_hookload),
        "slack_off_hookload": float(r.slack_off_hookload),
        "rotating_hookload": float(r.rotating_hookload),
        "off_bottom_torque": float(r.off_bottom_torque),
        "wob": wob_n,
        "tob": tob_nm,
        "md": r.md.tolist(),
        "axial_force_pick_up": r.axial_force_pick_up.tolist(),
        "axial_force_slack_off": r.axial_force_slack_off.tolist(),
        "axial_force_rotating": r.axial_force_rotating.tolist(),
        "torque_rotating": r.torque_rotating.tolist(),
        "buckling": buckling_json(r.buckling, lockup),
    }


def torque_and_drag(loaded: PlanLike, wob: float | str = 0.0, tob: float | str = 0.0) -> dict:
    """The former name of `torque_drag` (kept for existing callers)."""
    return torque_drag(loaded, wob=wob, tob=tob)


# =========================================================================== runs
@dataclass
class RunReport:
    """A finished run: the simulation's RunResult and the summary of its file."""

    result: RunResult  # path, complete, simulated_time, wall_time, dt, n_nodes, energy
    summary: dict  # as `summary(path)`

    def as_dict(self) -> dict:
        """The `drillsim run --json` object: the summary, then output, n_nodes, dt."""
        data = dict(self.summary)
        data["output"] = str(self.result.path)
        data["n_nodes"] = self.result.n_nodes
        data["dt"] = self.result.dt
        return data


def run(plan: PlanLike, output: Path | str, overrides: Sequence[str] | None = None, *,
        duration: float | str | None = None, overwrite: bool = False,
        progress: Callable[[float, float], None] | None = None,
        initial_state: Path | str | None = None) -> RunReport:
    """Simulate the plan and write its HDF5 time histories to `output` (PRODUCT.md
    `drillsim run`); return the result and the summary of the second half.

    `duration` (s, or a string with units) replaces simulation.duration; `overwrite`
    replaces an existing file (OutputError otherwise); `progress(t, duration)` is called
    between output chunks. Raises SolverError (exit code 3) when the state becomes
    non-finite and SimulationInterrupted (130) on SIGINT/SIGTERM, the file kept readable
    and marked incomplete in both cases.

    `initial_state`: a run file (finished or interrupted) of the same string and
    discretisation; the run starts from its last sample and goes on for `duration` more
    seconds, time continuing from there (drillsim.continuation). Raises
    InitialStateError (exit code 2) for a file without a state or of another string.
    """
    from drillsim import simulation

    extra = list(overrides or [])
    if duration is not None:
        extra.append(f"simulation.duration={duration}")
    loaded = load(plan, extra)
    result = simulation.run(loaded, Path(output), overwrite=overwrite, progress=progress,
                            initial_state=initial_state)
    return RunReport(result, summary(result.path))


def summary(run_file: Path | str, start: float | str | None = None,
            end: float | str | None = None, *, phase: int | str | None = None) -> dict:
    """Key metrics of a run file over [start, end] (default: the second half), SI units
    (PRODUCT.md "Summary metrics"), with the metrics of the run's mode and a `units` map
    of every key; `start`/`end` in s or with units ('30 s'); `phase` (from 1, or its
    name) takes the second half of that phase of a program. RunFileError (exit code 2)
    for a file that is not a drillsim run, is damaged or has no such phase, ConfigError
    (2) for a bad window."""
    from drillsim.summary import RunFileError, summarize

    try:
        return summarize(run_file, start, end, phase=phase)
    except DrillsimError:
        raise
    except (OSError, RuntimeError, KeyError, ValueError, TypeError, IndexError) as exc:
        # h5py's and json's errors of a damaged file (bit flips, a cut-off copy)
        raise RunFileError(f"{run_file} cannot be read as a drillsim run (damaged?): "
                           f"{type(exc).__name__}: {exc}") from None


def summary_text(summary_dict: dict) -> str:
    """The readable table of a summary (as `drillsim summary` prints it), by the run's
    mode: what a driller reads on bottom, on a trip or rotating off bottom."""
    from drillsim.summary_text import summary_text as by_mode

    return by_mode(summary_dict)


def plot(run_file: Path | str, output: Path | str | None = None, *,
         start: float | str | None = None, end: float | str | None = None,
         overwrite: bool = True) -> Path:
    """The standard figure of a run (PRODUCT.md `drillsim plot`), by default RUN.png next
    to the run file, over [start, end] (s, or strings with units, '30 s', '1 min';
    default the whole run); returns the path written (a name without an extension gets
    .png). OutputError (exit 2) for a figure that cannot be written, or that exists when
    `overwrite` is False; RunFileError (exit 2) for a run file that cannot be read."""
    from drillsim.output_guard import figure_target
    from drillsim.plot import plot_run
    from drillsim.summary import RunFileError

    window = [_time_option(value, option) for value, option in
              ((start, "--from"), (end, "--to"))]
    run_file = Path(run_file)
    target = figure_target(output if output is not None else run_file.with_suffix(".png"),
                           overwrite)
    try:
        return plot_run(run_file, target, *window)
    except DrillsimError:
        raise
    except (OSError, RuntimeError, KeyError, ValueError, TypeError, IndexError) as exc:
        # h5py's errors of a damaged file (the figure's own write is an OutputError)
        raise RunFileError(f"{run_file} cannot be read as a drillsim run (damaged?): "
                           f"{type(exc).__name__}: {exc}") from None


def _time_option(value: float | str | None, option: str) -> float | None:
    """A time option (number in s or a string with units) in s; ConfigError (exit 2)
    naming the option otherwise."""
    from drillsim.summary import window_bound

    seconds = window_bound(value, option)
    if seconds is None:
        return None
    if seconds < 0:
        raise ConfigError([Problem(option, f"{value!r} is before the start of the run")])
    return seconds


def init(path: Path | str, *, units: str = "si", overwrite: bool = False) -> Path:
    """Write the starter plan (PRODUCT.md `drillsim init`): every field of the schema
    with its default, unit and source (drillsim.config.template), `units` 'si' or
    'field' (ft, in, ppg, klbf). OutputError (exit code 2) for an existing file without
    `overwrite`, a missing folder or an unknown unit system; returns the path written."""
    from drillsim.config.template import UNIT_SYSTEMS, plan_template

    path = Path(path)
    if units not in UNIT_SYSTEMS:
        raise OutputError(f"--units {units!r}: use one of {', '.join(UNIT_SYSTEMS)}")
    if path.exists() and not overwrite:
        raise OutputError(f"{path} exists; use --overwrite to replace it")
    if path.is_dir():
        raise OutputError(f"{path} is a folder; give the plan file to write")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(f"{path}: folder {parent} does not exist")
    path.write_text(plan_template(units), encoding="utf-8")
    return path


def _check_plot_folder(figure: Path | str | None) -> None:
    """Refuse a --plot path in a missing folder before any work is done."""
    if figure is None:
        return
    figure = Path(figure)
    parent = figure.parent if str(figure.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(f"--plot {figure}: folder {parent} does not exist")


# =========================================================================== friction
def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _fit_or_force(value: str | float, name: str) -> str | float:
    """'fit' or a force (a number in N, or a string with units)."""
    if isinstance(value, str) and value.strip().lower() == "fit":
        return "fit"
    try:
        return to_plan_unit(value, "force")
    except UnitParseError as exc:
        raise FieldDataError(f"--{name} {value!r}: expected 'fit' or a force ({exc})") from None


def _fit_or_friction_factor(value: str | float, name: str, allow_same: bool) -> str | float:
    """'fit', 'same' (when allowed) or a friction factor in [0, 2]."""
    if _is_number(value):
        x = float(value)
    else:
        v = str(value).strip().lower()
        if v == "fit" or (allow_same and v == "same"):
            return v
        try:
            x = float(v)
        except ValueError:
            extra = ", 'same' (one friction factor for cased and open hole)" if allow_same else ""
            raise FieldDataError(f"--{name} {value!r}: expected 'fit'{extra} or a "
                                 "number") from None
    if not (0.0 <= x <= 2.0):
        raise FieldDataError(f"--{name} {value!r}: a friction factor must be in [0, 2]")
    return x


def _fit_or_coefficient(value: str | float) -> str | float:
    """The bit torque coefficient: 'fit' or a number >= 0."""
    if isinstance(value, str) and value.strip().lower() == "fit":
        return "fit"
    try:
        x = float(value)
    except ValueError:
        raise FieldDataError(f"--bit-torque-coefficient {value!r}: expected 'fit' or a "
                             "number") from None
    if not x >= 0:
        raise FieldDataError("--bit-torque-coefficient must be >= 0")
    return x


def _torque_offset(value: str | float) -> str | float:
    """'fit', 'auto' or a torque (a number in N m, or a string with units)."""
    if isinstance(value, str) and value.strip().lower() in ("fit", "auto"):
        return value.strip().lower()
    try:
        return to_plan_unit(value, "torque")
    except UnitParseError as exc:
        raise FieldDataError(f"--torque-offset {value!r}: expected 'fit' or a torque "
                             f"({exc})") from None


def _sigma(items: Sequence[str] | dict[str, float | str]) -> dict[str, float]:
    """Channel noise: ``CHANNEL=VALUE`` strings or {channel: value}, to N or N m each."""
    from drillsim.tuning import CHANNELS, HOOKLOAD_CHANNELS

    if isinstance(items, dict):
        items = [(name, value) for name, value in items.items()]
    out = {}
    for item in items:
        if isinstance(item, tuple):
            name, value = item
            text = f"{name}={value}"
        else:
            text = item
            if "=" not in text:
                raise FieldDataError(f"--sigma {text!r}: expected CHANNEL=VALUE, e.g. "
                                     "--sigma pick_up_hookload='5 kN'")
            name, value = (t.strip() for t in text.split("=", 1))
        if name not in CHANNELS:
            raise FieldDataError(f"--sigma {text!r}: unknown channel {name!r}; channels are "
                                 + ", ".join(CHANNELS))
        kind = "force" if name in HOOKLOAD_CHANNELS else "torque"
        try:
            out[name] = to_plan_unit(value, kind)
        except UnitParseError as exc:
            raise FieldDataError(f"--sigma {text!r}: {exc}") from None
        if not out[name] > 0:
            raise FieldDataError(f"--sigma {text!r}: must be > 0")
    return out


def _depth_range(value: str | Sequence[float] | None, option: str):
    """'LO:HI' (either side may be empty) or a (lo, hi) pair, m."""
    from drillsim.tuning import parse_range

    if value is not None and not isinstance(value, str):
        lo, hi = value
        value = f"{'' if lo is None else lo}:{'' if hi is None else hi}"
    return parse_range(value, option)


def tune_friction(plan: PlanLike, field_file: Path | str,
                  overrides: Sequence[str] | None = None, *,
                  columns: Sequence[str] | None = None,
                  mu_cased: str | float = "fit", mu_open: str | float = "fit",
                  block_weight: str | float = "auto",
                  bit_torque_coefficient: str | float = "fit",
                  torque_offset: str | float = "auto",
                  depth_range: str | Sequence[float] | None = None,
                  validate_range: str | Sequence[float] | None = None,
                  channels: str | Sequence[str] | None = None,
                  min_rpm: float = 10.0, min_wob: str | float = 0.0, stale_run: int = 5,
                  loss: str = "huber",
                  sigma: Sequence[str] | dict[str, float | str] | None = None,
                  segment_length: float | None = None, confirm: bool = False,
                  confirm_depths: int = 3, plot: Path | str | None = None,
                  trips: str | Sequence[int] | None = None,
                  min_trip_span: float | None = None, progress=None) -> dict:
    """Fit the friction factors and nuisance parameters to field data (PRODUCT.md
    `drillsim tune-friction`, MODEL.md 8); return the `--json` report (SI units).

    Each argument is the option of the same name: `columns` ``CANONICAL=HEADER[:UNIT]``
    maps; `mu_cased` 'fit', 'same' or a value; `mu_open`, `bit_torque_coefficient`
    'fit' or a value; `block_weight` 'fit' or a force; `torque_offset` 'auto', 'fit'
    or a torque; `depth_range`, `validate_range` 'LO:HI' or (lo, hi) in m; `channels`
    a list or 'a,b'; `sigma` ``CHANNEL=VALUE`` strings or {channel: value}; `plot` a
    figure to write (report["plot"]). The report's warnings, notes and converged /
    message say what a reader should know. FieldDataError / ConfigError (exit code 2)
    for unusable input.

    A field file with a `time` column is a rig time log (drillsim.tuning.trips_workflow):
    the trips are found in it, `block_weight` is 'auto' or 'slips' (from the in-slips
    samples), 'fit' (one per trip) or a force, `trips` picks trips by number ('1,2,4')
    and `min_trip_span` (m) is the shortest trip kept. `progress(done, total)`, when
    given, follows the building of the string at each observed depth (a drilling log or
    broomstick).
    """
    from drillsim import tuning
    from drillsim.fielddata import read_field_data

    if loss not in ("huber", "linear"):
        raise FieldDataError(f"--loss {loss!r}: use 'huber' or 'linear'")
    if stale_run < 0:
        raise FieldDataError("--stale-run must be >= 0")
    if confirm_depths < 1:
        raise FieldDataError("--confirm-depths must be >= 1")
    if segment_length is not None and not segment_length > 0:
        raise FieldDataError("--segment-length must be > 0 m")
    try:
        min_wob_n = to_plan_unit(min_wob, "force")
    except UnitParseError as exc:
        raise FieldDataError(f"--min-wob {min_wob!r}: {exc}") from None
    _check_plot_folder(plot)
    block_text = block_weight.strip().lower() if isinstance(block_weight, str) else None
    options = tuning.FitOptions(
        mu_cased=_fit_or_friction_factor(mu_cased, "mu-cased", True),
        mu_open=_fit_or_friction_factor(mu_open, "mu-open", False),
        block_weight=_fit_or_force("fit" if block_text in ("auto", "slips") else block_weight,
                                   "block-weight"),
        bit_torque_coefficient=_fit_or_coefficient(bit_torque_coefficient),
        torque_offset=_torque_offset(torque_offset),
        loss=loss, sigma=_sigma(sigma or []))
    if isinstance(channels, str):
        channels = [c.strip() for c in channels.split(",") if c.strip()]
    chosen = list(channels) if channels else None
    loaded = load(plan, overrides)
    try:
        trajectory = trajectory_from_config(loaded.plan.trajectory, loaded.base_dir)
    except ValueError as exc:
        raise ConfigError([Problem("trajectory", str(exc))], str(loaded.path)) from None
    if segment_length is not None:  # too fine a segmentation: refused before the fit
        try:
            build_bundle(loaded.plan, trajectory, segment_length=segment_length)
        except ValueError as exc:
            raise FieldDataError(f"--segment-length {segment_length:g}: {exc}") from None
    data = read_field_data(field_file, list(columns or []))
    if tuning.is_time_log(data):  # a rig time log: the trips in it (tuning.trips_workflow)
        unused = [name for name, value, default in (
            ("--mu-cased", mu_cased, "fit"), ("--mu-open", mu_open, "fit"),
            ("--depth-range", depth_range, None), ("--validate-range", validate_range, None),
            ("--channels", chosen, None), ("--confirm", confirm, False),
            ("--sigma", list(sigma or []) or None, None)) if value != default]
        report = _tune_time_log(loaded, trajectory, data, options.block_weight, block_text,
                                trips, min_trip_span, segment_length, plot)
        report["notes"] += [f"{name} is not used for time logs" for name in unused]
        return report
    if block_text == "slips":
        raise FieldDataError("--block-weight slips needs a time log (a file with a time "
                             "column); use 'fit' or a force")
    outcome = tuning.tune(
        loaded.plan, trajectory, data, options,
        depth_range=_depth_range(depth_range, "--depth-range"),
        validate_range=_depth_range(validate_range, "--validate-range"),
        min_rpm=min_rpm, min_wob=min_wob_n, stale_run=stale_run, channels=chosen,
        segment_length=segment_length, progress=progress)
    report = tuning.result_dict(outcome)
    if confirm:
        report["confirm"] = tuning.confirm(outcome, confirm_depths)
    written = tuning.plot(outcome, plot) if plot is not None else None
    return _with_inputs(report, loaded, data, written)


def _with_inputs(report: dict, loaded, data, figure) -> dict:
    """The report with what it was made from: the figure, the plan, the field file and
    the header and unit of each column read."""
    report["plot"] = None if figure is None else str(figure)
    report["plan"] = str(loaded.path)
    report["field_data"] = str(data.path)
    report["columns"] = {k: {"header": s.header, "unit": s.unit}
                         for k, s in data.columns.items()}
    return report


def _tune_time_log(loaded, trajectory, data, block_value, block_text, trips, min_trip_span,
                   segment_length, plot) -> dict:
    """tune_friction on a rig time log: the report of drillsim.tuning.trips_workflow."""
    from drillsim.tuning import timelog, trips_plot, trips_workflow

    block = {"auto": "slips", "slips": "slips", "fit": "fit"}.get(block_text, block_value)
    options = timelog.TripOptions()
    if min_trip_span is not None:
        if not min_trip_span > 0:
            raise FieldDataError("--min-trip-span must be > 0 m")
        options.min_trip_span = float(min_trip_span)
    outcome = trips_workflow.tune_time_log(loaded.plan, trajectory, data, block=block,
                                           trips=trips, trip_options=options,
                                           segment_length=segment_length)
    report = trips_workflow.time_log_report(outcome)
    written = trips_plot.plot_time_log(outcome, plot) if plot is not None else None
    return _with_inputs(report, loaded, data, written)


# =========================================================================== agitator
@dataclass
class AgitatorReport:
    """The fitted agitator flow laws and the figure written, if any."""

    fit: AgitatorFit  # estimates, standard errors, residuals, yaml_snippet(), warnings
    plot: Path | None = None

    def as_dict(self) -> dict:
        """The `drillsim fit-agitator --json` object (SI units)."""
        data = self.fit.as_dict()
        data["plot"] = None if self.plot is None else str(self.plot)
        return data


def fit_agitator(test_file: Path | str, *, offset: bool = False, noise: str = "relative",
                 plot: Path | str | None = None) -> AgitatorReport:
    """Fit f = c_f Q and F_a = c_F Q^2 (and dp = c_p Q^2 with a pressure column) to an
    agitator bench test (PRODUCT.md `drillsim fit-agitator`, MODEL.md 7.2).

    `offset` also fits f = f_0 + c_f Q; `noise` 'relative' or 'absolute' is the error
    model; `plot` a figure to write. FieldDataError (exit code 2) for an unusable file.
    """
    from drillsim import agitator_fit

    if noise not in agitator_fit.NOISE_MODELS:
        raise FieldDataError(f"--noise {noise!r}: use one of "
                             f"{', '.join(agitator_fit.NOISE_MODELS)}")
    _check_plot_folder(plot)
    fit = agitator_fit.fit_agitator(agitator_fit.read_bench(test_file), offset=offset,
                                    noise=noise)
    written = agitator_fit.plot_fit(fit, plot) if plot is not None else None
    return AgitatorReport(fit, written)


# =========================================================================== sweeps
@dataclass
class SweepReport:
    """A study that ran (or stopped): the study, each case's row, the wall time."""

    study: Study
    report: StudyReport  # summary (CSV path), parquet, rows, interrupted
    wall_time: float  # s

    @property
    def rows(self) -> list[CaseRow]:
        return self.report.rows

    @property
    def failed(self) -> list[CaseRow]:
        return self.report.failed

    @property
    def interrupted(self) -> bool:
        return self.report.interrupted

    def as_dict(self) -> dict:
        """The `drillsim sweep --json` object."""
        report = self.report
        return {
            "study": str(self.study.path),
            "output": str(self.study.output),
            "summary": str(report.summary),
            "parquet": str(report.parquet) if report.parquet else None,
            "n_cases": len(report.rows),
            "ran": len(report.ran),
            "reused": len(report.reused),
            "failed": len(report.failed),
            "interrupted": report.interrupted,
            "wall_time_s": self.wall_time,
            "cases": [{"case": r.case.name, "status": r.status, "error": r.error,
                       "reused": r.reused, "output": str(r.path)} for r in report.rows],
        }


def sweep(study: Path | str, *, workers: int | None = None, scheduler: str | None = None,
          output: Path | str | None = None,
          progress: Callable[[int, int, CaseRow | None], None] | None = None) -> SweepReport:
    """Run every case of a study file (PRODUCT.md `drillsim sweep`, docs/batch.md): one
    HDF5 file per case and summary.csv in the study's output folder (or `output`).

    `workers` local processes (default: the usable cores) or `scheduler` the address of
    a Dask scheduler, not both. Cases already finished are reused. `progress(done,
    total, row)` is called once with (0, total, None) when the study is read, then as
    each case finishes or is found finished. Failed cases are rows with status
    'failed' (the others still run); on SIGINT/SIGTERM the summary of what finished is
    written and the report says `interrupted`. ConfigError / OutputError /
    SchedulerError (exit code 2) before any case runs.
    """
    from drillsim import sweep as batch

    t0 = time.perf_counter()
    if workers is not None and scheduler:
        raise ConfigError([Problem("--workers", "--workers is for local runs; with "
                                   "--scheduler the cluster's workers run the cases")])
    loaded = batch.load_study(study, output=output)
    if progress is not None:
        progress(0, len(loaded.cases), None)
    report = batch.execute_study(loaded, workers=workers, scheduler=scheduler,
                                 progress=progress)
    return SweepReport(loaded, report, time.perf_counter() - t0)


__all__ = [
    "load", "validate", "torque_drag", "torque_and_drag", "run", "summary", "summary_text",
    "plot", "init",
    "tune_friction", "fit_agitator", "sweep", "RunReport", "AgitatorReport", "SweepReport",
    "UnitNotice",
]
