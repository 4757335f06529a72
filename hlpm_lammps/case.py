"""Case files: schema, validation, ``--set`` overrides and the resolved TOML written back out.

Every number is SI (m, kg, s, Pa, m/s).  A case is read with :func:`load_case`, validated into
frozen dataclasses, and :meth:`Case.to_dict` gives the resolved case (all defaults filled) that
a run directory stores as ``case.toml``.
"""

import difflib
import math
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import materials

LATTICES = ("chain", "triangular", "cubic_fd")
LAWS = ("alpha", "alpha_beta", "alpha_cross", "two_layer", "lj", "table", "quartic")
LOAD_KINDS = ("fixed", "traction", "velocity", "initial_velocity")
FACES = ("left", "right", "bottom", "top", "back", "front", "all")
METRICS = ("wave_speed", "spall", "fracture", "impact")


from .errors import CaseError  # noqa: E402,F401  (re-exported)


def _check_keys(d, allowed, where):
    if not isinstance(d, dict):
        raise CaseError(f"{where}: expected a table, got {type(d).__name__}")
    for key in d:
        if key not in allowed:
            hint = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.5)
            tip = f" (did you mean '{where}.{hint[0]}'?)" if hint else ""
            raise CaseError(f"unknown key '{where}.{key}'{tip}; allowed: {', '.join(sorted(allowed))}")


def _num(d, key, where, default=None, positive=False, required=False, lo=None, hi=None):
    if key not in d or d[key] is None:
        if required:
            raise CaseError(f"{where}.{key} is required")
        return default
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise CaseError(f"{where}.{key} = {v!r}: must be a number")
    v = float(v)
    if not math.isfinite(v):
        raise CaseError(f"{where}.{key} = {v}: must be finite")
    if positive and v <= 0:
        raise CaseError(f"{where}.{key} = {v:g}: must be > 0")
    if lo is not None and v < lo or hi is not None and v > hi:
        raise CaseError(f"{where}.{key} = {v:g}: must be in [{lo}, {hi}]")
    return v


def _pad3(v):
    """A 1-, 2- or 3-component vector as a 3-tuple, missing components 0 (None stays None)."""
    return None if v is None else tuple(v) + (0.0,) * (3 - len(v))


def _choice(d, key, where, choices, default):
    v = d.get(key, default)
    if v not in choices:
        hint = difflib.get_close_matches(str(v), list(choices), n=1)
        tip = f" (did you mean '{hint[0]}'?)" if hint else ""
        raise CaseError(f"{where}.{key} = {v!r}: must be one of {', '.join(choices)}{tip}")
    return v


def _vector(d, key, where, default=None, n=None):
    if key not in d:
        return default
    v = d[key]
    if not isinstance(v, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        raise CaseError(f"{where}.{key} = {v!r}: must be a list of numbers")
    if n is not None and len(v) not in n:
        raise CaseError(f"{where}.{key} = {v!r}: must have {' or '.join(map(str, n))} components")
    return tuple(float(x) for x in v)


@dataclass(frozen=True)
class MaterialSpec:
    E: float
    nu: float
    rho: float
    sigma_ts: float | None = None
    eps_max: float | None = None
    preset: str = ""

    @classmethod
    def from_dict(cls, d):
        w = "material"
        _check_keys(d, {"preset", "E", "nu", "rho", "sigma_ts", "eps_max"}, w)
        base = {}
        name = d.get("preset", "")
        if name:
            if name not in materials.PRESETS:
                hint = difflib.get_close_matches(name, list(materials.PRESETS), n=1)
                tip = f" (did you mean '{hint[0]}'?)" if hint else ""
                raise CaseError(f"material.preset = {name!r}: unknown{tip}; known: {', '.join(materials.PRESETS)}")
            base = materials.preset(name)
        merged = {**base, **{k: v for k, v in d.items() if k != "preset"}}
        return cls(
            E=_num(merged, "E", w, positive=True, required=True),
            nu=_num(merged, "nu", w, required=True, lo=-1.0, hi=0.5),
            rho=_num(merged, "rho", w, positive=True, required=True),
            sigma_ts=_num(merged, "sigma_ts", w, positive=True),
            eps_max=_num(merged, "eps_max", w, positive=True),
            preset=name,
        )

    def material(self):
        return materials.Material(self.E, self.nu, self.rho, self.sigma_ts, self.eps_max, self.preset or "custom")


@dataclass(frozen=True)
class LatticeSpec:
    kind: str
    r0: float
    thickness: float | None = None
    area: float | None = None
    plane: str = "stress"

    @classmethod
    def from_dict(cls, d):
        w = "lattice"
        _check_keys(d, {"kind", "r0", "thickness", "area", "plane"}, w)
        kind = _choice(d, "kind", w, LATTICES, "triangular")
        r0 = _num(d, "r0", w, positive=True, required=True)
        thickness = _num(d, "thickness", w, positive=True)
        area = _num(d, "area", w, positive=True)
        if kind == "triangular" and thickness is None:
            raise CaseError("lattice.thickness is required for a 2D lattice (out-of-plane thickness h, m)")
        if kind == "chain" and area is None:
            area = r0 * r0
        return cls(kind, r0, thickness, area, _choice(d, "plane", w, ("stress", "strain"), "stress"))

    @property
    def dimension(self):
        return 3 if self.kind == "cubic_fd" else 2


@dataclass(frozen=True)
class InteractionSpec:
    law: str = "alpha"
    breaking: bool = True
    break_every: int = 1
    k2_over_k1: float = 1.0 / 3.0
    contact: bool = False
    contact_stiffness: float = 1.0
    p: float = 7.0
    q: float = 13.0
    force_table: tuple = ()
    table_points: int = 20001
    dt_compression: float = 0.05
    eps_compression: float | None = None  # compressive failure strain: a bond breaks when r < r0 (1 - eps)
    angle_limits: tuple | None = None  # [theta_c, theta_t] degrees: an angular term outside them is removed

    @classmethod
    def from_dict(cls, d):
        w = "interaction"
        _check_keys(d, {"law", "breaking", "break_every", "k2_over_k1", "contact", "contact_stiffness", "p", "q",
                        "force_table", "table_points", "dt_compression", "eps_compression", "angle_limits"}, w)
        p = _num(d, "p", w, default=7.0, lo=1.0, hi=100.0)
        q = _num(d, "q", w, default=13.0, lo=1.0, hi=200.0)
        if q <= p:
            raise CaseError(f"interaction.q = {q:g}: must be > interaction.p = {p:g} (F = -G/r^p + H/r^q)")
        table = d.get("force_table", [])
        if not isinstance(table, list) or not all(isinstance(r, list) and len(r) == 2 for r in table):
            raise CaseError("interaction.force_table: must be a list of [strain, force / (k r0)] pairs")
        table = tuple(tuple(float(v) for v in r) for r in table)
        law = d.get("law", "alpha")
        if law == "table":
            eps = [r[0] for r in table]
            if len(table) < 2 or any(b <= a for a, b in zip(eps, eps[1:])):
                raise CaseError("interaction.force_table: needs >= 2 points with increasing strain")
            if not eps[0] < 0 < eps[-1]:
                raise CaseError("interaction.force_table: the strains must span 0 (compression and tension)")
            g0 = float(np.interp(0.0, eps, [r[1] for r in table]))
            if abs(g0) > 1e-12:
                raise CaseError(f"interaction.force_table: the force at zero strain must be 0, got {g0:g}")
        npts = d.get("table_points", 20001)
        if not isinstance(npts, int) or isinstance(npts, bool) or npts < 101:
            raise CaseError(f"interaction.table_points = {npts!r}: must be an integer >= 101")
        dtc = _num(d, "dt_compression", w, default=0.05, lo=0.0, hi=0.25)
        split = _num(d, "k2_over_k1", w, default=1.0 / 3.0, lo=0.0, hi=100.0)
        contact = d.get("contact", False)
        if not isinstance(contact, bool):
            raise CaseError(f"interaction.contact = {contact!r}: must be true or false")
        kc = _num(d, "contact_stiffness", w, default=1.0, positive=True)
        breaking = d.get("breaking", True)
        if not isinstance(breaking, bool):
            raise CaseError(f"interaction.breaking = {breaking!r}: must be true or false")
        every = d.get("break_every", 1)
        if not isinstance(every, int) or isinstance(every, bool) or every < 1:
            raise CaseError(f"interaction.break_every = {every!r}: must be an integer >= 1 (steps)")
        eps_c = _num(d, "eps_compression", w, default=None, lo=1e-6, hi=0.5)
        if eps_c is not None and not breaking:
            raise CaseError("interaction.eps_compression: needs interaction.breaking = true")
        law = _choice(d, "law", w, LAWS, "alpha")
        limits = _vector(d, "angle_limits", w, n=(2,))
        if limits is not None:
            if law not in ("alpha_beta", "alpha_cross"):
                raise CaseError(f"interaction.angle_limits: law = '{law}' has no angular terms")
            if not 0.0 <= limits[0] < 60.0 < limits[1] <= 180.0:
                raise CaseError(f"interaction.angle_limits = {list(limits)}: need 0 <= theta_c < 60 < theta_t <= 180 "
                                "(degrees; the lattice's angles rest at 60)")
            if not breaking:
                raise CaseError("interaction.angle_limits: needs interaction.breaking = true")
        return cls(law, breaking, every, split, contact, kc, p, q, table, npts, dtc, eps_c, limits)


@dataclass(frozen=True)
class HoleSpec:
    """A circular hole: centre (m, absolute), radius (m)."""

    center: tuple
    radius: float


@dataclass(frozen=True)
class RandomHolesSpec:
    """Non-overlapping random circular holes, reproducible from ``seed``.

    area_fraction of the body's area, radii uniform in [radius_min, radius_max] (m), kept at
    least ``margin`` (m) from each other and from the body's edges."""

    area_fraction: float
    radius_min: float
    radius_max: float
    seed: int = 0
    margin: float = 0.0


@dataclass(frozen=True)
class BodySpec:
    name: str
    shape: str
    size: tuple
    origin: tuple = (0.0, 0.0, 0.0)
    holes: tuple = ()
    notches: tuple = ()  # boxes [xlo, xhi, ylo, yhi] (m, absolute) cut out of the body
    random_holes: RandomHolesSpec | None = None
    fill: str = "nodes"  # "nodes": sites on [0, size]; "cells": one lattice cell per site inside the box

    @classmethod
    def from_dict(cls, d, i):
        w = f"geometry.bodies.{i}"
        _check_keys(d, {"name", "shape", "size", "origin", "holes", "notches", "random_holes", "fill"}, w)
        size = _vector(d, "size", w, n=(1, 2, 3))
        if size is None:
            raise CaseError(f"{w}.size is required (body extent [Lx, Ly, Lz], m)")
        if any(s < 0 for s in size):
            raise CaseError(f"{w}.size = {list(size)}: lengths must be >= 0 (m)")
        size = _pad3(size)
        origin = _vector(d, "origin", w, default=(0.0, 0.0, 0.0), n=(1, 2, 3))
        origin = _pad3(origin)
        holes = []
        for j, h in enumerate(d.get("holes", [])):
            hw = f"{w}.holes.{j}"
            _check_keys(h, {"center", "radius"}, hw)
            c = _vector(h, "center", hw, n=(2, 3))
            if c is None:
                raise CaseError(f"{hw}.center is required ([x, y], m)")
            holes.append(HoleSpec(_pad3(c), _num(h, "radius", hw, positive=True, required=True)))
        notches = []
        for j, n in enumerate(d.get("notches", [])):
            if not isinstance(n, list) or len(n) != 4:
                raise CaseError(f"{w}.notches.{j}: must be a box [xlo, xhi, ylo, yhi] (m)")
            notches.append(tuple(float(v) for v in n))
        rh = d.get("random_holes")
        random_holes = None
        if rh is not None:
            rw = f"{w}.random_holes"
            _check_keys(rh, {"area_fraction", "radius_min", "radius_max", "seed", "margin"}, rw)
            rmin = _num(rh, "radius_min", rw, positive=True, required=True)
            rmax = _num(rh, "radius_max", rw, positive=True, required=True)
            if rmax < rmin:
                raise CaseError(f"{rw}.radius_max = {rmax:g}: must be >= radius_min = {rmin:g}")
            seed = rh.get("seed", 0)
            if not isinstance(seed, int) or isinstance(seed, bool):
                raise CaseError(f"{rw}.seed = {seed!r}: must be an integer")
            random_holes = RandomHolesSpec(_num(rh, "area_fraction", rw, required=True, lo=0.0, hi=0.5), rmin, rmax,
                                           seed, _num(rh, "margin", rw, default=0.0, lo=0.0, hi=1e9))
        return cls(str(d.get("name", f"body{i}")), _choice(d, "shape", w, ("box",), "box"), size, origin,
                   tuple(holes), tuple(notches), random_holes, _choice(d, "fill", w, ("nodes", "cells"), "nodes"))


@dataclass(frozen=True)
class LoadSpec:
    kind: str
    where: object
    name: str = ""
    stress: float | None = None
    velocity: tuple | None = None
    dofs: str = "xyz"
    body: str = ""
    outside_circle: tuple | None = None  # [cx, cy, r] (m): keep only particles farther than r from (cx, cy)

    @classmethod
    def from_dict(cls, d, i):
        w = f"loads.{i}"
        _check_keys(d, {"kind", "where", "name", "stress", "velocity", "dofs", "body", "outside_circle"}, w)
        circle = _vector(d, "outside_circle", w, n=(3,))
        kind = _choice(d, "kind", w, LOAD_KINDS, None)
        where = d.get("where")
        if isinstance(where, str):
            _choice(d, "where", w, FACES, None)
        elif isinstance(where, list):
            where = _vector(d, "where", w, n=(2, 4, 6))
        else:
            raise CaseError(f"{w}.where is required: a face ({', '.join(FACES)}) or a box [xlo, xhi, ylo, yhi, zlo, zhi] (m)")
        stress = _num(d, "stress", w)
        velocity = _pad3(_vector(d, "velocity", w, n=(1, 2, 3)))
        if kind == "traction" and stress is None:
            raise CaseError(f"{w}.stress is required for a traction load (Pa, > 0 pushes into the body)")
        if kind == "traction" and isinstance(where, tuple | list) or kind == "traction" and where == "all":
            raise CaseError(f"{w}.where: a traction acts on a face ({', '.join(FACES[:-1])})")
        if kind in ("velocity", "initial_velocity") and velocity is None:
            raise CaseError(f"{w}.velocity is required for a {kind} load ([vx, vy, vz], m/s)")
        dofs = d.get("dofs", "xyz")
        if not isinstance(dofs, str) or not dofs or any(c not in "xyz" for c in dofs):
            raise CaseError(f"{w}.dofs = {dofs!r}: must be a non-empty subset of 'xyz'")
        return cls(kind, where, str(d.get("name", f"{kind}{i}")), stress, velocity, dofs, str(d.get("body", "")), circle)


@dataclass(frozen=True)
class ImpactorSpec:
    """A rigid impactor: a disc nose (2D; radius in m) of mass M (kg) launched at ``velocity``
    (m/s) from ``position`` (nose centre, m; in 3D a hemispherical nose, the same law), under
    ``gravity`` (m/s^2, vector), coupled to the
    specimen by a penalty contact: a specimen particle closer than radius + r0/2 to the nose centre
    is pushed out along the line of centres with force k_c (radius + r0/2 - d), k_c =
    contact_stiffness x the lattice spring k; the impactor feels the opposite, so
    M dV/dt = M g - RF.

    contact = "penalty" (default): frictionless, the particles slide along the nose.  "no_slip":
    the paper's reading (pushed out normal to the nose, no tangential motion relative to it): the
    same normal push plus a tangential drag -gamma_t (I - n n)(v - V) on every particle in contact,
    gamma_t = no_slip_damping x m omega_max, which removes the relative tangential velocity within
    a few steps (LAMMPS ``pair_style dpd/ext/tstat`` at zero temperature); the stability limit
    becomes (sqrt(eta^2 + 4) - eta) / omega_max, eta = no_slip_damping (1.78 / omega_max at 0.25).
    The energy the drag dissipates is part of impact_energy_J (energy the specimen absorbed).

    shape = "round" (default): the disc or hemisphere above.  "flat" (3D only, impact axis along x,
    y or z, penalty contact): a flat-ended cylindrical punch of ``radius`` whose face is centred at
    ``position``, its rim rounded with ``edge_radius`` (m, default 0.5 mm, below the radius).  A
    specimen particle closer than r0/2 to the punch's surface is pushed out along the surface
    normal with force k_c (r0/2 - d): its distance to the solid core cylinder (radius - edge_radius,
    face edge_radius behind the punch face) is below edge_radius + r0/2.  LAMMPS: a moving
    ``region cylinder`` that follows the impactor particle and ``fix wall/region harmonic`` on the
    specimen, whose reaction (``fix addforce``) drives the impactor."""

    mass: float
    radius: float
    position: tuple
    velocity: tuple
    gravity: tuple = (0.0, -9.80, 0.0)
    contact_stiffness: float = 1.0
    contact: str = "penalty"
    no_slip_damping: float = 0.25
    shape: str = "round"
    edge_radius: float | None = None  # flat only (5e-4 m when not given)

    @classmethod
    def from_dict(cls, d):
        w = "impactor"
        _check_keys(d, {"mass", "radius", "position", "velocity", "gravity", "contact_stiffness", "contact",
                        "no_slip_damping", "shape", "edge_radius"}, w)
        pos = _vector(d, "position", w, n=(2, 3))
        vel = _vector(d, "velocity", w, n=(2, 3))
        if pos is None or vel is None:
            raise CaseError("impactor.position ([x, y], m) and impactor.velocity ([vx, vy], m/s) are required")
        g = _vector(d, "gravity", w, default=(0.0, -9.80, 0.0), n=(2, 3))
        radius = _num(d, "radius", w, positive=True, required=True)
        shape = _choice(d, "shape", w, ("round", "flat"), "round")
        contact = _choice(d, "contact", w, ("penalty", "no_slip"), "penalty")
        if "edge_radius" in d and shape != "flat":
            raise CaseError("impactor.edge_radius is the flat punch's rim radius: it needs impactor.shape = 'flat'")
        edge = _num(d, "edge_radius", w, default=5.0e-4 if shape == "flat" else None, positive=True)
        if shape == "flat":
            if len(pos) != 3:
                raise CaseError("impactor.shape = 'flat' is a 3D punch: give a 3D position and velocity "
                                "(in 2D the nose is a disc, shape = 'round')")
            if edge >= radius:
                raise CaseError(f"impactor.edge_radius = {edge:g} m must be below impactor.radius = {radius:g} m")
            if contact == "no_slip":
                raise CaseError("impactor.contact = 'no_slip' is implemented for the round nose only; "
                                "the flat punch's contact is 'penalty' (frictionless)")
        return cls(_num(d, "mass", w, positive=True, required=True), radius,
                   _pad3(pos), _pad3(vel), _pad3(g), _num(d, "contact_stiffness", w, default=1.0, positive=True),
                   contact, _num(d, "no_slip_damping", w, default=0.25, positive=True, hi=1.0), shape, edge)


@dataclass(frozen=True)
class SupportSpec:
    """A rigid support fixed in space: a disc (2D) or sphere (3D) of ``radius`` (m) at ``center``
    (m) that pushes specimen particles out (penalty contact, stiffness contact_stiffness x k) and
    never pulls them: a unilateral roller the specimen can slide on and lift off."""

    center: tuple
    radius: float
    contact_stiffness: float = 1.0

    @classmethod
    def from_dict(cls, d, i):
        w = f"supports.{i}"
        _check_keys(d, {"center", "radius", "contact_stiffness"}, w)
        c = _vector(d, "center", w, n=(2, 3))
        if c is None:
            raise CaseError(f"{w}.center is required ([x, y], m)")
        return cls(_pad3(c), _num(d, "radius", w, positive=True, required=True),
                   _num(d, "contact_stiffness", w, default=1.0, positive=True))


@dataclass(frozen=True)
class ProtocolSpec:
    dt: float | None = None
    dt_safety: float = 0.5
    duration: float | None = None
    n_steps: int | None = None
    seed: int = 0

    @classmethod
    def from_dict(cls, d):
        w = "protocol"
        _check_keys(d, {"dt", "dt_safety", "duration", "n_steps", "seed"}, w)
        n = d.get("n_steps")
        if n is not None and (not isinstance(n, int) or isinstance(n, bool) or n < 1):
            raise CaseError(f"protocol.n_steps = {n!r}: must be an integer >= 1")
        duration = _num(d, "duration", w, positive=True)
        if n is None and duration is None:
            raise CaseError("protocol: give duration (s) or n_steps")
        safety = _num(d, "dt_safety", w, default=0.5)
        if not 0 < safety < 1:
            raise CaseError(f"protocol.dt_safety = {safety:g}: must be in (0, 1) (fraction of the stability limit)")
        seed = d.get("seed", 0)
        if not isinstance(seed, int) or isinstance(seed, bool):
            raise CaseError(f"protocol.seed = {seed!r}: must be an integer")
        return cls(_num(d, "dt", w, positive=True), safety, duration, n, seed)


@dataclass(frozen=True)
class ProbeSpec:
    name: str
    at: tuple | None = None
    at_frac: tuple | None = None

    @classmethod
    def from_dict(cls, d, i):
        w = f"outputs.probes.{i}"
        _check_keys(d, {"name", "at", "at_frac"}, w)
        at = _vector(d, "at", w, n=(1, 2, 3))
        frac = _vector(d, "at_frac", w, n=(1, 2, 3))
        if (at is None) == (frac is None):
            raise CaseError(f"{w}: give exactly one of 'at' (point, m) or 'at_frac' (fractions of the model's bounding box)")
        return cls(str(d.get("name", f"probe{i}")), _pad3(at), _pad3(frac))


@dataclass(frozen=True)
class OutputsSpec:
    dump_every: int = 100
    series_every: int = 1
    thermo_every: int = 1000
    probes: tuple = ()
    metrics: tuple = ()
    spall_body: str = ""
    spall_rear: str = "bottom"
    images: bool = False

    @classmethod
    def from_dict(cls, d):
        w = "outputs"
        _check_keys(d, {"dump_every", "series_every", "thermo_every", "probes", "metrics", "spall_body", "spall_rear",
                        "images"}, w)
        images = d.get("images", False)
        if not isinstance(images, bool):
            raise CaseError(f"outputs.images = {images!r}: must be true or false")
        vals = {}
        for key, default in (("dump_every", 100), ("series_every", 1), ("thermo_every", 1000)):
            v = d.get(key, default)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise CaseError(f"outputs.{key} = {v!r}: must be an integer >= 1 (steps)")
            vals[key] = v
        probes = d.get("probes", [])
        if not isinstance(probes, list):
            raise CaseError("outputs.probes: must be an array of tables")
        metrics = d.get("metrics", [])
        for m in metrics:
            if m not in METRICS:
                raise CaseError(f"outputs.metrics: unknown metric {m!r}; known: {', '.join(METRICS)}")
        probes = tuple(ProbeSpec.from_dict(p, i) for i, p in enumerate(probes))
        names = [p.name for p in probes]
        if len(set(names)) != len(names):
            raise CaseError(f"outputs.probes: names must be unique, got {names}")
        if "wave_speed" in metrics and not {"L4", "L2"} <= set(names):
            raise CaseError("outputs.metrics: wave_speed needs probes named 'L4' and 'L2'")
        rear = _choice(d, "spall_rear", w, FACES[:-1], "bottom")
        if "spall" in metrics and not d.get("spall_body"):
            raise CaseError("outputs.metrics: spall needs outputs.spall_body (the target's body name)")
        return cls(probes=probes, metrics=tuple(metrics), spall_body=str(d.get("spall_body", "")), spall_rear=rear,
                   images=images, **vals)


TOP_KEYS = {"name", "description", "material", "lattice", "interaction", "geometry", "loads", "protocol", "outputs",
            "impactor", "supports"}


@dataclass(frozen=True)
class Case:
    """A validated case (see DESIGN.md "Case file")."""

    name: str
    material: MaterialSpec
    lattice: LatticeSpec
    interaction: InteractionSpec
    bodies: tuple
    loads: tuple
    protocol: ProtocolSpec
    outputs: OutputsSpec
    description: str = ""
    impactor: ImpactorSpec | None = None
    supports: tuple = ()
    source: dict = field(default_factory=dict, compare=False, repr=False)

    @classmethod
    def from_dict(cls, d):
        _check_keys(d, TOP_KEYS, "case")
        name = d.get("name")
        if not isinstance(name, str) or not name:
            raise CaseError("case.name is required (a non-empty string)")
        for key in ("material", "lattice", "protocol"):
            if key not in d:
                raise CaseError(f"[{key}] table is required")
        geo = d.get("geometry", {})
        _check_keys(geo, {"bodies"}, "geometry")
        bodies = geo.get("bodies", [])
        if not bodies:
            raise CaseError("geometry.bodies: at least one body is required")
        case = cls(
            name=name,
            material=MaterialSpec.from_dict(d["material"]),
            lattice=LatticeSpec.from_dict(d["lattice"]),
            interaction=InteractionSpec.from_dict(d.get("interaction", {})),
            bodies=tuple(BodySpec.from_dict(b, i) for i, b in enumerate(bodies)),
            loads=tuple(LoadSpec.from_dict(x, i) for i, x in enumerate(d.get("loads", []))),
            protocol=ProtocolSpec.from_dict(d["protocol"]),
            outputs=OutputsSpec.from_dict(d.get("outputs", {})),
            description=str(d.get("description", "")),
            impactor=ImpactorSpec.from_dict(d["impactor"]) if "impactor" in d else None,
            supports=tuple(SupportSpec.from_dict(x, i) for i, x in enumerate(d.get("supports", []))),
        )
        if "impact" in case.outputs.metrics and case.impactor is None:
            raise CaseError("outputs.metrics: impact needs an [impactor] table")
        names = [b.name for b in case.bodies]
        if len(set(names)) != len(names):
            raise CaseError(f"geometry.bodies: names must be unique, got {names}")
        if case.outputs.spall_body and case.outputs.spall_body not in names:
            raise CaseError(f"outputs.spall_body = {case.outputs.spall_body!r}: no such body; bodies: {', '.join(names)}")
        for i, load in enumerate(case.loads):
            if load.body and load.body not in names:
                hint = difflib.get_close_matches(load.body, names, n=1)
                tip = f" (did you mean '{hint[0]}'?)" if hint else ""
                raise CaseError(f"loads.{i}.body = {load.body!r}: no such body{tip}; bodies: {', '.join(names)}")
        return case

    def to_dict(self):
        """The resolved case: every field with its value (defaults filled), TOML-ready."""
        out = {"name": self.name, "description": self.description}
        out["material"] = asdict(self.material)
        out["lattice"] = asdict(self.lattice)
        out["interaction"] = asdict(self.interaction)
        out["geometry"] = {"bodies": [_body_dict(b) for b in self.bodies]}
        out["loads"] = [asdict(x) for x in self.loads]
        out["protocol"] = asdict(self.protocol)
        outputs = asdict(self.outputs)
        outputs["probes"] = [asdict(p) for p in self.outputs.probes]
        out["outputs"] = outputs
        if self.impactor is not None:
            out["impactor"] = asdict(self.impactor)
        if self.supports:
            out["supports"] = [asdict(x) for x in self.supports]
        return _strip_none(out)


def _body_dict(b):
    d = asdict(b)
    d["holes"] = [asdict(h) for h in b.holes]
    d["notches"] = [list(n) for n in b.notches]
    if not d["holes"]:
        del d["holes"]
    if not d["notches"]:
        del d["notches"]
    return d


def _strip_none(obj):
    if isinstance(obj, dict):
        return {k: _strip_none(v) for k, v in obj.items() if v is not None and v != ""}
    if isinstance(obj, (list, tuple)):
        return [_strip_none(v) for v in obj]
    return obj


def parse_value(text):
    """A ``--set`` value: a TOML literal (number, bool, array, quoted string) or a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_override(raw, assignment):
    """Apply ``KEY=VALUE`` to the raw case dict; KEY is dotted (``material.nu``, ``loads.0.stress``)."""
    if "=" not in assignment:
        raise CaseError(f"--set {assignment!r}: expected KEY=VALUE, e.g. material.nu=0.21")
    key, text = assignment.split("=", 1)
    parts = key.strip().split(".")
    node = raw
    for i, part in enumerate(parts[:-1]):
        where = ".".join(parts[: i + 1])
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise CaseError(f"--set {key}: '{where}' needs an index below {len(node)}")
            node = node[int(part)]
        else:
            node = node.setdefault(part, {})
    last = parts[-1]
    if isinstance(node, list):
        if not last.isdigit() or int(last) >= len(node):
            raise CaseError(f"--set {key}: index out of range")
        node[int(last)] = parse_value(text)
    else:
        node[last] = parse_value(text)


def load_raw(path):
    path = Path(path)
    if not path.exists():
        raise CaseError(f"case file {path} does not exist")
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: not valid TOML: {exc}") from None


def load_case(path, overrides=()):
    """Read, override and validate a case file; returns a :class:`Case`."""
    raw = load_raw(path)
    for item in overrides:
        apply_override(raw, item)
    case = Case.from_dict(raw)
    object.__setattr__(case, "source", raw)
    return case


def dumps_toml(d):
    """Write the resolved case as TOML (scalars, arrays, tables and arrays of tables)."""
    lines = []

    def scalar(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, int):
            return str(v)
        if isinstance(v, float):
            return repr(v)
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(scalar(x) for x in v) + "]"
        raise TypeError(v)

    def is_table(v):
        return isinstance(v, dict)

    def is_table_array(v):
        return isinstance(v, list) and v and all(isinstance(x, dict) for x in v)

    def emit(table, prefix):
        for k, v in table.items():
            if not is_table(v) and not is_table_array(v):
                lines.append(f"{k} = {scalar(v)}")
        for k, v in table.items():
            name = f"{prefix}.{k}" if prefix else k
            if is_table(v):
                lines.append("")
                lines.append(f"[{name}]")
                emit(v, name)
            elif is_table_array(v):
                for item in v:
                    lines.append("")
                    lines.append(f"[[{name}]]")
                    emit(item, name)

    emit(d, "")
    return "\n".join(lines) + "\n"
