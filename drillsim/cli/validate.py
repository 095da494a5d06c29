"""`drillsim validate`: check a well plan and print what follows from it (drillsim.api.validate)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import List, Optional

import typer

from drillsim.cli._app import SET_HELP, add_command, buckling_text, exit_codes, print_json

COMMAND_NAME = "validate"


def validate(
    plan: Path = typer.Argument(..., help="Well plan YAML."),
    set_: Optional[List[str]] = typer.Option(None, "--set", help=SET_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object on stdout."),
):
    """Check a well plan and print derived quantities (depths, weights, modes, stable dt).

    Example: drillsim validate configs/horizontal_well.yaml --json
    """
    with exit_codes():
        from drillsim import api

        data = api.validate(plan, set_ or [])
    if as_json:
        print_json(data)
        return
    typer.echo(format_validation(data))


def format_validation(data: dict) -> str:
    """The readable lines of a validate result (kN, ms, Hz)."""
    freq_a = ", ".join(f"{x:.3f}" for x in data["natural_frequencies_axial"])
    freq_t = ", ".join(f"{x:.3f}" for x in data["natural_frequencies_torsional"])
    lines = [
        f"{data['name']}: valid",
        f"  hole depth          {data['hole_depth_md']:.1f} m MD, TVD {data['tvd_at_hole_depth']:.1f} m, "
        f"N {data['north_at_hole_depth']:.1f} m, E {data['east_at_hole_depth']:.1f} m",
        f"  max dogleg severity {data['max_dogleg_severity']:.2f} deg/30 m",
        f"  bit depth           {data['bit_depth']:.1f} m, {data['n_segments']} segments",
        *lumped_lines(data),
        f"  string weight       {data['string_weight_air'] / 1e3:.1f} kN in air, "
        f"{data['string_weight_buoyed'] / 1e3:.1f} kN buoyed",
        f"  static hookload     {data['static_hookload'] / 1e3:.1f} kN (rotating off bottom)",
        f"  axial modes         {freq_a} Hz",
        f"  torsional modes     {freq_t} Hz",
        f"  stable time step    {data['stable_time_step'] * 1e3:.3f} ms "
        f"(default dt {data['default_time_step'] * 1e3:.3f} ms{_fraction(data)})",
        *step_lines(data),
        *lumping_hint(data),
        *implicit_hint(data),
    ]
    if "buckling" in data:
        lines += ["  " + line for line in
                  buckling_text(data["buckling"], data["buckling"]["case"]).splitlines()]
    return "\n".join(lines)


def _fraction(data: dict) -> str:
    """', 0.5 x': the default dt as the fraction of the stable step it is
    (simulation.integrator.safety); empty where the stable step is not a number."""
    stable = data["stable_time_step"]
    if not (stable > 0 and math.isfinite(stable)):
        return ""
    return f", {data['default_time_step'] / stable:.2g} x"


def step_lines(data: dict) -> list[str]:
    """Why `run` takes the step it takes: the target (the default, safety x the stable
    limit; 1/40 of the agitator period if shorter; or the requested dt) rounded down so
    that a whole number of steps fills simulation.output.interval."""
    dt, every = data.get("run_time_step"), data.get("steps_per_output_sample")
    source = data.get("time_step_source")
    if dt is None:
        if source in ("fixed", "requested", "default", "agitator"):
            return ["  run time step       none: the requested dt is above the stable limit"]
        return [f"  run time step       adaptive ({source})"]
    target = f"{data['time_step_target'] * 1e3:.3f} ms"
    why = {"default": f"the default dt {target}",
           "agitator": f"1/40 of the agitator period, {target}",
           "requested": f"simulation.integrator.dt {target}",
           # method implicit: no stability limit, the step is set by accuracy
           "accuracy": f"the accuracy target {target}",
           "friction": f"0.7 / asperity frequency, {target}"}[source]
    interval = data["output_interval"]
    lines = []
    if data.get("method") == "implicit":
        lines = ["  method implicit     no stability limit (the stable step above is the fixed",
                 "                      method's); the step is chosen for accuracy"]
    return lines + [f"  run time step       {dt * 1e3:.3f} ms = {interval * 1e3:g} ms output interval "
            f"/ {every} steps",
            f"                      (the largest step <= {why}",
            "                      that divides simulation.output.interval, so that every",
            "                      stored sample falls on a step)"]


def lumped_lines(data: dict) -> list[str]:
    """The components lumped into the segment above (api.validate's lumped_components),
    wrapped to 80 columns."""
    lumped = data.get("lumped_components") or []
    if not lumped:
        return []
    names = [f"{c['length']:.3g} m {c['type']} (string[{c['index']}])" for c in lumped]
    lines, line = [], "  lumped              "
    for k, name in enumerate(names):
        piece = name + ("," if k < len(names) - 1 else "")
        if len(line) + len(piece) + 1 > 80 and line.strip() != "lumped":
            lines.append(line.rstrip())
            line = " " * 22
        line += piece + " "
    lines.append(line.rstrip())
    lines.append(" " * 22 + "into the segment above (simulation.lump_short_components)")
    return lines


def lumping_hint(data: dict) -> list[str]:
    """A hint when a component shorter than the segments sets the stable step and
    lumping would lengthen it (api.validate's step_set_by, lumped_stable_time_step)."""
    lumped = data.get("lumped_stable_time_step")
    setter = data.get("step_set_by")
    if not lumped or not setter:
        return []
    label = setter["type"] + (f" '{setter['name']}'" if setter.get("name") else "")
    return [f"  hint                the {setter['length']:.3g} m {label} (string[{setter['index']}]) "
            "sets the stable step;",
            f"                      simulation.lump_short_components: true gives "
            f"{lumped * 1e3:.3f} ms",
            "                      (accuracy: docs/verification/lumping.md)"]


def implicit_hint(data: dict) -> list[str]:
    """A hint for a fine mesh: method implicit would take a step several times longer
    (api.validate's implicit_time_step; its step costs about twice a fixed one)."""
    implicit, dt = data.get("implicit_time_step"), data.get("run_time_step")
    if not implicit or not dt:
        return []
    return [f"  hint                simulation.integrator.method: implicit takes "
            f"{implicit * 1e3:.3f} ms",
            f"                      steps here, {implicit / dt:.1f}x the fixed step; each costs "
            "about",
            "                      twice a fixed one (docs/verification/implicit.md)"]


def register(app: typer.Typer) -> None:
    """Add `validate` to `app` (once)."""
    add_command(app, COMMAND_NAME, validate)
