"""Spall from flyer-plate impact (paper Section 4.2, docs/cases.md#spall-from-flyer-plate-impact)."""

import pytest

from hlpm_lammps.runner import run_case

from conftest import case

FLYER = 0.0020  # m
R0 = 2.0e-4


@pytest.fixture(scope="module")
def spall_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("spall")
    return {name: run_case(case(name), "lammps", base / name, progress=False)[0]
            for name in ("spall_long_flyer", "spall_short_flyer")}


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
