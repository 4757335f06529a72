"""Interrupts: SIGINT or SIGTERM stops a run within ~1 s of wall time, with one line, a non-zero
exit and its partial outputs analysed as incomplete."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import BIN, case_path, hlpm_env, stop_at_call


@pytest.mark.parametrize("engine,sig", [("lammps", signal.SIGINT), ("reference", signal.SIGTERM)])
def test_signal_stops_a_run_cleanly(engine, sig, tmp_path):
    out = tmp_path / "run"
    cmd = [str(BIN / "hlpm"), "run", str(case_path("wave_2d_dynamic")), "--engine", engine, "--out", str(out),
           "--set", "protocol.n_steps=400000", "--set", "outputs.dump_every=1000", "--quiet"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=hlpm_env())
    deadline = time.time() + 60
    while not (out / "dump.lammpstrj").exists() and time.time() < deadline:  # the run has started
        time.sleep(0.2)
    time.sleep(1.0)
    p.send_signal(sig)
    t0 = time.time()
    try:
        _, err = p.communicate(timeout=30)
    finally:
        p.kill()  # nothing once it has exited; a run that did not stop is not left behind
    assert time.time() - t0 < 3.0 + 2.0  # the chunk (~1 s), then the analysis of what was written
    assert p.returncode == 128 + sig
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("hlpm:")]
    assert len(lines) == 1 and f"stopped by {sig.name} at step" in lines[0] and "complete: false" in lines[0]
    assert "Traceback" not in err
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and 0 < s["last_step"] < 400000


@pytest.mark.parametrize("engine", ["reference", "lammps"])
def test_resume_ends_as_an_uninterrupted_run(engine, monkeypatch, tmp_path):
    """A breaking run with angles and contact (the small alpha-beta plate), stopped part-way,
    then `hlpm resume`: the same breaks at the same steps and the same n_steps as the run that
    was not stopped; the reference engine's outputs bit for bit, LAMMPS' fields to round-off
    (its restart rebuilds the neighbour lists, so sums run in another order)."""
    import numpy as np

    from hlpm_lammps.interrupts import Interrupted
    from hlpm_lammps.io.dump import iter_dump
    from hlpm_lammps.runner import resume_case, run_case

    from conftest import small_fracture

    c = small_fracture("protocol.n_steps=800", "outputs.dump_every=50")
    full, _ = run_case(c, engine, tmp_path / "full", progress=False)
    stop_at_call(monkeypatch, 200 if engine == "reference" else 3)
    with pytest.raises(Interrupted) as stopped:
        run_case(c, engine, tmp_path / "cut", progress=False, chunks=8) if engine == "lammps" else \
            run_case(c, engine, tmp_path / "cut", progress=False)
    assert 0 < stopped.value.step < 800
    monkeypatch.undo()
    again, _ = resume_case(tmp_path / "cut", progress=False)
    assert again["complete"] and again["n_steps"] == full["n_steps"] and again["bonds_broken"] == full["bonds_broken"] > 0
    logs = [(tmp_path / d / "broken_bonds.dat").read_text() for d in ("full", "cut")]
    assert logs[0] == logs[1]
    frames = [list(iter_dump(tmp_path / d / "dump.lammpstrj")) for d in ("full", "cut")]
    assert [f[0] for f in frames[0]] == [f[0] for f in frames[1]]
    x = [np.column_stack([f[-1][2][k] for k in "xyz"]) for f in frames]
    scale = np.abs(x[0] - np.column_stack([frames[0][0][2][k] for k in "xyz"])).max()
    assert np.abs(x[0] - x[1]).max() <= (0.0 if engine == "reference" else 1e-10 * scale)
    assert np.array_equal(frames[0][-1][2]["v_fd"], frames[1][-1][2]["v_fd"])  # the initial bond counts restored
    assert again["energy"]["relative_drift"] == pytest.approx(full["energy"]["relative_drift"], abs=1e-9)


def test_checkpoints_leave_a_lammps_run_as_it_is(tmp_path):
    """A LAMMPS run that writes a checkpoint at every chunk end gives the outputs of the same run
    without checkpoints, bit for bit: the breaks, the series and the dump, its box lines included
    (write_restart's own set-up would shrink-wrap the box anew, restart neighbor->ncalls, which
    drops fix hlpm/break's pending contact pairs, and renumber atoms and ghosts under the next
    chunk's pre no)."""
    _plain_and_checkpointed(tmp_path)
    _same_outputs(tmp_path)


def _plain_and_checkpointed(folder):
    """The small plate, 800 steps in 13 chunks, into folder/plain and (a checkpoint at every chunk
    end) folder/checkpointed."""
    from conftest import small_fracture
    from hlpm_lammps.runner import run_case

    c = small_fracture("protocol.n_steps=800", "outputs.dump_every=50")
    for d, every in (("plain", 0), ("checkpointed", 1)):
        run_case(c, "lammps", Path(folder) / d, progress=False, chunks=13, checkpoint_every=every, keep_checkpoints=True)


def _same_outputs(folder):
    assert (folder / "checkpointed" / "checkpoint.restart").exists()
    for f in ("broken_bonds.dat", "series.dat", "dump.lammpstrj"):
        assert (folder / "plain" / f).read_bytes() == (folder / "checkpointed" / f).read_bytes(), f


TWO_RANKS = """import sys
sys.path.insert(0, sys.argv[1])
import test_interrupts
test_interrupts._plain_and_checkpointed(sys.argv[2])
"""


@pytest.mark.mpi
def test_checkpoints_leave_a_two_rank_lammps_run_as_it_is(tmp_path):
    """As above under mpiexec -n 2, where write_restart's comm->exchange() and borders() would move
    atoms between the ranks and renumber the ghosts under the neighbour lists the next chunk keeps."""
    script = tmp_path / "drive.py"
    script.write_text(TWO_RANKS)
    cmd = [str(BIN / "mpiexec"), "-n", "2", sys.executable, str(script), str(Path(__file__).parent), str(tmp_path)]
    p = subprocess.run(cmd, capture_output=True, text=True, env=hlpm_env(), timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    _same_outputs(tmp_path)
