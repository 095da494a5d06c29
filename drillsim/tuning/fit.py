"""The fit: friction factors and nuisance parameters by bounded robust least squares,
with their uncertainty (MODEL.md 8).

`scipy.optimize.least_squares` (trf, bounded) on residuals normalised per channel by a
noise scale sigma_c: given (`--sigma`) or estimated from the residuals and re-fitted
until stable (Huber's proposal 2 with the Huber loss, RMS with the linear loss).
Standard errors come from the Jacobian of the normalised residuals at the solution
(the sandwich form of `Fitter.covariance`). Residuals of real logs are correlated along
depth, which these formulas ignore; the lag-1 autocorrelation rho of the residuals and
the AR(1) inflation factor sqrt((1+rho)/(1-rho)) are reported with the standard errors
multiplied by it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from drillsim.errors import FieldDataError
from drillsim.params import section_friction
from drillsim.tuning.forward import ForwardModel
from drillsim.tuning.observations import HOOKLOAD_CHANNELS, TORQUE_CHANNELS, Observations

MU_START = 0.25  # every fit starts here (MODEL.md 8 default), not at the plan's values
MU_BOUNDS = (0.0, 2.0)
BIT_COEF_BOUNDS = (0.0, 20.0)
HUBER_SCALE = 1.5  # Huber threshold in units of sigma_c
NOT_IDENTIFIABLE_STDERR = 1.0  # a friction factor with a larger a-priori stderr is held
PARAM_UNITS = {"mu_cased": "", "mu_open": "", "mu": "", "block_weight": "N",
               "bit_torque_coefficient": "", "torque_offset": "N m"}


def huber_kappa(c: float) -> float:
    """E[psi_c(Z)^2] for Z ~ N(0, 1), psi_c(z) = clip(z, -c, c):
    2 Phi(c) - 1 - 2 c phi(c) + 2 c^2 (1 - Phi(c))."""
    phi = math.exp(-0.5 * c * c) / math.sqrt(2 * math.pi)
    Phi = 0.5 * (1 + math.erf(c / math.sqrt(2)))
    return 2 * Phi - 1 - 2 * c * phi + 2 * c * c * (1 - Phi)


@dataclass
class FitOptions:
    mu_cased: str | float = "fit"  # "fit" | "same" (tied to mu_open) | value
    mu_open: str | float = "fit"  # "fit" | value
    block_weight: str | float = "fit"  # "fit" | value (N)
    bit_torque_coefficient: str | float = "fit"
    # N m, a constant surface-torque offset: "auto" fits it for drilling logs (on-bottom
    # torque) and holds it at 0 for broomstick data; "fit"; or a value to hold
    torque_offset: str | float = "auto"
    loss: str = "huber"  # "huber" | "linear"
    sigma: dict[str, float] = field(default_factory=dict)  # channel -> N or N m
    max_reweight: int = 6


@dataclass
class FitResult:
    names: list[str]  # fitted parameter names
    values: dict[str, float]  # every parameter (fitted or held)
    stderr: dict[str, float]  # fitted ones
    correlation: np.ndarray
    fixed: dict[str, float]  # held parameters and their values
    held_reason: dict[str, str]
    sigma: dict[str, float]
    residual: np.ndarray  # measured - model, SI, per observation
    prediction: np.ndarray
    stats: dict[str, dict]
    converged: bool
    message: str
    nfev: int
    cost: float
    serial_factor: float
    lag1: float
    wall_time: float
    warnings: list[str] = field(default_factory=list)

    @property
    def mu_cased(self) -> float | None:
        return self.values.get("mu_cased")

    @property
    def mu_open(self) -> float | None:
        return self.values.get("mu_open")


def _option_value(value, name: str) -> float | None:
    """None for 'fit', else the number."""
    if isinstance(value, str):
        v = value.strip().lower()
        if v in ("fit", ""):
            return None
        try:
            return float(v)
        except ValueError:
            raise FieldDataError(f"--{name.replace('_', '-')} {value!r}: expected 'fit' or a "
                                 "number") from None
    return float(value)


def _plan_mu(plan, kind: str) -> float:
    for section in plan.wellbore:
        if section.type == kind:
            return section_friction(section)[1]
    return MU_START


def channel_stats(obs: Observations, residual: np.ndarray, measured: np.ndarray) -> dict:
    out = {}
    for c in obs.channels():
        m = obs.channel == c
        r = residual[m]
        order = np.argsort(obs.depth[m], kind="stable")
        rs = r[order]
        lag1 = _lag1(rs)
        out[c] = {
            "n": int(m.sum()),
            "rms": float(np.sqrt(np.mean(r ** 2))),
            "mean": float(np.mean(r)),
            "std": float(np.std(r)),
            "max_abs": float(np.max(np.abs(r))),
            "robust_sigma": float(1.4826 * np.median(np.abs(r - np.median(r)))),
            "lag1_autocorrelation": lag1,
            "measured_mean": float(np.mean(measured[m])),
            "relative_rms": float(np.sqrt(np.mean(r ** 2)) / max(np.mean(np.abs(measured[m])),
                                                                 1e-300)),
        }
    return out


def _lag1(r: np.ndarray) -> float:
    if r.size < 3:
        return 0.0
    d = r - r.mean()
    den = float(np.dot(d, d))
    if den <= 0:
        return 0.0
    return float(np.dot(d[1:], d[:-1]) / den)


class Fitter:
    """Builds the parameter vector, runs the fit, computes the uncertainty."""

    def __init__(self, model: ForwardModel, options: FitOptions):
        self.model = model
        self.opt = options
        obs = model.obs
        self.warnings: list[str] = []
        self.held_reason: dict[str, str] = {}
        present = set(obs.channels())
        mu_c_opt = options.mu_cased
        tied = isinstance(mu_c_opt, str) and mu_c_opt.strip().lower() == "same"
        self.tied = tied
        self.fixed: dict[str, float] = {}
        names: list[str] = []
        mu_o_fixed = _option_value(options.mu_open, "mu_open")
        mu_c_fixed = None if tied else _option_value(mu_c_opt, "mu_cased")
        if not model.has_open and not tied:
            self.fixed["mu_open"] = mu_o_fixed if mu_o_fixed is not None else _plan_mu(model.plan, "open")
            self.held_reason["mu_open"] = "no open hole along the string at the observed depths"
            mu_o_fixed = self.fixed["mu_open"]
        if tied:
            if mu_o_fixed is None:
                names.append("mu")
            else:
                self.fixed["mu"] = mu_o_fixed
        else:
            if not model.has_cased:
                self.fixed["mu_cased"] = (mu_c_fixed if mu_c_fixed is not None
                                          else _plan_mu(model.plan, "cased"))
                self.held_reason["mu_cased"] = "no cased hole in the plan along the string"
            elif mu_c_fixed is None:
                names.append("mu_cased")
            else:
                self.fixed["mu_cased"] = mu_c_fixed
            if mu_o_fixed is None and "mu_open" not in self.fixed:
                names.append("mu_open")
            elif "mu_open" not in self.fixed:
                self.fixed["mu_open"] = mu_o_fixed
        has_hook = any(c in present for c in HOOKLOAD_CHANNELS)
        bw = _option_value(options.block_weight, "block_weight")
        if has_hook:
            if bw is None:
                names.append("block_weight")
            else:
                self.fixed["block_weight"] = bw
        else:
            self.fixed["block_weight"] = bw if bw is not None else 0.0
        cb = _option_value(options.bit_torque_coefficient, "bit_torque_coefficient")
        if "surface_torque" in present:
            if cb is None:
                names.append("bit_torque_coefficient")
            else:
                self.fixed["bit_torque_coefficient"] = cb
        else:
            self.fixed["bit_torque_coefficient"] = cb if cb is not None else 0.0
        to_opt = options.torque_offset
        if isinstance(to_opt, str) and to_opt.strip().lower() == "auto":
            to_opt = "fit" if "surface_torque" in present else 0.0
        to = _option_value(to_opt, "torque_offset")
        if to is None and present & set(TORQUE_CHANNELS):
            names.append("torque_offset")
        else:
            self.fixed["torque_offset"] = to if to is not None else 0.0
        self.names = names
        if not any(n.startswith("mu") for n in names):
            self.warnings.append("no friction factor is fitted (all held)")

    # parameters ------------------------------------------------------------
    def unpack(self, p) -> dict[str, float]:
        v = dict(self.fixed)
        v.update({n: float(x) for n, x in zip(self.names, p)})
        if "mu" in v:
            v["mu_cased"] = v["mu_open"] = v["mu"]
        return v

    def _args(self, v):
        return (v["mu_cased"], v["mu_open"], v["block_weight"], v["bit_torque_coefficient"],
                v["torque_offset"])

    def start(self) -> np.ndarray:
        model = self.model
        obs = model.obs
        v = self.unpack([MU_START if n.startswith("mu") else 0.0 for n in self.names])
        x = []
        for n in self.names:
            if n.startswith("mu"):
                x.append(MU_START)
            elif n == "block_weight":
                y0 = model.predict(*self._args({**v, "block_weight": 0.0}))
                x.append(float(np.median((obs.value - y0)[model.hook])))
            elif n == "torque_offset":
                x.append(0.0)
            elif n == "bit_torque_coefficient":
                m = model.masks["surface_torque"]
                rest = obs.value[m] - model.friction_torque(v["mu_cased"], v["mu_open"])[m]
                lever = model.bit_lever[m]
                c0 = float(np.dot(lever, rest) / max(np.dot(lever, lever), 1e-300))
                x.append(min(max(c0, 0.02), 5.0))
        return np.array(x, dtype=float)

    def bounds(self):
        lo, hi = [], []
        for n in self.names:
            if n.startswith("mu"):
                lo.append(MU_BOUNDS[0]), hi.append(MU_BOUNDS[1])
            elif n in ("block_weight", "torque_offset"):
                lo.append(-np.inf), hi.append(np.inf)
            else:
                lo.append(BIT_COEF_BOUNDS[0]), hi.append(BIT_COEF_BOUNDS[1])
        return np.array(lo), np.array(hi)

    def x_scale(self) -> np.ndarray:
        scale = {"block_weight": 1e4, "torque_offset": 1e3}
        return np.array([scale.get(n, 0.1) for n in self.names])

    # residuals -------------------------------------------------------------
    def raw_residual(self, p) -> np.ndarray:
        return self.model.obs.value - self.model.predict(*self._args(self.unpack(p)))

    def initial_sigma(self) -> dict[str, float]:
        obs = self.model.obs
        sig = {}
        for c in obs.channels():
            if c in self.opt.sigma:
                sig[c] = float(self.opt.sigma[c])
                continue
            y = np.abs(obs.value[obs.channel == c])
            floor = 1e3 if c in HOOKLOAD_CHANNELS else 10.0
            sig[c] = max(0.02 * float(np.median(y)), floor)
        return sig

    def _sigma_vector(self, sig: dict[str, float]) -> np.ndarray:
        obs = self.model.obs
        s = np.ones(obs.n)
        for c, v in sig.items():
            s[obs.channel == c] = v
        return s

    def _estimate_sigma(self, r: np.ndarray, old: dict[str, float]) -> dict[str, float]:
        """Noise scale per channel from the residuals: RMS with the linear loss; with the
        Huber loss Huber's proposal 2, the s solving sum psi(r/s)^2 = (n - p) kappa with
        kappa = E[psi(Z)^2] for a standard normal Z (robust to outliers, and unlike the
        MAD not collapsed by a cluster of exact zeros)."""
        obs = self.model.obs
        new = {}
        p_share = len(self.names) / max(len(old), 1)
        c = HUBER_SCALE
        kappa = huber_kappa(c)
        for ch in old:
            if ch in self.opt.sigma:
                new[ch] = old[ch]
                continue
            rc = r[obs.channel == ch]
            dof = max(rc.size - p_share, 1.0)
            s = float(np.sqrt(np.sum(rc ** 2) / dof))
            if self.opt.loss != "linear" and s > 0:
                for _ in range(50):
                    psi = np.clip(rc / s, -c, c)
                    s_new = s * math.sqrt(float(np.sum(psi ** 2)) / (dof * kappa))
                    if abs(s_new / s - 1.0) < 1e-6:
                        s = s_new
                        break
                    s = s_new
            scale = float(np.median(np.abs(obs.value[obs.channel == ch]))) or 1.0
            new[ch] = max(s, 1e-9 * scale, 1e-12)
        return new

    def _solve(self, x0, sigma_vec):
        from scipy.optimize import least_squares

        def fun(p):
            return self.raw_residual(p) / sigma_vec

        lo, hi = self.bounds()
        span = np.where(np.isfinite(hi - lo), hi - lo, 1.0)
        x0 = np.minimum(np.maximum(x0, lo + 1e-9 * span), hi - 1e-9 * span)
        loss = "linear" if self.opt.loss == "linear" else "huber"
        return least_squares(fun, x0, bounds=(lo, hi), method="trf", loss=loss,
                             f_scale=HUBER_SCALE if loss == "huber" else 1.0,
                             x_scale=self.x_scale(), ftol=1e-12, xtol=1e-12, gtol=1e-12,
                             max_nfev=2000)

    def jacobian(self, p, sigma_vec) -> np.ndarray:
        """Central differences of the normalised residuals, (m, n)."""
        J = np.empty((self.model.obs.n, len(p)))
        lo, hi = self.bounds()
        for j, n in enumerate(self.names):
            h = 1e-5 if n.startswith("mu") or n == "bit_torque_coefficient" else 1.0
            a = p.copy()
            b = p.copy()
            a[j] = min(p[j] + h, hi[j])
            b[j] = max(p[j] - h, lo[j])
            J[:, j] = (self.raw_residual(a) - self.raw_residual(b)) / (a[j] - b[j]) / sigma_vec
        return J

    def covariance(self, p, sigma_vec) -> np.ndarray:
        """Sandwich (heteroscedasticity-consistent) covariance of the M-estimate:
        cov = m/(m-p) A^-1 B A^-1,  A = J^T diag(psi'(z)) J,  B = J^T diag(psi(z)^2) J,
        with z the normalised residuals and psi(z) = z (linear) or clip(z, -c, c) (Huber).
        """
        z = self.raw_residual(p) / sigma_vec
        J = self.jacobian(p, sigma_vec)
        m, k = J.shape
        if self.opt.loss == "linear":
            psi, dpsi = z, np.ones_like(z)
        else:
            c = HUBER_SCALE
            psi = np.clip(z, -c, c)
            dpsi = (np.abs(z) <= c).astype(float)
        A = J.T @ (dpsi[:, None] * J)
        B = J.T @ ((psi ** 2)[:, None] * J)
        try:
            Ainv = np.linalg.inv(A)
        except np.linalg.LinAlgError:
            Ainv = np.linalg.pinv(A)
        return m / max(m - k, 1) * Ainv @ B @ Ainv

    # driver ----------------------------------------------------------------
    def run(self) -> FitResult:
        t0 = time.perf_counter()
        model = self.model
        obs = model.obs
        if not self.names:
            v = self.unpack([])
            pred = model.predict(*self._args(v))
            r = obs.value - pred
            return self._result(np.zeros(0), v, np.zeros((0, 0)), self.initial_sigma(), r,
                                pred, True, "nothing to fit", 0, 0.0, t0)
        self._hold_unidentifiable()
        if obs.n <= len(self.names):
            raise FieldDataError(
                f"{obs.n} observation(s) cannot determine {len(self.names)} parameters "
                f"({', '.join(self.names)}); give more rows or hold parameters (--mu-cased "
                "same, --block-weight VALUE, --bit-torque-coefficient VALUE)")
        self._refuse_dead_hookload()
        sigma = self.initial_sigma()
        x = self.start()
        nfev = 0
        res = None
        for _ in range(max(1, self.opt.max_reweight)):
            res = self._solve(x, self._sigma_vector(sigma))
            nfev += int(res.nfev)
            x = res.x
            new = self._estimate_sigma(self.raw_residual(x), sigma)
            change = max(abs(new[c] / sigma[c] - 1.0) for c in sigma)
            sigma = new
            if change < 0.01:
                break
        res = self._solve(x, self._sigma_vector(sigma))
        nfev += int(res.nfev)
        x = res.x
        sv = self._sigma_vector(sigma)
        self._refuse_singular_design(x, sv)
        cov = self.covariance(x, sv)
        cov = self._flag_saturated(cov)
        v = self.unpack(x)
        pred = model.predict(*self._args(v))
        r = obs.value - pred
        converged = bool(res.success) and bool(np.all(np.isfinite(x)))
        lo, hi = self.bounds()
        for j, n in enumerate(self.names):
            if n.startswith("mu") and (x[j] <= lo[j] + 1e-9 or x[j] >= hi[j] - 1e-9):
                self.warnings.append(f"{n} = {x[j]:.3g} is at its bound [{lo[j]:g}, {hi[j]:g}]; "
                                     "the data do not support a friction factor there")
        if "block_weight" in self.names and v["block_weight"] < 0:
            self.warnings.append(
                f"block_weight = {v['block_weight'] / 1e3:.1f} kN is negative, which no rig "
                "has: the hookload data are probably mis-scaled, zeroed or not hookloads; "
                "check the columns' units or hold it with --block-weight VALUE")
        return self._result(x, v, cov, sigma, r, pred, converged, str(res.message), nfev,
                            float(res.cost), t0)

    # under-determined fits ------------------------------------------------
    # the design is singular when its smallest singular value is below this fraction of
    # the largest (columns scaled to unit norm first: parameters in N and in 1 compare)
    SINGULAR_RATIO = 1e-9

    def _refuse_dead_hookload(self) -> None:
        """FieldDataError when a hookload channel is zero or negative at every row: a dead
        or zeroed logger channel, from which the fit would make a negative block weight."""
        obs = self.model.obs
        for c in obs.channels():
            values = obs.value[obs.channel == c]
            if c in HOOKLOAD_CHANNELS and values.size and np.all(values <= 0.0):
                raise FieldDataError(
                    f"the {c} channel is zero or negative at all {values.size} rows: a "
                    "hookload always carries the string and the block; the channel is "
                    "dead, zeroed or not a hookload (drop it with --channels)")

    def _refuse_singular_design(self, p, sigma_vec) -> None:
        """FieldDataError when the data cannot tell the fitted parameters apart (the
        Jacobian's columns are linearly dependent), naming the entangled ones."""
        J = self.jacobian(p, sigma_vec)
        norms = np.linalg.norm(J, axis=0)
        if not np.all(np.isfinite(J)):
            return
        scaled = J / np.where(norms > 0, norms, 1.0)
        _, singular, vt = np.linalg.svd(scaled, full_matrices=False)
        if singular.size and singular[-1] > self.SINGULAR_RATIO * max(singular[0], 1e-300) \
                and np.all(norms > 0):
            return
        weights = np.abs(vt[-1])
        entangled = [self.names[j] for j in np.argsort(weights)[::-1] if weights[j] > 0.1]
        raise FieldDataError(
            "these data cannot determine the fitted parameters apart (a singular design): "
            f"{', '.join(entangled or self.names)} change the prediction in the same way; "
            "hold one of them (--mu-cased same, --block-weight VALUE, --torque-offset VALUE, "
            "--bit-torque-coefficient VALUE) or add data at other depths or loads")

    def _flag_saturated(self, cov: np.ndarray) -> np.ndarray:
        """With fewer spare observations than parameters (one or two rows of data) the fit
        passes through the points and its standard errors mean nothing (1e-17 for one
        row): they become NaN (null in --json), with a warning."""
        obs = self.model.obs
        k = len(self.names)
        spare = obs.n - k
        if spare >= k:
            return cov
        rows = len(set(zip(obs.depth.tolist(), obs.line.tolist())))
        self.warnings.append(
            f"{obs.n} observation(s) from {rows} row(s) for {k} parameters leave "
            f"{spare} to spare: the fit passes through the data, so its standard errors "
            "are not determined (reported as null); give more rows or hold parameters")
        return np.full_like(cov, np.nan)

    def _hold_unidentifiable(self) -> None:
        """Hold a friction factor the observations cannot resolve (e.g. casing only in
        the vertical: no wall contact there) at the plan's value, with a warning."""
        x = self.start()
        sv = self._sigma_vector(self.initial_sigma())
        J = self.jacobian(x, sv)
        keep = []
        for j, n in enumerate(self.names):
            norm = float(np.linalg.norm(J[:, j]))
            if n.startswith("mu") and (norm == 0.0 or 1.0 / norm > NOT_IDENTIFIABLE_STDERR):
                kind = "cased" if n == "mu_cased" else "open"
                value = _plan_mu(self.model.plan, kind)
                self.fixed[n] = value
                self.held_reason[n] = ("the observations are insensitive to it (no wall contact "
                                       f"in the {kind} hole at the observed depths)")
                self.warnings.append(f"{n} cannot be resolved by these data; held at the "
                                     f"plan's {value:g}")
            else:
                keep.append(n)
        self.names = keep

    def _result(self, x, v, cov, sigma, r, pred, converged, message, nfev, cost, t0):
        obs = self.model.obs
        k = len(self.names)
        se = np.sqrt(np.maximum(np.diag(cov), 0.0)) if k else np.zeros(0)
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = cov / np.outer(se, se) if k else np.zeros((0, 0))
        corr = np.where(np.isfinite(corr), corr, 0.0)
        stats = channel_stats(obs, r, obs.value)
        # AR(1) inflation from the observation-weighted lag-1 autocorrelation
        n_tot = sum(s["n"] for s in stats.values())
        lag1 = sum(s["lag1_autocorrelation"] * s["n"] for s in stats.values()) / max(n_tot, 1)
        rho = min(max(lag1, 0.0), 0.99)
        factor = math.sqrt((1 + rho) / (1 - rho))
        stderr = {n: float(s) for n, s in zip(self.names, se)}
        values = dict(v)
        if "mu" in self.names:
            stderr["mu_cased"] = stderr["mu_open"] = stderr["mu"]
        return FitResult(
            names=list(self.names), values=values, stderr=stderr, correlation=corr,
            fixed=dict(self.fixed), held_reason=dict(self.held_reason), sigma=sigma,
            residual=r, prediction=pred, stats=stats, converged=converged, message=message,
            nfev=nfev, cost=cost, serial_factor=factor, lag1=lag1,
            wall_time=time.perf_counter() - t0, warnings=list(self.warnings))
