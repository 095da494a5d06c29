"""Plots of a fit: the broomstick (measured over model curves for a fan of friction
factors) for tripping data, measured and fitted torque and hookload against depth for
drilling logs."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from drillsim.tuning.depths import DepthSet
from drillsim.tuning.observations import (
    BROOMSTICK_CHANNELS,
    CHANNEL_LABEL,
    DRILLING_CHANNELS,
    HOOKLOAD_CHANNELS,
)

if TYPE_CHECKING:
    from drillsim.tuning.workflow import TuneOutcome


def plot(outcome: TuneOutcome, path: Path | str, fan=(0.1, 0.2, 0.3, 0.4, 0.5)) -> Path:
    """Broomstick (measured over model curves for a fan of friction factors, the fit
    highlighted) for tripping data; measured and fitted torque and hookload against depth
    for drilling logs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    obs = outcome.obs
    chans = obs.channels()
    broom = [c for c in chans if c in BROOMSTICK_CHANNELS]
    drill = [c for c in chans if c in DRILLING_CHANNELS]
    panels = []
    if broom:
        if any(c in HOOKLOAD_CHANNELS for c in broom):
            panels.append("broom_hook")
        if "off_bottom_torque" in broom:
            panels.append("broom_torque")
    if drill:
        if "surface_torque" in drill:
            panels.append("drill_torque")
        if "hookload" in drill:
            panels.append("drill_hook")
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 6.5), squeeze=False)
    axes = axes[0]
    v = outcome.fit.values
    for ax, panel in zip(axes, panels):
        if panel.startswith("broom"):
            _broom_panel(ax, outcome, panel, fan)
        else:
            _drill_panel(ax, outcome, panel)
    title = f"{outcome.plan.name}: mu_cased {_fmt_mu(outcome, 'mu_cased')}, " \
            f"mu_open {_fmt_mu(outcome, 'mu_open')}"
    if "block_weight" in outcome.fit.names:
        title += f", block {v['block_weight'] / 1e3:.1f} kN"
    if "bit_torque_coefficient" in outcome.fit.names:
        title += f", bit coef. {v['bit_torque_coefficient']:.3f}"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _fmt_mu(outcome, name):
    v = outcome.fit.values[name]
    se = outcome.fit.stderr.get(name)
    return f"{v:.3f} ± {se:.3f}" if se is not None else f"{v:.3f} (held)"


def _broom_panel(ax, outcome: TuneOutcome, panel: str, fan) -> None:
    obs = outcome.obs
    v = outcome.fit.values
    lo, hi = float(obs.depth.min()), float(obs.depth.max())
    grid = np.linspace(lo, hi, 60)
    ds = DepthSet(outcome.plan, outcome.trajectory, grid, outcome.model.segment_length)
    idx = np.arange(grid.size)
    zero = np.zeros(grid.size)
    T_rot, A_c, A_o = ds.rotating(idx, zero)
    bw = v["block_weight"]
    if panel == "broom_hook":
        for k, mu in enumerate(fan):
            pu = ds.trip(idx, zero, mu, mu, +1.0) + bw
            so = ds.trip(idx, zero, mu, mu, -1.0) + bw
            ax.plot(pu / 1e3, grid, color="0.7", lw=0.8)
            ax.plot(so / 1e3, grid, color="0.7", lw=0.8, ls="--")
            ax.annotate(f"{mu:g}", (pu[-1] / 1e3, grid[-1]), fontsize=7, color="0.4")
            ax.annotate(f"{mu:g}", (so[-1] / 1e3, grid[-1]), fontsize=7, color="0.4")
        pu = ds.trip(idx, zero, v["mu_cased"], v["mu_open"], +1.0) + bw
        so = ds.trip(idx, zero, v["mu_cased"], v["mu_open"], -1.0) + bw
        ax.plot(pu / 1e3, grid, color="C3", lw=2, label="fit: pick-up")
        ax.plot(so / 1e3, grid, color="C0", lw=2, label="fit: slack-off")
        ax.plot((T_rot + bw) / 1e3, grid, color="k", lw=1.2, label="rotating (no friction)")
        for c, marker, color in (("pick_up_hookload", "^", "C3"),
                                 ("slack_off_hookload", "v", "C0"),
                                 ("rotating_hookload", "o", "k")):
            m = obs.channel == c
            if m.any():
                ax.plot(obs.value[m] / 1e3, obs.depth[m], marker, ms=3, color=color,
                        mfc="none", alpha=0.7, label=f"measured {CHANNEL_LABEL[c]}")
        ax.set_xlabel("hookload, kN")
        ax.set_title("broomstick: hookload (grey: mu = " + ", ".join(f"{m:g}" for m in fan)
                     + ")", fontsize=9)
    else:
        for mu in fan:
            ax.plot(mu * (A_c + A_o) / 1e3, grid, color="0.7", lw=0.8)
            ax.annotate(f"{mu:g}", (mu * (A_c[-1] + A_o[-1]) / 1e3, grid[-1]), fontsize=7,
                        color="0.4")
        ax.plot((v["mu_cased"] * A_c + v["mu_open"] * A_o) / 1e3, grid, color="C2", lw=2,
                label="fit")
        m = obs.channel == "off_bottom_torque"
        ax.plot(obs.value[m] / 1e3, obs.depth[m], "o", ms=3, color="C2", mfc="none",
                alpha=0.7, label="measured")
        ax.set_xlabel("off-bottom torque, kN m")
        ax.set_title("broomstick: rotating off-bottom torque", fontsize=9)
    ax.set_ylabel("bit depth, m MD")
    ax.invert_yaxis()
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")


def _drill_panel(ax, outcome: TuneOutcome, panel: str) -> None:
    obs = outcome.obs
    fit = outcome.fit
    model = outcome.model
    v = fit.values
    chan = "surface_torque" if panel == "drill_torque" else "hookload"
    scale = 1e3
    m = obs.channel == chan
    order = np.argsort(obs.depth[m])
    d = obs.depth[m][order]
    ax.plot(obs.value[m][order] / scale, d, ".", ms=3, color="0.5", label="measured")
    ax.plot(fit.prediction[m][order] / scale, d, "-", lw=1.2, color="C3", label="fitted model")
    if chan == "surface_torque":
        fr = model.friction_torque(v["mu_cased"], v["mu_open"])[m][order]
        ax.plot(fr / scale, d, "-", lw=1.0, color="C2", label="of which string friction")
    val = outcome.validation
    if val is not None and outcome.validation_model is not None:
        vo = outcome.validation_model.obs
        vm = vo.channel == chan
        vord = np.argsort(vo.depth[vm])
        vd = vo.depth[vm][vord]
        ax.plot(vo.value[vm][vord] / scale, vd, ".", ms=3, color="0.75",
                label="held-out (validation)")
        ax.plot(val["prediction"][vm][vord] / scale, vd, "-", lw=1.2, color="C1",
                label=f"predicted, RMS {val['rms_residual'].get(chan, float('nan')) / scale:.2f}")
        if vd.size:
            ax.axhspan(vd.min(), vd.max(), color="C1", alpha=0.06)
    rms = fit.stats[chan]["rms"] / scale
    unit = "kN m" if chan == "surface_torque" else "kN"
    ax.set_xlabel(f"{CHANNEL_LABEL[chan]}, {unit}")
    ax.set_title(f"drilling log: {CHANNEL_LABEL[chan]} (fit RMS {rms:.2f} {unit})", fontsize=9)
    ax.set_ylabel("bit depth, m MD")
    ax.invert_yaxis()
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
