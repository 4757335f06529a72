"""Do the microwave case's cracks still follow the lattice once it is disordered? (docs/cases.md)

cases/microwave_pyrite_calcite.toml (one pyrite grain, r = 1.5 mm, in a 10 mm calcite square) is
run on the perfect lattice and jittered (lattice.jitter 0.1 and 0.2: the sites move by up to that
fraction of r0, each bond resting at its own length), each at lattice orientations 0 and 15
degrees (seed 1, chosen once). The cracks measured are the broken bonds outside the grain
(distance from its centre > r + 3 r0). Each break's local crack direction theta is the principal
axis of the breaks within 3 r0 of it (their midpoints, at the start positions). The triangular
lattice's bonds run at 0, 60 and 120 degrees to its rows, so cracks locked to the lattice make
theta (mod 180) three-fold ordered:

    S = |mean(exp(6 i theta))|,   theta_6 = arg(mean(exp(6 i theta))) / 6 (mod 60 degrees)

S is 1 when every crack runs along a lattice direction and ~1/sqrt(N) when the directions are
spread uniformly; theta_6 is where the pattern points, and a pattern the lattice sets turns with
it (theta_6 = orientation mod 60). A fracture-density picture of each run goes to --pictures.

    python benchmarks/microwave_disorder.py --pictures FOLDER   # 6 runs, two at a time (~5 min)

It ends with one JSON line: S, theta_6 and the breaks measured of each run.
"""

import argparse
import json
import math
import shutil
import subprocess
import tomllib
from pathlib import Path

import numpy as np

from studies import BIN, study_folder, two_at_a_time

CASE = Path(__file__).resolve().parents[1] / "cases" / "microwave_pyrite_calcite.toml"
JITTERS = (0.0, 0.1, 0.2)
ORIENTATIONS = (0.0, 15.0)
SEED = 1


def lattice_order(rundir):
    """(S, theta_6 in degrees [0, 60), breaks measured) of a run's broken bonds outside its grain."""
    from scipy.spatial import cKDTree

    from hlpm_lammps.analysis.bonds import broken_bond_log
    from hlpm_lammps.io.dump import first_frame

    case = tomllib.loads((rundir / "case.toml").read_text())
    cx, cy, radius = case["phases"][0]["circles"][0]
    r0 = case["lattice"]["r0"]
    cols = first_frame(rundir / "dump.lammpstrj", ("x", "y"))[2]
    x0 = np.column_stack([cols["x"], cols["y"]])
    log = broken_bond_log(rundir)
    mid = 0.5 * (x0[log[:, 1] - 1] + x0[log[:, 2] - 1])
    mid = mid[np.hypot(mid[:, 0] - cx, mid[:, 1] - cy) > radius + 3 * r0]
    if len(mid) < 2:
        return 0.0, 0.0, len(mid)
    pairs = cKDTree(mid).query_pairs(3 * r0, output_type="ndarray")
    d = mid[pairs[:, 1]] - mid[pairs[:, 0]]
    cov = np.zeros((len(mid), 3))  # each break's sums of dx dx, dy dy, dx dy over its neighbours
    for end in (0, 1):
        np.add.at(cov, pairs[:, end], np.column_stack([d[:, 0] ** 2, d[:, 1] ** 2, d[:, 0] * d[:, 1]]))
    theta = 0.5 * np.arctan2(2 * cov[:, 2], cov[:, 0] - cov[:, 1])  # the principal axis, mod 180
    z = np.mean(np.exp(6j * theta))
    return float(abs(z)), float(np.degrees(np.angle(z)) / 6.0 % 60.0), len(mid)


def run(jitter, orientation, root, pictures, reuse=False):
    name = f"jitter_{jitter:g}_turn_{orientation:g}"
    out = root / name
    sets = [f"lattice.jitter={jitter}", f"lattice.orientation={orientation}", f"protocol.seed={SEED}", "outputs.images=true"]
    cmd = [str(BIN / "hlpm"), "run", str(CASE), "--out", str(out), "--quiet"] + [a for s in sets for a in ("--set", s)]
    if not (reuse and (out / "summary.json").exists()):
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError(f"{name}: hlpm run failed: {p.stderr[-1500:]}")
    order, angle, n = lattice_order(out)
    summary = json.loads((out / "summary.json").read_text())
    if pictures:
        for png in out.glob("fracture_density.png"):
            shutil.copy(png, Path(pictures) / f"microwave_{name}.png")
    return {"jitter": jitter, "orientation_deg": orientation, "S": order, "theta6_deg": angle, "breaks_measured": n,
            "bonds_broken": summary["bonds_broken"], "health_ok": summary["health"]["ok"], "wall_s": summary["wall_s"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="keep the run folders here (default: a temporary folder)")
    ap.add_argument("--pictures", help="copy each run's fracture-density picture into this folder")
    ap.add_argument("--reuse", action="store_true", help="measure the runs already complete in --out again, run the rest")
    args = ap.parse_args()
    if args.pictures:
        Path(args.pictures).mkdir(parents=True, exist_ok=True)
    with study_folder(args.out, "microwave_disorder_") as root:
        rows = two_at_a_time(lambda j, o: run(j, o, root, args.pictures, args.reuse),
                             [(j, o) for j in JITTERS for o in ORIENTATIONS])
    print("| jitter | orientation | bonds broken | breaks measured | S | theta_6 deg | healthy |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['jitter']:g} | {r['orientation_deg']:g} | {r['bonds_broken']} | {r['breaks_measured']} | "
              f"{r['S']:.3f} | {r['theta6_deg']:.1f} | {r['health_ok']} |")
    print(f"(directions spread uniformly: S ~ 1/sqrt(N) = {1 / math.sqrt(max(1, min(r['breaks_measured'] for r in rows))):.3f})")
    print(json.dumps({"rows": rows}))


if __name__ == "__main__":
    main()
