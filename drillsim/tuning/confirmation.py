"""Dynamic confirmation of a fit (`tune-friction --confirm`): the dynamic model at a few
depths with the fitted friction, against the static soft-string prediction."""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

import numpy as np

from drillsim.params import build_bundle, hole_depth
from drillsim.tuning.depths import bundle_at_depth, string_at_depth
from drillsim.tuning.report import fitted_friction

if TYPE_CHECKING:
    from drillsim.tuning.workflow import TuneOutcome


def confirm(outcome: TuneOutcome, n_depths: int = 3, duration: float = 40.0) -> list[dict]:
    """Re-run the dynamic model at a few depths with the fitted friction and compare its
    time-averaged hookload / surface torque (last half of the run) with the static
    soft-string prediction at the same friction.

    Trips (pick-up, slack-off) run without rotation at the plan's trip speed; rotating
    off bottom at the plan's surface rpm (the median logged rpm for drilling logs, whose
    channels are confirmed off bottom: the bit-rock model is not part of the fit).
    """
    from drillsim import layout as L
    from drillsim.model import build_model
    from drillsim.simulation import make_solver
    from drillsim.torque_drag import torque_drag

    plan = outcome.plan
    traj = outcome.trajectory
    v = outcome.fit.values
    obs = outcome.obs
    chans = obs.channels()
    modes = []
    if "pick_up_hookload" in chans:
        modes.append("pick_up")
    if "slack_off_hookload" in chans:
        modes.append("slack_off")
    if set(chans) & {"rotating_hookload", "off_bottom_torque", "hookload", "surface_torque"}:
        modes.append("rotating_off_bottom")
    hd = hole_depth(plan)
    qs = np.linspace(0.2, 1.0, n_depths) if n_depths > 1 else np.array([1.0])
    depths = np.unique(np.round(np.quantile(obs.depth, qs), 1))
    rpm = plan.operation.surface_rpm
    if np.isfinite(obs.rpm).any():
        rpm = float(np.nanmedian(obs.rpm))
    if rpm <= 0:
        rpm = 60.0
    wellbore = []
    for section in plan.wellbore:
        wellbore.append(section.model_copy(
            update={"friction": _friction(*fitted_friction(section, v))}))
    out = []
    for depth in depths:
        depth = float(min(depth, hd - 5.0))
        for mode in modes:
            base = string_at_depth(plan, depth)
            op = base.operation.model_copy(update={
                "mode": mode, "bit_depth": depth,
                "surface_rpm": 0.0 if mode in ("pick_up", "slack_off") else rpm})
            sim = base.simulation.model_copy(update={"duration": duration})
            td_cfg = base.top_drive.model_copy(update={"model": "prescribed"})
            rig = base.rig.model_copy(update={"block_weight": max(v["block_weight"], 0.0)})
            p2 = base.model_copy(update={"operation": op, "simulation": sim, "wellbore": wellbore,
                                         "top_drive": td_cfg, "rig": rig})
            t0 = time.perf_counter()
            bundle = build_bundle(p2, traj, depth=depth)
            model = build_model(p2, traj, bundle)
            solver = make_solver(model)[0]
            solver.initial_sample()
            chunk = solver.run_chunk(int(round(duration / solver.sample_interval)))
            t = chunk.time
            w = t > 0.5 * duration
            hl = float(chunk.out[L.O_HOOKLOAD, w].mean())
            tq = float(chunk.out[L.O_SURF_TORQUE, w].mean())
            # static at the window's mean bit depth (the bit moves while tripping)
            t_mid = float(t[w].mean())
            speed = p2.operation.trip_speed
            shift = -speed * t_mid if mode == "pick_up" else (speed * t_mid if mode == "slack_off"
                                                              else 0.0)
            d_mid = min(depth + shift, hd)
            b_mid = bundle_at_depth(p2, traj, d_mid)
            st = torque_drag(b_mid, block_weight=rig.block_weight)
            static_hl = {"pick_up": st.pick_up_hookload, "slack_off": st.slack_off_hookload,
                         "rotating_off_bottom": st.rotating_hookload}[mode]
            row = {"depth": depth, "mode": mode, "dynamic_hookload": hl,
                   "static_hookload": float(static_hl),
                   "hookload_difference": hl - float(static_hl),
                   "hookload_relative_difference": (hl - float(static_hl)) / float(static_hl),
                   "wall_time_s": time.perf_counter() - t0}
            if mode == "rotating_off_bottom":
                omega = rpm * 2 * math.pi / 60
                viscous = p2.simulation.torsional_damping_per_length * float(
                    b_mid.md_bottom[-1] - b_mid.md_top[0]) * omega
                row.update({"dynamic_torque": tq, "static_torque": float(st.off_bottom_torque),
                            "viscous_torque": viscous,
                            "torque_difference": tq - float(st.off_bottom_torque),
                            "torque_difference_less_viscous":
                                tq - float(st.off_bottom_torque) - viscous,
                            "rpm": rpm})
            out.append(row)
    return out


def _friction(static, kinetic):
    from drillsim.config.schema import Friction

    return Friction(static=static, kinetic=kinetic)
