"""Units at one boundary: DeckUnits' conversions, and a LAMMPS run in millimetres equal to the
same run in SI once its outputs come back through the boundary (data file, deck, gathers, series
and dump conversion), rigid impactor and supports included."""

import dataclasses

import numpy as np
import pytest
from conftest import case

from hlpm_lammps.engines import get_engine
from hlpm_lammps.io.columns import series_columns
from hlpm_lammps.io.dump import last_frame, read_series
from hlpm_lammps.model import build_model
from hlpm_lammps.units import POWERS, DeckUnits


def test_powers_and_round_trip():
    u = DeckUnits(1.0e6)
    assert u.to_deck(2.0, "length") == 2.0e6 and u.to_deck(2.0, "energy") == 2.0e12
    assert u.to_deck(3.0, "stiffness") == 3.0 and u.to_deck(1.0e12, "energy/length^4") == 1.0
    for dim in POWERS:
        x = np.array([1.2345e-3, -7.0e2])
        np.testing.assert_allclose(u.to_si(u.to_deck(x, dim), dim), x, rtol=1e-15)
    assert DeckUnits().si and DeckUnits().to_deck(0.1, "energy") == 0.1
    with pytest.raises(ValueError, match="unknown dimension"):
        u.power("charge")


def _beam():
    """A small beam on two rollers hit by a round nose at 50 m/s: bonds break under it."""
    return case("nylon66_indentation", "geometry.bodies.0.size=[0.04, 0.006]", "lattice.r0=1.0e-3",
                'supports=[{center=[0.005, -0.0055], radius=0.005}, {center=[0.035, -0.0055], radius=0.005}]',
                "impactor.position=[0.02, 0.0109]", "impactor.radius=0.005", "impactor.velocity=[0.0, -50.0]",
                "protocol.duration=1.0e-4", "outputs.dump_every=100", "outputs.series_every=10",
                "outputs.images=false")


def test_lammps_run_in_millimetres_equals_si(tmp_path):
    si = build_model(_beam())
    mm = dataclasses.replace(si, units=DeckUnits(1.0e3))
    lmp = get_engine("lammps")
    a, b = lmp.run(si, tmp_path / "si", progress=False), lmp.run(mm, tmp_path / "mm", progress=False)
    assert "lengths in units of 0.001 m" in (tmp_path / "mm" / "in.lmp").read_text()
    assert len(a.bonds) < si.n_bonds  # the check means something only with bonds broken
    assert np.array_equal(a.bonds, b.bonds)
    u = a.positions - si.positions
    assert np.max(np.abs(b.positions - a.positions)) <= 1e-9 * np.max(np.abs(u))
    np.testing.assert_allclose(b.velocities, a.velocities, rtol=0, atol=1e-9 * np.max(np.abs(a.velocities)))
    np.testing.assert_allclose(b.impactor_velocity, a.impactor_velocity, rtol=1e-9)
    sa, sb = read_series(tmp_path / "si" / "series.dat"), read_series(tmp_path / "mm" / "series.dat")
    assert list(sa) == list(sb)
    # each column back in SI: equal to 1e-8 of its largest value, or to 1e-12 of its dimension's
    # scale in this run where it stays near zero (the impactor's sideways drift is round-off)
    extent = float(np.ptp(si.positions, axis=0).max())
    natural = {"time": si.dt, "count": 1.0, "length": extent, "velocity": 50.0, "force": si.impactor.k * si.r0,
               "energy": 0.5 * si.impactor.mass * 50.0**2}
    for col in series_columns(si):
        a_, b_ = sa[col.name], sb[col.name]
        assert np.max(np.abs(b_ - a_)) <= 1e-8 * np.max(np.abs(a_)) + 1e-12 * natural[col.dim], col.name
    (_, box_a, fa), (_, box_b, fb) = last_frame(tmp_path / "si" / "dump.lammpstrj"), last_frame(tmp_path / "mm" / "dump.lammpstrj")
    np.testing.assert_allclose(box_b, box_a, rtol=1e-9)
    for c in ("x", "y", "vx", "vy", "v_fd"):
        np.testing.assert_allclose(fb[c], fa[c], rtol=0, atol=1e-9 * max(np.max(np.abs(fa[c])), 1e-12))
