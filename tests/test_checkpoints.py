"""A checkpoint pins its run (case.toml, model, engine, build): hlpm resume refuses anything else
with one line and exit 2; a complete run is not run again; a finished run leaves no checkpoint
files unless asked; checkpoints fall on the steps asked for and change nothing in the run."""

import json
import subprocess

import pytest

from conftest import BIN, SMALL_FRACTURE, case_path, hlpm_env

SETS = [a for s in SMALL_FRACTURE + ("protocol.n_steps=600",) for a in ("--set", s)]


def _hlpm(*args, timeout=300):
    return subprocess.run([str(BIN / "hlpm"), *map(str, args)], capture_output=True, text=True, env=hlpm_env(),
                          timeout=timeout)


def _checkpointed(tmp_path, engine, name="run", *extra):
    out = tmp_path / name
    done = _hlpm("run", case_path("poisson_fracture_021"), *SETS, "--engine", engine, "--out", out, "--quiet",
                 "--checkpoint-every", 250, "--keep-checkpoints", *extra)
    assert done.returncode == 0, done.stderr[-2000:]
    return out


def _refused(out):
    done = _hlpm("resume", out, "--quiet")
    lines = [ln for ln in done.stderr.splitlines() if ln.strip()]
    assert done.returncode == 2 and len(lines) == 1 and "Traceback" not in done.stderr, done.stderr[-2000:]
    return lines[0]


@pytest.mark.parametrize("engine", ["lammps", "reference"])
def test_resume_refuses_an_edited_case_and_a_foreign_build(engine, tmp_path):
    out = _checkpointed(tmp_path, engine)
    saved = json.loads((out / "checkpoint.json").read_text())
    assert saved["step"] == 500 and saved["pin"]["engine"] == engine  # the last multiple of 250 before 600
    (out / "summary.json").unlink()  # as if the run had stopped after its checkpoint
    case = (out / "case.toml").read_text()
    (out / "case.toml").write_text(case + "\n# edited\n")  # even a comment: the file is what is pinned
    assert "case.toml was edited since the checkpoint was written" in _refused(out)
    (out / "case.toml").write_text(case)
    pinned = dict(saved, pin=dict(saved["pin"], build=dict(saved["pin"]["build"], numpy="1.0.0")))
    (out / "checkpoint.json").write_text(json.dumps(pinned))
    assert "numpy 1.0.0 then" in _refused(out)
    (out / "checkpoint.json").write_text(json.dumps({k: v for k, v in saved.items() if k != "pin"}))
    assert "does not say what case, model and build it was written for" in _refused(out)
    (out / "checkpoint.json").write_text(json.dumps(saved))
    done = _hlpm("resume", out, "--quiet")
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads((out / "summary.json").read_text())["complete"]
    assert not (out / "checkpoint.json").exists() and not list(out.glob("checkpoint.*"))  # cleaned when finished


def test_a_changed_value_of_the_case_is_refused(tmp_path):
    """The strength halved in case.toml (the issue's example: resumed, it broke 2,560 bonds against 676)."""
    import tomllib

    out = _checkpointed(tmp_path, "lammps")
    (out / "summary.json").unlink()
    raw = tomllib.loads((out / "case.toml").read_text())
    text = (out / "case.toml").read_text()
    strength = raw["material"]["sigma_ts"]
    (out / "case.toml").write_text(text.replace(f"sigma_ts = {strength!r}", f"sigma_ts = {strength / 2!r}", 1))
    assert (out / "case.toml").read_text() != text
    assert "hlpm resume refused" in _refused(out)


def test_resume_of_a_complete_run_runs_nothing(tmp_path):
    out = _checkpointed(tmp_path, "lammps")
    before = (out / "dump.lammpstrj").stat().st_mtime_ns
    done = _hlpm("resume", out, "--quiet")
    assert done.returncode == 0 and "is complete" in done.stderr and "nothing to resume" in done.stderr, done.stderr
    assert (out / "dump.lammpstrj").stat().st_mtime_ns == before


def test_a_finished_run_leaves_no_checkpoint_files(tmp_path):
    out = tmp_path / "run"
    done = _hlpm("run", case_path("poisson_fracture_021"), *SETS, "--out", out, "--quiet", "--checkpoint-every", 250)
    assert done.returncode == 0, done.stderr[-2000:]
    assert not list(out.glob("checkpoint*")) and not (out / "in.resume.lmp").exists()


@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_checkpoints_change_nothing(ranks, tmp_path):
    """hlpm run with --checkpoint-every 70 (the driver's wall-clock chunks, cut at every multiple)
    gives the same broken bonds, frames (box lines included) and series as without."""
    runs = {}
    for name, extra in (("plain", ()), ("checkpointed", ("--checkpoint-every", "70"))):
        out = tmp_path / name
        cmd = [str(BIN / "hlpm"), "run", str(case_path("poisson_fracture_021")), *SETS, "--out", str(out), "--quiet", *extra]
        if ranks > 1:
            cmd = [str(BIN / "mpiexec"), "-n", str(ranks)] + cmd
        done = subprocess.run(cmd, capture_output=True, text=True, env=hlpm_env(), timeout=300)
        assert done.returncode == 0, done.stderr[-2000:]
        runs[name] = {f: (out / f).read_bytes() for f in ("broken_bonds.dat", "dump.lammpstrj", "series.dat")}
    assert runs["plain"]["broken_bonds.dat"].count(b"\n") > 20
    for f in runs["plain"]:
        assert runs["plain"][f] == runs["checkpointed"][f], f


def test_the_case_key_checkpoints_as_the_option_does(tmp_path):
    """outputs.checkpoint_every = 250 on a 600-step run: its last checkpoint is at step 500, as
    with --checkpoint-every 250 (which overrides the key: 200 puts it at 400)."""
    steps = {}
    for name, extra in (("key", ()), ("option", ("--checkpoint-every", 200))):
        out = tmp_path / name
        done = _hlpm("run", case_path("poisson_fracture_021"), *SETS, "--set", "outputs.checkpoint_every=250",
                     "--engine", "reference", "--out", out, "--quiet", "--keep-checkpoints", *extra)
        assert done.returncode == 0, done.stderr[-2000:]
        steps[name] = json.loads((out / "checkpoint.json").read_text())["step"]
    assert steps == {"key": 500, "option": 400}


def test_a_case_edited_during_the_run_is_not_pinned(tmp_path, monkeypatch):
    """case.toml edited while the run goes on: the checkpoints after the edit still pin the case
    the run started from (taken once, at the start), so resume refuses the edited one."""
    import signal

    from hlpm_lammps import interrupts
    from hlpm_lammps.interrupts import Interrupted
    from hlpm_lammps.runner import run_case

    from conftest import small_fracture

    out, calls = tmp_path / "run", {"n": 0}

    def edit_then_stop():
        calls["n"] += 1
        if calls["n"] == 150:
            (out / "case.toml").write_text((out / "case.toml").read_text() + "\n# edited during the run\n")
        return signal.SIGINT if calls["n"] == 450 else None

    monkeypatch.setattr(interrupts, "requested", edit_then_stop)
    with pytest.raises(Interrupted):
        run_case(small_fracture("protocol.n_steps=600"), "reference", out, progress=False, checkpoint_every=100)
    monkeypatch.undo()
    assert json.loads((out / "checkpoint.json").read_text())["step"] == 450
    assert "case.toml was edited since the checkpoint was written" in _refused(out)
