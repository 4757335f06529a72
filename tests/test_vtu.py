"""hlpm export --format vtu (hlpm_lammps/vtu.py): one .vtu per dump frame, read back with meshio,
and the .pvd time series, on the small fracture plate (bonds break, so the line cells thin out)."""

import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

import hlpm_lammps as h
from conftest import small_fracture
from hlpm_lammps.cli import main
from hlpm_lammps.io.dump import frames


@pytest.fixture(scope="module")
def plate(tmp_path_factory):
    base = tmp_path_factory.mktemp("vtu")
    return h.run(small_fracture(), out=base / "plate", progress=False)


def _intact(run):
    """{step: number of intact bonds} of bonds.dump."""
    return {f.step: f.n for f in frames(run.path / "bonds.dump")}


def test_vtu_frames_read_back(plate, tmp_path):
    assert main(["export", str(plate.path), "--format", "vtu", "--out", str(tmp_path / "v")]) == 0
    pvd = tmp_path / "v" / "poisson_fracture_021.pvd"
    sets = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
    steps = plate.frames.steps
    assert len(sets) == len(steps) == 5  # every frame, in order
    times = np.array([float(d.get("timestep")) for d in sets])
    assert np.all(np.diff(times) > 0) and np.array_equal(times, steps * plate.model_info["dt_s"])
    intact = _intact(plate)
    assert intact[steps[0]] > intact[steps[-1]]  # bonds broke
    n = plate.summary["n_particles"]
    for d, frame in zip(sets, plate.frames):
        mesh = meshio.read(pvd.parent / d.get("file"))
        cols = frame.columns()
        assert len(mesh.points) == n
        assert len(mesh.cells_dict["line"]) == intact[frame.step]
        assert len(mesh.cells_dict["vertex"]) == n
        assert np.array_equal(mesh.points, np.column_stack([cols["x"], cols["y"], cols["z"]]))
        assert np.array_equal(mesh.point_data["velocity_m_s"], np.column_stack([cols["vx"], cols["vy"], cols["vz"]]))
        assert np.array_equal(mesh.point_data["fracture_density"], cols["v_fd"])
        assert np.array_equal(mesh.point_data["id"], np.arange(1, n + 1))
        assert "temperature_K" not in mesh.point_data  # no thermal model


def test_vtu_bonds_without_a_bond_dump(plate, tmp_path):
    """outputs.bond_dump = false: the intact bonds are data.lmp's less those broken_bonds.dat
    says broke by each frame, the same bonds as bonds.dump lists."""
    bare = h.run(small_fracture("outputs.bond_dump=false"), out=tmp_path / "bare", progress=False)
    assert not (bare.path / "bonds.dump").exists()
    a, b = plate.write_vtu(tmp_path / "a"), bare.write_vtu(tmp_path / "b")
    for d in ET.parse(a).getroot().iter("DataSet"):
        lines = [np.sort(meshio.read(p.parent / d.get("file")).cells_dict["line"], axis=1) for p in (a, b)]
        key = [set(map(tuple, x.tolist())) for x in lines]
        assert len(lines[0]) == len(lines[1]) and key[0] == key[1]
