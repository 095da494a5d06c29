"""Material damping that does not change with the mesh (`simulation.material_damping_length`).

MODEL.md 3.2 puts c = 2 zeta sqrt(k m) on each spring. For pipe of mass m' per length
and axial stiffness EA, k = EA / L and m = m' L, so c / k = 2 zeta L sqrt(m' / EA): a
stiffness-proportional damping whose factor grows with the segment length L, and a
modal damping ratio zeta_j = (c / k) omega_j / 2 that does too (docs/verification/
step_drift.md: a 30 m mesh carries 13 % of a 3 m mesh's agitator hookload fluctuation).
With `material_damping_length: L_ref` each damper is scaled by L_ref / L, so
c / k = 2 zeta L_ref sqrt(m' / EA) on every segment of the same pipe, whatever L.

Checked:
- unset, the dampers are those of MODEL.md 3.2 to the bit (the default is unchanged);
- set, c / k of the drill pipe's segments is the same on a 30, 15 and 7.5 m mesh (to
  rounding, 1e-12) and equals the closed form 2 zeta L_ref sqrt(m' / EA);
- the damping ratio of the string's lowest axial and torsional modes (complex
  eigenvalues of M, C, K) agrees across those meshes within 1 % (the modes' own
  discretisation error is about 0.5 % at 30 m), where unset it grows in proportion to L;
- a run with the option at 3 m takes a stable default step (its limit takes the most
  damped spring) and closes its energy audit.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from drillsim import layout as L
from drillsim import simulation
from drillsim.config.loader import load_plan
from drillsim.simulation import prepare

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"
ZETA = 0.03  # simulation.material_damping_ratio of the shipped plans
L_REF = 30.0  # m


def model_of(seg: float, *more: str):
    return prepare(load_plan(HORIZONTAL, [f"simulation.segment_length={seg}", *more]))


def test_unset_the_dampers_are_those_of_model_3_2():
    model = model_of(30)
    b = model.bundle
    assert np.array_equal(model.NP[L.NP_CA], 2.0 * ZETA * np.sqrt(b.k_axial * b.mass))
    assert np.array_equal(model.NP[L.NP_CT], 2.0 * ZETA * np.sqrt(b.k_torsion * b.inertia))


def _pipe(model):
    """The segments of the first drill pipe (0-820 m), wholly inside it."""
    b = model.bundle
    return (b.md_bottom <= 820.0 + 1e-6) & (b.length > 1.0)


@pytest.mark.parametrize("seg", [30.0, 15.0, 7.5])
def test_the_damping_factor_of_the_pipe_does_not_change_with_the_mesh(seg):
    model = model_of(seg, f"simulation.material_damping_length={L_REF}")
    b, NP = model.bundle, model.NP
    pipe = _pipe(model)
    # c / k = 2 zeta L_ref sqrt(m' / EA), with m' = m / L and EA = k L
    m_per_length = b.mass[pipe] / b.length[pipe]
    ea = b.k_axial[pipe] * b.length[pipe]
    expected = 2.0 * ZETA * L_REF * np.sqrt(m_per_length / ea)
    assert NP[L.NP_CA][pipe] / NP[L.NP_KA][pipe] == pytest.approx(expected, rel=1e-12)
    j_per_length = b.inertia[pipe] / b.length[pipe]
    gj = b.k_torsion[pipe] * b.length[pipe]
    expected_t = 2.0 * ZETA * L_REF * np.sqrt(j_per_length / gj)
    assert NP[L.NP_CT][pipe] / NP[L.NP_KT][pipe] == pytest.approx(expected_t, rel=1e-12)
    # the same pipe, the same factor on every mesh
    assert np.ptp(NP[L.NP_CA][pipe] / NP[L.NP_KA][pipe]) < 1e-12 * expected.max()


def _lowest_mode_damping(mass, k, c) -> float:
    """Damping ratio -Re(lambda)/|lambda| of the lowest mode of the chain (top fixed,
    bottom free): spring i joins node i-1 to node i, spring 0 the top to node 0."""
    n = len(mass)
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    for i in range(n):
        K[i, i] += k[i]
        C[i, i] += c[i]
        if i > 0:
            for A, v in ((K, k[i]), (C, c[i])):
                A[i - 1, i - 1] += v
                A[i - 1, i] -= v
                A[i, i - 1] -= v
    Minv = 1.0 / mass
    # x'' = -M^-1 (C x' + K x): the first-order system [x, v]
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv[:, None] * K
    A[n:, n:] = -Minv[:, None] * C
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    lowest = lam[np.argmin(np.abs(lam))]
    return float(-lowest.real / abs(lowest))


@pytest.mark.parametrize("chain", ["axial", "torsional"])
def test_the_lowest_modes_damping_does_not_change_with_the_mesh(chain):
    rows = {"axial": (L.NP_M, L.NP_KA, L.NP_CA), "torsional": (L.NP_J, L.NP_KT, L.NP_CT)}
    m_row, k_row, c_row = rows[chain]
    found = {}
    for option in ("set", "unset"):
        extra = [f"simulation.material_damping_length={L_REF}"] if option == "set" else []
        for seg in (30.0, 15.0, 7.5):
            NP = model_of(seg, *extra).NP
            found[option, seg] = _lowest_mode_damping(NP[m_row], NP[k_row], NP[c_row])
    for seg in (15.0, 7.5):
        assert found["set", seg] == pytest.approx(found["set", 30.0], rel=0.01), found
        # unset: zeta_1 = (c / k) omega_1 / 2 with c / k in proportion to L
        assert found["unset", seg] == pytest.approx(found["unset", 30.0] * seg / 30.0,
                                                    rel=0.05), found
    assert found["set", 30.0] == pytest.approx(found["unset", 30.0], rel=0.2)


def test_a_run_with_it_at_3_m_is_stable_at_its_default_step(tmp_path):
    loaded = load_plan(HORIZONTAL, ["simulation.segment_length=3",
                                    f"simulation.material_damping_length={L_REF}",
                                    "simulation.output.interval=0.05"])
    result = simulation.run(loaded, tmp_path / "r.h5", duration=1.0)
    assert result.complete
    plain = simulation.make_solver(prepare(load_plan(
        HORIZONTAL, ["simulation.segment_length=3", "simulation.output.interval=0.05"])))
    # ten times the damping on 3 m springs: a shorter limit than without it
    assert result.dt < plain[0].dt
    assert math.isfinite(result.energy["relative_residual"])
    assert result.energy["relative_residual"] < 1e-3
