"""bond_style hlpm/harmonic: fix hlpm/break's stretch check (and the angle limits) inside the bond
force pass gives what the check in post_integrate gives with bond_style harmonic.

Each deck is the one hlpm writes (hlpm/harmonic, the fused check), run with plain lmp, then the
same deck with LAMMPS' own bond_style harmonic (the fix's own pass after the drift).  The two
remove the same bonds at the same steps, and count the same energy; only the order of the bond
list after a removal differs, so the force sums differ in their last bits.
"""

import re

import numpy as np
import pytest

from hlpm_lammps import build_model
from hlpm_lammps.io.dump import read_series

from conftest import beam, case, deck_folder, plate, run_lmp, small_fracture


def _both(c, tmp_path, ranks=1):
    """(broken_bonds.dat rows, series) of the fused deck and of the same deck on bond_style harmonic."""
    m = build_model(c)
    out = {}
    for name in ("fused", "harmonic"):
        d = tmp_path / name
        deck = deck_folder(m, d)
        assert "bond_style      hlpm/harmonic" in deck
        if name == "harmonic":
            deck = deck.replace("bond_style      hlpm/harmonic", "bond_style      harmonic")
        (d / "in.lmp").write_text(deck + 'print "ANGLES $(f_brk[4]) CLIPPED $(f_brk[7])"\n')
        run_lmp(d, ranks)
        rows = np.loadtxt(d / "broken_bonds.dat", ndmin=2)
        log = (d / "log.lammps").read_text()
        counts = re.findall(r"^ANGLES (\S+) CLIPPED (\S+)$", log, re.M)[-1]
        builds = sum(map(int, re.findall(r"^Neighbor list builds = (\d+)", log, re.M)))
        out[name] = (rows, read_series(d / "series.dat"), tuple(map(float, counts)), builds)
    return out


def _same(out, min_broken, rtol=1e-9):
    (fr, fs, fa, _), (hr, hs, ha, _) = out["fused"], out["harmonic"]
    assert len(fr) >= min_broken
    assert fa == ha  # angles removed with bonds, angles clipped
    assert np.array_equal(fr, hr)  # same bonds, same steps, same order in the log
    for col in fs:
        if col.startswith("f_brk") or col.startswith("v_ncomp"):
            assert np.array_equal(fs[col], hs[col]), col
    e = hs["v_released"]
    assert np.allclose(fs["v_released"], e, rtol=rtol, atol=1e-12 * np.max(np.abs(e)))
    k = hs["c_ekin"] + hs["c_epot"]
    assert np.max(np.abs(fs["c_ekin"] + fs["c_epot"] - k)) <= rtol * np.max(np.abs(k))


@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_fracture_with_contact_same_breaks(ranks, tmp_path):
    """The shrunk poisson_fracture_021 (alpha_beta, contact on, ~70 breaks), serial and on 2 ranks."""
    _same(_both(small_fracture(), tmp_path, ranks), 50)


@pytest.mark.mpi
def test_contact_after_breaking_on_two_ranks(tmp_path):
    """The strip driven into the wall at 60 m/s shatters near the wall (1328 breaks in 700 steps);
    with contact on, broken pairs pressed together again force rebuilds, some of them pairs across
    the ranks' boundary.  The rebuilds need not fall on the same steps: a pair broken in the force
    pass joins the pair lists at the next rebuild, one broken in post_integrate at a rebuild of its
    own step.  Either way its contact force is never missed.  (Run on, this strip's engines part by
    chaos: the last-bit difference of the force sums grows from step ~360 and the logs part at
    step ~950.)"""
    c = case("wave_2d_kinematic", "interaction.contact=true", "protocol.n_steps=700")
    out = _both(c, tmp_path, ranks=2)
    _same(out, 1000, rtol=1e-6)  # by step 600 the positions part by 1e-9 r0 (measured), the energies by ~1e-8
    assert min(out[name][3] for name in out) > 100  # rebuilds: the wall's pressure keeps the skin moving


def test_angle_limits_and_compression_same_breaks(tmp_path):
    """alpha_beta strip driven at 60 m/s: compression failure (in post_integrate, before the fused
    stretch check) and the angle limits (after it) as in the unfused order."""
    c = case("wave_2d_kinematic", "interaction.law='alpha_beta'", "material.nu=0.21", "interaction.eps_compression=0.03",
             "interaction.angle_limits=[57.0, 63.0]", "geometry.bodies.0.size=[0.127, 0.012991]")
    out = _both(c, tmp_path)
    _same(out, 10)
    assert out["fused"][2][1] > 0 and out["fused"][1]["v_ncomp"][-1] > 0


def test_two_bond_types_and_break_every(tmp_path):
    """The 3D cubic_fd plate under the punch at 100 m/s (two bond types, two fixes), checked every
    3 steps."""
    _same(_both(plate("impactor.velocity=[0.0, 0.0, -100.0]", "interaction.break_every=3"), tmp_path), 20)


def test_beam_under_the_impactor(tmp_path):
    """The shrunk nylon beam hit at 40 m/s: the impactor's wall, supports and contact with the fused
    check."""
    _same(_both(beam("impactor.velocity=[0.0, -40.0]"), tmp_path), 20)
