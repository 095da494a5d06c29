"""The time-based broomstick: the moving hookload samples of each trip against bit depth,
coloured by trip, over the model lines of the fitted friction and of plus and minus one
standard error (block weight of the trip added), and the residuals against time."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from drillsim.tuning.depths import DepthSet
from drillsim.tuning.timelog import PICK_UP

if TYPE_CHECKING:
    from drillsim.tuning.trips_workflow import TimeLogOutcome


def _model_line(outcome: TimeLogOutcome, k: int, mu: float, depths: np.ndarray) -> np.ndarray:
    """s T_top(mu) + B of trip k at `depths` with the string of its first sample, N."""
    model = outcome.model
    smp = outcome.samples
    fit = outcome.fit
    epoch = int(model.epoch[np.flatnonzero(smp.trip == k)[0]])
    plan = model.epochs[epoch].plan
    ds = DepthSet(plan, model.trajectory, depths, model.segment_length)
    sign = 1.0 if smp.trips[k].channel == PICK_UP else -1.0
    T = ds.trip(np.arange(depths.size), np.zeros(depths.size), mu, fit.values["mu_open"], sign)
    if f"block_weight_trip_{k + 1}" in fit.values:
        block = fit.values[f"block_weight_trip_{k + 1}"]
    elif isinstance(outcome.block, str):
        block = smp.trips[k].block_weight
    else:
        block = float(outcome.block)
    return block + fit.values["mass_scale"] * T


def plot_time_log(outcome: TimeLogOutcome, path: Path | str) -> Path:
    """Write the time-based broomstick figure to `path`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    smp = outcome.samples
    fit = outcome.fit
    mu = fit.values["mu_cased"]
    se = fit.stderr["mu_cased"]
    fig, (ax, axr) = plt.subplots(1, 2, figsize=(12, 6.5), gridspec_kw={"width_ratios": [3, 2]})
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    idx = np.flatnonzero(fit.mask)
    for j, k in enumerate(outcome.used_trips):
        c = colours[j % len(colours)]
        tr = smp.trips[k]
        m = smp.trip == k
        label = f"trip {tr.number}: {tr.direction}, {tr.depth_from:.0f}-{tr.depth_to:.0f} m"
        ax.plot(smp.hookload[m] / 1e3, smp.depth[m], "o", ms=3.5, color=c, label=label)
        lo, hi = float(smp.depth[m].min()), float(smp.depth[m].max())
        grid = np.linspace(lo, hi, 25)
        for value, style in ((mu, "-"), (max(mu - se, 0.0), ":"), (mu + se, ":")):
            ax.plot(_model_line(outcome, k, value, grid) / 1e3, grid, style, color=c, lw=1.2)
        in_fit = smp.trip[idx] == k
        hours = (smp.time[idx][in_fit] - smp.time[idx].min()) / 3600.0
        axr.plot(hours, fit.residual[in_fit] / 1e3, "o", ms=3, color=c, label=f"trip {tr.number}")
    ax.invert_yaxis()
    ax.set_xlabel("hookload, kN (block weight included)")
    ax.set_ylabel("bit depth, m MD")
    ax.set_title(f"mu_cased {mu:.3f} +- {se:.3f} (dotted: +- 1 s.e.), mass scale "
                 f"{fit.values['mass_scale']:.3f}", fontsize=10)
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    axr.axhline(0.0, color="k", lw=0.8)
    axr.set_xlabel("time since the first sample used, h")
    axr.set_ylabel("measured - model, kN")
    axr.set_title(f"residuals: RMS {fit.rms / 1e3:.1f} kN", fontsize=10)
    axr.grid(alpha=0.3)
    fig.suptitle(f"{outcome.plan.name}: time-based broomstick", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
