"""Geometry with holes, fracture metrics, images and the report."""

import json
import tomllib

import numpy as np
import pytest

from hlpm_lammps.analysis.fracture import crack_growth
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


def test_crack_speed_of_a_synthetic_crack():
    """A crack that breaks one bond every 10 steps along a row of spacing r0: it advances r0 per
    10 steps; logged in bins of 50 steps, 5 r0 per bin -> speed r0 / (10 dt).  A second crack
    nucleating far away does not count as growth."""
    r0, dt = 1e-3, 1e-7
    n = 40
    x0 = np.zeros((2 * n + 2, 3))
    x0[: n + 1, 0] = r0 * np.arange(n + 1)
    x0[n + 1:, 0] = 0.5 + r0 * np.arange(n + 1)
    log = np.array([(10 * (i + 1), i + 1, i + 2) for i in range(n)]
                   + [(200, n + 2, n + 3)], np.int64)
    out = crack_growth(log, x0, dt, 50, r0)
    assert out["crack_initiation_time_s"] == pytest.approx(10 * dt)
    assert out["max_crack_speed_m_s"] == pytest.approx(5 * r0 / (50 * dt), rel=1e-9)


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
        v = summary["metrics"]["max_crack_speed_m_s"]
        assert 0 < v < 1720.0  # below the wave speed of the material


def test_report_marks_checks(poisson_runs, tmp_path):
    base, runs = poisson_runs
    path = report([d for _, d in runs.values()], tmp_path)
    text = path.read_text()
    assert "| first break from a hole edge (m) |" in text and "PASS" in text
    assert (tmp_path / "poisson_fracture.png").stat().st_size > 10000
    assert text.count("## poisson_fracture_0") == 2
    for name in runs:  # drawn by the report into its own folder, each embedded
        for pic in ("fracture_density.png", "energy.png"):
            png = tmp_path / "figures" / name / pic
            assert png.stat().st_size > 10000 and f"(figures/{name}/{pic})" in text
    assert "| health: energy_balance (1) |" in text


def test_report_draws_what_each_run_supports(tmp_path):
    """Whatever the case's outputs.images: an impact run gets its load curves, a spall run its
    spall plane, an elastic run its energies but no fracture field."""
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
        want = {"beam": {"fracture_density.png", "energy.png", "load_time.png", "load_deflection.png"},
                "elastic": {"energy.png"}}[key]
        assert names == want, key
        assert not (tmp_path / key / "load_time.png").exists()  # the run directory is left as it was
