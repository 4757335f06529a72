"""Run directories: preparing one, atomic writes, and the files every engine leaves.

Layout (docs/design.md#run-directory; files and columns in docs/outputs.md): case.toml (resolved), model.json (derived quantities the analysis needs),
data.lmp, in.lmp (LAMMPS engine), series.dat, dump.lammpstrj, log.lammps, results.h5,
summary.json.  summary.json is written last and atomically: a run that stops early never leaves
one that looks complete.
"""

import json
import os
import tomllib
from pathlib import Path

import numpy as np

from .case import CaseError, dumps_toml
from .io.columns import probe_columns, series_columns, series_length_powers
from .io.dump import SI_MARKER


def atomic_write_text(path, text):
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def atomic_write_json(path, obj):
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False) + "\n")


def check_outdir(outdir, case):
    """Refuse an output directory that holds another case (or files that are no run).

    The resolved cases are compared as parsed TOML, not as text: a case.toml another version
    wrote (its own layout) still matches the same case."""
    outdir = Path(outdir)
    text = dumps_toml(case.to_dict())
    if outdir.exists() and any(outdir.iterdir()):
        old = outdir / "case.toml"
        if not old.exists():
            raise CaseError(f"--out {outdir}: the folder is not empty and holds no run (no case.toml); choose another")
        try:
            same = tomllib.loads(old.read_text()) == tomllib.loads(text)
        except (tomllib.TOMLDecodeError, UnicodeDecodeError):
            same = False
        if not same:
            raise CaseError(
                f"--out {outdir}: the folder holds a run of a different case or settings; choose another --out or remove it"
            )
    return text


# a previous run's files in a refreshed run directory (the SI marker too: a rescaled deck's
# outputs left unconverted otherwise)
STALE = ("summary.json", "results.h5", "series.dat", "dump.lammpstrj", "bonds.dump", "broken_bonds.dat", "engine.json",
         "data.lmp", "in.lmp", "log.lammps", "bonds.table", SI_MARKER, "fracture_density.png", "load_time.png",
         "load_deflection.png")


def prepare(outdir, model):
    """Create/refresh the run directory: case.toml, model.json; drop stale results.

    The engines write their own inputs (data.lmp, in.lmp)."""
    outdir = Path(outdir)
    text = check_outdir(outdir, model.case)
    outdir.mkdir(parents=True, exist_ok=True)
    for stale in STALE:
        p = outdir / stale
        if p.exists():
            p.unlink()
    atomic_write_text(outdir / "case.toml", text)
    atomic_write_json(outdir / "model.json", model_info(model))
    return outdir


def _probes_info(model):
    cols = {c.name for c in probe_columns(model)}
    axes = "xyz"[: model.dimension]
    probes = []
    for p, probe in enumerate(model.probes):
        columns = {f"u{ax}": f"v_pr{p}u{ax}" for ax in axes} | {f"v{ax}": f"v_pr{p}v{ax}" for ax in axes}
        assert set(columns.values()) <= cols
        probes.append({"name": probe.name, "id": probe.index + 1, "position_m": probe.position.tolist(), "columns": columns})
    return probes


def _wall_info(load, positions):
    wall = load.wall(positions)
    if wall is None:
        return None
    return {"axis": wall[0], "side": wall[1], "position_m": wall[2], "ids": (load.index + 1).tolist()}


def _loads_info(model):
    return [{"name": load.name, "kind": load.kind, "n_particles": int(load.index.size),
             "velocity_m_s": None if load.velocity is None else load.velocity.tolist(),
             "force_per_particle_N": None if load.force is None else load.force[0].tolist(),
             "wall": _wall_info(load, model.positions)}
            for load in model.loads]


def _rigid_info(model):
    """(impactor dict or None, supports list) with their LAMMPS ids."""
    imp = model.impactor
    impactor = None if imp is None else {
        "id": model.n_particles + 1, "mass_kg": imp.mass,
        "position_m": imp.position.tolist(), "velocity_m_s": imp.velocity.tolist(),
        "gravity_m_s2": imp.gravity.tolist(), "contact_k_N_per_m": imp.k,
        "contact_cut_m": imp.r_cut, "shape": imp.shape,
        **({"core_radius_m": imp.core_radius, "core_offset_m": imp.core_offset} if imp.shape == "flat" else {})}
    supports = [{"id": model.n_particles + (imp is not None) + i + 1, "position_m": sp.position.tolist(),
                 "contact_k_N_per_m": sp.k, "contact_cut_m": sp.r_cut} for i, sp in enumerate(model.supports)]
    return impactor, supports


def model_info(model):
    """What the analysis needs besides the case (JSON-ready); docs/outputs.md lists the keys."""
    lo, hi = model.positions.min(axis=0), model.positions.max(axis=0)
    impactor, supports = _rigid_info(model)
    columns = series_columns(model)
    return {
        "case": model.name,
        "dimension": model.dimension,
        "n_particles": model.n_particles,
        "n_bonds": model.n_bonds,
        "n_angles": model.n_angles,
        "n_steps": model.n_steps,
        "dt_s": model.dt,
        "dt_stable_s": model.dt_stable,
        "omega_max_rad_s": model.omega_max,
        "lattice_wave_speed_m_s": model.wave_speed,
        "mass_kg": model.mass,
        "k_N_per_m": [bt.k for bt in model.bond_types],
        "r_break_m": [bt.r_break for bt in model.bond_types],
        "break_energy_J": [bt.break_energy for bt in model.bond_types],
        "r_compress_m": [bt.r_compress for bt in model.bond_types],
        "breaking": model.breaking,
        "bbox_m": [lo.tolist(), hi.tolist()],
        "series_columns": [c.name for c in columns],
        "series_units": {c.name: c.unit for c in columns},
        "impactor": impactor,
        "supports": supports,
        "r0_m": model.r0,
        "deck_length_per_m": model.deck_length,
        "law_info": model.info,  # the law's constants and, for lj and quartic, the strength it implies
        "series_length_powers": series_length_powers(model),
        "bodies": [
            {"name": b, "first_id": int(np.flatnonzero(model.body == i)[0]) + 1,
             "last_id": int(np.flatnonzero(model.body == i)[-1]) + 1}
            for i, b in enumerate(model.bodies)
        ],
        "probes": _probes_info(model),
        "loads": _loads_info(model),
    }
