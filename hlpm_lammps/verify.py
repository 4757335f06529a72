"""Cross-engine agreement: the LAMMPS engine against the independent NumPy reference (``hlpm verify``).

Two runs agree when their final specimen displacements differ by at most
:data:`DISPLACEMENT_LIMIT` of the largest displacement and the same bonds broke.  The comparison
works on two :class:`~hlpm_lammps.engines.base.Result` objects (:func:`compare_results`) or on two
finished run directories (:func:`compare_rundirs`), so tests and ``hlpm verify`` share it.
"""

import json
from pathlib import Path

import h5py
import numpy as np

# max |u_a - u_b| / max |u_a| over the specimen's final displacements (the engines agree to
# round-off; a real difference, a changed force or a different break, is orders of magnitude above)
DISPLACEMENT_LIMIT = 1e-8
# max |f_a - f_b| / max |f_a| over the forces at step 0 (loads applied, constraints zeroed)
FORCE_LIMIT = 1e-9


def displacement_diff_rel(x0, x_a, x_b):
    """max |u_b - u_a| / max |u_a| with u = x - x0 (absolute, in m, when nothing moved)."""
    u_a, u_b = np.asarray(x_a) - x0, np.asarray(x_b) - x0
    return float(np.max(np.abs(u_a - u_b))) / (float(np.max(np.abs(u_a))) or 1.0)


def force_diff_rel(f_a, f_b):
    """max |f_b - f_a| / max |f_a| (absolute, in N, when every force is zero)."""
    scale = float(np.max(np.abs(f_a)))
    return float(np.max(np.abs(np.asarray(f_b) - f_a))) / (scale or 1.0)


def _pairs(bonds):
    return set(map(tuple, np.asarray(bonds).reshape(-1, 2).tolist()))


def _verdict(du, same_sets, counts, metrics):
    out = {
        "displacement_diff_rel": du,
        "displacement_ok": du <= DISPLACEMENT_LIMIT,
        "bonds_broken": counts,
        "broken_sets_identical": same_sets,
        "metrics": metrics,
    }
    out["ok"] = bool(out["displacement_ok"] and out["broken_sets_identical"])
    return out


def compare_results(x0, results, summaries):
    """Agreement of two runs of one model from their Results.

    x0: (n, 3) initial specimen positions (m); results, summaries: {label: Result}, {label:
    summary dict} for the same two labels, the first the baseline (``hlpm verify``: reference,
    then lammps).  The broken-bond sets agree when the same bonds are intact at the end."""
    (a, r_a), (b, r_b) = results.items()
    return _verdict(
        displacement_diff_rel(x0, r_a.positions, r_b.positions),
        _pairs(r_a.bonds) == _pairs(r_b.bonds),
        {k: summaries[k]["bonds_broken"] for k in (a, b)},
        {k: summaries[k]["metrics"] for k in (a, b)},
    )


def _rundir_state(rundir):
    """(initial specimen positions, final specimen positions, broken pairs, summary) of a run directory."""
    from .analysis.bonds import broken_bond_log
    from .io.dump import first_frame

    rundir = Path(rundir)
    n = json.loads((rundir / "model.json").read_text())["n_particles"]
    _, _, first = first_frame(rundir / "dump.lammpstrj")
    x0 = np.column_stack([first["x"], first["y"], first["z"]])[:n]
    with h5py.File(rundir / "results.h5") as h5:
        x = h5["final/x_m"][:n]
    broken = {(int(i), int(j)) for _, i, j in broken_bond_log(rundir).tolist()}
    return x0, x, broken, json.loads((rundir / "summary.json").read_text())


def compare_rundirs(dirs):
    """Agreement of two finished run directories of one case: {label: run directory} (the first the
    baseline).  Final positions from results.h5 (final/x_m), the initial ones from the first dump
    frame, the broken bonds from the run's break record (bonds.dump or broken_bonds.dat: on
    LAMMPS complete when n_steps is a multiple of outputs.dump_every)."""
    (a, d_a), (b, d_b) = dirs.items()
    x0, x_a, br_a, s_a = _rundir_state(d_a)
    _, x_b, br_b, s_b = _rundir_state(d_b)
    return _verdict(
        displacement_diff_rel(x0, x_a, x_b),
        br_a == br_b,
        {a: s_a["bonds_broken"], b: s_b["bonds_broken"]},
        {a: s_a["metrics"], b: s_b["metrics"]},
    )


def compare(case, base, progress=False):
    """Run both engines on the case into base/reference and base/lammps; returns a dict of
    agreement figures and pass flags (displacement_diff_rel, displacement_ok, bonds_broken,
    broken_sets_identical, metrics, ok)."""
    from .model import build_model
    from .runner import run_case

    summaries, results = {}, {}
    for engine in ("reference", "lammps"):
        summaries[engine], results[engine] = run_case(case, engine=engine, outdir=Path(base) / engine, progress=progress)
    return compare_results(build_model(case).positions, results, summaries)


def report_lines(out):
    """The two human-readable lines ``hlpm verify`` prints to stderr."""
    return [
        f"max |u_ref - u_lammps| / max |u| = {out['displacement_diff_rel']:.3e} (limit {DISPLACEMENT_LIMIT:g})",
        f"bonds broken: reference {out['bonds_broken']['reference']}, lammps {out['bonds_broken']['lammps']}; "
        f"identical sets: {out['broken_sets_identical']}",
    ]
