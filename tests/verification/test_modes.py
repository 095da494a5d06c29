"""Verification of the lumped-chain natural frequencies (MODEL.md 11, V6 and V7)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from drillsim.modes import (
    axial_frequencies,
    chain_angular_frequencies,
    chain_frequencies,
    highest_angular_frequency,
    torsional_frequencies,
)
from tests.factories import E_STEEL, G_STEEL, RHO_STEEL, uniform_pipe_bundle

L_STRING = 2870.0  # m
C_AX = math.sqrt(E_STEEL / RHO_STEEL)  # m/s, 5135
C_T = math.sqrt(G_STEEL / RHO_STEEL)  # m/s, 3178


def _uniform_chain(n, m_total=1.0e5, k_rod=3.0e7):
    """N equal masses m = M/N and springs k = k_rod N (k_rod = EA/L), ω0 = sqrt(k/m)."""
    m = np.full(n, m_total / n)
    k = np.full(n, k_rod * n)
    return m, k, math.sqrt(k[0] / m[0])


@pytest.mark.parametrize("n", [10, 60, 120])
def test_v6_chain_closed_form_fixed_free(n):
    m, k, w0 = _uniform_chain(n)
    j = np.arange(1, 6)
    # ω_j = 2 ω0 sin[(2j − 1)π / (2(2N + 1))]
    exact = 2 * w0 * np.sin((2 * j - 1) * np.pi / (2 * (2 * n + 1)))
    # 1e-6 relative (brief); the symmetric tridiagonal solver is accurate to ~1e-13
    np.testing.assert_allclose(chain_angular_frequencies(m, k, 5), exact, rtol=1e-6)
    np.testing.assert_allclose(chain_frequencies(m, k, 5), exact / (2 * np.pi), rtol=1e-6)
    # the highest mode: j = N
    w_max = 2 * w0 * math.sin((2 * n - 1) * math.pi / (2 * (2 * n + 1)))
    assert highest_angular_frequency(m, k) == pytest.approx(w_max, rel=1e-6)


@pytest.mark.parametrize("n", [10, 60, 120])
def test_v6_chain_closed_form_fixed_fixed(n):
    m, k, w0 = _uniform_chain(n)
    j = np.arange(1, 6)
    # ω_j = 2 ω0 sin[jπ / (2(N + 1))], the extra spring to ground equal to the others
    exact = 2 * w0 * np.sin(j * np.pi / (2 * (n + 1)))
    got = chain_angular_frequencies(m, k, 5, bottom="fixed", k_bottom=k[0])
    # 1e-6 relative (brief)
    np.testing.assert_allclose(got, exact, rtol=1e-6)
    w_max = 2 * w0 * math.sin(n * math.pi / (2 * (n + 1)))
    assert highest_angular_frequency(m, k, bottom="fixed", k_bottom=k[0]) == pytest.approx(
        w_max, rel=1e-6)


def test_v6_uniform_pipe_approaches_continuous_rod():
    """First axial and torsional modes of a 2870 m pipe → (2j − 1)c/4L as N grows."""
    f_ax = C_AX / (4 * L_STRING)
    f_t = C_T / (4 * L_STRING)
    # table values of MODEL.md V6, to their printed precision
    assert f_ax == pytest.approx(0.4473, abs=5e-5)
    assert f_t == pytest.approx(0.2769, abs=5e-5)
    errs_ax, errs_t = [], []
    for n, printed in ((10, 0.4256), (60, 0.4436), (120, 0.4455)):
        # steel only (no mud in the axial mass) so that m = ρAL/N exactly
        b = uniform_pipe_bundle(n, L_STRING)
        fa = axial_frequencies(b, 3)
        ft = torsional_frequencies(b, 1)
        # half a unit of the table's last digit
        assert fa[0] == pytest.approx(printed, abs=5e-5)
        errs_ax.append(abs(fa[0] / f_ax - 1))
        errs_t.append(abs(ft[0] / f_t - 1))
        # higher modes follow the closed form of the chain, too
        w0 = math.sqrt(b.k_axial[0] / b.mass[0])
        j = np.arange(1, 4)
        np.testing.assert_allclose(
            fa, 2 * w0 * np.sin((2 * j - 1) * np.pi / (2 * (2 * n + 1))) / (2 * np.pi),
            rtol=1e-6)
    # error falls monotonically with N (lumping at the segment bottom is first order:
    # ~1/(2N+1))
    assert errs_ax[0] > errs_ax[1] > errs_ax[2]
    assert errs_t[0] > errs_t[1] > errs_t[2]
    # N = 60: MODEL.md 3.1 says "within 0.8 %"; the exact chain error is
    # 1 − (2N/(2N+1)) sinc(π/(2(2N+1))) = 0.829 %, so the spec's 0.8 % is a rounding of
    # that figure; 0.85 % is the honest bound
    assert errs_ax[1] < 8.5e-3 and errs_t[1] < 8.5e-3
    # axial and torsional chains share the same relative error (same lumping)
    np.testing.assert_allclose(errs_ax, errs_t, rtol=1e-9)
    # fixed–fixed: f1 → c/2L = 0.8946 Hz. An end spring equal to the others makes the
    # chain N+1 springs long, L (N+1)/N, so f1 ≈ (c/2L) N/(N+1): 1.6 % low at N = 60;
    # 1.7 % bounds that, and the chain's own closed form is met to 1e-6
    assert C_AX / (2 * L_STRING) == pytest.approx(0.8946, abs=5e-5)
    b = uniform_pipe_bundle(60, L_STRING)
    ff = axial_frequencies(b, 1, bottom="fixed", k_bottom=b.k_axial[-1])[0]
    w0 = math.sqrt(b.k_axial[0] / b.mass[0])
    assert ff == pytest.approx(2 * w0 * math.sin(math.pi / (2 * 61)) / (2 * math.pi), rel=1e-6)
    assert ff == pytest.approx(C_AX / (2 * L_STRING), rel=1.7e-2)


def test_v7_torsional_pipe_with_bha_inertia():
    """Fixed top, lumped BHA inertia at the bottom: β tan β = J_pipe/J_BHA, f1 = β c_t/(2πL)."""
    j_pipe, j_bha, n = 180.0, 6.4, 100
    beta = brentq(lambda x: x * math.tan(x) - j_pipe / j_bha, 1e-6, 0.5 * math.pi - 1e-12)
    f1 = beta * C_T / (2 * math.pi * L_STRING)
    # MODEL.md V7: 0.267 Hz, period 3.74 s
    assert f1 == pytest.approx(0.267, abs=5e-4)
    assert 1 / f1 == pytest.approx(3.74, abs=5e-3)
    # pipe with the polar moment that gives J_pipe = ρ I_p L
    ip = j_pipe / (RHO_STEEL * L_STRING)
    inertia = np.full(n, j_pipe / n)
    inertia[-1] += j_bha
    k_t = np.full(n, G_STEEL * ip * n / L_STRING)
    got = chain_frequencies(inertia, k_t, 1)[0]
    # 0.5 % (brief): the chain error is first order in 1/N; measured −0.48 % at N = 100
    assert got == pytest.approx(f1, rel=5e-3)
    # and it converges: N = 400 is ~4× closer
    inertia4 = np.full(4 * n, j_pipe / (4 * n))
    inertia4[-1] += j_bha
    got4 = chain_frequencies(inertia4, np.full(4 * n, G_STEEL * ip * 4 * n / L_STRING), 1)[0]
    assert abs(got4 / f1 - 1) < abs(got / f1 - 1) / 3


def test_boundaries_and_errors():
    m, k, _ = _uniform_chain(8)
    # free–free: one rigid-body mode at 0
    f = chain_frequencies(m, k, 3, top="free")
    assert f[0] == pytest.approx(0.0, abs=1e-6 * f[1])
    # more modes than nodes: all nodes returned
    assert chain_frequencies(m, k, 50).size == 8
    # single node: ω = sqrt(k/m)
    assert chain_angular_frequencies([2.0], [8.0], 1)[0] == pytest.approx(2.0)
    with pytest.raises(ValueError, match="choose one of"):
        chain_frequencies(m, k, top="pinned")
    with pytest.raises(ValueError, match="k_bottom"):
        chain_frequencies(m, k, bottom="fixed")
    with pytest.raises(ValueError):
        chain_frequencies(m, k[:-1])
