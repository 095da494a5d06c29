"""Validated well plan -> SI segment bundle (MODEL.md 3.1), built once.

Plan units (deg) become SI (rad) here, with the factors of `drillsim.units`; the
scalars of the machinery (rpm -> rad/s) are converted by `drillsim.parameters`.

Material. Each tubular component has its own Young's modulus E, shear modulus G and
density rho: the plan's `material`, unless the component overrides them (a
non-magnetic collar, aluminium or titanium pipe). The bit, a rigid boundary with no
section, always takes the plan's material. The density enters where a material density
is physically needed, and only there:

- the default linear mass m' = rho A of a tubular without `linear_mass` (with
  `linear_mass` given, m' is that value: tool joints and upsets included);
- the rotational inertia J = rho I_p L (m' / (rho A)): the polar inertia of the tube
  scaled by the ratio of the actual linear mass to the plain tube's; with `linear_mass`
  given, rho cancels (J = m' I_p L / A), so a density override changes J only through
  the default m';
- the buoyancy factor 1 - rho_mud / rho of the segment's weight: the displaced volume
  is the mass over the material density, so a light alloy pipe loses more of its weight
  in mud than steel of the same mass (the bit keeps the plan material's factor).

E and G enter the springs k_a = E A / L and k_t = G I_p / L of the component's segments
(a shock tool's own spring rate still replaces its axial stiffness).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from drillsim.config.schema import WellPlan
from drillsim.kernels.friction_laws import (
    FRICTION_LAW_ELEMENT,
    FRICTION_LAW_STRIBECK,
    FRICTION_LAW_THRESHOLD,
)
from drillsim.lumping import NOT_BHA_TYPES, lumped_sections, lumped_segments
from drillsim.segments import G_ACCEL, SegmentBundle
from drillsim.trajectory import Trajectory, trajectory_from_config
from drillsim.units import DEG_TO_RAD, RPM_TO_RAD_S

# older name of drillsim.units.RPM_TO_RAD_S ((rad/s) per rpm), kept for existing imports
RPM = RPM_TO_RAD_S

MAX_SEGMENTS = 100_000  # more is a mistake (a 15 km string at 15 cm), and memory-bound

DEFAULT_FRICTION = {"cased": (0.24, 0.20), "open": (0.30, 0.25)}  # MODEL.md 9 [DEF]

# `wellbore[i].friction.law` -> the code of drillsim.kernels.friction_laws
FRICTION_LAW_CODES = {
    "element": FRICTION_LAW_ELEMENT,
    "stribeck": FRICTION_LAW_STRIBECK,
    "threshold": FRICTION_LAW_THRESHOLD,
}


@dataclass
class PlacedComponent:
    """A string component placed in the hole (top to bottom)."""

    index: int
    type: str
    md_top: float
    md_bottom: float
    od: float
    id: float
    linear_mass: float  # kg/m
    contact_radius: float  # m
    youngs_modulus: float  # Pa, the component's (the plan's material unless overridden)
    shear_modulus: float  # Pa
    density: float  # kg/m3


def hole_depth(plan: WellPlan) -> float:
    return float(plan.wellbore[-1].bottom_md)


def bit_depth(plan: WellPlan) -> float:
    return float(plan.operation.bit_depth if plan.operation.bit_depth is not None else hole_depth(plan))


def _section_at(plan: WellPlan, md: float):
    for section in plan.wellbore:
        if md <= section.bottom_md + 1e-9:
            return section
    return plan.wellbore[-1]


def section_diameter(section) -> float:
    d = section.inner_diameter if section.type == "cased" else section.diameter
    return float(d if d is not None else (section.diameter or section.inner_diameter))


def section_friction(section) -> tuple[float, float]:
    if section.friction is not None:
        return float(section.friction.static), float(section.friction.kinetic)
    return DEFAULT_FRICTION[section.type]


def section_friction_law(section) -> tuple[float, float, float, float]:
    """(law code, stribeck_speed m/s, stribeck_exponent, threshold_speed m/s) of a
    section; 0 for a parameter its law does not use."""
    friction = section.friction
    if friction is None:
        return FRICTION_LAW_ELEMENT, 0.0, 0.0, 0.0
    return (FRICTION_LAW_CODES[friction.law], float(friction.stribeck_speed or 0.0),
            float(friction.stribeck_exponent or 0.0), float(friction.threshold_speed or 0.0))


def component_length(component) -> float:
    return float(component.length)


def component_material(plan: WellPlan, component) -> tuple[float, float, float]:
    """(E, G, rho) of a component: its own values where given, else the plan's material.
    The bit has no override: it always gets the plan's material."""
    material = plan.material

    def own(name: str) -> float:
        value = getattr(component, name, None)
        return float(value if value is not None else getattr(material, name))

    return own("youngs_modulus"), own("shear_modulus"), own("density")


def place_string(plan: WellPlan, depth: float | None = None) -> list[PlacedComponent]:
    """Place the components with the bit at `depth` (default: the plan's bit depth).

    The top component is lengthened or shortened so that the string reaches from the
    surface to the bit: pipe added or removed at the top, as on a rig.
    """
    depth = bit_depth(plan) if depth is None else float(depth)
    lengths = [component_length(c) for c in plan.string]
    below_top = sum(lengths[1:])
    lengths[0] = depth - below_top
    if lengths[0] <= 0:
        raise ValueError(
            f"the components below the top one are {below_top:.1f} m long, "
            f"longer than the bit depth {depth:.1f} m"
        )
    rho_s = plan.material.density
    placed = []
    md = 0.0
    for index, (component, length) in enumerate(zip(plan.string, lengths)):
        E, G, rho = component_material(plan, component)
        if component.type == "bit":
            od = float(component.diameter)
            bore = 0.0
            mass = component.mass
            if mass is None:
                # default: half of a solid steel cylinder of the bit's gauge and length
                mass = 0.5 * rho_s * math.pi / 4 * od**2 * length
            linear_mass = mass / length
            contact_radius = od / 2
        else:
            od = float(component.od)
            bore = float(component.id or 0.0)
            area = math.pi / 4 * (od**2 - bore**2)
            # default linear mass: the tube of the component's material, m' = rho A
            linear_mass = float(component.linear_mass or rho * area)
            if component.type == "stabilizer":
                blade = component.blade_diameter
                if blade is None:
                    blade = section_diameter(_section_at(plan, md + length / 2))
                contact_radius = float(blade) / 2
            elif component.tool_joint_od is not None:
                contact_radius = float(component.tool_joint_od) / 2
            else:
                contact_radius = od / 2
        placed.append(PlacedComponent(index, component.type, md, md + length, od, bore,
                                      linear_mass, contact_radius, E, G, rho))
        md += length
    return placed


def _wrap_pi(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def build_bundle(plan: WellPlan, trajectory: Trajectory, depth: float | None = None,
                 segment_length: float | None = None) -> SegmentBundle:
    """Discretise the placed string into segments and compute every SI property.

    Each component is split into round(L / segment_length) (at least 1) equal segments;
    the bit is rigid: its mass and inertia join the last node, its length the last
    segment's span (not its compliance).
    """
    seg_len = float(segment_length or plan.simulation.segment_length)
    placed = place_string(plan, depth)
    rho_s = plan.material.density
    rho_f = plan.fluid.density
    include_mud = plan.simulation.internal_mud_inertia

    rows = []  # (comp, md_top, md_bottom, stiffness_length)
    bit = None
    for comp in placed:
        if comp.type == "bit":
            bit = comp
            continue
        length = comp.md_bottom - comp.md_top
        ratio = length / seg_len
        if not len(rows) + ratio <= MAX_SEGMENTS:  # also when not finite
            raise ValueError(
                f"a segment length of {seg_len:.6g} m makes more than {MAX_SEGMENTS} segments "
                f"of the {placed[-1].md_bottom:.6g} m string (string.{comp.index} alone "
                f"{ratio:.6g}); raise simulation.segment_length")
        n_seg = max(1, int(round(ratio)))
        edges = np.linspace(comp.md_top, comp.md_bottom, n_seg + 1)
        for a, b in zip(edges[:-1], edges[1:]):
            rows.append([comp, float(a), float(b), float(b - a)])
    if not rows:
        raise ValueError("the string has no tubular above the bit")
    if plan.simulation.lump_short_components:
        return _lumped_bundle(plan, trajectory, placed, bit, seg_len)
    extra_mass = 0.0
    extra_inertia = 0.0
    if bit is not None:
        rows[-1][2] = bit.md_bottom  # the last segment's span reaches the bit face
        extra_mass = bit.linear_mass * (bit.md_bottom - bit.md_top)
        # J = m r^2 / 2 of a disc of the bit radius
        extra_inertia = 0.5 * extra_mass * (bit.od / 2) ** 2

    md_top = np.array([r[1] for r in rows])
    md_bottom = np.array([r[2] for r in rows])
    stiff_len = np.array([r[3] for r in rows])
    span = md_bottom - md_top
    od = np.array([r[0].od for r in rows])
    bore = np.array([r[0].id for r in rows])
    lin_mass = np.array([r[0].linear_mass for r in rows])
    r_c = np.array([r[0].contact_radius for r in rows])
    comp_index = np.array([r[0].index for r in rows], dtype=np.int64)
    # material of each segment's component
    E = np.array([r[0].youngs_modulus for r in rows])
    G = np.array([r[0].shear_modulus for r in rows])
    rho = np.array([r[0].density for r in rows])

    # A = pi/4 (OD^2 - ID^2);  I_p = pi/32 (OD^4 - ID^4)
    area = np.pi / 4 * (od**2 - bore**2)
    polar = np.pi / 32 * (od**4 - bore**4)
    mass_steel = lin_mass * stiff_len
    mud_inside = rho_f * np.pi / 4 * bore**2 * stiff_len if include_mud else 0.0 * stiff_len
    mass = mass_steel + mud_inside
    # J = rho I_p L, weighted by the tool-joint mass ratio m' / (rho A)
    inertia = rho * polar * stiff_len * (lin_mass / (rho * area))
    mass[-1] += extra_mass
    mass_steel[-1] += extra_mass
    inertia[-1] += extra_inertia
    # k_a = E A / L ;  k_t = G I_p / L
    with np.errstate(divide="ignore"):  # a zero length is refused by _check_segments
        k_axial = E * area / stiff_len
        k_torsion = G * polar / stiff_len
    # a shock tool's spring replaces the steel compliance of its segments (in series:
    # each of its n segments gets n k_st)
    for index, component in enumerate(plan.string):
        if component.type == "shock_tool" and getattr(component, "stiffness", None):
            rows_of = comp_index == index
            k_axial[rows_of] = component.stiffness * rows_of.sum()
    # W_air = m' g L ;  W_b = W_air (1 - rho_f / rho)  (same mud inside and outside)
    weight_air = mass_steel * G_ACCEL
    weight_buoyed = weight_air * (1.0 - rho_f / rho)
    if bit is not None and rho[-1] != rho_s:
        # the bit (plan material) sits on a component of another density: each part of
        # the last node's weight takes its own buoyancy factor
        tubular_air = lin_mass[-1] * stiff_len[-1] * G_ACCEL
        bit_air = extra_mass * G_ACCEL
        weight_buoyed[-1] = tubular_air * (1.0 - rho_f / rho[-1]) + bit_air * (1.0 - rho_f / rho_s)
    _check_segments(plan, comp_index, md_top, md_bottom, stiff_len,
                    mass=mass, inertia=inertia, axial_stiffness=k_axial,
                    torsional_stiffness=k_torsion, buoyed_weight=weight_buoyed)

    return _finish_bundle(plan, trajectory, bit, dict(
        md_top=md_top, md_bottom=md_bottom, length=span,
        od=od, id=bore, area=area, polar_moment=polar, contact_radius=r_c,
        mass=mass, mass_steel=mass_steel, inertia=inertia, k_axial=k_axial, k_torsion=k_torsion,
        weight_air=weight_air, weight_buoyed=weight_buoyed, component_index=comp_index,
        segment_youngs_modulus=E, segment_shear_modulus=G, segment_density=rho))


def _finish_bundle(plan: WellPlan, trajectory: Trajectory, bit, fields: dict) -> SegmentBundle:
    """The bundle of the segments' own fields (section, mass, springs, weight): their
    geometry on the trajectory, the hole section and friction at their mid depth."""
    md_top, md_bottom, od = fields["md_top"], fields["md_bottom"], fields["od"]
    rho_s = plan.material.density
    rho_f = plan.fluid.density
    top = trajectory.at(md_top)
    bottom = trajectory.at(md_bottom)
    mid = trajectory.at(0.5 * (md_top + md_bottom))
    t_top = trajectory.unit_tangent(md_top)
    t_bot = trajectory.unit_tangent(md_bottom)
    cos_dl = np.clip(np.einsum("ij,ij->i", t_top, t_bot), -1.0, 1.0)
    cross = np.linalg.norm(np.cross(t_top, t_bot), axis=1)
    dogleg = np.arctan2(cross, cos_dl)

    inc_top = np.asarray(top.inc_deg) * DEG_TO_RAD
    inc_bot = np.asarray(bottom.inc_deg) * DEG_TO_RAD
    azi_top = np.asarray(top.azi_deg) * DEG_TO_RAD
    azi_bot = np.asarray(bottom.azi_deg) * DEG_TO_RAD
    # azimuth is undefined on a vertical station: take the other end's
    azi_top = np.where(inc_top < 1e-9, azi_bot, azi_top)
    azi_bot = np.where(inc_bot < 1e-9, azi_top, azi_bot)

    sections = [_section_at(plan, m) for m in 0.5 * (md_top + md_bottom)]
    hole = np.array([section_diameter(s) for s in sections])
    cased = np.array([1.0 if s.type == "cased" else 0.0 for s in sections])
    fr = np.array([section_friction(s) for s in sections])
    law = np.array([section_friction_law(s) for s in sections]).reshape(-1, 4)

    return SegmentBundle(
        inc_top=inc_top, inc_bottom=inc_bot, inc_mean=np.asarray(mid.inc_deg) * DEG_TO_RAD,
        azi_top=azi_top, azi_bottom=azi_bot, azi_mean=np.asarray(mid.azi_deg) * DEG_TO_RAD,
        dinc=inc_bot - inc_top, dazi=_wrap_pi(azi_bot - azi_top), dogleg=dogleg,
        tvd_bottom=np.asarray(bottom.tvd, dtype=float),
        hole_diameter=hole, cased=cased, mu_static=fr[:, 0].copy(), mu_kinetic=fr[:, 1].copy(),
        component_types=[c.type for c in plan.string],
        fluid_density=rho_f, fluid_viscosity=plan.fluid.viscosity,
        youngs_modulus=plan.material.youngs_modulus,
        shear_modulus=plan.material.shear_modulus, steel_density=rho_s, gravity=G_ACCEL,
        bit_depth=float(md_bottom[-1]), hole_depth=hole_depth(plan),
        bit_diameter=float(bit.od) if bit is not None else float(od[-1]),
        friction_law=law[:, 0].copy(), stribeck_speed=law[:, 1].copy(),
        stribeck_exponent=law[:, 2].copy(), threshold_speed=law[:, 3].copy(),
        **fields,
    )


def _lumped_bundle(plan: WellPlan, trajectory: Trajectory, placed: list, bit,
                   seg_len: float) -> SegmentBundle:
    """The bundle with the components shorter than LUMP_FRACTION x seg_len lumped into
    the neighbouring segment (drillsim.lumping); the bit joins the last node as in
    build_bundle."""
    rho_s = plan.material.density
    rho_f = plan.fluid.density
    shock = {index: float(component.stiffness) for index, component in enumerate(plan.string)
             if component.type == "shock_tool" and getattr(component, "stiffness", None)}
    tubulars = [c for c in placed if c.type != "bit"]
    sec = lumped_sections(lumped_segments(tubulars, seg_len), rho_f,
                          plan.simulation.internal_mud_inertia, G_ACCEL, shock)
    md_bottom = sec.md_bottom.copy()
    mass_steel = sec.mass_steel.copy()
    mass = sec.mass_steel + sec.mud_inside
    inertia = sec.inertia.copy()
    weight_air = sec.weight_air.copy()
    weight_buoyed = sec.weight_buoyed.copy()
    bha = sec.bha_mass.copy()
    if bit is not None:
        md_bottom[-1] = bit.md_bottom  # the last segment's span reaches the bit face
        extra_mass = bit.linear_mass * (bit.md_bottom - bit.md_top)
        mass[-1] += extra_mass
        mass_steel[-1] += extra_mass
        # J = m r^2 / 2 of a disc of the bit radius
        inertia[-1] += 0.5 * extra_mass * (bit.od / 2) ** 2
        # the bit's weight with the plan material's buoyancy factor
        bit_air = extra_mass * G_ACCEL
        weight_air[-1] += bit_air
        weight_buoyed[-1] += bit_air * (1.0 - rho_f / rho_s)
        if tubulars[-1].type not in NOT_BHA_TYPES:
            bha[-1] += extra_mass
    _check_segments(plan, sec.component_index, sec.md_top, md_bottom, sec.stiffness_length,
                    mass=mass, inertia=inertia, axial_stiffness=sec.k_axial,
                    torsional_stiffness=sec.k_torsion, buoyed_weight=weight_buoyed)
    return _finish_bundle(plan, trajectory, bit, dict(
        md_top=sec.md_top, md_bottom=md_bottom, length=md_bottom - sec.md_top,
        od=sec.od, id=sec.bore, area=sec.area, polar_moment=sec.polar,
        contact_radius=sec.contact_radius, mass=mass, mass_steel=mass_steel, inertia=inertia,
        k_axial=sec.k_axial, k_torsion=sec.k_torsion, weight_air=weight_air,
        weight_buoyed=weight_buoyed, component_index=sec.component_index,
        segment_youngs_modulus=sec.youngs_modulus, segment_shear_modulus=sec.shear_modulus,
        segment_density=sec.density, segment_bha_mass=bha))


def _check_segments(plan: WellPlan, comp_index, md_top, md_bottom, stiff_len, **arrays) -> None:
    """Every segment needs a length, a finite positive mass, inertia and stiffness and a
    finite weight: values that pass the schema one by one can still break this (a
    component too short to be a segment at its depth, a density or modulus so large that
    a product overflows). Raises ValueError naming the component."""
    bad = ~(np.isfinite(stiff_len) & (stiff_len > 0))
    what = "length"
    for name, values in arrays.items():
        if bad.any():
            break
        ok = np.isfinite(values)
        if name != "buoyed_weight":
            ok &= values > 0
        bad, what = ~ok, name.replace("_", " ")
    if not bad.any():
        return
    i = int(np.flatnonzero(bad)[0])
    c = int(comp_index[i])
    kind = plan.string[c].type
    where = f"string.{c} ({kind}), the segment at MD {md_top[i]:.6g}-{md_bottom[i]:.6g} m"
    if what == "length":
        raise ValueError(f"{where}: the segment has no length at this depth (string.{c}.length "
                         f"= {plan.string[c].length:.6g} m is too short); make it longer")
    value = arrays[what.replace(" ", "_")][i]
    raise ValueError(f"{where}: its {what} is {value:.6g}; check string.{c}.length, od, id, "
                     "linear_mass and its material overrides, and the material and fluid "
                     "values (too small or too large for the model)")


def bundle_from_loaded(loaded, **kwargs) -> tuple[SegmentBundle, Trajectory]:
    """Trajectory and bundle of a LoadedPlan (drillsim.config.loader)."""
    trajectory = trajectory_from_config(loaded.plan.trajectory, loaded.base_dir)
    return build_bundle(loaded.plan, trajectory, **kwargs), trajectory


def normal_force_bundle(plan: WellPlan, bundle: SegmentBundle) -> SegmentBundle:
    """The bundle as the plan's normal-force model sees it: with `weight_only` the
    segments' curvature is dropped (dinc = dazi = 0), so the soft-string N becomes
    |W sin a| in the static torque and drag as in the dynamic model
    (parameters/wall_contact.py clears the same rows of NP)."""
    if plan.simulation.normal_force_model != "weight_only":
        return bundle
    return dataclasses.replace(bundle, dinc=np.zeros_like(bundle.dinc),
                               dazi=np.zeros_like(bundle.dazi))
