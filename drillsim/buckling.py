"""Buckling of the string in compression: critical loads, buckled intervals, lock-up.

docs/theory/buckling.md. Per segment, with the bending stiffness E I of the body, the
buoyed weight per length w_b, the mean inclination ᾱ and the radial clearance r:

* radial clearance: r = (D_hole − D_contact) / 2, D_hole the hole or casing ID at the
  segment, D_contact the tool-joint OD where given, else the body OD (the bundle's
  contact radius: r = D_hole/2 − r_c). A stabilizer touches the wall (r = 0): it does
  not buckle (critical loads infinite).
* sinusoidal, straight inclined hole (Dawson & Paslay 1984, "Drillpipe buckling in
  inclined holes", JPT 36(10), SPE-11167-PA):
      F_s = 2 sqrt(E I w_b sin ᾱ / r)
* sinusoidal, curved hole (Wu & Juvkam-Wold 1995, "The effect of wellbore curvature on
  tubular buckling and lockup", J. Energy Resour. Technol. 117(3) 214-218), with the
  signed build rate κ = Δα / ΔL (positive building, negative dropping):
      F_s = (4 E I κ / r) [1 + sqrt(1 + r w_b sin ᾱ / (4 E I κ²))]
          = 4 E I κ / r + sqrt((4 E I κ / r)² + 4 E I w_b sin ᾱ / r)
  (the second form is the one evaluated: it holds for either sign of κ and is
  Dawson-Paslay at κ = 0). In a build the compression presses the pipe onto the outer,
  low side and the load rises; in a drop it lifts the pipe and the load falls.
* helical, straight inclined hole (Chen, Lin & Cheatham 1990, "Tubing and casing
  buckling in horizontal wells", JPT 42(2), SPE-19176-PA), the default:
      F_h = 2 sqrt(2) sqrt(E I w_b sin ᾱ / r) = sqrt(2) F_s
  In a curved hole the same ratio sqrt(2) is applied to the curved-hole F_s (a stated
  assumption: it keeps F_h ≥ F_s and is Chen-Cheatham at κ = 0).
* vertical hole (Wu, Juvkam-Wold & Lu 1993, "Helical buckling of pipes in extended
  reach and horizontal wells", J. Energy Resour. Technol. 115(3)): where sin ᾱ → 0 the
  inclined loads vanish and the pipe's own weight sets the limit,
      F_s,v = 2.55 (E I w_b²)^(1/3),   F_h,v = 5.55 (E I w_b²)^(1/3)
  Each critical load is the larger of its inclined (or curved) and vertical value.
* Mitchell's helical contact force (Mitchell 1986, "Simple frictional analysis of
  helical buckling of tubing", SPE Drilling Eng. 1(6), SPE-13064-PA), per length, added
  to the soft-string normal force where the compression F = −T exceeds F_h:
      w_c = r F² / (4 E I),   per segment N_c = k_h F²,  k_h = r ΔL / (4 E I)

Compression is negative in every axial force (tension positive). Everything SI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drillsim.segments import SegmentBundle

__all__ = [
    "BUCKLING_MODELS",
    "BUCKLED_NONE",
    "BUCKLED_SINUSOIDAL",
    "BUCKLED_HELICAL",
    "BucklingLimits",
    "buckling_limits",
    "buckled_code",
    "buckled_intervals",
    "dawson_paslay",
    "chen_cheatham",
    "wu_juvkam_wold_curved",
    "vertical_sinusoidal",
    "vertical_helical",
    "mitchell_contact_force",
    "radial_clearance",
]

# `simulation.buckling`: the contact-force models of the dynamic and static runs
BUCKLING_MODELS = ("none", "helical_contact")

# the codes of /string/buckling and of `buckled_code`
BUCKLED_NONE = 0
BUCKLED_SINUSOIDAL = 1
BUCKLED_HELICAL = 2

# vertical-hole coefficients of (E I w_b²)^(1/3) (Wu, Juvkam-Wold & Lu 1993)
VERTICAL_SINUSOIDAL_FACTOR = 2.55
VERTICAL_HELICAL_FACTOR = 5.55


# ------------------------------------------------------------------ closed forms


def dawson_paslay(EI, w_b, inc, r):
    """Sinusoidal critical load of a straight inclined hole, N (positive, compression).

    F_s = 2 sqrt(E I w_b sin ᾱ / r)        (Dawson & Paslay 1984, SPE-11167-PA)

    Args: EI (N m²), w_b (N/m, buoyed weight per length), inc (rad), r (m, radial
    clearance, > 0).
    """
    return 2.0 * np.sqrt(EI * w_b * np.sin(inc) / r)


def chen_cheatham(EI, w_b, inc, r):
    """Helical critical load of a straight inclined hole, N (positive, compression).

    F_h = 2 sqrt(2) sqrt(E I w_b sin ᾱ / r)   (Chen, Lin & Cheatham 1990, SPE-19176-PA)
    """
    return 2.0 * np.sqrt(2.0) * np.sqrt(EI * w_b * np.sin(inc) / r)


def wu_juvkam_wold_curved(EI, w_b, inc, r, curvature):
    """Sinusoidal critical load of a curved hole, N (positive, compression).

    F_s = 4 E I κ / r + sqrt((4 E I κ / r)² + 4 E I w_b sin ᾱ / r)
        = (4 E I κ / r) [1 + sqrt(1 + r w_b sin ᾱ / (4 E I κ²))]   (κ > 0)
    (Wu & Juvkam-Wold 1995, J. Energy Resour. Technol. 117(3)); κ = Δα/ΔL in rad/m,
    positive in a build, negative in a drop. Dawson-Paslay at κ = 0.
    """
    a = 4.0 * EI * curvature / r
    # F_s = a + sqrt(a² + 4 E I w_b sin ᾱ / r)
    return a + np.sqrt(a * a + 4.0 * EI * w_b * np.sin(inc) / r)


def vertical_sinusoidal(EI, w_b):
    """Sinusoidal critical load of a vertical hole, N: F = 2.55 (E I w_b²)^(1/3)
    (Wu, Juvkam-Wold & Lu 1993)."""
    return VERTICAL_SINUSOIDAL_FACTOR * np.cbrt(EI * w_b * w_b)


def vertical_helical(EI, w_b):
    """Helical critical load of a vertical hole, N: F = 5.55 (E I w_b²)^(1/3)
    (Wu, Juvkam-Wold & Lu 1993)."""
    return VERTICAL_HELICAL_FACTOR * np.cbrt(EI * w_b * w_b)


def mitchell_contact_force(F, r, EI):
    """Helical contact force per length, N/m: w_c = r F² / (4 E I) (Mitchell 1986,
    SPE-13064-PA), F the compression (N), r the radial clearance (m), EI (N m²)."""
    F = np.asarray(F, dtype=float)
    return r * F * F / (4.0 * EI)


# ------------------------------------------------------------------ per segment


def radial_clearance(bundle: SegmentBundle) -> np.ndarray:
    """r = D_hole / 2 − r_contact per segment, m, never negative (stabilizers: 0).

    r_contact is the tool-joint OD / 2 where given, else the body OD / 2 (the bundle's
    contact radius)."""
    r = 0.5 * np.asarray(bundle.hole_diameter, float) - np.asarray(bundle.contact_radius, float)
    return np.maximum(r, 0.0)


@dataclass(frozen=True)
class BucklingLimits:
    """Critical loads and Mitchell's coefficient of every segment, SI (n,) arrays.

    Loads are magnitudes of compression (positive); +inf where the segment cannot
    buckle (no clearance, or no bending stiffness limit to compute)."""

    radial_clearance: np.ndarray  # m
    bending_stiffness: np.ndarray  # N m², E I of the body
    sinusoidal_critical_load: np.ndarray  # N
    helical_critical_load: np.ndarray  # N
    helical_contact_coefficient: np.ndarray  # 1/N, k_h = r ΔL / (4 E I): N_c = k_h F²


def buckling_limits(bundle: SegmentBundle) -> BucklingLimits:
    """The critical loads of every segment of `bundle` (see the module docstring)."""
    length = np.asarray(bundle.length, float)
    r = radial_clearance(bundle)
    od = np.asarray(bundle.od, float)
    bore = np.asarray(bundle.id, float)
    # I = π/64 (OD⁴ − ID⁴) of the body
    inertia = np.pi / 64.0 * (od**4 - bore**4)
    EI = np.asarray(bundle.segment_youngs_modulus, float) * inertia
    # w_b = W_b / ΔL, buoyed weight per length (N/m)
    w_b = np.abs(np.asarray(bundle.weight_buoyed, float)) / length
    inc = np.asarray(bundle.inc_mean, float)
    # κ = Δα / ΔL, signed build rate (rad/m)
    kappa = np.asarray(bundle.dinc, float) / length
    free = r > 0.0
    r_safe = np.where(free, r, 1.0)
    with np.errstate(invalid="ignore"):
        straight = dawson_paslay(EI, w_b, inc, r_safe)
        curved = wu_juvkam_wold_curved(EI, w_b, inc, r_safe, kappa)
    inclined_s = np.where(kappa == 0.0, straight, curved)
    inclined_h = np.where(kappa == 0.0, chen_cheatham(EI, w_b, inc, r_safe),
                          np.sqrt(2.0) * curved)
    F_s = np.maximum(inclined_s, vertical_sinusoidal(EI, w_b))
    F_h = np.maximum(inclined_h, vertical_helical(EI, w_b))
    F_s = np.where(free, F_s, np.inf)
    F_h = np.where(free, F_h, np.inf)
    # k_h = r ΔL / (4 E I)
    k_h = r * length / (4.0 * EI)
    return BucklingLimits(r, EI, F_s, F_h, k_h)


def buckled_code(axial_force, limits: BucklingLimits) -> np.ndarray:
    """0 none, 1 sinusoidal, 2 helical per segment for axial forces T (N, tension +)."""
    compression = -np.asarray(axial_force, float)
    code = np.where(compression >= limits.sinusoidal_critical_load, BUCKLED_SINUSOIDAL,
                    BUCKLED_NONE)
    return np.where(compression >= limits.helical_critical_load, BUCKLED_HELICAL,
                    code).astype(np.int8)


def _interval_fraction(c_top, c_bottom, F):
    """The part [s0, s1] ⊂ [0, 1] (0 at the top) of a segment where the compression,
    linear from c_top to c_bottom, is at least F; None when there is none."""
    if not np.isfinite(F):
        return None
    if c_top >= F and c_bottom >= F:
        return 0.0, 1.0
    if c_top < F and c_bottom < F:
        return None
    # c(s) = c_top + (c_bottom − c_top) s = F
    s = (F - c_top) / (c_bottom - c_top)
    return (0.0, s) if c_top >= F else (s, 1.0)


def buckled_intervals(md_points, axial_force, critical_load) -> list[list[float]]:
    """[[md_top, md_bottom], ...] where the compression reaches `critical_load`.

    Args:
        md_points: (n+1,) MD of the surface and of every node, m.
        axial_force: (n+1,) axial force at those points, N (tension +).
        critical_load: (n,) critical compression of each segment, N.
    The force is taken linear along each segment; touching intervals are merged.
    """
    md = np.asarray(md_points, float)
    compression = -np.asarray(axial_force, float)
    intervals: list[list[float]] = []
    for i, F in enumerate(np.asarray(critical_load, float)):
        part = _interval_fraction(compression[i], compression[i + 1], F)
        if part is None:
            continue
        top = md[i] + part[0] * (md[i + 1] - md[i])
        bottom = md[i] + part[1] * (md[i + 1] - md[i])
        if intervals and abs(intervals[-1][1] - top) <= 1e-9:
            intervals[-1][1] = float(bottom)
        else:
            intervals.append([float(top), float(bottom)])
    return intervals

