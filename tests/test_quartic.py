"""``bond_style quartic`` as an axial law: mapping, forces against LAMMPS, its restrictions, and
its decks in micrometres (the LJ core it adds has sigma = 1 length unit)."""

import numpy as np
import pytest

from hlpm_lammps import potentials
from hlpm_lammps.analysis.run import analyse
from hlpm_lammps.calibrate import calibrate
from hlpm_lammps.case import CaseError
from hlpm_lammps.engines import get_engine
from hlpm_lammps.engines import lammps as lmp_engine
from hlpm_lammps.io.deck import render
from hlpm_lammps.runner import run_case, write_deck

from conftest import case, model, run_lmp

K_BOND, R0, EPS = 2.6e6, 1e-3, 0.02
Q = ("interaction.law='quartic'",)
STRIP16 = "geometry.bodies.0.size=[0.127, 0.012991]"  # 16 rows: no mirror-line ties (docs/cases.md#wave-propagation)


def test_quartic_mapping():
    """Equilibrium and stiffness k at r0, E(r0) = 0, zero force at Rc = r0 (1 + eps), peak tensile
    force (4/27) k eps r0 at strain eps / 3 (the strength the law implies)."""
    c = potentials.quartic_constants(K_BOND, R0, EPS)
    assert c[3] == pytest.approx(R0 * (1 + EPS), rel=1e-15)
    e = lambda r: potentials.quartic_energy_force(c, np.asarray(r, float))[0]  # noqa: E731
    f = lambda r: potentials.quartic_energy_force(c, np.asarray(r, float))[1] * r  # noqa: E731
    h = 1e-9 * R0
    assert abs(e(R0)) < 1e-12 * c[4] and abs(f(R0)) < 1e-9 * K_BOND * EPS * R0
    assert (f(R0 - h) - f(R0 + h)) / (2 * h) == pytest.approx(K_BOND, rel=1e-6)
    assert abs(f(c[3])) < 1e-9 * K_BOND * EPS * R0
    r = np.linspace(R0, c[3], 20001)
    assert -f(r).min() == pytest.approx(4 / 27 * K_BOND * EPS * R0, rel=1e-6)
    assert r[np.argmin(f(r))] / R0 - 1 == pytest.approx(EPS / 3, abs=1e-6)
    # fbond = -dE/dr / r, from LAMMPS' formula, against the energy's derivative
    rr = R0 * np.array([0.97, 1.0 + EPS / 2])
    fd = -(e(rr + h) - e(rr - h)) / (2 * h)
    assert np.allclose(f(rr), fd, rtol=1e-6)


def test_quartic_calibrates():
    r = calibrate(case("wave_2d_dynamic", *Q))
    assert abs(r["E_rel_error"]) < 0.003 and abs(r["nu_error"]) < 0.001


def test_quartic_forces_match_lammps(tmp_path):
    """Perturbed strip (2e-6 m, well inside Rc): step-0 forces and single-bond energies and forces
    equal LAMMPS' bond_style quartic in its micrometre deck to 1e-10."""
    import dataclasses

    m = model("wave_2d_dynamic", *Q, "loads=[]", "outputs.probes=[]", "outputs.metrics=[]",
              "geometry.bodies.0.size=[0.006, 0.004]")
    rng = np.random.default_rng(1)
    d = 2e-6 * rng.standard_normal(m.positions.shape)
    d[:, 2] = 0
    m = dataclasses.replace(m, positions=m.positions + d)
    fr, fl = get_engine("reference").initial_forces(m, tmp_path), get_engine("lammps").initial_forces(m, tmp_path / "f")
    assert np.max(np.abs(fr - fl)) <= 1e-10 * np.max(np.abs(fr))
    ids, dist, force, energy = lmp_engine.bond_local(m, tmp_path / "b")
    assert len(ids) == m.n_bonds
    bt = m.bond_types[0]
    u, fbond = potentials.quartic_energy_force(bt.quartic, dist)
    assert np.allclose(energy, u, rtol=1e-10, atol=1e-10 * np.abs(u).max())
    assert np.allclose(force, fbond * dist, rtol=1e-10, atol=1e-10 * np.abs(fbond * dist).max())


@pytest.mark.parametrize("name,overrides", [
    ("wave_1d_dynamic", ("loads.0.stress=-40.0e6",)),
    pytest.param("wave_2d_kinematic", (STRIP16, "loads.0.velocity=[-20.0, 0.0]", "interaction.contact=true"),
                 marks=pytest.mark.slow),
])
def test_quartic_breaking_identical_on_both_engines(name, overrides, tmp_path):
    """Pulled chain; 16-row strip pulled at 20 m/s with post-fracture contact (special_bonds 1 1 1:
    the pair term of a bonded pair is subtracted by its bond, so contact starts at the break)."""
    c = case(name, *Q, *overrides)
    out = {e: run_case(c, e, tmp_path / e, progress=False) for e in ("reference", "lammps")}
    m = model(name, *Q, *overrides)
    broken = {e: set(map(tuple, m.bonds.tolist())) - set(map(tuple, r.bonds.tolist())) for e, (_, r) in out.items()}
    assert len(broken["reference"]) > 0 and broken["reference"] == broken["lammps"]
    (sr, rr), (sl, rl) = out["reference"], out["lammps"]
    assert np.max(np.abs(rr.positions - rl.positions)) < 1e-9 * c.lattice.r0
    # LAMMPS' estimate (U0, the quartic's energy at Rc, per break) against the reference's exact count
    assert sl["energy"]["released_by_breaks_J"] == pytest.approx(sr["energy"]["released_by_breaks_J"], rel=0.05)


@pytest.mark.slow
def test_quartic_deck_in_micrometres_runs_with_plain_lmp(tmp_path):
    """`hlpm deck` + `lmp -in` + `hlpm analyse` (which converts the micrometre outputs to SI) gives
    the driver's summary."""
    c = case("wave_2d_kinematic", *Q, STRIP16, "loads.0.velocity=[-20.0, 0.0]")
    s_drv, _ = run_case(c, "lammps", tmp_path / "drv", progress=False)
    deck = tmp_path / "deck"
    write_deck(c, deck)
    text = (deck / "in.lmp").read_text()
    assert "bond_style      quartic" in text and "special_bonds   lj/coul 1 1 1" in text and "bond/break" not in text
    assert "lengths in units of 1e-06 m" in text
    run_lmp(deck)
    s = analyse(deck)
    assert s["bonds_broken"] == s_drv["bonds_broken"] > 0
    assert s["energy"]["final_J"] == pytest.approx(s_drv["energy"]["final_J"], rel=1e-9)
    assert (deck / "outputs_si").exists()
    analyse(deck)  # converts once only
    assert analyse(deck)["energy"]["final_J"] == pytest.approx(s_drv["energy"]["final_J"], rel=1e-9)


@pytest.mark.parametrize("overrides,message", [
    (("interaction.break_every=2",), r"breaks bonds at every step"),
    (("interaction.eps_compression=0.05",), r"no compression threshold"),
    (("lattice.r0=5e-6",), r"need r0 >= 1e-5 m"),
])
def test_quartic_restrictions(overrides, message):
    with pytest.raises(CaseError, match=message):
        model("wave_2d_dynamic", *Q, *overrides)


def test_quartic_refuses_impactor_and_unbreakable_decks():
    with pytest.raises(CaseError, match="impactors and supports are not implemented"):
        model("nylon66_indentation", *Q, "interaction.k2_over_k1=0.0")
    m = model("wave_2d_dynamic", *Q, "interaction.breaking=false")
    with pytest.raises(CaseError, match="breaks a bond past Rc whatever the case says"):
        render(m)


def test_quartic_unbreakable_refused_before_anything_is_written(tmp_path):
    """LAMMPS cannot run quartic bonds unbroken: run_case refuses it before the run directory is made
    (the reference engine runs it)."""
    c = case("wave_2d_dynamic", *Q, "interaction.breaking=false", "protocol.n_steps=100")
    with pytest.raises(CaseError, match="breaks a bond past Rc whatever the case says"):
        run_case(c, "lammps", tmp_path / "lmp", progress=False)
    assert not (tmp_path / "lmp").exists()
    s, _ = run_case(c, "reference", tmp_path / "ref", progress=False)
    assert s["bonds_broken"] == 0


def test_quartic_rerun_into_the_same_folder_is_converted_again(tmp_path):
    """A run directory refreshed by overwrite drops the previous run's SI marker: a rerun's micrometre outputs
    are converted too, and its summary equals the first run's."""
    c = case("wave_2d_kinematic", *Q, STRIP16, "loads.0.velocity=[-20.0, 0.0]", "protocol.n_steps=600")
    first, _ = run_case(c, "lammps", tmp_path / "run", progress=False)
    again, _ = run_case(c, "lammps", tmp_path / "run", progress=False, overwrite=True)
    assert first["bonds_broken"] == again["bonds_broken"] > 0
    assert again["energy"] == first["energy"]
