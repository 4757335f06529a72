"""lattice.orientation (issue 23, item 3): the triangular lattice turned against the body's box,
the loads and the supports. A turn by 60 degrees is the unturned lattice again; a turned lattice's
bonds run along the turned directions, its interior sites keep 6 bonds and 6 angles, none hangs by
one bond; it has the material's E and nu (hlpm calibrate); a traction on a face of a turned
lattice puts stress x face area on it."""

import numpy as np
import pytest

from hlpm_lammps.calibrate import calibrate
from hlpm_lammps.case import CaseError

from conftest import case, model

PLATE = ("poisson_fracture_021", "geometry.bodies.0.holes=[]")


def test_sixty_degrees_is_the_unturned_lattice():
    a, b = model(*PLATE), model(*PLATE, "lattice.orientation=60")
    r0 = a.r0
    key = lambda m: np.lexsort(np.round(m.positions[:, :2].T / (1e-6 * r0)))  # noqa: E731
    assert a.n_particles == b.n_particles and len(a.bonds) == len(b.bonds) and len(a.angles) == len(b.angles)
    assert np.abs(a.positions[key(a)] - b.positions[key(b)]).max() < 1e-9 * r0


@pytest.mark.parametrize("degrees", [15.0, -22.5])
def test_a_turned_lattice(degrees):
    m = model(*PLATE, f"lattice.orientation={degrees}")
    d = m.positions[m.bonds[:, 1]] - m.positions[m.bonds[:, 0]]
    turn = (np.degrees(np.arctan2(d[:, 1], d[:, 0])) - degrees) % 60.0
    assert np.all(np.minimum(turn, 60.0 - turn) < 1e-9)
    assert np.allclose(np.linalg.norm(d, axis=1), m.r0, rtol=1e-12)
    bonds = np.bincount(m.bonds.ravel(), minlength=m.n_particles)
    angles = np.bincount(m.angles[:, 1], minlength=m.n_particles)
    x, lo, hi = m.positions, m.positions.min(axis=0), m.positions.max(axis=0)
    interior = np.all((x[:, :2] > lo[:2] + 1.5 * m.r0) & (x[:, :2] < hi[:2] - 1.5 * m.r0), axis=1)
    assert interior.sum() > 0.8 * m.n_particles and np.all(bonds[interior] == 6) and np.all(angles[interior] == 6)
    assert bonds.min() >= 2
    assert np.all(x[:, :2] >= -1e-12) and np.all(x[:, :2] <= 0.04 + 1e-12)


@pytest.mark.parametrize("degrees", [15.0, 45.0])
def test_a_turned_lattice_has_the_material_moduli(degrees):
    """The lattice is isotropic, so a turn changes only its free edges, whose error falls as 1/rows
    (61 rows: 1.7 % in E at 15 degrees; 121 rows: below 0.4 % at 15 and 45)."""
    r = calibrate(case("poisson_fracture_021", f"lattice.orientation={degrees}"), rows=121)
    assert abs(r["E_rel_error"]) < 0.01 and abs(r["nu_error"]) < 0.006


def test_traction_on_a_turned_face():
    m = model("wave_2d_dynamic", "lattice.orientation=20")
    push = next(ld for ld in m.loads if ld.kind == "traction")
    stress = m.case.loads[[ld.name for ld in m.case.loads].index(push.name)].stress
    height = np.ptp(m.positions[:, 1]) * m.case.lattice.thickness
    assert push.force[:, 0].sum() == pytest.approx(stress * height, rel=1e-12)


def test_orientation_refusals():
    with pytest.raises(CaseError, match=r"^lattice\.orientation = 10: turns the triangular lattice only"):
        model("vinylester_punch_shear", "lattice.orientation=10")
    with pytest.raises(CaseError, match=r"^lattice\.orientation = 400"):
        model(*PLATE, "lattice.orientation=400")
