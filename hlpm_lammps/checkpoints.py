"""Checkpoints of a run and what ``hlpm resume`` reads back (docs/design.md#checkpoints).

checkpoint.json names the engine, the step the checkpoint holds and the engine's own state
besides its state file: LAMMPS' restart file checkpoint.restart (positions, velocities, bonds,
angles, i_nb0, fix hlpm/break's counts and energy, fix hlpm/sum's work); the reference engine's
checkpoint.pkl (its whole integrator state).
"""

import json
import os
from pathlib import Path

from .errors import CaseError

FILE = "checkpoint.json"


def write(outdir, engine, step, wall_s, **state):
    path = Path(outdir) / FILE
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps({"engine": engine, "step": step, "wall_s": wall_s, **state}, indent=2) + "\n")
    os.replace(tmp, path)


def read(outdir, engine=None):
    """(step, the checkpoint.json dict) of a run directory; CaseError when it holds none (or
    another engine's)."""
    path = Path(outdir) / FILE
    if not path.exists():
        raise CaseError(f"{outdir}: holds no checkpoint ({FILE}); a run leaves one when it is interrupted "
                        "or with --checkpoint-every")
    saved = json.loads(path.read_text())
    if engine is not None and saved["engine"] != engine:
        raise CaseError(f"{outdir}: its checkpoint is the {saved['engine']} engine's, not {engine}'s")
    return int(saved["step"]), saved


def merge_series(series, resumed, step):
    """series.dat's rows up to ``step``, then the resumed run's rows after it (its header and
    its start row dropped); the resumed file removed."""
    keep = [ln for ln in series.read_text().splitlines() if ln.startswith("#") or int(ln.split()[0]) <= step]
    more = [ln for ln in resumed.read_text().splitlines() if not ln.startswith("#") and int(ln.split()[0]) > step]
    tmp = series.with_name(series.name + ".tmp")
    tmp.write_text("\n".join(keep + more) + "\n")
    os.replace(tmp, series)
    resumed.unlink()


def truncate(outdir, step):
    """Drop what a run wrote after its checkpoint's step (it went on to a later chunk before it
    stopped): frames of dump.lammpstrj and bonds.dump, lines of broken_bonds.dat."""
    outdir = Path(outdir)
    for name in ("dump.lammpstrj", "bonds.dump"):
        path = outdir / name
        if not path.exists():
            continue
        blocks = path.read_text().split("ITEM: TIMESTEP\n")
        kept = [b for b in blocks[1:] if int(b.split("\n", 1)[0]) <= step]
        if len(kept) < len(blocks) - 1:
            path.write_text("".join("ITEM: TIMESTEP\n" + b for b in kept))
    log = outdir / "broken_bonds.dat"
    if log.exists():
        lines = log.read_text().splitlines()
        kept = [ln for ln in lines if ln.startswith("#") or int(ln.split()[0]) <= step]
        if len(kept) < len(lines):
            log.write_text("\n".join(kept) + "\n")
