"""Force kernels of the HLPM model in NumPy (pure functions of positions; never touch LAMMPS).

They follow LAMMPS' own formulas term by term (``bond_style harmonic``: E = K (r - r0)^2,
``angle_style harmonic``: E = K (theta - theta0)^2, K the LAMMPS coefficient = stiffness / 2), so
the reference engine and LAMMPS differ only by the order of floating-point sums.  Used by the
reference integrator, the statics/calibration and the numerical stability limit.
"""

import numpy as np



def _scatter(n, idx, w):
    return np.bincount(idx, w, minlength=n)


def _stale(x, x_built, skin):
    """A neighbour list built at x_built needs rebuilding at x: none yet, or a move beyond skin/2."""
    return x_built is None or np.max(np.sum((x - x_built) ** 2, axis=1)) > (0.5 * skin) ** 2


def _repel(d, rsq, K, rc):
    """``pair_style harmonic/cut`` on pair vectors d (k, 3) with squared lengths rsq: E = K (rc - r)^2.

    Returns (mask of the pairs closer than rc, force on the first particle of each of them (N),
    their energy (J))."""
    on = rsq < rc * rc
    d, rsq = d[on], rsq[on]
    r = np.sqrt(rsq)
    delta = rc - r
    phi = delta * K
    fpair = 2.0 * phi / r
    return on, d * fpair[:, None], float(np.sum(phi * delta))


class BondForces:
    """Bonds: harmonic (K = LAMMPS coefficient = k/2, r0) or tabulated (``bond_style table``)."""

    def __init__(self, model):
        self.n = model.n_particles
        self.pairs = model.bonds.copy()
        self.btype = model.bond_type.copy()
        self.types = model.bond_types
        self.K = np.array([bt.k / 2.0 for bt in self.types])[self.btype]
        self.r0 = np.array([bt.r0 for bt in self.types])[self.btype]
        self.harmonic = all(bt.table is None and bt.quartic is None for bt in self.types)
        self._index()

    def _index(self):
        self.i, self.j = self.pairs[:, 0], self.pairs[:, 1]
        self.both = np.concatenate([self.i, self.j])

    def _law(self, r, btype, K, r0):
        """Per-bond energy (J) and fbond = F / r (N/m) of bonds of lengths r (m), LAMMPS' formulas
        (harmonic: E = K dr^2, fbond = -2 K dr / r; table: fbond = mdu / r)."""
        if self.harmonic:  # all bonds at once (the per-type path computes the same formula)
            dr = r - r0
            rk = K * dr
            return rk * dr, -2.0 * rk / r
        u, fbond = np.empty_like(r), np.empty_like(r)
        for t, bt in enumerate(self.types):
            sel = btype == t
            u[sel], fbond[sel] = bt.energy_fbond(r[sel])
        return u, fbond

    def compute(self, x, f):
        """Add bond forces (N) to f; return the bond energy (J)."""
        d = x[self.i] - x[self.j]
        dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
        r = np.sqrt(dx * dx + dy * dy + dz * dz)
        u, fbond = self._law(r, self.btype, self.K, self.r0)
        for a in range(3):
            w = d[:, a] * fbond
            f[:, a] += _scatter(self.n, self.both, np.concatenate([w, -w]))
        return float(np.sum(u))

    def energy_of(self, x, index):
        """Energies (J) of the bonds ``index`` at positions x."""
        d = x[self.i[index]] - x[self.j[index]]
        r = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
        return self._law(r, self.btype[index], self.K[index], self.r0[index])[0]

    def rsq(self, x):
        """Squared bond lengths (m^2), computed as fix bond/break does."""
        d = x[self.i] - x[self.j]
        dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
        return dx * dx + dy * dy + dz * dz

    def remove(self, index):
        """Delete the bonds ``index``; returns the mask of the bonds kept."""
        keep = np.ones(len(self.pairs), bool)
        keep[index] = False
        self.pairs, self.btype = self.pairs[keep], self.btype[keep]
        self.K, self.r0 = self.K[keep], self.r0[keep]
        self._index()
        return keep


class AngleForces:
    """Three-body terms on angles (a, centre, b), one style per model (LAMMPS' formulas):

    - harmonic: E = K (theta - theta0)^2, K the LAMMPS coefficient = beta / 2 (J/rad^2);
    - cross: E = kss (r1 - r0)(r2 - r0), r1, r2 the lengths centre-a and centre-b (angle_style
      cross with kbs0 = kbs1 = 0): F_a = -kss (r2 - r0) u1, F_b = -kss (r1 - r0) u2.
    """

    SMALL = 0.001  # LAMMPS angle_harmonic's floor on sin(theta)

    def __init__(self, model):
        self.n = model.n_particles
        self.triplets = model.angles.copy()
        self.atype = model.angle_type.copy()
        types = model.angle_types
        self.cross = bool(types) and types[0].style == "cross"
        if any((at.style == "cross") != self.cross for at in types):
            raise ValueError("one angle style per model")
        per = lambda name: np.array([getattr(at, name) for at in types])[self.atype] if len(self.atype) else np.zeros(0)  # noqa: E731
        self.K = per("kss") if self.cross else 0.5 * per("beta")
        self.theta0 = per("theta0")
        self.r0 = per("r0")

    def _vectors(self, x, t):
        d1 = x[t[:, 0]] - x[t[:, 1]]
        d2 = x[t[:, 2]] - x[t[:, 1]]
        rsq1 = d1[:, 0] * d1[:, 0] + d1[:, 1] * d1[:, 1] + d1[:, 2] * d1[:, 2]
        rsq2 = d2[:, 0] * d2[:, 0] + d2[:, 1] * d2[:, 1] + d2[:, 2] * d2[:, 2]
        return d1, d2, rsq1, rsq2, np.sqrt(rsq1), np.sqrt(rsq2)

    def compute(self, x, f):
        if len(self.triplets) == 0:
            return 0.0
        i1, i2, i3 = self.triplets[:, 0], self.triplets[:, 1], self.triplets[:, 2]
        d1, d2, rsq1, rsq2, r1, r2 = self._vectors(x, self.triplets)
        if self.cross:
            dr1, dr2 = r1 - self.r0, r2 - self.r0
            f1 = (-self.K * dr2 / r1)[:, None] * d1
            f3 = (-self.K * dr1 / r2)[:, None] * d2
            energy = float(np.sum(self.K * dr1 * dr2))
        else:
            c = (d1[:, 0] * d2[:, 0] + d1[:, 1] * d2[:, 1] + d1[:, 2] * d2[:, 2]) / (r1 * r2)
            c = np.clip(c, -1.0, 1.0)
            s = np.sqrt(1.0 - c * c)
            s = 1.0 / np.maximum(s, self.SMALL)
            dtheta = np.arccos(c) - self.theta0
            tk = self.K * dtheta
            a = -2.0 * tk * s
            a11 = a * c / rsq1
            a12 = -a / (r1 * r2)
            a22 = a * c / rsq2
            f1 = a11[:, None] * d1 + a12[:, None] * d2
            f3 = a22[:, None] * d2 + a12[:, None] * d1
            energy = float(np.sum(tk * dtheta))
        idx = np.concatenate([i1, i2, i2, i3])
        for k in range(3):
            w = np.concatenate([f1[:, k], -f1[:, k], -f3[:, k], f3[:, k]])
            f[:, k] += _scatter(self.n, idx, w)
        return energy

    def energy_of(self, x, index):
        """Energies (J) of the angles ``index`` at positions x."""
        if self.cross:
            _, _, _, _, r1, r2 = self._vectors(x, self.triplets[index])
            return self.K[index] * (r1 - self.r0[index]) * (r2 - self.r0[index])
        dtheta = self.theta(x, index) - self.theta0[index]
        return self.K[index] * dtheta * dtheta

    def theta(self, x, index=slice(None)):
        """Angles (rad) of the triplets ``index`` (all by default) at positions x, as LAMMPS
        computes them (acos of the clipped cosine)."""
        d1, d2, _, _, r1, r2 = self._vectors(x, self.triplets[index])
        c = (d1[:, 0] * d2[:, 0] + d1[:, 1] * d2[:, 1] + d1[:, 2] * d2[:, 2]) / (r1 * r2)
        return np.arccos(np.clip(c, -1.0, 1.0))

    def remove(self, hit):
        """Drop the angles of boolean mask hit."""
        self.triplets, self.atype = self.triplets[~hit], self.atype[~hit]
        self.K, self.theta0, self.r0 = self.K[~hit], self.theta0[~hit], self.r0[~hit]

    def remove_with_bonds(self, broken, x=None):
        """Drop the angles that contain a broken bond (as fix bond/break does); returns the
        energy (J) they held at positions x (0 when x is None)."""
        if len(self.triplets) == 0 or len(broken) == 0:
            return 0.0
        n = self.n
        key = lambda a, b: np.minimum(a, b) * n + np.maximum(a, b)  # noqa: E731
        dead = key(broken[:, 0], broken[:, 1])
        t = self.triplets
        hit = np.isin(key(t[:, 0], t[:, 1]), dead) | np.isin(key(t[:, 1], t[:, 2]), dead)
        energy = float(np.sum(self.energy_of(x, np.flatnonzero(hit)))) if x is not None and hit.any() else 0.0
        self.remove(hit)
        return energy


class ContactForces:
    """Repulsion between unbonded particles closer than r_cut (LAMMPS ``pair_style harmonic/cut``).

    E = K (r_cut - r)^2, F = 2 K (r_cut - r) along the pair, K = k/2.  A Verlet list of unbonded
    pairs within r_cut + skin (KD-tree) is rebuilt when a particle has moved more than skin/2
    since the last build or when bonds break.
    """

    def __init__(self, model, bonds):
        self.n = model.n_particles
        self.K = model.contact.k / 2.0
        self.rc = model.contact.r_cut
        self.skin = model.skin
        self.bonds = bonds
        self.n_specimen = model.n_particles
        self.x_built = None

    def invalidate(self):
        self.x_built = None

    def _build(self, x):
        from scipy.spatial import cKDTree

        pairs = cKDTree(x[: self.n_specimen]).query_pairs(self.rc + self.skin, output_type="ndarray").astype(np.int64)
        if len(pairs):
            key = pairs[:, 0] * self.n + pairs[:, 1]
            bp = self.bonds.pairs
            bonded = np.minimum(bp[:, 0], bp[:, 1]) * self.n + np.maximum(bp[:, 0], bp[:, 1])
            pairs = pairs[~np.isin(key, bonded)]
        self.i, self.j = pairs[:, 0], pairs[:, 1]
        self.both = np.concatenate([self.i, self.j])
        self.x_built = x.copy()

    def compute(self, x, f):
        if _stale(x, self.x_built, self.skin):
            self._build(x)
        if self.i.size == 0:
            return 0.0
        d = x[self.i] - x[self.j]
        rsq = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]
        on, fi, energy = _repel(d, rsq, self.K, self.rc)
        if not np.any(on):
            return 0.0
        idx = np.concatenate([self.i[on], self.j[on]])
        for a in range(3):
            f[:, a] += _scatter(self.n, idx, np.concatenate([fi[:, a], -fi[:, a]]))
        return energy


class _RigidContact:
    """A rigid particle (index ``index`` of n_all) touching the specimen's particles (the first
    n_particles) with E = K (r_cut - d)^2, K = k_c / 2; subclasses define d."""

    def __init__(self, model, n_all, index, rigid):
        self.n_specimen = model.n_particles
        self.p = index
        self.n = n_all
        self.K = rigid.k / 2.0
        self.rc = rigid.r_cut


class ImpactorForces(_RigidContact):
    """Penalty contact of a rigid particle (impactor or support) with the specimen: a specimen
    particle closer than r_cut to its centre is pushed away along the line of centres,
    E = K (r_cut - d)^2, K = k_c / 2 (LAMMPS ``pair_coeff 1 2`` of ``harmonic/cut``).
    No-slip impactor (gamma_t > 0): each of those particles also feels the tangential drag
    -gamma_t (I - n n)(v_i - V), the impactor the opposite (LAMMPS ``dpd/ext/tstat`` at T = 0 with
    gamma_parallel = 0 and weight exponent 0, evaluated with the half-step velocities).
    Candidates within r_cut + skin are refreshed when anything moved more than skin/2."""

    def __init__(self, model, n_all, index, rigid):
        super().__init__(model, n_all, index, rigid)
        self.gamma_t = rigid.gamma_t
        self.skin = model.skin
        self.x_built = None

    def compute(self, x, f, v=None):
        if _stale(x, self.x_built, self.skin):
            d = x[: self.n_specimen] - x[self.p]
            self.cand = np.flatnonzero(np.sum(d * d, axis=1) < (self.rc + self.skin) ** 2)
            self.x_built = x.copy()
        if self.cand.size == 0:
            return 0.0
        d = x[self.cand] - x[self.p]
        rsq = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]
        on, fi, energy = _repel(d, rsq, self.K, self.rc)
        if not np.any(on):
            return 0.0
        if self.gamma_t > 0.0 and v is not None:  # v None: statics (no motion, no drag)
            dn = d[on] / np.sqrt(rsq[on])[:, None]
            dv = v[self.cand[on]] - v[self.p]
            fi = fi - self.gamma_t * (dv - dn * np.sum(dn * dv, axis=1)[:, None])
        f[self.cand[on]] += fi
        f[self.p] -= fi.sum(axis=0)
        return energy


class FlatPunchForces(_RigidContact):
    """Penalty contact of a flat-ended cylindrical punch (an impactor of shape "flat") with the
    specimen.  d is a particle's distance to the solid core cylinder (radius core_radius, its face
    core_offset behind the punch face, core_length long); a particle with d < r_cut is pushed out
    along the core's outward normal (the rim's normal points away from the nearest rim point),
    E = K (r_cut - d)^2, K = k_c / 2: LAMMPS ``fix wall/region harmonic K sigma r_cut`` on a
    ``region cylinder ... side out`` that moves with the impactor particle.  A particle inside the
    core has no normal: LAMMPS stops with an error there, and so does this kernel."""

    def __init__(self, model, n_all, index, punch):
        super().__init__(model, n_all, index, punch)
        self.R = punch.core_radius
        self.up = -np.asarray(punch.axis, float)  # from the face into the punch
        self.offset = punch.core_offset
        self.length = punch.core_length

    def distance(self, x):
        """(distance to the core (m), outward unit normal (k, 3)) of the specimen particles."""
        d = x[: self.n_specimen] - (x[self.p] + self.offset * self.up)
        s = d @ self.up
        q = d - np.outer(s, self.up)
        rho = np.sqrt(np.einsum("ij,ij->i", q, q))
        dr = np.maximum(rho - self.R, 0.0)
        ds = np.maximum(np.maximum(-s, s - self.length), 0.0)
        dist = np.sqrt(dr * dr + ds * ds)
        with np.errstate(invalid="ignore", divide="ignore"):
            cr = np.where(dr > 0.0, dr / (rho * dist), 0.0)
            cs = np.where(ds > 0.0, np.sign(s) * ds / dist, 0.0)
        return dist, cr[:, None] * q + cs[:, None] * self.up

    def compute(self, x, f, v=None):
        dist, n = self.distance(x)
        on = np.flatnonzero(dist < self.rc)
        if on.size == 0:
            return 0.0
        if np.any(dist[on] <= 0.0):
            raise RuntimeError("a specimen particle went inside the flat punch's core (penetration beyond "
                               f"{self.rc:g} m): raise impactor.edge_radius or contact_stiffness")
        delta = self.rc - dist[on]
        fi = (2.0 * self.K * delta)[:, None] * n[on]
        f[on] += fi
        f[self.p] -= fi.sum(axis=0)
        return float(self.K * np.sum(delta * delta))


class ForceField:
    """All interactions of a model: compute(x) -> (f, pe); break_bonds(x) per fix bond/break."""

    def __init__(self, model):
        self.n = model.n_particles + len(model.rigid)
        self.bonds = BondForces(model)
        self.angles = AngleForces(model)
        self.contact = ContactForces(model, self.bonds) if model.contact is not None else None
        self.rigid = [(FlatPunchForces if r.shape == "flat" else ImpactorForces)(
            model, self.n, model.n_particles + i, r) for i, r in enumerate(model.rigid)]
        for kernel in (self.bonds, self.angles, self.contact):
            if kernel is not None:
                kernel.n = self.n  # forces on every particle, the impactor included
        self.released = 0.0  # J: energy the broken bonds and their angles held when they broke
        self.released_driver = 0.0  # J: the part of it removed by the compression and angle checks

    def compute(self, x, v=None):
        """Forces (N) and potential energy (J) at positions x; v (the half-step velocities, as
        LAMMPS' force pass sees them) only matters for a no-slip impactor."""
        f = np.zeros((self.n, 3))
        pe = self.bonds.compute(x, f)
        pe += self.angles.compute(x, f)
        if self.contact is not None:
            pe += self.contact.compute(x, f)
        for kernel in self.rigid:
            pe += kernel.compute(x, f, v)
        return f, pe

    def break_bonds(self, x):
        """One fix bond/break check per bond type, in type order; returns broken (k, 2) pairs.

        A bond of type t is a candidate when r^2 > r_break^2; each particle picks its candidate
        with the largest r^2 (ties: lowest bond index, LAMMPS' serial bond-list order); a bond
        breaks only when it is the pick of both its particles.
        """
        broken = []
        b = self.bonds
        rsq = b.rsq(x)
        for t, bt in enumerate(b.types):
            if bt.r_break is None:
                continue
            cand = np.flatnonzero((b.btype == t) & (rsq > bt.r_break * bt.r_break))
            if cand.size == 0:
                continue
            if bt.quartic is not None:  # bond_style quartic: every bond past Rc, in its force pass
                chosen = cand
            else:
                order = cand[np.lexsort((cand, -rsq[cand]))]
                ranks = np.arange(order.size)
                best = np.full(self.n, order.size)
                np.minimum.at(best, b.i[order], ranks)
                np.minimum.at(best, b.j[order], ranks)
                chosen = order[(best[b.i[order]] == ranks) & (best[b.j[order]] == ranks)]
            if chosen.size:
                pairs, energy, keep = self._break(x, chosen)
                broken.append(pairs)
                self.released += energy
                rsq = rsq[keep]
        return np.concatenate(broken) if broken else np.zeros((0, 2), np.int64)

    def _break(self, x, index):
        """Remove the bonds ``index`` and the angles on them, as fix bond/break does; returns
        (their pairs, the energy (J) they held at x, the mask of the bonds kept)."""
        b = self.bonds
        pairs = b.pairs[index]
        energy = float(np.sum(b.energy_of(x, index)))
        keep = b.remove(index)
        energy += self.angles.remove_with_bonds(pairs, x)
        if self.contact is not None:
            self.contact.invalidate()
        return pairs, energy, keep

    def clip_angles(self, x, limits):
        """The angle-limit check (the LAMMPS driver's, with crush_bonds): every angular term whose
        angle is below theta_c or above theta_t (rad) is removed, its bonds kept; returns how many."""
        a = self.angles
        if len(a.triplets) == 0:
            return 0
        th = a.theta(x)
        hit = (th < limits[0]) | (th > limits[1])
        if hit.any():
            e = float(np.sum(a.energy_of(x, np.flatnonzero(hit))))
            self.released += e
            self.released_driver += e
            a.remove(hit)
        return int(hit.sum())

    def crush_bonds(self, x):
        """The compression check (the LAMMPS driver's, at the end of a check step): every bond
        shorter than its type's r_compress breaks at once; returns the broken (k, 2) pairs."""
        b = self.bonds
        rc = np.array([np.nan if bt.r_compress is None else bt.r_compress for bt in b.types])[b.btype]
        hit = np.flatnonzero(b.rsq(x) < rc * rc)
        if hit.size == 0:
            return np.zeros((0, 2), np.int64)
        pairs, e, _ = self._break(x, hit)
        self.released += e
        self.released_driver += e
        return pairs
