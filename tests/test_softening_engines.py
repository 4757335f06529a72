"""Softening bonds on both engines (issue 23): hlpm verify passes on a softening fracture case,
serially and on 2 ranks, comparing the damage too (the damaged count at every series row up to the
agreement horizon, the energy dissipated); the energy balance holds with the dissipation counted;
a resumed softening run gives the same damage, breaks and frames as one that was not stopped."""

import json

import pytest

from hlpm_lammps.io.dump import read_series
from hlpm_lammps.runner import resume_case, run_case
from hlpm_lammps.verify import DISSIPATION_LIMIT, compare

from conftest import small_fracture, small_fracture_verified_on_two_ranks, stop_at_call

SOFT = ("interaction.failure='softening'", "material.G_c=1000", "protocol.n_steps=800")  # a tail to 2.8 eps_0


@pytest.fixture(scope="module")
def verified(tmp_path_factory):
    base = tmp_path_factory.mktemp("soft")
    return compare(small_fracture(*SOFT), base), base


def test_verify_passes_and_compares_the_damage(verified):
    out, base = verified
    assert out["ok"], out
    assert out["damaged_identical_to_horizon"] and out["dissipated_diff_rel"] <= DISSIPATION_LIMIT
    assert out["breaks_identical_to_horizon"] and out["bonds_broken"]["lammps"] > 20
    for engine in ("reference", "lammps"):
        s = json.loads((base / engine / "summary.json").read_text())
        assert s["health"]["ok"] and s["energy"]["dissipated_by_softening_J"] > 0.5 * s["energy"]["released_by_breaks_J"]
        assert json.loads((base / engine / "model.json").read_text())["failure"]["mode"] == "softening"
        series = read_series(base / engine / "series.dat")
        assert series["f_damage[2]"].max() > 0


def test_the_engines_count_the_same_dissipation_to_the_horizon(verified):
    """Up to the agreement horizon the runs agree to round-off, the dissipation too, row by row,
    while bonds are damaged and breaking."""
    out, base = verified
    a, b = (read_series(base / e / "series.dat") for e in ("reference", "lammps"))
    horizon = out["horizon_step"] if out["horizon_step"] is not None else a["TimeStep"][-1] + 1
    before = a["TimeStep"] < horizon
    assert a["f_damage[2]"][before].max() > 0 and a["f_brk[2]"][before].max() > 0
    diff = abs(a["f_damage[1]"][before] - b["f_damage[1]"][before]).max()
    assert diff <= 1e-9 * a["f_damage[1]"][before].max()
    assert out["dissipated_diff_rel"] <= DISSIPATION_LIMIT


@pytest.mark.mpi
def test_verify_on_two_ranks(tmp_path):
    out = small_fracture_verified_on_two_ranks(tmp_path / "v", *SOFT)
    assert out["damaged_identical_to_horizon"] and out["ok"]


def test_a_resumed_softening_run_is_the_same(monkeypatch, tmp_path):
    """Stopped at a chunk end once bonds are damaged, resumed from the checkpoint (the history
    travels in LAMMPS' restart file, fix hlpm/damage's per-atom data): the series (damage and
    dissipation included), the breaks and the frames are those of the run that was not stopped."""
    from hlpm_lammps.interrupts import Interrupted

    c = small_fracture(*SOFT)
    run_case(c, "lammps", tmp_path / "whole", progress=False, chunks=8)
    stop_at_call(monkeypatch, 5)
    with pytest.raises(Interrupted):
        run_case(c, "lammps", tmp_path / "cut", progress=False, chunks=8)
    monkeypatch.undo()
    cut = read_series(tmp_path / "cut" / "series.dat")
    assert cut["f_damage[2]"].max() > 0  # damage was there when it stopped
    resume_case(tmp_path / "cut", progress=False)
    for f in ("series.dat", "broken_bonds.dat"):
        assert (tmp_path / "cut" / f).read_bytes() == (tmp_path / "whole" / f).read_bytes(), f
    # the frames' atoms to the bit; only the box lines differ (shrink-wrapped at the resumed run's own rebuilds)
    assert _without_boxes(tmp_path / "cut" / "dump.lammpstrj") == _without_boxes(tmp_path / "whole" / "dump.lammpstrj")


def _without_boxes(dump):
    """The dump's lines less the three after each ITEM: BOX BOUNDS."""
    lines, out, skip = dump.read_text().splitlines(), [], 0
    for ln in lines:
        if skip:
            skip -= 1
            continue
        out.append(ln)
        if ln.startswith("ITEM: BOX BOUNDS"):
            skip = 3
    return out
