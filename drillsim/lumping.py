"""Short components lumped into the neighbouring segment (`simulation.lump_short_components`).

Why. With one segment per component at least, a 6 m agitator or an 8 m motor in a string
of 30 m segments is a short stiff spring between heavy nodes: it lifts the highest chain
frequency and so the explicit step (drillsim.stability), although the user asked for
30 m. Lumped, the step is set by the segmentation.

Rule. A component shorter than LUMP_FRACTION x segment length (not the top one) is not
given a segment of its own: it joins the run of components above it (a *group*: one
component of at least that length followed by the short ones below it). Every group is
cut into segments at its top, at its bottom and at the bottom of each force-point
component in it (FORCE_POINT_TYPES), and each part between two such cuts into
max(1, round(span / L)) equal segments, as the unlumped rule does for one component.
So the bottom of an agitator, a stabiliser or a motor stays a node (the agitator force,
the contact of the blades and the motor housing keep their application points; the bit
node stays the last node), and a segment may span several components (*pieces*).

LUMP_FRACTION = 1: a component shorter than one segment. For stability any fraction in
[1/2, 1] does: a part of a group is at least as long as its first component, so it is
cut into segments no shorter than L/2 (round(span / L) >= 1), and the highest chain
frequency ~ 2 c / L_min stays that of a mesh of about L/2 whatever the tools. Below
1/2 the rule would leave components that round(L_c / L) gives no segment their own
short one. Between 1/2 and 1 the larger fraction also lumps the stiff BHA components
between L/2 and L (an 18 m collar at 30 m, a 6 m agitator at 10 m), whose wave speed
is higher than the pipe's: measured on the horizontal well, the stable step at 30 m is
6.06 ms with 1 against 4.36 ms with 1/2 (1.62 ms unlumped), at 10 m 1.38 ms against
1.15 ms (1/2 lumps nothing there). The accuracy is the same (docs/verification/lumping.md): the node
of a component shorter than L moves by less than L, the order by which the node
convention (the segment's mass at its bottom) already places every segment's mass.
Above 1 it would merge components the segmentation resolves.

A segment of pieces j (component c_j over the length l_j):

    m   = sum m'_j l_j  (+ mud rho_f pi/4 ID_j^2 l_j)        its mass at the bottom node
    J   = sum rho_j I_p,j l_j m'_j / (rho_j A_j)
    1/k_a = sum l_j / (E_j A_j)     (a shock tool's piece: (l_j / L_c) / k_st)
    1/k_t = sum l_j / (G_j I_p,j)
    W_b = sum m'_j l_j g (1 - rho_f / rho_j)                 (each piece its buoyancy)
    r_c = sum W_b,j r_c,j / sum W_b,j

The contact radius is the buoyed-weight mean: in the soft-string model the wall force of
a lateral is carried in proportion to the weight, so sum_j mu N_j r_c,j = mu N r_c; the
friction torque of the node is then that of the pieces resolved. The hole diameter,
casing and friction coefficients are those of the section at the segment's mid depth,
as for every segment (sections are much longer than a segment). OD, ID, A and I_p are
those of the segment's longest piece (its body), and E, G, rho the equivalent ones that
give k_a = E A / L, k_t = G I_p / L and W_b = W_air (1 - rho_f / rho) back. The segment
is labelled with the component of its lowest piece (the component whose bottom its node
is: `drillsim.parameters.agitator.component_node` finds the agitator's node), and its
BHA mass (drillsim.parameters.bit_rock) is that of its BHA pieces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LUMP_FRACTION = 1.0  # shorter than this x segment length: lumped (see the docstring)

# components whose bottom stays a node: a force or contact acts there
FORCE_POINT_TYPES = ("agitator", "stabilizer", "mud_motor")

# component types that are not part of the BHA (drillsim.parameters.bit_rock)
NOT_BHA_TYPES = ("drill_pipe", "hwdp")


@dataclass
class Piece:
    """The part of one placed component inside one segment."""

    component: object  # drillsim.params.PlacedComponent
    md_top: float
    md_bottom: float

    @property
    def length(self) -> float:
        return self.md_bottom - self.md_top


def is_short(component, segment_length: float) -> bool:
    return component.md_bottom - component.md_top < LUMP_FRACTION * segment_length


def groups_of(tubulars: list, segment_length: float) -> list[list]:
    """The tubulars (top to bottom) in groups: a component not short, then the short
    ones below it. A short top component starts its own group."""
    groups: list[list] = []
    for component in tubulars:
        if groups and is_short(component, segment_length):
            groups[-1].append(component)
        else:
            groups.append([component])
    return groups


def group_edges(group: list, segment_length: float) -> np.ndarray:
    """Segment edges (MD) of a group: its top, the bottoms of its force points and of
    the group, and each part between them cut into max(1, round(span / L)) equal
    segments."""
    cuts = [group[0].md_top]
    for component in group[:-1]:
        if component.type in FORCE_POINT_TYPES:
            cuts.append(component.md_bottom)
    cuts.append(group[-1].md_bottom)
    edges = [cuts[0]]
    for a, b in zip(cuts[:-1], cuts[1:]):
        n_seg = max(1, int(round((b - a) / segment_length)))
        edges.extend(float(e) for e in np.linspace(a, b, n_seg + 1)[1:])
    return np.array(edges)


def lumped_segments(tubulars: list, segment_length: float) -> list[list[Piece]]:
    """The pieces of every segment, top to bottom."""
    segments = []
    for group in groups_of(tubulars, segment_length):
        edges = group_edges(group, segment_length)
        for a, b in zip(edges[:-1], edges[1:]):
            pieces = []
            for component in group:
                top = max(a, component.md_top)
                bottom = min(b, component.md_bottom)
                if bottom > top:
                    pieces.append(Piece(component, float(top), float(bottom)))
            segments.append(pieces)
    return segments


@dataclass
class LumpedSections:
    """Per-segment arrays (n,) of the lumped string, SI; the bit is not included."""

    md_top: np.ndarray
    md_bottom: np.ndarray
    stiffness_length: np.ndarray  # m, the length of the pieces (without the bit)
    od: np.ndarray
    bore: np.ndarray
    area: np.ndarray
    polar: np.ndarray
    contact_radius: np.ndarray
    component_index: np.ndarray
    mass_steel: np.ndarray
    mud_inside: np.ndarray
    inertia: np.ndarray
    k_axial: np.ndarray
    k_torsion: np.ndarray
    weight_air: np.ndarray
    weight_buoyed: np.ndarray
    bha_mass: np.ndarray  # kg, the mass (with mud) of the BHA pieces
    youngs_modulus: np.ndarray  # Pa, equivalent: k_a L / A
    shear_modulus: np.ndarray  # Pa, equivalent: k_t L / I_p
    density: np.ndarray  # kg/m3, equivalent: the one buoyancy factor of W_b / W_air


def _section(component) -> tuple[float, float]:
    """(A, I_p) of a component's tube: A = pi/4 (OD^2 - ID^2), I_p = pi/32 (OD^4 - ID^4)."""
    od, bore = component.od, component.id
    return math.pi / 4 * (od**2 - bore**2), math.pi / 32 * (od**4 - bore**4)


def lumped_sections(segments: list[list[Piece]], fluid_density: float, include_mud: bool,
                    gravity: float, shock_stiffness: dict) -> LumpedSections:
    """The sums of the module docstring over the pieces of each segment.
    shock_stiffness: {component index: k_st (N/m)} of the shock tools with a spring."""
    rows = []
    for pieces in segments:
        mass_steel = mud = inertia = compliance_a = compliance_t = 0.0
        w_air = w_b = w_b_rc = bha = 0.0
        for piece in pieces:
            c, length = piece.component, piece.length
            area, polar = _section(c)
            m_steel = c.linear_mass * length
            # mud inside the bore moves with the pipe axially
            m_mud = fluid_density * math.pi / 4 * c.id**2 * length if include_mud else 0.0
            mass_steel += m_steel
            mud += m_mud
            # J = rho I_p l m' / (rho A)
            inertia += c.density * polar * length * (c.linear_mass / (c.density * area))
            # 1/k_a = sum l / (E A); a shock tool's spring in place of its steel
            k_st = shock_stiffness.get(c.index)
            if k_st:
                compliance_a += length / (c.md_bottom - c.md_top) / k_st
            else:
                compliance_a += length / (c.youngs_modulus * area)
            # 1/k_t = sum l / (G I_p)
            compliance_t += length / (c.shear_modulus * polar)
            # W_b = m' l g (1 - rho_f / rho), each piece its own buoyancy
            weight = m_steel * gravity
            buoyed = weight * (1.0 - fluid_density / c.density)
            w_air += weight
            w_b += buoyed
            w_b_rc += buoyed * c.contact_radius
            if c.type not in NOT_BHA_TYPES:
                bha += m_steel + m_mud
        body = max(pieces, key=lambda p: p.length).component
        rows.append((pieces[0].md_top, pieces[-1].md_bottom,
                     sum(p.length for p in pieces), body, pieces[-1].component.index,
                     mass_steel, mud, inertia, 1.0 / compliance_a, 1.0 / compliance_t,
                     w_air, w_b, w_b_rc / w_b if w_b > 0 else body.contact_radius, bha))
    col = list(zip(*rows))
    stiff_len = np.array(col[2])
    bodies = col[3]
    area = np.array([_section(c)[0] for c in bodies])
    polar = np.array([_section(c)[1] for c in bodies])
    k_axial = np.array(col[8])
    k_torsion = np.array(col[9])
    weight_air = np.array(col[10])
    weight_buoyed = np.array(col[11])
    # rho from W_b = W_air (1 - rho_f / rho)
    with np.errstate(divide="ignore", invalid="ignore"):
        density = fluid_density / (1.0 - weight_buoyed / weight_air)
    return LumpedSections(
        md_top=np.array(col[0]), md_bottom=np.array(col[1]), stiffness_length=stiff_len,
        od=np.array([c.od for c in bodies]), bore=np.array([c.id for c in bodies]),
        area=area, polar=polar, contact_radius=np.array(col[12]),
        component_index=np.array(col[4], dtype=np.int64),
        mass_steel=np.array(col[5]), mud_inside=np.array(col[6]), inertia=np.array(col[7]),
        k_axial=k_axial, k_torsion=k_torsion, weight_air=weight_air,
        weight_buoyed=weight_buoyed, bha_mass=np.array(col[13]),
        youngs_modulus=k_axial * stiff_len / area, shear_modulus=k_torsion * stiff_len / polar,
        density=density)
