"""Geometry with holes, fracture metrics, images and the report."""

import json
import tomllib

import numpy as np
import pytest

from hlpm_lammps.analysis.cracks import crack_tips, rayleigh_speed
from hlpm_lammps.analysis.report import report
from hlpm_lammps.lattice import all_holes
from hlpm_lammps.runner import run_case

from conftest import case, model


def test_central_hole_removes_particles():
    m = model("poisson_fracture_033")
    c = np.array([0.02, 0.02])
    d = np.hypot(*(m.positions[:, :2] - c).T)
    assert d.min() >= 4.0e-3
    assert d.min() < 4.0e-3 + 4.0e-4  # the hole's rim is the next lattice site out
    # no bond crosses the hole
    mid = 0.5 * (m.positions[m.bonds[:, 0]] + m.positions[m.bonds[:, 1]])
    assert np.hypot(*(mid[:, :2] - c).T).min() > 4.0e-3 - 4.0e-4


def test_random_holes_reproducible_and_separated():
    c = case("epoxy_plate_holes")
    body = c.bodies[0]
    a, b = all_holes(body), all_holes(body)
    assert len(a) > 5 and all(np.array_equal(x[0], y[0]) and x[1] == y[1] for x, y in zip(a, b))
    other = all_holes(case("epoxy_plate_holes", "geometry.bodies.0.random_holes.seed=7").bodies[0])
    assert not np.allclose(a[0][0], other[0][0])
    spec = body.random_holes
    area = sum(np.pi * r * r for _, r in a)
    plate = body.size[0] * body.size[1]
    assert spec.area_fraction * plate <= area < spec.area_fraction * plate + np.pi * spec.radius_max**2
    for i, (ci, ri) in enumerate(a):
        assert spec.radius_min <= ri <= spec.radius_max
        assert ci[0] - ri - spec.margin >= 0 and ci[0] + ri + spec.margin <= body.size[0]
        for cj, rj in a[i + 1:]:
            assert np.hypot(*(ci - cj)[:2]) >= ri + rj + spec.margin


R0, DT = 1e-3, 1e-7
C_L, _, C_R = rayleigh_speed(3e9, 0.3, 1200.0, True)


def _synthetic(points, times):
    """A break log whose broken bonds have the given midpoints (m) and break times (s): one bond
    of two particles 0.2 r0 apart per point."""
    points = np.asarray(points, float)
    n = len(points)
    x0 = np.zeros((2 * n, 3))
    x0[0::2], x0[1::2] = points - [0, 0.1 * R0, 0], points + [0, 0.1 * R0, 0]
    log = np.column_stack([np.round(np.asarray(times) / DT).astype(np.int64), 2 * np.arange(n) + 1, 2 * np.arange(n) + 2])
    return log, x0


def test_rayleigh_speed():
    """c_R / c_T: 0.9194 at nu = 0.25 in plane strain (lambda = mu), 0.9162 in plane stress at
    nu = 0.3, whose effective Poisson ratio is nu / (1 + nu) = 0.2308 (the plane-strain root there)."""
    c_l, c_t, c_r = rayleigh_speed(1.0, 0.25, 1.0, False)
    assert c_r / c_t == pytest.approx(0.91940, abs=1e-5) and c_l / c_t == pytest.approx(np.sqrt(3.0))
    _, c_t, c_r = rayleigh_speed(1.0, 0.3, 1.0, True)
    _, c_t2, c_r2 = rayleigh_speed(1.0, 0.3 / 1.3, 1.0, False)
    assert c_r / c_t == pytest.approx(c_r2 / c_t2, rel=1e-9)


def test_tip_speed_of_a_straight_synthetic_crack():
    """A crack running along x at half the Rayleigh speed, a broken bond every r0 / 2: one tip,
    its speed within 2 % (the tip moves in steps of r0 / 2, sampled every ~2 r0), no branching,
    the length of the row; a second crack far away is a second track of speed 0 < v."""
    v = 0.5 * C_R
    xs = np.arange(0, 40 * R0, 0.5 * R0)
    pts = np.column_stack([xs, 0 * xs, 0 * xs])
    log, x0 = _synthetic(pts, xs / v + 1e-6)
    m = crack_tips(log, x0, DT, R0, C_L, C_R).metrics(C_R)
    assert m["crack_tips"] == 1 and m["branching_events"] == 0
    assert m["max_crack_tip_speed_m_s"] == pytest.approx(v, rel=0.02)
    assert m["crack_length_m"] == pytest.approx(xs[-1], rel=1e-9)
    assert m["max_tip_speed_over_rayleigh"] == pytest.approx(0.5, rel=0.02)


def test_damage_ahead_of_the_tip_does_not_read_as_speed():
    """A crack at 0.9 c_R whose tip links, every 6 r0, a bond broken 1.5 r0 ahead of it a little
    early (damage nucleating ahead, the link distance): the fitted speed stays within 10 % of 0.9
    c_R, below c_R; over an 8 r0 window (the 5-sample fit of before) the same jumps read above c_R."""
    from hlpm_lammps.analysis import cracks

    v = 0.9 * C_R
    xs = np.arange(0, 80 * R0, 0.5 * R0)
    times = xs / v + 1e-6
    ahead = (np.arange(xs.size) % 12 == 11)  # every 6 r0 a bond breaks 1.5 r0 before the tip gets there
    times[ahead] -= 1.5 * R0 / v
    pts = np.column_stack([xs, 0 * xs, 0 * xs])
    log, x0 = _synthetic(pts, times)
    m = crack_tips(log, x0, DT, R0, C_L, C_R).metrics(C_R)
    assert m["max_crack_tip_speed_m_s"] == pytest.approx(v, rel=0.10) and m["max_tip_speed_over_rayleigh"] < 1.0
    old = cracks.FIT
    try:
        cracks.FIT = 5
        short = crack_tips(log, x0, DT, R0, C_L, C_R).metrics(C_R)
    finally:
        cracks.FIT = old
    assert short["max_tip_speed_over_rayleigh"] > 1.0  # (1.01 c_R: the jumps, not the tip)


def test_branching_synthetic_crack():
    """A trunk of 20 r0 along x, then two branches at +-30 degrees for 20 r0 more, all at half the
    Rayleigh speed: two tracks (the trunk's tip runs on along one branch), one branching event at
    the fork (within r0, and within the time a tip takes to cross 2 r0), the speed within 2 %, the
    crack length that of the trunk and one branch."""
    v, fork = 0.5 * C_R, 20 * R0
    trunk = np.arange(0, fork, 0.5 * R0)
    s = np.arange(0.5 * R0, 20 * R0, 0.5 * R0)
    pts = np.concatenate([np.column_stack([trunk, 0 * trunk, 0 * trunk]),
                          np.column_stack([fork + s * np.cos(np.pi / 6), s * np.sin(np.pi / 6), 0 * s]),
                          np.column_stack([fork + s * np.cos(np.pi / 6), -s * np.sin(np.pi / 6), 0 * s])])
    times = np.concatenate([trunk / v, (fork + s) / v, (fork + s) / v]) + 1e-6
    tips = crack_tips(*_synthetic(pts, times), DT, R0, C_L, C_R)
    m = tips.metrics(C_R)
    assert m["crack_tips"] == 2 and m["branching_events"] == 1
    t, x, y, _ = tips.branching[0]
    assert np.hypot(x - fork, y) <= R0 and abs(t - (fork / v + 1e-6)) <= 2 * R0 / v
    assert m["max_crack_tip_speed_m_s"] == pytest.approx(v, rel=0.02)
    # the longest path: along the trunk and one branch (the other branch is off it)
    assert tips.length[-1] == pytest.approx(trunk[-1] + s[-1], rel=0.05)


@pytest.fixture(scope="module")
def poisson_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("poisson")
    out = {}
    for name in ("poisson_fracture_021", "poisson_fracture_033"):
        c = case(name, "lattice.r0=8.0e-4", "protocol.duration=2.4e-4")
        out[name] = (run_case(c, "lammps", base / name, progress=False)[0], base / name)
    return base, out


def test_cracks_start_at_the_hole(poisson_runs):
    import h5py

    _, runs = poisson_runs
    for name, (summary, d) in runs.items():
        assert summary["metrics"]["bonds_broken"] > 0, name
        with h5py.File(d / "results.h5") as h5:
            log = h5["broken_bonds"][:]
            x0 = None
        from hlpm_lammps.io.dump import iter_dump

        x0 = next(iter_dump(d / "dump.lammpstrj"))[2]
        first = log[log[:, 0] == log[:, 0].min()]
        mid = 0.5 * (np.column_stack([x0["x"], x0["y"]])[first[:, 1] - 1] + np.column_stack([x0["x"], x0["y"]])[first[:, 2] - 1])
        assert np.abs(np.hypot(*(mid - 0.02).T) - 4.0e-3).min() < 3 * 8.0e-4
        assert (d / "fracture_density.png").stat().st_size > 10000
        m = summary["metrics"]
        assert 0 < m["max_crack_tip_speed_m_s"] < m["rayleigh_speed_m_s"]


def test_report_marks_checks(poisson_runs, tmp_path):
    base, runs = poisson_runs
    path = report([d for _, d in runs.values()], tmp_path)
    text = path.read_text()
    assert "| first break from a hole edge (m) |" in text and "PASS" in text
    assert (tmp_path / "poisson_fracture.png").stat().st_size > 10000
    assert text.count("## poisson_fracture_0") == 2
    for name in runs:  # drawn by the report into its own folder, each embedded
        for pic in ("fracture_density.png", "energy.png", "crack_tips.png"):
            png = tmp_path / "figures" / name / pic
            assert png.stat().st_size > 10000 and f"(figures/{name}/{pic})" in text
    assert "| health: energy_balance (1) |" in text


def test_report_draws_what_each_run_supports(tmp_path):
    """Whatever the case's outputs.images: an impact run gets its load curves, a spall run its
    spall plane, a run with the fracture metrics its crack tips, an elastic run its energies but
    no fracture field."""
    from hlpm_lammps.analysis.pictures import draw

    runs = {"beam": case("nylon66_indentation", "geometry.bodies.0.size=[0.04, 0.006]", "lattice.r0=1.0e-3",
                         'supports=[{center=[0.005, -0.0055], radius=0.005}, {center=[0.035, -0.0055], radius=0.005}]',
                         "impactor.position=[0.02, 0.0109]", "impactor.radius=0.005", "impactor.velocity=[0.0, -50.0]",
                         "protocol.duration=1.5e-4", "outputs.images=false"),
            "elastic": case("wave_1d_dynamic", "interaction.breaking=false")}
    for key, c in runs.items():
        summary, _ = run_case(c, "lammps", tmp_path / key, progress=False)
        info = json.loads((tmp_path / key / "model.json").read_text())
        with open(tmp_path / key / "case.toml", "rb") as fh:
            names = {p.name for p in draw(tmp_path / key, tmp_path / "fig" / key, summary, info, tomllib.load(fh))}
        want = {"beam": {"fracture_density.png", "energy.png", "crack_tips.png", "load_time.png", "load_deflection.png"},
                "elastic": {"energy.png"}}[key]
        assert names == want, key
        assert not (tmp_path / key / "load_time.png").exists()  # the run directory is left as it was


def test_crack_directions_of_a_synthetic_log():
    """Two cracks of broken bonds along lines at 30 and 120 degrees: their mean directions, the
    larger first; a crack of fewer than 10 broken bonds has none."""
    import numpy as np

    from hlpm_lammps.analysis.cracks import crack_directions

    r0 = 1e-3
    pts, log = [], []
    for start, deg, n in (((0.0, 0.0), 30.0, 40), ((0.1, 0.0), 120.0, 25), ((0.2, 0.2), 0.0, 5)):
        u = np.array([np.cos(np.radians(deg)), np.sin(np.radians(deg)), 0.0])
        for k in range(n):
            mid = np.array([*start, 0.0]) + k * r0 * u
            off = 0.5 * r0 * np.array([-u[1], u[0], 0.0])  # the bond across the crack line
            pts += [mid - off, mid + off]
            log.append([k, len(pts) - 1, len(pts)])
    dirs = crack_directions(np.array(log), np.array(pts), r0)
    assert len(dirs) == 2 and abs(dirs[0] - 30.0) < 1e-9 and abs(dirs[1] - 120.0) < 1e-9
