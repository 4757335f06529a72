"""Velocity Verlet on both engines: harmonic-oscillator invariant, frequency, stability limit."""

import dataclasses
import math

import numpy as np
import pytest

from hlpm_lammps.case import CaseError
from hlpm_lammps.engines import get_engine
from hlpm_lammps.io.dump import read_series

from conftest import case, model

ENGINES = ["reference", "lammps"]


def oscillator(dt_fraction, n_steps=400):
    """Two-particle chain, left particle fixed, right one launched at 1 m/s: x'' = -(k/m) x."""
    # origin at -r0 puts the moving particle at x = 0, so its coordinate carries no offset round-off
    return model("wave_1d_dynamic", "geometry.bodies.0.size=[0.001]", "geometry.bodies.0.origin=[-0.001]",
                 'loads=[{kind="fixed", where="left"}, {kind="initial_velocity", where="right", velocity=[1.0, 0.0, 0.0]}]',
                 'outputs.probes=[{name="tip", at_frac=[1.0, 0.0]}]', "outputs.metrics=[]",
                 f"protocol.dt_safety={dt_fraction}", f"protocol.n_steps={n_steps}", "outputs.dump_every=100",
                 "interaction.breaking=false")


@pytest.mark.parametrize("engine", ENGINES)
def test_shadow_energy_invariant(engine, tmp_path):
    """H~ = m v^2/2 + k x^2 (1 - w^2 dt^2/4)/2 is conserved by velocity Verlet to round-off."""
    m = oscillator(0.8)
    get_engine(engine).run(m, tmp_path, progress=False)
    s = read_series(tmp_path / "series.dat")
    k, mass, dt = m.bond_types[0].k, m.mass, m.dt
    w = math.sqrt(k / mass)
    x, v = s["v_pr0ux"], s["v_pr0vx"]
    shadow = 0.5 * mass * v**2 + 0.5 * k * x**2 * (1 - (w * dt) ** 2 / 4)
    plain = 0.5 * mass * v**2 + 0.5 * k * x**2
    # round-off: the stretch r - r0 is a difference of numbers ~r0, so each force carries a relative
    # error ~eps r0 / A (A the amplitude); summed over the steps at worst linearly
    amp = np.max(np.abs(x))
    tol = len(x) * np.finfo(float).eps * m.r0 / amp
    assert tol < 1e-9
    assert np.max(np.abs(shadow / shadow[0] - 1)) < tol
    assert np.max(np.abs(plain / plain[0] - 1)) > 1e-3  # the plain energy is not the invariant
    # engine's own KE + PE equals the plain energy of the oscillator
    assert np.allclose(s["c_ekin"] + s["c_epot"], plain, rtol=1e-10)


@pytest.mark.parametrize("engine", ENGINES)
def test_numerical_frequency(engine, tmp_path):
    """Velocity Verlet oscillates at (2/dt) asin(w dt / 2): zero crossings of x(t) give it to 1e-6."""
    m = oscillator(0.8, n_steps=2000)
    get_engine(engine).run(m, tmp_path, progress=False)
    s = read_series(tmp_path / "series.dat")
    x = s["v_pr0ux"]
    w = math.sqrt(m.bond_types[0].k / m.mass)
    w_num = 2 / m.dt * math.asin(w * m.dt / 2)
    # the discrete solution is exactly x_n = A sin(w_num n dt): x_{n+1} + x_{n-1} = 2 cos(w_num dt) x_n
    c = np.sum(x[1:-1] * (x[2:] + x[:-2])) / (2 * np.sum(x[1:-1] ** 2))
    assert math.acos(c) / m.dt == pytest.approx(w_num, rel=1e-9)
    assert abs(w_num - w) / w > 1e-2  # the shift is resolved: this is not the continuous frequency


def test_chain_normal_modes():
    """Fixed-fixed chain of N free particles: w_n = 2 sqrt(k/m) sin(n pi / (2 (N + 1)))."""
    import scipy.linalg

    from hlpm_lammps.statics import stiffness_matrix

    m = model("wave_1d_dynamic", "geometry.bodies.0.size=[0.021]")
    K, _ = stiffness_matrix(m)
    K = K.toarray()[1:-1, 1:-1]  # both ends held
    w = np.sqrt(scipy.linalg.eigvalsh(K) / m.mass)
    N = len(w)
    n = np.arange(1, N + 1)
    k = m.bond_types[0].k
    assert np.allclose(w, 2 * math.sqrt(k / m.mass) * np.sin(n * math.pi / (2 * (N + 1))), rtol=1e-10)
    assert m.omega_max == pytest.approx(2 * math.sqrt(k / m.mass), rel=1e-15)


def _perturbed(dt_fraction, n_steps):
    m = model("wave_2d_dynamic", "geometry.bodies.0.size=[0.012, 0.008]", "loads=[]", "outputs.probes=[]",
              "outputs.metrics=[]", "interaction.breaking=false", f"protocol.n_steps={n_steps}",
              "outputs.dump_every=" + str(n_steps))
    rng = np.random.default_rng(1)
    x = m.positions + 1e-3 * m.r0 * rng.standard_normal(m.positions.shape) * [1, 1, 0]
    m = dataclasses.replace(m, positions=x, dt=dt_fraction * m.dt_stable)
    return m


def test_dt_below_limit_bounded_above_grows(tmp_path):
    """At 0.99 of 2/omega_max the lattice stays bounded for 4000 steps; at 1.05 it blows up."""
    ref = get_engine("reference")
    m = _perturbed(0.99, 4000)
    r = ref.run(m, tmp_path / "ok", progress=False)
    u0 = 1e-3 * m.r0
    assert np.max(np.abs(r.positions - m.positions)) < 50 * u0
    m = _perturbed(1.05, 4000)
    with np.errstate(all="ignore"):
        r = ref.run(m, tmp_path / "bad", progress=False)
    assert not np.all(np.abs(r.positions - m.positions) < 1e3 * u0)


def test_dt_above_limit_refused():
    m = model("wave_2d_dynamic")
    with pytest.raises(CaseError, match="stability limit"):
        case_ = case("wave_2d_dynamic", f"protocol.dt={1.001 * m.dt_stable}")
        from hlpm_lammps import build_model

        build_model(case_)
    ok = case("wave_2d_dynamic", f"protocol.dt={0.99 * m.dt_stable}")
    from hlpm_lammps import build_model

    assert build_model(ok).dt == pytest.approx(0.99 * m.dt_stable)
