"""What the studies in benchmarks/ share: a case (a dict, docs/case_schema.md) run through
``hlpm run`` in a folder of their own, two runs at a time, the folder kept or temporary."""

import contextlib
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

BIN = Path(sys.executable).parent


def run_case(d, root, *extra, reuse=False):
    """d written to root/NAME.toml and run into root/NAME (extra: more hlpm run arguments); the folder.
    reuse: a run already complete there (its summary.json written, its case.toml d's) is kept."""
    from hlpm_lammps.case import dumps_toml

    path = root / f"{d['name']}.toml"
    out = root / d["name"]
    if reuse and (out / "summary.json").exists() and path.exists() and path.read_text() == dumps_toml(d):
        return out
    path.write_text(dumps_toml(d))
    p = subprocess.run([str(BIN / "hlpm"), "run", str(path), "--out", str(out), "--quiet", *extra],
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{d['name']}: hlpm run failed: {p.stderr[-1500:]}")
    return out


@contextlib.contextmanager
def study_folder(out, prefix):
    """The folder the runs go in: out (made if need be), or a temporary one removed afterwards."""
    if out:
        Path(out).mkdir(parents=True, exist_ok=True)
        yield Path(out)
        return
    with tempfile.TemporaryDirectory(prefix=prefix) as tmp:
        yield Path(tmp)


def two_at_a_time(fn, jobs):
    """fn(*job) for each job, two serial runs at once (2 cores here), in the jobs' order."""
    with ThreadPoolExecutor(max_workers=2) as pool:
        return list(pool.map(lambda job: fn(*job), jobs))


def by_mode(rows, modes):
    """peak_spread_<mode> (largest over smallest peak load across the r0 values, minus 1) and
    G_ratio_<mode> (G_meas / G_c, the one furthest from 1) of each failure mode's rows."""
    out = {}
    for mode in modes:
        mine = [r for r in rows if r["mode"] == mode]
        peaks = [r["peak_load_N"] for r in mine]
        out[f"peak_spread_{mode}"] = max(peaks) / min(peaks) - 1 if peaks else None
        ratios = [r["G_ratio"] for r in mine if r["G_ratio"] is not None]
        out[f"G_ratio_{mode}"] = max(ratios, key=lambda g: abs(g - 1)) if ratios else None
    return out
