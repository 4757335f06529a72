"""Every shipped case's outputs against those recorded at commit d854188, byte for byte.

The plugin refactor of issue 21 must leave what a run writes unchanged. This runs each selected
case (default: every case recorded) with this checkout's ``hlpm run`` (engine lammps), one at a
time, and compares with tests/data/outputs_d854188.json: the sha256 and size of dump.lammpstrj,
bonds.dump, series.dat and broken_bonds.dat, and summary.json's numbers, booleans and nulls as
dotted keys (not wall_s, not the strings; keys added since d854188 are not compared).

One column does not repeat: series.dat's v_t is LAMMPS' ``time``, summed from dt at every ``run``
command, and the driver runs in chunks of about a second of wall time, so its last bits (a few
1e-16) change between runs of the same code; every other byte of the four files repeats (each
case run twice at d854188). So a series.dat identical without v_t, whose v_t is TimeStep x dt_s
to 1e-12, is "same but v_t", and a summary float within 1e-12 (a time read from v_t) "same to
round-off": both count as same and are listed under "roundoff". Anything else DIFFERS. (Since
issue 21 the decks define v_t as step x dt, the same bits in every run, so every case's v_t now
differs from d854188's by that round-off alone.)

Issue 22 changed two things on purpose, which are reported and not counted as differences: a
series.dat whose last step is no multiple of outputs.series_every gains that step's row after
d854188's rows (and the summary's energy balance, bonds_broken and the metrics read from the rows
take it in), and the interpenetration check's value and bound, and the energy check's value (its
absolute value now), are oriented as every other check's. Issue 23 fits the crack-tip speed over 16
r0 of travel instead of 8 r0; the three tip-speed metrics are reported apart too.

Prints a line per case and file, exits 1 when anything differs, and ends with one JSON object
{"cases": n, "same": n, "differ": ["case/file", ...], "roundoff": [...]}. Run it with the python
of the checkout under test (its hlpm_lammps and cases are what runs): python benchmarks/same_outputs.py
"""

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from importlib import resources
from pathlib import Path

import numpy as np

BIN = Path(sys.executable).parent
REFERENCE = Path(__file__).resolve().parents[1] / "tests" / "data" / "outputs_d854188.json"
FILES = ("dump.lammpstrj", "bonds.dump", "series.dat", "broken_bonds.dat")  # hashed where written
VOLATILE = ("wall_s",)  # summary keys that change from run to run of the same code
TOL = 1e-12  # relative: v_t against TimeStep x dt, and summary floats read from v_t


def without_t(data):
    """series.dat's bytes without the v_t column (the second field of every row)."""
    return b"\n".join(r if r.startswith(b"#") else b" ".join(r.split(b" ")[:1] + r.split(b" ")[2:]) for r in data.split(b"\n"))


# what issue 22 redefined on purpose: the interpenetration check's value and bound (oriented as
# every other check's, value <= bound); and, where the last step is no multiple of series_every,
# series.dat's row at the last step (appended after d854188's rows) and the values read there
REDEFINED = ("health.checks.interpenetration.value", "health.checks.interpenetration.bound",
             # issue 23: the tip speed fitted over 16 r0 of travel (9 samples), not 8 r0
             "metrics.max_crack_tip_speed_m_s", "metrics.crack_tip_speed_window_s", "metrics.max_tip_speed_over_rayleigh")
ABS = "health.checks.energy_balance.value"  # now abs(relative drift), as value <= bound reads
AT_LAST_ROW = ("energy.", "health.checks.energy_balance.value", "bonds_broken", "metrics.")  # (metrics: from the rows)


def without_last_row(data):
    """series.dat's bytes without its last row (issue 22 appends the last step's)."""
    body = data.rstrip(b"\n").rsplit(b"\n", 1)[0]
    return body + b"\n"


def t_ok(path, dt):
    s = np.loadtxt(path, ndmin=2)
    return bool(np.all(np.abs(s[:, 1] - s[:, 0] * dt) <= TOL * s[:, 0] * dt))


def flat(d, prefix=""):
    """summary.json's numbers, booleans and nulls as {dotted key: value}, VOLATILE left out."""
    out = {}
    for k, v in (d.items() if isinstance(d, dict) else enumerate(d)):
        key = f"{prefix}{k}"
        if isinstance(v, (dict, list)):
            out.update(flat(v, key + "."))
        elif key not in VOLATILE and not isinstance(v, str):
            out[key] = v
    return out


def outputs(rundir):
    """({file: {sha256, bytes[, sha256_without_v_t]}}, flat summary) of a run folder."""
    files = {}
    for f in (f for f in FILES if (rundir / f).exists()):
        data = (rundir / f).read_bytes()
        files[f] = {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}
        if f == "series.dat":
            files[f]["sha256_without_v_t"] = hashlib.sha256(without_t(data)).hexdigest()
            files[f]["sha256_without_v_t_and_last_row"] = hashlib.sha256(without_t(without_last_row(data))).hexdigest()
    return files, flat(json.loads((rundir / "summary.json").read_text()))


def run_case(name, rundir, timeout):
    """hlpm run of the shipped case into rundir; returns (seconds, error text or None)."""
    case = Path(str(resources.files("hlpm_lammps.cases").joinpath(f"{name}.toml")))
    env = dict(os.environ, PATH=f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}")
    cmd = [sys.executable, "-m", "hlpm_lammps.cli", "run", str(case), "--out", str(rundir), "--quiet", "--overwrite"]
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)
    except subprocess.TimeoutExpired:
        return time.perf_counter() - t0, f"timed out after {timeout} s"
    return time.perf_counter() - t0, None if p.returncode == 0 else (p.stdout + p.stderr)[-2000:]


def compare(name, rundir, want):
    """One line per file and the summary; returns (differing, same to round-off) as 'case/file' lists."""
    files, summary = outputs(rundir)
    bad, near = [], []
    rows = np.loadtxt(rundir / "series.dat", ndmin=2)[:, 0] if (rundir / "series.dat").exists() else np.zeros(0)
    extra_row = len(rows) > 1 and rows[-1] - rows[-2] != rows[1] - rows[0]  # the last step, off the interval
    for f, rec in ((f, r) for f, r in want.items() if f != "summary"):
        now = files.get(f, {})
        near_t = f == "series.dat" and now.get("sha256_without_v_t") == rec["sha256_without_v_t"]
        plus_row = f == "series.dat" and extra_row and now.get("sha256_without_v_t_and_last_row") == rec["sha256_without_v_t"]
        verdict = "same" if now.get("sha256") == rec["sha256"] else \
            "same but v_t" if near_t and t_ok(rundir / f, want["summary"]["dt_s"]) else \
            "same but v_t, plus the last step's row" if plus_row and t_ok(rundir / f, want["summary"]["dt_s"]) else "DIFFERS"
        (bad if verdict == "DIFFERS" else near if verdict != "same" else []).append(f"{name}/{f}")
        print(f"{name} {f}: {verdict} ({now.get('bytes', 'missing')} bytes; recorded {rec['bytes']})")
    rec, got = want["summary"], {k: summary.get(k, "missing") for k in want["summary"]}
    meant = [k for k in rec if (k in REDEFINED or (extra_row and k.startswith(AT_LAST_ROW))) and got[k] != rec[k]]
    meant += [k for k in rec if k == ABS and k not in meant and isinstance(got[k], float) and got[k] == abs(rec[k]) != rec[k]]
    if meant:
        print(f"{name} summary.json: redefined by issues 22 and 23, not compared: "
              + "; ".join(f"{k}: {got[k]!r} vs {rec[k]!r}" for k in meant))
    rec = {k: v for k, v in rec.items() if k not in meant}
    keys = [k for k in rec if got[k] != rec[k]]
    far = [k for k in keys if not (isinstance(got[k], float) and isinstance(rec[k], float)
                                   and abs(got[k] - rec[k]) <= TOL * max(abs(rec[k]), abs(got[k])))]
    verdict = "DIFFERS" if far else "same to round-off" if keys else "same"
    shown = "; ".join(f"{k}: {got[k]!r} vs {rec[k]!r}" for k in (far or keys)[:5])
    print(f"{name} summary.json: {verdict} ({len(rec)} values" + (f"; {len(far or keys)} off: {shown}" if keys else "") + ")")
    (bad if far else near if keys else []).append(f"{name}/summary.json")
    return bad, near


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", action="append", help="a shipped case (repeatable; default: every case recorded)")
    ap.add_argument("--out", help="folder for the run folders (default: a temporary one, removed after)")
    ap.add_argument("--reference", default=str(REFERENCE), help="the recorded outputs (default: %(default)s)")
    ap.add_argument("--timeout", type=float, default=3600, help="seconds per case (default: %(default)s)")
    ap.add_argument("--no-run", action="store_true", help="compare the run folders already in --out, running nothing")
    args = ap.parse_args()
    if args.no_run and not args.out:
        ap.error("--no-run compares the folders in --out: give --out")
    ref = json.loads(Path(args.reference).read_text())
    names = args.case or [c for c in ref if not c.startswith("_")]
    tmp = None if args.out else tempfile.TemporaryDirectory(prefix="same_outputs_")
    root = Path(args.out or tmp.name)
    differ, roundoff = [], []
    for name in names:
        if args.no_run:
            seconds, error = 0.0, None if (root / name / "summary.json").exists() else f"no run in {root / name}"
        else:
            seconds, error = run_case(name, root / name, args.timeout) if name in ref else (0.0, "not recorded")
        print(f"{name}: ran in {seconds:.1f} s" if not error else f"{name}: DIFFERS, run failed: {error}")
        bad, near = compare(name, root / name, ref[name]) if not error else ([f"{name}/run"], [])
        differ, roundoff = differ + bad, roundoff + near
    if tmp:
        tmp.cleanup()
    same = sum(not any(d.startswith(f"{n}/") for d in differ) for n in names)
    print(json.dumps({"cases": len(names), "same": same, "differ": differ, "roundoff": roundoff}))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
