"""Plain-Python entry points that the CLI calls (STYLE.md item 1, top of the middle layer).

Each takes a LoadedPlan (drillsim.config.loader.load_plan) and returns plain data.
"""

from __future__ import annotations

import numpy as np

from drillsim.errors import ConfigError, Problem
from drillsim.modes import axial_frequencies, torsional_frequencies
from drillsim.params import build_bundle, hole_depth
from drillsim.stability import step_limit
from drillsim.torque_drag import torque_drag
from drillsim.trajectory import trajectory_from_config


def _bundle(loaded):
    plan = loaded.plan
    try:
        trajectory = trajectory_from_config(plan.trajectory, loaded.base_dir)
        bundle = build_bundle(plan, trajectory)
    except ValueError as exc:
        raise ConfigError([Problem("", str(exc))], str(loaded.path)) from None
    return trajectory, bundle


def validate(loaded) -> dict:
    """Derived quantities of a plan (PRODUCT.md `drillsim validate`).

    Builds the dynamic model too, so inputs that validate field by field but cannot run
    (a motor without flow, an unreachable WOB set point, a top drive without an operating
    point, an unreadable force table) are reported here as at `run`.
    """
    from drillsim.model import build_model

    plan = loaded.plan
    trajectory, bundle = _bundle(loaded)
    try:
        build_model(plan, trajectory, bundle, base_dir=loaded.base_dir)
    except ConfigError as exc:
        raise loaded.annotate(exc) from None
    depth = hole_depth(plan)
    end = trajectory.at(depth)
    try:
        limit = step_limit(bundle, plan.rig.hook_mass, plan.rig.drill_line_stiffness,
                           plan.simulation.material_damping_ratio)
        axial = axial_frequencies(bundle, 5).tolist()
        torsional = torsional_frequencies(bundle, 5).tolist()
    except ValueError as exc:  # a string whose modes cannot be computed (as at `run`)
        raise ConfigError([Problem("string", str(exc))], str(loaded.path)) from None
    static = torque_drag(bundle, block_weight=plan.rig.block_weight)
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
        "string_weight_air": float(bundle.weight_air.sum()),
        "string_weight_buoyed": float(bundle.weight_buoyed.sum()),
        "static_hookload": float(static.rotating_hookload),
        "natural_frequencies_axial": axial,
        "natural_frequencies_torsional": torsional,
        "stable_time_step": limit.stable_time_step,
        "default_time_step": limit.default_dt,
    }


def torque_and_drag(loaded, wob: float = 0.0, tob: float = 0.0) -> dict:
    """Static soft-string torque and drag (PRODUCT.md `drillsim torque-drag`)."""
    plan = loaded.plan
    _, bundle = _bundle(loaded)
    r = torque_drag(bundle, wob=wob, tob=tob, block_weight=plan.rig.block_weight)
    return {
        "pick_up_hookload": float(r.pick_up_hookload),
        "slack_off_hookload": float(r.slack_off_hookload),
        "rotating_hookload": float(r.rotating_hookload),
        "off_bottom_torque": float(r.off_bottom_torque),
        "wob": wob,
        "tob": tob,
        "md": r.md.tolist(),
        "axial_force_pick_up": r.axial_force_pick_up.tolist(),
        "axial_force_slack_off": r.axial_force_slack_off.tolist(),
        "axial_force_rotating": r.axial_force_rotating.tolist(),
        "torque_rotating": r.torque_rotating.tolist(),
    }
