"""Spall from flyer-plate impact (paper Section 4.2, docs/cases.md#spall-from-flyer-plate-impact)."""

import pytest

from hlpm_lammps.runner import run_case

from conftest import case

FLYER = 0.0020  # m
R0 = 2.0e-4


@pytest.fixture(scope="module")
def spall_base(tmp_path_factory):
    return tmp_path_factory.mktemp("spall")


@pytest.fixture(scope="module")
def spall_runs(spall_base):
    return {name: run_case(case(name), "lammps", spall_base / name, progress=False)[0]
            for name in ("spall_long_flyer", "spall_short_flyer")}


def test_report_draws_the_spall_plane(spall_runs, spall_base, tmp_path):
    """The spall cases set no outputs.images; the report draws their fracture field with the
    spall plane across it, at the measured depth inside the target's rear (bottom) face."""
    from hlpm_lammps.analysis.pictures import _spall_line
    from hlpm_lammps.analysis.report import report

    text = report([spall_base / "spall_long_flyer"], tmp_path).read_text()
    assert (tmp_path / "figures" / "spall_long_flyer" / "fracture_density.png").stat().st_size > 10000
    assert "(figures/spall_long_flyer/fracture_density.png)" in text
    d = spall_base / "spall_long_flyer"
    import json
    import tomllib

    info = json.loads((d / "model.json").read_text())
    with open(d / "case.toml", "rb") as fh:
        axis, y, _ = _spall_line(d, info, tomllib.load(fh), spall_runs["spall_long_flyer"]["metrics"]["spall_depth_m"])
    assert axis == 1 and y == pytest.approx(FLYER, abs=2 * R0)  # the target's rear face is y = 0


@pytest.mark.parametrize("name", ["spall_long_flyer", "spall_short_flyer"])
def test_spall_depth_is_flyer_thickness(spall_runs, name):
    m = spall_runs[name]["metrics"]
    assert m["spall_depth_m"] == pytest.approx(FLYER, abs=2 * R0)


def test_spall_time(spall_runs):
    """The reflected tension meets the release at the spall plane about (d_t + d_f)/c_L after impact
    (c_L = 4543 m/s plane stress: 1.94 us); impact itself starts when the 0.045 mm gap beyond the
    contact distance closes (0.17 us); the log resolves 5 steps (0.1 us)."""
    t = spall_runs["spall_long_flyer"]["metrics"]["spall_time_s"]
    assert 1.7e-6 < t - 0.17e-6 < 2.4e-6


def test_long_flyer_spalls_across_the_target(spall_runs):
    assert spall_runs["spall_long_flyer"]["metrics"]["spall_crack_length_m"] >= 0.9 * 0.052


@pytest.mark.xfail(strict=True, reason="paper: the short flyer's spall crack is shorter than the flyer (2.6 cm); "
                   "this model gives 3.2 cm: the band of the spall plane is damaged beyond the flyer's footprint")
def test_short_flyer_crack_shorter_than_flyer(spall_runs):
    assert spall_runs["spall_short_flyer"]["metrics"]["spall_crack_length_m"] < 0.026
