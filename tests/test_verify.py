"""hlpm verify: both engines and LAMMPS' round-off twin on a case, compared (verify.py); the
comparison passes on round-off and catches a real difference."""

import json
import shutil
import subprocess
import tempfile

import pytest

from hlpm_lammps import cli, verify
from hlpm_lammps.case import CaseError
from hlpm_lammps.runner import run_case
from hlpm_lammps.verify import CHAOS_FACTOR, DISPLACEMENT_LIMIT, RUNS, TWIN_DISPLACEMENT, compare, compare_rundirs

from conftest import BIN, SMALL_FRACTURE, case, case_path, hlpm_env, small_fracture

KEYS = {"displacement_diff_rel", "body_diff_rel", "displacement_limit", "horizon_step", "horizon_s",
        "body_horizon_step", "n_steps", "breaks_identical_to_horizon", "broken_sets_identical",
        "first_break_difference_step", "bonds_broken", "twin", "chaos_ratio_max", "chaos_factor", "metrics", "ok"}


@pytest.fixture(scope="module")
def verified(tmp_path_factory):
    """compare() of the small holed plate: (its output, base folder, the case)."""
    base = tmp_path_factory.mktemp("verify")
    c = small_fracture()
    return compare(c, base), base, c


def test_compare_agrees_on_a_breaking_run(verified):
    out, base, _ = verified
    assert set(out) == KEYS
    assert out["ok"] and out["breaks_identical_to_horizon"] and out["broken_sets_identical"]
    assert out["horizon_step"] is None  # 400 steps: the engines agree to the end
    assert 0 <= out["displacement_diff_rel"] <= DISPLACEMENT_LIMIT
    assert out["bonds_broken"]["reference"] == out["bonds_broken"]["lammps"] > 0
    assert out["twin"]["displacement"] == TWIN_DISPLACEMENT and out["twin"]["displacement_diff_rel"] > 0
    for e in RUNS:
        assert json.loads((base / e / "summary.json").read_text())["engine"] == e.split("_")[0]
    json.dumps(out)  # what hlpm verify prints


def test_compare_flags_a_lost_break(verified, tmp_path):
    """A copy of the LAMMPS run whose break record lost its last break: the breaks differ before
    any horizon."""
    _, base, _ = verified
    lost = tmp_path / "lammps"
    shutil.copytree(base / "lammps", lost)
    lines = (lost / "broken_bonds.dat").read_text().splitlines()
    (lost / "broken_bonds.dat").write_text("\n".join(lines[:-1]) + "\n")
    out = compare_rundirs({"reference": base / "reference", "lammps": lost, "lammps_twin": base / "lammps_twin"})
    assert not out["ok"] and not out["breaks_identical_to_horizon"]
    assert out["first_break_difference_step"] == int(lines[-1].split()[0])


@pytest.fixture(scope="module")
def perturbed_runs(verified, tmp_path_factory):
    """The LAMMPS run and its twin of the small plate with E (so every spring constant) 1e-4
    higher, compared with the unperturbed reference run."""
    _, base, c = verified
    other = tmp_path_factory.mktemp("perturbed")
    stiffer = small_fracture(f"material.E={c.material.E * (1 + 1e-4)!r}")
    run_case(stiffer, "lammps", other / "lammps", progress=False)
    run_case(stiffer, "lammps", other / "lammps_twin", progress=False, perturb=TWIN_DISPLACEMENT)
    return compare_rundirs({"reference": base / "reference", "lammps": other / "lammps",
                            "lammps_twin": other / "lammps_twin"})


def test_compare_flags_a_perturbed_spring_constant(perturbed_runs):
    """A spring constant 1e-4 off: the difference exceeds the limit from the first frames and
    stays far above what round-off grows into."""
    out = perturbed_runs
    assert not out["ok"]
    assert out["horizon_step"] is not None and out["horizon_step"] <= 100
    assert out["chaos_ratio_max"] > 100 * CHAOS_FACTOR


def test_cli_verify_exits_1_on_a_real_difference(perturbed_runs, monkeypatch, capsys):
    monkeypatch.setattr(verify, "compare", lambda *a, **k: perturbed_runs)
    code = cli.main(["verify", str(case_path("poisson_fracture_021")), "--quiet", *SMALL])
    assert code == 1
    assert "a real difference" in capsys.readouterr().err


@pytest.mark.slow
def test_roundoff_chaos_passes_past_the_horizon(tmp_path):
    """poisson_fracture_033 cut to 1600 steps: the engines' whole-field difference crosses the
    limit (round-off grown among detached fragments) while their breaks stay identical, and the
    twin's difference grows alike: ok, with the horizon reported."""
    out = compare(case("poisson_fracture_033", "protocol.n_steps=1600", "outputs.images=false"), tmp_path)
    assert out["horizon_step"] is not None and out["breaks_identical_to_horizon"]
    assert out["chaos_ratio_max"] <= CHAOS_FACTOR and out["ok"]


SMALL = [arg for over in SMALL_FRACTURE for arg in ("--set", over)]


def _hlpm_verify(*args, tmpdir):
    env = hlpm_env() | {"TMPDIR": str(tmpdir)}
    cmd = [str(BIN / "hlpm"), "verify", str(case_path("poisson_fracture_021")), "--quiet", *SMALL, *args]
    return subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)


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
    assert "limit 1e-08" in p.stderr and "agreement horizon: none" in p.stderr
    assert list(tmpdir.iterdir()) == []  # the TemporaryDirectory went with the run


@pytest.mark.mpi
def test_cli_verify_two_ranks_keeps_out(tmp_path):
    """--ranks 2: the LAMMPS run under mpiexec -n 2 agrees with the reference as the serial one does."""
    p = _hlpm_verify("--out", str(tmp_path / "v"), "--ranks", "2", tmpdir=tempfile.gettempdir())
    assert p.returncode == 0, p.stderr[-2000:]
    for e in RUNS:
        assert (tmp_path / "v" / e / "summary.json").is_file()
    assert json.loads((tmp_path / "v" / "lammps" / "engine.json").read_text())["mpi_ranks"] == 2


# ---- issue 22: verify's child processes end with it (run_child: own process group, parent-death signal)

GRANDCHILD = ("import subprocess, sys, time; p = subprocess.Popen(['sleep', '300']); print(p.pid, flush=True); "
              "time.sleep(300)")
CHILD = "import os, time; print(os.getpid(), flush=True); time.sleep(300)"


def _gone(pid, within=10.0):
    """Whether process pid ended (gone, or a zombie nobody reaped yet) within the seconds given."""
    import time
    from pathlib import Path

    stat = Path(f"/proc/{pid}/stat")
    end = time.monotonic() + within
    while time.monotonic() < end:
        try:
            if stat.read_text().rsplit(")", 1)[1].split()[0] == "Z":
                return True
        except (FileNotFoundError, ProcessLookupError):
            return True
        time.sleep(0.05)
    return False


def _verify_parent(child_code):
    """A Python process running child_code through verify.run_child under verify.terminable(), as
    compare() runs mpiexec; returns (it, the pid its child printed)."""
    import sys

    code = ("import sys\nfrom hlpm_lammps import verify\nwith verify.terminable():\n"
            f"    verify.run_child([sys.executable, '-c', {child_code!r}], capture=False)\n")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, env=hlpm_env())
    return p, int(p.stdout.readline())


def test_sigterm_ends_verify_children_and_theirs():
    """SIGTERM to verify: the child's whole process group (mpiexec and its ranks; here a child and
    its grandchild) is killed before verify exits."""
    import signal

    p, grandchild = _verify_parent(GRANDCHILD)
    p.send_signal(signal.SIGTERM)
    assert p.wait(30) != 0
    assert _gone(grandchild)


def test_killed_verify_takes_its_child():
    """SIGKILL to verify (no cleanup runs): the child gets SIGTERM from the parent-death guard."""
    p, child = _verify_parent(CHILD)
    p.kill()
    p.wait(30)
    assert _gone(child)


def test_ranks_bounded_by_the_cores():
    import os

    verify.check_ranks(1)
    verify.check_ranks(os.cpu_count() + 1, force=True)
    for bad, message in ((0, r"^--ranks 0: must be >= 1"), (os.cpu_count() + 1, r"above the \d+ cores here")):
        with pytest.raises(CaseError, match=message):
            verify.check_ranks(bad)
    with pytest.raises(CaseError, match="--force-ranks"):
        compare(case("wave_1d_dynamic"), "/nonexistent/never-made", ranks=os.cpu_count() + 1)


def test_a_failed_ranks_run_is_one_line(tmp_path, monkeypatch):
    """mpiexec -n 2 hlpm run exiting non-zero: a CaseError with its exit code and last line, not a
    traceback holding its stderr."""
    monkeypatch.setattr(verify, "run_child", lambda cmd, capture: (3, "noise\nhlpm: error: a reason\n\n"))
    with pytest.raises(CaseError, match=r"^verify: the LAMMPS run on 2 ranks .* exited 3: hlpm: error: a reason$"):
        verify._lammps_ranks(tmp_path, 2, False, False)


def test_ctrl_c_stops_verify_with_one_line(tmp_path):
    """SIGINT to hlpm verify once its first run has begun: exit 130, one line, no traceback, and no
    temporary folder left."""
    import signal
    import time

    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir()
    env = hlpm_env() | {"TMPDIR": str(tmpdir)}
    cmd = [str(BIN / "hlpm"), "verify", str(case_path("poisson_fracture_021")), "--quiet", *SMALL,
           "--set", "protocol.n_steps=400000"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    end = time.monotonic() + 120
    while time.monotonic() < end and not list(tmpdir.glob("hlpm-verify-*/reference/data.lmp")):
        time.sleep(0.1)
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert p.returncode == 130 and "Traceback" not in err, err[-3000:]
    assert lines[-1].startswith("hlpm verify: stopped by SIGINT") and len(lines) == 1, lines
    assert not list(tmpdir.iterdir())
