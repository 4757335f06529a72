"""The thermal model end to end (thermal_model.py, both engines) against closed forms
(docs/physics.md#thermal-lattice): phases mixed as springs in series, the staggered scheme,
adiabatic heating, conduction from a held face, the circular inclusion's interface pressure."""

import math

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from scipy.special import erfc

from hlpm_lammps.case import Case
from hlpm_lammps.io.dump import last_frame
from hlpm_lammps.model import build_model
from hlpm_lammps.runner import run_case
from hlpm_lammps.statics import stiffness_matrix

R0 = 1.0e-4
CALCITE = {"E": 84.0e9, "nu": 1.0 / 3.0, "rho": 2710.0, "sigma_ts": 10.0e6}
CALCITE_HEAT = {"kappa": 3.59, "C": 834.0, "alpha": 4.7e-6}
PYRITE = {"E": 305.0e9, "nu": 1.0 / 3.0, "rho": 5010.0, "sigma_ts": 50.0e6}
PYRITE_HEAT = {"kappa": 19.2, "C": 518.0, "alpha": 8.6e-6}
ENGINES = ["reference", "lammps"]


def plate_case(size, thermal=None, phases=(), breaking=False, duration=2e-3, **outputs):
    return Case.from_dict({
        "name": "thermal_plate", "material": CALCITE,
        "lattice": {"kind": "triangular", "r0": R0, "thickness": R0},
        "interaction": {"law": "alpha", "breaking": breaking},
        "geometry": {"bodies": [{"name": "plate", "size": list(size)}]},
        "thermal": {**CALCITE_HEAT, **(thermal or {})}, "phases": list(phases),
        "protocol": {"duration": duration}, "outputs": {"dump_every": 100000, **outputs}})


def inclusion(a, b):
    return {"name": "pyrite", "circles": [[b, b, a]], "material": PYRITE, "thermal": PYRITE_HEAT}


def test_phases_mix_as_springs_in_series():
    """A bond between two phases: stiffness and conductance of its two halves in series,
    2 k_a k_b / (k_a + k_b); the mean of their expansions; the weaker failure strain (no
    interface_strength) or interface_strength / E_series."""
    m = build_model(plate_case((2e-3, 2e-3), phases=[inclusion(0.4e-3, 1e-3)]))
    th = m.thermal
    assert th.type_phases == ((0, 0), (0, 1), (1, 1))
    k_m, k_i = m.bond_types[0].k, m.bond_types[2].k
    assert k_i / k_m == pytest.approx(PYRITE["E"] / CALCITE["E"], rel=1e-12)  # the alpha law's k is proportional to E
    assert m.bond_types[1].k == pytest.approx(2 * k_m * k_i / (k_m + k_i), rel=1e-12)
    G_m, G_i = th.G[0], th.G[2]
    assert G_m == pytest.approx(CALCITE_HEAT["kappa"] * R0 / math.sqrt(3), rel=1e-12)
    assert th.G[1] == pytest.approx(2 * G_m * G_i / (G_m + G_i), rel=1e-12)
    assert th.alpha[1] == pytest.approx(0.5 * (CALCITE_HEAT["alpha"] + PYRITE_HEAT["alpha"]), rel=1e-12)
    # every bond's type joins its two particles' phases
    p = th.phase[m.bonds]
    pairs = np.array(th.type_phases)[m.bond_type]
    assert np.array_equal(np.sort(p, axis=1), pairs)
    # heat capacities per phase, the grain boundary where phases meet
    per_volume = th.heat_capacity / (m.mass / CALCITE["rho"])  # rho C of each particle's phase
    assert np.allclose(per_volume, np.where(th.phase == 1, PYRITE["rho"] * PYRITE_HEAT["C"],
                                            CALCITE["rho"] * CALCITE_HEAT["C"]), rtol=1e-12)
    assert th.grain_boundary.sum() > 0 and np.all(np.isin(th.phase[th.grain_boundary], [0, 1]))
    broken = build_model(plate_case((2e-3, 2e-3), thermal={"interface_strength": 5e6}, breaking=True,
                                    phases=[inclusion(0.4e-3, 1e-3)]))
    E_s = 2 * CALCITE["E"] * PYRITE["E"] / (CALCITE["E"] + PYRITE["E"])
    assert broken.bond_types[1].r_break / R0 - 1 == pytest.approx(5e6 / E_s, rel=1e-12)


def test_inclusion_interface_pressure_matches_plane_stress():
    """A pyrite disc (radius a = 8 r0) heated by dT in a calcite plate (side 160 r0), static
    equilibrium of the linear lattice: the inclusion's stress is the uniform -p of the plane-stress
    solution, p = alpha_i dT / ((1 - nu_i) / E_i + (1 + nu_m) / E_m), within 3 % (the issue's
    bound; the plate's finite size moves p by ~(a / b)^2 ~ 1 %, the disc's staircase edge by
    less; measured 0.4 % in x and 0.7 % in y)."""
    a, b, dT = 8 * R0, 80 * R0, 100.0
    m = build_model(plate_case((2 * b, 2 * b), phases=[inclusion(a, b)]))
    th = m.thermal
    K, _ = stiffness_matrix(m)
    x = m.positions[:, :2]
    i, j = m.bonds.T
    e = x[j] - x[i]
    e /= np.linalg.norm(e, axis=1)[:, None]
    k = np.array([bt.k for bt in m.bond_types])[m.bond_type]
    T = np.where(th.phase == 1, dT, 0.0)
    delta = R0 * np.array(th.alpha)[m.bond_type] * 0.5 * (T[i] + T[j])  # each bond's free expansion
    f = np.zeros((m.n_particles, 2))
    np.add.at(f, j, (k * delta)[:, None] * e)
    np.add.at(f, i, -(k * delta)[:, None] * e)
    c = np.argmin(np.linalg.norm(x - [b, b], axis=1))
    c2 = np.argmin(np.linalg.norm(x - [b + 3 * R0, b], axis=1))
    free = np.setdiff1d(np.arange(2 * m.n_particles), [2 * c, 2 * c + 1, 2 * c2 + 1])  # rigid motions held
    u = np.zeros(2 * m.n_particles)
    u[free] = spla.spsolve(K[free][:, free].tocsc(), f.ravel()[free])
    u = u.reshape(-1, 2)
    tension = k * (np.sum(e * (u[j] - u[i]), axis=1) - delta)
    w = (tension * R0)[:, None, None] * np.einsum("ka,kb->kab", e, e)
    per = np.zeros((m.n_particles, 2, 2))
    np.add.at(per, i, 0.5 * w)
    np.add.at(per, j, 0.5 * w)
    inside = np.linalg.norm(x - [b, b], axis=1) < 0.6 * a
    sigma = per[inside].mean(axis=0) / (m.mass / CALCITE["rho"])
    nu = 1.0 / 3.0
    p = PYRITE_HEAT["alpha"] * dT / ((1 - nu) / PYRITE["E"] + (1 + nu) / CALCITE["E"])
    assert -sigma[0, 0] == pytest.approx(p, rel=0.03) and -sigma[1, 1] == pytest.approx(p, rel=0.03)
    assert abs(sigma[0, 1]) < 1e-3 * p


@pytest.mark.parametrize("engine", ENGINES)
def test_adiabatic_heating_and_free_expansion(engine, tmp_path):
    """A free plate absorbing P_d everywhere, no heat leaving: every particle's temperature rises
    at P_d / (rho C) (to 1e-9; forward Euler is exact for a constant rate), and the relaxed plate
    has grown by alpha dT (its width within 1e-3 of alpha dT; measured 2e-10 on both engines; the
    temperatures 2.6e-13)."""
    P = 1.0e10
    case = plate_case((1.2e-3, 1.0e-3), thermal={"P_d": P, "relax_steps": 400, "dt": 2e-5}, duration=1e-3)
    summary, _ = run_case(case, engine=engine, outdir=tmp_path / "run", progress=False)
    th = summary["metrics"]
    _, _, cols = last_frame(tmp_path / "run" / "dump.lammpstrj")
    m = build_model(case)
    t = m.thermal.n_thermal * m.thermal.dt
    rise = P / (CALCITE["rho"] * CALCITE_HEAT["C"]) * t
    assert np.max(np.abs(cols["d_T"] - (293.15 + rise))) < 1e-9 * rise
    assert th["max_temperature_K"] == pytest.approx(293.15 + rise, rel=1e-12)
    width = np.ptp(cols["x"]) / np.ptp(m.positions[:, 0]) - 1.0
    assert width == pytest.approx(CALCITE_HEAT["alpha"] * rise, rel=1e-3)
    assert summary["health"]["checks"]["relaxation"]["ok"]
    # the temperatures go into results.h5 and the ASE / extxyz export
    import h5py

    from hlpm_lammps.export import to_atoms

    with h5py.File(tmp_path / "run" / "results.h5") as h5:
        assert np.array_equal(h5["final/temperature_K"][:], cols["d_T"])
        assert h5["series/max_temperature_K"][-1] == pytest.approx(293.15 + rise, rel=1e-12)
    assert np.array_equal(to_atoms(tmp_path / "run")[-1].arrays["temperature_K"], cols["d_T"])
    # the report's particle stresses (rest lengths from the dump's temperatures): free expansion
    # leaves none, against the E alpha dT a held plate would carry
    import json

    from hlpm_lammps.analysis.thermal import particle_stress

    info = json.loads((tmp_path / "run" / "model.json").read_text())
    sigma = particle_stress(tmp_path / "run", info, last_frame(tmp_path / "run" / "dump.lammpstrj"))
    assert np.max(np.abs(sigma)) < 1e-6 * CALCITE["E"] * CALCITE_HEAT["alpha"] * rise


@pytest.mark.parametrize("engine", ENGINES)
def test_held_face_heats_a_bar_as_erfc(engine, tmp_path):
    """A long chain's left end held at T0 + 100 K from t = 0: the temperature along it follows
    T0 + 100 erfc(x / (2 sqrt(D t))), D = kappa / (rho C), within 1 % of the jump (the issue's
    bound; the lattice's error is O((r0 / sqrt(D t))^2), forward Euler's O(dt / t): measured
    1.9e-4 on both engines)."""
    case = Case.from_dict({
        "name": "thermal_chain", "material": CALCITE, "lattice": {"kind": "chain", "r0": R0},
        "interaction": {"law": "alpha", "breaking": False}, "geometry": {"bodies": [{"name": "bar", "size": [20e-3]}]},
        "thermal": {**CALCITE_HEAT, "relax_steps": 1, "boundaries": [{"kind": "fixed", "where": "left", "T": 393.15}]},
        "protocol": {"duration": 1.0}, "outputs": {"dump_every": 100000}})
    run_case(case, engine=engine, outdir=tmp_path / "run", progress=False)
    _, _, cols = last_frame(tmp_path / "run" / "dump.lammpstrj")
    m = build_model(case)
    t = m.thermal.n_thermal * m.thermal.dt
    D = CALCITE_HEAT["kappa"] / (CALCITE["rho"] * CALCITE_HEAT["C"])
    x = m.positions[:, 0] - m.positions[:, 0].min()
    expect = 293.15 + 100.0 * erfc(x / (2 * math.sqrt(D * t)))
    assert 2 * math.sqrt(D * t) > 20 * R0 and 4 * math.sqrt(D * t) < x.max()  # spread, and far from the right end
    assert np.max(np.abs(cols["d_T"] - expect)) < 0.01 * 100.0


def small_microwave(relax_steps=100, duration=2e-3):
    """A 2 x 2 mm calcite plate around a 0.4 mm pyrite grain absorbing 5e10 W/m^3, which softens
    as it heats (E(T) / E from 1 at 293 K to 0.6 at 400 K): it cracks within a few thermal steps
    (~500 particles, ~1000 steps)."""
    soft = {**PYRITE_HEAT, "P_d": 5e10, "soften": [[293.15, 1.0], [400.0, 0.6]]}
    return plate_case((2e-3, 2e-3), thermal={"relax_steps": relax_steps, "interface_strength": 5e6},
                      phases=[{**inclusion(0.4e-3, 1e-3), "thermal": soft}],
                      breaking=True, duration=duration, dump_every=100)


def test_verify_passes_on_a_thermal_fracture_case(tmp_path):
    """hlpm verify on the small microwave plate: the engines' temperatures agree to 1e-10 of the
    rise up to the agreement horizon (the same forward-Euler sums in another order), every break
    is identical up to it, and past it the difference is round-off's (the twin's)."""
    from hlpm_lammps.verify import compare

    case = small_microwave()
    assert any(build_model(case).thermal.soften)  # E(T) in play (bond_style hlpm/thermal's soften)
    out = compare(case, tmp_path)
    assert out["bonds_broken"]["reference"] > 10
    assert out["temperature_diff_rel"] <= 1e-10
    assert out["breaks_identical_to_horizon"] and out["ok"], out


@pytest.mark.parametrize("engine", ENGINES)
def test_held_plate_heated_carries_the_plane_stress_thermal_stress(engine, tmp_path):
    """A plate held on all four faces and heated uniformly by P_d: after relaxing, its interior
    carries -E alpha dT / (1 - nu) in x and y (plane stress, nu = 1/3 of the alpha lattice),
    within 1 % (the issue's bound; measured 2e-11 to 4e-11 on both engines)."""
    import json

    from hlpm_lammps.analysis.thermal import particle_stress

    P = 1.0e10
    loads = [{"name": f, "kind": "fixed", "where": f, "dofs": "xy"} for f in ("left", "right", "bottom", "top")]
    case = Case.from_dict({**plate_case((1.2e-3, 1.0e-3), thermal={"P_d": P, "relax_steps": 400, "dt": 2e-5},
                                        duration=1e-3).to_dict(), "loads": loads})
    run_case(case, engine=engine, outdir=tmp_path / "run", progress=False)
    info = json.loads((tmp_path / "run" / "model.json").read_text())
    frame = last_frame(tmp_path / "run" / "dump.lammpstrj")
    sigma = particle_stress(tmp_path / "run", info, frame)
    m = build_model(case)
    x = m.positions
    lo, hi = x.min(axis=0) + 3 * R0, x.max(axis=0) - 3 * R0
    inner = np.all((x[:, :2] > lo[:2]) & (x[:, :2] < hi[:2]), axis=1)
    rise = P / (CALCITE["rho"] * CALCITE_HEAT["C"]) * m.thermal.n_thermal * m.thermal.dt
    expect = -CALCITE["E"] * CALCITE_HEAT["alpha"] * rise / (1 - 1.0 / 3.0)
    s = sigma[inner]
    assert np.allclose(s[:, 0, 0], expect, rtol=0.01) and np.allclose(s[:, 1, 1], expect, rtol=0.01)
    assert np.max(np.abs(s[:, 0, 1])) < 0.01 * abs(expect)


def test_verify_passes_on_a_burning_wall(tmp_path):
    """hlpm verify on a small timber wall facing a fire (fire_uncoated's materials, 10 x 6 mm,
    90 s): particles burn layer after layer on both engines with the same breaks at the same steps,
    the same exposures (the temperatures agree to 1e-10 of the rise), the same burned count."""
    from hlpm_lammps.case import load_case
    from hlpm_lammps.verify import compare

    from conftest import case_path

    case = load_case(case_path("fire_uncoated"), ["geometry.bodies.0.size=[0.01, 0.006]", "protocol.duration=90.0",
                                                  "thermal.relax_steps=50", "outputs.dump_every=500"])
    out = compare(case, tmp_path)
    assert out["bonds_broken"]["reference"] > 20 and out["ok"], out
    assert out["temperature_diff_rel"] <= 1e-10
    burned = [out["metrics"][k]["burned_fraction"] for k in ("reference", "lammps")]
    assert burned[0] == burned[1] > 0.1
    # hlpm report draws the temperature field and judges the burned share against the paper's claim
    from hlpm_lammps.analysis.report import report

    text = report([tmp_path / "reference"], tmp_path / "report").read_text()
    assert "| burned_fraction |" in text and "the majority burns (uncoated)" in text
    assert (tmp_path / "report" / "figures" / "reference" / "temperature.png").exists()


@pytest.mark.parametrize("engine", ENGINES)
def test_thermal_run_resumes_as_an_uninterrupted_one(engine, monkeypatch, tmp_path):
    """The small microwave plate stopped part-way, then `hlpm resume`: the same breaks at the same
    steps and the same temperatures as the run that was not stopped (the checkpoint carries the
    per-atom thermal state: LAMMPS' restart file, the reference engine's pickle)."""
    import signal

    from hlpm_lammps import interrupts
    from hlpm_lammps.interrupts import Interrupted
    from hlpm_lammps.runner import resume_case

    c = small_microwave()
    full, _ = run_case(c, engine, tmp_path / "full", progress=False)
    calls = {"n": 0}

    def stop_once():
        calls["n"] += 1
        return signal.SIGINT if calls["n"] == (450 if engine == "reference" else 3) else None

    monkeypatch.setattr(interrupts, "requested", stop_once)
    with pytest.raises(Interrupted) as stopped:
        run_case(c, engine, tmp_path / "cut", progress=False, **({"chunks": 8} if engine == "lammps" else {}))
    assert 0 < stopped.value.step < full["n_steps"]
    monkeypatch.undo()
    if engine == "lammps":  # a new process, as `hlpm resume` after a stop is: the plugin loads before the restart
        import json
        import subprocess

        from conftest import BIN, hlpm_env

        p = subprocess.run([str(BIN / "hlpm"), "resume", str(tmp_path / "cut"), "--quiet"], capture_output=True,
                           text=True, env=hlpm_env(), timeout=300)
        assert p.returncode == 0, p.stderr[-2000:]
        again = json.loads((tmp_path / "cut" / "summary.json").read_text())
    else:
        again, _ = resume_case(tmp_path / "cut", progress=False)
    assert again["complete"] and again["bonds_broken"] == full["bonds_broken"] > 10
    logs = [(tmp_path / d / "broken_bonds.dat").read_text() for d in ("full", "cut")]
    assert logs[0] == logs[1]
    last = [last_frame(tmp_path / d / "dump.lammpstrj")[2] for d in ("full", "cut")]
    assert np.max(np.abs(last[0]["d_T"] - last[1]["d_T"])) <= 1e-12 * np.ptp(last[0]["d_T"])
    assert np.array_equal(last[0]["v_fd"], last[1]["v_fd"])  # i_nb0 restored too


@pytest.mark.parametrize("engine", ENGINES)
def test_source_time_table(engine, tmp_path):
    """thermal.source_table ramps the microwave up, then halves it: a free plate's temperature is
    T0 + sum over the heat steps of P_d f(t_k) dt / (rho C), t_k = (k - 1) dt the step's start
    (forward Euler with the rate at the step's start), to 1e-9 of the rise on both engines."""
    P, dt = 1.0e10, 2e-5
    table = [[0.0, 0.0], [5e-4, 1.0], [1e-3, 0.5]]
    case = plate_case((0.6e-3, 0.5e-3), thermal={"P_d": P, "relax_steps": 20, "dt": dt, "source_table": table},
                      duration=1.2e-3)
    run_case(case, engine=engine, outdir=tmp_path / "run", progress=False)
    T = last_frame(tmp_path / "run" / "dump.lammpstrj")[2]["d_T"]
    n = build_model(case).thermal.n_thermal
    f = np.interp(np.arange(n) * dt, [r[0] for r in table], [r[1] for r in table])
    rise = P / (CALCITE["rho"] * CALCITE_HEAT["C"]) * dt * f.sum()
    assert rise > 0 and np.max(np.abs(T - (293.15 + rise))) < 1e-9 * rise


@pytest.mark.parametrize("engine", ENGINES)
def test_cubic_block_with_a_phase_heats_as_its_phases_absorb(engine, tmp_path):
    """A cubic_fd block (two bond shells) with a pyrite cylinder absorbing P_d, insulated from the
    calcite by a conductivity of ~0 in both (nu = 1/4, the cubic alpha lattice's): each phase's temperature rises at its own
    P_d / (rho C) (the calcite's stays), to 1e-9; the 3D deck and the phase-pair bond types of
    both shells on both engines."""
    P, dt = 1.0e10, 2e-5
    tiny = {"kappa": 1e-12}
    case = Case.from_dict({
        "name": "thermal_block", "material": {**CALCITE, "nu": 0.25}, "lattice": {"kind": "cubic_fd", "r0": R0},
        "interaction": {"law": "alpha", "breaking": False},
        "geometry": {"bodies": [{"name": "block", "size": [8 * R0, 8 * R0, 4 * R0]}]},
        "thermal": {**CALCITE_HEAT, **tiny, "relax_steps": 20, "dt": dt},
        "phases": [{"name": "pyrite", "circles": [[4 * R0, 4 * R0, 2.5 * R0]], "material": {**PYRITE, "nu": 0.25},
                    "thermal": {**PYRITE_HEAT, **tiny, "P_d": P}}],
        "protocol": {"duration": 4e-4}, "outputs": {"dump_every": 100000}})
    m = build_model(case)
    assert len(m.bond_types) == 6 and m.thermal.phase.sum() > 10  # 2 shells x 3 phase pairs
    run_case(case, engine=engine, outdir=tmp_path / "run", progress=False)
    T = last_frame(tmp_path / "run" / "dump.lammpstrj")[2]["d_T"]
    t = m.thermal.n_thermal * dt
    expect = np.where(m.thermal.phase == 1, 293.15 + P / (PYRITE["rho"] * PYRITE_HEAT["C"]) * t, 293.15)
    assert np.max(np.abs(T - expect)) < 1e-9 * (expect.max() - 293.15)
