"""results.h5: the run's series, probes, impactor record, broken bonds and final state (docs/outputs.md).

Every dataset carries a ``units`` attribute: "m", "m/s", "s", "J", "N", or "1" for counts, ids,
indices and fractions; a table of mixed columns (cracks/*, with a ``columns`` attribute) gives one
unit per column, space-separated.  Counts, steps and ids are int64.  final/* holds every particle of the
last dump frame, the rigid ones (impactor, supports) included: final/body tells them apart
(the specimen body's index in model.json's bodies, IMPACTOR_BODY for the impactor, SUPPORT_BODY
for a support) and final/rigid flags them.
"""

import os

import numpy as np
import h5py
from h5py import h5a, h5d, h5s, h5t

from .. import __version__
from ..errors import writing

IMPACTOR_BODY = -1
SUPPORT_BODY = -2


_STR = h5py.string_dtype()  # the attributes' type: variable-length UTF-8, as ds.attrs[key] = "..." writes them
_STR_TYPE = h5t.py_create(_STR, logical=True)


def _put(group, name, data, units, **attrs):
    """Dataset group/name holding data, with its units and attrs.  Written through h5py's
    low-level calls (h5d, h5a): the same dataset and attributes as create_dataset and attrs[...]
    write, at half their cost per object (0.08 against 0.13 ms, most of a small run's analysis)."""
    data = np.ascontiguousarray(data)
    space = h5s.create_simple(data.shape) if data.ndim else h5s.create(h5s.SCALAR)
    dsid = h5d.create(group.id, name.encode(), h5t.py_create(data.dtype, logical=True), space)
    if data.size:
        dsid.write(h5s.ALL, h5s.ALL, data)
    for key, value in {"units": units, **attrs}.items():
        if isinstance(value, str):
            a = h5a.create(dsid, key.encode(), _STR_TYPE, h5s.create(h5s.SCALAR))
            a.write(np.array(value, dtype=_STR))
        else:
            h5py.Dataset(dsid).attrs[key] = value
    return h5py.Dataset(dsid)


def body_index(ids, info):
    """final/body for particle ids (1-based): the specimen body's index in model.json's bodies
    (one body from 1 to n_particles where a run directory lists none), IMPACTOR_BODY, SUPPORT_BODY."""
    n = info["n_particles"]
    bodies = info.get("bodies") or [{"first_id": 1, "last_id": n}]
    body = np.full(len(ids), np.iinfo(np.int64).min, np.int64)
    for b, spec in enumerate(bodies):
        body[(ids >= spec["first_id"]) & (ids <= spec["last_id"])] = b
    if info.get("impactor"):
        body[ids == info["impactor"]["id"]] = IMPACTOR_BODY
    for sp in info.get("supports", []):
        body[ids == sp["id"]] = SUPPORT_BODY
    if np.any(body == np.iinfo(np.int64).min):
        raise ValueError(f"particle ids {ids[body == np.iinfo(np.int64).min][:5].tolist()} belong to no body of model.json")
    return body


def named_series(series, balance, broken_col):
    """results.h5's series/ datasets as {name: (array, SI unit)}, in their order: series.dat's
    columns (series) under plain names, and the energy terms of its Balance (balance)."""
    count = lambda name: np.rint(series[name]).astype(np.int64)  # noqa: E731
    out = {"step": (count("TimeStep"), "1"), "time_s": (series["v_t"], "s"), "kinetic_J": (balance.kinetic, "J"),
           "potential_J": (balance.potential, "J"), "work_of_loads_J": (balance.work, "J"),
           "bonds_broken": (count(broken_col), "1"), "released_by_breaks_J": (balance.released, "J")}
    if "c_Tmax" in series:  # a thermal run
        out.update(heating_time_s=(series["v_theat"], "s"), max_temperature_K=(series["c_Tmax"], "K"),
                   particles_burned=(count("c_nburn"), "1"), relaxation_residual_N=(series["c_fres"], "N"))
    return out


def _series(h5, series, balance, broken_col):
    g = h5.create_group("series")
    for name, (data, units) in named_series(series, balance, broken_col).items():
        _put(g, name, data, units)


def _probes(h5, series, info):
    pg = h5.create_group("probes")
    for p in info["probes"]:
        q = pg.create_group(p["name"])
        q.attrs["id"] = p["id"]
        q.attrs["position_m"] = p["position_m"]
        for key, col in p["columns"].items():
            if key.startswith("u"):
                _put(q, key + "_m", series[col], "m")
            else:
                _put(q, key + "_m_s", series[col], "m/s")


def _impactor(h5, series, info):
    from .impact import down, impactor_vector, reaction_force

    ig = h5.create_group("impactor")
    _put(ig, "reaction_force_N", reaction_force(series, info), "N")
    _put(ig, "displacement_m", impactor_vector(series, "u", info), "m")
    _put(ig, "velocity_m_s", impactor_vector(series, "v", info), "m/s")
    probe = next((p for p in info["probes"] if p["name"] == "specimen_deflection"), None)
    if probe is not None:  # run folders written before the probe existed have none
        u = np.column_stack([series[probe["columns"]["u" + ax]] for ax in "xyz"[: info["dimension"]]])
        _put(ig, "specimen_deflection_m", u @ down(info), "m", particle_id=probe["id"])


def _final(h5, frame, info):
    step, _, cols = frame
    f = h5.create_group("final")
    f.attrs["step"] = step
    ids = cols["id"].astype(np.int64)
    body = body_index(ids, info)
    _put(f, "id", ids, "1")
    _put(f, "body", body, "1", impactor=IMPACTOR_BODY, support=SUPPORT_BODY)
    _put(f, "rigid", body < 0, "1")
    _put(f, "x_m", np.column_stack([cols["x"], cols["y"], cols["z"]]), "m")
    _put(f, "v_m_s", np.column_stack([cols["vx"], cols["vy"], cols["vz"]]), "m/s")
    _put(f, "fracture_density", cols["v_fd"], "1")
    if "d_T" in cols:
        _put(f, "temperature_K", cols["d_T"], "K")


def _cracks(h5, tips):
    g = h5.create_group("cracks")
    rows = [(k, t, *p) for k, tr in enumerate(tips.tracks) for t, p in zip(tr.times, tr.points)]
    _put(g, "tips", np.array(rows, float).reshape(-1, 5), "1 s m m m", columns="track time_s x_m y_m z_m")
    _put(g, "tip_speeds", tips.speeds, "1 s m/s", columns="track time_s speed_m_s",
         window_s=tips.window_s)
    _put(g, "branching", tips.branching, "s m m m", columns="time_s x_m y_m z_m")
    _put(g, "length", np.column_stack([tips.sample_times, tips.length]).reshape(-1, 2), "s m",
         columns="time_s crack_length_m")


def write_results(path, info, engine, series, balance, log, frame, tips=None):
    """Write results.h5 at path (through a temporary file: a reader never sees half of one).

    series: series.dat's columns; balance: the run's energy Balance; log: broken_bond_log's
    (k, 3) array; frame: the last dump frame (step, box, columns) or None; tips: the crack tips
    (cracks.CrackTips) of a run with the fracture metrics.

    The file is made in memory (HDF5's core driver, no backing store) and its image written by
    Python: HDF5 itself never writes to the disk, so a full disk or a read-only folder is one
    OSError here, a CaseError naming the file (HDF5 writing a file that fails under it reports from
    its objects' destructors and could crash the interpreter)."""
    with h5py.File(path.name, "w", driver="core", backing_store=False) as h5:
        h5.attrs["units"] = "SI: m, kg, s, N, J, m/s"
        h5.attrs["hlpm_lammps_version"] = __version__
        h5.attrs["engine"] = engine
        h5.attrs["case"] = info["case"]
        _series(h5, series, balance, info["series_columns"][3])  # deck.broken_column
        _probes(h5, series, info)
        if info.get("impactor"):
            _impactor(h5, series, info)
        _put(h5, "broken_bonds", log, "1", columns="step id1 id2")
        if frame is not None:
            _final(h5, frame, info)
        if tips is not None:
            _cracks(h5, tips)
        h5.flush()
        image = h5.id.get_file_image()
    tmp = path.with_name(path.name + ".tmp")
    with writing(path):
        try:
            with open(tmp, "wb") as fh:
                fh.write(image)
            os.replace(tmp, path)
        except OSError:
            tmp.unlink(missing_ok=True)
            raise
