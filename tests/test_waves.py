"""Wave propagation (paper Section 4.1, docs/cases.md#wave-propagation) against lattice and continuum theory."""

import math

import h5py
import numpy as np
import pytest

from hlpm_lammps.analysis.waves import arrival_time, median
from hlpm_lammps.runner import run_case

from conftest import case

C_BAR = math.sqrt(3.0e9 / 1140.0)  # 1622.2 m/s
C_L_PLANE_STRESS = math.sqrt(3.0e9 / (1140.0 * (1 - 1 / 9)))  # 1720.6 m/s


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("waves")
    out = {}
    for name in ("wave_1d_dynamic", "wave_1d_kinematic", "wave_2d_dynamic", "wave_2d_kinematic"):
        summary, _ = run_case(case(name), "lammps", base / name, progress=False)
        out[name] = (summary, base / name)
    return out


@pytest.mark.parametrize("name", ["wave_1d_dynamic", "wave_1d_kinematic"])
def test_1d_speed_is_bar_speed(runs, name):
    """1D chain: the front moves at r0 sqrt(k/m) = sqrt(E/rho) = 1622 m/s, within 2 %."""
    c = runs[name][0]["metrics"]["wave_speed_m_s"]
    assert c == pytest.approx(C_BAR, rel=0.02)


@pytest.mark.parametrize("name", ["wave_2d_dynamic", "wave_2d_kinematic"])
def test_2d_strip_speed_between_bar_and_plane_stress(runs, name):
    """A 15-row strip carries the pulse between the bar speed and plane-stress c_L (1720.6 m/s)."""
    c = runs[name][0]["metrics"]["wave_speed_m_s"]
    assert 0.99 * C_BAR <= c <= C_L_PLANE_STRESS


def test_1d_step_load_particle_velocity(runs):
    """97.8 MPa step: particle velocity behind the front sigma / sqrt(E rho) = 52.9 m/s, within 2 %."""
    _, d = runs["wave_1d_dynamic"]
    with h5py.File(d / "results.h5") as h5:
        t = h5["series/time_s"][:]
        v = h5["probes/L2/vx_m_s"][:]
    t2 = runs["wave_1d_dynamic"][0]["metrics"]["arrival_L2_s"]
    L = 0.127
    window = (t > t2 + 0.1 * L / C_BAR) & (t < t2 + 0.9 * L / C_BAR)  # before the wall's reflection returns
    assert np.mean(v[window]) == pytest.approx(97.8e6 / math.sqrt(3.0e9 * 1140.0), rel=0.02)


def test_kinematic_amplitude_grows_after_reflection(runs):
    """Kinematic load (paper Fig. 16, docs/cases.md#wave-propagation): the driven end keeps pushing, so the L/2 displacement grows
    after each reflection at the fixed end."""
    _, d = runs["wave_1d_kinematic"]
    with h5py.File(d / "results.h5") as h5:
        t = h5["series/time_s"][:]
        u = h5["probes/L2/ux_m"][:]
    L, c = 0.127, C_BAR
    t_back = 1.5 * L / c  # the reflected front passes the L/2 probe again
    before = u[(t > 0.5 * L / c) & (t < t_back)]
    after = u[(t > t_back + 0.05 * L / c)]
    assert after.max() > before.max()
    # after the wall's reflection passes, the probe is at rest on average (v_incident - v_incident)
    # until the front re-reflected at the piston arrives at 2.5 L / c; the lattice's ringing is zero-mean
    w = (t > t_back + 0.1 * L / c) & (t < 2.4 * L / c)
    mean_v = (u[w][-1] - u[w][0]) / (t[w][-1] - t[w][0])
    assert abs(mean_v) < 0.05 * 60.0
    # while the incident front passes, it moves at the piston speed
    w = (t > 0.5 * L / c + 0.1 * L / c) & (t < t_back - 0.1 * L / c)
    assert (u[w][-1] - u[w][0]) / (t[w][-1] - t[w][0]) == pytest.approx(60.0, rel=0.05)


def test_2d_strip_breaks_only_after_wall_reflection(runs):
    """eps_max = 0.02 is a tension limit: no bond breaks while the incident compressive wave
    crosses the strip; after the wall doubles the compression, the lateral (Poisson) tension
    2 nu 0.033 = 0.022 exceeds eps_max and bonds fail near the wall."""
    summary, d = runs["wave_2d_dynamic"]
    with h5py.File(d / "results.h5") as h5:
        t = h5["series/time_s"][:]
        nb = h5["series/bonds_broken"][:]
    assert summary["bonds_broken"] > 0
    t_first = t[np.argmax(nb > 0)]
    assert t_first > 0.127 / C_L_PLANE_STRESS


def test_arrival_time_is_the_front_midpoint():
    """A smooth step with ringing: arrival = where v first reaches half the plateau."""
    t = np.linspace(0, 1, 10001)
    v = 0.5 * (1 + np.tanh((t - 0.3) / 0.01)) * (1 + 0.1 * np.sin(200 * t) * np.exp(-(t - 0.3) * 5) * (t > 0.3))
    assert arrival_time(t, v, 1.0) == pytest.approx(0.3, abs=2e-4)
    assert arrival_time(t, 2.5 * v, 1.0) == pytest.approx(0.3, abs=2e-4)  # amplitude-free
    assert arrival_time(t, -v, 1.0) == pytest.approx(0.3, abs=2e-4)  # sign-free


@pytest.mark.parametrize("n", [1, 2, 7, 10])
def test_median_is_numpys(n):
    a = np.random.default_rng(n).normal(size=n)
    assert median(a) == np.median(a)
