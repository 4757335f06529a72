"""bond_style hlpm/softening and fix hlpm/damage on small hand-made decks (2D, SI, newton on),
against a model of the law written here with the C++'s arithmetic: the elastic branch, the
softening envelope, unloading and reloading along the secant, compression at the undamaged
stiffness, the irreversible history (compute bond/local ... b1), the energy damage dissipates
(quasi-static and dynamic), restarts, a removal by fix hlpm/break beside a damaged bond, and the
history's migration between 2 ranks."""

import math
import struct
import subprocess

import numpy as np
import pytest
from conftest import BIN, hlpm_env, run_lmp, tag32

R0 = 1e-3  # m
K = 50.0  # bond_coeff K (E = K dr^2 while elastic, J/m^2)
D0, DF = 1e-5, 5e-5  # damage onset and full failure (m)
MASS = 1e-6  # kg


# the law, with the C++'s operations in its order (bond_hlpm_softening.{h,cpp})

def secant(h):
    if h <= D0:
        return 2.0 * K
    if h >= DF:
        return 0.0
    return 2.0 * K * D0 * (DF - h) / (h * (DF - D0))


def law(r, h):
    """(energy, fbond = F / r) of a bond at length r and history h."""
    dr = r - R0
    if dr <= 0.0:
        rk = K * dr
        return rk * dr, (-2.0 * rk / r if r > 0.0 else 0.0)
    s = secant(h)
    return 0.5 * s * dr * dr, -s * dr / r


def envelope(h):
    """The softening envelope's force at stretch h (d0 <= h <= df)."""
    return 2.0 * K * D0 * (DF - h) / (DF - D0)


class Bond:
    """One bond between an atom at x1 (which stores it) and one at x2 (2D points), its history and
    the energy its damage dissipated, as the force pass updates them (velocities zero)."""

    def __init__(self):
        self.h, self.dissipated = 0.0, 0.0

    def evaluate(self, x1, x2):
        """(energy, force on the atom at x2) at these positions, the history updated."""
        del_ = [x1[0] - x2[0], x1[1] - x2[1], 0.0]
        r = math.sqrt(del_[0] * del_[0] + del_[1] * del_[1] + del_[2] * del_[2])
        dr = r - R0
        e, fbond = law(r, self.h)
        if dr > self.h and dr > D0:
            e_old = e
            self.h = dr
            e, fbond = law(r, self.h)
            self.dissipated += e_old - e
        return e, [-(del_[0] * fbond), -(del_[1] * fbond)]


# decks

def _data(path, x, bonds):
    """A data file (atom_style bond, mass MASS) of the 2D points x and bonds (1-based pairs, the
    first atom of each stores it), box [-3 R0, 3 R0]^2."""
    lines = ["hlpm_lammps softening test", "", f"{len(x)} atoms", "1 atom types", f"{len(bonds)} bonds", "1 bond types", "",
             f"{-3 * R0!r} {3 * R0!r} xlo xhi", f"{-3 * R0!r} {3 * R0!r} ylo yhi", "-0.5 0.5 zlo zhi", "",
             "Masses", "", f"1 {MASS!r}", "", "Atoms # bond", ""]
    lines += [f"{i + 1} 1 1 {p[0]!r} {p[1]!r} 0.0" for i, p in enumerate(x)]
    lines += ["", "Bonds", ""] + [f"{k + 1} 1 {a} {b}" for k, (a, b) in enumerate(bonds)]
    path.write_text("\n".join(lines) + "\n")


def _head(ranks=1):
    return f"""units si
dimension 2
boundary f f p
atom_style bond
atom_modify map array sort 0 0.0
newton on
{'processors 2 1 1' if ranks > 1 else ''}
read_data data.lmp
bond_style hlpm/softening
bond_coeff 1 {K!r} {R0!r} {D0!r} {DF!r}
special_bonds lj/coul 0 1 1
comm_modify vel yes cutoff {3 * R0!r}
fix damage all hlpm/damage
"""


LOCAL = """compute bl all bond/local dist b1
compute pl all property/local batom1 batom2
"""


def _probe(k, atom):
    """run 0, then the atom's force, the bond energy and fix hlpm/damage's vector into out.txt (a
    line), and every bond's ends and history into h{k}.dump."""
    return f"""run 0 post no
print "$(fx[{atom}]:%.17g) $(fy[{atom}]:%.17g) $(ebond:%.17g) $(f_damage[1]:%.17g) $(f_damage[2]:%.17g)" append out.txt
write_dump all local h{k}.dump c_pl[1] c_pl[2] c_bl[2] modify format float %.17g
"""


def _run(folder, deck, ranks=1):
    (folder / "in.lmp").write_text(deck)
    run_lmp(folder, ranks, timeout=120)


def _refused(folder, deck):
    """lmp's output on a deck that must fail (asserted)."""
    (folder / "in.lmp").write_text(deck)
    done = subprocess.run([str(BIN / "lmp"), "-in", "in.lmp"], cwd=folder, capture_output=True, text=True, env=hlpm_env(),
                          timeout=60)
    assert done.returncode != 0, done.stdout[-1500:]
    return done.stdout


def _out(folder):
    return np.atleast_2d(np.loadtxt(folder / "out.txt"))


def _history(folder, k):
    """{(id1, id2): h} of write_dump h{k}.dump."""
    rows = np.atleast_2d(np.loadtxt(folder / f"h{k}.dump", skiprows=9))
    return {(int(a), int(b)): float(h) for a, b, h in rows}


# the law along a path

# atom 3's stretch (in d0) at each probe: elastic, onset, damage to 2 d0, unload, compress,
# reload below h, back to h, further to 3 d0, unload, compress, past df, and after it
PATH = [0.5, 1.0, 2.0, 1.0, -0.5, 1.5, 2.0, 3.0, 1.0, -0.5, 6.0, 2.0, -0.5]


def _at(u):
    """The x of atom 3 at a stretch of u d0, where the stretch r - r0 is d0 at most for u = 1 (the
    onset itself, still elastic: R0 + D0 - R0 rounds above D0)."""
    x = R0 + u * D0
    while u == 1.0 and x - R0 > D0:
        x = math.nextafter(x, 0.0)
    return x


def _path_deck(tmp_path):
    """Atom 1 at the origin stores bonds to atom 2 (at -R0, unstretched) and atom 3, which the
    deck moves along PATH (set atom, run 0): the x of atom 3 at each probe."""
    _data(tmp_path / "data.lmp", [(0.0, 0.0), (-R0, 0.0), (R0, 0.0)], [(1, 2), (1, 3)])
    xs = [_at(u) for u in PATH]
    deck = _head() + LOCAL + "".join(f"set atom 3 x {x!r}\n" + _probe(k, 3) for k, x in enumerate(xs))
    return xs, deck


def test_the_law_along_a_loading_path(tmp_path):
    """The force on atom 3 and the bond energy at each probe of PATH are the model's to the last
    bit, and the hand values: 2K dr and K dr^2 while elastic (to d0 included), the envelope
    2K d0 (df - h) / (df - d0) when the stretch passes h, F proportional to dr at fixed h when
    unloading and reloading (to h again, with nothing more dissipated), 2K dr in compression
    however damaged, no tensile force once h >= df; f_damage[2] counts the damaged bond."""
    xs, deck = _path_deck(tmp_path)
    _run(tmp_path, deck)
    out = _out(tmp_path)
    bond = Bond()
    for k, x in enumerate(xs):
        e, f = bond.evaluate((0.0, 0.0), (x, 0.0))
        assert (out[k, 0], out[k, 1], out[k, 2], out[k, 3]) == (f[0], f[1], e, bond.dissipated), (k, out[k], f, e)
        assert out[k, 4] == (1 if bond.h > D0 else 0)
    fx, ebond, dissipated = out[:, 0], out[:, 2], out[:, 3]
    dr = [x - R0 for x in xs]
    for k in (0, 1):  # elastic, the onset included
        assert fx[k] == pytest.approx(-2 * K * dr[k], rel=1e-12) and ebond[k] == pytest.approx(K * dr[k] ** 2, rel=1e-12)
    assert dissipated[1] == 0.0
    assert -fx[2] == pytest.approx(envelope(2 * D0), rel=1e-9) and -fx[7] == pytest.approx(envelope(3 * D0), rel=1e-9)
    s2 = envelope(2 * D0) / (2 * D0)  # the secant at h = 2 d0
    assert -fx[3] == pytest.approx(s2 * D0, rel=1e-9) and ebond[3] == pytest.approx(0.5 * s2 * D0 ** 2, rel=1e-9)
    assert fx[5] / fx[3] == pytest.approx(1.5, rel=1e-9)  # reloading: the same secant
    assert fx[6] == fx[2] and dissipated[6] == dissipated[5] == dissipated[2]  # back to h: nothing more
    for k in (4, 9, 12):  # compression: the undamaged stiffness
        assert fx[k] == pytest.approx(-2 * K * dr[k], rel=1e-12) and fx[k] > 0
    assert fx[10] == 0.0 and fx[11] == 0.0 and ebond[10] == 0.0  # h >= df: no tension left
    assert out[10, 4] == 1  # (a fully failed bond stays damaged, and in the list)


def test_the_history_is_irreversible_and_bond_local_reports_it(tmp_path):
    """compute bond/local ... b1 at each probe: the largest stretch past d0 so far on bond 1-3
    (moving back heals nothing), 0 on the unstretched bond 1-2."""
    xs, deck = _path_deck(tmp_path)
    _run(tmp_path, deck)
    h = 0.0
    for k, x in enumerate(xs):
        dr = x - R0
        if dr > h and dr > D0:
            h = dr
        assert _history(tmp_path, k) == {(1, 2): 0.0, (1, 3): h}, k
    assert h == xs[PATH.index(6.0)] - R0


# the energy damage dissipates

def test_a_quasi_static_ramp_dissipates_the_area_between_envelope_and_secant(tmp_path):
    """A ramp of N run 0 steps of atom 2 to h = 3 d0 (velocities zero, so no half kick): f_damage[1]
    is the work the ramp did on the bond (along each step's secant) less the energy the bond
    holds at h, to round-off, and tends to the area between the envelope and the secant,
    W_env(h) - s(h) h^2 / 2 = K d0 df (h - d0) / (df - d0), as the steps shrink (it exceeds it
    by about the step over h)."""
    n, h = 120, 3 * D0
    _data(tmp_path / "data.lmp", [(0.0, 0.0), (R0, 0.0)], [(1, 2)])
    deck = _head() + LOCAL + f"""variable i loop {n}
label ramp
variable x atom {R0!r}+$i*{h / n!r}
set atom 2 x v_x
run 0 post no
next i
jump SELF ramp
print "$(f_damage[1]:%.17g) $(ebond:%.17g)" file out.txt
"""
    _run(tmp_path, deck)
    dissipated, stored = _out(tmp_path)[0]
    bond, work, x_prev = Bond(), 0.0, R0
    for i in range(1, n + 1):
        x = R0 + i * (h / n)
        s = secant(bond.h)
        work += 0.5 * s * ((x - R0) ** 2 - (x_prev - R0) ** 2)  # along the last secant, up to x
        bond.evaluate((0.0, 0.0), (x, 0.0))
        x_prev = x
    assert stored == pytest.approx(0.5 * secant(bond.h) * bond.h ** 2, rel=1e-12)
    assert dissipated == pytest.approx(work - stored, rel=1e-12)
    assert dissipated == pytest.approx(bond.dissipated, rel=1e-14)
    area = K * D0 * DF * (h - D0) / (DF - D0)
    assert 0 < dissipated - area < 2 * (h / n) / D0 * area


def test_a_dynamic_failure_conserves_ke_plus_pe_plus_dissipated(tmp_path):
    """Two atoms flying apart at twice the bond's fracture energy K d0 df, fix nve: through the
    damage KE + ebond + f_damage[1] stays within 1e-4 of its start, and once the bond carries
    no force (h >= df) it is the start to round-off (the half kick's term makes the count exact;
    without it the total is off by about 1 %); f_damage[1] is K d0 df to the time step's accuracy."""
    _data(tmp_path / "data.lmp", [(-R0 / 2, 0.0), (R0 / 2, 0.0)], [(1, 2)])
    v = 0.2236  # m/s each: KE = m v^2 = 2 K d0 df
    deck = _head() + f"""velocity all set 0.0 0.0 0.0
set atom 1 vx {-v!r}
set atom 2 vx {v!r}
timestep 1e-6
fix i all nve
variable total equal ke+ebond+f_damage[1]
thermo_style custom step ke ebond f_damage[1] f_damage[2] v_total
thermo_modify format float %.17g
thermo 10
run 300
"""
    _run(tmp_path, deck)
    log = (tmp_path / "log.lammps").read_text().split("Step")[-1].split("Loop")[0]
    rows = np.array([[float(v) for v in ln.split()] for ln in log.strip().splitlines()[1:]])
    ke0 = MASS * v * v
    assert rows[0, 1] == pytest.approx(ke0, rel=1e-12) and rows[0, 5] == rows[0, 1]
    assert np.all(np.abs(rows[:, 5] - ke0) < 1e-4 * ke0)
    failed = rows[:, 2] == 0.0
    assert failed[-1] and not failed[5] and rows[-1, 4] == 1
    np.testing.assert_allclose(rows[failed, 5], ke0, rtol=1e-13)
    assert rows[-1, 3] == pytest.approx(K * D0 * DF, rel=1e-3)


# refusals

@pytest.mark.parametrize("old, new, message", [
    ("newton on\n", "newton off\n", "fix hlpm/damage needs newton_bond on"),
    ("fix damage all hlpm/damage\n", "", "needs exactly one fix hlpm/damage (the bonds' history), not 0"),
    ("fix damage all hlpm/damage\n", "fix damage all hlpm/damage\nfix again all hlpm/damage\n", "not 2"),
    ("comm_modify vel yes", "comm_modify", "needs comm_modify vel yes"),
    (f"{D0!r} {DF!r}", f"{DF!r} {D0!r}", "needs 0 < d0 < df"),
    (f"{D0!r} {DF!r}", f"1e-5x {DF!r}", "d0 must be a finite number, not '1e-5x'"),
])
def test_a_deck_it_cannot_run_is_one_error_naming_it(tmp_path, old, new, message):
    _data(tmp_path / "data.lmp", [(0.0, 0.0), (R0, 0.0)], [(1, 2)])
    deck = _head()
    assert old in deck
    out = _refused(tmp_path, deck.replace(old, new) + "run 0\n")
    assert message in out, out[-1500:]


# restarts

def test_a_restart_keeps_the_history_and_the_dissipated_total(tmp_path):
    """write_restart and hlpm/write_restart after damage in three steps, then clear /
    read_restart and fix hlpm/damage again (same ID): the same forces, energy, f_damage[1] and
    [2] and b1 at once, and three more steps of damage after the restart give the run that never
    stopped, bit for bit (rank 0 goes on with the restored total: the same running sum)."""
    _data(tmp_path / "data.lmp", [(0.0, 0.0), (-R0, 0.0), (R0, 0.0)], [(1, 2), (1, 3)])
    x1, x2 = R0 + 2 * D0, R0 + 1.5 * D0
    more = "".join(f"set atom 3 x {R0 + u * D0!r}\nrun 0 post no\n" for u in (2.6, 3.3)) + f"set atom 3 x {R0 + 3.7 * D0!r}\n"
    damage = "".join(f"set atom 3 x {R0 + u * D0!r}\nrun 0 post no\n" for u in (1.3, 1.7))
    deck = _head() + LOCAL + damage + f"set atom 3 x {x1!r}\nrun 0 post no\nset atom 3 x {x2!r}\n" + _probe(0, 3)
    deck += "write_restart a.restart\nhlpm/write_restart b.restart\n" + more + _probe(1, 3)
    for k, name in ((2, "a"), (4, "b")):
        deck += f"""clear
atom_modify map array sort 0 0.0
read_restart {name}.restart
comm_modify vel yes cutoff {3 * R0!r}
fix damage all hlpm/damage
{LOCAL}{_probe(k, 3)}{more}{_probe(k + 1, 3)}"""
    _run(tmp_path, deck)
    out = _out(tmp_path)
    assert out[0, 3] > 0 and out[1, 3] > out[0, 3] and out[0, 4] == 1
    for k in (2, 4):
        np.testing.assert_array_equal(out[k], out[0])
        np.testing.assert_array_equal(out[k + 1], out[1])
        assert _history(tmp_path, k) == _history(tmp_path, 0) and _history(tmp_path, k + 1) == _history(tmp_path, 1)
    assert _history(tmp_path, 0)[(1, 3)] == x1 - R0


def test_a_foreign_damage_record_is_refused(tmp_path):
    """fix hlpm/damage's global record carries its tag and count: a restart whose count differs
    is one error naming the fix."""
    _data(tmp_path / "data.lmp", [(0.0, 0.0), (R0, 0.0)], [(1, 2)])
    _run(tmp_path, _head() + "run 0 post no\nwrite_restart ok.restart\n")
    data = bytearray((tmp_path / "ok.restart").read_bytes())
    head = struct.pack("<dd", float(tag32("fix hlpm/damage")), 1.0)
    assert data.count(head) == 1
    at = data.find(head)
    data[at + 8:at + 16] = struct.pack("<d", 2.0)
    (tmp_path / "bad.restart").write_bytes(bytes(data))
    out = _refused(tmp_path, "read_restart bad.restart\ncomm_modify vel yes\nfix damage all hlpm/damage\nrun 0\n")
    assert "written by another version of fix hlpm/damage" in out, out[-1500:]


# fix hlpm/break beside a damaged bond

def test_a_break_leaves_the_survivor_history_in_its_slot(tmp_path):
    """Atom 1 stores bond 1-2 (slot 0) and 1-3 (slot 1).  1-3 is damaged to 2 d0 and unloaded,
    1-2 to 3 d0, then pulled to 4.5 d0 (the set-up's force pass damages it so far) past
    Rmax = r0 + 4 d0 and broken by fix hlpm/break (unfused with this style) at step 1: its energy
    at removal is its secant's, s(h) dr^2 / 2 at h = dr (fix hlpm/break's account reads
    Bond::single, at the slot's h: the undamaged K dr^2 if it missed it), and bond 1-3's history
    moves down to slot 0: b1 and the force at a stretch of d0 are 1-3's, not 1-2's."""
    _data(tmp_path / "data.lmp", [(0.0, 0.0), (-R0, 0.0), (R0, 0.0)], [(1, 2), (1, 3)])
    h3, h2 = 2 * D0, 3 * D0
    rmax, pulled = R0 + 4 * D0, R0 + 4.5 * D0
    deck = _head() + LOCAL + f"""set atom 3 x {R0 + h3!r}
run 0 post no
set atom 3 x {R0!r}
set atom 2 x {-(R0 + h2)!r}
run 0 post no
set atom 2 x {-pulled!r}
fix brk all hlpm/break 1 1 {rmax!r}
run 1
print "$(f_brk[2]:%.17g) $(f_brk[3]:%.17g) $(bonds) $(f_damage[1]:%.17g)" file brk.txt
unfix brk
set atom 3 x {R0 + D0!r}
""" + _probe(0, 3)
    _run(tmp_path, deck)
    nbroken, released, nbonds, dissipated = np.loadtxt(tmp_path / "brk.txt")
    assert nbroken == 1 and nbonds == 1
    b2, b3 = Bond(), Bond()
    b3.evaluate((0.0, 0.0), (R0 + h3, 0.0))
    b2.evaluate((0.0, 0.0), (-(R0 + h2), 0.0))
    e2, _ = b2.evaluate((0.0, 0.0), (-pulled, 0.0))
    assert dissipated == pytest.approx(b2.dissipated + b3.dissipated, rel=1e-14)
    dr = pulled - R0
    assert b2.h == dr and released == pytest.approx(e2, rel=1e-12)
    assert released == pytest.approx(0.5 * secant(4.5 * D0) * (4.5 * D0) ** 2, rel=1e-9) and released < 0.5 * K * dr * dr
    assert _history(tmp_path, 0) == {(1, 3): b3.h}
    fx = _out(tmp_path)[0, 0]
    e, f = b3.evaluate((0.0, 0.0), (R0 + D0, 0.0))
    assert fx == f[0] and fx == pytest.approx(-secant(h3) * D0, rel=1e-9)


# 2 ranks

def _migrate_case(tmp_path, ranks):
    """Bond 1-2 across the split of 2 ranks (atom 1, which stores it, left, atom 2 right), damaged
    to 2 d0 and unloaded; then both atoms moved 2 R0 right (atom 1 and its history to the other
    rank), probed, damaged further to 3 d0, probed, and written to a restart that one rank reads."""
    _data(tmp_path / "data.lmp", [(-R0 / 2, 0.0), (R0 / 2, 0.0)], [(1, 2)])
    deck = _head(ranks) + LOCAL + f"""set atom 2 x {R0 / 2 + 2 * D0!r}
run 0 post no
set atom 2 x {R0 / 2 + D0!r}
{_probe(0, 2)}displace_atoms all move {2 * R0!r} 0.0 0.0
{_probe(1, 2)}set atom 2 x {2 * R0 + R0 / 2 + 3 * D0!r}
{_probe(2, 2)}write_restart m.restart
"""
    _run(tmp_path, deck, ranks)
    return _out(tmp_path), [_history(tmp_path, k) for k in range(3)]


def _check_migrate(out, hist):
    assert hist[0] == hist[1] and hist[0][(1, 2)] == pytest.approx(2 * D0, rel=1e-9)
    assert hist[2][(1, 2)] == pytest.approx(3 * D0, rel=1e-9)
    s2 = secant(hist[0][(1, 2)])
    assert out[0, 0] == pytest.approx(-s2 * D0, rel=1e-9) and out[1, 0] == pytest.approx(out[0, 0], rel=1e-9)
    assert out[0, 3] == out[1, 3] > 0 and out[2, 3] > out[1, 3] and list(out[:, 4]) == [1, 1, 1]


def test_the_history_migrates_with_its_atom(tmp_path):
    _check_migrate(*_migrate_case(tmp_path, 1))


@pytest.mark.mpi
def test_the_history_migrates_between_two_ranks_as_serial(tmp_path):
    """On 2 ranks (atom 1 moves from rank 0 to rank 1 with its history, the bond's partner a
    ghost before) the same forces, energies, f_damage vector and b1 as serial, bit for bit; the
    2-rank restart read on one rank gives them again."""
    (tmp_path / "one").mkdir()
    (tmp_path / "two").mkdir()
    one, two = _migrate_case(tmp_path / "one", 1), _migrate_case(tmp_path / "two", 2)
    _check_migrate(*two)
    np.testing.assert_array_equal(two[0], one[0])
    assert two[1] == one[1]
    read = tmp_path / "two" / "read"
    read.mkdir()
    _run(read, f"""atom_modify map array sort 0 0.0
read_restart ../m.restart
comm_modify vel yes cutoff {3 * R0!r}
fix damage all hlpm/damage
{LOCAL}{_probe(0, 2)}""")
    np.testing.assert_array_equal(_out(read)[0], one[0][2])
    assert _history(read, 0) == one[1][2]
