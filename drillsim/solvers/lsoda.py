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
states right after the last node. Bandwidth of this ordering, interior node i at
z-offset c = 9 + 4 i:
  * omega_i' (row c+3) depends on x_{i-1} (column c-4) through the normal force
    N_i(T_i), T_i = (f_i + f_{i+1}) / 2 (or f_i alone), f_i = k (x_i - x_{i-1}) +
    c (v_i - v_{i-1}) [and on v_i through the resultant friction direction]:
    lower bandwidth 7; v_i' depends on x_{i-1}: 5.
  * v_i' (row c+1) depends on v_{i+1} (c+5), omega_i' on omega_{i+1} (c+7): upper 4.
  * top: omega_0' on X_HOOK (7 below, when the top segment can touch the wall), V_HOOK'
    on v_0 (4 above), X_BLOCK' on X_HOOK (4 above, autodriller); the induction quill
    W_TD' on omega_0 (4 above). Top-drive control pi: TD_INT' on W_TD (5 above);
    soft_torque: TD_TLP' on tau_0, i.e. on omega_0 (12 above).
  * bit with a mud motor and an undulating rock face (s0 > 0): v_bit' depends on
    TH_ROTOR (c+6 for the last node): upper 5.
so (lband, uband) = (7, 4) for the prescribed or open-loop induction top drive, (7, 5)
with motor + undulation or a pi speed loop, (7, 12) with soft_torque; smaller when
friction is off everywhere (a vertical string has no normal force). The band is
computed from the structural dependency pattern of the equations
(`structural_pattern`), not hard-coded; the tests check it against a finite-difference
Jacobian.

The energy accumulators (N_E extra integrated states, their derivatives the power
terms) depend on every state, so their rows lie outside any band. They feed back into
nothing (their Jacobian columns are zero), so the band Jacobian that leaves out their
off-band row entries only delays their Newton update by one iteration; their values
are the exact integrals of the power terms to the solver tolerance. They get their own
absolute tolerance (`energy_atol`, J) instead of the state atol.

Jacobian: banded, by grouped finite differences inside numba (`rhs.banded_jacobian`,
lband + uband + 2 right-hand-side evaluations, no Python overhead). With `banded=False`,
or when a user-supplied (lband, uband) does not contain the structural band, LSODA
falls back to its own dense finite-difference Jacobian (slow, O(n) evaluations).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.integrate import ode

from drillsim import layout as L
from drillsim.kernels.rhs import banded_jacobian, outputs, rhs_permuted
from drillsim.kernels.drive_law import speed_set_point
from drillsim.kernels.sampling import mechanical_energy
from drillsim.solvers.fixed import Chunk

TOP_ORDER = (L.TD_TLP, L.X_BLOCK, L.FEED_INT, L.TD_INT, L.TD_TORQUE, L.X_HOOK, L.V_HOOK,
             L.TH_TD, L.W_TD)
BOTTOM_ORDER = (L.X_ROCK, L.W_ROTOR, L.TH_ROTOR)
MAX_STEPS_PER_SAMPLE = 1_000_000  # internal LSODA steps allowed between two samples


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


def structural_pattern(NP: np.ndarray, SP: np.ndarray) -> np.ndarray:
    """dep[r, c] = True when dy_r/dt may depend on y_c (natural layout + energies).

    Conservative where a dependence is state dependent (contact open or closed), exact
    where a parameter removes it (no wall contact possible, no motor, bit off bottom,
    flat rock face, block not on the autodriller).
    """
    n = NP.shape[1]
    b = 4 * n
    m = L.n_state(n) + L.N_E
    dep = np.zeros((m, m), dtype=bool)
    X = lambda i: i
    V = lambda i: n + i
    TH = lambda i: 2 * n + i
    W = lambda i: 3 * n + i
    motor = SP[L.SP_MOTOR] != 0.0
    bit_model = SP[L.SP_BIT_MODEL]
    ib = n - 1
    th_bit = b + L.TH_ROTOR if motor else TH(ib)
    w_bit = b + L.W_ROTOR if motor else W(ib)
    # WOB / TOB / ROP inputs
    bit = set()
    if bit_model != 0.0:
        bit = {X(ib), V(ib), b + L.X_ROCK}
        if SP[L.SP_S0] != 0.0 and SP[L.SP_NB] != 0.0:
            bit |= {th_bit, w_bit}
        if bit_model == 1.0:
            bit.add(w_bit)
    # block velocity inputs
    vblk = {b + L.X_HOOK, b + L.X_BLOCK, b + L.FEED_INT} if SP[L.SP_BLOCK_MODE] == 2.0 else set()

    def axial_spring(i):  # f_i, i = 0..n (n: bit boundary)
        if i == n:
            return set(bit)
        up = (b + L.X_HOOK, b + L.V_HOOK) if i == 0 else (X(i - 1), V(i - 1))
        return {up[0], up[1], X(i), V(i)}

    induction = SP[L.SP_TD_MODEL] != 0.0
    control = SP[L.SP_TD_CONTROL]

    def torsion_spring(i):  # tau_i
        if i == n:
            return set() if motor else set(bit)
        if i == 0:
            up = {b + L.TH_TD, b + L.W_TD} if induction else {b + L.TH_TD}
        else:
            up = {TH(i - 1), W(i - 1)}
        return up | {TH(i), W(i)}

    def put(row, cols):
        for c in cols:
            dep[row, c] = True

    independent = SP[L.SP_COUPLING] != 0.0
    for i in range(n):
        put(X(i), {V(i)})
        put(TH(i), {W(i)})
        ax = axial_spring(i) | axial_spring(i + 1) | {V(i)}
        tq = torsion_spring(i) | torsion_spring(i + 1) | {W(i)}
        # N_i = 0 identically: no azimuth term and no curvature/weight term
        no_contact = (NP[L.NP_DAZI, i] * NP[L.NP_SIN, i] == 0.0
                      and NP[L.NP_DINC, i] == 0.0 and NP[L.NP_W, i] * NP[L.NP_SIN, i] == 0.0)
        if NP[L.NP_MUS, i] > 0.0 and not no_contact:
            tension = axial_spring(i)
            if SP[L.SP_NF_AVG] != 0.0:
                tension |= axial_spring(i + 1)
            ax |= tension | ({V(i)} if independent else {V(i), W(i)})
            tq |= tension | ({W(i)} if independent else {V(i), W(i)})
        if motor and i == ib:
            tq |= {b + L.W_ROTOR, W(ib)}
        put(V(i), ax)
        put(W(i), tq)
    put(b + L.X_HOOK, {b + L.V_HOOK})
    put(b + L.V_HOOK, {b + L.X_HOOK, b + L.V_HOOK, b + L.X_BLOCK} | vblk | axial_spring(0))
    put(b + L.X_BLOCK, vblk)
    if induction:
        quill = {b + L.W_TD}
        put(b + L.TH_TD, quill)
        if control == 0.0:
            put(b + L.W_TD, quill | torsion_spring(0))
        else:
            loop = {b + L.W_TD, b + L.TD_INT}
            if control == 2.0:
                loop |= {b + L.TD_TLP} | torsion_spring(0)
                put(b + L.TD_TLP, {b + L.TD_TLP} | torsion_spring(0))
            put(b + L.TD_INT, loop)
            put(b + L.TD_TORQUE, loop | {b + L.TD_TORQUE})
            put(b + L.W_TD, {b + L.TD_TORQUE} | torsion_spring(0))
    if SP[L.SP_BLOCK_MODE] == 2.0:
        put(b + L.FEED_INT, {b + L.X_HOOK, b + L.X_BLOCK})
    if bit_model == 1.0:
        put(b + L.X_ROCK, bit | {w_bit})
    if motor:
        put(b + L.TH_ROTOR, {b + L.W_ROTOR})
        put(b + L.W_ROTOR, {b + L.W_ROTOR, W(ib)} | bit)
    # energy accumulators: the power terms depend on (nearly) everything
    dep[L.n_state(n):, :L.n_state(n)] = True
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
            that does not contain the structural one falls back to the dense Jacobian.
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
        self.pattern = structural_pattern(self.NP, self.SP)
        self.structural_band = band_of(self.pattern, self.perm, self.n_mech)
        self.band_note = ""
        if not banded:
            band = None
            self.band_note = "dense Jacobian requested"
        elif lband is None and uband is None:
            band = self.structural_band
        else:
            lo = self.structural_band[0] if lband is None else lband
            up = self.structural_band[1] if uband is None else uband
            valid = (isinstance(lo, (int, np.integer)) and isinstance(up, (int, np.integer))
                     and self.structural_band[0] <= lo < self.m
                     and self.structural_band[1] <= up < self.m)
            if valid:
                band = (int(lo), int(up))
            else:
                band = None
                self.band_note = (f"band (lband={lband}, uband={uband}) does not contain the "
                                  f"structural band {self.structural_band}; dense Jacobian used")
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
        self._stepper = self._make_stepper(z0, 0.0, atol_z)
        self._failed = False
        self.message = ""
        self.samples_done = 0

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
        """The state at t = 0 as sample zero."""
        out = np.zeros((L.N_OUT, 1))
        onode = np.zeros((L.N_ONODE, 1, self.n))
        energy = np.zeros((1, L.N_E + 1))
        self._sample(0.0, self.natural(self._z0), out, onode, energy, 0)
        return Chunk(np.zeros(1), out, onode, energy, 0, 0)

    def _fail_node(self, z: np.ndarray) -> int:
        bad = np.nonzero(~np.isfinite(z))[0]
        if bad.size == 0:
            return -1
        i = int(self.perm[bad[0]])
        return i % self.n if i < 4 * self.n else -1

    def run_chunk(self, n_samples: int) -> Chunk:
        """Advance to the next n_samples sample times.

        status 1 with the samples before the failure when LSODA fails or the state
        becomes non-finite (the reason in `self.message`).
        """
        n = self.n
        out = np.zeros((L.N_OUT, n_samples))
        onode = np.zeros((L.N_ONODE, n_samples, n))
        energy = np.zeros((n_samples, L.N_E + 1))
        start = self.samples_done
        times = (np.arange(start, start + n_samples) + 1) * self.interval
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
        Jacobian), Jacobians; the band used and the structural band."""
        iwork = self._stepper._integrator.iwork
        return {"steps": int(iwork[10]), "nfev": int(iwork[11]) + self.jac_fev,
                "njev": int(iwork[12]), "method_last": "bdf" if iwork[18] == 2 else "adams",
                "band": self.band, "structural_band": self.structural_band,
                "smoothing_speed": self.smoothing_speed}
