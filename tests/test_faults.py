"""Damaged and read-only run folders, and a full disk (issue 22, item 5): one line and exit 2,
never a traceback or a crash.

- ``hlpm analyse`` on a dump or series.dat cut short or garbled: one line naming the file and the
  line; the summary.json (and results.h5) of an earlier analysis are removed first, and none is
  written.
- A full disk during a run and while results.h5 is written, by a file size limit (RLIMIT_FSIZE,
  SIGXFSZ ignored: writes past it fail with EFBIG) and, where a private mount namespace can be
  made (unshare), by a small tmpfs (ENOSPC).
- A read-only run folder: mode 0o555, and as root (whom a mode does not stop) the child runs
  without CAP_DAC_OVERRIDE (dropped from its bounding set by prctl before exec), so the mode
  holds for it too; and, where a mount namespace can be made, a read-only bind mount (EROFS).
"""

import ctypes
import errno
import json
import os
import resource
import shutil
import signal
import subprocess
import sys

import pytest

from hlpm_lammps.cli import main
from hlpm_lammps.errors import CaseError, failure_line, write_error, writing

from conftest import BIN, case_path, hlpm_env

CASE = case_path("wave_2d_dynamic")
SMALL = ("protocol.n_steps=200", "outputs.dump_every=50")
BIG_DUMP = ("outputs.dump_every=5",)  # 795 steps: a 29 MB dump
LIMIT = 12_000_000  # bytes: MPI's start needs ~10 MB files (its shared memory segments)


def _sets(sets):
    return [a for s in sets for a in ("--set", s)]


def _hlpm(*args, pre=None, timeout=300):
    return subprocess.run([str(BIN / "hlpm"), *map(str, args)], capture_output=True, text=True, env=hlpm_env(),
                          preexec_fn=pre, timeout=timeout)


def _one_line(p, *words):
    """The command failed with exit 2 and one stderr line (the line), holding every word."""
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2, (p.returncode, p.stderr[-3000:])
    assert len(lines) == 1 and lines[0].startswith("hlpm: error: ") and "Traceback" not in p.stderr, p.stderr[-3000:]
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished, analysed small run per engine: {engine: folder}."""
    base = tmp_path_factory.mktemp("finished")
    out = {}
    for engine in ("reference", "lammps"):
        p = _hlpm("run", CASE, "--out", base / engine, "--quiet", "--engine", engine, *_sets(SMALL))
        assert p.returncode == 0, p.stderr
        out[engine] = base / engine
    return out


def _copy(finished, engine, tmp_path):
    d = tmp_path / engine
    shutil.copytree(finished[engine], d)
    assert json.loads((d / "summary.json").read_text())["complete"]
    return d


def _lines(path):
    return path.read_bytes().count(b"\n") + 1  # the line a cut-short last line is on


def _cut_dump_mid_row(d):
    b = (d / "dump.lammpstrj").read_bytes()
    (d / "dump.lammpstrj").write_bytes(b[:-5000])
    return "dump.lammpstrj", _lines(d / "dump.lammpstrj"), "cut short"


def _cut_dump_at_a_row_end(d):
    b = (d / "dump.lammpstrj").read_bytes()
    b = b[: b[:-5000].rindex(b"\n") + 1]
    (d / "dump.lammpstrj").write_bytes(b)
    return "dump.lammpstrj", b.count(b"\n") + 1, "rows"


def _cut_dump_in_a_header(d):
    b = (d / "dump.lammpstrj").read_bytes()
    b = b[: b.rindex(b"ITEM: TIMESTEP") + len(b"ITEM: TIMESTEP\n200\nITEM: NUM")]
    (d / "dump.lammpstrj").write_bytes(b)
    return "dump.lammpstrj", b.count(b"\n") + 1, "header"


def _garble_dump(d):
    b = (d / "dump.lammpstrj").read_bytes()
    at = b.rindex(b"ITEM: ATOMS")
    row = b.index(b"\n", at) + 1  # the last frame's first row
    (d / "dump.lammpstrj").write_bytes(b[:row] + b"1 1 0.0x1" + b[row + 9:])
    return "dump.lammpstrj", b[:row].count(b"\n") + 1, "no number"


def _cut_series(d):
    b = (d / "series.dat").read_bytes()
    (d / "series.dat").write_bytes(b[:-40])
    return "series.dat", _lines(d / "series.dat"), "cut short"


def _garble_series(d):
    lines = (d / "series.dat").read_bytes().splitlines(keepends=True)
    lines[10] = lines[10].replace(b" ", b" 1 ", 1)  # one value too many on line 11
    (d / "series.dat").write_bytes(b"".join(lines))
    return "series.dat", 11, "values where a row has"


def _cut_break_log(d):
    b = (d / "broken_bonds.dat").read_bytes()
    (d / "broken_bonds.dat").write_bytes(b[:-3])
    return "broken_bonds.dat", _lines(d / "broken_bonds.dat"), "cut short"


def _cut_model_json(d):
    b = (d / "model.json").read_bytes()
    (d / "model.json").write_bytes(b[: len(b) // 2])
    return "model.json", None, "not JSON"


DAMAGE = [_cut_dump_mid_row, _cut_dump_at_a_row_end, _cut_dump_in_a_header, _garble_dump, _cut_series, _garble_series,
          _cut_break_log, _cut_model_json]


@pytest.mark.parametrize("engine", ["reference", "lammps"])
@pytest.mark.parametrize("damage", DAMAGE, ids=[f.__name__[1:] for f in DAMAGE])
def test_damaged_file_is_one_line_naming_it(finished, engine, damage, tmp_path, capsys):
    """hlpm analyse: one line naming the file and its line, exit 2; the earlier summary.json and
    results.h5 are gone and none is written."""
    d = _copy(finished, engine, tmp_path)
    name, line, what = damage(d)
    assert main(["analyse", str(d)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"hlpm: error: {d / name}: ") and what in err[0], err
    if line is not None:
        assert f": line {line}: " in err[0], (line, err[0])
    assert not (d / "summary.json").exists() and not (d / "results.h5").exists()
    assert not list(d.glob("*.tmp"))


def test_damaged_file_from_the_command_line(finished, tmp_path):
    """The same as a process: one stderr line, no traceback."""
    d = _copy(finished, "lammps", tmp_path)
    _cut_series(d)
    _one_line(_hlpm("analyse", d), str(d / "series.dat"), "line")
    assert not (d / "summary.json").exists()


def _size_limit(nbytes):
    def pre():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # (inherited across exec) a write past it fails with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))
    return pre


@pytest.mark.parametrize("engine", ["reference", "lammps"])
def test_disk_full_during_the_run(engine, tmp_path):
    """The dump outgrows the file size limit: one line naming it, exit 2, no summary.json."""
    d = tmp_path / "run"
    p = _hlpm("run", CASE, "--out", d, "--quiet", "--engine", engine, *_sets(BIG_DUMP), pre=_size_limit(LIMIT))
    _one_line(p, "dump.lammpstrj", "File too large")
    assert not (d / "summary.json").exists() and not (d / ".hlpm.lock").exists()


@pytest.mark.parametrize("engine", ["reference", "lammps"])
def test_disk_full_writing_results_h5(finished, engine, tmp_path):
    """results.h5 (~100 kB) past a 50 kB limit: one line naming it, no crash, no results.h5 or
    temporary file left, no summary.json (the earlier one removed first)."""
    d = _copy(finished, engine, tmp_path)
    p = _hlpm("analyse", d, pre=_size_limit(50_000))
    assert p.returncode != -signal.SIGSEGV
    _one_line(p, str(d / "results.h5"), "File too large")
    assert not (d / "results.h5").exists() and not (d / "results.h5.tmp").exists()
    assert not (d / "summary.json").exists()


def _namespace_or_skip():
    """Skip unless this process may make a private mount namespace (unshare --mount, as root)."""
    unshare = shutil.which("unshare")
    if unshare is None:
        pytest.skip("no unshare here: a tmpfs or read-only bind mount cannot be made for the test")
    p = subprocess.run([unshare, "--mount", "--propagation", "private", "true"], capture_output=True, timeout=30)
    if p.returncode != 0:
        pytest.skip(f"unshare --mount is not permitted here ({p.stderr.decode().strip()[:120]}): no private mount "
                    "namespace for a tmpfs or a read-only bind mount (the size-limit and mode variants still run)")
    return unshare


def _in_namespace(unshare, script, timeout=300):
    """Run a shell script in a private mount namespace (its mounts vanish with it)."""
    return subprocess.run([unshare, "--mount", "--propagation", "private", "sh", "-c", script], capture_output=True,
                          text=True, env=hlpm_env(), timeout=timeout)


@pytest.mark.parametrize("engine", ["reference", "lammps"])
def test_disk_full_on_a_small_tmpfs(engine, tmp_path):
    """A 4 MB tmpfs as the run folder's disk: ENOSPC on the dump, one line; then hlpm analyse of
    what it wrote is one line too."""
    unshare = _namespace_or_skip()
    disk = tmp_path / "disk"
    disk.mkdir()
    run = " ".join([str(BIN / "hlpm"), "run", str(CASE), "--out", f"{disk}/run", "--quiet", "--engine", engine,
                    "--allow-large", *_sets(BIG_DUMP)])  # (past the estimate of the output against the free space)
    script = (f"mount -t tmpfs -o size=4m tmpfs {disk} || exit 99; {run}; echo rc=$? >&2; "
              f"test -e {disk}/run/summary.json && echo summary >&2; {BIN / 'hlpm'} analyse {disk}/run; echo rc=$? >&2")
    p = _in_namespace(unshare, script)
    if p.returncode == 99:
        pytest.skip(f"no tmpfs mount here: {p.stderr.strip()[:120]}")
    lines = [ln for ln in p.stderr.strip().splitlines() if ln.startswith("hlpm:") or ln.startswith("rc=")
             or ln == "summary"]
    assert "Traceback" not in p.stderr, p.stderr[-3000:]
    assert lines[1] == "rc=2" and lines[0].startswith("hlpm: error: ") and "No space left on device" in lines[0], lines
    assert any(f in lines[0] for f in ("dump.lammpstrj", "bonds.dump", "series.dat"))  # whichever filled the disk
    assert "summary" not in lines
    # what it left is one line too: a dump cut short (LAMMPS), no series.dat yet (the reference engine writes it last)
    assert lines[3] == "rc=2" and lines[2].startswith("hlpm: error: ") and len(lines) == 4, lines


_libc = ctypes.CDLL(None, use_errno=True)
PR_CAPBSET_DROP, CAP_DAC_OVERRIDE = 24, 1


def _without_dac_override():
    """As root: drop CAP_DAC_OVERRIDE from the bounding set before exec, so the child's root
    honours a folder's mode like any user."""
    if _libc.prctl(PR_CAPBSET_DROP, CAP_DAC_OVERRIDE, 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_CAPBSET_DROP)")


def _read_only(folder):
    """folder made mode 0o555, and the preexec_fn under which a child cannot write in it."""
    os.chmod(folder, 0o555)
    if os.geteuid() != 0:
        return None
    probe = subprocess.run(["sh", "-c", f"touch {folder}/probe"], preexec_fn=_without_dac_override, capture_output=True)
    if probe.returncode == 0:
        os.unlink(folder / "probe")
        pytest.skip("running as root, and CAP_DAC_OVERRIDE could not be dropped: a folder's mode does not stop root")
    return _without_dac_override


@pytest.mark.parametrize("engine", ["reference", "lammps"])
def test_read_only_run_folder(finished, engine, tmp_path):
    """hlpm analyse of a run in a read-only folder, hlpm run into one, and the API's analyse
    (which takes no lock): one line each, exit 2 (the API: a CaseError naming summary.json, the
    first file it removes)."""
    d = _copy(finished, engine, tmp_path)
    pre = _read_only(d)
    try:
        _one_line(_hlpm("analyse", d, pre=pre), str(d), "Permission denied")
        code = f"from hlpm_lammps.analysis.run import analyse; analyse({str(d)!r})"
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, preexec_fn=pre, timeout=120)
        assert p.returncode == 1 and p.stderr.strip().splitlines()[-1].startswith("hlpm_lammps.errors.CaseError: ")
        assert f"{d / 'summary.json'}: cannot write it (Permission denied)" in p.stderr
        empty = tmp_path / "empty"
        empty.mkdir()
        _read_only(empty)
        _one_line(_hlpm("run", CASE, "--out", empty, "--quiet", "--engine", engine, *_sets(SMALL), pre=pre),
                  str(empty), "not writable")
        assert json.loads((d / "summary.json").read_text())["complete"]  # untouched: the folder could not be written
    finally:
        os.chmod(d, 0o755)


def test_read_only_file_system(finished, tmp_path):
    """A read-only bind mount of the run folder (EROFS): hlpm analyse says so in one line."""
    unshare = _namespace_or_skip()
    d = _copy(finished, "reference", tmp_path)
    script = (f"mount --bind {d} {d} && mount -o remount,bind,ro {d} || exit 99; "
              f"{BIN / 'hlpm'} analyse {d}; echo rc=$? >&2")
    p = _in_namespace(unshare, script)
    if p.returncode == 99:
        pytest.skip(f"no read-only bind mount here: {p.stderr.strip()[:120]}")
    lines = p.stderr.strip().splitlines()
    assert lines[-1] == "rc=2" and len(lines) == 2 and "Traceback" not in p.stderr, p.stderr[-3000:]
    assert lines[0].startswith(f"hlpm: error: {d}") and "Read-only file system" in lines[0], lines


@pytest.mark.parametrize("code,word", [(errno.ENOSPC, "free disk space"), (errno.EFBIG, "free disk space"),
                                       (errno.EDQUOT, "free disk space"), (errno.EROFS, "writable"),
                                       (errno.EACCES, "writable"), (errno.EPERM, "writable")])
def test_writers_turn_a_full_disk_or_a_read_only_folder_into_one_line(code, word, tmp_path, monkeypatch):
    """writing(path): the OSError becomes a CaseError naming the file; atomic writes leave no
    temporary file; any other OSError goes on as it was."""
    from hlpm_lammps import rundir

    err = OSError(code, os.strerror(code))
    assert word in str(write_error(tmp_path / "f", err)) and str(tmp_path / "f") in str(write_error(tmp_path / "f", err))
    with pytest.raises(CaseError, match=os.strerror(code)):
        with writing(tmp_path / "f"):
            raise err

    def refuse(*a):
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(rundir.os, "replace", refuse)
    with pytest.raises(CaseError, match=f"^{tmp_path / 'summary.json'}: cannot write it"):
        rundir.atomic_write_json(tmp_path / "summary.json", {"a": 1})
    assert not list(tmp_path.iterdir())
    with pytest.raises(FileNotFoundError):
        with writing(tmp_path / "f"):
            raise FileNotFoundError(errno.ENOENT, "gone")


@pytest.mark.parametrize("api", ["run", "resume"])
def test_api_callers_get_the_one_line_too(api, tmp_path, monkeypatch):
    """A write the writers do not convert themselves (in.lmp, in.resume.lmp) met by a full disk:
    hlpm_lammps.run and Run.resume raise the CaseError naming the file, as the CLI prints it."""
    import pathlib

    import hlpm_lammps as h
    from conftest import stop_at_call

    from hlpm_lammps.interrupts import Interrupted

    out, case = tmp_path / "run", case_path("wave_1d_dynamic")
    if api == "resume":
        stop_at_call(monkeypatch, 2)
        with pytest.raises(Interrupted):
            h.run(case, out=out, progress=False, set={"protocol.duration": 2e-5}, chunks=4)
        monkeypatch.undo()
    write_text = pathlib.Path.write_text

    def full(self, *a, **k):
        if self.name in ("in.lmp", "in.resume.lmp"):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self))
        return write_text(self, *a, **k)

    monkeypatch.setattr(pathlib.Path, "write_text", full)
    with pytest.raises(CaseError, match=r"in(\.resume)?\.lmp: cannot write it \(No space left on device\)"):
        if api == "run":
            h.run(case, out=out, progress=False, chunks=2)
        else:
            h.Run.open(out).resume(progress=False)


def test_lammps_write_failures_are_one_line():
    """LAMMPS' own write errors, raised by its Python module as Exception('ERROR ...'), name the
    file; other exceptions are not failure lines (the CLI lets them through)."""
    line = failure_line(Exception("ERROR on proc 0: Error writing dump traj: No space left on device (src/dump.cpp:543)"))
    assert "dump.lammpstrj" in str(line) and "No space left on device" in str(line)
    assert "series.dat" in str(failure_line(Exception("ERROR: Error writing out time averaged data (src/fix_ave_time.cpp:1)")))
    assert failure_line(Exception("ERROR: Unknown command: foo (src/input.cpp:1)")) is None
    assert failure_line(ValueError("x")) is None
    assert failure_line(OSError(errno.ENOENT, "gone")) is None


def test_damaged_summary_is_one_line_for_the_readers(finished, tmp_path, capsys):
    """A summary.json cut short: Run.summary and hlpm report say so in one line naming its line."""
    from hlpm_lammps import Run

    d = _copy(finished, "reference", tmp_path)
    text = (d / "summary.json").read_text()
    (d / "summary.json").write_text(text[: len(text) // 2])
    with pytest.raises(CaseError, match=rf"^{d / 'summary.json'}: line \d+: not JSON"):
        Run.open(d).summary
    assert main(["report", str(d), "--out", str(tmp_path / "report")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(d / "summary.json") in err[0], err
