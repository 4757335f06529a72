"""hlpm verify: both engines on a case, compared (verify.py); the comparison catches a difference."""

import dataclasses
import json
import subprocess
import tempfile

import h5py
import numpy as np
import pytest

from hlpm_lammps import build_model
from hlpm_lammps.verify import DISPLACEMENT_LIMIT, compare, compare_results, compare_rundirs

from conftest import BIN, SMALL_FRACTURE, case_path, hlpm_env, small_fracture

KEYS = {"displacement_diff_rel", "displacement_ok", "bonds_broken", "broken_sets_identical", "metrics", "ok"}


@pytest.fixture(scope="module")
def verified(tmp_path_factory):
    """compare() of the small holed plate: (its output, base folder, the case)."""
    base = tmp_path_factory.mktemp("verify")
    c = small_fracture()
    return compare(c, base), base, c


def test_compare_agrees_on_a_breaking_run(verified):
    out, base, _ = verified
    assert set(out) == KEYS
    assert out["ok"] and out["displacement_ok"] and out["broken_sets_identical"]
    assert 0 <= out["displacement_diff_rel"] <= DISPLACEMENT_LIMIT
    assert out["bonds_broken"]["reference"] == out["bonds_broken"]["lammps"] > 0
    assert set(out["metrics"]) == {"reference", "lammps"}
    for e in ("reference", "lammps"):
        assert json.loads((base / e / "summary.json").read_text())["engine"] == e
    json.dumps(out)  # what hlpm verify prints


def _results(base, c):
    """The two runs' (initial positions, {engine: Result-like}, {engine: summary}) rebuilt from their
    run directories, so the tests below can alter one of them."""
    from hlpm_lammps.engines import Result

    m = build_model(c)
    res, summ = {}, {}
    for e in ("reference", "lammps"):
        with h5py.File(base / e / "results.h5") as h5:
            x, v = h5["final/x_m"][: m.n_particles], h5["final/v_m_s"][: m.n_particles]
            gone = {(int(i) - 1, int(j) - 1) for i, j in h5["broken_bonds"][:, 1:].tolist()}
        bonds = np.array(sorted(set(map(tuple, m.bonds.tolist())) - gone), np.int64)
        res[e] = Result(e, x, v, bonds, np.zeros((0, 3), np.int64), 1.0, 1.0)
        summ[e] = json.loads((base / e / "summary.json").read_text())
    return m.positions, res, summ


def test_compare_results_flags_a_changed_bond_set(verified):
    out, base, c = verified
    x0, res, summ = _results(base, c)
    same = compare_results(x0, res, summ)
    assert same["ok"] and same["displacement_diff_rel"] == pytest.approx(out["displacement_diff_rel"], abs=1e-15)
    lmp = res["lammps"]
    res["lammps"] = dataclasses.replace(lmp, bonds=lmp.bonds[1:])  # one more bond broken on one engine
    diff = compare_results(x0, res, summ)
    assert not diff["ok"] and not diff["broken_sets_identical"]
    assert diff["displacement_ok"]


def test_compare_results_flags_moved_particles(verified):
    _, base, c = verified
    x0, res, summ = _results(base, c)
    lmp = res["lammps"]
    u = np.max(np.abs(res["reference"].positions - x0))
    x = lmp.positions.copy()
    x[7, 0] += 10 * DISPLACEMENT_LIMIT * u  # ten times the limit, at one particle
    res["lammps"] = dataclasses.replace(lmp, positions=x)
    diff = compare_results(x0, res, summ)
    assert not diff["ok"] and not diff["displacement_ok"] and diff["broken_sets_identical"]
    assert diff["displacement_diff_rel"] == pytest.approx(10 * DISPLACEMENT_LIMIT, rel=1e-3)


def test_compare_rundirs_flags_an_altered_directory(verified, tmp_path):
    """The run-directory comparison: agreement on the two runs, disagreement on a copy of the
    LAMMPS run whose final positions were moved, or whose break record lost a bond."""
    import shutil

    _, base, _ = verified
    assert compare_rundirs({"reference": base / "reference", "lammps": base / "lammps"})["ok"]
    moved = tmp_path / "moved"
    shutil.copytree(base / "lammps", moved)
    with h5py.File(moved / "results.h5", "r+") as h5:
        h5["final/x_m"][3, 1] += 1e-6 * np.ptp(h5["final/x_m"][:, 1])
    out = compare_rundirs({"reference": base / "reference", "lammps": moved})
    assert not out["ok"] and not out["displacement_ok"] and out["broken_sets_identical"]
    ref = tmp_path / "ref"
    shutil.copytree(base / "reference", ref)
    lines = (ref / "broken_bonds.dat").read_text().splitlines()
    (ref / "broken_bonds.dat").write_text("\n".join(lines[:-1]) + "\n")
    out = compare_rundirs({"reference": ref, "lammps": base / "lammps"})
    assert not out["ok"] and out["displacement_ok"] and not out["broken_sets_identical"]


SMALL = [arg for over in SMALL_FRACTURE for arg in ("--set", over)]


def _hlpm_verify(*args, tmpdir):
    env = hlpm_env() | {"TMPDIR": str(tmpdir)}
    cmd = [str(BIN / "hlpm"), "verify", str(case_path("poisson_fracture_021")), "--quiet", *SMALL, *args]
    return subprocess.run(cmd, capture_output=True, text=True, env=env)


def test_cli_verify_exit_0_and_json(verified, tmp_path):
    """Exit 0 on agreement, the JSON of compare() on stdout (the same figures as in-process),
    and no temporary folder left behind."""
    out, _, _ = verified
    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir()
    p = _hlpm_verify(tmpdir=tmpdir)
    assert p.returncode == 0, p.stderr[-2000:]
    printed = json.loads(p.stdout.strip().splitlines()[-1])
    assert set(printed) == KEYS and printed["ok"] is True
    assert printed["bonds_broken"] == out["bonds_broken"] and printed["metrics"]["reference"] == out["metrics"]["reference"]
    assert "limit 1e-08" in p.stderr and "identical sets: True" in p.stderr
    assert list(tmpdir.iterdir()) == []  # the TemporaryDirectory went with the run


def test_cli_verify_keeps_out(tmp_path):
    p = _hlpm_verify("--out", str(tmp_path / "v"), tmpdir=tempfile.gettempdir())
    assert p.returncode == 0, p.stderr[-2000:]
    for e in ("reference", "lammps"):
        assert (tmp_path / "v" / e / "summary.json").is_file()
