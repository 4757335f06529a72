"""Run-directory contract: files, summary keys, plain `lmp -in` and MPI runs give the same answer,
MDAnalysis reads the data file with its bonds and the dump."""

import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from hlpm_lammps.analysis.run import analyse
from hlpm_lammps.case import Case
from hlpm_lammps.runner import run_case, write_deck

from conftest import BIN, SMALL_FRACTURE, case, case_path, hlpm_env, plate, run_lmp

PHYSICS_KEYS = ("case", "n_particles", "n_bonds", "n_angles", "n_steps", "dt_s", "dt_stable_s", "bonds_broken")


@pytest.fixture(scope="module")
def driver_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("driver") / "wave_2d_dynamic"
    summary, result = run_case(case("wave_2d_dynamic"), "lammps", out, progress=False)
    return out, summary, result


def test_run_directory_contents(driver_run):
    """The shipped wave case's run: its metrics, particle count and probes (the files, summary
    schema and results.h5 layout of every run: test_engine_contract)."""
    out, summary, _ = driver_run
    assert set(summary["metrics"]) >= {"wave_speed_m_s", "arrival_L4_s", "arrival_L2_s"}
    assert summary["n_particles"] == 15 * 128 - 7
    with h5py.File(out / "results.h5") as h5:
        assert set(h5["probes"]) == {"L4", "L2"}
        assert set(h5["probes/L2"]) == {"ux_m", "uy_m", "vx_m_s", "vy_m_s"}
        assert h5["probes/L2"].attrs["id"] == next(p["id"] for p in json.loads((out / "model.json").read_text())["probes"]
                                                   if p["name"] == "L2")
        fd = h5["final/fracture_density"][:]
        assert 0 <= fd.min() and fd.max() <= 1 and fd.max() > 0


def test_fracture_density_counts_broken_bonds(driver_run):
    out, _, result = driver_run
    from hlpm_lammps import build_model

    m = build_model(case("wave_2d_dynamic"))
    nb = np.bincount(result.bonds.ravel(), minlength=m.n_particles)
    expected = 1 - nb / m.nbond0()
    with h5py.File(out / "results.h5") as h5:
        assert np.allclose(h5["final/fracture_density"][:], expected, atol=1e-15)


def test_plain_lmp_gives_same_summary(driver_run, tmp_path):
    out, summary, _ = driver_run
    deck = tmp_path / "deck"
    write_deck(case("wave_2d_dynamic"), deck)
    assert (deck / "in.lmp").read_text() == (out / "in.lmp").read_text()
    run_lmp(deck)
    s = analyse(deck)
    for key in PHYSICS_KEYS:
        assert s[key] == summary[key], key
    for key, value in summary["metrics"].items():
        assert s["metrics"][key] == pytest.approx(value, rel=1e-12), key
    assert s["energy"]["final_J"] == pytest.approx(summary["energy"]["final_J"], rel=1e-9)


def _serial_and_two_ranks(c, tmp_path):
    """hlpm analyse of the case's deck run by `lmp -in` and by `mpiexec -n 2 lmp -in`: {1: .., 2: ..}."""
    res = {}
    for n in (1, 2):
        d = tmp_path / f"np{n}"
        write_deck(c, d)
        run_lmp(d, n)
        log = (d / "log.lammps").read_text()
        assert ("2 MPI processor grid" in log or "by 2 by" in log or "2 by 1" in log) == (n == 2)
        res[n] = analyse(d)
    return res


@pytest.mark.mpi
def test_mpiexec_lmp_deck_matches_serial_elastic(tmp_path):
    """`mpiexec -n 2 lmp -in in.lmp` of an elastic deck gives the serial answer to round-off."""
    res = _serial_and_two_ranks(case("wave_2d_kinematic", "interaction.breaking=false"), tmp_path)
    for key, value in res[1]["metrics"].items():
        assert res[2]["metrics"][key] == pytest.approx(value, rel=1e-9)


@pytest.mark.mpi
def test_mpiexec_flat_punch_matches_serial(tmp_path):
    """The flat punch (moving region, fix wall/region, its reaction on the impactor) under
    `mpiexec -n 2 lmp -in`: the serial impact metrics and energy to round-off."""
    res = _serial_and_two_ranks(plate("interaction.breaking=false", "impactor.velocity=[0.0, 0.0, -5.0]"), tmp_path)
    assert res[1]["metrics"]["peak_load_N"] > 100.0
    for key in ("peak_load_N", "time_of_peak_s", "deflection_at_peak_m", "impact_energy_J"):
        assert res[2]["metrics"][key] == pytest.approx(res[1]["metrics"][key], rel=1e-9), key
    assert res[2]["energy"]["final_J"] == pytest.approx(res[1]["energy"]["final_J"], rel=1e-9)


@pytest.mark.mpi
def test_mpiexec_hlpm_run_matches_serial(tmp_path):
    """`mpiexec -n 2 hlpm run` (breaking on, chain pulled apart) equals the serial run."""
    sets = ["--set", "loads.0.stress=-40.0e6"]
    outs = {}
    for n in (1, 2):
        out = tmp_path / f"np{n}"
        cmd = [str(BIN / "hlpm"), "run", str(case_path("wave_1d_dynamic")), "--out", str(out), "--quiet", *sets]
        if n == 2:
            cmd = [str(BIN / "mpiexec"), "-n", "2", *cmd]
        p = subprocess.run(cmd, capture_output=True, text=True, env=hlpm_env(), timeout=300)
        assert p.returncode == 0, p.stderr[-2000:]
        outs[n] = json.loads(p.stdout.strip().splitlines()[-1])
    assert json.loads((tmp_path / "np2" / "engine.json").read_text())["mpi_ranks"] == 2
    for key in PHYSICS_KEYS:
        assert outs[2][key] == outs[1][key]
    assert outs[1]["bonds_broken"] > 0
    with h5py.File(tmp_path / "np1" / "results.h5") as a, h5py.File(tmp_path / "np2" / "results.h5") as b:
        assert np.array_equal(a["broken_bonds"][:], b["broken_bonds"][:])
        xa, xb = a["final/x_m"][:], b["final/x_m"][:]
        assert np.max(np.abs(xa - xb)) <= 1e-12 * np.max(np.abs(xa))


def test_cli_info_reports_mpi():
    p = subprocess.run([sys.executable, "-m", "hlpm_lammps.cli", "info"], capture_output=True, text=True, env=hlpm_env(),
                       timeout=120)
    assert p.returncode == 0
    info = json.loads(p.stdout)
    assert info["mpi_support"] is True
    assert {"MOLECULE", "MC", "BPM", "LEPTON", "OPENMP"} <= set(info["packages"])


@pytest.mark.parametrize("name", sorted(p.stem for p in (Path(__file__).parents[1] / "cases").glob("*.toml")))
def test_every_case_round_trips(name):
    """A resolved case written out (case.toml of a run directory, hlpm calibrate's specimen) reads
    back as the same case."""
    c = case(name)
    assert Case.from_dict(c.to_dict()).to_dict() == c.to_dict()


@pytest.mark.mpi
def test_mpiexec_fracture_with_angles_and_contact_matches_serial(tmp_path):
    """fix hlpm/break under `mpiexec -n 2 hlpm run` (the small alpha-beta plate: angles, contact):
    the same breaks at the same steps, and the same energy taken by them, as the serial run."""
    outs = {}
    for n in (1, 2):
        out = tmp_path / f"np{n}"
        cmd = [str(BIN / "hlpm"), "run", str(case_path("poisson_fracture_021")), "--out", str(out), "--quiet"]
        cmd += [a for s in SMALL_FRACTURE for a in ("--set", s)]
        if n == 2:
            cmd = [str(BIN / "mpiexec"), "-n", "2", *cmd]
        p = subprocess.run(cmd, capture_output=True, text=True, env=hlpm_env(), timeout=300)
        assert p.returncode == 0, p.stderr[-2000:]
        outs[n] = json.loads(p.stdout.strip().splitlines()[-1])
    assert outs[1]["bonds_broken"] > 50 and outs[1]["n_angles"] > 0
    logs = [(tmp_path / f"np{n}" / "broken_bonds.dat").read_text() for n in (1, 2)]
    assert logs[0] == logs[1]
    e1, e2 = outs[1]["energy"], outs[2]["energy"]
    assert e2["released_by_breaks_J"] == pytest.approx(e1["released_by_breaks_J"], rel=1e-9)
