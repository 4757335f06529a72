"""Throughput of the engines on one 2D triangular lattice with breaking enabled.

(a) the deck through the Python driver (hlpm_lammps.engines.lammps), (b) the same deck with plain
``lmp -in in.lmp``, (c) a smaller lattice on the reference engine, (d) model building + data file
for 1e6 particles, (e) the same deck under ``mpiexec -n 2 lmp -in``.  Runs are timed whole (process
or call wall time, start-up included); the step count is chosen so that start-up, measured by a
``run 0`` of the same deck, is under 2 % of the raw time.  Model building is timed separately.

Usage: python benchmarks/throughput.py [--quick]      Last line of output: one JSON object.
"""

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from importlib import resources
from pathlib import Path

from hlpm_lammps import build_model, load_case
from hlpm_lammps.engines import get_engine
from hlpm_lammps.engines.lammps import write_deck
from hlpm_lammps.io.lammps_data import write_data

BIN = Path(sys.executable).parent
TIMEOUT = 3600  # s, per lmp run (minutes at most here); a hung one fails
DY = math.sqrt(3) / 2 * 1e-3


def lattice_case(cols, rows, n_steps, law="alpha", nu=1 / 3, extra=()):
    """A cols x rows triangular plate (r0 = 1 mm) of the wave_2d_dynamic case under a 20 MPa
    traction, breaking on; law and nu of its interaction, extra: more --set overrides (the
    throughput, angles_cost and scaling benchmarks share it)."""
    path = resources.files("hlpm_lammps.cases").joinpath("wave_2d_dynamic.toml")
    return load_case(str(path), [
        f"geometry.bodies.0.size=[{(cols - 1) * 1e-3}, {(rows - 1) * DY * 1.00001}]",
        f"interaction.law='{law}'", f"material.nu={nu}",
        f"protocol.n_steps={n_steps}", f"outputs.dump_every={n_steps}", "outputs.series_every=100",
        "outputs.thermo_every=1000", "interaction.breaking=true",
        # 20 MPa keeps every bond below eps_max (even after reflections), so the work per step is
        # stationary: fix hlpm/break checks every bond every step but finds none to break
        "loads.0.stress=20.0e6", *extra,
    ])


def raw_lmp(deck, ranks=1):
    cmd = [str(BIN / "lmp"), "-in", "in.lmp", "-log", "log.raw", "-screen", "none"]
    if ranks > 1:
        cmd = [str(BIN / "mpiexec"), "-n", str(ranks)] + cmd
    t = time.perf_counter()
    subprocess.run(cmd, cwd=deck, check=True, timeout=TIMEOUT)
    return time.perf_counter() - t


def deck_of(work, name, case):
    """(model, folder work/name holding the case's data.lmp and in.lmp)."""
    model = build_model(case)
    d = work / name
    d.mkdir()
    write_data(model, d / "data.lmp")
    write_deck(model, d)
    return model, d


def make_deck(work, name, cols, rows, n_steps):
    return deck_of(work, name, lattice_case(cols, rows, n_steps))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="one timing of each (a few minutes in all); else best of 3")
    args = ap.parse_args()
    repeat = 1 if args.quick else 3
    cols, rows = 501, 200  # 100,100 particles
    work = Path(tempfile.mkdtemp(prefix="hlpm-bench-"))

    # start-up: the deck with 1 step; per-step cost from a 500-step deck; then enough steps that
    # start-up is under 2 % of the raw run
    _, d1 = make_deck(work, "startup", cols, rows, 1)
    t_startup = min(raw_lmp(d1) for _ in range(2))
    _, d500 = make_deck(work, "probe", cols, rows, 501)
    per_step = (raw_lmp(d500) - t_startup) / 500
    n_steps = int(math.ceil(1.25 * t_startup / 0.02 / per_step / 100) * 100)

    model, deck = make_deck(work, "deck", cols, rows, n_steps)
    n = model.n_particles
    print(f"lattice: {n} particles, {model.n_bonds} bonds, {n_steps} steps, breaking on", file=sys.stderr)
    t_raw = min(raw_lmp(deck) for _ in range(repeat))
    print(f"raw lmp -in: {t_raw:.2f} s (start-up {t_startup:.2f} s = {100 * t_startup / t_raw:.1f} %)", file=sys.stderr)

    def driver():
        t = time.perf_counter()
        get_engine("lammps").run(model, deck, progress=False, write_inputs=False)
        return time.perf_counter() - t

    t_drv = min(driver() for _ in range(repeat))
    print(f"python driver: {t_drv:.2f} s", file=sys.stderr)

    t_mpi = min(raw_lmp(deck, ranks=2) for _ in range(repeat))
    print(f"mpiexec -n 2 lmp -in: {t_mpi:.2f} s", file=sys.stderr)

    small = build_model(lattice_case(200, 100, 500 if args.quick else 2000))
    r = get_engine("reference").run(small, work / "ref", progress=False)
    ref_rate = small.n_particles * small.n_steps / r.wall_s
    print(f"reference: {small.n_particles} particles, {ref_rate:.3g} atom-steps/s", file=sys.stderr)

    t = time.perf_counter()
    big = build_model(lattice_case(1000, 1000, 1))
    t_model = time.perf_counter() - t
    write_data(big, work / "big.lmp")
    t_build = time.perf_counter() - t
    print(f"build {big.n_particles} particles: model {t_model:.2f} s, + data file {t_build:.2f} s", file=sys.stderr)

    broken = int(float((deck / "series.dat").read_text().splitlines()[-1].split()[4]))
    out = {
        "particles": n,
        "n_steps": n_steps,
        "driver_atom_steps_per_s": n * n_steps / t_drv,
        "raw_lmp_atom_steps_per_s": n * n_steps / t_raw,
        "driver_over_raw": t_raw / t_drv,
        "startup_fraction_of_raw": t_startup / t_raw,
        "reference_atom_steps_per_s": ref_rate,
        "reference_particles": small.n_particles,
        "build_1e6_s": t_build,
        "build_1e6_particles": big.n_particles,
        "mpi2_speedup": t_raw / t_mpi,
        "bonds_broken": broken,
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
