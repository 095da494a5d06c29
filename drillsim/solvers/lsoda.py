"""Variable-step verification solver: scipy's LSODA on the smooth right-hand side.

MODEL.md 3.4: a variable-step solver is usable only with smoothed friction, so this is
the "smooth" mode for verification of the fixed-step integrator
(`drillsim.kernels.rhs`: tanh-regularised kinetic wall friction, no asperity states,
no static friction). It is not a replacement for the fixed-step solver on stick-slip.

Permuted, banded state. The layout of `drillsim.layout` (all x, all v, all theta, all
omega, extras) has a Jacobian with entries ~n away from the diagonal. LSODA integrates
instead the permuted state z[k] = y[perm[k]]:

    z = [TD_TLP, X_BLOCK, FEED_INT, TD_INT, TD_TORQUE,
         X_HOOK, V_HOOK, TH_TD, W_TD,                              top (9)
         x_0, v_0, theta_0, omega_0, ..., x_{n-1}, ..., omega_{n-1},  nodes (4 n)
         X_ROCK, W_ROTOR, TH_ROTOR,                                bottom (3)
         E_0 ... E_{N_E-1}]                                        energy accumulators

The top states that node 0 depends on (hook, quill) sit right above it, the bit
states right after the last node, so every coupling is local in z.

The band is derived, never written down: at start-up `derived_pattern` perturbs every
state at a few generic states near the start (`probe_states`, inside and after the
start-up ramp) and takes the union of the nonzeros of the finite-difference Jacobian
of `rhs` (`rhs.dependency_pattern`); `band_of` gives (lband, uband) of that pattern in
the permuted order. A new coupling in the equations (a friction law, a normal-force
model, a controller state) is found by the same probe, without an edit here. What it
finds today, interior node i at z-offset c = 9 + 4 i:
  * omega_i' (row c+3) depends on x_{i-1} (column c-4) through the normal force
    N_i(T_i): lower bandwidth 7; v_i' on v_{i+1}, omega_i' on omega_{i+1}: upper 4;
  * the pi speed loop (TD_INT' on W_TD) or a mud motor with an undulating rock face
    (v_bit' on TH_ROTOR): upper 5; soft_torque (TD_TLP' on tau_0, i.e. omega_0): 12;
so (7, 4), (7, 5) or (7, 12); (5, 4) without any wall contact (a vertical string). The
probe costs (4 n + N_EXTRA + N_E) right-hand-side evaluations per probe state and time.
The probes see only the dependences active at them (a contact that is closed, a loop
that is not saturated); the states are chosen so that the start's contacts and loops
are active. A dependence they miss would only make the Jacobian approximate (slower
Newton convergence), never the solution wrong.

The energy accumulators (N_E extra integrated states, their derivatives the power
terms) depend on every state, so their rows lie outside any band. They feed back into
nothing (their Jacobian columns are zero), so the band Jacobian that leaves out their
off-band row entries only delays their Newton update by one iteration; their values
are the exact integrals of the power terms to the solver tolerance. They get their own
absolute tolerance (`energy_atol`, J) instead of the state atol.

Jacobian: banded, by grouped finite differences inside numba (`rhs.banded_jacobian`,
lband + uband + 2 right-hand-side evaluations, no Python overhead). With `banded=False`,
or when a user-supplied (lband, uband) does not contain the derived band, LSODA
falls back to its own dense finite-difference Jacobian (slow, O(n) evaluations).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.integrate import ode

from drillsim import layout as L
from drillsim.kernels.drive_law import speed_set_point
from drillsim.kernels.rhs import banded_jacobian, dependency_pattern, outputs, rhs_permuted
from drillsim.kernels.sampling import mechanical_energy
from drillsim.solvers import sample_time, sample_times
from drillsim.solvers.fixed import Chunk

TOP_ORDER = (L.TD_TLP, L.X_BLOCK, L.FEED_INT, L.TD_INT, L.TD_TORQUE, L.X_HOOK, L.V_HOOK,
             L.TH_TD, L.W_TD)
BOTTOM_ORDER = (L.X_ROCK, L.W_ROTOR, L.TH_ROTOR)
MAX_STEPS_PER_SAMPLE = 1_000_000  # internal LSODA steps allowed between two samples
PROBE_STATES = 3  # random states at which the Jacobian pattern is taken (per probe time)
PROBE_STEP = 1e-6  # relative perturbation of the pattern's finite differences


def permutation(n: int) -> np.ndarray:
    """perm with z[k] = y[perm[k]] (y: natural layout + N_E energies), length 4n+N_EXTRA+N_E."""
    b = 4 * n
    perm = [b + k for k in TOP_ORDER]
    for i in range(n):
        perm += [i, n + i, 2 * n + i, 3 * n + i]
    perm += [b + k for k in BOTTOM_ORDER]
    perm += [b + L.N_EXTRA + k for k in range(L.N_E)]
    perm = np.array(perm, dtype=np.int64)
    assert sorted(perm.tolist()) == list(range(L.n_state(n) + L.N_E))
    return perm


def probe_states(model, SP: np.ndarray, count: int = PROBE_STATES,
                 seed: int = 20240611) -> list[np.ndarray]:
    """A few generic states near the start (natural layout + energies) at which the
    dependency pattern is taken: the initial state with small random displacements and
    twists, random velocities of a few smoothing speeds, every node and the bit turning
    forward near the set speed, the controllers near their operating point; reproducible
    (fixed seed). Generic means no velocity, speed error or twist is exactly zero, so no
    dependence vanishes by symmetry, while contacts, the bit and the controllers stay in
    the state the start puts them in."""
    rng = np.random.default_rng(seed)
    n = model.n
    b = 4 * n
    m = L.n_state(n) + L.N_E
    v_s = float(SP[L.SP_V_B])
    w_ref = max(abs(float(SP[L.SP_OMEGA_SET])), 1.0)
    states = []
    for _ in range(count):
        y = np.zeros(m)
        y[:L.n_state(n)] = model.y0
        y[:n] += 1e-6 * rng.standard_normal(n)
        y[n:2 * n] = 10.0 * v_s * rng.standard_normal(n)
        turn = rng.uniform(0.0, 2.0 * math.pi)  # a common rotation: no torque from it
        y[2 * n:3 * n] += turn + 1e-4 * rng.standard_normal(n)
        y[3 * n:4 * n] = w_ref * (1.0 + 0.01 * rng.standard_normal(n))
        y[b + L.X_HOOK] += 1e-6 * rng.standard_normal()
        y[b + L.V_HOOK] = 10.0 * v_s * rng.standard_normal()
        y[b + L.TH_TD] += turn + 1e-4 * rng.standard_normal()
        y[b + L.W_TD] = w_ref * (1.0 + 1e-4 * rng.standard_normal())
        y[b + L.X_BLOCK] += 1e-6 * rng.standard_normal()
        y[b + L.FEED_INT] = rng.standard_normal()
        y[b + L.TH_ROTOR] += rng.uniform(0.0, 2.0 * math.pi)
        y[b + L.W_ROTOR] += w_ref * (1.0 + 0.01 * rng.standard_normal())
        y[b + L.TD_INT] = 1e-4 * rng.standard_normal()
        y[b + L.TD_TORQUE] = rng.standard_normal()
        y[b + L.TD_TLP] = rng.standard_normal()
        y[L.n_state(n):] = rng.uniform(0.0, 1.0, L.N_E)
        states.append(y)
    return states


def probe_times(SP: np.ndarray) -> tuple[float, ...]:
    """Times inside and after the start-up ramp (the soft-torque loop switches there)."""
    ramp = float(SP[L.SP_RAMP])
    if ramp > 0.0:
        return (0.5 * ramp, ramp + 1.0)
    return (0.0, 1.0)


def derived_pattern(model, NP: np.ndarray, SP: np.ndarray) -> np.ndarray:
    """dep[r, c] = True when dy_r/dt depends on y_c (natural layout + energies): the union
    of the nonzeros of the finite-difference Jacobian of `rhs` over `probe_states` x
    `probe_times`. Nothing of the model's structure is written here: what the equations
    couple, the finite differences find."""
    m = L.n_state(model.n) + L.N_E
    dep = np.zeros((m, m), dtype=np.bool_)
    for t in probe_times(SP):
        for y in probe_states(model, SP):
            dependency_pattern(t, y, NP, SP, PROBE_STEP, dep)
    return dep


def band_of(dep: np.ndarray, perm: np.ndarray, n_band: int) -> tuple[int, int]:
    """(lband, uband) of the permuted pattern, rows and columns limited to the first n_band."""
    p = dep[np.ix_(perm, perm)][:n_band, :n_band]
    rows, cols = np.nonzero(p)
    if rows.size == 0:
        return 0, 0
    return int(max(0, np.max(rows - cols))), int(max(0, np.max(cols - rows)))


class LsodaSolver:
    """LSODA on the smooth right-hand side; the interface of `FixedStepSolver`.

    Args:
        model: `drillsim.model.Model`.
        interval: output sample interval, s.
        rtol, atol: LSODA tolerances (atol for every mechanical state, SI units).
        smoothing_speed: v_s of the tanh friction, m/s (default: the stick band
            SP[SP_V_B], MODEL.md 3.4); larger is less stiff and less exact.
        lband, uband: override the computed Jacobian band of the permuted state; a band
            that does not contain the derived one falls back to the dense Jacobian.
        banded: False for LSODA's dense finite-difference Jacobian.
        energy_atol: absolute tolerance of the energy accumulators, J.
        max_step: largest internal step, s.
    """

    name = "lsoda"

    def __init__(self, model, interval: float, rtol: float = 1e-6, atol: float = 1e-8, *,
                 smoothing_speed: float | None = None, lband: int | None = None,
                 uband: int | None = None, banded: bool = True, energy_atol: float = 1e-3,
                 max_step: float = math.inf):
        self.model = model
        self.interval = float(interval)
        self.dt = None
        self.rtol = rtol
        self.atol = atol
        n = model.n
        self.n = n
        self.NP = np.ascontiguousarray(model.NP, dtype=float)
        self.SP = np.array(model.SP, dtype=float)
        if smoothing_speed is not None:
            if not smoothing_speed > 0.0:
                raise ValueError("smoothing_speed must be positive")
            self.SP[L.SP_V_B] = smoothing_speed
        self.smoothing_speed = float(self.SP[L.SP_V_B])
        self.n_mech = L.n_state(n)
        self.m = self.n_mech + L.N_E
        self.perm = permutation(n)
        self.pattern = derived_pattern(model, self.NP, self.SP)
        self.derived_band = band_of(self.pattern, self.perm, self.n_mech)
        self.band_note = ""
        if not banded:
            band = None
            self.band_note = "dense Jacobian requested"
        elif lband is None and uband is None:
            band = self.derived_band
        else:
            lo = self.derived_band[0] if lband is None else lband
            up = self.derived_band[1] if uband is None else uband
            valid = (isinstance(lo, (int, np.integer)) and isinstance(up, (int, np.integer))
                     and self.derived_band[0] <= lo < self.m
                     and self.derived_band[1] <= up < self.m)
            if valid:
                band = (int(lo), int(up))
            else:
                band = None
                self.band_note = (f"band (lband={lband}, uband={uband}) does not contain the "
                                  f"derived band {self.derived_band}; dense Jacobian used")
                warnings.warn(f"LsodaSolver: {self.band_note}", stacklevel=2)
        self.band = band

        # initial state (natural layout + energies), permuted
        y0 = np.zeros(self.m)
        y0[:self.n_mech] = model.y0
        if self.SP[L.SP_TD_MODEL] == 0.0:
            y0[4 * n + L.W_TD] = speed_set_point(0.0, self.SP)
        self._y_nat = np.empty(self.m)
        self._dy_nat = np.empty(self.m)
        z0 = y0[self.perm].copy()
        atol_z = np.full(self.m, float(atol))
        atol_z[self.n_mech:] = energy_atol  # energies are last in z
        self.jac_fev = 0  # rhs evaluations inside the numba Jacobian (LSODA counts its own)
        self.max_step = max_step
        self._z0 = z0
        self._t0 = 0.0
        self._atol_z = atol_z
        self._stepper = self._make_stepper(z0, 0.0, atol_z)
        self._failed = False
        self.message = ""
        self.samples_done = 0  # global sample count: time = samples_done * interval

    def _make_stepper(self, z0, t0, atol_z):
        """ODEPACK LSODA through `scipy.integrate.ode`: one call per output sample
        (itask 1: LSODA steps past the sample time and interpolates its Nordsieck
        history there), so the Python cost is per sample, not per internal step. The
        `scipy.integrate.LSODA` class would pay the call overhead on every step."""
        jac = self._jac if self.band is not None else None
        solver = ode(self._fun, jac)
        opts = {"rtol": self.rtol, "atol": atol_z, "nsteps": MAX_STEPS_PER_SAMPLE}
        if math.isfinite(self.max_step):
            opts["max_step"] = self.max_step
        if self.band is not None:
            opts.update(lband=self.band[0], uband=self.band[1])
        solver.set_integrator("lsoda", **opts)
        solver.set_initial_value(z0, t0)
        return solver

    # ---- callbacks for LSODA (permuted state)
    def _fun(self, t, z):
        dz = np.empty(self.m)
        rhs_permuted(t, z, self.perm, self.NP, self.SP, self._y_nat, self._dy_nat, dz)
        return dz

    def _jac(self, t, z):
        lband, uband = self.band
        dz0 = np.empty(self.m)
        z = np.ascontiguousarray(z, dtype=float)
        rhs_permuted(t, z, self.perm, self.NP, self.SP, self._y_nat, self._dy_nat, dz0)
        jac = np.empty((lband + uband + 1, self.m))
        banded_jacobian(t, z, dz0, self.perm, self.NP, self.SP, lband, uband, self.n_mech, jac)
        self.jac_fev += min(lband + uband + 1, self.n_mech) + 1
        return jac

    # ---- interface
    @property
    def sample_interval(self) -> float:
        return self.interval

    def natural(self, z: np.ndarray) -> np.ndarray:
        """The natural-layout state (+ energies) of a permuted state z."""
        y = np.empty(self.m)
        y[self.perm] = z
        return y

    def _sample(self, t, y, out, onode, energy, s):
        outputs(t, y, self.NP, self.SP, out[:, s], onode[:, s, :])
        energy[s, :L.N_E] = y[self.n_mech:]
        energy[s, L.N_E] = mechanical_energy(y, self.NP, self.SP)

    def initial_sample(self) -> Chunk:
        """The state at t = 0 (or at the restored time) as sample zero."""
        out = np.zeros((L.N_OUT, 1))
        onode = np.zeros((L.N_ONODE, 1, self.n))
        energy = np.zeros((1, L.N_E + 1))
        self._sample(self._t0, self.natural(self._z0), out, onode, energy, 0)
        return Chunk(np.full(1, self._t0), out, onode, energy, 0, 0)

    def carried_state(self) -> dict:
        """The state at the last sample (copies, natural layout): the mechanical state,
        the energy accumulators and the global sample count. LSODA's own history (its
        step size and order) is not carried: a restored run starts LSODA afresh there."""
        y = self.natural(np.asarray(self._stepper.y, dtype=float))
        return {"y": y[:self.n_mech].copy(), "energy": y[self.n_mech:].copy(),
                "samples": self.samples_done,
                "time": sample_time(self.samples_done, self.interval)}

    def restore(self, state: dict) -> None:
        """Continue from a `carried_state`: LSODA restarts from that state and time."""
        y = np.zeros(self.m)
        y[:self.n_mech] = state["y"]
        y[self.n_mech:] = state["energy"]
        self.samples_done = int(state["samples"])
        self._t0 = sample_time(self.samples_done, self.interval)
        self._z0 = y[self.perm].copy()
        self._stepper = self._make_stepper(self._z0, self._t0, self._atol_z)
        self._failed = False

    def _fail_node(self, z: np.ndarray) -> int:
        bad = np.nonzero(~np.isfinite(z))[0]
        if bad.size == 0:
            return -1
        i = int(self.perm[bad[0]])
        return i % self.n if i < 4 * self.n else -1

    def run_chunk(self, n_samples: int, node_rows: tuple[int, int] = (0, 1)) -> Chunk:
        """Advance to the next n_samples sample times (every along-string channel is
        recorded: `node_rows`, the fixed step's saving, does not apply here).

        status 1 with the samples before the failure when LSODA fails or the state
        becomes non-finite (the reason in `self.message`).
        """
        n = self.n
        out = np.zeros((L.N_OUT, n_samples))
        onode = np.zeros((L.N_ONODE, n_samples, n))
        energy = np.zeros((n_samples, L.N_E + 1))
        start = self.samples_done
        times = sample_times(start + 1, n_samples, self.interval)
        st = self._stepper
        written = 0
        status = 0
        node = 0
        if self._failed:
            return Chunk(times[:0], out[:, :0], onode[:, :0], energy[:0], 1, -1)
        for s, ts in enumerate(times):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                try:
                    z = st.integrate(ts)
                    ok = st.successful()
                    reason = "; ".join(str(w.message) for w in caught)
                except Exception as exc:  # noqa: BLE001 - any failure ends the run
                    z = np.full(self.m, np.nan)
                    ok = False
                    reason = f"{type(exc).__name__}: {exc}"
            if not ok or not np.all(np.isfinite(z)):
                self._failed = True
                status = 1
                node = self._fail_node(z)
                self.message = ((reason or "non-finite state")
                                + f" (integrating to t = {ts:.6g} s, reached t = {st.t:.6g} s)")
                break
            self._sample(ts, self.natural(z), out, onode, energy, s)
            written += 1
        self.samples_done += written
        return Chunk(times[:written], out[:, :written], onode[:, :written], energy[:written],
                     status, node)

    def stats(self) -> dict:
        """LSODA counters: internal steps, rhs evaluations (its own + those of the numba
        Jacobian), Jacobians; the band used and the derived band."""
        iwork = self._stepper._integrator.iwork
        return {"steps": int(iwork[10]), "nfev": int(iwork[11]) + self.jac_fev,
                "njev": int(iwork[12]), "method_last": "bdf" if iwork[18] == 2 else "adams",
                "band": self.band, "derived_band": self.derived_band,
                "smoothing_speed": self.smoothing_speed}
