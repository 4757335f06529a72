"""One writer per run folder (lock.py): a second hlpm run, resume or analyse into a folder being
written gets one line and exit 2, --overwrite included; a lock left by a process that is gone
(kill -9) is taken over; one from another host is refused with what clears it."""

import json
import socket
import subprocess
import sys
import time

from conftest import BIN, case_path, hlpm_env

LONG = ["--set", "protocol.n_steps=200000", "--set", "outputs.dump_every=20000", "--quiet"]


def _hlpm(*args, timeout=120):
    return subprocess.run([str(BIN / "hlpm"), *map(str, args)], capture_output=True, text=True, env=hlpm_env(),
                          timeout=timeout)


def _one_line_refusal(done):
    lines = [ln for ln in done.stderr.splitlines() if ln.strip()]
    assert done.returncode == 2 and len(lines) == 1 and "another hlpm writes into this run folder" in lines[0], done.stderr
    return lines[0]


def test_a_second_writer_is_refused_while_the_first_runs(tmp_path):
    out = tmp_path / "run"
    first = subprocess.Popen([str(BIN / "hlpm"), "run", str(case_path("wave_2d_dynamic")), "--out", str(out), *LONG],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=hlpm_env())
    try:
        deadline = time.time() + 60
        while not (out / "dump.lammpstrj").exists() and time.time() < deadline:
            time.sleep(0.2)
        assert (out / ".hlpm.lock").exists()
        line = _one_line_refusal(_hlpm("run", case_path("wave_2d_dynamic"), "--out", out, "--quiet"))
        assert f"pid {first.pid}" in line
        _one_line_refusal(_hlpm("run", case_path("wave_2d_dynamic"), "--out", out, "--quiet", "--overwrite"))
        _one_line_refusal(_hlpm("analyse", out))
        assert first.poll() is None  # the first goes on
    finally:
        first.kill()
        first.communicate(timeout=30)


def test_a_stale_lock_is_taken_over_and_a_foreign_one_refused(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True,
                          timeout=60)
    (out / ".hlpm.lock").write_text(json.dumps({"pid": int(gone.stdout), "host": socket.gethostname(), "since": "then"}))
    done = _hlpm("run", case_path("wave_1d_dynamic"), "--out", out, "--quiet")
    assert done.returncode == 0, done.stderr[-1500:]
    assert not (out / ".hlpm.lock").exists()  # released at the end
    (out / ".hlpm.lock").write_text(json.dumps({"pid": 1, "host": "elsewhere.example", "since": "then"}))
    line = _one_line_refusal(_hlpm("analyse", out))
    assert "elsewhere.example" in line and "remove" in line
