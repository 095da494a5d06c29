"""The segment bundle: the discretised string as flat SI float64 arrays (MODEL.md 3.1).

Node convention (used by every consumer: torque-drag, modes, the dynamic kernels):
segment i spans [md_top[i], md_bottom[i]]; its mass and inertia are lumped in node i,
which sits at the *bottom* of the segment; the spring of segment i (k_axial[i],
k_torsion[i]) joins node i-1 to node i, and for i = 0 joins the surface (hook / top
drive) to node 0. Index 0 is the top of the string, n-1 the bit. With n equal segments
of a uniform pipe this is exactly the fixed-free chain of MODEL.md V6.

All angles in rad, everything else SI. Built once by `drillsim.params.build_bundle` and
reused by sweeps and fits, which replace fields (e.g. friction) without re-parsing.

Material: the scalars `youngs_modulus`, `shear_modulus`, `steel_density` are the plan's
`material`; a tubular component may override each for itself, so the per-segment values
(`segment_youngs_modulus`, ...) are what the stiffness, inertia and buoyancy of each
segment were computed with. A bundle built without them (tests, benchmarks) gets the
scalars on every segment, and the element friction law everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

G_ACCEL = 9.80665  # m/s2, standard gravity


@dataclass
class SegmentBundle:
    # geometry (n,)
    md_top: np.ndarray  # m
    md_bottom: np.ndarray  # m
    length: np.ndarray  # m
    inc_top: np.ndarray  # rad
    inc_bottom: np.ndarray  # rad
    inc_mean: np.ndarray  # rad
    azi_top: np.ndarray  # rad
    azi_bottom: np.ndarray  # rad
    azi_mean: np.ndarray  # rad
    dinc: np.ndarray  # rad, inc_bottom - inc_top (positive in a build)
    dazi: np.ndarray  # rad, azi_bottom - azi_top wrapped to [-pi, pi]
    dogleg: np.ndarray  # rad, total angle change across the segment
    tvd_bottom: np.ndarray  # m
    # sections (n,)
    od: np.ndarray  # m, body outside diameter
    id: np.ndarray  # m, bore (0 for solid)
    area: np.ndarray  # m2, steel cross-section
    polar_moment: np.ndarray  # m4
    contact_radius: np.ndarray  # m, tool_joint_od/2 if given (blade/bit radius), else od/2
    hole_diameter: np.ndarray  # m, hole (or casing ID) at the segment's mid depth
    cased: np.ndarray  # 1.0 cased, 0.0 open hole
    mu_static: np.ndarray
    mu_kinetic: np.ndarray
    # lumped properties (n,)
    mass: np.ndarray  # kg, axial inertia (steel incl. tool joints, + internal mud if enabled)
    mass_steel: np.ndarray  # kg
    inertia: np.ndarray  # kg m2, rotational inertia about the axis
    k_axial: np.ndarray  # N/m, spring of segment i (node i-1 to node i)
    k_torsion: np.ndarray  # N m/rad
    weight_air: np.ndarray  # N, W_air = m'_steel g L
    weight_buoyed: np.ndarray  # N, W_b = W_air (1 - rho_f / rho_s), the buoyancy-factor form
    component_index: np.ndarray  # int, index of the component in plan.string
    component_types: list[str] = field(default_factory=list)  # type of each component
    # scalars
    fluid_density: float = 1150.0  # kg/m3
    fluid_viscosity: float = 0.02  # Pa s
    youngs_modulus: float = 207e9
    shear_modulus: float = 79.3e9
    steel_density: float = 7850.0
    gravity: float = G_ACCEL
    bit_depth: float = 0.0  # m MD of the bit (bottom of the last segment)
    hole_depth: float = 0.0  # m MD
    bit_diameter: float = 0.0  # m
    # wall-friction law per segment, from its section (codes of
    # drillsim.kernels.friction_laws; the parameters are 0 where the law does not use them)
    friction_law: np.ndarray | None = None
    stribeck_speed: np.ndarray | None = None  # m/s, v_s of the stribeck law
    stribeck_exponent: np.ndarray | None = None  # delta of the stribeck law
    threshold_speed: np.ndarray | None = None  # m/s, v_t of the threshold law
    # material per segment: the plan's material unless the component overrides it
    segment_youngs_modulus: np.ndarray | None = None  # Pa, in k_a = E A / L
    segment_shear_modulus: np.ndarray | None = None  # Pa, in k_t = G I_p / L
    segment_density: np.ndarray | None = None  # kg/m3, in m' = rho A, J and the buoyancy
    # kg, the mass of the BHA components in each node (a lumped segment spans pipe and
    # tools, drillsim.lumping); None: the node's mass where its component is of the BHA
    segment_bha_mass: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = self.n
        # zeros: the element law (FRICTION_LAW_ELEMENT = 0.0) with no law parameters
        for name in ("friction_law", "stribeck_speed", "stribeck_exponent", "threshold_speed"):
            if getattr(self, name) is None:
                setattr(self, name, np.zeros(n))
        for name, scalar in (("segment_youngs_modulus", self.youngs_modulus),
                             ("segment_shear_modulus", self.shear_modulus),
                             ("segment_density", self.steel_density)):
            if getattr(self, name) is None:
                setattr(self, name, np.full(n, float(scalar)))

    @property
    def n(self) -> int:
        return int(self.length.shape[0])

    @property
    def md_node(self) -> np.ndarray:
        """MD of each node (the segment bottoms), m."""
        return self.md_bottom

    def with_friction(self, mu_cased: float | None = None, mu_open: float | None = None,
                      static_ratio: float | None = None) -> "SegmentBundle":
        """A copy with the kinetic friction of cased and/or open segments replaced.

        The static coefficient keeps its ratio to the kinetic one unless `static_ratio`
        is given.
        """
        mu_k = self.mu_kinetic.copy()
        ratio = np.where(self.mu_kinetic > 0, self.mu_static / np.maximum(self.mu_kinetic, 1e-300), 1.0)
        if static_ratio is not None:
            ratio = np.full_like(ratio, static_ratio)
        cased = self.cased > 0.5
        if mu_cased is not None:
            mu_k[cased] = mu_cased
        if mu_open is not None:
            mu_k[~cased] = mu_open
        return replace(self, mu_kinetic=mu_k, mu_static=mu_k * ratio)
