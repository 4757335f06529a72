"""hlpm_lammps.export and `hlpm export`: a run as ASE Atoms / extended XYZ and as an MDAnalysis Universe."""

import json
import subprocess

import numpy as np
import pytest
from conftest import BIN, case, hlpm_env

from hlpm_lammps.export import NotARun, to_atoms, universe, write_extxyz
from hlpm_lammps.io.dump import iter_dump
from hlpm_lammps.runner import run_case

ENGINES = ["reference", "lammps"]
EPS32 = 2.0 ** -24  # float32 rounding, relative


def _small_beam_sets():
    return ("nylon66_indentation", "geometry.bodies.0.size=[0.04, 0.006]", "lattice.r0=1.0e-3",
            'supports=[{center=[0.005, -0.0055], radius=0.005}, {center=[0.035, -0.0055], radius=0.005}]',
            "impactor.position=[0.02, 0.0109]", "impactor.radius=0.005", "impactor.velocity=[0.0, -50.0]",
            "protocol.duration=1.5e-4", "outputs.dump_every=100", "outputs.series_every=10",
            "outputs.images=false")


def _small_beam():
    """The nylon 6,6 drop-weight beam shrunk to 41 x 7 particles on two rollers, hit at 50 m/s:
    600 steps, 7 dump frames, bonds break under the nose (impactor + 2 supports: 3 rigid atoms)."""
    return case(*_small_beam_sets())


@pytest.fixture(scope="module", params=ENGINES)
def beam_run(request, tmp_path_factory):
    out = tmp_path_factory.mktemp(f"export-{request.param}")
    summary, _ = run_case(_small_beam(), engine=request.param, outdir=out, progress=False)
    assert summary["bonds_broken"] > 0
    info = json.loads((out / "model.json").read_text())
    frames = list(iter_dump(out / "dump.lammpstrj"))
    return out, info, frames


def _xyz(cols):
    return np.column_stack([cols["x"], cols["y"], cols["z"]])


def _rigid_ids(info):
    return [info["impactor"]["id"]] + [s["id"] for s in info["supports"]]


def test_extxyz_reads_back_with_ase(beam_run, tmp_path):
    import ase.io

    out, info, frames = beam_run
    path = tmp_path / "run.extxyz"
    assert write_extxyz(out, path) == len(frames) == -(-info["n_steps"] // 100) + 1
    back = ase.io.read(path, index=":")
    assert len(back) == len(frames)
    rigid = np.zeros(info["n_particles"] + 3, bool)
    rigid[np.array(_rigid_ids(info)) - 1] = True
    for atoms, (step, box, cols) in zip(back, frames):
        x = _xyz(cols)
        v = np.column_stack([cols["vx"], cols["vy"], cols["vz"]])
        assert np.all(np.abs(atoms.positions - x) <= 1e-12 * np.abs(x).max())
        assert np.all(np.abs(atoms.arrays["velocity_m_s"] - v) <= 1e-12 * max(np.abs(v).max(), 1.0))
        assert np.allclose(atoms.arrays["fracture_density"], cols["v_fd"], rtol=1e-12, atol=0)
        assert np.array_equal(atoms.arrays["type"], cols["type"].astype(int))
        assert np.array_equal(atoms.arrays["rigid"], rigid)
        body = atoms.arrays["body"]
        assert body[info["impactor"]["id"] - 1] == -1 and all(body[sp["id"] - 1] == -2 for sp in info["supports"])
        assert np.all(body[~rigid] == 0)  # one specimen body
        assert atoms.info["step"] == step
        assert atoms.info["time_s"] == pytest.approx(step * info["dt_s"], rel=1e-15)
        assert tuple(atoms.pbc) == (False, False, True)  # 2D: the deck's boundary s s p
    assert back[-1].arrays["fracture_density"].max() > 0  # broken bonds show in the last frame


def test_to_atoms_keeps_si_values_exactly(beam_run):
    out, info, frames = beam_run
    atoms = to_atoms(out)
    step, box, cols = frames[-1]
    assert np.array_equal(atoms[-1].positions, _xyz(cols))  # no unit conversion: metres bit for bit
    assert np.array_equal(atoms[-1].arrays["velocity_m_s"][:, 1], cols["vy"])
    assert np.array_equal(atoms[-1].info["box_lo_m"], box[:, 0])
    assert atoms[-1].info["units"].startswith("si")


def test_universe_frames_topology_and_times(beam_run):
    out, info, frames = beam_run
    u = universe(out)
    n_bonds = next(int(line.split()[0]) for line in (out / "data.lmp").read_text().splitlines() if line.endswith(" bonds"))
    assert u.atoms.n_atoms == info["n_particles"] + 3
    assert u.trajectory.n_frames == len(frames)
    assert len(u.bonds) == n_bonds == info["n_bonds"]
    dt_ps = info["dt_s"] * 1e12
    assert u.trajectory.dt == pytest.approx(100 * dt_ps, rel=1e-12)
    assert u.atoms.resids[np.array(_rigid_ids(info)) - 1].tolist() == [0, 0, 0]
    for ts, (step, box, cols) in zip(u.trajectory, frames):
        assert ts.time == pytest.approx(step * dt_ps, rel=1e-12, abs=1e-9 * dt_ps)
        # float32 (MDAnalysis' Timestep dtype): the dumped metres rounded to the nearest float32, no box shift
        assert u.atoms.positions.dtype == np.float32
        assert np.array_equal(u.atoms.positions, _xyz(cols).astype(np.float32))
        assert np.array_equal(u.atoms.velocities[:, 1], cols["vy"].astype(np.float32))
        assert np.array_equal(u.trajectory.fracture_density[ts.frame], cols["v_fd"])
    assert [ts.time for ts in u.trajectory][-1] == pytest.approx(info["n_steps"] * dt_ps, rel=1e-12)


def test_mdanalysis_rmsf_matches_numpy(beam_run):
    from MDAnalysis.analysis.rms import RMSF

    out, info, frames = beam_run
    u = universe(out)
    rmsf = RMSF(u.atoms).run().results.rmsf
    x = np.stack([_xyz(cols) for _, _, cols in frames])
    ref = np.sqrt(((x - x.mean(axis=0)) ** 2).sum(axis=2).mean(axis=0))
    assert ref.max() > 1e-4  # the particles under the nose move by a good fraction of r0
    assert np.allclose(rmsf, ref, rtol=0, atol=4 * EPS32 * np.abs(x).max())
    supports = np.array(_rigid_ids(info)[1:]) - 1
    assert np.all(rmsf[supports] == 0.0)


def test_cli_export(beam_run, tmp_path):
    import ase.io

    out, info, frames = beam_run
    path = tmp_path / "cli.extxyz"
    p = subprocess.run([str(BIN / "hlpm"), "export", str(out), "--format", "extxyz", "--out", str(path)],
                       capture_output=True, text=True, env=hlpm_env(), timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    back = ase.io.read(path, index=":")
    assert len(back) == len(frames)
    assert np.array_equal(back[-1].positions, _xyz(frames[-1][2]))


def test_cli_export_not_a_run(tmp_path):
    for folder in (tmp_path / "missing", tmp_path):
        p = subprocess.run([str(BIN / "hlpm"), "export", str(folder), "--out", str(tmp_path / "x.extxyz")],
                           capture_output=True, text=True, env=hlpm_env(), timeout=120)
        assert p.returncode == 2
        assert len(p.stderr.strip().splitlines()) == 1 and "hlpm: error:" in p.stderr
    assert not (tmp_path / "x.extxyz").exists()
    with pytest.raises(NotARun):
        universe(tmp_path)


@pytest.mark.parametrize("engine", ENGINES)
def test_dump_digits_nine_halves_the_dump_and_reads_the_same(engine, tmp_path):
    """outputs.dump_digits = 9: each float to 9 significant digits (within half a unit of its 9th
    digit of the 17-digit run's), the file about half as big, the physics untouched (the same
    broken bonds), and MDAnalysis reads it as it reads the full one."""
    runs = {}
    for digits in (17, 9):
        out = tmp_path / str(digits)
        summary, _ = run_case(case(*_small_beam_sets(), f"outputs.dump_digits={digits}"), engine=engine, outdir=out,
                              progress=False)
        runs[digits] = out, summary
    (full, s17), (short, s9) = runs[17], runs[9]
    assert s9["bonds_broken"] == s17["bonds_broken"] > 0
    size = {d: (o / "dump.lammpstrj").stat().st_size for d, (o, _) in runs.items()}
    assert size[9] < 0.7 * size[17]
    for (_, _, a), (_, _, b) in zip(iter_dump(full / "dump.lammpstrj"), iter_dump(short / "dump.lammpstrj"), strict=True):
        for name in ("x", "y", "vx", "vy", "v_fd"):
            assert np.all(np.abs(b[name] - a[name]) <= 5e-9 * np.abs(a[name]) + 1e-300)
    u = universe(short)
    assert u.trajectory.n_frames == len(list(iter_dump(short / "dump.lammpstrj")))


def test_without_the_bond_dump(tmp_path):
    """outputs.bond_dump = false: no bonds.dump, and the same broken bonds and summary figures
    (broken_bonds.dat records every break)."""
    runs = {}
    for flag in ("true", "false"):
        out = tmp_path / flag
        runs[flag], _ = run_case(case(*_small_beam_sets(), f"outputs.bond_dump={flag}"), engine="lammps", outdir=out,
                                 progress=False)
        assert (out / "bonds.dump").exists() is (flag == "true")
    assert runs["false"]["bonds_broken"] == runs["true"]["bonds_broken"] > 0
    assert runs["false"]["metrics"] == runs["true"]["metrics"] and runs["false"]["health"] == runs["true"]["health"]
