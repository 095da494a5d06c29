"""What a fit reports: the JSON result, the YAML wellbore snippet and the --set
overrides with the fitted friction, and sanity notes on the data."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from drillsim.fielddata import FieldData
from drillsim.params import section_friction
from drillsim.tuning.fit import FitResult
from drillsim.tuning.forward import ForwardModel
from drillsim.tuning.observations import BROOMSTICK_CHANNELS, DRILLING_CHANNELS, Observations

if TYPE_CHECKING:
    from drillsim.tuning.workflow import TuneOutcome


def sanity_notes(data: FieldData, plan, model: ForwardModel, fit: FitResult) -> list[str]:
    """Hints that the data and the plan may not match: the logged mud density against
    the plan's, a channel whose residuals are as large as its values (a unit error)."""
    notes = []
    if data.has("mud_density"):
        rho = data.values["mud_density"]
        rho = rho[np.isfinite(rho)]
        if rho.size:
            med = float(np.median(rho))
            if abs(med / plan.fluid.density - 1.0) > 0.03:
                notes.append(f"the log's median mud density {med:.0f} kg/m3 differs from the "
                             f"plan's {plan.fluid.density:.0f} kg/m3 by more than 3 %")
    for c, s in fit.stats.items():
        if s["relative_rms"] > 0.5:
            notes.append(f"{c}: the RMS residual is {s['relative_rms']:.0%} of the measured "
                         "values; check the column's unit and the plan's string")
    return notes


def fitted_friction(section, values: dict[str, float]) -> tuple[float, float]:
    """(static, kinetic) friction of a wellbore section with the fitted kinetic factor.

    mu_s = min(r mu_k, 2),  r = the plan's static / kinetic ratio (1.2 when the plan's
    kinetic factor is 0)
    """
    mu_k = values["mu_cased"] if section.type == "cased" else values["mu_open"]
    s_plan, k_plan = section_friction(section)
    ratio = s_plan / k_plan if k_plan > 0 else 1.2
    # mu_s = min(r mu_k, 2)
    return min(ratio * mu_k, 2.0), mu_k


def yaml_snippet(plan, fit: FitResult) -> str:
    """Wellbore sections with the fitted kinetic friction (static keeps the plan's ratio
    to kinetic, 1.2 by default), ready to paste over the plan's `wellbore:`."""
    lines = ["wellbore:"]
    for section in plan.wellbore:
        mu_s, mu_k = fitted_friction(section, fit.values)
        size = (f"inner_diameter: {section.inner_diameter:.5g}" if section.type == "cased"
                else f"diameter: {section.diameter:.5g}")
        lines.append(
            f"  - {{type: {section.type}, bottom_md: {section.bottom_md:g}, {size}, "
            f"friction: {{static: {mu_s:.3f}, kinetic: {mu_k:.3f}}}}}")
    return "\n".join(lines)


def set_overrides(plan, fit: FitResult) -> list[str]:
    """``--set`` options that put the fitted friction into the plan, one per section."""
    out = []
    for i, section in enumerate(plan.wellbore):
        mu_s, mu_k = fitted_friction(section, fit.values)
        out.append(f"wellbore.{i}.friction={{static: {mu_s:.3f}, kinetic: {mu_k:.3f}}}")
    return out


def result_dict(outcome: TuneOutcome) -> dict:
    """The JSON report (SI units)."""
    fit = outcome.fit
    obs = outcome.obs
    sel = obs.selection
    v = fit.values
    names = fit.names
    fitted_mu_c = "mu_cased" in names or "mu" in names
    fitted_mu_o = "mu_open" in names or "mu" in names
    d = {
        "mu_cased": v["mu_cased"] if (outcome.model.has_cased or fitted_mu_c) else None,
        "mu_open": v["mu_open"] if (outcome.model.has_open or fitted_mu_o) else None,
        "mu_cased_stderr": fit.stderr.get("mu_cased"),
        "mu_open_stderr": fit.stderr.get("mu_open"),
        "mu_tied": "mu" in names or "mu" in fit.fixed,
    }
    if "block_weight" in names:
        d["block_weight"] = v["block_weight"]
        d["block_weight_stderr"] = fit.stderr["block_weight"]
    if "bit_torque_coefficient" in names:
        d["bit_torque_coefficient"] = v["bit_torque_coefficient"]
        d["bit_torque_coefficient_stderr"] = fit.stderr["bit_torque_coefficient"]
    if "torque_offset" in names:
        d["torque_offset"] = v["torque_offset"]
        d["torque_offset_stderr"] = fit.stderr["torque_offset"]
    d.update({
        "fitted": names,
        "held": {k: val for k, val in fit.fixed.items() if k != "mu"},
        "held_reason": fit.held_reason,
        "correlation": {"parameters": names, "matrix": fit.correlation.tolist()},
        "stderr_serial_factor": fit.serial_factor,
        "residual_lag1_autocorrelation": fit.lag1,
        "stderr_serial": {k: s * fit.serial_factor for k, s in fit.stderr.items()},
        "rms_residual": {c: s["rms"] for c, s in fit.stats.items()},
        "residuals": fit.stats,
        "sigma": fit.sigma,
        "loss": outcome.fitter.opt.loss,
        "channels": obs.channels(),
        "kind": _kind(obs),
        "n_points": obs.n,
        "n_rows": sel.n_rows,
        "n_used_rows": sel.n_used_rows,
        "n_dropped": sel.n_dropped,
        "dropped": sel.dropped,
        "n_excluded": sel.n_excluded,
        "n_missing_values": sel.n_missing_values,
        "depth_min": float(obs.depth.min()),
        "depth_max": float(obs.depth.max()),
        "n_depths": int(outcome.model.depth_set.depths.size),
        "converged": fit.converged,
        "message": fit.message,
        "nfev": fit.nfev,
        "wall_time_s": fit.wall_time,
        "timings_s": outcome.timings,
        "warnings": fit.warnings,
        "notes": outcome.notes,
        "yaml_snippet": yaml_snippet(outcome.plan, fit),
        "set_overrides": set_overrides(outcome.plan, fit),
    })
    if outcome.validation is not None:
        val = {k: x for k, x in outcome.validation.items() if k not in ("prediction", "residual")}
        d["validation"] = val
    return d


def _kind(obs: Observations) -> str:
    """"broomstick", "drilling" or "broomstick+drilling": the kinds of channel fitted."""
    chans = set(obs.channels())
    kinds = []
    if chans & set(BROOMSTICK_CHANNELS):
        kinds.append("broomstick")
    if chans & set(DRILLING_CHANNELS):
        kinds.append("drilling")
    return "+".join(kinds)
