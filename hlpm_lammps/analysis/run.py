"""Analysis of a run directory: results.h5 and summary.json from the files any engine leaves.

Works the same on a run made by ``lmp -in in.lmp`` outside Python (``hlpm analyse DIR``).

Energy bookkeeping: E(t) = KE + PE + R(t) - W(t).  R is the energy the broken bonds (and the
angles removed with them) held when they broke: the reference engine reports it exactly (its
``released`` column); LAMMPS' fix bond/break deletes it from PE without reporting it, so for a
LAMMPS run R is estimated as the energy a bond holds at r_break, type by type (model.json
break_energy_J: k/2 (r_break - r0)^2, a table's U(r_break) - U(r0), a quartic's U0), per broken
bond.  Velocity Verlet applies a breaking bond's force for the first half of the step at whose
end it is removed, so the energy a break takes from KE + PE is about the bond's energy half a
step before the removal; a bond that breaks at its first check crossed r_break somewhere in that
step, and its energy at r_break is that figure on average (on the punch-shear test plate the
balance closes to 4e-6, where the bond energy at the removal, the reference's count, is 1e-3
off: the O(dt) error of test_energy).  Bonds held past their threshold (fix bond/break breaks
one bond per atom per check) hold more than counted, and the angles removed with a bond are not
counted.  W is the work of the loads: tractions through the
``fix addforce`` energy (-sum x.F, relative to its initial value), prescribed velocities through
the constraint force (minus the internal force on the group, whose sum ``fix setforce`` reports)
times the velocity, integrated by the trapezoid rule over series samples.  relative_drift is
(E_final - E_initial) / max over the run of (KE + PE).
"""

import json
import math
import tomllib
from pathlib import Path

import h5py
import numpy as np

from .. import __version__
from ..io.dump import first_frame, last_frame, read_series
from ..rundir import atomic_write_json
from . import waves


def external_work(series, info):
    w = np.zeros_like(series["v_t"])
    if info.get("impactor"):
        e = series["f_impg"]  # gravity on the impactor, fix addforce energy -x.F
        w += -(e - e[0])
    for i, load in enumerate(info["loads"]):
        if load["kind"] == "traction":
            e = series[f"f_load{i}"]
            w += -(e - e[0])
        elif load["kind"] == "velocity" and any(load["velocity_m_s"]):
            vel = np.asarray(load["velocity_m_s"])
            power = -sum(series[f"f_load{i}[{a + 1}]"] * vel[a] for a in range(3))
            t = series["v_t"]
            w += np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    return w


def broken_bond_log(rundir):
    """(k, 3) int array: step, id1, id2 with id1 < id2.

    reference engine: the exact step of each break (broken_bonds.dat).  LAMMPS: the first
    dump step at which the bond is missing from bonds.dump (resolution: outputs.dump_every).
    """
    ref = rundir / "broken_bonds.dat"
    if ref.exists():
        rows = [ln.split() for ln in ref.read_text().splitlines() if ln and not ln.startswith("#")]
        arr = np.array(rows, np.int64).reshape(-1, 3)
        arr[:, 1:] = np.sort(arr[:, 1:], axis=1)
        return arr
    path = rundir / "bonds.dump"
    if not path.exists():
        return np.zeros((0, 3), np.int64)
    log, prev = [], None
    with open(path) as fh:
        lines = fh.read().split("ITEM: TIMESTEP\n")[1:]
    for block in lines:
        parts = block.split("\n")
        step = int(parts[0])
        n = int(parts[2])
        rows = np.array([ln.split() for ln in parts[8 : 8 + n]], np.int64).reshape(-1, 2)
        rows = np.sort(rows, axis=1)
        cur = set(map(tuple, rows.tolist()))
        if prev is not None:
            for a, b in sorted(prev - cur):
                log.append((step, a, b))
        prev = cur
    return np.array(log, np.int64).reshape(-1, 3)


def broken_by_type(rundir, n_types):
    """Bonds of each type (0-based) broken by the end of a LAMMPS run: the broken pairs of
    broken_bond_log looked up in data.lmp's Bonds section."""
    text = (rundir / "data.lmp").read_text()
    block = text.split("\nBonds\n", 1)[1].strip().split("\n\n", 1)[0]
    bonds = np.array(block.split(), np.int64).reshape(-1, 4)  # id type a b
    pairs = np.sort(bonds[:, 2:], axis=1)
    base = int(pairs.max()) + 1
    key = pairs[:, 0] * base + pairs[:, 1]
    order = np.argsort(key)
    log = broken_bond_log(rundir)
    at = order[np.searchsorted(key[order], log[:, 1] * base + log[:, 2])]
    return np.bincount(bonds[at, 1] - 1, minlength=n_types)


def _break_energy_per_bond(rundir, info):
    """(J per broken bond, how) for LAMMPS' fix bond/break breaks, counted at r_break: each type's
    energy there (model.json break_energy_J), weighted by the types of the bonds broken by the end
    (exact at the end; the mix is taken as constant in between)."""
    how = "estimated: each type's energy at r_break per broken bond"
    energies = info.get("break_energy_J")
    if energies is None:  # a run directory from before break_energy_J
        k, rb, r0 = info["k_N_per_m"][0], info["r_break_m"][0], info["r0_m"]
        return (0.5 * k * (rb - r0) ** 2 if rb is not None else 0.0), "estimated: k/2 (r_break - r0)^2 per broken bond"
    e = np.array([0.0 if x is None else x for x in energies])
    if len(e) == 1 or np.ptp(e) <= 1e-12 * np.max(np.abs(e)):
        return float(e[0]), how
    n = broken_by_type(rundir, len(e))
    return (float(n @ e / n.sum()) if n.sum() else float(e[0])), how + " (the types' mix of the bonds broken by the end)"


def analyse(rundir, engine=None, wall_s=None):
    """Write results.h5 and summary.json for a finished run; returns the summary dict."""
    rundir = Path(rundir)
    info = json.loads((rundir / "model.json").read_text())
    with open(rundir / "case.toml", "rb") as fh:
        case = tomllib.load(fh)
    meta = {}
    if (rundir / "engine.json").exists():
        meta = json.loads((rundir / "engine.json").read_text())
    engine = engine or meta.get("engine", "lammps")
    if engine == "lammps" and info.get("deck_length_per_m", 1.0) != 1.0:
        # a deck in rescaled lengths run by plain lmp -in (the driver converts its own runs)
        from ..io.dump import outputs_to_si

        outputs_to_si(rundir, info["deck_length_per_m"], info["series_length_powers"])
    if wall_s is None:
        wall_s = meta.get("wall_s")
    if wall_s is None:
        from ..engines.lammps import wall_from_log

        wall_s = wall_from_log(rundir / "log.lammps")
    series = read_series(rundir / "series.dat")
    t = series["v_t"]
    ke, pe = series["c_ekin"], series["c_epot"]
    work = external_work(series, info)
    broken_col = info["series_columns"][3]  # deck.broken_column
    if "released" in series:
        released, how = series["released"], "exact (reference engine)"
    else:
        per_bond, how = _break_energy_per_bond(rundir, info)
        released = series[broken_col] * per_bond
        if "v_edriver" in series:  # what the driver's checks removed, counted exactly by the driver
            released = released + series["v_edriver"]
            if "v_ncomp" in series:
                released = released - series["v_ncomp"] * per_bond
            how += "; exact for the bonds and angles the compression and angle checks removed"
    etot = ke + pe + released - work
    scale = float(np.max(ke + pe)) if len(ke) else 0.0
    log = broken_bond_log(rundir)
    frame = last_frame(rundir / "dump.lammpstrj")

    def initial_positions():
        _, _, first = first_frame(rundir / "dump.lammpstrj")
        return np.column_stack([first["x"], first["y"], first["z"]])

    metrics = {}
    if "wave_speed" in case.get("outputs", {}).get("metrics", []):
        c, t4, t2 = waves.wave_speed(series, info)
        metrics.update(wave_speed_m_s=c, arrival_L4_s=t4, arrival_L2_s=t2)
    if "impact" in case.get("outputs", {}).get("metrics", []):
        from .impact import impact_metrics, impact_plots

        m = impact_metrics(series, info)
        metrics.update(m)
        if case.get("outputs", {}).get("images"):
            impact_plots(rundir, series, info, info["case"], m)
    if "spall" in case.get("outputs", {}).get("metrics", []):
        from .fracture import spall

        out = case["outputs"]
        metrics.update(spall(log, initial_positions(), info, out["spall_body"], out.get("spall_rear", "bottom"), info["dt_s"]))
    if "fracture" in case.get("outputs", {}).get("metrics", []) or case.get("outputs", {}).get("images"):
        from .fracture import crack_growth, fracture_image

        if "fracture" in case["outputs"].get("metrics", []):
            metrics["bonds_broken"] = int(len(log))
            metrics.update(crack_growth(log, initial_positions(), info["dt_s"], case["outputs"].get("dump_every", 100), info["r0_m"]))
        if case["outputs"].get("images") and frame is not None:
            fracture_image(rundir / "fracture_density.png", frame,
                           f"{info['case']}: fracture density at t = {frame[0] * info['dt_s'] * 1e6:.1f} us", info["r0_m"])
    summary = {
        "case": info["case"],
        "engine": engine,
        "n_particles": info["n_particles"],
        "n_bonds": info["n_bonds"],
        "n_angles": info["n_angles"],
        "n_steps": info["n_steps"],
        "dt_s": info["dt_s"],
        "dt_stable_s": info["dt_stable_s"],
        "wall_s": wall_s,
        "bonds_broken": int(series[broken_col][-1]),
        "energy": {
            "initial_J": float(etot[0]),
            "final_J": float(etot[-1]),
            "relative_drift": float((etot[-1] - etot[0]) / scale) if scale > 0 else 0.0,
            "released_by_breaks_J": float(released[-1]),
            "released_method": how,
            "work_of_loads_J": float(work[-1]),
            "definition": "KE + PE + energy released by breaks - work of the loads; drift relative to max(KE + PE)",
        },
        "metrics": {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in metrics.items()},
    }
    tmp = rundir / "results.h5.tmp"
    with h5py.File(tmp, "w") as h5:
        h5.attrs["units"] = "SI: m, kg, s, N, J, m/s"
        h5.attrs["hlpm_lammps_version"] = __version__
        h5.attrs["engine"] = engine
        h5.attrs["case"] = info["case"]
        g = h5.create_group("series")
        g["step"] = np.rint(series["TimeStep"]).astype(np.int64)
        g["time_s"] = t
        g["kinetic_J"] = ke
        g["potential_J"] = pe
        g["work_of_loads_J"] = work
        g["bonds_broken"] = series[broken_col]
        g["released_by_breaks_J"] = released
        pg = h5.create_group("probes")
        for p in info["probes"]:
            q = pg.create_group(p["name"])
            q.attrs["id"] = p["id"]
            q.attrs["position_m"] = p["position_m"]
            for key, col in p["columns"].items():
                q[key + ("_m" if key.startswith("u") else "_m_s")] = series[col]
        if info.get("impactor"):
            from .impact import impactor_vector, reaction_force

            ig = h5.create_group("impactor")
            ig["reaction_force_N"] = reaction_force(series, info)
            axes = "xyz"[: info["dimension"]]
            ig["displacement_m"] = impactor_vector(series, "u", info)
            ig["velocity_m_s"] = impactor_vector(series, "v", info)
            probe = next((p for p in info["probes"] if p["name"] == "specimen_deflection"), None)
            if probe is not None:  # run folders written before the probe existed have none
                from .impact import down

                u = np.column_stack([series[probe["columns"]["u" + ax]] for ax in axes])
                ig["specimen_deflection_m"] = u @ down(info)
                ig["specimen_deflection_m"].attrs["particle_id"] = probe["id"]
        h5["broken_bonds"] = log
        h5["broken_bonds"].attrs["columns"] = "step id1 id2"
        if frame is not None:
            step, _, cols = frame
            f = h5.create_group("final")
            f.attrs["step"] = step
            f["id"] = cols["id"].astype(np.int64)
            f["x_m"] = np.column_stack([cols["x"], cols["y"], cols["z"]])
            f["v_m_s"] = np.column_stack([cols["vx"], cols["vy"], cols["vz"]])
            f["fracture_density"] = cols["v_fd"]
    tmp.replace(rundir / "results.h5")
    atomic_write_json(rundir / "summary.json", summary)
    return summary
