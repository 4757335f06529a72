"""The core evidence: the LAMMPS engine and the independent NumPy reference agree.

Forces at step 0, then trajectories, then broken-bond sets.
"""

import numpy as np
import pytest

from hlpm_lammps.engines import get_engine
from hlpm_lammps.verify import DISPLACEMENT_LIMIT, displacement_diff_rel

from conftest import broken, model, perturbed, run_both


@pytest.mark.parametrize("name,extra", [
    ("wave_1d_dynamic", ()),
    ("wave_2d_dynamic", ()),
    ("wave_2d_kinematic", ()),
    ("wave_2d_dynamic", ("lattice.kind='cubic_fd'", "material.nu=0.25", "geometry.bodies.0.size=[0.006, 0.004, 0.003]",
                         "outputs.probes=[]", "outputs.metrics=[]")),
])
def test_forces_at_step0(name, extra, tmp_path):
    """Perturbed lattice with loads: per-particle forces agree to 1e-10 of the largest force."""
    m = perturbed(model(name, *extra))
    f_ref = get_engine("reference").initial_forces(m, tmp_path)
    f_lmp = get_engine("lammps").initial_forces(m, tmp_path)
    scale = np.max(np.abs(f_ref))
    assert scale > 0
    assert np.max(np.abs(f_lmp - f_ref)) <= 1e-10 * scale


@pytest.mark.parametrize("name", ["wave_1d_dynamic", "wave_1d_kinematic", "wave_2d_dynamic", "wave_2d_kinematic"])
def test_elastic_wave_trajectories(name, tmp_path):
    """Elastic wave runs (breaking off): final displacements agree to 1e-8 of the largest one."""
    m = model(name, "interaction.breaking=false", "outputs.dump_every=200")
    res = run_both(m, tmp_path)
    r, l = res["reference"], res["lammps"]
    assert np.max(np.abs(r.positions - m.positions)) > 1e-5  # the wave moved the bar (~0.1 mm)
    assert displacement_diff_rel(m.positions, r.positions, l.positions) <= DISPLACEMENT_LIMIT
    assert np.max(np.abs(l.velocities - r.velocities)) <= 1e-8 * np.max(np.abs(r.velocities))


@pytest.mark.parametrize("name,overrides", [
    # the strip driven at 60 m/s breaks near the wall after the reflection doubles the compression
    ("wave_2d_kinematic", ()),
    # a chain pulled at its left end: the end bond fails in tension at once, then the pulse rings on
    ("wave_1d_dynamic", ("loads.0.stress=-40.0e6",)),
])
def test_broken_bond_sets_identical(name, overrides, tmp_path):
    m = model(name, *overrides)
    res = run_both(m, tmp_path)
    br, bl = broken(m, res["reference"]), broken(m, res["lammps"])
    assert len(br) > 0
    assert br == bl


def test_mirror_image_ties_break_alike(tmp_path):
    """wave_2d_dynamic: particles on the strip's mirror line have two mirror-image candidate bonds
    whose r^2 differ by round-off only (each engine's own).  The pick rule (a relative 1e-9 window,
    then a fixed order of bonds) resolves them alike: both engines log the same breaks at the same
    steps.  (fix bond/break's rule, the longer of the two, let the engines part here.)"""
    from hlpm_lammps.analysis.bonds import broken_bond_log

    m = model("wave_2d_dynamic", "protocol.n_steps=600")
    run_both(m, tmp_path)
    a, b = ({tuple(x) for x in broken_bond_log(tmp_path / e).tolist()} for e in ("reference", "lammps"))
    assert len(a) > 500 and a == b


def test_pick_rule_ignores_bond_order_and_last_digits():
    """mutual_picks: a particle with two tied candidates picks the same one whatever the order of
    the bond list and whichever carries the larger r^2 by less than the window; a candidate longer
    by more than the window wins."""
    from hlpm_lammps.forces import TIE, bond_rank, mutual_picks

    # particle 0 between 1 and 2, both bonds stretched alike; 1 and 2 have no other candidate
    i, j = np.array([0, 0]), np.array([1, 2])
    first = 1 if bond_rank(np.array([0]), np.array([1]))[0] < bond_rank(np.array([0]), np.array([2]))[0] else 2
    for rsq in ([1.0, 1.0], [1.0, 1.0 + 0.1 * TIE], [1.0 + 0.1 * TIE, 1.0]):
        for order in ([0, 1], [1, 0]):
            hit = mutual_picks(i[order], j[order], np.array(rsq)[order], 3)
            assert {int(j[order][k]) for k in np.flatnonzero(hit)} == {first}
    longer = 3 - first  # the other one, longer by 10 windows, wins
    rsq = np.where(j == longer, 1.0 + 10 * TIE, 1.0)
    assert set(j[mutual_picks(i, j, rsq, 3)].tolist()) == {longer}
