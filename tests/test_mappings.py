"""Stiffness mappings, masses and statics against analytic results (docs/physics.md#interaction-laws)."""

import itertools
import math
import types

import numpy as np
import pytest

from hlpm_lammps import potentials
from hlpm_lammps.statics import tension_test

from conftest import model

E, RHO, R0, H = 3.0e9, 1140.0, 1.0e-3, 1.0e-3


def affine_moduli(vectors, ks, cell_volume, dim):
    """Elastic tensor C_ijkl of a bond stencil (each bond once) by affine strain energy.

    W = (1/V) sum_b k_b/2 (n_b . eps . n_b)^2 |r_b|^2 is exact for small strain, so
    C_ijkl = (1/V) sum_b k_b |r_b|^2 n_i n_j n_k n_l.
    """
    C = np.zeros((dim,) * 4)
    for r, k in zip(vectors, ks):
        r = np.asarray(r, float)[:dim]
        n = r / np.linalg.norm(r)
        C += k * (r @ r) * np.einsum("i,j,k,l->ijkl", n, n, n, n) / cell_volume
    return C


def test_triangular_alpha_plane_stress_affine():
    """k = sqrt(3) E h / 2 gives E_2D / h = E and nu = 1/3 to 1e-6 (exact up to round-off)."""
    m = model("wave_2d_dynamic")
    k = m.bond_types[0].k
    assert k == pytest.approx(math.sqrt(3) * E * H / 2, rel=1e-15)
    vecs = [(R0 * math.cos(a), R0 * math.sin(a)) for a in (0, math.pi / 3, 2 * math.pi / 3)]
    C = affine_moduli(vecs, [k] * 3, math.sqrt(3) / 2 * R0**2 * H, 2)
    S = np.linalg.inv(np.array([[C[0, 0, 0, 0], C[0, 0, 1, 1]], [C[1, 1, 0, 0], C[1, 1, 1, 1]]]))
    assert 1 / S[0, 0] == pytest.approx(E, rel=1e-6)
    assert -S[0, 1] / S[0, 0] == pytest.approx(1 / 3, abs=1e-6)
    # isotropy: C_1212 = (C_1111 - C_1122) / 2
    assert C[0, 1, 0, 1] == pytest.approx((C[0, 0, 0, 0] - C[0, 0, 1, 1]) / 2, rel=1e-12)


def test_triangular_alpha_plane_strain_affine():
    """Plane strain: k = 8 E h / (5 sqrt 3) gives the in-plane constants of a 3D solid with nu = 1/4."""
    m = model("wave_2d_dynamic", "lattice.plane='strain'", "material.nu=0.25")
    k = m.bond_types[0].k
    vecs = [(R0 * math.cos(a), R0 * math.sin(a)) for a in (0, math.pi / 3, 2 * math.pi / 3)]
    C = affine_moduli(vecs, [k] * 3, math.sqrt(3) / 2 * R0**2 * H, 2)
    nu = 0.25
    lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    assert C[0, 0, 0, 0] == pytest.approx(lam + 2 * mu, rel=1e-12)
    assert C[0, 0, 1, 1] == pytest.approx(lam, rel=1e-12)


def test_cubic_fd_affine_isotropic():
    """Simple cubic + face diagonals, equal k = 2 E r0 / 5: lambda = mu = k / r0, E and nu = 1/4."""
    m = model("wave_2d_dynamic", "lattice.kind='cubic_fd'", "material.nu=0.25",
              "geometry.bodies.0.size=[0.004, 0.004, 0.004]", "loads=[]", "outputs.probes=[]", "outputs.metrics=[]")
    assert len(m.bond_types) == 2
    k = m.bond_types[0].k
    vecs = [v for v in itertools.product([-1, 0, 1], repeat=3) if 1 <= sum(map(abs, v)) <= 2 and v > (0, 0, 0)]
    assert len(vecs) == 9
    C = affine_moduli([R0 * np.array(v) for v in vecs], [k] * 9, R0**3, 3)
    assert C[0, 0, 1, 1] == pytest.approx(k / R0, rel=1e-12)
    assert C[0, 1, 0, 1] == pytest.approx(k / R0, rel=1e-12)
    assert C[0, 0, 0, 0] == pytest.approx(3 * k / R0, rel=1e-12)
    assert 5 * k / (2 * R0) == pytest.approx(E, rel=1e-12)
    # bond counts of an interior particle: 6 nearest + 12 face diagonals
    nb = m.nbond0()
    assert nb.max() == 18


def test_masses_from_density():
    assert model("wave_1d_dynamic").mass == pytest.approx(RHO * 1e-6 * R0, rel=1e-15)
    assert model("wave_2d_dynamic").mass == pytest.approx(RHO * math.sqrt(3) / 2 * R0**2 * H, rel=1e-15)


def test_chain_stiffness_and_bar_speed():
    m = model("wave_1d_dynamic")
    k = m.bond_types[0].k
    assert k == pytest.approx(E * 1e-6 / R0, rel=1e-15)
    assert R0 * math.sqrt(k / m.mass) == pytest.approx(math.sqrt(E / RHO), rel=1e-12)
    assert m.n_particles == 128 and m.n_bonds == 127


@pytest.mark.parametrize("rows,cols", [(21, 41), (31, 61)])
def test_static_tension_strip(rows, cols):
    """A strip of >= 21 rows in uniaxial tension: E within 2 %, nu within 0.005 of 1/3."""
    dy = math.sqrt(3) / 2 * R0
    m = model("wave_2d_dynamic", f"geometry.bodies.0.size=[{(cols - 1) * R0}, {(rows - 1) * dy * 1.0001}]",
              "loads=[]", "outputs.probes=[]", "outputs.metrics=[]")
    rows_built = len(np.unique(np.round(m.positions[:, 1] / dy)))
    assert rows_built == rows
    r = tension_test(m)
    assert r["E_Pa"] == pytest.approx(E, rel=0.02)
    assert r["nu"] == pytest.approx(1 / 3, abs=0.005)


def test_static_tension_cubic_extrapolates_to_bulk():
    """3D cubic_fd bar: free faces lack out-of-face diagonals, so E(n) = E (1 - c/n) for n particles
    across (c ~ 0.7).  Two sizes extrapolated to 1/n -> 0 recover E within 1 % and nu within 0.002."""
    res = {}
    for n in (9, 13):
        side = (n - 1) * R0
        m = model("wave_2d_dynamic", "lattice.kind='cubic_fd'", "material.nu=0.25",
                  f"geometry.bodies.0.size=[{2 * side}, {side}, {side}]", "loads=[]", "outputs.probes=[]",
                  "outputs.metrics=[]")
        res[n] = tension_test(m)
    E_inf = (13 * res[13]["E_Pa"] - 9 * res[9]["E_Pa"]) / 4
    nu_inf = (13 * res[13]["nu"] - 9 * res[9]["nu"]) / 4
    assert res[9]["E_Pa"] < res[13]["E_Pa"] < E
    assert E_inf == pytest.approx(E, rel=0.01)
    assert nu_inf == pytest.approx(0.25, abs=0.002)


def test_omega_max_formulas_scan_brillouin_zone():
    """The lattice omega_max used for dt is the maximum of the dispersion over the zone."""
    def scan(vectors, dim):
        q = np.array(list(itertools.product(*[np.linspace(-2 * np.pi, 2 * np.pi, 61)] * dim)))
        D = np.zeros((len(q), dim, dim))
        for v in vectors:
            v = np.asarray(v, float)
            e = v / np.linalg.norm(v)
            D += 2 * (1 - np.cos(q @ v))[:, None, None] * np.outer(e, e)  # each bond pair +-v once
        return np.sqrt(np.linalg.eigvalsh(D).max())

    tri = [(math.cos(a), math.sin(a)) for a in (0, math.pi / 3, 2 * math.pi / 3)]
    cub = [v for v in itertools.product([-1, 0, 1], repeat=3) if 1 <= sum(map(abs, v)) <= 2 and v > (0, 0, 0)]
    assert scan([(1.0,)], 1) == pytest.approx(potentials.lattice_omega_max("chain", 1.0, 1.0), rel=1e-6)
    assert scan(tri, 2) == pytest.approx(potentials.lattice_omega_max("triangular", 1.0, 1.0), rel=1e-6)
    assert scan(cub, 3) == pytest.approx(potentials.lattice_omega_max("cubic_fd", 1.0, 1.0), rel=1e-6)


def test_triangular_finite_lattice_omega_below_bound():
    """The largest eigenfrequency of a finite free strip approaches, but stays below, sqrt(6 k/m)."""
    import scipy.sparse.linalg as spla

    from hlpm_lammps.statics import stiffness_matrix

    m = model("wave_2d_dynamic", "geometry.bodies.0.size=[0.02, 0.017]", "loads=[]", "outputs.probes=[]",
              "outputs.metrics=[]")
    K, _ = stiffness_matrix(m)
    lam = spla.eigsh(K, k=1, which="LA", return_eigenvectors=False)[0]
    w = math.sqrt(lam / m.mass)
    assert w <= m.omega_max * (1 + 1e-9)
    assert w >= 0.97 * m.omega_max


@pytest.mark.parametrize("kind,size", [("cubic_fd", (0.010, 0.006, 0.004)), ("triangular", (0.010, 0.0052, 0.0)),
                                       ("chain", (0.010, 0.0, 0.0))])
def test_cells_fill_carries_the_box_mass(kind, size):
    """fill = "cells": a box of whole cells holds its own mass (triangular: less the half cell the
    odd rows lack at their ends; nodes: half a cell more on every face), the first site half a
    spacing inside the box."""
    from hlpm_lammps import lattice, potentials
    from hlpm_lammps.case import BodySpec, LatticeSpec

    r0 = 1e-3
    spec = LatticeSpec.from_dict({"kind": kind, "r0": r0, "thickness": 1e-3})
    dy = np.sqrt(3) / 2 * r0
    if kind == "triangular":
        size = (size[0], 6 * dy, 0.0)  # 6 rows of cells
    body = BodySpec.from_dict({"name": "b", "size": list(size[: spec.dimension if kind != "chain" else 1]),
                               "fill": "cells"}, 0)
    pts = lattice.body_sites(kind, r0, body)
    mass = len(pts) * potentials.particle_mass(types.SimpleNamespace(rho=1000.0), spec)
    volume = size[0] * (spec.area if kind == "chain" else size[1] * (size[2] if kind == "cubic_fd" else 1e-3))
    # triangular: odd rows hold one site less (the half-cell overhang at the row ends)
    expected = volume * 1000.0 * (1 - 0.5 / 10 if kind == "triangular" else 1.0)
    assert mass == pytest.approx(expected, rel=1e-9)
    lo = pts.min(axis=0)[:spec.dimension if kind != "chain" else 1]
    assert lo[0] == pytest.approx(0.5 * r0)
    if kind == "cubic_fd":  # 10 x 6 x 4 cells; nodes would be 11 x 7 x 5
        assert len(pts) == 240
        nodes = lattice.body_sites(kind, r0, BodySpec.from_dict({"name": "b", "size": list(body.size)}, 0))
        assert len(nodes) == 385
