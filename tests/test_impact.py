"""Rigid impactor coupled to the specimen (paper Section 3.2, docs/cases.md#impact-cases): contact law, energy, both engines."""

import math

import numpy as np
import pytest

from hlpm_lammps.engines import get_engine
from hlpm_lammps.io.dump import read_series
from hlpm_lammps.runner import run_case
from hlpm_lammps.verify import DISPLACEMENT_LIMIT, displacement_diff_rel

from conftest import beam, broken, model, plate

ENGINES = ["reference", "lammps"]


def _wall(M, extra=()):
    """One fixed particle (a rigid wall) hit head-on by an impactor of mass M at 1 m/s."""
    return model("wave_1d_dynamic", "geometry.bodies.0.size=[0.0]", 'loads=[{kind="fixed", where="all"}]',
                 "outputs.probes=[]", "outputs.metrics=[]", "interaction.breaking=false",
                 f"impactor={{mass={M}, radius=0.002, position=[0.00251, 0.0], velocity=[-1.0, 0.0], gravity=[0.0, 0.0]}}",
                 "protocol.duration=4e-4", "outputs.dump_every=1000", *extra)


def _rf(series, m):
    imp = m.impactor
    return series["v_impfx"] - imp.mass * imp.gravity[0]


@pytest.mark.parametrize("engine", ENGINES)
def test_impactor_on_a_rigid_wall(engine, tmp_path):
    """Contact spring k_c alone: a half sine of duration pi sqrt(M / k_c), rebound at the same speed."""
    m = _wall(0.01)
    get_engine(engine).run(m, tmp_path, progress=False)
    s = read_series(tmp_path / "series.dat")
    rf = _rf(s, m)
    on = np.flatnonzero(rf > 0)
    duration = (on[-1] - on[0] + 1) * m.dt
    k = m.impactor.k
    w = math.sqrt(k / m.impactor.mass)
    assert duration == pytest.approx(math.pi / w, rel=0.01)
    assert s["v_impvx"][-1] == pytest.approx(1.0, rel=1e-3)
    assert np.max(rf) == pytest.approx(m.impactor.mass * 1.0 * w, rel=0.01)  # peak M V w


@pytest.mark.parametrize("engine", ENGINES)
def test_impactor_on_a_spring_supported_particle(engine, tmp_path):
    """A particle of mass m << M on a spring k to a wall: the impactor sees k and k_c in series,
    contact lasting pi sqrt(M / k_s), k_s = k k_c / (k + k_c), to 1 %."""
    mass = 1140.0 * 1e-6 * 1e-3
    M = 2000 * mass
    m = model("wave_1d_dynamic", "geometry.bodies.0.size=[0.001]", 'loads=[{kind="fixed", where="left"}]',
              "outputs.probes=[]", "outputs.metrics=[]", "interaction.breaking=false",
              f"impactor={{mass={M}, radius=0.002, position=[0.00351, 0.0], velocity=[-0.1, 0.0], gravity=[0.0, 0.0]}}",
              "protocol.duration=3.0e-4", "outputs.dump_every=1000", "outputs.series_every=1")
    get_engine(engine).run(m, tmp_path, progress=False)
    s = read_series(tmp_path / "series.dat")
    rf = _rf(s, m)
    on = np.flatnonzero(rf > 0)
    assert rf[-1] <= 0  # the contact (from 1e-4 s, the 10-um gap closed at 0.1 m/s) ended before the run
    k, kc = m.bond_types[0].k, m.impactor.k
    ks = k * kc / (k + kc)
    assert (on[-1] - on[0] + 1) * m.dt == pytest.approx(math.pi * math.sqrt(M / ks), rel=0.01)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("contact", ["penalty", "no_slip"])
def test_no_slip_contact_drags_the_particle_along(engine, contact, tmp_path):
    """The spring-supported particle (free across the spring) hit by an impactor that also moves
    sideways at 0.05 m/s: no-slip contact locks the particle to the nose's sideways motion, so it
    leaves with the nose's 0.05 m/s; the frictionless penalty contact only pushes along the line of
    centres, away from the nose's centre, and squeezes the particle out the other way."""
    mass = 1140.0 * 1e-6 * 1e-3
    M = 2000 * mass
    m = model("wave_1d_dynamic", "geometry.bodies.0.size=[0.001]", 'loads=[{kind="fixed", where="left"}]',
              "outputs.probes=[]", "outputs.metrics=[]", "interaction.breaking=false",
              f"impactor={{mass={M}, radius=0.002, position=[0.00351, 0.0], velocity=[-0.1, 0.05], gravity=[0.0, 0.0],"
              f" contact='{contact}'}}", "protocol.n_steps=1000", "outputs.dump_every=1000")
    assert (m.impactor.gamma_t > 0) == (contact == "no_slip")
    res = get_engine(engine).run(m, tmp_path, progress=False)
    vy = res.velocities[1, 1]
    if contact == "no_slip":
        # the drag keeps the slip at a fraction of a percent of the nose's sideways speed (measured
        # 0.6 %: the drag lags by a relaxation time m / gamma_t, a few steps, while the contact lasts ~100)
        assert vy == pytest.approx(res.impactor_velocity[1], rel=0.01)
    else:
        assert vy < -0.05


@pytest.mark.parametrize("engine", ENGINES)
def test_elastic_beam_impact_conserves_energy(engine, tmp_path):
    """Breaking off: impactor + beam energy (KE + PE - work of gravity) conserved to 1e-3 of the
    impactor's kinetic energy; bilateral rollers (dofs = "y") exert no horizontal force, so x
    momentum stays zero."""
    rollers = ('loads=[{kind="fixed", where=[0.0045, 0.0055, -0.0001, 0.0001], dofs="y"},'
               ' {kind="fixed", where=[0.0345, 0.0355, -0.0001, 0.0001], dofs="y"}]')
    c = beam("interaction.breaking=false", "supports=[]", rollers)
    s, res = run_case(c, engine, tmp_path / engine, progress=False)
    e = s["energy"]
    ke0 = 0.5 * c.impactor.mass * 5.0**2
    assert s["metrics"]["peak_load_N"] > 0
    assert s["metrics"]["time_of_first_break_s"] is None and s["metrics"]["deflection_at_first_break_m"] is None
    assert abs(e["final_J"] - e["initial_J"]) < 1e-3 * ke0
    from hlpm_lammps import build_model

    m = build_model(c)
    px = m.mass * res.velocities[:, 0].sum() + c.impactor.mass * res.impactor_velocity[0]
    assert abs(px) < 1e-9 * c.impactor.mass * 5.0
    # mid-span deflection of the beam's bottom (the particle under the nose): it follows the
    # impactor, less the local indentation, and springs back
    import h5py

    with h5py.File(tmp_path / engine / "results.h5") as h5:
        w = h5["impactor/specimen_deflection_m"][:]
        travel = -h5["impactor/displacement_m"][:, 1]
        pid = h5["impactor/specimen_deflection_m"].attrs["particle_id"]
    assert m.positions[pid - 1, 1] == m.positions[:, 1].min()
    assert abs(m.positions[pid - 1, 0] - c.impactor.position[0]) <= 0.5 * c.lattice.r0 + 1e-12
    k = int(np.argmax(w))
    # the rest of the travel is local indentation under the nose (measured: w = 0.61 x travel)
    assert 0.4 * travel[k] < w[k] < 0.9 * travel[k]


@pytest.mark.parametrize("contact", ["penalty", "no_slip"])
def test_beam_impact_same_on_both_engines(contact, tmp_path):
    """RF(t) agrees to 1e-6 of its peak before the first break; identical broken-bond sets."""
    c = beam("impactor.velocity=[0.0, -40.0]", f"impactor.contact='{contact}'")
    out = {}
    for e in ENGINES:
        s, res = run_case(c, e, tmp_path / e, progress=False)
        out[e] = (s, res, read_series(tmp_path / e / "series.dat"))
    from hlpm_lammps import build_model

    m = build_model(c)
    (sr, rr, qr), (sl, rl, ql) = out["reference"], out["lammps"]
    assert sr["bonds_broken"] > 0
    # the first break: after contact, before the end, the same step on both engines
    tb = sr["metrics"]["time_of_first_break_s"]
    assert tb == pytest.approx(qr["v_t"][np.argmax(qr["v_nbroken"] > 0)] - sr["metrics"]["contact_time_s"], rel=1e-12)
    assert 0 < tb < qr["v_t"][-1] - sr["metrics"]["contact_time_s"]
    assert sl["metrics"]["time_of_first_break_s"] == pytest.approx(tb, rel=1e-12)
    assert 0 < sr["metrics"]["deflection_at_first_break_m"] < 40.0 * tb
    import json

    from hlpm_lammps.analysis.impact import reaction_force

    info = json.loads((tmp_path / "reference" / "model.json").read_text())
    first = np.argmax(qr["v_nbroken"] > 0)  # two bond types (two-layer law): their sum
    a, b = reaction_force(qr, info)[:first], reaction_force(ql, info)[:first]
    assert np.max(a) > 100.0  # in contact well before the first break
    assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(a))
    assert broken(m, rr) == broken(m, rl)


@pytest.mark.parametrize("engine", ENGINES)
def test_hemispherical_plunger_on_a_rigid_wall_3d(engine, tmp_path):
    """3D: the same contact law along z; half-sine duration pi sqrt(M / k_c)."""
    m = model("wave_2d_dynamic", "lattice.kind='cubic_fd'", "material.nu=0.25", "geometry.bodies.0.size=[0.0, 0.0, 0.0]",
              'loads=[{kind="fixed", where="all"}]', "outputs.probes=[]", "outputs.metrics=[]", "interaction.breaking=false",
              "impactor={mass=0.01, radius=0.002, position=[0.0, 0.0, 0.00251], velocity=[0.0, 0.0, -1.0], gravity=[0.0, 0.0, 0.0]}",
              "protocol.duration=4e-4", "outputs.dump_every=1000")
    get_engine(engine).run(m, tmp_path, progress=False)
    s = read_series(tmp_path / "series.dat")
    on = np.flatnonzero(s["v_impfz"] > 0)
    w = math.sqrt(m.impactor.k / m.impactor.mass)
    assert (on[-1] - on[0] + 1) * m.dt == pytest.approx(math.pi / w, rel=0.01)
    assert s["v_impvz"][-1] == pytest.approx(1.0, rel=1e-3)


def test_clamp_outside_circle():
    m = model("vinylester_punch_shear", "lattice.r0=5.0e-3")
    clamp = m.loads[0]
    r = np.hypot(m.positions[clamp.index, 0] - 0.0508, m.positions[clamp.index, 1] - 0.0508)
    assert r.min() > 0.0381 and np.all(m.positions[clamp.index, 2] == m.positions[:, 2].min())
    assert m.impactor is not None and m.dimension == 3


@pytest.mark.parametrize("engine", ENGINES)
def test_support_pushes_and_never_pulls(engine, tmp_path):
    """A particle thrown at a fixed rigid support bounces back at its speed; one leaving it from
    contact keeps its speed (the support holds nothing)."""
    for v, name in ((-1.0, "in"), (1.0, "out")):
        m = model("wave_1d_dynamic", "geometry.bodies.0.size=[0.0]", f'loads=[{{kind="initial_velocity", where="all", velocity=[{v}, 0.0, 0.0]}}]',
                  "outputs.probes=[]", "outputs.metrics=[]", "interaction.breaking=false",
                  "supports=[{center=[-0.0025, 0.0], radius=0.002}]", "protocol.duration=2e-5", "outputs.dump_every=100",
                  "protocol.dt_safety=0.05")  # ~70 steps per contact: the contact's kink error ~1e-4
        res = get_engine(engine).run(m, tmp_path / name, progress=False)
        assert res.velocities[0, 0] == pytest.approx(1.0, rel=1e-3)


def test_beam_on_supports_same_on_both_engines(tmp_path):
    """Unilateral supports under the beam: both engines agree, and energy is conserved elastically."""
    c = beam("interaction.breaking=false")
    out = {e: run_case(c, e, tmp_path / e, progress=False) for e in ENGINES}
    (sr, rr), (sl, rl) = out["reference"], out["lammps"]
    from hlpm_lammps import build_model

    m = build_model(c)
    assert len(m.supports) == 2
    assert displacement_diff_rel(m.positions, rr.positions, rl.positions) <= DISPLACEMENT_LIMIT
    ke0 = 0.5 * c.impactor.mass * 5.0**2
    for s in (sr, sl):
        assert abs(s["energy"]["final_J"] - s["energy"]["initial_J"]) < 1e-3 * ke0
        assert s["metrics"]["peak_load_N"] > 0


def _punch_probe(position, loads="loads=[]", velocity=(0.0, 0.0, -1.0)):
    """One particle at the origin and a flat punch (radius 3 mm, rim 0.5 mm) whose face is centred
    at ``position``, travelling along ``velocity`` (-z)."""
    return model("wave_2d_dynamic", "lattice.kind='cubic_fd'", "material.nu=0.25", "geometry.bodies.0.size=[0.0, 0.0, 0.0]",
                 loads, "outputs.probes=[]", "outputs.metrics=[]", "interaction.breaking=false",
                 "impactor={mass=0.01, radius=0.003, shape='flat', edge_radius=0.0005, "
                 f"position={list(position)}, velocity={list(velocity)}, gravity=[0.0, 0.0, 0.0]}}",
                 "protocol.duration=4e-4", "outputs.dump_every=1000")


@pytest.mark.parametrize("where, position, normal, d", [
    ("face", (0.0, 0.0, 0.0003), (0.0, 0.0, -1.0), 0.0008),  # 0.3 mm below the face: 0.8 mm from the core
    ("side", (0.0026, 0.0, -0.001), (-1.0, 0.0, 0.0), 0.0001),  # beside the core (radius 2.5 mm)
    ("rim", (0.0027, 0.0, 0.0003), (-0.2 / math.hypot(0.2, 0.8), 0.0, -0.8 / math.hypot(0.2, 0.8)),
     1e-3 * math.hypot(0.2, 0.8))])  # off the core's rim: 0.2 mm out, 0.8 mm below
def test_flat_punch_contact_law(where, position, normal, d, tmp_path):
    """A particle at distance d from the punch's core (radius - edge radius) is pushed along the
    core's outward normal with k_c (r_cut - d), r_cut = edge radius + r0/2; the punch feels the
    opposite; LAMMPS' moving region + fix wall/region gives the same forces to round-off."""

    m = _punch_probe(position)
    imp = m.impactor
    assert imp.shape == "flat" and imp.r_cut == pytest.approx(0.0005 + 0.5 * m.r0)
    expect = imp.k * (imp.r_cut - d) * np.asarray(normal)
    fr = get_engine("reference").initial_forces(m, tmp_path)
    fl = get_engine("lammps").initial_forces(m, tmp_path)
    np.testing.assert_allclose(fr[0], expect, rtol=1e-12, atol=1e-9 * imp.k * imp.r_cut)
    np.testing.assert_allclose(fr[1], -expect, rtol=1e-12, atol=1e-9 * imp.k * imp.r_cut)
    np.testing.assert_allclose(fl, fr, rtol=1e-12, atol=1e-9 * imp.k * imp.r_cut)


@pytest.mark.parametrize("position", [(-0.0003, 0.0, 0.0), (-0.0003, 0.0027, 0.0)])
def test_flat_punch_along_x(position, tmp_path):
    """A punch travelling along +x (face, then rim): the region's axis and sense follow the impact
    axis; both engines give the same forces, the face one k_c (r_cut - d) along +x."""

    m = _punch_probe(position, velocity=(1.0, 0.0, 0.0))
    fr = get_engine("reference").initial_forces(m, tmp_path)
    np.testing.assert_allclose(get_engine("lammps").initial_forces(m, tmp_path), fr, rtol=1e-12, atol=1e-9 * m.impactor.k * 1e-3)
    assert fr[0, 0] > 0 and fr[0, 2] == 0
    if position[1] == 0.0:
        assert fr[0, 0] == pytest.approx(m.impactor.k * (m.impactor.r_cut - 0.0008), rel=1e-12)


@pytest.mark.parametrize("engine", ENGINES)
def test_flat_punch_on_a_rigid_wall(engine, tmp_path):
    """A fixed particle under the punch face (the constraint holds against the wall fix): a half
    sine of duration pi sqrt(M / k_c), rebound at the launch speed."""
    m = _punch_probe((0.0011, 0.0, 0.00051), 'loads=[{kind="fixed", where="all"}]')  # 0.01 mm above contact
    get_engine(engine).run(m, tmp_path, progress=False)
    s = read_series(tmp_path / "series.dat")
    on = np.flatnonzero(s["v_impfz"] > 0)
    w = math.sqrt(m.impactor.k / m.impactor.mass)
    assert (on[-1] - on[0] + 1) * m.dt == pytest.approx(math.pi / w, rel=0.01)
    assert s["v_impvz"][-1] == pytest.approx(1.0, rel=1e-3)


@pytest.mark.parametrize("engine", ENGINES)
def test_elastic_flat_punch_conserves_energy(engine, tmp_path):
    """Breaking off: punch + plate energy conserved to 1e-4 of the largest potential energy."""
    c = plate("interaction.breaking=false", "impactor.velocity=[0.0, 0.0, -5.0]", "protocol.n_steps=200")  # 1.1e-4 s
    s, _ = run_case(c, engine, tmp_path / engine, progress=False)
    assert s["metrics"]["peak_load_N"] > 100.0
    e = s["energy"]
    # against the largest potential energy (~0.56 J, the wall's included): measured 1e-5 J; the
    # wall's energy left out of PE would be 0.15 J
    pe = read_series(tmp_path / engine / "series.dat")["c_epot"]
    assert abs(e["final_J"] - e["initial_J"]) < 1e-4 * np.max(pe)


def test_flat_punch_same_on_both_engines(tmp_path):
    """RF(t) agrees to 1e-6 of its peak before the first break; identical broken-bond sets."""
    import json

    from hlpm_lammps import build_model
    from hlpm_lammps.analysis.impact import reaction_force

    c = plate("impactor.velocity=[0.0, 0.0, -40.0]")
    out = {e: run_case(c, e, tmp_path / e, progress=False)[1] for e in ENGINES}
    q = {e: read_series(tmp_path / e / "series.dat") for e in ENGINES}
    info = json.loads((tmp_path / "reference" / "model.json").read_text())
    first = int(np.argmax(q["reference"]["v_nbroken"] > 0))
    assert first > 0
    a, b = (reaction_force(q[e], info)[:first] for e in ENGINES)
    assert np.max(a) > 100.0
    assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(a))
    m = build_model(c)
    gone = [broken(m, out[e]) for e in ENGINES]
    assert gone[0] and gone[0] == gone[1]


def test_first_break_metric_counts_from_contact():
    """A synthetic series (single bond type: fix bond/break's f_brk[2]): a break before contact is
    not the first one; the metric is the first row after contact whose count grows."""
    from hlpm_lammps.analysis.impact import impact_metrics

    t = np.arange(10) * 1e-6
    fz = np.array([0, 0, 0, 5, 9, 12, 9, 4, 0, 0], float)  # contact force on the impactor along +z
    series = {"v_t": t, "c_ekin": t, "c_epot": t, "f_brk[2]": np.array([0, 1, 1, 1, 1, 1, 2, 3, 3, 3], float),
              "v_impux": 0 * t, "v_impuy": 0 * t, "v_impuz": -1e-3 * t, "v_impvx": 0 * t, "v_impvy": 0 * t,
              "v_impvz": -1.0 + 0 * t, "v_impfx": 0 * t, "v_impfy": 0 * t, "v_impfz": fz}
    info = {"dimension": 3, "series_columns": ["v_t", "c_ekin", "c_epot", "f_brk[2]"],
            "impactor": {"mass_kg": 1.0, "gravity_m_s2": [0.0, 0.0, 0.0], "velocity_m_s": [0.0, 0.0, -1.0]}}
    m = impact_metrics(series, info)
    assert m["contact_time_s"] == t[3] and m["time_of_peak_s"] == pytest.approx(t[5] - t[3])
    assert m["time_of_first_break_s"] == pytest.approx(t[6] - t[3])
    assert m["deflection_at_first_break_m"] == pytest.approx(1e-3 * (t[6] - t[3]))
    series["f_brk[2]"] = np.ones(10)  # nothing breaks after contact
    assert impact_metrics(series, info)["time_of_first_break_s"] is None


def test_lammps_break_energy_type_by_type(tmp_path):
    """The 3D plate's two bond types hold different energies at r_break (diagonals: twice the
    edges'): both engines break the same bonds at the same steps, fix hlpm/break's count of
    what they took equals the reference engine's to 1e-9, and LAMMPS' balance closes to 1e-4."""
    from hlpm_lammps import build_model
    from hlpm_lammps.analysis.bonds import broken_bond_log

    c = plate("impactor.velocity=[0.0, 0.0, -10.0]", "protocol.duration=1.5e-4")
    out = {e: run_case(c, e, tmp_path / e, progress=False) for e in ENGINES}
    m = build_model(c)
    gone = broken(m, out["reference"][1])
    btype = {tuple(b): t for b, t in zip(m.bonds.tolist(), m.bond_type.tolist())}
    assert np.bincount([btype[b] for b in gone], minlength=2).min() > 100
    logs = [{tuple(r) for r in broken_bond_log(tmp_path / e).tolist()} for e in ENGINES]
    assert logs[0] == logs[1] and len(logs[0]) == len(gone)
    e_ref, e_lmp = (out[e][0]["energy"] for e in ENGINES)
    assert e_lmp["released_method"].startswith("exact")
    assert e_lmp["released_by_breaks_J"] == pytest.approx(e_ref["released_by_breaks_J"], rel=1e-9)
    assert abs(e_lmp["relative_drift"]) < 1e-4


def test_load_filter_is_cfc_600():
    """The filtered load's filter: -3 dB at 1000 Hz (CFC 600), flat at 100 Hz, no phase shift,
    and a 5 kHz ringing cut below 5 %."""
    from hlpm_lammps.analysis.impact import filtered_load

    t = np.arange(200000) * 1e-6  # 0.2 s at 1 MHz
    window = slice(50000, 150000)  # away from the ends
    for f, lo, hi in ((100.0, 0.999, 1.001), (1000.0, 0.70, 0.715), (5000.0, 0.0, 0.05)):
        x = np.sin(2 * np.pi * f * t)
        y = filtered_load(t, x)
        gain = np.max(np.abs(y[window])) / np.max(np.abs(x[window]))
        assert lo <= gain <= hi, (f, gain)
        if f == 100.0:
            assert np.max(np.abs(y[window] - x[window])) < 2e-3  # zero phase: in step with the input


def test_load_filter_is_scipy_signal_bit_for_bit():
    """impact.py's hand-written Butterworth design and forward-backward pass give what
    scipy.signal.butter and filtfilt give, to the last bit."""
    from scipy.signal import butter, filtfilt

    from hlpm_lammps.analysis.impact import _butter2, _filtfilt

    rng = np.random.default_rng(0)
    for _ in range(100):
        corner, fs = 2.0775 * rng.uniform(60, 1000), rng.uniform(1e4, 1e7)
        b, a = butter(2, corner, fs=fs)
        assert all(np.array_equal(u, v) for u, v in zip((b, a), _butter2(corner, fs)))
        x = rng.normal(size=rng.integers(16, 3000)) * 10 ** rng.uniform(-3, 5)
        assert np.array_equal(filtfilt(b, a, x), _filtfilt(b, a, x))
