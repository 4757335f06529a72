"""LAMMPS engine: writes in.lmp from the template and drives it through the LAMMPS Python module.

The deck is the same one ``hlpm deck`` writes; the driver executes its set-up part, then the run
in chunks (``run N upto pre no post no`` after the first) with a progress bar, and gathers the
final state sorted by id.  Under ``mpiexec -n N`` every rank runs this; rank 0 alone writes
files (LAMMPS reads data.lmp and the deck on rank 0 and broadcasts them).
"""

import os
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .base import Result
from ..errors import CaseError
from .. import _mpi, checkpoints, interrupts
from ..io.columns import series_length_powers
from ..native import copy_plugin
from ..io.deck import BREAK_LOG, CHECKPOINT, RESUMED_SERIES, check_runnable, render, resume_deck, split_run
from ..laws import TABLE_FILE
from ..units import deck_number
from ..io.dump import outputs_to_si
from ..io.lammps_data import write_data
from ..io import thermal_deck

from tqdm import tqdm

TWIN_SEED = 2718281  # displace_atoms' seed for the perturbed twin (run(perturb=...))


@contextmanager
def _cwd(path):
    old = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


def new_lammps(log=None, screen=False):
    """A LAMMPS instance (MPI_COMM_WORLD when launched under mpiexec)."""
    cls = _mpi.lammps_class()
    args = ["-nocite", "-log", str(log) if log else "none"]
    if not screen:
        args += ["-screen", "none"]
    return cls(cmdargs=args)


def write_deck(model, outdir):
    """in.lmp, hlpm_break.so (the plugin the deck loads) and, for tabulated laws, bonds.table into
    outdir; returns the deck text."""
    text = render(model)
    if model.law.tabulated:
        model.law.write_tables(Path(outdir) / TABLE_FILE, model.name)
    copy_plugin(outdir)
    if model.thermal is not None:
        thermal_deck.write_atoms(model, outdir)
    (Path(outdir) / "in.lmp").write_text(text)
    return text


CHUNK_S = 1.0  # wall seconds a chunk of the run aims at (progress bar, interrupts)
FIRST_CHUNK = 20  # steps of the first chunk, which measures the rate


def _targets(model, n_total, chunks, start=0):
    """The steps at which the driver stops, as a generator (send nothing; it times each chunk):
    ``chunks`` equal pieces when given (benchmarks), else chunks of about CHUNK_S of wall time,
    their length decided on rank 0 and broadcast (every rank must run the same commands); with
    driver checks (compression, angle limits) also after every check step."""
    if chunks:
        yield from (int(t) for t in np.unique(np.linspace(start, n_total, min(chunks, n_total - start) + 1).round())[1:])
        return
    done, steps = start, min(FIRST_CHUNK, n_total - start)
    while done < n_total:
        target = min(n_total, done + steps)
        if model.driver_checks:
            target = min(target, (done // model.break_every + 1) * model.break_every)
        t0 = time.perf_counter()
        yield int(target)
        took = time.perf_counter() - t0
        grow = (target - done) * CHUNK_S / max(took, 1e-6)
        steps = _mpi.bcast(max(1, int(min(grow, 10 * (target - done)))))
        done = target


class _DriverChecks:
    """The compression and angle checks between runs, with their running counts set in the deck's
    variables (v_ncomp, v_edriver)."""

    def __init__(self, lmp, model):
        self.lmp, self.model = lmp, model
        self.n_crushed, self.energy = 0, 0.0

    def restore(self, n_crushed, energy):
        """The counts of a resumed run, as its checkpoint left them."""
        self.n_crushed, self.energy = n_crushed, energy
        self.lmp.command(f"variable ncomp equal {n_crushed}")
        self.lmp.command(f"variable edriver equal {deck_number(energy, 'energy', self.model.units)}")

    def __call__(self, step):
        """Run both checks after ``step``; whether the topology changed (the next run must set
        up again).  Crushed bonds are appended to broken_bonds.dat, as the fix logs its breaks."""
        lmp, model = self.lmp, self.model
        x = model.units.to_si(np.array(lmp.gather_atoms("x", 1, 3), float).reshape(-1, 3), "length")
        k, e1, pairs = _crush(lmp, model, x) if model.compressive_failure else (0, 0.0, ())
        if k and lmp.extract_setting("world_rank") == 0:
            with open(BREAK_LOG, "a") as fh:
                fh.writelines(f"{step} {a} {b}\n" for a, b in sorted(map(sorted, pairs)))
        c, e2 = _clip_angles(lmp, model, x) if model.angle_limits is not None else (0, 0.0)
        if not (k or c):
            return False
        self.n_crushed += k
        self.energy += e1 + e2
        lmp.command(f"variable ncomp equal {self.n_crushed}")
        lmp.command(f"variable edriver equal {deck_number(self.energy, 'energy', model.units)}")
        return True


def _checkpoint(lmp, outdir, step, checks, wall, rank):
    """LAMMPS' restart file of the state after ``step`` and the driver's own state beside it."""
    lmp.command(f"write_restart {CHECKPOINT}.new")
    if rank == 0:
        os.replace(outdir / f"{CHECKPOINT}.new", outdir / CHECKPOINT)
        checkpoints.write(outdir, "lammps", step, wall, n_crushed=checks.n_crushed if checks else 0,
                          driver_energy_J=checks.energy if checks else 0.0)


def _final_state(lmp, model):
    """(x m, v m/s, intact bonds, angles) of every particle, sorted by id, gathered on every rank."""
    n = lmp.get_natoms()
    x = model.units.to_si(np.array(lmp.gather_atoms("x", 1, 3), float).reshape(n, 3), "length")
    v = model.units.to_si(np.array(lmp.gather_atoms("v", 1, 3), float).reshape(n, 3), "velocity")
    tb = _bonds(lmp)
    tb = tb[tb[:, 0] > 0]  # bond_style quartic leaves its broken bonds behind as type 0
    bonds = np.sort(tb[:, 1:] - 1, axis=1)
    bonds = bonds[np.lexsort((bonds[:, 1], bonds[:, 0]))]
    n_angles = int(lmp.extract_global("nangles"))
    angles = _angles(lmp)[:, 1:] - 1 if n_angles else np.zeros((0, 3), np.int64)
    return x, v, bonds, angles


def run(model, outdir, *, progress=True, chunks=None, write_inputs=True, timing=False, perturb=0.0,
        checkpoint_every=0, resume=False):
    """Run the model's deck in outdir; returns the final state.

    chunks: run in this many equal chunks (default: chunks of about CHUNK_S of wall time).
    write_inputs: write data.lmp and in.lmp first (False: they are there already, e.g. from
    ``hlpm deck``; benchmarks time the run alone).  timing: log.lammps gets LAMMPS' timing
    breakdown (Pair, Bond, Neigh, Comm, ...) after every chunk (benchmarks/fracture_phase.py).
    perturb: move every particle at random by up to this many r0 per axis before the run (the
    round-off twin of ``hlpm verify``).  checkpoint_every: write a checkpoint (checkpoint.restart
    and checkpoint.json) at the first chunk end past every multiple of this many steps (0:
    only when interrupted).  resume: continue from outdir's checkpoint (checkpoints.py)."""
    outdir = Path(outdir).resolve()
    start, saved = (0, {}) if not resume else checkpoints.read(outdir, "lammps")
    lmp = new_lammps()
    rank = lmp.extract_setting("world_rank")
    nprocs = lmp.extract_setting("world_size")
    try:
        if rank == 0 and write_inputs and not resume:
            outdir.mkdir(parents=True, exist_ok=True)
            write_data(model, outdir / "data.lmp", model.units)
            text = write_deck(model, outdir)
        else:
            text = render(model)
        if resume:
            text = resume_deck(text, start)
            if rank == 0:
                if model.deck_length != 1.0:
                    raise CaseError("hlpm resume: a deck in rescaled lengths (bond_style quartic) cannot resume yet")
                checkpoints.truncate(outdir, start)
                copy_plugin(outdir)
                (outdir / "in.resume.lmp").write_text(text)
        setup, run_cmd, after = split_run(text)
        n_total = int(run_cmd.split()[1])
        with _cwd(outdir):
            lmp.command("log log.lammps" + (" append" if resume else ""))
            lmp.commands_string(setup)
            if perturb:
                d = deck_number(perturb * model.r0, "length", model.units)
                axes = [d, d if model.dimension >= 2 else 0.0, d if model.dimension == 3 else 0.0]
                lmp.command(f"displace_atoms all random {axes[0]} {axes[1]} {axes[2]} {TWIN_SEED} units box")
            checks = _DriverChecks(lmp, model) if model.driver_checks else None
            if checks and resume:
                checks.restore(saved["n_crushed"], saved["driver_energy_J"])
            bar = tqdm(total=n_total, initial=start, desc=f"lammps {model.name}", unit="step",
                       disable=not progress or rank != 0, mininterval=0.5)
            t0 = time.perf_counter() - saved.get("wall_s", 0.0)
            pre = "yes"
            last_checkpoint = start
            for target in _targets(model, n_total, chunks, start):
                lmp.command(f"run {target} upto start 0 stop {n_total} pre {pre} post {'yes' if timing else 'no'}")
                pre = "no"
                # the checks follow every check step but the last (whose outputs are final)
                if checks and target % model.break_every == 0 and target != n_total and checks(int(target)):
                    pre = "yes"  # the topology changed: neighbour, bond and angle lists are rebuilt
                bar.update(int(target) - bar.n)
                stop = _mpi.bcast(interrupts.requested())
                due = checkpoint_every and target // checkpoint_every > last_checkpoint // checkpoint_every
                if (stop or due) and target < n_total:
                    _checkpoint(lmp, outdir, int(target), checks, time.perf_counter() - t0, rank)
                    last_checkpoint = target
                if stop and target < n_total:
                    bar.close()
                    lmp.command("log none")
                    raise interrupts.Interrupted(stop, int(target), n_total, outdir / CHECKPOINT)
            wall = time.perf_counter() - t0
            bar.close()
            lmp.commands_string(after)  # the deck's lines after its run: the last step's frames
            x, v, bonds, angles = _final_state(lmp, model)
            for cmd in ["undump traj"] + (["undump bonds"] if model.breaking else []) + ["unfix series", "log none"]:
                lmp.command(cmd)
    finally:
        lmp.close()
    if rank == 0:
        if resume:
            checkpoints.merge_series(outdir / "series.dat", outdir / RESUMED_SERIES, start)
        outputs_to_si(outdir, model.deck_length, series_length_powers(model))
    q = model.n_particles
    imp = {"impactor_position": x[q].copy(), "impactor_velocity": v[q].copy()} if model.impactor is not None else {}
    return Result("lammps", x[:q], v[:q], bonds, angles, wall, len(x) * n_total / max(wall, 1e-12),
                  mpi_ranks=nprocs, rank=rank, **imp)


def _bonds(lmp):
    """Every bond of the system as (type, id1, id2) rows, on every rank (collective)."""
    nb, b = lmp.gather_bonds()
    return np.ctypeslib.as_array(b)[: 3 * nb].astype(np.int64).reshape(-1, 3) if nb else np.zeros((0, 3), np.int64)


def _angles(lmp):
    """Every angle of the system as (type, id1, centre id, id3) rows, on every rank (collective)."""
    na, a = lmp.gather_angles()
    return np.ctypeslib.as_array(a)[: 4 * na].astype(np.int64).reshape(-1, 4) if na else np.zeros((0, 4), np.int64)


def _delete(lmp, commands, last_special):
    """Run delete_bonds commands, rebuilding the special lists once, with the last of them."""
    for n, (group, cmd) in enumerate(commands):
        tail = " special" if last_special and n == len(commands) - 1 else ""
        lmp.commands_list([f"group hlpm_del id {group}", f"delete_bonds hlpm_del {cmd} remove{tail}", "group hlpm_del delete"])


def _crush(lmp, model, x):
    """The compression check: delete every bond shorter than its type's r_compress, and the angles
    on it, as fix bond/break would (all ranks gather the same bonds and positions and issue the
    same commands).  Returns how many bonds, the energy (J) they and their angles held, and their
    (id1, id2) pairs."""
    tb = _bonds(lmp)
    if not len(tb):
        return 0, 0.0, ()
    rc = np.array([np.nan] + [np.nan if bt.r_compress is None else bt.r_compress for bt in model.bond_types])
    d = x[tb[:, 1] - 1] - x[tb[:, 2] - 1]
    rsq = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]
    hit = np.flatnonzero(rsq < rc[tb[:, 0]] ** 2)
    energy = sum(float(np.sum(model.bond_types[t - 1].energy(np.sqrt(rsq[hit][tb[hit, 0] == t]))))
                 for t in np.unique(tb[hit, 0]))
    if hit.size and model.angle_types:
        # the angles on a crushed bond first (angle types are sectors: one corner per delete_bonds)
        ta = _angles(lmp)
        n = len(x) + 1
        key = lambda p, q: np.minimum(p, q) * n + np.maximum(p, q)  # noqa: E731
        dead = key(tb[hit, 1], tb[hit, 2])
        on = np.isin(key(ta[:, 1], ta[:, 2]), dead) | np.isin(key(ta[:, 2], ta[:, 3]), dead)
        e, _ = _angle_energy(model, x, ta[on])
        energy += float(np.sum(e))
        _delete(lmp, [(f"{i} {j} {k}", f"angle {t}") for t, i, j, k in ta[on].tolist()], last_special=False)
    _delete(lmp, [(f"{i} {j}", f"bond {t}") for t, i, j in tb[hit].tolist()], last_special=True)
    return int(hit.size), energy, tb[hit, 1:].tolist()


def _clip_angles(lmp, model, x):
    """The angle-limit check: delete every angle outside [theta_c, theta_t].  The angle types are
    the first arm's sector, so ``delete_bonds`` on the three particles of a triangle removes one
    corner alone (lattice.angle_sectors).  Returns how many, and the energy (J) they held."""
    ta = _angles(lmp)
    if not len(ta):
        return 0, 0.0
    e, th = _angle_energy(model, x, ta)
    lo, hi = model.angle_limits
    hit = np.flatnonzero((th < lo) | (th > hi))
    _delete(lmp, [(f"{i} {j} {k}", f"angle {t}") for t, i, j, k in ta[hit].tolist()], last_special=False)
    return int(hit.size), float(np.sum(e[hit]))


def _angle_energy(model, x, ta):
    """Energies (J) and angles (rad) of angles (type, id1, centre id, id3), the deck's angle_style
    formulas (every sector type has the same coefficients)."""
    d1 = x[ta[:, 1] - 1] - x[ta[:, 2] - 1]
    d2 = x[ta[:, 3] - 1] - x[ta[:, 2] - 1]
    r1 = np.sqrt(d1[:, 0] * d1[:, 0] + d1[:, 1] * d1[:, 1] + d1[:, 2] * d1[:, 2])
    r2 = np.sqrt(d2[:, 0] * d2[:, 0] + d2[:, 1] * d2[:, 1] + d2[:, 2] * d2[:, 2])
    th = np.arccos(np.clip((d1[:, 0] * d2[:, 0] + d1[:, 1] * d2[:, 1] + d1[:, 2] * d2[:, 2]) / (r1 * r2), -1.0, 1.0))
    at = model.angle_types[0]
    if at.style == "cross":
        return at.kss * (r1 - at.r0) * (r2 - at.r0), th
    return 0.5 * at.beta * (th - at.theta0) ** 2, th


@contextmanager
def _set_up(model, outdir):
    """A LAMMPS instance with the model's deck set up (data.lmp and in.lmp written to outdir)."""
    outdir = Path(outdir).resolve()
    outdir.mkdir(parents=True, exist_ok=True)
    write_data(model, outdir / "data.lmp", model.units)
    setup, _, _ = split_run(write_deck(model, outdir))
    lmp = new_lammps()
    try:
        with _cwd(outdir):
            lmp.commands_string(setup)
            yield lmp
    finally:
        lmp.close()


def initial_forces(model, workdir):
    """Forces (n, 3) N after ``run 0`` of the model's deck (loads applied), sorted by id."""
    with _set_up(model, workdir) as lmp:
        lmp.command("run 0 post no")
        n = lmp.get_natoms()
        return model.units.to_si(np.array(lmp.gather_atoms("f", 1, 3), float).reshape(n, 3), "force")


def bond_local(model, outdir):
    """Per-bond (id1, id2, distance m, force N, energy J) from ``compute bond/local`` after ``run 0``.

    force is LAMMPS' bond force magnitude, > 0 repulsive."""
    from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

    with _set_up(model, outdir) as lmp:
        lmp.command("compute blf all bond/local dist force engpot")
        lmp.command("compute bla all property/local batom1 batom2")
        lmp.command("run 0 post no")
        vals = np.array(lmp.numpy.extract_compute("blf", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY), float)
        ids = np.array(lmp.numpy.extract_compute("bla", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY), float).astype(np.int64)
    ids = np.sort(ids, axis=1)
    order = np.lexsort((ids[:, 1], ids[:, 0]))
    u = model.units
    return ids[order], u.to_si(vals[order, 0], "length"), u.to_si(vals[order, 1], "force"), u.to_si(vals[order, 2], "energy")


def info():
    """LAMMPS version, installed packages and MPI support."""
    lmp = new_lammps()
    try:
        return {
            "lammps_version": lmp.version(),
            "packages": lmp.installed_packages,
            "mpi_support": bool(lmp.has_mpi_support),
            "mpi_ranks": lmp.extract_setting("world_size"),
        }
    finally:
        lmp.close()


class LammpsEngine:
    """The :class:`~hlpm_lammps.engines.base.Engine` that drives LAMMPS through its Python module."""

    name = "lammps"

    def check(self, model):
        check_runnable(model)

    def run(self, model, outdir, *, progress=True, **options):
        return run(model, outdir, progress=progress, **options)

    def initial_forces(self, model, workdir):
        return initial_forces(model, workdir)


ENGINE = LammpsEngine()
