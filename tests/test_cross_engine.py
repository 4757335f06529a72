"""The core evidence: the LAMMPS engine and the independent NumPy reference agree.

Forces at step 0, then trajectories, then broken-bond sets.
"""

import dataclasses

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


def test_breaking_divergence_is_a_roundoff_tie(tmp_path):
    """wave_2d_dynamic: the engines' broken sets part at one step, where a particle on the strip's
    mirror line has two mirror-image candidate bonds whose r^2 differ only by round-off; each engine
    picks the longer of its own, and fix bond/break breaks one bond per particle per check."""
    m = model("wave_2d_dynamic", "outputs.dump_every=1", "protocol.n_steps=560")
    from hlpm_lammps.analysis.bonds import broken_bond_log

    get_engine("reference").run(m, tmp_path / "ref", progress=False)
    get_engine("lammps").run(m, tmp_path / "lmp", progress=False)
    a = {tuple(x) for x in broken_bond_log(tmp_path / "ref").tolist()}
    b = {tuple(x) for x in broken_bond_log(tmp_path / "lmp").tolist()}
    if a == b:
        pytest.skip("the engines resolved every near-tie alike in this build: nothing to explain")
    first = min(s for s, *_ in a ^ b)
    ra = {(i, j) for s, i, j in a if s == first} - {(i, j) for s, i, j in b if s == first}
    rb = {(i, j) for s, i, j in b if s == first} - {(i, j) for s, i, j in a if s == first}
    assert ra and rb
    # replay the reference to the step before and measure the competing bonds
    m_prev = dataclasses.replace(m, n_steps=first - 1)
    res = get_engine("reference").run(m_prev, tmp_path / "replay", progress=False)
    x = res.positions + 0  # positions after step first-1; the check at `first` uses one more drift
    for (i, j) in ra:
        partners = [(p, q) for (p, q) in rb if {p, q} & {i, j}]
        assert partners, "each divergent break shares a particle with the other engine's choice"
        (p, q) = partners[0]
        r1 = np.sum((x[i - 1] - x[j - 1]) ** 2)
        r2 = np.sum((x[p - 1] - x[q - 1]) ** 2)
        assert abs(r1 - r2) / r1 < 1e-10
        y_mid = 0.5 * (m.positions[:, 1].min() + m.positions[:, 1].max())
        shared = ({i, j} & {p, q}).pop()
        assert abs(m.positions[shared - 1, 1] - y_mid) < 1e-9
