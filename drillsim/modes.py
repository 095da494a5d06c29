"""Natural frequencies of the lumped axial and torsional chains (MODEL.md 3.1, V6, V7).

The lumped string of MODEL.md 3.1 is a chain: node i carries the mass m_i (or inertia
J_i); spring i (k_i) joins node i−1 to node i, and spring 0 joins the top (surface) to
node 0. Its free vibration is the generalised eigenproblem

    K φ = ω² M φ,   M = diag(m),   K tridiagonal,

solved as the standard symmetric tridiagonal problem A ψ = ω² ψ with
A = M^{-1/2} K M^{-1/2}, ψ = M^{1/2} φ (scipy.linalg.eigh_tridiagonal):

    A_ii = (k_i + k_{i+1}) / m_i,   A_{i,i+1} = −k_{i+1} / sqrt(m_i m_{i+1}),

with k_0 dropped for a free top, and k_n = 0 for a free bottom or k_n = k_bottom for a
bottom fixed through a spring to ground.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import eigh_tridiagonal

from drillsim.segments import SegmentBundle

__all__ = [
    "BOUNDARIES",
    "axial_frequencies",
    "chain_angular_frequencies",
    "chain_frequencies",
    "highest_angular_frequency",
    "torsional_frequencies",
]

BOUNDARIES = ("fixed", "free")


def _check_boundary(name: str, value: str) -> None:
    if value not in BOUNDARIES:
        raise ValueError(f"unknown {name} boundary {value!r}; choose one of {BOUNDARIES}")


def _chain_tridiagonal(mass, k, top: str, bottom: str, k_bottom):
    """Diagonal and off-diagonal of A = M^{-1/2} K M^{-1/2} of the chain, 1/s².

    A_ii = (k_i + k_{i+1}) / m_i,   A_{i,i+1} = −k_{i+1} / sqrt(m_i m_{i+1})

    Args:
        mass: node masses m_i, kg (or inertias J_i, kg m²), (n,).
        k: springs k_i, N/m (or N m/rad), (n,); k_i joins node i−1 to i, k_0 the top.
        top: "fixed" (k_0 to ground) or "free" (k_0 ignored).
        bottom: "free" or "fixed" (spring k_bottom from node n−1 to ground).
        k_bottom: spring to ground below the last node, same unit as k.
    """
    _check_boundary("top", top)
    _check_boundary("bottom", bottom)
    m = np.asarray(mass, dtype=np.float64)
    k = np.asarray(k, dtype=np.float64)
    if m.ndim != 1 or m.shape != k.shape or m.size == 0:
        raise ValueError(f"mass and k must be 1-D of the same length >= 1, "
                         f"got {m.shape} and {k.shape}")
    if np.any(m <= 0.0) or np.any(k < 0.0):
        raise ValueError("masses must be > 0 and springs >= 0")
    if bottom == "fixed":
        if k_bottom is None or not (k_bottom > 0.0):
            raise ValueError(f"bottom='fixed' needs k_bottom > 0, got {k_bottom!r}")
        kb = float(k_bottom)
    else:
        kb = 0.0
    k_above = k.copy()
    if top == "free":
        k_above[0] = 0.0
    k_below = np.concatenate((k[1:], [kb]))
    # A_ii = (k_i + k_{i+1}) / m_i
    diag = (k_above + k_below) / m
    # A_{i,i+1} = −k_{i+1} / sqrt(m_i m_{i+1})
    off = -k[1:] / np.sqrt(m[:-1] * m[1:])
    return diag, off


def _eigenvalues(diag, off, lo: int, hi: int) -> np.ndarray:
    """Eigenvalues lo..hi (ascending, inclusive) of the symmetric tridiagonal matrix."""
    if diag.size == 1:
        return diag.copy()
    return eigh_tridiagonal(diag, off, eigvals_only=True, select="i",
                            select_range=(lo, hi))


def chain_angular_frequencies(mass, k, n_modes: int = 5, top: str = "fixed",
                              bottom: str = "free", k_bottom=None) -> np.ndarray:
    """Lowest natural angular frequencies of the lumped chain, rad/s (ascending).

    K φ = ω² M φ  →  ω_j = sqrt(λ_j(M^{-1/2} K M^{-1/2}))

    Args: see `chain_frequencies`. Returns min(n_modes, n) values; rigid-body modes
    (free–free) come out as 0.
    """
    diag, off = _chain_tridiagonal(mass, k, top, bottom, k_bottom)
    if n_modes < 1:
        raise ValueError(f"n_modes must be >= 1, got {n_modes}")
    count = min(int(n_modes), diag.size)
    lam = _eigenvalues(diag, off, 0, count - 1)
    # ω = sqrt(λ), rounding noise of zero modes clipped
    return np.sqrt(np.clip(lam, 0.0, None))


def chain_frequencies(mass, k, n_modes: int = 5, top: str = "fixed", bottom: str = "free",
                      k_bottom=None) -> np.ndarray:
    """Lowest natural frequencies of the lumped chain, Hz (ascending).

    K φ = ω² M φ,  f_j = ω_j / 2π      (MODEL.md 3.1 chain; V6 for the uniform case,
    ω_j = 2 ω0 sin[(2j−1)π / (2(2N+1))] fixed–free, 2 ω0 sin[jπ / (2(N+1))] fixed–fixed)

    Args:
        mass: node masses m_i, kg (axial) or inertias J_i, kg m² (torsional), (n,).
        k: springs k_i, N/m or N m/rad, (n,); spring i joins node i−1 to node i and
            spring 0 joins the top to node 0.
        n_modes: number of modes wanted (at most n are returned).
        top: "fixed" (spring 0 to ground) or "free" (spring 0 ignored).
        bottom: "free" or "fixed" (needs k_bottom).
        k_bottom: spring from the last node to ground for bottom="fixed", N/m or N m/rad.

    Returns:
        f_1 … f_m, Hz.
    Reference: lumped-parameter drillstring, MODEL.md 3.1 (after Sarker et al. 2017).
    """
    # f = ω / 2π
    return chain_angular_frequencies(mass, k, n_modes, top, bottom, k_bottom) / (2.0 * np.pi)


def highest_angular_frequency(mass, k, top: str = "fixed", bottom: str = "free",
                              k_bottom=None) -> float:
    """Largest natural angular frequency ω_max of the chain, rad/s (for step limits).

    ω_max = sqrt(λ_max(M^{-1/2} K M^{-1/2}))   (explicit schemes need dt < 2/ω_max)

    Args: mass (kg or kg m²), k (N/m or N m/rad), top, bottom, k_bottom as in
    `chain_frequencies`.
    """
    diag, off = _chain_tridiagonal(mass, k, top, bottom, k_bottom)
    lam = _eigenvalues(diag, off, diag.size - 1, diag.size - 1)
    return float(np.sqrt(max(float(lam[-1]), 0.0)))


def axial_frequencies(bundle: SegmentBundle, n_modes: int = 5, top: str = "fixed",
                      bottom: str = "free", k_bottom=None) -> np.ndarray:
    """Axial natural frequencies of the lumped string, Hz: masses `mass`, springs `k_axial`.

    K_ax φ = ω² M φ,  m_i = m'_i L_i,  k_a,i = E A_i / L_i     (MODEL.md 3.1)

    Args: bundle (mass kg, k_axial N/m), n_modes, top, bottom, k_bottom (N/m).
    """
    return chain_frequencies(bundle.mass, bundle.k_axial, n_modes, top, bottom, k_bottom)


def torsional_frequencies(bundle: SegmentBundle, n_modes: int = 5, top: str = "fixed",
                          bottom: str = "free", k_bottom=None) -> np.ndarray:
    """Torsional natural frequencies of the lumped string, Hz: `inertia`, `k_torsion`.

    K_t φ = ω² J φ,  J_i = ρ I_p,i L_i,  k_t,i = G I_p,i / L_i   (MODEL.md 3.1)

    Args: bundle (inertia kg m², k_torsion N m/rad), n_modes, top, bottom,
    k_bottom (N m/rad).
    """
    return chain_frequencies(bundle.inertia, bundle.k_torsion, n_modes, top, bottom,
                             k_bottom)
