"""The engine-neutral model: particles, bonds, loads and the time step, as NumPy arrays.

Never imports lammps and never touches files.
"""

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from . import lattice as lat
from . import potentials
from .case import CaseError
from .loads import resolve_loads, resolve_probes


@dataclass(frozen=True)
class BondType:
    """One bond type: harmonic spring F = -k (r - r0); breaks when r > r_break (m) or, with a
    compression threshold, when r < r_compress (m)."""

    k: float  # N/m (small-strain stiffness)
    r0: float  # m
    r_break: float | None  # m, None: unbreakable
    table: object = None  # tables.BondTable for tabulated laws (bond_style table), else harmonic
    r_compress: float | None = None  # m, None: no compressive failure
    quartic: tuple | None = None  # bond_style quartic (K J/m^4, B1 m, B2 m, Rc m, U0 J): breaks itself at Rc

    def energy(self, r):
        """Energy (J) of bonds of this type at lengths r (m): the deck's bond_style formula
        (harmonic k/2 (r - r0)^2, the table's U(r), the quartic polynomial)."""
        if self.quartic is not None:
            return potentials.quartic_energy_force(self.quartic, r)[0]
        if self.table is not None:
            return self.table.lookup(r)[0]
        return 0.5 * self.k * (r - self.r0) ** 2

    @property
    def break_energy(self):
        """Energy (J) a bond of this type holds at r_break, relative to r0 (None: unbreakable);
        hlpm analyse counts LAMMPS' breaks with it, type by type."""
        if self.r_break is None:
            return None
        e = self.energy(np.array([self.r_break, self.r0]))
        return float(e[0] - e[1])


@dataclass(frozen=True)
class AngleType:
    """A three-body term on an angle (a, centre, b).

    style "harmonic": angular spring U = beta/2 (theta - theta0)^2 (beta in J/rad^2, theta0_deg in
    degrees), LAMMPS ``angle_style harmonic``.  style "cross": stretch-stretch coupling
    U = kss (r_ca - r0)(r_cb - r0) (kss in N/m, r0 in m), LAMMPS ``angle_style cross`` with its
    bond-angle terms zero.
    """

    beta: float
    theta0_deg: float
    style: str = "harmonic"
    kss: float = 0.0
    r0: float = 0.0

    @property
    def theta0(self):
        """Rest angle in rad, converted as LAMMPS does (DEG2RAD * degrees)."""
        return (math.pi / 180.0) * self.theta0_deg


@dataclass(frozen=True)
class ContactLaw:
    """Post-fracture contact: unbonded particles closer than r_cut repel, F = k (r_cut - r), never attract.

    LAMMPS ``pair_style harmonic/cut`` (E = K (r_cut - r)^2, K = k/2) with bonded pairs excluded
    by ``special_bonds lj 0 1 1``.
    """

    k: float  # N/m
    r_cut: float  # m


@dataclass(frozen=True)
class Impactor:
    """The rigid impactor as one extra particle (index n_particles, LAMMPS id n + 1, type 2)."""

    mass: float  # kg
    position: np.ndarray  # (3,) m, nose centre
    velocity: np.ndarray  # (3,) m/s
    gravity: np.ndarray  # (3,) m/s^2
    k: float  # N/m, contact stiffness
    r_cut: float  # m, nose radius + r0 / 2 (flat: edge radius + r0 / 2, from the core cylinder)
    gamma_t: float = 0.0  # N s/m, tangential drag of the no-slip contact (0: frictionless penalty)
    shape: str = "round"  # "round": disc / sphere about position; "flat": punch face centred at position
    core_radius: float = 0.0  # m, flat: radius - edge radius
    core_offset: float = 0.0  # m, flat: the core's face lies this far behind the punch face
    axis: np.ndarray = None  # (3,) unit vector of travel (flat: a coordinate axis, +-)
    core_length: float = 0.0  # m, flat: the core cylinder's length behind its face


@dataclass(frozen=True)
class Support:
    """A rigid support as one immobile particle (unilateral penalty contact with the specimen)."""

    position: np.ndarray  # (3,) m
    k: float  # N/m
    r_cut: float  # m, radius + r0 / 2
    mass: float  # kg, a specimen particle's (it never moves: fix setforce 0 / held in place)

    shape = "round"  # a disc or sphere, touched like a round impactor nose
    gamma_t = 0.0  # frictionless


@dataclass
class Model:
    """Particles (0-based index i, LAMMPS id i + 1) and their interactions, SI units."""

    case: object
    dimension: int
    positions: np.ndarray  # (n, 3) m
    mass: float  # kg, the same for every particle
    body: np.ndarray  # (n,) body index
    bonds: np.ndarray  # (m, 2) 0-based, i < j
    bond_type: np.ndarray  # (m,) 0-based index into bond_types
    bond_types: list
    loads: list
    probes: list
    dt: float  # s
    dt_stable: float  # s
    omega_max: float  # rad/s
    n_steps: int
    wave_speed: float  # m/s, long-wave longitudinal speed of the lattice
    angles: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.int64))  # (a, centre, b) 0-based
    angle_type: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    angle_types: list = field(default_factory=list)
    contact: object = None  # ContactLaw or None
    impactor: object = None  # Impactor or None
    supports: list = field(default_factory=list)  # Support
    angle_limits: tuple | None = None  # (theta_c, theta_t) rad: an angle outside them loses its term
    info: dict = field(default_factory=dict)

    @property
    def rigid(self):
        """The rigid particles after the specimen, in id order: the impactor, then the supports.

        Particle i of this list has index n_particles + i, LAMMPS id n_particles + i + 1 and
        atom type i + 2."""
        return ([self.impactor] if self.impactor is not None else []) + list(self.supports)

    @property
    def all_positions(self):
        """(n + rigid, 3) m: the specimen's positions, then the rigid particles', in id order."""
        return np.vstack([self.positions] + [r.position[None, :] for r in self.rigid])

    @property
    def quartic(self):
        """Whether the bonds are ``bond_style quartic`` (its restrictions: _quartic_restrictions)."""
        return self.bond_types[0].quartic is not None

    @property
    def deck_length(self):
        """LAMMPS length units per metre in data.lmp and in.lmp: 1 (SI), micrometres for quartic."""
        return QUARTIC_DECK_LENGTH if self.quartic else 1.0

    @property
    def compressive_failure(self):
        """Whether any bond type breaks in compression (checked by the driver, not by the deck)."""
        return any(bt.r_compress is not None for bt in self.bond_types)

    @property
    def driver_checks(self):
        """Whether the run needs the driver's checks between steps (compression, angle limits)."""
        return self.case.interaction.breaking and (self.compressive_failure or self.angle_limits is not None)

    @property
    def n_particles(self):
        return len(self.positions)

    @property
    def n_bonds(self):
        return len(self.bonds)

    @property
    def n_angles(self):
        return len(self.angles)

    def nbond0(self):
        """Bonds per particle in the intact lattice."""
        return np.bincount(self.bonds.ravel(), minlength=self.n_particles)


def _law(material, spec, interaction):
    """(bond shells in units of r0, their k in N/m, the AngleType of the 60-degree angles or None)."""
    law = interaction.law
    if law in ("alpha", "lj", "table", "quartic"):
        ks = potentials.alpha_stiffness(material, spec)
        return list(lat.SHELLS[spec.kind]), ks, None
    if law == "alpha_beta":
        k, beta = potentials.alpha_beta_constants(material, spec)
        return [1.0], [k], AngleType(beta, 60.0)
    if law == "alpha_cross":
        k, kss = potentials.alpha_cross_constants(material, spec)
        return [1.0], [k], AngleType(0.0, 60.0, "cross", kss, spec.r0)
    if law == "two_layer":
        nu_model = potentials.model_poisson(spec.kind, spec.plane)
        if spec.kind == "triangular" and abs(material.nu - nu_model) > 1e-3:
            raise CaseError(f"material.nu = {material.nu:g}: the two-layer axial model in plane {spec.plane} has "
                            f"nu = {nu_model:.4g} only (central springs obey the Cauchy relation)")
        return [1.0, math.sqrt(3.0)], potentials.two_layer_constants(material, spec, interaction.k2_over_k1), None
    raise ValueError(law)


def _tables(case, material, shells, ks, eps):
    """Bond tables of the tabulated laws (lj, table), one per shell; None for harmonic laws."""
    from . import tables

    inter, r0 = case.interaction, case.lattice.r0
    if inter.law not in ("lj", "table"):
        return [None] * len(shells)
    out = []
    for s, k in zip(shells, ks):
        rs = s * r0
        if inter.law == "lj":
            G, H = potentials.lj_constants(k, rs, inter.p, inter.q)
            force, energy = tables.lj_law(G, H, inter.p, inter.q, rs)
        else:
            tab = inter.force_table
            if eps is not None and tab[-1][0] < eps:
                raise CaseError(f"interaction.force_table ends at strain {tab[-1][0]:g}, below eps_max = {eps:g}")
            force, energy = tables.piecewise_law(k, rs, tab)
        hi = rs * max(1.3, 1.0 + 1.5 * (eps or 0.0))
        out.append(tables.BondTable.sample(force, energy, 0.7 * rs, hi, inter.table_points))
    return out


def _table_stiffness(bt, case):
    """Largest |dF/dr| (N/m) of a tabulated bond over strains [-dt_compression, eps_break]."""
    lo = bt.r0 * (1.0 - case.interaction.dt_compression)
    hi = bt.r_break if bt.r_break is not None else bt.r0 * 1.05
    t = bt.table
    sel = (t.r >= lo) & (t.r <= hi)
    return float(np.max(np.abs(np.diff(t.f[sel]) / np.diff(t.r[sel]))))


def _omega_max(model, spec, ks, angle):
    law = model.case.interaction.law
    m = model.mass
    if law == "alpha":
        return potentials.lattice_omega_max(spec.kind, ks[0], m)
    if law in ("lj", "table"):
        k_max = max(_table_stiffness(bt, model.case) for bt in model.bond_types)
        return potentials.lattice_omega_max(spec.kind, k_max, m)
    if law == "quartic":
        # d2E/dr2 = K (12 u^2 - 6 (B1 + B2) u + 2 B1 B2) grows in compression: take it at the
        # strain -dt_compression (as for the tabulated laws)
        def stiffest(bt):
            K, b1, b2, rc, _ = bt.quartic
            u = bt.r0 * (1.0 - model.case.interaction.dt_compression) - rc
            return K * (12 * u * u - 6 * (b1 + b2) * u + 2 * b1 * b2)

        return potentials.lattice_omega_max(spec.kind, max(stiffest(bt) for bt in model.bond_types), m)
    if law == "two_layer":
        r0 = spec.r0
        first = [(r0 * math.cos(a), r0 * math.sin(a)) for a in (0, math.pi / 3, 2 * math.pi / 3)]
        second = [(math.sqrt(3) * r0 * math.cos(a), math.sqrt(3) * r0 * math.sin(a)) for a in (math.pi / 6, math.pi / 2, 5 * math.pi / 6)]
        return potentials.bz_omega_max(first + second, [ks[0]] * 3 + [ks[1]] * 3, m, 2)
    if law == "alpha_beta":
        if model.case.material.nu >= -0.2:
            return math.sqrt((6.0 * ks[0] + 12.0 * angle.beta / spec.r0**2) / m)
        from .stability import numerical_omega_max

        return numerical_omega_max(model)
    if law == "alpha_cross":
        # stiffness = B^T (k I + K_ss A) B <= (k + 4 K_ss) B^T B (|eig A| <= 4): a bound on the alpha one
        return math.sqrt(6.0 * (ks[0] + 4.0 * angle.kss) / m)
    raise ValueError(law)


QUARTIC_DECK_LENGTH = 1.0e6  # quartic decks measure lengths in micrometres (see _quartic_restrictions)


def _quartic_restrictions(case, eps):
    """``bond_style quartic``'s LAMMPS restrictions, as case errors before anything runs.

    It adds an LJ core with sigma = epsilon = 1 *in the deck's units* below r = 2^(1/6): in SI
    every millimetre bond would sit deep inside it, so quartic decks measure lengths in
    micrometres (the core then acts below 1.1e-6 m, never in a lattice of r0 >= 1e-5 m).  It
    refuses angles and needs special_bonds 1 1 1 (bonded pairs keep their pair term, which the
    bond subtracts); it breaks a bond itself, at every force evaluation, once r > Rc."""
    inter = case.interaction
    if eps is None:
        raise CaseError("interaction.law = 'quartic': its polynomial ends at Rc = r0 (1 + eps_max): "
                        "set material.sigma_ts or eps_max")
    if inter.break_every != 1:
        raise CaseError("interaction.law = 'quartic': bond_style quartic breaks bonds at every step; "
                        "interaction.break_every must be 1")
    if inter.eps_compression is not None:
        raise CaseError("interaction.law = 'quartic': no compression threshold (not implemented with quartic bonds)")
    if case.lattice.r0 < 1e-5:
        raise CaseError(f"lattice.r0 = {case.lattice.r0:g} m: quartic decks in micrometres need r0 >= 1e-5 m "
                        "to keep bond_style quartic's LJ core (sigma = 1 length unit) inert")
    if case.impactor is not None or case.supports:
        raise CaseError("interaction.law = 'quartic': impactors and supports are not implemented with quartic bonds")


def impact_axis(gravity, velocity):
    """Unit vector along which the impactor travels: gravity, or its launch velocity without it."""
    g = np.asarray(gravity, float)
    axis = g if np.linalg.norm(g) > 0 else np.asarray(velocity, float)
    return axis / np.linalg.norm(axis)


def _flat_punch_checks(case, axis, dim):
    """A flat punch travels along a coordinate axis in a 3D lattice, face first."""
    if dim != 3:
        raise CaseError(f"impactor.shape = 'flat' is a 3D punch; lattice.kind = '{case.lattice.kind}' is {dim}D "
                        "(in 2D the nose is a disc, shape = 'round')")
    if np.count_nonzero(np.abs(axis) > 1e-12) != 1:
        raise CaseError(f"impactor.shape = 'flat': the impact axis {axis.round(6).tolist()} (gravity, or the "
                        "velocity without it) must lie along x, y or z")
    v = np.asarray(case.impactor.velocity, float)
    speed = float(np.linalg.norm(v))
    if speed > 0 and abs(abs(v @ axis) - speed) > 1e-9 * speed:
        raise CaseError(f"impactor.shape = 'flat': velocity {list(case.impactor.velocity)} must be along the impact "
                        f"axis {axis.round(6).tolist()} (gravity's direction; the punch face is normal to it)")


def _deflection_probe(model):
    """Probe "specimen_deflection": the particle of the specimen's far face (the layer farthest
    along the impact axis) nearest to the axis through the nose centre: the mid-span bottom of a
    beam, the back-face centre of a plate."""
    from .loads import Probe

    down = model.impactor.axis
    x = model.positions
    depth = x @ down
    far = np.flatnonzero(depth >= depth.max() - 0.25 * model.case.lattice.r0)
    rel = x[far] - model.impactor.position
    off = rel - np.outer(rel @ down, down)
    j = int(far[np.argmin(np.einsum("ij,ij->i", off, off))])
    return Probe("specimen_deflection", j, x[j].copy())


def build_model(case):
    """Build the :class:`Model` of a validated case (vectorised; ~seconds for 1e6 particles)."""
    material = case.material.material()
    spec = case.lattice
    if case.interaction.law == "quartic":  # before any site is made (its polynomial needs eps even unbroken)
        _quartic_restrictions(case, material.failure_strain)
    shells, ks, angle = _law(material, spec, case.interaction)
    pts, body, pairs, types, angles = [], [], [], [], []
    offset = 0
    for b, bspec in enumerate(case.bodies):
        p = lat.body_sites(spec.kind, spec.r0, bspec)
        if len(p) == 0:
            raise CaseError(f"geometry.bodies.{b}: holds no lattice site (size {list(bspec.size)} m, r0 {spec.r0:g} m)")
        pr, ty = lat.bonds(spec.kind, spec.r0, p, shells)
        if angle is not None:
            angles.append(lat.angles_60(p, pr[ty == 0]) + offset)
        pts.append(p)
        body.append(np.full(len(p), b))
        pairs.append(pr + offset)
        types.append(ty)
        offset += len(p)
    positions = np.concatenate(pts)
    eps = material.failure_strain if case.interaction.breaking else None
    if case.interaction.breaking and eps is None:
        raise CaseError("material: breaking needs sigma_ts or eps_max (or set interaction.breaking = false)")
    tabs = _tables(case, material, shells, ks, eps)
    eps_c = case.interaction.eps_compression
    quartic = case.interaction.law == "quartic"
    bond_types = [
        BondType(k, s * spec.r0, None if eps is None else s * spec.r0 * (1.0 + eps), tab,
                 None if eps_c is None else s * spec.r0 * (1.0 - eps_c),
                 potentials.quartic_constants(k, s * spec.r0, material.failure_strain) if quartic else None)
        for k, s, tab in zip(ks, shells, tabs)
    ]
    m = potentials.particle_mass(material, spec)
    angles = np.concatenate(angles) if angles else np.zeros((0, 3), np.int64)
    tree = cKDTree(positions)
    model = Model(
        case=case,
        dimension=spec.dimension,
        positions=positions,
        mass=m,
        body=np.concatenate(body),
        bonds=np.concatenate(pairs),
        bond_type=np.concatenate(types),
        bond_types=bond_types,
        loads=resolve_loads(case, positions, np.concatenate(body)),
        probes=resolve_probes(case, positions, tree),
        dt=float("nan"),
        dt_stable=float("nan"),
        omega_max=float("nan"),
        n_steps=0,
        wave_speed=float("nan"),
        angles=angles,
        angle_type=np.zeros(len(angles), np.int64),
        angle_types=[angle] if angle is not None else [],
        angle_limits=None if case.interaction.angle_limits is None else tuple(
            math.radians(a) for a in case.interaction.angle_limits),
        contact=ContactLaw(case.interaction.contact_stiffness * ks[0], spec.r0) if case.interaction.contact else None,
        info={"law": case.interaction.law, "k_N_per_m": ks, "mass_kg": m, "eps_max": eps,
              **({"quartic_implied_strength_Pa": 4.0 / 27.0 * material.E * material.failure_strain,
                  "quartic_U0_J": [bt.quartic[4] for bt in bond_types]} if quartic else {}),
              **({"beta_J_per_rad2": angle.beta} if angle is not None and angle.style == "harmonic" else {}),
              **({"kss_N_per_m": angle.kss} if angle is not None and angle.style == "cross" else {}),
              **(potentials.lj_strength(material.E, case.interaction.p, case.interaction.q)
                 if case.interaction.law == "lj" else {})},
    )
    if angle is not None and (model.angle_limits is not None or case.interaction.eps_compression is not None):
        # the driver deletes single angles: one angle type per sector, same coefficients (lat.angle_sectors)
        model.angle_type = lat.angle_sectors(positions, angles)
        model.angle_types = [angle] * 6
    if case.impactor is not None:
        imp = case.impactor
        axis = impact_axis(imp.gravity, imp.velocity)
        if imp.shape == "flat":
            _flat_punch_checks(case, axis, model.dimension)
            # the core reaches far behind the face: 10 x the specimen's extent, at least 100 radii
            extent = float(np.linalg.norm(positions.max(axis=0) - positions.min(axis=0)))
            nose = dict(r_cut=imp.edge_radius + 0.5 * spec.r0, shape="flat", axis=np.round(axis),
                        core_radius=imp.radius - imp.edge_radius, core_offset=imp.edge_radius,
                        core_length=max(10.0 * extent, 100.0 * imp.radius))
        else:
            nose = dict(r_cut=imp.radius + 0.5 * spec.r0, axis=axis)
        model.impactor = Impactor(imp.mass, np.asarray(imp.position, float), np.asarray(imp.velocity, float),
                                  np.asarray(imp.gravity, float), imp.contact_stiffness * ks[0], **nose)
        model.probes = model.probes + [_deflection_probe(model)]
    model.supports = [Support(np.asarray(sp.center, float), sp.contact_stiffness * ks[0], sp.radius + 0.5 * spec.r0, m)
                      for sp in case.supports]
    omega = _omega_max(model, spec, ks, angle)
    if model.impactor is not None:
        # the contact spring adds to a particle's own stiffness (bound: omega^2 + k_c (1/m + 1/M))
        omega = math.sqrt(omega**2 + model.impactor.k * (1.0 / m + 1.0 / model.impactor.mass))
    for sup in model.supports:
        omega = math.sqrt(omega**2 + sup.k / m)
    dt_stable = potentials.stable_dt(omega)
    if model.impactor is not None and case.impactor.contact == "no_slip":
        eta = case.impactor.no_slip_damping
        model.impactor = dataclasses.replace(model.impactor, gamma_t=eta * m * omega)
        # drag eta omega on a mode of frequency omega, taken at the half-step velocity: velocity
        # Verlet is stable for (omega dt)^2 + 2 eta omega dt < 4
        dt_stable = (math.sqrt(eta * eta + 4.0) - eta) / omega
    proto = case.protocol
    if proto.dt is not None:
        if proto.dt > dt_stable:
            raise CaseError(
                f"protocol.dt = {proto.dt:.4g} s is above the stability limit 2/omega_max = {dt_stable:.4g} s "
                f"of this lattice (omega_max = {omega:.4g} rad/s); use dt <= {dt_stable:.4g} s"
            )
        dt = proto.dt
    else:
        dt = proto.dt_safety * dt_stable
    n = proto.n_steps if proto.n_steps is not None else int(math.ceil(proto.duration / dt - 1e-9))
    every = case.outputs.dump_every
    model.n_steps = int(math.ceil(n / every) * every)  # the last step is a dump frame
    model.dt, model.dt_stable, model.omega_max = dt, dt_stable, omega
    k_eff = sum(k * s * s for k, s in zip(ks, shells)) if case.interaction.law == "two_layer" else ks[0]
    rho2 = m / (math.sqrt(3) / 2 * spec.r0**2)  # kg/m^2 of the triangular lattice
    if case.interaction.law == "alpha_beta":
        # long-wave c_L from the continuum constants: K_2D + mu_2D = sqrt(3)/2 k + sqrt(3)/4 (k + 6 beta / r0^2)
        model.wave_speed = math.sqrt((math.sqrt(3) / 2 * ks[0] + math.sqrt(3) / 4 * (ks[0] + 6 * angle.beta / spec.r0**2)) / rho2)
    elif case.interaction.law == "alpha_cross":
        # lambda_2D + 2 mu_2D = (sqrt(3)/4)(3 k + 6 K_ss)
        model.wave_speed = math.sqrt(math.sqrt(3) / 4 * (3 * ks[0] + 6 * angle.kss) / rho2)
    else:
        model.wave_speed = potentials.long_wave_speed(spec.kind, k_eff, m, spec.r0)
    return model
