"""tune-friction on a rig time log: find the trips, attach the string to each sample,
fit (all trips, pick-up only, slack-off only), measure the adequacy terms, and report.

`tune_time_log` is the whole run; `time_log_report` the `--json` object (SI) and
`format_time_log_report` the readable table.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from datetime import UTC, datetime

import numpy as np

from drillsim.errors import FieldDataError
from drillsim.fielddata import FieldData, is_iso_time
from drillsim.tuning.report import set_overrides, yaml_snippet
from drillsim.tuning.timelog import PICK_UP, SLACK_OFF, TripOptions, TripSamples, find_trips
from drillsim.tuning.trips import (
    TripFit,
    TripModel,
    adequacy,
    assign_epochs,
    fit_trips,
    per_trip,
    string_epochs,
)


@dataclass
class TimeLogOutcome:
    samples: TripSamples
    model: TripModel
    fit: TripFit
    pick_up: TripFit | None  # one direction, mass scale held at the all-trips value
    slack_off: TripFit | None
    pick_up_free: TripFit | None  # one direction, mass scale fitted too
    slack_off_free: TripFit | None
    adequacy: dict
    block: str | float
    used_trips: list[int]  # 0-based indices into samples.trips
    plan: object
    data: FieldData
    timings: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


def parse_trips(text, n_found: int, path) -> list[int] | None:
    """'1,2,4' (numbers of the trips found, from 1) -> 0-based indices; None for all."""
    if text is None or (isinstance(text, str) and not text.strip()):
        return None
    items = text.split(",") if isinstance(text, str) else list(text)
    out = []
    for item in items:
        try:
            k = int(str(item).strip())
        except ValueError:
            raise FieldDataError(f"--trips {text!r}: expected trip numbers such as 1,2,4") from None
        if not 1 <= k <= n_found:
            raise FieldDataError(f"--trips {text!r}: {path} has {n_found} trip(s), numbered "
                                 f"1-{n_found}; {k} is not one of them")
        out.append(k - 1)
    return sorted(set(out))


def tune_time_log(plan, trajectory, data: FieldData, *, block: str | float = "slips",
                  trips=None, trip_options: TripOptions | None = None,
                  segment_length=None) -> TimeLogOutcome:
    """The whole friction fit of a rig time log (module docstring)."""
    t0 = time.perf_counter()
    samples = find_trips(data, trip_options)
    chosen = parse_trips(trips, len(samples.trips), data.path)
    used = chosen if chosen is not None else list(range(len(samples.trips)))
    epoch = assign_epochs(samples, plan, trajectory, data.path)
    t1 = time.perf_counter()
    model = TripModel(plan, trajectory, samples, epoch, segment_length)
    t2 = time.perf_counter()
    mask = np.isin(samples.trip, used)
    fit = fit_trips(model, mask, block=block, label="all trips")
    pu_mask = mask & (samples.channel == PICK_UP)
    so_mask = mask & (samples.channel == SLACK_OFF)
    notes = []
    iso_log = is_iso_time(data.columns["time"])
    for k, change in enumerate(plan.string_changes or []):
        if isinstance(change.from_time, str) != iso_log:
            notes.append(
                f"string_changes.{k}.from_time is {'an ISO time' if not iso_log else 'in s'} "
                f"but the log's time column {data.columns['time'].header!r} is "
                f"{'in s' if not iso_log else 'ISO 8601'}: both are compared as s since "
                "1970-01-01T00:00:00Z")
            break
    one_way: dict[str, TripFit | None] = {}
    for name, m in (("pick-up", pu_mask), ("slack-off", so_mask)):
        if m.sum() > 10:
            one_way[name] = fit_trips(model, m, block=block, label=f"{name} only",
                                      mass_scale=fit.values["mass_scale"])
            one_way[name + " free"] = fit_trips(model, m, block=block,
                                                label=f"{name} only, own mass")
        else:
            notes.append(f"no {name}-only fit: {int(m.sum())} {name} sample(s)")
    extra = adequacy(model, fit, block)
    t3 = time.perf_counter()
    if samples.rejected_trips:
        notes.append(f"{len(samples.rejected_trips)} candidate trip(s) not used (too short, "
                     "too few samples, or rotating / circulating): see rejected_trips")
    return TimeLogOutcome(samples, model, fit, one_way.get("pick-up"), one_way.get("slack-off"),
                          one_way.get("pick-up free"), one_way.get("slack-off free"), extra,
                          block, used, plan, data, timings={"read_find": t1 - t0, "bundles": t2 - t1,
                                         "fits": t3 - t2}, notes=notes)


def _stamp(data: FieldData, t: float):
    """A time as the log wrote it: ISO 8601 for a stamp column, else s."""
    if is_iso_time(data.columns["time"]):
        return datetime.fromtimestamp(t, UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    return float(t)


def _fit_dict(fit: TripFit) -> dict:
    names = fit.names
    return {
        "label": fit.label,
        "mu_cased": fit.values["mu_cased"],
        "mu_cased_stderr": fit.stderr["mu_cased"],
        "mu_cased_stderr_serial": fit.stderr_serial("mu_cased"),
        "mass_scale": fit.values["mass_scale"],
        "mass_scale_stderr": fit.stderr.get("mass_scale"),
        "mass_scale_held": "mass_scale" not in names,
        "correlation_mu_cased_mass_scale": fit.corr("mu_cased", "mass_scale"),
        "rms_residual": fit.rms,
        "n_points": int(fit.mask.sum()),
        "stderr_serial_factor": fit.serial_factor,
        "residual_lag1_autocorrelation": fit.lag1,
        "values": {n: fit.values[n] for n in names},
        "stderr": {n: fit.stderr[n] for n in names},
        "converged": fit.converged,
    }


def time_log_report(out: TimeLogOutcome) -> dict:
    """The JSON report (SI units) of a time-log fit."""
    smp = out.samples
    fit = out.fit
    data = out.data
    chan = smp.channel[fit.mask]
    rms = {}
    for c in (PICK_UP, SLACK_OFF):
        m = chan == c
        if m.any():
            rms[c] = float(np.sqrt(np.mean(fit.residual[m] ** 2)))
    stats = {s["trip"]: s for s in per_trip(out.model, fit)}
    epochs = string_epochs(out.plan)
    trips = []
    for k, tr in enumerate(smp.trips):
        in_trip = smp.trip == k
        ep = sorted(set(out.model.epoch[in_trip].tolist()))
        d = {
            "trip": tr.number, "direction": tr.direction, "channel": tr.channel,
            "start_time": _stamp(data, tr.start_time), "end_time": _stamp(data, tr.end_time),
            "start_line": tr.start_line, "end_line": tr.end_line,
            "depth_from": tr.depth_from, "depth_to": tr.depth_to,
            "n_strokes": tr.n_strokes, "n_samples": tr.n_samples,
            "median_speed": tr.median_speed, "block_weight_slips": tr.block_weight,
            "n_slips_samples": tr.n_slips_samples, "used": k in out.used_trips,
            "string": [epochs[e].where for e in ep],
        }
        if tr.number in stats:
            d["bias"] = stats[tr.number]["bias"]
            d["rms_residual"] = stats[tr.number]["rms"]
        if f"block_weight_trip_{tr.number}" in fit.values:
            d["block_weight_fitted"] = fit.values[f"block_weight_trip_{tr.number}"]
            d["block_weight_fitted_stderr"] = fit.stderr[f"block_weight_trip_{tr.number}"]
        trips.append(d)
    adequacy_out = {k: dict(v) for k, v in out.adequacy.items()}
    called = [k for k, v in adequacy_out.items() if v["called_for"]]
    report = {
        "kind": "time log",
        "mu_cased": fit.values["mu_cased"],
        "mu_cased_stderr": fit.stderr["mu_cased"],
        "mu_cased_stderr_serial": fit.stderr_serial("mu_cased"),
        "mu_open": fit.values["mu_open"] if "mu_open" in fit.names else None,
        "mu_open_stderr": fit.stderr.get("mu_open"),
        "mass_scale": fit.values["mass_scale"],
        "mass_scale_stderr": fit.stderr["mass_scale"],
        "correlation_mu_cased_mass_scale": fit.corr("mu_cased", "mass_scale"),
        "block_weight_source": out.block if isinstance(out.block, str) else "held",
        "block_weight_held": None if isinstance(out.block, str) else float(out.block),
        "rms_residual": rms,
        "rms_residual_total": fit.rms,
        "n_points": int(fit.mask.sum()),
        "fitted": fit.names,
        "held": {} if "mu_open" in fit.names else {"mu_open": fit.values["mu_open"]},
        "held_reason": ({} if "mu_open" in fit.names else
                        {"mu_open": "no open hole along the string at the sampled depths"}),
        "correlation": {"parameters": fit.names, "matrix": fit.correlation.tolist()},
        "stderr_serial_factor": fit.serial_factor,
        "residual_lag1_autocorrelation": fit.lag1,
        "sigma": fit.sigma,
        "pick_up_only": _fit_dict(out.pick_up) if out.pick_up else None,
        "slack_off_only": _fit_dict(out.slack_off) if out.slack_off else None,
        "pick_up_only_own_mass": _fit_dict(out.pick_up_free) if out.pick_up_free else None,
        "slack_off_only_own_mass": _fit_dict(out.slack_off_free) if out.slack_off_free else None,
        "adequacy": adequacy_out,
        "adequacy_summary": (("the data call for " + " and ".join(called)) if called else
                             "neither a trip-speed term nor a hoisting drag offset is called "
                             "for"),
        "trips": trips,
        "trips_used": [k + 1 for k in out.used_trips],
        "rejected_trips": smp.rejected_trips,
        "n_rows": smp.n_rows,
        "n_hookload_samples": smp.n_hookload_samples,
        "samples": smp.counts,
        "n_samples_found": smp.n,
        "n_tally_resets": smp.n_tally_resets,
        "slips_level": smp.slips_level,
        "slips_threshold": smp.slips_threshold,
        "depth_min": float(smp.depth[fit.mask].min()),
        "depth_max": float(smp.depth[fit.mask].max()),
        "converged": fit.converged,
        "message": "converged" if fit.converged else "least squares did not converge",
        "warnings": list(fit.warnings) + [w for f in (out.pick_up, out.slack_off,
                                                       out.pick_up_free, out.slack_off_free)
                                           if f is not None for w in f.warnings],
        "notes": list(out.notes),
        "timings_s": out.timings,
        "wall_time_s": float(sum(out.timings.values())),
        "yaml_snippet": yaml_snippet(out.plan, fit),
        "set_overrides": set_overrides(out.plan, fit),
    }
    return report


def format_time_log_report(d: dict) -> str:
    """The readable table of a time-log fit."""
    kn = 1e-3
    lines = [f"friction fit: time log, {d['n_points']} moving hookload samples in "
             f"{len(d['trips_used'])} trip(s) ({d['depth_min']:.0f}-{d['depth_max']:.0f} m)"]
    lines.append(f"  rows: {d['n_rows']} read, {d['n_hookload_samples']} hookload samples, "
                 f"{d['n_tally_resets']} tally resets removed; in-slips level "
                 f"{d['slips_level'] * kn:.0f} kN (threshold {d['slips_threshold'] * kn:.0f} kN)")
    lines.append("  samples: " + ", ".join(f"{k}: {v}" for k, v in d["samples"].items()))
    lines.append("")
    lines.append(f"  {'trip':<5}{'direction':<22}{'start':<22}{'depth m':>16}{'n':>5}"
                 f"{'v m/s':>7}{'block kN':>10}{'bias kN':>9}{'RMS kN':>8}")
    for t in d["trips"]:
        bias = f"{t['bias'] * kn:9.1f}" if "bias" in t else f"{'-':>9}"
        rms = f"{t['rms_residual'] * kn:8.1f}" if "rms_residual" in t else f"{'unused':>8}"
        lines.append(f"  {t['trip']:<5}{t['direction']:<22}{t['start_time']!s:<22}"
                     f"{t['depth_from']:>7.0f}-{t['depth_to']:<8.0f}{t['n_samples']:>5}"
                     f"{t['median_speed']:>7.2f}{t['block_weight_slips'] * kn:>10.1f}{bias}{rms}")
    lines.append("")
    lines.append(f"  {'fit':<26}{'mu_cased':>10}{'stderr':>9}{'x serial':>10}{'mass scale':>12}"
                 f"{'stderr':>9}{'corr':>7}{'RMS kN':>8}{'n':>5}")

    def row(f):
        held = f.get("mass_scale_held")
        mass_se = f"{'held':>9}" if held else f"{f['mass_scale_stderr']:>9.4f}"
        corr = f"{'-':>7}" if held else f"{(f['correlation_mu_cased_mass_scale'] or 0.0):>7.2f}"
        lines.append(f"  {f['label']:<26}{f['mu_cased']:>10.4f}{f['mu_cased_stderr']:>9.4f}"
                     f"{f['mu_cased_stderr_serial']:>10.4f}{f['mass_scale']:>12.4f}"
                     f"{mass_se}{corr}{f['rms_residual'] * kn:>8.1f}{f['n_points']:>5}")

    row({"label": "all trips", "mu_cased": d["mu_cased"], "mu_cased_stderr": d["mu_cased_stderr"],
         "mu_cased_stderr_serial": d["mu_cased_stderr_serial"], "mass_scale": d["mass_scale"],
         "mass_scale_stderr": d["mass_scale_stderr"],
         "correlation_mu_cased_mass_scale": d["correlation_mu_cased_mass_scale"],
         "rms_residual": d["rms_residual_total"], "n_points": d["n_points"]})
    for key in ("pick_up_only", "slack_off_only", "pick_up_only_own_mass",
                "slack_off_only_own_mass"):
        if d[key]:
            row(d[key])
    lines.append(f"  block weight: {d['block_weight_source']}"
                 + (f" {d['block_weight_held'] * kn:.1f} kN" if d["block_weight_held"] else ""))
    lines.append("")
    lines.append("  adequacy (each term fitted beside mu_cased and the mass scale):")
    for k, a in d["adequacy"].items():
        if not a["identifiable"]:
            lines.append(f"    {k:<18} not identifiable: {a['reason']}")
            continue
        unit, scale = ("kN s/m", kn) if a["unit"] == "N s/m" else ("kN", kn)
        lines.append(f"    {k:<18} {a['value'] * scale:8.2f} {unit} +- "
                     f"{a['stderr_serial'] * scale:.2f}"
                     f" (z {a['z_serial']:+.1f}); RMS {a['rms_residual'] * kn:.1f} kN "
                     f"({100 * a['rms_reduction']:+.1f} %); mu_cased -> {a['mu_cased']:.4f}; "
                     + ("called for" if a["called_for"] else "not called for"
                        + ("" if a["physical_sign"] else " (unphysical sign)")
                        + ("" if a.get("consistent_within_trips", True)
                           else " (not the same sign inside every trip)")))
    lines.append(f"    {d['adequacy_summary']}")
    lines.append("")
    lines.append("  fitted friction for the plan (static keeps the plan's static/kinetic ratio):")
    lines += ["    " + s for s in d["yaml_snippet"].splitlines()]
    if not d["converged"]:
        lines.append(f"  NOT CONVERGED: {d['message']}")
    return "\n".join(lines)
