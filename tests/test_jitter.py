"""Jittered sites (issue 23, item 2: lattice.jitter, docs/physics.md#disorder): each site's move is
a function of its id and the seed alone (checked against a plain-Python splitmix64), within the
fraction of r0 asked; the bonds are the perfect lattice's and rest at the jittered distances, so the
body starts stress-free; every bond breaks at the type's strain whatever its rest length; loads
select by the perfect sites; hlpm calibrate's shift of E and nu with the jitter (the figures
docs/physics.md states); hlpm verify passes on a jittered Weibull case, serially and on 2 ranks; a
resumed jittered run gives the same breaks; the refusals."""

import numpy as np
import pytest

from hlpm_lammps.calibrate import calibrate
from hlpm_lammps.case import CaseError
from hlpm_lammps.forces import ForceField
from hlpm_lammps.model import build_model
from hlpm_lammps.verify import compare

from conftest import case, model, resumed_as_whole, small_fracture, small_fracture_verified_on_two_ranks

MASK = (1 << 64) - 1
ALPHA = ("interaction.law='alpha'", "material.nu=0.3333333333333333")
JITTERED = ALPHA + ("lattice.jitter=0.1",)
WEIBULL = ("interaction.strength_scatter='weibull'", "interaction.weibull_m=6")


def _splitmix64(z):
    z = (z + 0x9E3779B97F4A7C15) & MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def _move(site_id, axis, seed, fraction, r0):
    z = ((site_id << 32) + axis + seed * 0x9E3779B97F4A7C15 + 0xD1B54A32D192ED03) & MASK
    return (2.0 * (_splitmix64(z) >> 11) * 2.0 ** -53 - 1.0) * fraction * r0


@pytest.mark.parametrize("seed", [0, 777])
def test_each_move_is_a_function_of_the_id_and_the_seed(seed):
    m = model("poisson_fracture_021", *JITTERED, f"protocol.seed={seed}")
    r0 = m.r0
    moved = m.positions - m.perfect_sites
    for i in range(0, m.n_particles, 211):
        for a in range(2):
            assert moved[i, a] == pytest.approx(_move(i + 1, a, seed, 0.1, r0), abs=2e-17)  # (a position's ulp: 3.5e-18 m)
    assert np.all(moved[:, 2] == 0) and np.abs(moved[:, :2]).max() <= 0.1 * r0
    assert np.abs(moved[:, :2]).max() > 0.09 * r0 and abs(moved[:, :2].mean()) < 0.01 * r0
    other = model("poisson_fracture_021", *JITTERED, f"protocol.seed={seed + 1}")
    assert np.mean(other.positions[:, 0] != m.positions[:, 0]) > 0.99


def test_the_bonds_are_the_perfect_lattices_and_rest_at_their_sites():
    plain, jit = model("poisson_fracture_021", *ALPHA), model("poisson_fracture_021", *JITTERED)
    assert plain.rest_sq is None and plain.sites is None
    assert np.array_equal(jit.bonds, plain.bonds) and np.array_equal(jit.perfect_sites, plain.positions)
    d = jit.positions[jit.bonds[:, 0]] - jit.positions[jit.bonds[:, 1]]
    assert np.allclose(jit.rest_sq, np.sum(d * d, axis=1), rtol=1e-15)
    f, pe = ForceField(jit).compute(jit.all_positions)  # stress-free at its start
    assert pe == 0.0 and np.abs(f).max() == 0.0
    assert jit.contact.r_cut == pytest.approx(np.sqrt(jit.rest_sq.min())) and jit.contact.r_cut < jit.r0
    assert [ld.index.tolist() for ld in jit.loads] == [ld.index.tolist() for ld in plain.loads]


@pytest.mark.parametrize("side", [-1, 1])
def test_every_bond_breaks_at_the_types_strain(side):
    """A uniform stretch puts every bond at the same strain e: just below the failure strain
    nothing is a candidate, just above every particle loses a bond (one per particle per check)."""
    m = model("poisson_fracture_021", *JITTERED, "interaction.contact=false")
    eps = m.bond_types[0].r_break / m.bond_types[0].r0 - 1
    x = m.all_positions * (1 + eps * (1 + side * 1e-6))
    broken = ForceField(m).break_bonds(x)
    assert (len(broken) == 0) if side < 0 else (2 * len(broken) > 0.4 * m.n_particles)  # (mutual picks: ~55 % of them)


def test_calibrate_measures_the_shift_docs_state():
    """docs/physics.md#disorder: the jitter softens the alpha lattice as ~1.1 j^2 in E and lowers
    nu by ~0.66 j^2 (61 rows: jitter 0.1 gives E -1.1 %, nu -0.0066); the mapping does not
    correct it."""
    out = {j: calibrate(case("poisson_fracture_021", *ALPHA, f"lattice.jitter={j}")) for j in (0.0, 0.1, 0.2)}
    assert abs(out[0.0]["E_rel_error"]) < 0.002 and abs(out[0.0]["nu_error"]) < 0.001
    assert -0.016 < out[0.1]["E_rel_error"] < -0.006 and -0.009 < out[0.1]["nu_error"] < -0.004
    assert -0.06 < out[0.2]["E_rel_error"] < -0.03 and -0.035 < out[0.2]["nu_error"] < -0.02


def test_verify_passes_on_a_jittered_weibull_case(tmp_path):
    out = compare(small_fracture(*JITTERED, *WEIBULL), tmp_path)
    assert out["ok"] and out["broken_sets_identical"] and out["bonds_broken"]["lammps"] > 50, out
    deck = (tmp_path / "lammps" / "in.lmp").read_text()
    assert "bond_style      hlpm/harmonic rest d_x0 d_y0 d_z0" in deck


@pytest.mark.mpi
def test_verify_on_two_ranks(tmp_path):
    assert small_fracture_verified_on_two_ranks(tmp_path / "v", *JITTERED, *WEIBULL)["broken_sets_identical"]


def test_a_resumed_jittered_run_is_the_same(monkeypatch, tmp_path):
    """Stopped at a chunk end once bonds broke, resumed from the checkpoint (the reference sites
    travel in LAMMPS' restart file, fix property/atom's, and bond_style hlpm/harmonic's record
    names them): the series and the breaks are those of the run that was not stopped."""
    whole, cut, broke = resumed_as_whole(monkeypatch, tmp_path, small_fracture(*JITTERED))
    assert broke > 10  # bonds broke before it stopped
    for f in ("series.dat", "broken_bonds.dat"):
        assert (cut / f).read_bytes() == (whole / f).read_bytes(), f


@pytest.mark.parametrize("extra, words", [
    (("interaction.law='alpha_beta'",), "angular terms"),
    (ALPHA + ("interaction.failure='softening'", "material.G_c=1000"), "softening"),
    (ALPHA + ("interaction.law='lj'",), "rests at the type's r0"),
])
def test_refusals(extra, words):
    with pytest.raises(CaseError, match=words):
        case("poisson_fracture_021", *extra, "lattice.jitter=0.1")


def test_verify_passes_on_a_jittered_thermal_case(tmp_path):
    """The small microwave plate (tests/test_thermal_model.py) jittered: bond_style hlpm/thermal rest
    takes each bond's r0 from its sites, and fix hlpm/break's mechanical stretch holds it; the
    engines agree (temperatures to 1e-10 of the rise, the same breaks to the horizon)."""
    from hlpm_lammps.case import Case

    from test_thermal_model import small_microwave

    raw = small_microwave().to_dict()
    raw["lattice"]["jitter"] = 0.1
    c = Case.from_dict(raw)
    m = build_model(c)
    f, _ = ForceField(m).compute(m.all_positions)
    assert np.abs(f).max() < 1e-9 * m.law.ks[0] * m.r0  # stress-free at the start temperature
    out = compare(c, tmp_path)
    assert out["bonds_broken"]["reference"] > 10 and out["temperature_diff_rel"] <= 1e-10
    assert out["breaks_identical_to_horizon"] and out["ok"], out
    assert "bond_style      hlpm/thermal rest d_x0 d_y0 d_z0" in (tmp_path / "lammps" / "in.lmp").read_text()


def test_model_json_records_the_jitter(tmp_path):
    import json
    import math

    from hlpm_lammps.runner import run_case

    run_case(small_fracture(*JITTERED, "protocol.n_steps=20"), "reference", tmp_path / "r", progress=False)
    info = json.loads((tmp_path / "r" / "model.json").read_text())["failure"]
    assert info["jitter"]["fraction_of_r0"] == 0.1 and info["jitter"]["seed"] == 0
    r0, reach = 4.0e-4, 2 * math.sqrt(2) * 0.1  # two ends, each moved up to 0.1 r0 along x and y
    assert (1 - reach) * r0 <= info["jitter"]["rest_length_min_m"] < r0 < info["jitter"]["rest_length_max_m"] <= (1 + reach) * r0
