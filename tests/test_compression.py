"""Compressive failure: a bond breaks when it is shorter than r0 (1 - eps_compression).

fix hlpm/break's compress (and angles, for the angle limits) checks at every check step, after the
drift, with the stretch check; the reference engine's break_bonds at the same point.
"""

import math

import numpy as np
import pytest

from hlpm_lammps.case import CaseError
from hlpm_lammps.engines import get_engine
from hlpm_lammps.io.dump import read_series

from conftest import broken, model, run_both

ENGINES = ["reference", "lammps"]
EPS_C = 0.01


def _pair(v0):
    """Two particles one bond apart, the left one fixed, the right one thrown at it at v0 (m/s)."""
    return model("wave_1d_dynamic", "geometry.bodies.0.size=[0.001]", 'loads=[{kind="fixed", where="left"}, '
                 f'{{kind="initial_velocity", where="right", velocity=[{-v0}, 0.0]}}]', "outputs.probes=[]",
                 "outputs.metrics=[]", f"interaction.eps_compression={EPS_C}", "protocol.n_steps=400",
                 "outputs.dump_every=400")


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("factor,breaks", [(0.9, False), (1.1, True)])
def test_bond_breaks_past_the_compressive_strain(engine, factor, breaks, tmp_path):
    """The free particle compresses the bond by at most v0 sqrt(m/k): 0.9 and 1.1 times
    r0 eps_compression, so the bond survives (it oscillates, energy kept) or breaks (it flies on,
    with at most the speed velocity Verlet's conserved energy leaves after storing
    k (r0 eps_c)^2 (1 - omega^2 dt^2 / 4) / 2).  On LAMMPS the driver counts the energy of the
    crushed bond exactly (fix hlpm/break's vector [3]): the same as the reference's."""
    m0 = _pair(1.0)
    k, mass, r0 = m0.bond_types[0].k, m0.mass, m0.r0
    v0 = factor * r0 * EPS_C / math.sqrt(mass / k)
    m = _pair(v0)
    res = get_engine(engine).run(m, tmp_path, progress=False)
    s = read_series(tmp_path / "series.dat")
    assert len(res.bonds) == (0 if breaks else 1)
    assert s["v_ncomp"][-1] == (1 if breaks else 0)
    vx = res.velocities[1, 0]
    if breaks:
        w2dt2 = k / mass * m.dt**2
        assert -math.sqrt(1 - (1 - w2dt2 / 4) / 1.21) * v0 * (1 + 1e-9) < vx < 0
        e = s["v_released"][-1]
        assert e >= 0.5 * k * (r0 * EPS_C) ** 2  # it broke past r_c
    else:
        # velocity Verlet keeps m v^2/2 + k x^2 (1 - omega^2 dt^2 / 4) / 2 to round-off (docs/physics.md#time-integration)
        e = s["c_ekin"] + s["c_epot"] * (1 - k / mass * m.dt**2 / 4)
        assert np.max(np.abs(e - e[0])) < 1e-9 * e[0]


@pytest.mark.parametrize("every", [1, 3])
def test_compressive_breaks_identical_on_both_engines(every, tmp_path):
    """The strip driven into the wall at 60 m/s (strain 0.037) with eps_compression = 0.03: bonds
    break in compression near the driven end and, later, in tension; the same sets, the same
    counts row by row and the same energy taken by the removals on both engines."""
    m = model("wave_2d_kinematic", "interaction.eps_compression=0.03", f"interaction.break_every={every}")
    sets, series = {}, {}
    for e, r in run_both(m, tmp_path).items():
        sets[e] = broken(m, r)
        series[e] = read_series(tmp_path / e / "series.dat")
    ref, lmp = series["reference"], series["lammps"]
    assert ref["v_ncomp"][-1] > 0 and np.array_equal(ref["v_ncomp"], lmp["v_ncomp"])
    assert np.array_equal(ref["f_brk[2]"], lmp["f_brk[2]"])  # crushed bonds included
    assert len(sets["reference"]) > ref["v_ncomp"][-1]  # tension breaks too
    assert sets["reference"] == sets["lammps"]
    assert np.allclose(ref["v_released"], lmp["v_released"], rtol=1e-9, atol=1e-12 * ref["v_released"].max())


@pytest.mark.parametrize("form", ["harmonic", "cosine"])
def test_compression_with_angles_identical_on_both_engines(form, tmp_path):
    """alpha-beta strip (16 rows) driven at 60 m/s with eps_compression = 0.03, with either angular
    form: a crushed bond takes its angles with it on both engines; same broken bonds (in tension
    too), same surviving angles."""
    m = model("wave_2d_kinematic", "interaction.law='alpha_beta'", "material.nu=0.21", f"interaction.angle_form='{form}'",
              "interaction.eps_compression=0.03", "geometry.bodies.0.size=[0.127, 0.012991]")
    res = run_both(m, tmp_path)
    crushed = {e: read_series(tmp_path / e / "series.dat")["v_ncomp"][-1] for e in ENGINES}
    assert crushed["reference"] == crushed["lammps"] > 0
    sets = {e: set(map(tuple, r.bonds.tolist())) for e, r in res.items()}
    assert sets["reference"] == sets["lammps"]
    assert _angle_set(res["reference"].angles) == _angle_set(res["lammps"].angles)
    # every surviving angle has both of its bonds
    intact = sets["reference"]
    assert all((min(a, c), max(a, c)) in intact and (min(c, b), max(c, b)) in intact
               for a, c, b in res["reference"].angles.tolist())


def test_compression_threshold_errors():
    with pytest.raises(CaseError, match=r"needs interaction\.breaking = true"):
        model("wave_2d_dynamic", "interaction.eps_compression=0.05", "interaction.breaking=false")


def test_deck_applies_it_in_the_fix():
    """Compression and angle limits are fix hlpm/break options: plain `lmp -in` applies them too."""
    from hlpm_lammps.io.deck import render
    from hlpm_lammps.units import deck_number

    m = model("wave_2d_kinematic", "interaction.eps_compression=0.03")
    assert np.all([bt.r_compress == pytest.approx(bt.r0 * 0.97) for bt in m.bond_types])
    text = render(m)
    bt = m.bond_types[0]
    assert (f"hlpm/break 1 1 {deck_number(bt.r_break, 'length', m.units)} log broken_bonds.dat "
            f"compress {deck_number(bt.r_compress, 'length', m.units)}") in text
    assert "variable        ncomp equal f_brk[6]" in text
    m = model("wave_2d_kinematic", "interaction.law='alpha_beta'", "material.nu=0.21", "interaction.angle_limits=[57.0, 63.0]")
    assert f" angles {math.radians(57.0)!r} {math.radians(63.0)!r}" in render(m)


def _angle_set(triplets):
    """Angles as (centre, {a, b}) so the two arm orders compare equal."""
    return {(int(c), frozenset((int(a), int(b)))) for a, c, b in np.asarray(triplets).tolist()}


def test_angle_limits_identical_on_both_engines(tmp_path):
    """Angular terms leave when their angle leaves [57, 63] degrees (the strip driven at 60 m/s
    with alpha-beta springs): the same angles survive on both engines, fewer than the ones whose
    bonds survive, and every surviving one was in its range at the end.  16 rows: the 15-row strip
    has particles on its mirror line whose mirror-image bonds tie to round-off (docs/cases.md#wave-propagation), and with
    the angle limits on, the engines' picks among such ties part after ~420 steps."""
    m = model("wave_2d_kinematic", "interaction.law='alpha_beta'", "material.nu=0.21",
              "interaction.angle_limits=[57.0, 63.0]", "geometry.bodies.0.size=[0.127, 0.012991]")
    res = run_both(m, tmp_path)
    sets = {e: _angle_set(r.angles) for e, r in res.items()}
    assert sets["reference"] == sets["lammps"]
    r = res["reference"]
    intact = set(map(tuple, r.bonds.tolist()))
    a, c, b = m.angles.T
    with_bonds = sum((min(x, y), max(x, y)) in intact and (min(y, z), max(y, z)) in intact for x, y, z in zip(a, c, b))
    assert len(sets["reference"]) < with_bonds
    # every surviving angle was within the limits at the last check, the last step's (its positions
    # are the final ones)
    x = r.positions
    t = r.angles
    u, v = x[t[:, 0]] - x[t[:, 1]], x[t[:, 2]] - x[t[:, 1]]
    th = np.degrees(np.arccos(np.sum(u * v, axis=1) / np.linalg.norm(u, axis=1) / np.linalg.norm(v, axis=1)))
    assert th.min() >= 57.0 - 1e-9 and th.max() <= 63.0 + 1e-9


@pytest.mark.parametrize("overrides,message", [
    (("interaction.angle_limits=[50.0, 70.0]",), r"law = 'alpha' has no angular terms"),
    (("interaction.law='alpha_beta'", "material.nu=0.21", "interaction.angle_limits=[61.0, 70.0]"),
     r"need 0 <= theta_c < 60 < theta_t <= 180"),
])
def test_angle_limit_errors(overrides, message):
    with pytest.raises(CaseError, match=message):
        model("wave_2d_dynamic", *overrides)
