"""The whole tuning of one field file: select the observations, check their depths,
build the forward model, fit, and (with a validation range) predict held-out rows."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from drillsim.fielddata import FieldData
from drillsim.tuning.fit import FitOptions, FitResult, Fitter, channel_stats
from drillsim.tuning.forward import MAX_EXACT_DEPTHS, ForwardModel
from drillsim.tuning.observations import Observations, check_depths, select_observations
from drillsim.tuning.report import sanity_notes


@dataclass
class TuneOutcome:
    fit: FitResult
    model: ForwardModel
    obs: Observations
    fitter: Fitter
    plan: object
    trajectory: object
    validation: dict | None = None
    validation_model: ForwardModel | None = None
    notes: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)


def tune(plan, trajectory, data: FieldData, options: FitOptions | None = None, *,
         depth_range=None, validate_range=None, min_rpm: float = 10.0, min_wob: float = 0.0,
         stale_run: int = 5, channels=None, segment_length=None,
         progress=None) -> TuneOutcome:
    """Select the observations, fit, and (with `validate_range`) predict held-out rows.
    `progress(done, total)` follows the building of the string at each depth."""
    options = options or FitOptions()
    t0 = time.perf_counter()
    obs = select_observations(data, depth_range=depth_range, min_rpm=min_rpm, min_wob=min_wob,
                              stale_run=stale_run, channels=channels)
    check_depths(obs, plan, trajectory, data.path)
    t1 = time.perf_counter()
    model = ForwardModel(plan, trajectory, obs, segment_length, progress)
    t2 = time.perf_counter()
    fitter = Fitter(model, options)
    fit = fitter.run()
    t3 = time.perf_counter()
    outcome = TuneOutcome(fit, model, obs, fitter, plan, trajectory,
                          timings={"read_select": t1 - t0, "bundles": t2 - t1, "fit": t3 - t2})
    outcome.notes += obs.selection.notes
    if model.depth_grid is not None:
        outcome.notes.append(
            f"{obs.n} observations at more than {MAX_EXACT_DEPTHS} distinct bit depths: the "
            f"string is modelled at their nearest multiple of {model.depth_grid:g} m "
            f"({model.depth_set.depths.size} depths; a hookload error of about "
            f"{400 * model.depth_grid / 2:.0f} N at 400 N/m)")
    outcome.notes += sanity_notes(data, plan, model, fit)
    if validate_range is not None:
        vobs = select_observations(data, depth_range=validate_range, min_rpm=min_rpm,
                                   min_wob=min_wob, stale_run=stale_run, channels=channels)
        check_depths(vobs, plan, trajectory, data.path)
        vmodel = ForwardModel(plan, trajectory, vobs, segment_length, progress)
        v = fit.values
        pred = vmodel.predict(v["mu_cased"], v["mu_open"], v["block_weight"],
                              v["bit_torque_coefficient"], v["torque_offset"])
        r = vobs.value - pred
        outcome.validation = {
            "depth_range": list(validate_range),
            "n_points": vobs.n,
            "n_dropped": vobs.selection.n_dropped,
            "rms_residual": {c: s["rms"] for c, s in channel_stats(vobs, r, vobs.value).items()},
            "residuals": channel_stats(vobs, r, vobs.value),
            "prediction": pred,
            "residual": r,
        }
        outcome.validation_model = vmodel
    return outcome
