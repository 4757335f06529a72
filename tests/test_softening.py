"""Softening bonds (interaction.failure = "softening", docs/physics.md#fracture-energy): the law on
one bond of the reference engine against its closed form (elastic rise, linear softening,
unloading and reloading along the secant, compression unaffected, no healing), the dissipation a
quasi-static pull counts against the triangle's area, and the mapping from G_c."""

import math

import numpy as np
import pytest

from hlpm_lammps import fracture_energy as fe
from hlpm_lammps.case import CaseError
from hlpm_lammps.forces import BondForces

from conftest import model

CHAIN = ("wave_1d_dynamic", "interaction.failure='softening'")  # the wave polymer chain: E 3 GPa, eps_max 0.02, r0 1 mm


def _chain(g_c):
    return model(*CHAIN, f"material.G_c={g_c}")


def _one_bond(m):
    """The chain's first bond alone, at its rest length along x: (BondForces on 2 particles, x)."""
    b = BondForces(m)
    b.pairs, b.btype = b.pairs[:1], b.btype[:1]
    for name in ("K", "r0", "d0", "df", "h"):
        setattr(b, name, getattr(b, name)[:1])
    b.n = 2
    b._index()
    x = np.zeros((2, 3))
    x[1, 0] = b.r0[0]
    return b, x


def _pull(b, x, dr):
    """Bond 0 at stretch dr (m), quasi-statically (no velocities): (fbond x r = the force, N; energy J)."""
    x = x.copy()
    x[1, 0] = b.r0[0] + dr
    f = np.zeros((2, 3))
    u = b.compute(x, f)
    return -f[1, 0], u  # the tension (the force on particle 1 pulls it back: f[1] < 0)


def test_the_law_of_one_bond():
    m = _chain(g_c=1500.0)
    bt = m.bond_types[0]
    k, (d0, df) = bt.k, bt.softening
    b, x = _one_bond(m)
    assert df > 2 * d0 and bt.r_break == pytest.approx(bt.r0 + df, rel=1e-15)
    # elastic rise, to the peak k d0
    assert _pull(b, x, 0.5 * d0)[0] == pytest.approx(k * 0.5 * d0, rel=1e-12)
    peak, _ = _pull(b, x, d0)
    assert peak == pytest.approx(k * d0, rel=1e-12) and b.h[0] <= d0 * (1 + 1e-12)  # (at most round-off past the peak)
    # on the softening branch the force follows the envelope k d0 (df - h) / (df - d0)
    h = 0.5 * (d0 + df)
    envelope = k * d0 * (df - h) / (df - d0)
    force, u = _pull(b, x, h)
    reached = b.h[0]  # (h itself, to round-off: the stretch is (r0 + h) - r0)
    assert force == pytest.approx(envelope, rel=1e-9) and reached == pytest.approx(h, rel=1e-9)
    assert u == pytest.approx(0.5 * envelope * h, rel=1e-9)  # along the secant: (1/2) s h^2, s = envelope / h
    # unloading and reloading run along the secant, with no healing
    for back in (0.75 * h, 0.25 * h, 0.9 * h):
        force, _ = _pull(b, x, back)
        assert force == pytest.approx(envelope / h * back, rel=1e-9) and b.h[0] == reached
    # compression: the undamaged stiffness
    assert _pull(b, x, -0.3 * d0)[0] == pytest.approx(-k * 0.3 * d0, rel=1e-12)
    # past df: no tension at all
    assert _pull(b, x, 1.2 * df)[0] == 0.0 and _pull(b, x, 0.5 * d0)[0] == 0.0


def test_a_quasi_static_pull_dissipates_the_triangle():
    """Pulled to h and released (no velocities: no half-kick term), a bond has dissipated the work
    along the envelope less what the secant holds: the triangle between 0, the peak (d0, k d0) and
    (h, F(h)), (1/2) (h k d0 - d0 F(h)); at df, all of it, (1/2) k d0 df. Each force pass counts the
    secant's drop at the stretch where it drops, (1/2) (s_old - s_new) dr^2: one jump from 0 to h
    counts K h^2 - (1/2) s(h) h^2 exactly; a ramp of n steps approaches the triangle to first order
    in the step (its error halves when n doubles)."""
    m = _chain(g_c=1500.0)
    k, (d0, df) = m.bond_types[0].k, m.bond_types[0].softening
    h = 0.5 * (d0 + df)
    envelope = k * d0 * (df - h) / (df - d0)
    b, x = _one_bond(m)
    _pull(b, x, h)
    dr = b.h[0]
    s_h = 2.0 * b.K[0] * d0 * (df - dr) / (dr * (df - d0))
    assert b.dissipated == pytest.approx(b.K[0] * dr * dr - 0.5 * s_h * dr * dr, rel=1e-12)
    errors = []
    for n in (2001, 4001):
        b, x = _one_bond(m)
        for step in np.linspace(0.0, h, n):
            _pull(b, x, step)
        _pull(b, x, 0.0)
        errors.append(b.dissipated / (0.5 * (h * k * d0 - d0 * envelope)) - 1)
    assert 0 < errors[1] < 1e-3 and errors[0] / errors[1] == pytest.approx(2.0, rel=0.05)
    b, x = _one_bond(m)
    _pull(b, x, 1.5 * df)
    assert b.dissipated == pytest.approx(b.K[0] * (b.h[0]) ** 2, rel=1e-12)  # past df: the whole elastic energy at once


def test_the_strains_follow_G_c():
    """eps_0 = the material's failure strain; a straight crack's bonds dissipate C eps_0 eps_f = G_c."""
    m = _chain(g_c=1500.0)
    lat = m.case.lattice
    c = fe.energy_coefficient(m.law, lat)
    eps0 = 0.02  # (the preset's eps_max)
    d0, df = m.bond_types[0].softening
    assert d0 == pytest.approx(eps0 * lat.r0, rel=1e-15)
    assert c * eps0 * (df / lat.r0) == pytest.approx(1500.0, rel=1e-12)
    assert c == pytest.approx(0.5 * m.bond_types[0].k * lat.r0 ** 2 / lat.area, rel=1e-12)  # chain: 1 / A


def test_softening_refusals():
    m = _chain(g_c=1500.0)
    lat = m.case.lattice
    c = fe.energy_coefficient(m.law, lat)
    eps0 = 0.02  # (the preset's eps_max)
    too_little = 0.9 * c * eps0 * eps0  # the elastic energy at the peak alone would pass it
    with pytest.raises(CaseError, match=r"^interaction\.failure = 'softening': at r0 = .* no softening branch is left"):
        _chain(g_c=too_little)
    with pytest.raises(CaseError, match=r"^interaction\.failure = 'softening': G_c = .* above 1 "):
        _chain(g_c=1.5 * c * eps0)
    with pytest.raises(CaseError, match=r"needs the peak strain \(material\.sigma_ts or eps_max\) and the fracture energy"):
        model("wave_1d_dynamic", "interaction.failure='softening'")
    with pytest.raises(CaseError, match=r"needs a law of harmonic bonds .*'lj'"):
        model("wave_2d_dynamic", "interaction.failure='softening'", "material.G_c=200", "interaction.law='lj'")
    assert math.isfinite(c)
