"""fix hlpm/nve (the plugin's velocity Verlet in one pass per step, which also makes LAMMPS' rebuild
decisions itself) gives fix nve's runs to the last bit.

Each deck is the one hlpm writes (fix hlpm/nve rebuild, LAMMPS' own distance check off), run with
plain lmp, then the same deck with LAMMPS' fix nve (and fix enforce2d in 2D) and neigh_modify every
1 delay 0 check yes.  Both write the same files byte for byte (every dump frame, every series row,
every broken bond) and rebuild their neighbour lists as often.  A fix print every 7 steps, an
end_of_step off the output steps, reads a velocity in both: hlpm/nve owes no half kick at a step
where some fix's end_of_step runs.
"""

import re

import pytest

from hlpm_lammps import build_model

from conftest import beam, case, deck_folder, plate, run_lmp, small_fracture

OURS = re.compile(r"^fix +integrate all hlpm/nve rebuild.*$", re.M)
CHECK = "neigh_modify    every 1 delay 0 check yes"  # fix hlpm/nve rebuild takes its decisions over
PEEK = 'fix             peek all print 7 "PEEK $(vx[3]:%.17g) $(vy[3]:%.17g) $(x[3]:%.17g)"\n'
FILES = ("series.dat", "broken_bonds.dat", "dump.lammpstrj", "bonds.dump")


def _same_run(c, tmp_path, ranks=1, split=None, between="write_restart cp.restart"):
    """Run the deck as hlpm writes it and on fix nve; assert the same outputs; return the builds.
    split: the run stops after that many steps for the commands between (by default write_restart,
    the driver's checkpoint), then goes on with pre no."""
    m = build_model(c)
    out = {}
    for name in ("hlpm_nve", "nve"):
        d = tmp_path / name
        deck = deck_folder(m, d)
        assert len(OURS.findall(deck)) == 1 and CHECK in deck and "fix             plane" not in deck
        if name == "nve":
            two_d = "dimension       2" in deck
            deck = OURS.sub("fix             integrate all nve" + ("\nfix             plane all enforce2d" if two_d else ""), deck)
        at = deck.rindex("\nrun ")
        deck = deck[:at + 1] + PEEK + deck[at + 1:]
        if split:
            deck = re.sub(r"^run\s+(\d+)$", lambda r: f"run {split}\n{between}\nrun {int(r[1]) - split} pre no",
                          deck, count=1, flags=re.M)
            assert between in deck
        (d / "in.lmp").write_text(deck)
        run_lmp(d, ranks)
        log = (d / "log.lammps").read_text()
        files = {f: (d / f).read_bytes() for f in FILES if (d / f).exists()}
        builds = sum(map(int, re.findall(r"^Neighbor list builds = (\d+)", log, re.M)))
        out[name] = (files, re.findall(r"^PEEK .*$", log, re.M), builds)
    (files, peeks, builds), (lmp_files, lmp_peeks, lmp_builds) = out["hlpm_nve"], out["nve"]
    assert sorted(files) == sorted(lmp_files) and "dump.lammpstrj" in files
    for f in files:
        assert files[f] == lmp_files[f], f
    assert len(peeks) >= 10 and peeks == lmp_peeks
    assert builds == lmp_builds
    return builds


@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_fracture_with_contact_and_velocity_loads(ranks, tmp_path):
    """The shrunk poisson_fracture_021: contact, two prescribed-velocity loads whose work fix
    hlpm/sum adds up every step (unseen: their power reads no velocity), ~70 breaks."""
    assert _same_run(small_fracture("outputs.series_every=20"), tmp_path, ranks) > 3


@pytest.mark.mpi
@pytest.mark.parametrize("split", [233, 301])
def test_write_restart_then_pre_no_on_two_ranks(split, tmp_path):
    """The driver's checkpoint: write_restart (whose exchange may move atoms between ranks without
    a rebuild) in the middle of the shattering strip's run, then the rest of it with pre no.  (In
    these runs LAMMPS' check asks for no rebuild at the next step; test_atom_moved_between_runs
    has one.)"""
    c = case("wave_2d_kinematic", "interaction.contact=true", "protocol.n_steps=500", "outputs.series_every=25")
    _same_run(c, tmp_path, ranks=2, split=split)


def test_atom_moved_between_runs(tmp_path):
    """run pre no skips the set-up: an atom moved by 0.8 skin between two runs must get the rebuild
    at the next step that LAMMPS' own check gives it (fix hlpm/nve looks at the first step of
    every run)."""
    c = small_fracture("outputs.series_every=20")
    skin = build_model(c).skin
    move = f"variable        xm equal x[5]+{0.8 * skin!r}\nset             atom 5 x ${{xm}}"
    assert _same_run(c, tmp_path, split=200, between=move) > 3


@pytest.mark.mpi
def test_shattering_strip_rebuilds_on_two_ranks(tmp_path):
    """The strip driven into the wall at 60 m/s with contact on: some ninety rebuilds, each at
    the step LAMMPS' own check makes it, atoms crossing the ranks' boundary."""
    c = case("wave_2d_kinematic", "interaction.contact=true", "protocol.n_steps=500", "outputs.series_every=25")
    assert _same_run(c, tmp_path, ranks=2) > 50


def test_beam_under_the_impactor(tmp_path):
    """2D: the rigid impactor, its wall and supports, the dump frames (every 45 steps) off the series and print steps."""
    _same_run(beam("impactor.velocity=[0.0, -40.0]", "outputs.series_every=10", "outputs.dump_every=45"), tmp_path)


def test_plate_under_the_punch_3d(tmp_path):
    """3D (no enforce2d's work): the cubic_fd plate under the flat punch at 100 m/s, breaking."""
    _same_run(plate("impactor.velocity=[0.0, 0.0, -100.0]", "outputs.series_every=10"), tmp_path)


def test_burning_wall(tmp_path):
    """The thermal deck: fix viscous (post_force, reading the half-step velocities) between heat
    steps, conduction in initial_integrate, burning."""
    c = case("fire_uncoated", "geometry.bodies.0.size=[0.01, 0.006]", "protocol.duration=20.0",
             "thermal.relax_steps=50", "outputs.dump_every=500", "outputs.series_every=100")
    _same_run(c, tmp_path)
