"""Post-fracture contact: unbonded particles repel when closer than r0 and never attract."""

import numpy as np
import pytest

from hlpm_lammps.engines import get_engine
from hlpm_lammps.io.dump import iter_dump, read_series

from hlpm_lammps.verify import DISPLACEMENT_LIMIT, displacement_diff_rel

from conftest import model, run_both

R0 = 1e-3
DY = float(np.sqrt(3) / 2 * R0)
V = 80.0  # m/s each, head on


def two_blocks(dt_safety=0.05):
    return model(
        "wave_2d_dynamic",
        'geometry.bodies=[{name="a", size=[0.009, %r]}, {name="b", size=[0.009, %r], origin=[0.0115, 0.0]}]'
        % (6 * DY * 1.0001, 6 * DY * 1.0001),
        f'loads=[{{kind="initial_velocity", where="all", body="a", velocity=[{V}, 0.0, 0.0]}},'
        f' {{kind="initial_velocity", where="all", body="b", velocity=[{-V}, 0.0, 0.0]}}]',
        "outputs.probes=[]", "outputs.metrics=[]", "interaction.breaking=false", "interaction.contact=true",
        "protocol.duration=6e-5", "outputs.dump_every=5", f"protocol.dt_safety={dt_safety}",
    )


@pytest.mark.parametrize("engine", ["reference", "lammps"])
def test_fragments_bounce(engine, tmp_path):
    """Two blocks thrown at each other touch, bounce apart with no overlap below 0.5 r0, and
    conserve KE + PE (bonds + contact) to 1e-4 of the initial kinetic energy.  The contact force
    switches on with a kink at r0 (a jump in stiffness), which spoils velocity Verlet's smooth O(dt^2)
    energy error: dt at 0.05 of the lattice limit keeps it below 1e-4 (measured: 3.3e-4, 1.5e-4,
    5.0e-5 at 0.2, 0.1, 0.05; see test_contact_energy_error_shrinks_with_dt)."""
    m = two_blocks()
    assert m.contact is not None and m.body.max() == 1
    get_engine(engine).run(m, tmp_path, progress=False)
    a = m.body == 0
    closest = []
    for _, _, cols in iter_dump(tmp_path / "dump.lammpstrj"):
        x = np.column_stack([cols["x"], cols["y"]])
        from scipy.spatial import cKDTree

        d, _ = cKDTree(x[~a]).query(x[a])
        closest.append(d.min())
    closest = np.array(closest)
    assert closest.min() < R0  # they did touch (the contact zone is r < r0)
    assert closest.min() > 0.5 * R0
    assert closest[-1] > closest.min()  # and came apart again
    s = read_series(tmp_path / "series.dat")
    e = s["c_ekin"] + s["c_epot"]
    ke0 = s["c_ekin"][0]
    assert ke0 == pytest.approx(0.5 * m.mass * m.n_particles * V**2, rel=1e-12)
    assert np.max(np.abs(e - e[0])) < 1e-4 * ke0
    # the blocks now move apart: the centre-of-mass velocity of block a reversed
    _, _, last = list(iter_dump(tmp_path / "dump.lammpstrj"))[-1]
    assert np.mean(last["vx"][a]) < 0


def _energy_error(dt_safety, tmp_path):
    m = two_blocks(dt_safety)
    get_engine("reference").run(m, tmp_path, progress=False)
    s = read_series(tmp_path / "series.dat")
    e = s["c_ekin"] + s["c_epot"]
    return np.max(np.abs(e - e[0])) / s["c_ekin"][0]


def test_contact_energy_error_shrinks_with_dt(tmp_path):
    """The error is a time-step error, not a modelling one: halving dt more than halves it."""
    e2, e1 = _energy_error(0.1, tmp_path / "a"), _energy_error(0.05, tmp_path / "b")
    assert e2 / e1 > 2.0


def test_contact_same_on_both_engines(tmp_path):
    m = two_blocks()
    res = run_both(m, tmp_path)
    assert displacement_diff_rel(m.positions, res["reference"].positions, res["lammps"].positions) <= DISPLACEMENT_LIMIT


def test_no_contact_force_between_bonded_or_distant(tmp_path):
    """An intact lattice at rest feels no contact force (bonded pairs are excluded)."""
        
    m = model("wave_2d_dynamic", "interaction.contact=true", "loads=[]", "outputs.probes=[]", "outputs.metrics=[]",
              "geometry.bodies.0.size=[0.01, 0.008]")
    assert np.max(np.abs(get_engine("reference").initial_forces(m, tmp_path))) < 1e-6
    assert np.max(np.abs(get_engine("lammps").initial_forces(m, tmp_path))) < 1e-6
