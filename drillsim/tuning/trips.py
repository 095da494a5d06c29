"""Friction from the trips of a rig time log: the string at each sample, the forward
model with a mass scale, and the fits (MODEL.md 8; the samples: `tuning.timelog`).

Model of a moving hookload sample i (pulling out: pick-up, running in: slack-off):

    H_i = B_i + s T_top(mode_i, string_i, d_i; mu_c, mu_o) [+ c_v u_i] [+ D sgn(u_i)]

- T_top is the static soft-string force at the surface with no force at the lower end
  (MODEL.md 2.1, the exact per-segment integration of `drillsim.torque_drag`) for the
  string in the hole at the sample's time (`string_changes`) with its bit at d_i.
- s is the **mass scale**: the linear masses of the string are not recorded, and with
  no force at the bit the soft-string equations are homogeneous of degree one in the
  weight (T and W together), so scaling every linear mass by s scales T_top by s.
- B_i is the block weight: from the in-slips samples beside the stroke (default), one
  per trip fitted, or a value held.
- Optional adequacy terms: c_v u_i with u_i the pulling speed (m/s, positive when the
  bit rises): a speed-dependent (viscous) drag; D sgn(u_i): a hoisting-system drag
  offset (sheave friction of the drill line raises the dead-line reading when hoisting
  and lowers it when lowering).

Fits are robust least squares (Huber, threshold 1.5 sigma, sigma by Huber's proposal
2 as in `tuning.fit`) with the sandwich covariance and the AR(1) factor of the lag-1
autocorrelation of the residuals in time order within each trip.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from drillsim.config.schema import change_time
from drillsim.errors import FieldDataError
from drillsim.params import hole_depth, section_friction
from drillsim.tuning.depths import DepthSet
from drillsim.tuning.fit import HUBER_SCALE, MU_BOUNDS, MU_START, huber_kappa
from drillsim.tuning.timelog import PICK_UP, TripSamples

MASS_SCALE_BOUNDS = (0.2, 5.0)
EXTRA_TERMS = ("speed_coefficient", "hoisting_offset")
# an extra term is called for when it is this many serial-corrected standard errors
# from zero, has its physical sign (> 0: drag grows with the speed; the sheave friction
# raises the reading when hoisting) and lowers the RMS residual by at least this fraction
CALLED_FOR_Z = 2.0
CALLED_FOR_RMS = 0.05


@dataclass
class Epoch:
    """One string description: the plan's string, or string_changes[k]."""

    where: str  # "string" or "string_changes.K.string"
    start: float  # s, -inf for the plan's string
    plan: object  # the plan with this string
    fixed_length: float  # m, the components below the top one (bit included)


def string_epochs(plan) -> list[Epoch]:
    """The plan's string, then one Epoch per `string_changes` entry, in time order."""
    out = []

    def fixed(comps):
        return float(sum(c.length for c in comps[1:]))

    out.append(Epoch("string", -math.inf, plan, fixed(plan.string)))
    for k, change in enumerate(plan.string_changes or []):
        sub = plan.model_copy(update={"string": list(change.string)})
        out.append(Epoch(f"string_changes.{k}.string", change_time(change), sub,
                         fixed(change.string)))
    return out


def assign_epochs(samples: TripSamples, plan, trajectory, path) -> np.ndarray:
    """Epoch index per sample; FieldDataError when a sample's bit depth is not covered
    by its `string_changes` description (shallower than the fixed lower part), below the
    hole or beyond the survey. The plan's own string follows the bit depth as in every
    tune-friction fit (`tuning.depths.string_at_depth`: pipe added or removed at the top)."""
    epochs = string_epochs(plan)
    starts = np.array([e.start for e in epochs])
    epoch = np.searchsorted(starts, samples.time, side="right") - 1
    for k, e in enumerate(epochs):
        if k == 0:
            continue
        inside = np.flatnonzero((epoch == k) & (samples.depth < e.fixed_length - 1e-6))
        if inside.size:
            i = inside[0]
            nxt = (f"; from {epochs[k + 1].where.rsplit('.', 1)[0]}.from_time the next one"
                   if k + 1 < len(epochs) else "")
            raise FieldDataError(
                f"{path} line {int(samples.line[i])}: bit depth {samples.depth[i]:.2f} m (a "
                f"sample of trip {int(samples.trip[i]) + 1}) is shallower than the "
                f"{e.fixed_length:.1f} m of pipe below the top component of {e.where}: the "
                "string description does not cover the sampled depths "
                f"({inside.size} sample(s)){nxt}. Add a string_changes entry before this "
                "time that describes the string in the hole")
    hd = hole_depth(plan)
    end = float(trajectory.hole_end_md)
    deepest = int(np.argmax(samples.depth))
    if samples.depth[deepest] > min(hd, end) + 1e-6:
        raise FieldDataError(
            f"{path} line {int(samples.line[deepest])}: bit depth "
            f"{samples.depth[deepest]:.2f} m is below the hole depth {hd:g} m or the end of "
            f"the trajectory {end:g} m of the plan")
    return epoch


class TripModel:
    """Static soft-string tops of every sample, per string description (SI)."""

    def __init__(self, plan, trajectory, samples: TripSamples, epoch: np.ndarray,
                 segment_length=None):
        self.plan = plan
        self.trajectory = trajectory
        self.segment_length = segment_length
        self.samples = samples
        self.epochs = string_epochs(plan)
        self.epoch = epoch
        self.sign = np.where(samples.channel == PICK_UP, 1.0, -1.0)
        self.groups = []  # (sample indices, DepthSet, depth index per sample)
        has_open = False
        for k, e in enumerate(self.epochs):
            idx = np.flatnonzero(epoch == k)
            if not idx.size:
                continue
            depths, inverse = np.unique(np.round(samples.depth[idx], 3), return_inverse=True)
            ds = DepthSet(e.plan, trajectory, depths, segment_length)
            has_open |= bool(np.any(ds.cased < 0.5))
            self.groups.append((idx, ds, inverse.astype(np.int64)))
        self.has_open = has_open
        self._cache: dict[tuple[float, float], np.ndarray] = {}

    def tops(self, mu_c: float, mu_o: float) -> np.ndarray:
        """T_top of every sample with s = 1, N (kept for the last few friction factors:
        a fit varies the other parameters far more often)."""
        key = (float(mu_c), float(mu_o))
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        if len(self._cache) > 64:
            self._cache.clear()
        out = np.empty(self.samples.n)
        for idx, ds, inv in self.groups:
            for sign in (1.0, -1.0):
                m = self.sign[idx] == sign
                if m.any():
                    out[idx[m]] = ds.trip(inv[m], np.zeros(int(m.sum())), mu_c, mu_o, sign)
        self._cache[key] = out
        return out


@dataclass
class TripFit:
    """One fit of the trip model."""

    label: str
    names: list[str]
    values: dict[str, float]
    stderr: dict[str, float]
    correlation: np.ndarray
    residual: np.ndarray  # measured - model, N, of the samples used
    prediction: np.ndarray
    mask: np.ndarray  # the samples used
    sigma: float
    serial_factor: float
    lag1: float
    converged: bool
    nfev: int
    warnings: list[str] = field(default_factory=list)

    @property
    def rms(self) -> float:
        return float(np.sqrt(np.mean(self.residual ** 2)))

    def stderr_serial(self, name: str) -> float:
        return self.stderr[name] * self.serial_factor

    def corr(self, a: str, b: str) -> float | None:
        if a in self.names and b in self.names:
            return float(self.correlation[self.names.index(a), self.names.index(b)])
        return None


def _plan_open_mu(plan) -> float:
    for section in plan.wellbore:
        if section.type == "open":
            return section_friction(section)[1]
    return MU_START


def fit_trips(model: TripModel, mask=None, *, block: str | float = "slips",
              extra: tuple[str, ...] = (), label: str = "all trips",
              mass_scale: float | None = None) -> TripFit:
    """Fit mu_cased (and mu_open when open hole is along the string), the mass scale
    (held at `mass_scale` when given), per-trip block weights (block='fit') and the
    `extra` terms to the samples in `mask` (default all)."""
    from scipy.optimize import least_squares

    smp = model.samples
    mask = np.ones(smp.n, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    idx = np.flatnonzero(mask)
    y = smp.hookload[idx]
    trips_here = sorted(set(smp.trip[idx].tolist()))
    names = ["mu_cased"] + (["mu_open"] if model.has_open else [])
    if mass_scale is None:
        names.append("mass_scale")
    if block == "fit":
        names += [f"block_weight_trip_{k + 1}" for k in trips_here]
    names += list(extra)
    mu_o_fixed = _plan_open_mu(model.plan)

    def unpack(p):
        v = dict(zip(names, p))
        if mass_scale is not None:
            v["mass_scale"] = float(mass_scale)
        return v

    def predict(p, rows=idx):
        v = unpack(p)
        mu_o = v.get("mu_open", mu_o_fixed)
        T = model.tops(v["mu_cased"], mu_o)[rows]
        trip = smp.trip[rows]
        if block == "fit":
            B = np.array([v[f"block_weight_trip_{k + 1}"] for k in trip])
        elif block == "slips":
            B = smp.slips_block_weight[rows]
        else:
            B = np.full(rows.size, float(block))
        # H = B + s T_top [+ c_v u] [+ D sgn(u)]
        H = B + v["mass_scale"] * T
        if "speed_coefficient" in v:
            H = H + v["speed_coefficient"] * (-smp.speed[rows])
        if "hoisting_offset" in v:
            H = H + v["hoisting_offset"] * model.sign[rows]
        return H

    lo, hi, x0, scale = [], [], [], []
    for n in names:
        if n.startswith("mu"):
            lo.append(MU_BOUNDS[0]), hi.append(MU_BOUNDS[1]), x0.append(MU_START)
            scale.append(0.1)
        elif n == "mass_scale":
            lo.append(MASS_SCALE_BOUNDS[0]), hi.append(MASS_SCALE_BOUNDS[1]), x0.append(1.0)
            scale.append(0.1)
        elif n.startswith("block_weight"):
            k = int(n.rsplit("_", 1)[1]) - 1
            lo.append(-np.inf), hi.append(np.inf)
            x0.append(float(np.median(smp.slips_block_weight[smp.trip == k])))
            scale.append(1e4)
        elif n == "speed_coefficient":
            lo.append(-np.inf), hi.append(np.inf), x0.append(0.0), scale.append(1e4)
        else:
            lo.append(-np.inf), hi.append(np.inf), x0.append(0.0), scale.append(1e4)
    lo, hi, x = np.array(lo), np.array(hi), np.array(x0, dtype=float)
    n_par = len(names)
    if idx.size <= n_par:
        raise FieldDataError(f"{label}: {idx.size} sample(s) cannot determine {n_par} "
                             f"parameters ({', '.join(names)})")

    sigma = max(0.02 * float(np.median(np.abs(y - np.median(smp.slips_block_weight[idx])))),
                1e3)
    kappa = huber_kappa(HUBER_SCALE)
    res = None
    nfev = 0
    for _ in range(8):
        res = least_squares(lambda p, s0=sigma: (y - predict(p)) / s0, x, bounds=(lo, hi),
                            method="trf", loss="huber", f_scale=HUBER_SCALE, x_scale=scale,
                            ftol=1e-12, xtol=1e-12, gtol=1e-12, max_nfev=500)
        nfev += int(res.nfev)
        x = res.x
        r = y - predict(x)
        dof = max(r.size - n_par, 1)
        s = float(np.sqrt(np.sum(r ** 2) / dof))
        for _ in range(50):  # Huber's proposal 2: sum psi(r/s)^2 = dof kappa
            psi = np.clip(r / s, -HUBER_SCALE, HUBER_SCALE)
            s_new = s * math.sqrt(float(np.sum(psi ** 2)) / (dof * kappa))
            if abs(s_new / s - 1.0) < 1e-8:
                s = s_new
                break
            s = s_new
        change = abs(s / sigma - 1.0)
        sigma = max(s, 1.0)
        if change < 0.01:
            break

    # sandwich covariance of the M-estimate (as tuning.fit.Fitter.covariance)
    z = (y - predict(x)) / sigma
    J = np.empty((idx.size, n_par))
    for j, n in enumerate(names):
        h = 1e-5 if (n.startswith("mu") or n == "mass_scale") else 1.0
        a, b = x.copy(), x.copy()
        a[j] = min(x[j] + h, hi[j])
        b[j] = max(x[j] - h, lo[j])
        J[:, j] = -(predict(a) - predict(b)) / (a[j] - b[j]) / sigma
    psi = np.clip(z, -HUBER_SCALE, HUBER_SCALE)
    dpsi = (np.abs(z) <= HUBER_SCALE).astype(float)
    A = J.T @ (dpsi[:, None] * J)
    Bm = J.T @ ((psi ** 2)[:, None] * J)
    try:
        Ainv = np.linalg.inv(A)
    except np.linalg.LinAlgError:
        Ainv = np.linalg.pinv(A)
    cov = idx.size / max(idx.size - n_par, 1) * Ainv @ Bm @ Ainv
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = np.where(np.outer(se, se) > 0, cov / np.outer(se, se), 0.0)
    pred = predict(x)
    r = y - pred
    lag1 = _lag1_by_trip(r, smp.trip[idx])
    rho = min(max(lag1, 0.0), 0.99)
    warnings = []
    for j, n in enumerate(names):
        if (n.startswith("mu") or n == "mass_scale") and (x[j] <= lo[j] + 1e-9
                                                         or x[j] >= hi[j] - 1e-9):
            warnings.append(f"{label}: {n} = {x[j]:.3g} is at its bound [{lo[j]:g}, {hi[j]:g}]")
    values = unpack(x)
    if "mu_open" not in values:
        values["mu_open"] = mu_o_fixed
    return TripFit(label=label, names=names, values=values,
                   stderr={n: float(v) for n, v in zip(names, se)}, correlation=corr,
                   residual=r, prediction=pred, mask=mask, sigma=sigma,
                   serial_factor=math.sqrt((1 + rho) / (1 - rho)), lag1=lag1,
                   converged=bool(res.success), nfev=nfev, warnings=warnings)


def _lag1_by_trip(r: np.ndarray, trip: np.ndarray) -> float:
    """Lag-1 autocorrelation of the residuals in time order, pairs within one trip."""
    d = r - r.mean()
    den = float(np.dot(d, d))
    if r.size < 3 or den <= 0:
        return 0.0
    same = trip[1:] == trip[:-1]
    return float(np.sum((d[1:] * d[:-1])[same]) / den)


def within_trip_slopes(model: TripModel, fit: TripFit) -> list[dict]:
    """Per trip, the least-squares slope of the residuals of `fit` against the pulling
    speed u (N s/m): a speed effect would show inside every trip with one sign."""
    smp = model.samples
    idx = np.flatnonzero(fit.mask)
    out = []
    for k in sorted(set(smp.trip[idx].tolist())):
        m = smp.trip[idx] == k
        u = -smp.speed[idx][m]
        if m.sum() < 3 or np.std(u) < 1e-3:  # m/s: no speed variation to read a slope from
            continue
        du = u - u.mean()
        # slope = cov(u, r) / var(u)
        slope = float(np.dot(du, fit.residual[m]) / np.dot(du, du))
        out.append({"trip": k + 1, "slope": slope, "speed_std": float(np.std(u))})
    return out


def adequacy(model: TripModel, base: TripFit, block) -> dict[str, dict]:
    """Each extra term fitted beside the base fit: its value, standard errors, the RMS
    change and whether the data call for it: z_serial >= 2, the physical sign, the RMS
    down by 5 % or more, and (the speed term) the same sign inside every trip."""
    out = {}
    slopes = within_trip_slopes(model, base)
    for term in EXTRA_TERMS:
        if term == "hoisting_offset" and block == "fit":
            out[term] = {"identifiable": False, "called_for": False, "unit": "N",
                         "reason": "every trip goes one way, so a per-trip block weight "
                                   "absorbs the offset (use the in-slips block weights)"}
            continue
        f = fit_trips(model, base.mask, block=block, extra=(term,), label=f"with {term}")
        se = f.stderr[term]
        z = f.values[term] / (se * f.serial_factor) if se > 0 else math.inf
        drop = 1.0 - f.rms / base.rms if base.rms > 0 else 0.0
        entry = {
            "identifiable": True,
            "value": f.values[term], "stderr": se, "stderr_serial": se * f.serial_factor,
            "z_serial": z, "rms_residual": f.rms, "rms_reduction": drop,
            "mu_cased": f.values["mu_cased"], "mu_cased_stderr": f.stderr["mu_cased"],
            "mass_scale": f.values["mass_scale"],
            "significant": bool(abs(z) >= CALLED_FOR_Z),
            "physical_sign": bool(f.values[term] > 0),
            "unit": "N s/m" if term == "speed_coefficient" else "N",
        }
        called = z >= CALLED_FOR_Z and drop >= CALLED_FOR_RMS
        if term == "speed_coefficient":
            entry["within_trip_slopes"] = slopes
            entry["consistent_within_trips"] = bool(
                slopes and all(np.sign(x["slope"]) == np.sign(f.values[term]) for x in slopes))
            called = called and entry["consistent_within_trips"]
        entry["called_for"] = bool(called)
        out[term] = entry
    return out


def per_trip(model: TripModel, fit: TripFit) -> list[dict]:
    """Residual statistics of each trip in a fit."""
    smp = model.samples
    trip = smp.trip[fit.mask]
    out = []
    for k in sorted(set(trip.tolist())):
        m = trip == k
        r = fit.residual[m]
        out.append({"trip": k + 1, "n": int(m.sum()), "bias": float(np.mean(r)),
                    "rms": float(np.sqrt(np.mean(r ** 2)))})
    return out
