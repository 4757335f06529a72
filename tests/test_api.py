"""The Python API (hlpm_lammps/api.py, docs/api.md): hlpm_lammps.run and hlpm_lammps.Run on the
fastest shipped case (wave_1d_dynamic: 128 particles, 649 steps, about a second), the README's
example, and run() under mpiexec."""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hlpm_lammps as h
from conftest import BIN, case, case_path, hlpm_env

README = Path(__file__).resolve().parents[1] / "README.md"


def _no_chdir(*args):
    raise AssertionError(f"os.chdir{args}: hlpm_lammps changed the working directory")


@pytest.fixture(scope="module")
def wave(tmp_path_factory):
    """(Run from h.run, its folder): wave_1d_dynamic run from an empty working directory with
    os.chdir made to fail; the working directory is the same afterwards and still empty."""
    base = tmp_path_factory.mktemp("api")
    here = base / "cwd"
    here.mkdir()
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(here)
        mp.setattr(os, "chdir", _no_chdir)
        r = h.run(case_path("wave_1d_dynamic"), out=base / "w", progress=False)
        assert os.getcwd() == str(here)
        assert not any(here.iterdir())  # every file went into the run folder
    return r, base / "w"


def test_run_gives_a_complete_run(wave):
    r, out = wave
    c = case("wave_1d_dynamic")
    assert r.path == out.absolute() and r.rank == 0
    assert r.summary["complete"] and r.summary["case"] == "wave_1d_dynamic"
    dt = r.model_info["dt_s"]
    assert abs(r.series["time_s"][-1] - c.protocol.duration) <= dt  # the last step, within one step of the duration
    assert r.series["step"][-1] == r.summary["n_steps"] == r.model_info["n_steps"]
    assert r.series.units["time_s"] == "s" and r.series.units["kinetic_J"] == "J" and r.series.units["bonds_broken"] == "1"
    assert r.series.units["v_pr0ux"] == "m" and np.array_equal(r.series["v_t"], r.series["time_s"])
    assert r.case.to_dict() == c.to_dict()
    assert r.result.positions.shape == (128, 3) and r.result.engine == "lammps"


def test_open_gives_the_same(wave):
    r, out = wave
    o = h.Run.open(out)
    assert o.summary == r.summary == json.loads((out / "summary.json").read_text())
    assert o.model_info == r.model_info
    assert o.case.to_dict() == r.case.to_dict()
    assert list(o.series) == list(r.series) and all(np.array_equal(o.series[k], r.series[k]) for k in r.series)
    assert o.result is None


def test_an_old_folder_with_both_lengths_opens(wave, tmp_path):
    """A run folder from before duration and n_steps were refused together may hold both: it
    opens, with the n_steps its run took."""
    import shutil
    import tomllib

    from hlpm_lammps.case import dumps_toml

    r, out = wave
    old = tmp_path / "old"
    shutil.copytree(out, old)
    raw = tomllib.loads((old / "case.toml").read_text())
    assert raw["protocol"]["duration"] > 0 and "n_steps" not in raw["protocol"]
    raw["protocol"]["n_steps"] = r.summary["n_steps"]
    (old / "case.toml").write_text(dumps_toml(raw))
    proto = h.Run.open(old).case.protocol
    assert proto.n_steps == r.summary["n_steps"] and proto.duration is None


def test_frames_atoms_and_universe(wave):
    r, out = wave
    frames = r.frames
    assert len(frames) == 14 and frames.steps[0] == 0 and frames.steps[-1] == r.summary["n_steps"]
    assert np.allclose(frames.times_s, frames.steps * r.model_info["dt_s"], rtol=0, atol=0)
    last = frames[-1]
    assert last.step == frames.steps[-1] and last.n == 128
    assert np.array_equal(last.columns(["x"])["x"], r.result.positions[:, 0])  # the dump's float64 as written
    assert [f.step for f in frames] == frames.steps.tolist()
    atoms = h.Run.open(out).to_atoms()
    assert len(atoms) == len(frames) and len(atoms[-1]) == r.summary["n_particles"] == 128
    assert atoms[-1].info["time_s"] == frames.times_s[-1]
    u = r.universe()
    assert u.trajectory.n_frames == len(frames) and u.atoms.n_atoms == 128


def test_run_is_read_only(wave):
    r, _ = wave
    for name in ("summary", "series", "path", "case", "anything"):
        with pytest.raises(AttributeError, match="read-only"):
            setattr(r, name, None)
    with pytest.raises(AttributeError, match="read-only"):
        del r.summary
    with pytest.raises(ValueError):
        r.series["time_s"][0] = 1.0  # the arrays too


def test_open_is_lazy(wave, tmp_path):
    """Opening reads nothing: a run whose series.dat is garbage opens, and fails only when asked."""
    _, out = wave
    bad = tmp_path / "bad"
    shutil.copytree(out, bad)
    (bad / "series.dat").write_text("# not\n# a series\nx y z\n")
    r = h.Run.open(bad)
    assert set(r.__dict__) == {"path", "result"}
    assert r.summary["complete"]
    with pytest.raises(ValueError):
        r.series


def test_a_run_without_summary(wave, tmp_path):
    """No summary.json (e.g. hlpm deck + plain lmp -in): summary is None until analyse(), which
    returns a new Run; the old one keeps its None."""
    _, out = wave
    d = tmp_path / "unanalysed"
    shutil.copytree(out, d)
    for f in ("summary.json", "results.h5"):
        (d / f).unlink()
    r = h.Run.open(d)
    assert r.summary is None
    assert r.series["time_s"][-1] > 0 and len(r.frames) == 14  # the rest reads as before
    a = r.analyse()
    assert a.summary["complete"] and (d / "summary.json").exists() and r.summary is None


def test_open_refuses_what_is_no_run(tmp_path):
    with pytest.raises(h.CaseError, match="no such run directory"):
        h.Run.open(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(h.CaseError, match="not a run directory"):
        h.Run.open(tmp_path / "empty")


def test_set_overrides_and_a_case(tmp_path):
    """set's values: a number as it is, a str as --set reads its text; a Case takes them on its
    resolved tables."""
    r = h.run(case_path("wave_1d_dynamic"), out=tmp_path / "a", progress=False,
              set={"protocol.duration": 5.0e-5, "outputs.dump_every": "20"})
    assert r.case.protocol.duration == 5.0e-5 and r.case.outputs.dump_every == 20 and r.summary["complete"]
    r2 = h.run(case("wave_1d_dynamic"), out=tmp_path / "b", progress=False, set={"protocol.duration": 5.0e-5})
    assert r2.summary["n_steps"] == r.summary["n_steps"]
    with pytest.raises(h.CaseError, match="already"):
        h.run(case("wave_1d_dynamic"), out=tmp_path / "b", progress=False, set={"protocol.duration": 5.0e-5})
    assert h.run(r2.case, out=tmp_path / "b", overwrite=True, progress=False).summary["complete"]


def test_report(wave, tmp_path):
    r, _ = wave
    path = r.report(tmp_path / "rep")
    assert path == tmp_path / "rep" / "report.md" and "wave_1d_dynamic" in path.read_text()


def _readme_example():
    text = README.read_text()
    assert "## Python API" in text, "README.md has no '## Python API' heading (docs/api.md's example goes there)"
    section = text.split("## Python API", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```python\n(.*?)```", section, re.S)
    assert block, "README.md's '## Python API' section has no ```python block"
    return block.group(1)


def test_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    """The first ```python block under README.md's '## Python API', run as written from a folder
    with the shipped cases in cases/."""
    code = _readme_example()
    (tmp_path / "cases").symlink_to(case_path("wave_1d_dynamic").parent, target_is_directory=True)
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out.splitlines()
    assert out[0].split()[0] == "True" and abs(float(out[0].split()[1]) - 2.0e-4) < 1e-6
    assert out[-1].startswith("Atoms(symbols='X128'")
    assert h.Run.open(tmp_path / "runs" / "w").summary["complete"]


MPI_SCRIPT = """
import json, sys
from pathlib import Path
import hlpm_lammps as h
r = h.run(sys.argv[1], out=sys.argv[2], progress=False)
(Path(sys.argv[3]) / f"rank{r.rank}.json").write_text(json.dumps(
    {"rank": r.rank, "path": str(r.path), "case": r.case.name, "complete": r.summary["complete"],
     "n": len(r.result.positions), "frames": len(r.frames)}))
"""


@pytest.mark.mpi
def test_run_under_mpiexec(tmp_path):
    """mpiexec -n 2 python script: every rank gets a Run of the same folder with its summary
    (rank 0's file, written before run() returns on any rank) and its own gathered final state."""
    script = tmp_path / "drive.py"
    script.write_text(MPI_SCRIPT)
    cmd = [str(BIN / "mpiexec"), "-n", "2", sys.executable, str(script), str(case_path("wave_1d_dynamic")),
           str(tmp_path / "w"), str(tmp_path)]
    p = subprocess.run(cmd, capture_output=True, text=True, env=hlpm_env(), timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    lines = [json.loads((tmp_path / f"rank{k}.json").read_text()) for k in (0, 1)]
    assert [d["rank"] for d in lines] == [0, 1]
    for d in lines:
        assert d == {**lines[0], "rank": d["rank"]}
    assert lines[0]["complete"] and lines[0]["n"] == 128 and lines[0]["frames"] == 14
    assert json.loads((tmp_path / "w" / "engine.json").read_text())["mpi_ranks"] == 2
