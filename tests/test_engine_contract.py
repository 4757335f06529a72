"""The engine contract (engines/base.py, docs/outputs.md), one suite for both engines.

In the shape of MDAnalysis' BaseReaderTest: each engine runs each of three small models once per
module (the ``run`` fixture caches them); TestEngineContract checks every run against the contract
on its own, TestCrossEngine compares the two engines' runs of each model through verify.py.
The models: an elastic strip under a traction (no breaking), a small holed plate pulled apart
(breaking, angular terms, contact), a beam on rigid supports hit by a rigid impactor (breaking,
two bond types, three rigid particles).
"""

import json
import tomllib
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
import pytest

from hlpm_lammps import build_model
from hlpm_lammps.analysis.results_h5 import IMPACTOR_BODY, SUPPORT_BODY
from hlpm_lammps.case import Case
from hlpm_lammps.engines import ENGINES, Engine, Result, get_engine
from hlpm_lammps.io.columns import series_names
from hlpm_lammps.io.dump import iter_dump, read_series
from hlpm_lammps.runner import run_case
from hlpm_lammps.verify import DISPLACEMENT_LIMIT, FORCE_LIMIT, compare_rundirs, displacement_diff_rel, force_diff_rel

from conftest import beam, case, perturbed, small_fracture

MODELS = {
    "elastic": lambda: case("wave_2d_dynamic", "protocol.n_steps=300", "interaction.breaking=false"),
    "fracture": lambda: small_fracture(),
    "impact": lambda: beam("impactor.velocity=[0.0, -40.0]", "outputs.images=false"),
}
UNITS = {"m", "m/s", "s", "J", "N", "1"}
SUMMARY_TYPES = {
    "case": str, "engine": str, "n_particles": int, "n_bonds": int, "n_angles": int, "n_steps": int,
    "dt_s": float, "dt_stable_s": float, "wall_s": float, "bonds_broken": int, "energy": dict, "metrics": dict,
    "health": dict, "complete": bool, "last_step": int, "n_steps_planned": int, "failure": dict,
}
CHECK_KEYS = {"ok", "value", "bound", "unit", "what"}  # and a failed energy_balance's "hint"
ENERGY_TYPES = {
    "initial_J": float, "final_J": float, "relative_drift": float, "released_by_breaks_J": float,
    "released_method": str, "work_of_loads_J": float, "definition": str,
}


@dataclass(frozen=True)
class Run:
    engine: str
    case: Case
    outdir: Path
    summary: dict
    result: Result

    @property
    def model(self):
        return build_model(self.case)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """run(engine, name): the model's run on the engine, made once per module."""
    cache = {}

    def run(engine, name):
        if (engine, name) not in cache:
            c = MODELS[name]()
            out = tmp_path_factory.mktemp(f"{engine}-{name}") / c.name
            summary, result = run_case(c, engine, out, progress=False)
            cache[engine, name] = Run(engine, c, out, summary, result)
        return cache[engine, name]

    return run


@pytest.fixture(scope="module", params=sorted(MODELS))
def name(request):
    return request.param


@pytest.fixture(scope="module", params=ENGINES)
def engine(request):
    return request.param


@pytest.fixture(scope="module")
def run(runs, engine, name):
    return runs(engine, name)


@pytest.fixture(scope="module")
def model(run):
    return run.model


class TestEngineContract:
    """What every engine returns and leaves in a run directory."""

    def test_engine_object(self, engine):
        e = get_engine(engine)
        assert isinstance(e, Engine)
        assert e.name == engine

    def test_run_directory_files(self, run, model):
        names = {"case.toml", "model.json", "data.lmp", "series.dat", "dump.lammpstrj", "engine.json",
                 "results.h5", "summary.json"}
        if run.engine == "lammps":
            names |= {"in.lmp", "log.lammps"} | ({"bonds.dump"} if model.breaking and model.bond_dump else set())
        else:
            names |= {"broken_bonds.dat"}
        missing = {n for n in names if not (run.outdir / n).is_file()}
        assert not missing
        assert not list(run.outdir.glob("*.tmp"))  # every atomic write finished
        engine_json = json.loads((run.outdir / "engine.json").read_text())
        assert engine_json["engine"] == run.engine and engine_json["mpi_ranks"] == 1

    def test_case_toml_reloads(self, run):
        with open(run.outdir / "case.toml", "rb") as fh:
            assert Case.from_dict(tomllib.load(fh)) == run.case

    def test_series_header(self, run, model):
        """TimeStep, then model.json's series_columns, the same on both engines (a breaking run's
        v_released among them: the exact energy its removals took, J)."""
        info = json.loads((run.outdir / "model.json").read_text())
        assert info["series_columns"] == series_names(model)
        assert ("v_released" in info["series_columns"]) == model.breaking  # no quartic law among these
        assert list(read_series(run.outdir / "series.dat")) == ["TimeStep"] + info["series_columns"]

    def test_series_rows_and_time(self, run, model):
        s = read_series(run.outdir / "series.dat")
        every = model.series_every
        want = np.arange(0, model.n_steps + 1, every)
        want = np.append(want, model.n_steps) if want[-1] != model.n_steps else want  # a row at the last step too
        np.testing.assert_array_equal(s["TimeStep"], want)
        np.testing.assert_allclose(s["v_t"], s["TimeStep"] * model.dt, rtol=1e-12, atol=0)

    def test_dump_frames(self, run, model):
        """A frame every dump_every steps and at the last step, of every particle (rigid ones
        last), sorted by id, SI."""
        every = model.dump_every
        frames = list(iter_dump(run.outdir / "dump.lammpstrj"))
        want = list(range(0, model.n_steps + 1, every))
        assert [f[0] for f in frames] == want + ([model.n_steps] if want[-1] != model.n_steps else [])
        n_all = model.n_particles + len(model.rigid)
        for _, _, cols in frames:
            assert list(cols) == ["id", "type", "x", "y", "z", "vx", "vy", "vz", "v_fd"]
            np.testing.assert_array_equal(cols["id"], np.arange(1, n_all + 1))
        _, _, first = frames[0]
        x0 = np.column_stack([first["x"], first["y"], first["z"]])
        np.testing.assert_allclose(x0, model.all_positions, rtol=0, atol=1e-12 * np.ptp(model.positions))

    def test_result_arrays(self, run, model):
        r, n = run.result, model.n_particles
        assert r.engine == run.engine and r.mpi_ranks == 1 and r.rank == 0
        assert r.positions.shape == r.velocities.shape == (n, 3)
        assert r.bonds.ndim == 2 and r.bonds.shape[1] == 2 and len(r.bonds) == model.n_bonds - run.summary["bonds_broken"]
        assert np.issubdtype(r.bonds.dtype, np.integer) and np.all(r.bonds[:, 0] < r.bonds[:, 1])
        np.testing.assert_array_equal(r.bonds, r.bonds[np.lexsort((r.bonds[:, 1], r.bonds[:, 0]))])
        assert r.angles.ndim == 2 and r.angles.shape[1] == 3 and np.issubdtype(r.angles.dtype, np.integer)
        assert r.n_angles <= model.n_angles
        assert r.wall_s > 0 and r.atom_steps_per_s > 0
        if model.impactor is None:
            assert r.impactor_position is None and r.impactor_velocity is None
        else:
            assert r.impactor_position.shape == r.impactor_velocity.shape == (3,)

    def test_si_units(self, run, model):
        """Final positions near the model's box (m): within a few r0, plus the impactor's travel
        for the fragments it throws; the same in results.h5.  Velocities in m/s (within a few
        times the fastest load or launch speed: 52.9 m/s particle velocity, 20 m/s, 40 m/s)."""
        r, r0 = run.result, model.r0
        info = json.loads((run.outdir / "model.json").read_text())
        lo, hi = np.array(info["bbox_m"])
        travel = 0.0 if model.impactor is None else np.linalg.norm(model.impactor.velocity) * model.n_steps * model.dt
        assert np.all(r.positions >= lo - 3 * r0 - travel) and np.all(r.positions <= hi + 3 * r0 + travel)
        assert 0 < np.max(np.abs(r.velocities)) < 500.0
        with h5py.File(run.outdir / "results.h5") as h5:
            np.testing.assert_allclose(h5["final/x_m"][: model.n_particles], r.positions, rtol=0,
                                       atol=1e-12 * np.ptp(model.positions))
            np.testing.assert_allclose(h5["final/v_m_s"][: model.n_particles], r.velocities, rtol=1e-12,
                                       atol=1e-12 * np.max(np.abs(r.velocities)))
            if model.impactor is not None:
                i = model.n_particles
                np.testing.assert_allclose(h5["final/x_m"][i], r.impactor_position, rtol=0, atol=1e-12)

    def test_summary_schema(self, run, model):
        s = json.loads((run.outdir / "summary.json").read_text())
        assert s == run.summary
        assert set(s) == set(SUMMARY_TYPES)
        for key, t in SUMMARY_TYPES.items():
            assert isinstance(s[key], t) and (t is bool or not isinstance(s[key], bool)), key
        assert s["complete"] and s["last_step"] == s["n_steps"] == s["n_steps_planned"] == model.n_steps
        assert set(s["energy"]) == set(ENERGY_TYPES)
        for key, t in ENERGY_TYPES.items():
            assert isinstance(s["energy"][key], t), key
        assert (s["case"], s["engine"]) == (model.name, run.engine)
        assert (s["n_particles"], s["n_bonds"], s["n_angles"], s["n_steps"]) == (
            model.n_particles, model.n_bonds, model.n_angles, model.n_steps)
        assert s["dt_s"] == model.dt and s["dt_stable_s"] == model.dt_stable
        assert s["bonds_broken"] == model.n_bonds - len(run.result.bonds)
        h = s["health"]
        assert h["ok"] == all(c["ok"] for c in h["checks"].values())
        assert {"energy_balance", "fastest_particle", "walls_crossed"} <= set(h["checks"])
        assert all(set(c) - {"hint"} == CHECK_KEYS and isinstance(c["ok"], bool) for c in h["checks"].values())
        assert all(c["ok"] == (c["value"] <= c["bound"]) for c in h["checks"].values())  # one orientation

    def test_results_h5_units_and_types(self, run, model):
        """Every dataset has a units attribute (one of UNITS, never empty; one per column for the
        cracks/ tables); counts, steps and ids
        are integers; final/body and final/rigid tell the rigid particles from the specimen."""
        seen = {}
        with h5py.File(run.outdir / "results.h5") as h5:
            assert h5.attrs["units"].startswith("SI") and h5.attrs["engine"] == run.engine
            h5.visititems(lambda k, obj: seen.__setitem__(k, (obj.attrs.get("units"), obj.dtype, obj.shape))
                          if isinstance(obj, h5py.Dataset) else None)
            body = h5["final/body"][:]
            rigid = h5["final/rigid"][:]
        assert seen
        # a table of mixed columns (cracks/*) gives one unit per column
        no_units = sorted(k for k, (u, _, shape) in seen.items()
                          if not (u in UNITS or (k.startswith("cracks/") and u and set(u.split()) <= UNITS
                                                 and len(u.split()) == shape[1])))
        assert not no_units
        for k in ("series/step", "series/bonds_broken", "broken_bonds", "final/id", "final/body"):
            assert seen[k][1] == np.int64, k
        assert seen["final/rigid"][1] == bool
        rows = -(-model.n_steps // model.series_every) + 1  # every series_every steps, and the last step
        for k in ("series/step", "series/time_s", "series/kinetic_J", "series/potential_J", "series/work_of_loads_J",
                  "series/bonds_broken", "series/released_by_breaks_J"):
            assert seen[k][2] == (rows,), k
        assert seen["broken_bonds"][2] == (run.summary["bonds_broken"], 3)
        n_all = model.n_particles + len(model.rigid)
        assert seen["final/x_m"][2] == seen["final/v_m_s"][2] == (n_all, 3)
        expect = np.concatenate([model.body, [IMPACTOR_BODY] * (model.impactor is not None),
                                 [SUPPORT_BODY] * len(model.supports)])
        np.testing.assert_array_equal(body, expect)
        np.testing.assert_array_equal(rigid, expect < 0)

    def test_initial_forces_shape(self, engine, model, tmp_path):
        f = get_engine(engine).initial_forces(model, tmp_path)
        assert f.shape == (model.n_particles + len(model.rigid), 3) and f.dtype == float
        assert np.all(np.isfinite(f))


class TestCrossEngine:
    """The two engines' runs of each model agree (verify.py's comparison and limits)."""

    def test_forces_at_step0(self, name, tmp_path):
        """On the model's lattice moved by 1 % of r0 at random (so every bond pulls), loads applied."""
        m = perturbed(build_model(MODELS[name]()))
        f = {e: get_engine(e).initial_forces(m, tmp_path / e) for e in ENGINES}
        assert np.max(np.abs(f["reference"])) > 0
        assert force_diff_rel(f["reference"], f["lammps"]) <= FORCE_LIMIT

    def test_final_state_and_broken_bonds(self, runs, name):
        ref, lmp = runs("reference", name), runs("lammps", name)
        m = ref.model
        assert np.max(np.abs(ref.result.positions - m.positions)) > 1e-3 * m.r0  # it moved
        assert displacement_diff_rel(m.positions, ref.result.positions, lmp.result.positions) <= DISPLACEMENT_LIMIT
        assert set(map(tuple, ref.result.bonds.tolist())) == set(map(tuple, lmp.result.bonds.tolist()))
        assert ref.summary["bonds_broken"] == lmp.summary["bonds_broken"]
        assert (ref.summary["bonds_broken"] > 0) == m.breaking
        vscale = np.max(np.abs(ref.result.velocities))  # velocities: 1e-8 of the fastest, as test_cross_engine's
        assert np.max(np.abs(lmp.result.velocities - ref.result.velocities)) <= 1e-8 * vscale
        if m.impactor is not None:
            np.testing.assert_allclose(lmp.result.impactor_velocity, ref.result.impactor_velocity, rtol=0, atol=1e-8 * vscale)

    def test_run_directories_agree(self, runs, name):
        """The same verdict from the run directories alone (the dumps, the break records): the
        engines agree to the end, no horizon."""
        ref, lmp = runs("reference", name), runs("lammps", name)
        out = compare_rundirs({"reference": ref.outdir, "lammps": lmp.outdir})
        assert out["ok"] and out["horizon_step"] is None and out["broken_sets_identical"], out
        assert out["bonds_broken"] == {"reference": ref.summary["bonds_broken"], "lammps": lmp.summary["bonds_broken"]}
        with h5py.File(ref.outdir / "results.h5") as a, h5py.File(lmp.outdir / "results.h5") as b:
            np.testing.assert_array_equal(a["final/id"][:], b["final/id"][:])
            np.testing.assert_array_equal(a["final/body"][:], b["final/body"][:])
            assert {tuple(r) for r in a["broken_bonds"][:, 1:].tolist()} == {tuple(r) for r in b["broken_bonds"][:, 1:].tolist()}
