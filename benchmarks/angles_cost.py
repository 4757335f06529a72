"""Cost of three-body terms: raw ``lmp -in`` throughput of an alpha-beta (angle_style harmonic) and
an alpha-cross (angle_style cross) breaking lattice of ~1e5 particles against the alpha lattice
of the same size (same deck otherwise).

Usage: python benchmarks/angles_cost.py [--steps N]     Last line: one JSON object.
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
from hlpm_lammps.engines.lammps import write_deck
from hlpm_lammps.io.lammps_data import write_data

BIN = Path(sys.executable).parent
DY = math.sqrt(3) / 2 * 1e-3


def deck(work, law, nu, n_steps):
    path = resources.files("hlpm_lammps.cases").joinpath("wave_2d_dynamic.toml")
    c = load_case(str(path), [
        f"geometry.bodies.0.size=[0.5, {199 * DY * 1.00001}]", f"interaction.law='{law}'", f"material.nu={nu}",
        f"protocol.n_steps={n_steps}", f"outputs.dump_every={n_steps}", "outputs.series_every=100",
        "outputs.thermo_every=1000", "loads.0.stress=20.0e6",
    ])
    m = build_model(c)
    d = work / law
    d.mkdir()
    write_data(m, d / "data.lmp")
    write_deck(m, d)
    return m, d


def timed(d):
    t = time.perf_counter()
    subprocess.run([str(BIN / "lmp"), "-in", "in.lmp", "-log", "log.raw", "-screen", "none"], cwd=d, check=True)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=4000)
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="hlpm-angles-"))
    out = {}
    for law, nu in (("alpha", 1 / 3), ("alpha_beta", 0.21), ("alpha_cross", 0.443)):
        m, d = deck(work, law, nu, args.steps)
        t = timed(d)
        out[law] = {"particles": m.n_particles, "bonds": m.n_bonds, "angles": m.n_angles, "wall_s": t,
                    "atom_steps_per_s": m.n_particles * args.steps / t}
        print(f"{law}: {m.n_particles} particles, {m.n_angles} angles, {t:.2f} s", file=sys.stderr)
    for law in ("alpha_beta", "alpha_cross"):
        out[f"{law}_over_alpha_throughput"] = out[law]["atom_steps_per_s"] / out["alpha"]["atom_steps_per_s"]
    print(json.dumps(out))


if __name__ == "__main__":
    main()
