"""Independent NumPy reference integrator of the HLPM model (never imports LAMMPS).

Velocity Verlet in the order LAMMPS' ``fix nve`` uses:

    v += (dt/2) f / m;  x += dt v;   [bond-break check];   f = F(x);   v += (dt/2) f / m

Forces: harmonic bonds F = -k (r - r0) along the bond (LAMMPS ``bond_style harmonic`` with
K = k/2), then tractions are added and constrained components zeroed (``fix addforce`` then
``fix setforce``).  Breaking follows ``fix bond/break`` (post_integrate): a bond of type t is a
candidate when r^2 > r_break^2; each particle picks its candidate with the largest r^2 (ties: the
lowest bond index, which is LAMMPS' serial bond-list order); a bond breaks only when both of its
particles picked it, so a particle loses at most one bond of each type per check.  Under MPI
LAMMPS' tie order can differ; exact ties need a symmetric lattice under a symmetric load.
"""

import time
from pathlib import Path

import numpy as np

from .base import Result
from ..forces import ForceField
from ..io.dump import write_dump_frame, write_series
from ..io.deck import load_columns, series_columns
from ..io.lammps_data import write_data

from tqdm import tqdm


def _load_arrays(model):
    """External forces (n, 3) N, constrained-component mask (n, 3), initial velocities (n, 3) m/s.

    With an impactor, n includes it as the last particle (gravity M g, its launch velocity)."""
    n = model.n_particles + len(model.rigid)
    v = np.zeros((n, 3))
    fext = np.zeros((n, 3))
    fixed = np.zeros((n, 3), bool)
    for load in model.loads:
        if load.kind == "traction":
            fext[load.index] += load.force
        elif load.kind in ("fixed", "velocity"):
            for a, ax in enumerate("xyz"):
                if ax in load.dofs:
                    v[load.index, a] = load.velocity[a]
                    fixed[load.index, a] = True
        elif load.kind == "initial_velocity":
            v[load.index] = load.velocity
    p = model.n_particles
    if model.impactor is not None:
        fext[p] += model.impactor.mass * model.impactor.gravity
        v[p] = model.impactor.velocity
        p += 1
    fixed[p:] = True  # supports
    return fext, fixed, v


def _masses(model):
    return np.concatenate([np.full(model.n_particles, model.mass), [r.mass for r in model.rigid]])


def initial_forces(model, workdir=None):
    """Forces (n, 3) N on every particle at the model's positions, loads applied, as at step 0
    (workdir: unused, the reference engine writes nothing for it)."""
    fext, fixed, v = _load_arrays(model)
    f, _ = ForceField(model).compute(model.all_positions, v)
    f += fext
    f[fixed] = 0.0
    return f


def run(model, outdir, *, progress=True):
    """Integrate the model; writes data.lmp, series.dat, dump.lammpstrj, broken_bonds.dat into outdir."""
    outdir = Path(outdir)
    case = model.case
    dt = model.dt
    x = model.all_positions
    n = len(x)
    mass = _masses(model)
    fext, fixed, v = _load_arrays(model)
    imp = model.impactor
    field = ForceField(model)
    breaking = case.interaction.breaking
    every_break = case.interaction.break_every
    nb0 = np.append(model.nbond0(), np.zeros(n - model.n_particles, np.int64))
    axes = 3 if model.dimension == 3 else 2
    pidx = np.array([p.index for p in model.probes], int)
    ppos = np.array([p.position for p in model.probes]).reshape(-1, 3)
    col_loads = load_columns(model)
    dtf = 0.5 * dt
    dtfm = (dtf / mass)[:, None]
    series_every, dump_every = case.outputs.series_every, case.outputs.dump_every
    rows, broken_log = [], []
    n_broken = n_crushed = 0
    crushing = breaking and model.compressive_failure
    outdir.mkdir(parents=True, exist_ok=True)
    write_data(model, outdir / "data.lmp")  # topology for MDAnalysis / OVITO
    dump = open(outdir / "dump.lammpstrj", "w")
    bounds = "ss ss pp" if model.dimension == 2 else "ss ss ss"

    def forces(x, v):
        f, pe = field.compute(x, v)
        f += fext
        sums = {}
        for i, load in enumerate(model.loads):
            if load.kind == "traction":
                sums[f"f_load{i}"] = -float(np.sum(x[load.index] * load.force))
            elif load.kind == "velocity" and np.any(load.velocity != 0):
                s = f[load.index].sum(axis=0)
                for a in range(3):
                    sums[f"f_load{i}[{a + 1}]"] = float(s[a])
        f[fixed] = 0.0
        return f, pe, sums

    def record(step, f, pe, sums):
        """One row of series.dat: the columns of deck.series_columns, then the released energy."""
        ke = 0.5 * float(np.sum(mass[:, None] * v * v))
        row = [step, step * dt, ke, pe, n_broken] + [sums[c] for c in col_loads]
        for p in range(len(pidx)):
            row += list(x[pidx[p], :axes] - ppos[p, :axes]) + list(v[pidx[p], :axes])
        if imp is not None:
            q = model.n_particles
            for a in range(axes):
                row += [x[q, a] - imp.position[a], v[q, a], f[q, a]]
            row.append(-float(x[q] @ (imp.mass * imp.gravity)))
        if crushing:
            row.append(n_crushed)
        if model.driver_checks:
            row.append(field.released_driver)
        rows.append(row + [field.released])

    def write_frame(step):
        nb = np.bincount(field.bonds.pairs.ravel(), minlength=n)
        fd = np.where(nb0 > 0, 1.0 - nb / np.maximum(nb0, 1), 0.0)
        lo, hi = x.min(axis=0), x.max(axis=0)
        box = np.column_stack([lo, hi])
        if model.dimension == 2:
            box[2] = (-0.5 * case.lattice.r0, 0.5 * case.lattice.r0)
        types = np.ones(n)
        types[model.n_particles:] = 2 + np.arange(n - model.n_particles)
        cols = {"id": np.arange(1, n + 1), "type": types, "x": x[:, 0], "y": x[:, 1], "z": x[:, 2],
                "vx": v[:, 0], "vy": v[:, 1], "vz": v[:, 2], "v_fd": fd}
        write_dump_frame(dump, step, box, cols, bounds)

    t0 = time.perf_counter()
    f, pe, sums = forces(x, v)
    record(0, f, pe, sums)
    write_frame(0)
    bar = tqdm(total=model.n_steps, desc=f"reference {case.name}", unit="step", disable=not progress, mininterval=1.0)
    for step in range(1, model.n_steps + 1):
        v += dtfm * f
        x += dt * v
        if breaking and step % every_break == 0:
            br = field.break_bonds(x)
            if len(br):
                n_broken += len(br)
                broken_log.append(np.column_stack([np.full(len(br), step), br + 1]))
        f, pe, sums = forces(x, v)
        v += dtfm * f
        if step % series_every == 0:
            record(step, f, pe, sums)
        if step % dump_every == 0:
            write_frame(step)
        if model.driver_checks and step % every_break == 0 and step != model.n_steps:  # as the driver's checks
            changed = 0
            if crushing:
                br = field.crush_bonds(x)
                if len(br):
                    n_broken += len(br)
                    n_crushed += len(br)
                    broken_log.append(np.column_stack([np.full(len(br), step), br + 1]))
                    changed += len(br)
            if model.angle_limits is not None:
                changed += field.clip_angles(x, model.angle_limits)
            if changed:
                f, pe, sums = forces(x, v)  # as LAMMPS' set-up of the next run recomputes them
        if step % 1000 == 0:
            bar.update(1000)
    wall = time.perf_counter() - t0
    bar.update(model.n_steps - bar.n)
    bar.close()
    dump.close()
    write_series(outdir / "series.dat", ["TimeStep"] + series_columns(model) + ["released"], rows)
    log = np.concatenate(broken_log) if broken_log else np.zeros((0, 3), np.int64)
    with open(outdir / "broken_bonds.dat", "w") as fh:
        fh.write("# step id1 id2 (bond broken at this step; ids 1-based)\n")
        for s, a, b in log.tolist():
            fh.write(f"{s} {a} {b}\n")
    q = model.n_particles
    rigid = {"impactor_position": x[q].copy(), "impactor_velocity": v[q].copy()} if imp is not None else {}
    return Result("reference", x[:q], v[:q], field.bonds.pairs.copy(), field.angles.triplets.copy(), wall,
                  n * model.n_steps / max(wall, 1e-12), **rigid)


class ReferenceEngine:
    """The :class:`~hlpm_lammps.engines.base.Engine` of the NumPy reference integrator."""

    name = "reference"

    def run(self, model, outdir, *, progress=True):
        return run(model, outdir, progress=progress)

    def initial_forces(self, model, workdir=None):
        return initial_forces(model, workdir)


ENGINE = ReferenceEngine()
