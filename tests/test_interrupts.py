"""Interrupts: SIGINT or SIGTERM stops a run within ~1 s of wall time, with one line, a non-zero
exit and its partial outputs analysed as incomplete."""

import json
import signal
import subprocess
import time

import pytest

from conftest import BIN, case_path, hlpm_env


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
    _, err = p.communicate(timeout=30)
    assert time.time() - t0 < 3.0 + 2.0  # the chunk (~1 s), then the analysis of what was written
    assert p.returncode == 128 + sig
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("hlpm:")]
    assert len(lines) == 1 and f"stopped by {sig.name} at step" in lines[0] and "complete: false" in lines[0]
    assert "Traceback" not in err
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and 0 < s["last_step"] < 400000
