"""Tabulated axial laws (bond_style table): Lennard-Jones-type and piecewise-linear force-stretch."""

import dataclasses

import numpy as np
import pytest

from hlpm_lammps import potentials, tables
from hlpm_lammps.calibrate import calibrate
from hlpm_lammps.case import CaseError
from hlpm_lammps.engines import lammps as lmp_engine

from hlpm_lammps.verify import DISPLACEMENT_LIMIT, displacement_diff_rel

from conftest import broken, case, model, run_both

R0 = 1e-3
SOFTENING = "interaction.force_table=[[-0.3, -0.3], [0.0, 0.0], [0.01, 0.01], [0.02, 0.012], [0.05, 0.0]]"
CHAIN = ("loads=[]", "outputs.probes=[]", "outputs.metrics=[]", "geometry.bodies.0.size=[0.03]")


def test_lj_constants_and_implied_strength():
    k = 1.0e6
    G, H = potentials.lj_constants(k, R0, 7, 13)
    F, _ = tables.lj_law(G, H, 7, 13, R0)
    assert F(np.array([R0]))[0] == pytest.approx(0.0, abs=1e-12 * G / R0**7)
    h = 1e-7 * R0
    assert -(F(np.array([R0 + h])) - F(np.array([R0 - h])))[0] / (2 * h) == pytest.approx(k, rel=1e-8)
    s = potentials.lj_strength(3.0e9, 7, 13)
    assert s["lj_inflection_strain"] == pytest.approx(0.1087, abs=1e-4)
    assert s["lj_implied_strength_Pa"] / 3.0e9 == pytest.approx(0.0374, abs=1e-4)
    # the inflection is the force maximum in tension
    r = np.linspace(R0, 1.3 * R0, 300001)
    assert r[np.argmin(F(r))] / R0 - 1 == pytest.approx(s["lj_inflection_strain"], abs=1e-5)


@pytest.mark.parametrize("law,forces", [("lj", None), ("table", SOFTENING)])
def test_analytic_force_is_minus_energy_gradient(law, forces):
    over = [f"interaction.law='{law}'"] + ([forces] if forces else [])
    m = model("wave_2d_dynamic", *over)
    k = m.bond_types[0].k
    if law == "lj":
        G, H = potentials.lj_constants(k, R0, 7, 13)
        F, U = tables.lj_law(G, H, 7, 13, R0)
    else:
        F, U = tables.piecewise_law(k, R0, m.case.interaction.force_table)
    r = R0 * (1 + np.linspace(-0.05, 0.0195, 97))
    h = 1e-7 * R0
    fd = -(U(r + h) - U(r - h)) / (2 * h)
    assert np.allclose(fd, F(r), rtol=0, atol=1e-6 * np.max(np.abs(F(r))))
    assert U(np.array([R0]))[0] == pytest.approx(0.0, abs=1e-20)


@pytest.mark.parametrize("law,forces", [("lj", None), ("table", SOFTENING)])
def test_table_resolution(law, forces):
    """20001 points over [0.7, 1.3] r0: the LJ table force is within 1e-6 of max |F| over the
    working range (5 % compression to the failure strain).  A piecewise-linear law is reproduced
    exactly between its kinks; across a kink linear interpolation errs by at most
    |slope jump| k delta / 4 (delta the table spacing)."""
    over = [f"interaction.law='{law}'"] + ([forces] if forces else [])
    m = model("wave_2d_dynamic", *over)
    bt = m.bond_types[0]
    k = bt.k
    if law == "lj":
        F, _ = tables.lj_law(*potentials.lj_constants(k, R0, 7, 13), 7, 13, R0)
    else:
        F, _ = tables.piecewise_law(k, R0, m.case.interaction.force_table)
    r = np.random.default_rng(0).uniform(0.95 * R0, bt.r_break, 20000)
    _, ft = bt.table.lookup(r)
    err = np.max(np.abs(ft - F(r)))
    if law == "lj":
        assert err < 1e-6 * np.max(np.abs(F(r)))
    else:
        tab = np.array(m.case.interaction.force_table)
        jumps = np.abs(np.diff(np.diff(tab[:, 1]) / np.diff(tab[:, 0])))
        delta = (bt.table.hi - bt.table.lo) / (bt.table.n - 1)
        assert err <= 1.0001 * jumps.max() * k * delta / 4
        away = np.min(np.abs(r[:, None] / R0 - 1 - tab[None, :, 0]), axis=1) > delta / R0
        assert np.max(np.abs(ft - F(r))[away]) < 1e-9 * np.max(np.abs(F(r)))


@pytest.mark.parametrize("law,forces", [("alpha", None), ("lj", None), ("table", SOFTENING)])
def test_single_bond_force_matches_lammps_bond_local(law, forces, tmp_path):
    """A chain whose bonds are stretched from -4 % to +1.9 %: per-bond force and energy from
    LAMMPS' compute bond/local equal the reference's law."""
    over = [f"interaction.law='{law}'"] + ([forces] if forces else [])
    m = model("wave_1d_dynamic", *over, *CHAIN)
    s = np.linspace(-0.04, 0.019, m.n_particles - 1)
    pos = m.positions.copy()
    pos[:, 0] = np.concatenate([[0.0], np.cumsum(R0 * (1 + s))])
    m = dataclasses.replace(m, positions=pos)
    ids, dist, force, energy = lmp_engine.bond_local(m, tmp_path)
    assert np.allclose(dist, R0 * (1 + s), rtol=1e-12)
    bt = m.bond_types[0]
    if bt.table is not None:
        u, f = bt.table.lookup(dist)
    else:
        f = -bt.k * (dist - bt.r0)
        u = 0.5 * bt.k * (dist - bt.r0) ** 2
    assert np.max(np.abs(force - f)) <= 1e-12 * np.max(np.abs(f))
    assert np.max(np.abs(energy - u)) <= 1e-12 * np.max(np.abs(u))


@pytest.mark.parametrize("law,forces", [("lj", None), ("table", SOFTENING)])
def test_calibration_small_strain(law, forces):
    over = [f"interaction.law='{law}'"] + ([forces] if forces else [])
    r = calibrate(case("wave_2d_dynamic", *over))
    assert abs(r["E_rel_error"]) < 0.02 and abs(r["nu_error"]) < 0.005


@pytest.mark.parametrize("law,forces", [("lj", None), ("table", SOFTENING)])
def test_breaking_identical_on_both_engines(law, forces, tmp_path):
    """16 rows: no particle sits on a mirror line, so no particle has two mirror-image bonds whose
    lengths tie to round-off (the 15-row strip has such ties, see test_cross_engine)."""
    over = [f"interaction.law='{law}'"] + ([forces] if forces else [])
    m = model("wave_2d_kinematic", *over, f"geometry.bodies.0.size=[0.127, {15 * np.sqrt(3) / 2 * R0 * 1.0001}]")
    res = run_both(m, tmp_path)
    br, bl = broken(m, res["reference"]), broken(m, res["lammps"])
    assert len(br) > 0 and br == bl
    assert displacement_diff_rel(m.positions, res["reference"].positions, res["lammps"].positions) <= DISPLACEMENT_LIMIT


def test_lj_time_step_uses_compression_stiffness():
    a = model("wave_2d_dynamic")
    lj = model("wave_2d_dynamic", "interaction.law='lj'")
    G, H = potentials.lj_constants(a.bond_types[0].k, R0, 7, 13)
    r = 0.95 * R0
    k_max = -(7 * G / r**8 - 13 * H / r**14)  # |dF/dr| at 5 % compression
    assert lj.dt_stable == pytest.approx(a.dt_stable * np.sqrt(a.bond_types[0].k / k_max), rel=1e-3)


@pytest.mark.parametrize("overrides,message", [
    (("interaction.law='lj'", "interaction.p=13", "interaction.q=7"), r"interaction\.q = 7: must be > interaction\.p = 13"),
    (("interaction.law='table'", "interaction.force_table=[[-0.1, -0.1], [0.05, 0.06]]"), r"force at zero strain must be 0"),
    (("interaction.law='table'", "interaction.force_table=[[-0.1, -0.1], [0.0, 0.0], [0.01, 0.01]]"), r"ends at strain 0\.01, below eps_max = 0\.02"),
    (("interaction.law='table'", "interaction.force_table=[[0.0, 0.0], [0.03, 0.03]]"), r"must span 0"),
])
def test_bad_tables(overrides, message):
    with pytest.raises(CaseError, match=message):
        model("wave_2d_dynamic", *overrides)
