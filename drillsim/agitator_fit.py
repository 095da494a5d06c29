"""Agitator flow laws from bench data (MODEL.md 7.1, 7.2): `drillsim fit-agitator`.

A bench (flow-loop) test gives, at several flow rates Q, the valve frequency f, the axial
force amplitude F_a and optionally the tool's pressure drop dp. Such a CSV file
(unit-suffixed columns, converted to SI) is read by `read_bench` (drillsim.fieldfile, the
reader of every table; re-exported here) and this module fits

    f   = c_f Q          (or f = f_0 + c_f Q with ``offset=True``)  -> frequency_per_flow
    F_a = c_F Q^2                                                    -> force_per_flow_squared
    dp  = c_p Q^2        (when the file has a pressure_drop column)

by weighted linear least squares. The default error model is a constant *relative*
error (bench instruments read to a few per cent of the value), so each law is fitted by
iteratively reweighted least squares with weights 1 / model^2; ``noise="absolute"``
uses equal weights. The scale of the errors is estimated from the residuals, so the
standard errors need no assumed noise level: cov = s^2 (X^T W X)^-1 with
s^2 = sum(w r^2) / (n - p).

Library code: raises FieldDataError (exit 2 in the CLI) with a message that says what
to fix; never prints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drillsim.errors import FieldDataError, OutputError
from drillsim.fieldfile import QUANTITIES, BenchData, read_bench  # noqa: F401 (re-exported)

NOISE_MODELS = ("relative", "absolute")
_SYMBOL = {"frequency": "c_f", "force_amplitude": "c_F", "pressure_drop": "c_p"}


# --------------------------------------------------------------------------- fitting
@dataclass
class LawFit:
    """One fitted law y = sum_k beta_k X_k(Q), with its uncertainty and residuals (SI)."""

    quantity: str
    law: str
    parameters: dict[str, float]
    standard_errors: dict[str, float]
    units: dict[str, str]
    fitted: np.ndarray
    residuals: np.ndarray  # observed - fitted
    relative_residuals: np.ndarray  # (observed - fitted) / fitted
    rms_residual: float
    rms_relative_residual: float
    exponent: float | None = None  # power-law exponent of a log-log fit (diagnostic)
    exponent_se: float | None = None

    def as_dict(self) -> dict:
        return {
            "law": self.law,
            "parameters": {k: {"value": v, "standard_error": self.standard_errors[k],
                               "unit": self.units[k]} for k, v in self.parameters.items()},
            "fitted": self.fitted.tolist(),
            "residuals": self.residuals.tolist(),
            "relative_residuals": self.relative_residuals.tolist(),
            "rms_residual": self.rms_residual,
            "rms_relative_residual": self.rms_relative_residual,
            "power_law_exponent": self.exponent,
            "power_law_exponent_se": self.exponent_se,
        }


def weighted_linear_fit(design: np.ndarray, y: np.ndarray, noise: str = "relative",
                        max_iter: int = 50) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least squares y ~ design @ beta. Returns beta, its covariance and the fitted values.

    noise="relative": iteratively reweighted with w = 1 / fitted^2 (constant coefficient
    of variation); "absolute": w = 1. The error scale comes from the weighted residuals.
    """
    if noise not in NOISE_MODELS:
        raise ValueError(f"noise must be one of {NOISE_MODELS}, got {noise!r}")
    n, p = design.shape
    weights = np.ones(n)
    beta = np.zeros(p)
    for _ in range(max_iter if noise == "relative" else 1):
        sw = np.sqrt(weights)
        new, *_ = np.linalg.lstsq(design * sw[:, None], y * sw, rcond=None)
        converged = np.allclose(new, beta, rtol=1e-13, atol=0.0)
        beta = new
        if noise == "relative":
            fitted = design @ beta
            floor = 1e-9 * max(float(np.max(np.abs(fitted))), 1e-300)
            weights = 1.0 / np.maximum(np.abs(fitted), floor) ** 2
        if converged:
            break
    fitted = design @ beta
    sw = np.sqrt(weights)
    a = design * sw[:, None]
    r = (y - fitted) * sw
    dof = n - p
    scale2 = float(r @ r) / dof if dof > 0 else float("nan")
    cov = scale2 * np.linalg.inv(a.T @ a)
    return beta, cov, fitted


def _power_exponent(q: np.ndarray, y: np.ndarray) -> tuple[float | None, float | None]:
    """Slope and standard error of log y against log Q (points with y > 0)."""
    keep = y > 0
    if np.count_nonzero(keep) < 3 or np.unique(q[keep]).size < 3:
        return None, None
    x, z = np.log(q[keep]), np.log(y[keep])
    design = np.column_stack([np.ones_like(x), x])
    beta, cov, _ = weighted_linear_fit(design, z, noise="absolute")
    return float(beta[1]), float(math.sqrt(cov[1, 1]))


def fit_law(quantity: str, q: np.ndarray, y: np.ndarray, power: int, offset: bool,
            name: str, unit: str, y_unit: str, noise: str) -> LawFit:
    columns = [q**power]
    names, units = [name], [unit]
    if offset:
        columns.insert(0, np.ones_like(q))
        names.insert(0, f"{quantity}_offset")
        units.insert(0, y_unit)
    beta, cov, fitted = weighted_linear_fit(np.column_stack(columns), y, noise)
    residuals = y - fitted
    with np.errstate(divide="ignore", invalid="ignore"):
        relative = np.where(fitted != 0, residuals / fitted, np.nan)
    symbol = {"frequency": "f", "force_amplitude": "F_a", "pressure_drop": "dp"}[quantity]
    coef = {"frequency": "c_f", "force_amplitude": "c_F", "pressure_drop": "c_p"}[quantity]
    law = f"{symbol} = {'f_0 + ' if offset else ''}{coef}*Q{'^2' if power == 2 else ''}"
    exponent, exponent_se = (None, None) if offset else _power_exponent(q, y)
    return LawFit(
        quantity=quantity, law=law,
        parameters={k: float(v) for k, v in zip(names, beta)},
        standard_errors={k: float(math.sqrt(max(cov[i, i], 0.0))) for i, k in enumerate(names)},
        units=dict(zip(names, units)),
        fitted=fitted, residuals=residuals, relative_residuals=relative,
        rms_residual=float(np.sqrt(np.mean(residuals**2))),
        rms_relative_residual=float(np.sqrt(np.nanmean(relative**2))),
        exponent=exponent, exponent_se=exponent_se,
    )


def _scatter(lf: LawFit, keep: np.ndarray) -> LawFit:
    """`lf` fitted on the rows `keep`, its per-row arrays spread back to every row (NaN
    where a row was left out)."""
    for name in ("fitted", "residuals", "relative_residuals"):
        full = np.full(keep.size, np.nan)
        full[keep] = getattr(lf, name)
        setattr(lf, name, full)
    return lf


@dataclass
class AgitatorFit:
    data: BenchData
    noise: str
    offset: bool
    frequency: LawFit  # f = c_f Q, the plan's law (through the origin)
    frequency_offset: LawFit | None  # f = f_0 + c_f Q, with offset=True
    force: LawFit
    pressure: LawFit | None
    warnings: list[str]

    @property
    def frequency_per_flow(self) -> float:
        return self.frequency.parameters["frequency_per_flow"]

    @property
    def force_per_flow_squared(self) -> float:
        return self.force.parameters["force_per_flow_squared"]

    def reference_flow(self) -> float:
        """Middle of the tested range, m3/s: where the text output evaluates the laws."""
        q = self.data.flow_rate
        return 0.5 * (float(q.min()) + float(q.max()))

    def yaml_snippet(self) -> str:
        return _yaml_snippet(self)

    def as_dict(self) -> dict:
        d = self.data
        out = {
            "file": d.source,
            "columns": d.columns,
            "n_points": d.n_points,
            "n_flow_rates": int(np.unique(d.flow_rate).size),
            "flow_rate_range": [float(d.flow_rate.min()), float(d.flow_rate.max())],
            "noise_model": self.noise,
            "offset": self.offset,
            "frequency_per_flow": self.frequency_per_flow,
            "frequency_per_flow_se": self.frequency.standard_errors["frequency_per_flow"],
            "force_per_flow_squared": self.force_per_flow_squared,
            "force_per_flow_squared_se": self.force.standard_errors["force_per_flow_squared"],
            "pressure_drop_per_flow_squared": None,
            "pressure_drop_per_flow_squared_se": None,
            "frequency_offset": None,
            "frequency_offset_se": None,
            "frequency_per_flow_with_offset": None,
            "frequency_per_flow_with_offset_se": None,
            "flow_rate": d.flow_rate.tolist(),
            "frequency": d.frequency.tolist(),
            "force_amplitude": d.force_amplitude.tolist(),
            "pressure_drop": None if d.pressure_drop is None else d.pressure_drop.tolist(),
            "fits": {"frequency": self.frequency.as_dict(), "force_amplitude": self.force.as_dict()},
            "yaml": self.yaml_snippet(),
            "warnings": list(self.warnings),
        }
        if self.frequency_offset is not None:
            p, se = self.frequency_offset.parameters, self.frequency_offset.standard_errors
            out["frequency_offset"] = p["frequency_offset"]
            out["frequency_offset_se"] = se["frequency_offset"]
            out["frequency_per_flow_with_offset"] = p["frequency_per_flow"]
            out["frequency_per_flow_with_offset_se"] = se["frequency_per_flow"]
            out["fits"]["frequency_with_offset"] = self.frequency_offset.as_dict()
        if self.pressure is not None:
            out["pressure_drop_per_flow_squared"] = self.pressure.parameters["pressure_drop_per_flow_squared"]
            out["pressure_drop_per_flow_squared_se"] = self.pressure.standard_errors["pressure_drop_per_flow_squared"]
            out["fits"]["pressure_drop"] = self.pressure.as_dict()
        return out


def fit_agitator(data: BenchData, offset: bool = False, noise: str = "relative") -> AgitatorFit:
    """Fit the agitator flow laws to bench data (see the module docstring)."""
    if noise not in NOISE_MODELS:
        raise FieldDataError(f"unknown noise model {noise!r}; use one of {', '.join(NOISE_MODELS)}")
    q = data.flow_rate
    if noise == "relative":
        for quantity, y in (("frequency", data.frequency), ("force_amplitude", data.force_amplitude)):
            if not np.any(y > 0):
                raise FieldDataError(
                    f"{data.source}: every {data.columns[quantity]} is zero; nothing to fit")
    frequency = fit_law("frequency", q, data.frequency, 1, False, "frequency_per_flow",
                        "Hz/(m3/s)", "Hz", noise)
    frequency_offset = (fit_law("frequency", q, data.frequency, 1, True, "frequency_per_flow",
                                "Hz/(m3/s)", "Hz", noise) if offset else None)
    force = fit_law("force_amplitude", q, data.force_amplitude, 2, False,
                    "force_per_flow_squared", "N/(m3/s)^2", "N", noise)
    pressure = None
    warnings = []
    if data.pressure_drop is not None:
        keep = np.isfinite(data.pressure_drop)
        n_q = np.unique(q[keep]).size
        if n_q < 3 or not np.any(data.pressure_drop[keep] > 0):
            found = "no positive values" if n_q >= 3 else f"values at only {n_q} flow rate(s)"
            warnings.append(
                f"{data.columns['pressure_drop']}: {found}; no pressure-drop law fitted "
                "(it needs positive values at three or more flow rates)")
        else:
            pressure = _scatter(fit_law("pressure_drop", q[keep], data.pressure_drop[keep], 2,
                                        False, "pressure_drop_per_flow_squared", "Pa/(m3/s)^2",
                                        "Pa", noise), keep)
    for fit, expected, hint in ((frequency, 1, " (try --offset)"), (force, 2, ""),
                                (pressure, 2, "")):
        if fit is None or fit.exponent is None or not fit.exponent_se:
            continue
        if abs(fit.exponent - expected) > max(3.0 * fit.exponent_se, 0.02):
            warnings.append(
                f"{data.columns[fit.quantity]} grows as Q^{fit.exponent:.2f} "
                f"(+- {fit.exponent_se:.2f}), not Q^{expected}: the law {fit.law} fits "
                f"poorly{hint}")
    if frequency_offset is not None:
        f0 = frequency_offset.parameters["frequency_offset"]
        se = frequency_offset.standard_errors["frequency_offset"]
        if abs(f0) > 3.0 * se:
            warnings.append(
                f"the frequency offset f_0 = {f0:.3g} Hz (+- {se:.2g}) is significant; the plan's "
                "law f = c_f Q has none, so the YAML gives the through-origin fit "
                "(or set `frequency:` for one flow rate)")
    return AgitatorFit(data=data, noise=noise, offset=offset, frequency=frequency,
                       frequency_offset=frequency_offset, force=force, pressure=pressure,
                       warnings=warnings)


# --------------------------------------------------------------------------- output
def _yaml_float(x: float, digits: int = 6) -> str:
    """A float PyYAML reads back as a float (mantissa with a dot: 4.0e+07, not 4e+07)."""
    text = f"{x:.{digits}g}"
    if "e" in text:
        mantissa, exp = text.split("e")
        if "." not in mantissa:
            mantissa += ".0"
        text = f"{mantissa}e{exp}"
    elif "." not in text and "inf" not in text and "nan" not in text:
        text += ".0"
    return text


def _yaml_snippet(fit: AgitatorFit) -> str:
    d = fit.data
    qref = fit.reference_flow()
    qref_text = f"{float(d.display('flow_rate', qref)):.4g} {d.unit_label('flow_rate')}"
    qmin, qmax = d.display("flow_rate", [d.flow_rate.min(), d.flow_rate.max()])
    cf, cf_se = fit.frequency_per_flow, fit.frequency.standard_errors["frequency_per_flow"]
    cF, cF_se = fit.force_per_flow_squared, fit.force.standard_errors["force_per_flow_squared"]
    lines = [
        f"# agitator flow laws fitted by drillsim fit-agitator to {Path(d.source).name}",
        f"# ({d.n_points} points, {qmin:.4g}-{qmax:.4g} {d.unit_label('flow_rate')}, {fit.noise} errors);",
        "# put these keys on the agitator component of string: (keep its length, od, id)",
        (f"frequency_per_flow: {_yaml_float(cf)}  # Hz/(m3/s), s.e. {cf_se:.2g}; "
         f"{cf * qref:.3g} Hz at {qref_text}"),
        (f"force_per_flow_squared: {_yaml_float(cF)}  # N/(m3/s)^2, s.e. {cF_se:.2g}; "
         f"{cF * qref**2 / 1e3:.3g} kN at {qref_text}"),
    ]
    if fit.frequency_offset is not None:
        p, se = fit.frequency_offset.parameters, fit.frequency_offset.standard_errors
        lines.append(
            f"# with an offset: f = f_0 + c_f Q, f_0 = {p['frequency_offset']:.4g} Hz "
            f"(s.e. {se['frequency_offset']:.2g}), c_f = {p['frequency_per_flow']:.5g} Hz/(m3/s) "
            f"(s.e. {se['frequency_per_flow']:.2g});")
        lines.append("# the plan's law has no offset: frequency_per_flow above is the "
                     "through-origin fit; for one flow rate Q, set frequency: f_0 + c_f Q")
    if fit.pressure is not None:
        cp = fit.pressure.parameters["pressure_drop_per_flow_squared"]
        cp_se = fit.pressure.standard_errors["pressure_drop_per_flow_squared"]
        lines.append(
            f"# pressure drop dp = c_p Q^2, c_p = {cp:.4g} Pa/(m3/s)^2 (s.e. {cp_se:.2g}); "
            f"{cp * qref**2 / 1e3:.4g} kPa at {qref_text} (not a plan field)")
    return "\n".join(lines) + "\n"


def format_report(fit: AgitatorFit) -> str:
    """The human-readable report of `drillsim fit-agitator` (stdout)."""
    d = fit.data
    qu = d.unit_label("flow_rate")
    qmin, qmax = d.display("flow_rate", [d.flow_rate.min(), d.flow_rate.max()])
    n_q = int(np.unique(d.flow_rate).size)
    lines = [
        f"agitator bench fit: {d.source}",
        (f"  {d.n_points} points at {n_q} flow rates, {qmin:.4g}-{qmax:.4g} {qu}; "
         f"{fit.noise} errors (weighted least squares); +- is 1 standard error"),
    ]

    def law_line(label: str, lf: LawFit, key: str, y_unit: str, scale: float):
        value, se = lf.parameters[key], lf.standard_errors[key]
        rel = f" ({se / abs(value):.1%})" if value else ""
        text = (f"  {label:<16}{lf.law:<16} {_SYMBOL[lf.quantity]} = {value:.5g} +- {se:.2g}"
                f"{rel} {lf.units[key]}")
        if "frequency_offset" in lf.parameters:
            f0, f0se = lf.parameters["frequency_offset"], lf.standard_errors["frequency_offset"]
            text += f", f_0 = {f0:.3g} +- {f0se:.2g} Hz"
        text += (f"; rms residual {lf.rms_residual * scale:.3g} {y_unit}"
                 f" ({lf.rms_relative_residual:.1%})")
        lines.append(text)

    law_line("frequency", fit.frequency, "frequency_per_flow", "Hz", 1.0)
    if fit.frequency_offset is not None:
        law_line("  with offset", fit.frequency_offset, "frequency_per_flow", "Hz", 1.0)
    law_line("force amplitude", fit.force, "force_per_flow_squared", "kN", 1e-3)
    if fit.pressure is not None:
        law_line("pressure drop", fit.pressure, "pressure_drop_per_flow_squared", "kPa", 1e-3)

    fu = d.unit_label("force_amplitude")
    pu = d.unit_label("pressure_drop") if fit.pressure is not None else ""
    head = f"  {'line':>5} {'Q (' + qu + ')':>12} {'f (Hz)':>9} {'fit':>9} {'res':>7}" \
           f" {'F_a (' + fu + ')':>12} {'fit':>10} {'res':>7}"
    if fit.pressure is not None:
        head += f" {'dp (' + pu + ')':>12} {'fit':>10} {'res':>7}"
    lines += ["", "  residuals (observed - fitted) / fitted:", head]
    q_disp = d.display("flow_rate", d.flow_rate)
    F_disp = d.display("force_amplitude", d.force_amplitude)
    F_fit = d.display("force_amplitude", fit.force.fitted)
    p_disp = p_fit = None
    if fit.pressure is not None:
        p_disp = d.display("pressure_drop", d.pressure_drop)
        p_fit = d.display("pressure_drop", fit.pressure.fitted)
    for k in range(d.n_points):
        row = (f"  {d.lines[k]:>5} {q_disp[k]:>12.5g} {d.frequency[k]:>9.5g} "
               f"{fit.frequency.fitted[k]:>9.4g} {fit.frequency.relative_residuals[k]:>+7.1%} "
               f"{F_disp[k]:>12.5g} {F_fit[k]:>10.5g} {fit.force.relative_residuals[k]:>+7.1%}")
        if fit.pressure is not None:
            row += (f" {p_disp[k]:>12.5g} {p_fit[k]:>10.5g} "
                    f"{fit.pressure.relative_residuals[k]:>+7.1%}")
        lines.append(row)
    lines += ["", "YAML for the agitator component:", fit.yaml_snippet().rstrip("\n")]
    return "\n".join(lines)


def plot_fit(fit: AgitatorFit, output: Path | str) -> Path:
    """Data and fitted laws against flow rate (top), relative residuals (bottom); one
    column per law. Units of the file's columns."""
    output = Path(output)
    parent = output.parent if str(output.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(f"cannot write the figure {output}: folder {parent} does not exist")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = fit.data
    panels = [("frequency", fit.frequency, d.frequency, "Hz", 1.0),
              ("force_amplitude", fit.force, d.force_amplitude, None, None)]
    if fit.pressure is not None:
        panels.append(("pressure_drop", fit.pressure, d.pressure_drop, None, None))
    qu = d.unit_label("flow_rate")
    q_fine = np.linspace(0.0, 1.05 * float(d.flow_rate.max()), 200)
    fig, axes = plt.subplots(2, len(panels), figsize=(4.6 * len(panels), 6.4),
                             sharex="col", height_ratios=[3, 1], constrained_layout=True,
                             squeeze=False)
    for col, (quantity, lf, y, _, _) in enumerate(panels):
        ax, axr = axes[0, col], axes[1, col]
        unit = d.unit_label(quantity)
        ax.plot(d.display("flow_rate", d.flow_rate), d.display(quantity, y), "o", ms=5,
                label="bench data")
        (key,) = [k for k in lf.parameters if not k.endswith("_offset")]
        coef = lf.parameters[key]
        power = 1 if quantity == "frequency" else 2
        ax.plot(d.display("flow_rate", q_fine), d.display(quantity, coef * q_fine**power),
                "-", label=f"{lf.law}, {_SYMBOL[quantity]} = {coef:.4g} {lf.units[key]}")
        if quantity == "frequency" and fit.frequency_offset is not None:
            p = fit.frequency_offset.parameters
            ax.plot(d.display("flow_rate", q_fine),
                    p["frequency_offset"] + p["frequency_per_flow"] * q_fine, "--",
                    label=f"{fit.frequency_offset.law}, f_0 = {p['frequency_offset']:.3g} Hz")
        ax.set_ylabel(f"{quantity.replace('_', ' ')} ({unit})")
        ax.set_xlim(left=0.0)
        ax.set_ylim(bottom=0.0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
        axr.axhline(0.0, color="k", lw=0.6)
        axr.plot(d.display("flow_rate", d.flow_rate), 100.0 * lf.relative_residuals, "o", ms=4)
        if quantity == "frequency" and fit.frequency_offset is not None:
            axr.plot(d.display("flow_rate", d.flow_rate),
                     100.0 * fit.frequency_offset.relative_residuals, "x", ms=4)
        axr.set_ylabel("residual (%)")
        axr.set_xlabel(f"flow rate ({qu})")
        axr.grid(alpha=0.3)
    fig.suptitle(f"agitator bench fit: {Path(d.source).name}", fontsize=10)
    try:
        fig.savefig(output, dpi=120)
    except (OSError, ValueError) as exc:
        raise OutputError(f"cannot write the figure {output}: {exc}") from None
    finally:
        plt.close(fig)
    return output
