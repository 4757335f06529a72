"""Does a crack that grows slowly dissipate G_c per unit area, at every r0? (docs/physics.md#fracture-energy)

benchmarks/convergence.py's edge-cracked plate breaks suddenly: past its peak the crack runs at
hundreds of m/s and branches, so it cuts more bonds than a straight crack would. Here the crack
grows stably: a double cantilever beam (DCB) of the same epoxy (E 3.26 GPa, nu 1/3, rho 1100
kg/m^3, sigma_ts 62.86 MPa, G_c 1000 J/m^2, alpha law, plane stress, 1 mm thick), 60 x 20 mm, a
sharp pre-crack along mid-height from the left edge to a0 = 15 mm, the arms' ends (the particles
within 1 mm of the left edge, above and below the crack) pulled apart at V = 1 m/s each. Under
a held opening, G falls as the crack grows (beam theory: G = 9 E I delta^2 / (4 t a^4), delta the
opening), so the crack advances only as fast as the arms open it: about 2 V a / delta, some
20-40 m/s, far below c_R (~900 m/s).
Why it is quasi-static: the arm's first bending period (a cantilever a0 long, 10 mm deep) is
~80 us, and the crack starts ~0.4 ms into the pull; the step's own vibration, V / omega ~ 13 um,
is ~2 % of the opening then.

Each r0 (0.4, 0.2 and 0.1 mm) runs in each failure mode (strength, brittle, softening), two at
a time; per run: the peak load (an arm's internal force, |f_load0[2]|, averaged over an arm's
bending period), the crack's length along its track, the energy the breaks released and the
softening dissipated, and G_meas = (released + dissipated) / (crack length x thickness).

    python benchmarks/dcb.py --quick    # r0 = 0.4 and 0.2 mm (about 8 minutes here)
    python benchmarks/dcb.py            # and 0.1 mm (about 40 minutes)

It ends with one JSON line: peak_spread_<mode> and G_ratio_<mode> (G_meas / G_c, the one furthest
from 1), as convergence.py's, and the rows.
"""

import argparse
import json

import numpy as np

from convergence import DT_SAFETY, E, G_C, MODES, NU, RHO, SIGMA_TS, THICKNESS
from studies import by_mode, run_case, study_folder, two_at_a_time

L, H = 0.06, 0.02  # m
A0 = 0.015  # m, the pre-crack
V = 1.0  # m/s per arm
DURATION = 4.0e-3  # s: an opening of 8 mm, the crack some 30 mm on
ARM_PERIOD = 8.0e-5  # s, the load's averaging window


def case(r0, mode):
    band = 1.0e-3
    return {
        "name": f"dcb_{mode}_r0_{r0 * 1e3:g}mm",
        "description": "benchmarks/dcb.py: double cantilever beam, epoxy, the crack growing stably",
        "material": {"E": E, "nu": NU, "rho": RHO, "sigma_ts": SIGMA_TS, "G_c": G_C},
        "lattice": {"kind": "triangular", "r0": r0, "thickness": THICKNESS, "plane": "stress"},
        "interaction": {"law": "alpha", "failure": mode, "contact": False},
        "geometry": {"bodies": [{"name": "plate", "size": [L, H], "cracks": [[0.0, H / 2, A0, H / 2]]}]},
        "loads": [{"name": "open_top", "kind": "velocity", "where": [-band, band, H / 2 + r0, H + band],
                   "velocity": [0.0, V, 0.0], "dofs": "y"},
                  {"name": "open_bottom", "kind": "velocity", "where": [-band, band, -band, H / 2 - r0],
                   "velocity": [0.0, -V, 0.0], "dofs": "y"}],
        "protocol": {"dt_safety": DT_SAFETY, "duration": DURATION},
        "outputs": {"series_every": 20, "dump_every": 100000, "bond_dump": False, "thermo_every": 100000,
                    "metrics": ["fracture"]},
    }


def measure(out, r0, mode):
    from hlpm_lammps.api import Run

    r = Run.open(out)
    s, info = r.summary, r.model_info
    t, f = np.asarray(r.series["time_s"]), np.abs(np.asarray(r.series["f_load0[2]"]))
    window = max(1, int(round(ARM_PERIOD / (t[1] - t[0]))))
    smooth = np.convolve(f, np.ones(window) / window, mode="valid")
    released = s["energy"]["released_by_breaks_J"]
    dissipated = s["energy"].get("dissipated_by_softening_J", 0.0)
    length = s["metrics"]["crack_length_m"]
    g_meas = (released + dissipated) / (length * THICKNESS) if length else None
    speed = s["metrics"].get("max_crack_tip_speed_m_s")
    return {"mode": mode, "r0_mm": r0 * 1e3, "particles": s["n_particles"], "peak_load_N": float(smooth.max()),
            "peak_time_s": float(t[np.argmax(smooth) + window // 2]), "crack_length_mm": length * 1e3,
            "bonds_broken": s["bonds_broken"], "released_J": released, "dissipated_J": dissipated,
            "G_meas_J_m2": g_meas, "G_ratio": None if g_meas is None else g_meas / G_C,
            "max_tip_speed_m_s": speed, "health_ok": s["health"]["ok"], "wall_s": s["wall_s"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="r0 = 0.4 and 0.2 mm only")
    ap.add_argument("--modes", default=",".join(MODES), help="failure modes, comma-separated (default: all three)")
    ap.add_argument("--out", help="keep the run folders here (default: a temporary folder)")
    ap.add_argument("--reuse", action="store_true", help="keep the runs already complete in --out, run the rest")
    args = ap.parse_args()
    r0s = (0.4e-3, 0.2e-3) if args.quick else (0.4e-3, 0.2e-3, 0.1e-3)
    modes = [m for m in args.modes.split(",") if m]
    with study_folder(args.out, "dcb_") as root:
        rows = two_at_a_time(lambda r0, mode: measure(run_case(case(r0, mode), root, reuse=args.reuse), r0, mode),
                             [(r0, mode) for r0 in sorted(r0s, reverse=True) for mode in modes])
    print("| mode | r0 mm | particles | peak N | at s | crack mm | bonds broken | G_meas J/m^2 | G_meas/G_c | tip speed m/s | healthy | loop s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['mode']} | {r['r0_mm']:g} | {r['particles']} | {r['peak_load_N']:.1f} | {r['peak_time_s']:.3g} | "
              f"{r['crack_length_mm']:.1f} | {r['bonds_broken']} | {r['G_meas_J_m2'] or float('nan'):.0f} | "
              f"{r['G_ratio'] or float('nan'):.3f} | {r['max_tip_speed_m_s'] or float('nan'):.0f} | {r['health_ok']} | "
              f"{r['wall_s']:.0f} |")
    out = {"r0_mm": [r * 1e3 for r in r0s]}
    out.update(by_mode(rows, modes))
    out["rows"] = rows
    print(json.dumps(out))


if __name__ == "__main__":
    main()
