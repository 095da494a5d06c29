"""SegmentBundle builders for tests: straight from arrays, no config or survey file.

Every SegmentBundle field is filled consistently (MODEL.md 2.1, 2.3, 3.1):
    A = π/4 (OD² − ID²),  I_p = π/32 (OD⁴ − ID⁴)
    m_i = m' L_i (+ ρ_f π/4 ID² L_i if include_internal_mud),  J_i = ρ_s I_p L_i
    k_a,i = E A / L_i,  k_t,i = G I_p / L_i
    W_air = m' g L,  W_b = (m' g + g(ρ_f A_i − ρ_f A_o)) L  (or w_b L if given)
    minimum curvature: cos β = cos(α2 − α1) − sin α1 sin α2 (1 − cos Δφ),
    ΔTVD = L/2 (cos α1 + cos α2) RF,  RF = tan(β/2)/(β/2)
Defaults are the MODEL.md 9 drill pipe (4-1/2 in, 16.60 lb/ft, 27.4 kg/m adjusted),
steel and mud; the hole is open (cased = 0) with μs = 1.2 μk.
"""

from __future__ import annotations

import math

import numpy as np

from drillsim.segments import G_ACCEL, SegmentBundle

DP_OD = 0.1143  # m, MODEL.md 9
DP_ID = 0.09718  # m
DP_LINEAR_MASS = 27.4  # kg/m, adjusted with tool joints
HOLE = 0.2223  # m, 8-3/4 in
E_STEEL = 207e9  # Pa
G_STEEL = 79.3e9  # Pa
RHO_STEEL = 7850.0  # kg/m3
RHO_MUD = 1150.0  # kg/m3

# V5 J-well (MODEL.md 9 and 11)
KOP = 1100.0  # m
BUILD_RATE = math.radians(10.0) / 30.0  # rad/m, 10°/30 m
LATERAL = 1500.0  # m
W_B = 229.4  # N/m
R_C = 0.05715  # m


def _per_seg(value, n: int) -> np.ndarray:
    """Broadcast a scalar or (n,) value to a float64 (n,) array."""
    arr = np.asarray(value, dtype=float)
    return np.full(n, float(arr)) if arr.ndim == 0 else arr.astype(float).copy()


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Angle wrapped to [−π, π), rad."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi


def bundle_from_stations(md, inc, azi=None, *, od=DP_OD, id=DP_ID, linear_mass=None,
                         E=E_STEEL, G=G_STEEL, rho=RHO_STEEL, fluid_density=RHO_MUD,
                         weight_per_length=None, mu=0.25, static_ratio=1.2,
                         contact_radius=None, hole_diameter=HOLE,
                         include_internal_mud=False, tvd_top=0.0) -> SegmentBundle:
    """A bundle whose segment boundaries are the stations (md, inc, azi).

    Args:
        md: boundary measured depths, m, (n+1,) increasing.
        inc, azi: inclination and azimuth at the boundaries, rad, (n+1,) (azi 0 if None).
        od, id: pipe diameters, m (scalar or (n,)).
        linear_mass: m', kg/m (default ρ A, plain pipe).
        E, G: Pa. rho: steel density, kg/m3. fluid_density: mud, kg/m3 (inside = outside).
        weight_per_length: w_b, N/m, replaces the buoyed weight computed from m'.
        mu: kinetic friction (scalar or (n,)); static_ratio: μs/μk.
        contact_radius: r_c, m (default od/2). hole_diameter: m.
        include_internal_mud: add ρ_f π/4 ID² L to the axial mass.
        tvd_top: TVD of the first station, m.
    """
    md = np.asarray(md, dtype=float)
    inc = np.asarray(inc, dtype=float)
    azi = np.zeros_like(md) if azi is None else np.asarray(azi, dtype=float)
    n = md.size - 1
    length = np.diff(md)
    if n < 1 or np.any(length <= 0.0):
        raise ValueError("md must be increasing with at least two stations")
    a1, a2 = inc[:-1], inc[1:]
    dazi = _wrap(azi[1:] - azi[:-1])
    # cos β = cos(α2 − α1) − sin α1 sin α2 (1 − cos Δφ)
    cos_beta = np.cos(a2 - a1) - np.sin(a1) * np.sin(a2) * (1.0 - np.cos(dazi))
    dogleg = np.arccos(np.clip(cos_beta, -1.0, 1.0))
    # RF = tan(β/2)/(β/2), → 1 for a straight segment
    half = 0.5 * dogleg
    rf = np.where(half > 1e-9, np.tan(half) / np.where(half > 1e-9, half, 1.0), 1.0)
    # ΔTVD = L/2 (cos α1 + cos α2) RF
    dtvd = 0.5 * length * (np.cos(a1) + np.cos(a2)) * rf

    od = _per_seg(od, n)
    id_ = _per_seg(id, n)
    # A = π/4 (OD² − ID²),  I_p = π/32 (OD⁴ − ID⁴)
    area = 0.25 * np.pi * (od**2 - id_**2)
    ip = np.pi / 32.0 * (od**4 - id_**4)
    m_lin = rho * area if linear_mass is None else _per_seg(linear_mass, n)
    # W_air = m' g L
    w_air = m_lin * G_ACCEL * length
    if weight_per_length is None:
        # W_b = (m' g + g(ρ_f A_i − ρ_f A_o)) L
        w_b = (m_lin * G_ACCEL - G_ACCEL * fluid_density * area) * length
    else:
        w_b = _per_seg(weight_per_length, n) * length
    mass_steel = m_lin * length
    mass = mass_steel.copy()
    if include_internal_mud:
        mass += fluid_density * 0.25 * np.pi * id_**2 * length
    mu_k = _per_seg(mu, n)
    r_c = 0.5 * od if contact_radius is None else _per_seg(contact_radius, n)
    return SegmentBundle(
        md_top=md[:-1].copy(), md_bottom=md[1:].copy(), length=length,
        inc_top=a1.copy(), inc_bottom=a2.copy(), inc_mean=0.5 * (a1 + a2),
        azi_top=azi[:-1].copy(), azi_bottom=azi[1:].copy(),
        azi_mean=_wrap(azi[:-1] + 0.5 * dazi), dinc=a2 - a1, dazi=dazi, dogleg=dogleg,
        tvd_bottom=tvd_top + np.cumsum(dtvd),
        od=od, id=id_, area=area, polar_moment=ip, contact_radius=r_c,
        hole_diameter=_per_seg(hole_diameter, n), cased=np.zeros(n),
        mu_static=mu_k * static_ratio, mu_kinetic=mu_k,
        mass=mass, mass_steel=mass_steel, inertia=rho * ip * length,
        # k_a = E A / L,  k_t = G I_p / L
        k_axial=E * area / length, k_torsion=G * ip / length,
        weight_air=w_air, weight_buoyed=w_b,
        component_index=np.zeros(n, dtype=int), component_types=["pipe"],
        fluid_density=fluid_density, youngs_modulus=E, shear_modulus=G,
        steel_density=rho, gravity=G_ACCEL,
        bit_depth=float(md[-1]), hole_depth=float(md[-1]),
        bit_diameter=float(np.max(_per_seg(hole_diameter, n))),
    )


def uniform_pipe_bundle(n: int, length_total: float, od: float = DP_OD, id: float = DP_ID,
                        linear_mass: float | None = None, E: float = E_STEEL,
                        G: float = G_STEEL, rho: float = RHO_STEEL, **kw) -> SegmentBundle:
    """Vertical uniform pipe of n equal segments over length_total (m), from MD 0.

    Args: n, length_total (m), od, id (m), linear_mass (kg/m, default ρ A), E, G (Pa),
    rho (kg/m3); other keywords go to `bundle_from_stations`.
    """
    md = np.linspace(0.0, length_total, n + 1)
    return bundle_from_stations(md, np.zeros(n + 1), od=od, id=id, linear_mass=linear_mass,
                                E=E, G=G, rho=rho, **kw)


def inclined_bundle(n: int, length_total: float, inc: float, azi: float = 0.0,
                    md_top: float = 0.0, **kw) -> SegmentBundle:
    """Straight section at inclination inc (rad) and azimuth azi (rad), n equal segments.

    Args: n, length_total (m), inc, azi (rad), md_top (m); other keywords go to
    `bundle_from_stations` (e.g. weight_per_length, mu, contact_radius).
    """
    md = md_top + np.linspace(0.0, length_total, n + 1)
    return bundle_from_stations(md, np.full(n + 1, inc), np.full(n + 1, azi), **kw)


def _sections(lengths, seg_len: float):
    """Number of equal segments per section: round(L / seg_len), at least 1."""
    return [max(1, int(round(length / seg_len))) for length in lengths]


def j_well_stations(seg_len: float, kop: float = KOP, build_rate: float = BUILD_RATE,
                    lateral: float = LATERAL):
    """Stations (md m, inc rad) of the V5 J-well: vertical, circular build to 90°, lateral.

    R = 1/build_rate; build length R π/2; inclination on the arc α = (md − KOP)/R exact.
    """
    radius = 1.0 / build_rate
    l_build = radius * 0.5 * np.pi
    n_v, n_b, n_h = _sections((kop, l_build, lateral), seg_len)
    md_v = np.linspace(0.0, kop, n_v + 1)
    md_b = np.linspace(kop, kop + l_build, n_b + 1)
    md_h = np.linspace(kop + l_build, kop + l_build + lateral, n_h + 1)
    md = np.concatenate((md_v, md_b[1:], md_h[1:]))
    # α = (md − KOP)/R on the arc, 0 above, 90° below
    inc = np.clip((md - kop) / radius, 0.0, 0.5 * np.pi)
    inc[md >= kop + l_build] = 0.5 * np.pi
    return md, inc


def j_well_bundle(seg_len: float = 30.0, mu: float = 0.25, w_b: float = W_B,
                  r_c: float = R_C, kop: float = KOP, build_rate: float = BUILD_RATE,
                  lateral: float = LATERAL, **kw) -> SegmentBundle:
    """V5 J-well bundle (MODEL.md 11): 1100 m vertical, 10°/30 m build (R = 171.887 m)
    to 90°, 1500 m lateral, TD 2870 m; uniform w_b (N/m), r_c (m), μ.

    Each section is split into equal segments of about seg_len (m).
    """
    md, inc = j_well_stations(seg_len, kop, build_rate, lateral)
    return bundle_from_stations(md, inc, weight_per_length=w_b, mu=mu, contact_radius=r_c,
                                **kw)
