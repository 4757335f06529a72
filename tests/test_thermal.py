"""Thermal conduction kernel (thermal.py) against closed forms (docs/physics.md#thermal-lattice).

Material: calcite-like, kappa 3.6 W/m K, rho 2710 kg/m^3, C 820 J/kg K (D = kappa / (rho C)
= 1.62e-6 m^2/s); r0 = 0.1 mm, thickness 0.1 mm."""

import math

import numpy as np
import pytest
from scipy.special import erfc

from hlpm_lammps import lattice
from hlpm_lammps.thermal import Conduction, conductances, laplacian, stable_dt

KAPPA, RHO, C = 3.6, 2710.0, 820.0
# the test decks' start: the triangular plate's data.lmp with a per-atom temperature d_T
DECK_HEAD = """units si
dimension 2
boundary s s p
atom_style angle
atom_modify map array sort 0 0.0
newton on
fix Tp all property/atom d_T ghost yes
read_data data.lmp
"""
D = KAPPA / (RHO * C)
R0, H = 1e-4, 1e-4


def chain(n):
    area = R0 * R0
    pairs = np.column_stack([np.arange(n - 1), np.arange(1, n)])
    g = np.full(n - 1, conductances("chain", KAPPA, R0, (1.0,), area=area)[0])
    mC = np.full(n, RHO * area * R0 * C)
    return pairs, g, mC


def triangular(size):
    x = lattice.sites("triangular", R0, size)
    pairs, _ = lattice.bonds("triangular", R0, x)
    g = np.full(len(pairs), conductances("triangular", KAPPA, R0, (1.0,), thickness=H)[0])
    mC = np.full(len(x), RHO * math.sqrt(3) / 2 * R0 * R0 * H * C)
    return x, pairs, g, mC


def test_adiabatic_heating():
    """No bonds, a source P_d V per particle: dT/dt = P_d / (rho C), to 1e-6 (forward Euler is
    exact for a constant rate; the bound is round-off over 1000 steps)."""
    P, V = 2.0e9, R0 ** 3  # W/m^3, m^3
    c = Conduction(np.full(5, 300.0), np.zeros((0, 2)), np.zeros(0), np.full(5, RHO * V * C), source=np.full(5, P * V))
    for _ in range(1000):
        c.step(1e-4)
    expect = 300.0 + P / (RHO * C) * 0.1
    assert np.max(np.abs(c.T - expect)) / (expect - 300.0) < 1e-6


def test_stability_limit_of_the_bond_graphs():
    """2 m C / (G lambda_max): lambda_max -> 4 (chain), 9 (triangular) on large lattices (the
    finite lattices' own eigenvalue lies a little below)."""
    pairs, g, mC = chain(400)
    assert stable_dt(400, pairs, g, mC) == pytest.approx(2 * mC[0] / (4 * g[0]), rel=1e-3)
    x, pairs, g, mC = triangular((40 * R0, 40 * R0, 0.0))
    assert stable_dt(len(x), pairs, g, mC) == pytest.approx(2 * mC[0] / (9 * g[0]), rel=0.02)


def test_steady_linear_profile():
    """Both ends held at 300 K and 400 K: the chain relaxes to the linear profile, to 1e-6."""
    n = 21
    pairs, g, mC = chain(n)
    T = np.full(n, 300.0)
    T[-1] = 400.0
    held = np.zeros(n, bool)
    held[[0, -1]] = True
    c = Conduction(T, pairs, g, mC, held=held)
    dt = 0.5 * stable_dt(n, pairs, g, mC)
    for _ in range(20000):
        c.step(dt)
    assert np.max(np.abs(c.T - np.linspace(300.0, 400.0, n))) < 1e-6 * 100.0


def test_step_temperature_on_a_half_space():
    """The end of a long chain held at 400 K from t = 0 (300 K elsewhere): T = T0 + (Ts - T0)
    erfc(x / (2 sqrt(D t))) within 1e-3 of Ts - T0 once the front has spread over ~20 r0 (the
    issue asks 1 %; the lattice's error is O((r0 / L)^2), forward Euler's O(dt / t): measured
    1.4e-4)."""
    n = 600
    pairs, g, mC = chain(n)
    T = np.full(n, 300.0)
    T[0] = 400.0
    held = np.zeros(n, bool)
    held[0] = True
    c = Conduction(T, pairs, g, mC, held=held)
    dt = 0.2 * stable_dt(n, pairs, g, mC)
    t_end = (20 * R0) ** 2 / (4 * D)
    steps = int(round(t_end / dt))
    for _ in range(steps):
        c.step(dt)
    x = R0 * np.arange(n)
    expect = 300.0 + 100.0 * erfc(x / (2 * np.sqrt(D * steps * dt)))
    assert np.max(np.abs(c.T - expect)) < 1e-3 * 100.0


def test_pulse_spreads_isotropically_at_the_continuum_diffusivity():
    """A heat pulse at the centre of a triangular plate: equal second moments along x and y, each
    growing as 2 D t, to 1e-8 (the issue asks 1 % and 2 %: on a lattice the pulse has not left,
    forward Euler moves the second moments exactly, so only round-off is left; measured 5e-14 and
    8e-13)."""
    x, pairs, g, mC = triangular((60 * R0, 60 * R0 * math.sqrt(3) / 2 * 1.16, 0.0))
    (mx, my, _), t = _pulse_moments(x, pairs, g, mC, 4 * R0)
    assert mx == pytest.approx(my, rel=1e-8)
    assert mx == pytest.approx(2 * D * t, rel=1e-8)


def _pulse_moments(x, pairs, g, mC, spread):
    """A unit heat pulse at the lattice's centre, run until sqrt(2 D t) ~ spread at a quarter of
    the stability limit: (its second moments along x, y, z, the time t)."""
    centre = np.argmin(np.linalg.norm(x - x.mean(axis=0), axis=1))
    T = np.zeros(len(x))
    T[centre] = 1.0
    c = Conduction(T, pairs, g, mC)
    dt = 0.25 * stable_dt(len(x), pairs, g, mC)
    steps = int(round(spread ** 2 / (2 * D) / dt))
    for _ in range(steps):
        c.step(dt)
    w = c.T / c.T.sum()
    d = x - x[centre]
    return [float(w @ d[:, a] ** 2) for a in range(3)], steps * dt


def test_broken_bond_conducts_nothing():
    """A chain cut in the middle: no heat crosses; the hot half keeps its heat."""
    pairs, g, mC = chain(10)
    T = np.r_[np.full(5, 400.0), np.full(5, 300.0)]
    c = Conduction(T, pairs, g, mC)
    c.remove(np.arange(len(pairs)) != 4)
    for _ in range(2000):
        c.step(0.5 * stable_dt(10, c.pairs, c.g, mC))
    np.testing.assert_allclose(c.T[:5], 400.0, rtol=1e-12)
    np.testing.assert_allclose(c.T[5:], 300.0, rtol=1e-12)
    L = laplacian(10, c.pairs, c.g)
    assert abs(L.sum()) < 1e-12  # rows sum to zero: heat is conserved by the bonds


def _plate(*extra):
    from conftest import model

    return model("wave_2d_dynamic", "loads=[]", "outputs.probes=[]", "outputs.metrics=[]", "interaction.breaking=false",
                 "geometry.bodies.0.size=[0.012, 0.008]", *extra)


def test_free_uniform_heating_leaves_no_stress():
    """A free plate heated uniformly by dT: at positions scaled by 1 + alpha dT every force is
    zero (to round-off), so its equilibrium strain is alpha dT exactly and its stress zero."""
    from hlpm_lammps.forces import ForceField
    from hlpm_lammps.thermal import expanded_rest_lengths

    m = _plate()
    alpha, dT = 1.0e-5, 200.0
    field = ForceField(m)
    T = np.full(m.n_particles, 300.0 + dT)
    field.bonds.r0 = expanded_rest_lengths(field.bonds.r0, alpha, T, field.bonds.pairs, 300.0)
    x = m.positions * (1 + alpha * dT)
    f, _ = field.compute(x)
    k = m.bond_types[0].k
    assert np.max(np.abs(f)) < 1e-9 * k * m.r0 * alpha * dT


def test_held_plate_heated_carries_the_plane_stress_thermal_stress():
    """The same plate held at its size and heated by dT: the bonds' virial stress of each interior
    particle, (rho / m) sum over its bonds of f r n n / 2, is -E alpha dT / (1 - nu) in x and y and
    zero in shear (plane stress; the alpha lattice's nu = 1/3), to 1e-9."""
    from hlpm_lammps.forces import ForceField
    from hlpm_lammps.thermal import expanded_rest_lengths

    m = _plate()
    alpha, dT = 1.0e-5, 200.0
    field = ForceField(m)
    b = field.bonds
    b.r0 = expanded_rest_lengths(b.r0, alpha, np.full(m.n_particles, 300.0 + dT), b.pairs, 300.0)
    x = m.positions
    d = x[b.pairs[:, 1]] - x[b.pairs[:, 0]]
    r = np.linalg.norm(d, axis=1)
    tension = 2.0 * b.K * (r - b.r0)  # bond_style harmonic: F = 2 K (r - r0), > 0 pulling
    # per-particle virial: half of each of its bonds' f r n n over its own volume m / rho
    w = (tension * r)[:, None, None] * np.einsum("ka,kb->kab", d / r[:, None], d / r[:, None])
    per = np.zeros((m.n_particles, 3, 3))
    np.add.at(per, b.pairs[:, 0], 0.5 * w)
    np.add.at(per, b.pairs[:, 1], 0.5 * w)
    lo, hi = x.min(axis=0) + 3 * m.r0, x.max(axis=0) - 3 * m.r0
    inner = np.all((x[:, :2] > lo[:2]) & (x[:, :2] < hi[:2]), axis=1)
    sigma = per[inner].mean(axis=0) / (m.mass / m.case.material.rho)
    E, nu = m.case.material.E, 1.0 / 3.0
    expect = -E * alpha * dT / (1 - nu)
    assert sigma[0, 0] == pytest.approx(expect, rel=1e-9) and sigma[1, 1] == pytest.approx(expect, rel=1e-9)
    assert abs(sigma[0, 1]) < 1e-9 * abs(expect)


def test_convection_to_a_gas():
    """One particle, h_c A (T_gas - T): Newton's cooling, T_gas + (T0 - T_gas) exp(-t / tau),
    tau = m C / (h_c A), within 1e-3 of the jump at dt = tau / 1000 (forward Euler's error,
    t / (2 tau) x dt / tau x exp(-t / tau) at most, 2e-4 here)."""
    mC, hA = RHO * R0 ** 3 * C, 25.0 * R0 ** 2
    c = Conduction([1000.0], np.zeros((0, 2)), np.zeros(0), [mC], convection=[hA], gas_T=300.0)
    tau = mC / hA
    for _ in range(2000):
        c.step(tau / 1000)
    assert c.T[0] == pytest.approx(300.0 + 700.0 * math.exp(-2.0), abs=1e-3 * 700.0)


def test_cubic_lattice_conducts_at_the_continuum_diffusivity():
    """cubic_fd with G = kappa r0 / 5 on both shells (6 neighbours at r0, 12 at sqrt 2 r0): a pulse
    spreads with equal second moments along x, y, z, each growing as 2 D t (to 1e-8, exact as on
    the triangular lattice), and the stability limit is 2 m C / (24 G) (to 2 % on a 12^3 block)."""
    x = lattice.sites("cubic_fd", R0, (12 * R0, 12 * R0, 12 * R0))
    pairs, _ = lattice.bonds("cubic_fd", R0, x)
    g = np.full(len(pairs), conductances("cubic_fd", KAPPA, R0, (1.0, math.sqrt(2)))[0])
    mC = np.full(len(x), RHO * R0 ** 3 * C)
    assert stable_dt(len(x), pairs, g, mC) == pytest.approx(2 * mC[0] / (24 * g[0]), rel=0.02)
    m2, t = _pulse_moments(x, pairs, g, mC, 1.0 * R0)
    assert m2[0] == pytest.approx(m2[1], rel=1e-8) and m2[0] == pytest.approx(m2[2], rel=1e-8)
    assert m2[0] == pytest.approx(2 * D * t, rel=1e-8)


class _Pulse:
    """The plate with a heat pulse at its centre for fix hlpm/conduct (no mechanics, 200 steps):
    its model, conductance G, heat capacity mC, step dt and the pulse's particle."""

    STEPS = 200

    def __init__(self):
        from hlpm_lammps.thermal import conductances

        self.m = m = _plate()
        self.n, self.x = m.n_particles, m.positions
        self.G = conductances("triangular", KAPPA, m.r0, (1.0,), thickness=m.thickness)[0]
        self.mC = m.mass * C
        self.dt = float(0.25 * stable_dt(self.n, m.bonds, np.full(len(m.bonds), self.G), np.full(self.n, self.mC)))
        self.centre = int(np.argmin(np.linalg.norm(self.x - self.x.mean(axis=0), axis=1)))

    def conduct_fix(self):
        return f"fix cond all hlpm/conduct 1 {self.dt!r} {self.mC!r} {self.G!r}"

    def lammps(self, folder, edit=lambda deck: deck, ranks=1):
        """Temperatures (K, by id) after the steps of the deck (passed through ``edit`` first),
        run by the environment's lmp (under mpiexec with ranks > 1)."""
        from conftest import run_lmp
        from hlpm_lammps.io.lammps_data import write_data

        write_data(self.m, folder / "data.lmp")
        (folder / "in.lmp").write_text(edit(DECK_HEAD + f"""bond_style zero
bond_coeff *
special_bonds lj/coul 0 1 1
comm_modify cutoff {3 * self.m.r0}
set group all d_T 0.0
set atom {self.centre + 1} d_T 1.0
{self.conduct_fix()}
run {self.STEPS}
write_dump all custom T.dump id d_T modify sort id format float %.17g
"""))
        run_lmp(folder, ranks)
        rows = np.loadtxt(folder / "T.dump", skiprows=9)
        T = np.empty(self.n)
        T[rows[:, 0].astype(int) - 1] = rows[:, 1]
        return T

    def reference(self, **options):
        """thermal.Conduction's temperatures after the same steps (options: its sources, convection)."""
        start = np.zeros(self.n)
        start[self.centre] = 1.0
        c = Conduction(start, self.m.bonds, np.full(len(self.m.bonds), self.G), np.full(self.n, self.mC), **options)
        for _ in range(self.STEPS):
            c.step(self.dt)
        return c.T


@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_lammps_conducts_as_the_reference_kernel(ranks, tmp_path):
    """fix hlpm/conduct (the plugin's) on the triangular plate, no mechanics: a heat pulse after
    200 steps has the temperatures thermal.Conduction gives, to 1e-12 of the peak (the same
    forward-Euler sum in another order; measured 2e-16, serial and on 2 ranks)."""
    p = _Pulse()
    expect = p.reference()
    assert expect.max() < 0.5 and np.count_nonzero(expect > 1e-6) > 50  # it spread
    assert np.max(np.abs(p.lammps(tmp_path, ranks=ranks) - expect)) <= 1e-12 * expect.max()


def test_lammps_thermal_bonds_push_as_the_reference_kernel(tmp_path):
    """bond_style hlpm/thermal (the plugin's) on the plate with a random temperature field: the
    forces at step 0 equal the reference force field's with thermal.expanded_rest_lengths, to
    1e-10 of the largest."""
    from contextlib import chdir

    from hlpm_lammps.engines.lammps import new_lammps
    from hlpm_lammps.forces import ForceField
    from hlpm_lammps.io.lammps_data import write_data
    from hlpm_lammps.thermal import expanded_rest_lengths

    m = _plate()
    n, alpha, bt = m.n_particles, 1.0e-5, m.bond_types[0]
    T = 300.0 + 400.0 * np.random.default_rng(3).random(n)
    write_data(m, tmp_path / "data.lmp")
    lmp = new_lammps()
    try:
        with chdir(tmp_path):  # the test's own deck names its files relatively
            lmp.commands_string(DECK_HEAD + f"""
bond_style hlpm/thermal
bond_coeff 1 {bt.k / 2.0!r} {bt.r0!r} {alpha!r} 300.0
special_bonds lj/coul 0 1 1
comm_modify cutoff {3 * m.r0}
""")
            for i in range(n):
                lmp.command(f"set atom {i + 1} d_T {float(T[i])!r}")
            lmp.command("run 0 post no")
            f_lmp = np.array(lmp.gather_atoms("f", 1, 3), float).reshape(n, 3)
    finally:
        lmp.close()
    field = ForceField(m)
    field.bonds.r0 = expanded_rest_lengths(field.bonds.r0, alpha, T, field.bonds.pairs, 300.0)
    f_ref, _ = field.compute(m.positions)
    assert np.max(np.abs(f_ref)) > 0
    assert np.max(np.abs(f_lmp - f_ref[:n])) <= 1e-10 * np.max(np.abs(f_ref))


def test_lammps_source_heats_as_the_reference_kernel(tmp_path):
    """fix hlpm/conduct ... source Q on half of the plate (its left half absorbs, as a phase
    would): after 200 steps the temperatures equal thermal.Conduction's with the same sources,
    to 1e-12 of the rise, and the heat held is the pulse's plus what the sources gave (the plate
    is insulated)."""
    p = _Pulse()
    Q = 1e-3  # W per particle
    half = float(p.x[:, 0].mean())
    left = p.x[:, 0] < half
    T = p.lammps(tmp_path, lambda deck: deck.replace(p.conduct_fix(), "\n".join([
        f"region lefthalf block INF {half!r} INF INF INF INF units box",
        "group absorbing region lefthalf",
        p.conduct_fix(),
        f"fix heat absorbing hlpm/conduct 1 {p.dt!r} {p.mC!r} 0.0 source {Q!r}"])))
    expect = p.reference(source=np.where(left, Q, 0.0))
    rise = p.STEPS * p.dt * Q / p.mC
    assert np.max(np.abs(T - expect)) <= 1e-12 * rise
    # an insulated plate: the heat held is the pulse's plus what the sources gave, exactly
    assert np.sum(p.mC * T) == pytest.approx(p.mC * 1.0 + p.STEPS * p.dt * Q * np.count_nonzero(left), rel=1e-12)


def test_lammps_convection_as_the_reference_kernel(tmp_path):
    """fix hlpm/conduct ... convection d_hA T_gas, hA a per-atom property set on the plate's left
    edge (a face exposed to hot gas), so one fix takes every flux of a step from the same
    temperatures: after 200 steps the temperatures equal thermal.Conduction's with the same
    convection, to 1e-12 of the gas temperature."""
    p = _Pulse()
    hA, gas = 25.0 * p.m.r0 * p.m.thickness, 1200.0
    bound = float(p.x[:, 0].min() + 0.25 * p.m.r0)
    edge = p.x[:, 0] < bound

    def edit(deck):
        deck = deck.replace("fix Tp all property/atom d_T ghost yes",
                            "fix Tp all property/atom d_T ghost yes\nfix hA all property/atom d_hA")
        return deck.replace(p.conduct_fix(), "\n".join([
            f"region edge block INF {bound!r} INF INF INF INF units box",
            "group exposed region edge",
            f"set group exposed d_hA {hA!r}",
            f"{p.conduct_fix()} convection d_hA {gas!r}"]))

    T = p.lammps(tmp_path, edit)
    expect = p.reference(convection=np.where(edge, hA, 0.0), gas_T=gas)
    assert expect[edge].min() > 1.0  # the gas heated the exposed edge
    assert np.max(np.abs(T - expect)) <= 1e-12 * gas
