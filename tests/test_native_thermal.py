"""The plugin's thermal parts on small hand-made decks, against closed forms computed here:
fix hlpm/conduct with a per-atom heat capacity and its timing (the thermal step at the start of
each block of Nevery steps), bond_style hlpm/thermal's soften table (and its restart), fix
hlpm/break's check on the mechanical stretch under hlpm/thermal, and its burn / expose keywords
(serial and on 2 ranks)."""

import math

import numpy as np
import pytest

R0 = 1e-3  # m
K = 50.0  # bond_coeff K (E = K (r - r_t)^2, J/m^2)


def _data(path, x, bonds, btypes=None, angles=(), nbtypes=1, margin=2.0):
    """A data file (atom_style angle, mass 1e-6 kg) of the 2D points x (n x 2), bonds (pairs,
    0-based) of types btypes (1-based, default 1) and angles (triples, type 1)."""
    x = np.asarray(x, float)
    lo, hi = (x.min(axis=0) - margin * R0).tolist(), (x.max(axis=0) + margin * R0).tolist()
    btypes = np.ones(len(bonds), int) if btypes is None else btypes
    lines = ["hlpm_lammps test", "", f"{len(x)} atoms", "1 atom types", f"{len(bonds)} bonds",
             f"{nbtypes} bond types"]
    if len(angles):
        lines += [f"{len(angles)} angles", "1 angle types"]
    lines += ["", f"{lo[0]!r} {hi[0]!r} xlo xhi", f"{lo[1]!r} {hi[1]!r} ylo yhi", "-0.5 0.5 zlo zhi", "",
              "Masses", "", "1 1e-6", "", "Atoms # angle", ""]
    lines += [f"{i + 1} 1 1 {p[0]!r} {p[1]!r} 0.0" for i, p in enumerate(x.tolist())]
    lines += ["", "Bonds", ""] + [f"{k + 1} {t} {a + 1} {b + 1}" for k, ((a, b), t) in enumerate(zip(bonds, btypes))]
    if len(angles):
        lines += ["", "Angles", ""] + [f"{k + 1} 1 {a + 1} {b + 1} {c + 1}" for k, (a, b, c) in enumerate(angles)]
    path.write_text("\n".join(lines) + "\n")


def _head(properties, bond_style, extra=""):
    """The deck up to the bond style (the environment's lmp loads the plugin at its start): 2D, SI, newton on, per-atom properties
    d_<name> (ghost yes) for each name."""
    return f"""units si
dimension 2
boundary f f p
atom_style angle
atom_modify map array sort 0 0.0
newton on
{extra}
fix props all property/atom {' '.join('d_' + p for p in properties)} ghost yes
read_data data.lmp
{bond_style}
special_bonds lj/coul 0 1 1
comm_modify cutoff {3 * R0!r}
"""


def _run(folder, deck, ranks=1):
    """The deck run by the environment's lmp (under mpiexec with ranks > 1) in folder."""
    from conftest import run_lmp

    (folder / "in.lmp").write_text(deck)
    run_lmp(folder, ranks, timeout=60)


def _dump(name, columns):
    """write_dump of the columns (id first), sorted by id, at full precision."""
    return f"write_dump all custom {name} id {' '.join(columns)} modify sort id format float %.17g"


def _read(path):
    """A write_dump file's columns after id, rows in id order (ids 1..n)."""
    rows = np.atleast_2d(np.loadtxt(path, skiprows=9))
    assert np.array_equal(rows[:, 0], np.arange(1, len(rows) + 1))
    return rows[:, 1:]


def _triangular(nx, ny):
    """A triangular patch of nx x ny sites at spacing R0: (positions n x 2, bonds 0-based pairs
    lower index first, straight angles (a, centre, c))."""
    x = np.array([((i + 0.5 * (j % 2)) * R0, j * math.sqrt(3) / 2 * R0) for j in range(ny) for i in range(nx)])
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    bonds = [(a, b) for a in range(len(x)) for b in range(a + 1, len(x)) if abs(d[a, b] - R0) < 1e-6 * R0]
    angles = []
    for c in range(len(x)):
        nb = [b for a, b in bonds if a == c] + [a for a, b in bonds if b == c]
        for p in nb:
            for q in nb:
                if p < q and np.linalg.norm(x[p] + x[q] - 2 * x[c]) < 1e-6 * R0:
                    angles.append((p, c, q))
    return x, np.array(bonds), angles


def _broken(folder):
    """fix hlpm/break's log: {(id1, id2)} (1-based) of the bonds it broke."""
    rows = [ln.split() for ln in (folder / "breaks.log").read_text().splitlines() if ln and not ln.startswith("#")]
    return {(int(a), int(b)) for _, a, b in rows}


# fix hlpm/conduct

def _euler(T, pairs, G, mC, Q, hA, gas, dt):
    """One forward-Euler step of fix hlpm/conduct's equation, every term from T."""
    heat = np.zeros_like(T)
    for a, b in pairs:
        q = G * (T[b] - T[a])
        heat[a] += q
        heat[b] -= q
    return T + dt * (heat + Q + hA * (gas - T)) / mC


CHAIN_T = np.array([300.0, 400.0, 700.0])
CHAIN_MC = np.array([1e-3, 2e-3, 5e-4])  # J/K
CHAIN_HA = np.array([0.0, 1e-3, 4e-4])  # W/K
G, Q, GAS, DT = 2e-3, 1e-2, 1200.0, 0.05


def _chain_deck(every, runs):
    set_lines = "\n".join(f"set atom {i + 1} d_T {float(CHAIN_T[i])!r} d_mC {float(CHAIN_MC[i])!r} d_hA {float(CHAIN_HA[i])!r}" for i in range(3))
    steps = "\n".join(f"run {n}\n{_dump(f'T{k}.dump', ['d_T'])}" for k, n in enumerate(runs))
    return _head(["T", "mC", "hA"], "bond_style zero\nbond_coeff *") + f"""{set_lines}
fix cond all hlpm/conduct {every} {DT!r} d_mC {G!r} source {Q!r} convection d_hA {GAS!r}
{steps}
"""


def test_conduct_per_atom_heat_capacity_is_one_euler_step(tmp_path):
    """fix hlpm/conduct ... d_mC: a 3-atom chain with its own heat capacity, source and convection
    on each atom; one step of dt gives the forward-Euler temperatures, to 1e-14."""
    x = np.array([[0.0, 0.0], [R0, 0.0], [2 * R0, 0.0]])
    _data(tmp_path / "data.lmp", x, [(0, 1), (1, 2)])
    _run(tmp_path, _chain_deck(1, [1]))
    expect = _euler(CHAIN_T, [(0, 1), (1, 2)], G, CHAIN_MC, Q, CHAIN_HA, GAS, DT)
    assert np.all(np.abs(expect - CHAIN_T) > 1.0)  # every atom moved
    np.testing.assert_allclose(_read(tmp_path / "T0.dump")[:, 0], expect, rtol=1e-14, atol=0)


def test_conduct_steps_at_the_start_of_each_block_of_nevery(tmp_path):
    """Nevery = 3 over 6 steps: the thermal step is taken at steps 1 and 4 (in initial_integrate),
    not 3 and 6: after steps 1 and 3 one Euler step, after steps 4 and 6 two."""
    x = np.array([[0.0, 0.0], [R0, 0.0], [2 * R0, 0.0]])
    _data(tmp_path / "data.lmp", x, [(0, 1), (1, 2)])
    _run(tmp_path, _chain_deck(3, [1, 2, 1, 2]))  # dumps at steps 1, 3, 4, 6
    one = _euler(CHAIN_T, [(0, 1), (1, 2)], G, CHAIN_MC, Q, CHAIN_HA, GAS, DT)
    two = _euler(one, [(0, 1), (1, 2)], G, CHAIN_MC, Q, CHAIN_HA, GAS, DT)
    for k, expect in enumerate([one, one, two, two]):
        np.testing.assert_allclose(_read(tmp_path / f"T{k}.dump")[:, 0], expect, rtol=1e-14, atol=0)


# bond_style hlpm/thermal's soften table

ALPHA, TREF = 2e-5, 300.0
SOFT = [(400.0, 1.0), (600.0, 0.5), (1000.0, 0.2)]  # (T_k, f_k)
# dimers: (T_i, T_j, bond type): Tbar below the table, between points (twice), at a point,
# beyond it; and a type-2 bond (no table: f = 1)
DIMERS = [(300.0, 350.0, 1), (450.0, 550.0, 1), (650.0, 950.0, 1), (580.0, 620.0, 1), (1100.0, 1500.0, 1), (700.0, 900.0, 2)]


def _soften(Tbar):
    T, f = np.array(SOFT).T
    return float(np.interp(Tbar, T, f))  # piecewise linear, constant beyond both ends


def _soften_deck(tmp_path):
    x, bonds, types = [], [], []
    for k, (_, _, t) in enumerate(DIMERS):
        stretch = 1.0 + 0.01 * (k + 1)
        x += [[0.0, 5 * k * R0], [stretch * R0, 5 * k * R0]]
        bonds.append((2 * k, 2 * k + 1))
        types.append(t)
    _data(tmp_path / "data.lmp", x, bonds, types, nbtypes=2)
    table = " ".join(f"{T!r} {f!r}" for T, f in SOFT)
    style = f"""bond_style hlpm/thermal
bond_coeff 1 {K!r} {R0!r} {ALPHA!r} {TREF!r} soften {len(SOFT)} {table}
bond_coeff 2 {K!r} {R0!r} {ALPHA!r} {TREF!r}"""
    temps = "\n".join(f"set atom {2 * k + 1} d_T {Ti!r}\nset atom {2 * k + 2} d_T {Tj!r}" for k, (Ti, Tj, _) in enumerate(DIMERS))
    return np.array(x), _head(["T"], style) + temps + "\n"


def test_soften_table_scales_the_stiffness(tmp_path):
    """bond_coeff t K r0 alpha T_ref soften N T1 f1 ...: stretched dimers at step 0 carry
    F = 2 K f(Tbar) (r - r_t) with f piecewise linear in Tbar and clamped beyond the table (and
    f = 1 on a type without one), to 1e-12; the bond energy is sum K f (r - r_t)^2 and the
    tables survive write_restart / read_restart (the same forces after it)."""
    x, deck = _soften_deck(tmp_path)
    deck += f"""thermo_style custom step ebond
run 0 post no
{_dump('f.dump', ['fx', 'fy'])}
print "$(ebond:%.17g)" file ebond.txt
write_restart soft.restart
"""
    _run(tmp_path, deck)
    fx = _read(tmp_path / "f.dump")[:, 0]
    expect, energy = [], 0.0
    for k, (Ti, Tj, t) in enumerate(DIMERS):
        Tbar = 0.5 * (Ti + Tj)
        f = _soften(Tbar) if t == 1 else 1.0
        dr = (x[2 * k + 1, 0] - x[2 * k, 0]) - R0 * (1 + ALPHA * (Tbar - TREF))
        expect += [2 * K * f * dr, -2 * K * f * dr]
        energy += K * f * dr * dr
    expect = np.array(expect)
    assert len({round(abs(e / expect[0]), 6) for e in expect[::2]}) == len(DIMERS)  # all different
    np.testing.assert_allclose(fx, expect, rtol=1e-12, atol=0)
    assert float((tmp_path / "ebond.txt").read_text()) == pytest.approx(energy, rel=1e-12)

    (tmp_path / "data.lmp").unlink()
    _run(tmp_path, f"""units si
dimension 2
boundary f f p
atom_style angle
atom_modify map array sort 0 0.0
newton on
read_restart soft.restart
fix props all property/atom d_T ghost yes
special_bonds lj/coul 0 1 1
comm_modify cutoff {3 * R0!r}
run 0 post no
{_dump('f2.dump', ['fx', 'fy', 'd_T'])}
""")
    again = _read(tmp_path / "f2.dump")
    np.testing.assert_array_equal(again[:, 2], np.ravel([(Ti, Tj) for Ti, Tj, _ in DIMERS]))  # d_T restored
    np.testing.assert_array_equal(again[:, 0], fx)


# fix hlpm/break on the mechanical stretch

EPS = 0.01  # failure strain: Rmax = (1 + EPS) r0


@pytest.mark.parametrize("dT, extra, breaks", [(1000.0, 0.0, False), (0.0, 0.0, True), (1000.0, 0.5 * EPS, False),
                                               (1000.0, 2 * EPS, True)])
def test_break_checks_the_mechanical_stretch(dT, extra, breaks, tmp_path):
    """A triangular patch at positions scaled by (1 + alpha 1000 K)(1 + extra), alpha 1000 K = 10
    times the failure strain: heated by dT = 1000 K (free thermal expansion) nothing breaks, nor
    with a further half the failure strain; unheated, or heated with twice the failure strain on
    top, bonds break (vector [2] > 0), each taking K (r - r_t)^2 into [3] (velocities zero)."""
    alpha = 10 * EPS / 1000.0
    scale = (1 + alpha * 1000.0) * (1 + extra)
    x, bonds, _ = _triangular(5, 4)
    _data(tmp_path / "data.lmp", x * scale, bonds)
    deck = _head(["T"], f"bond_style hlpm/thermal\nbond_coeff 1 {K!r} {R0!r} {alpha!r} 300.0") + f"""set group all d_T {300.0 + dT!r}
fix brk all hlpm/break 1 1 {(1 + EPS) * R0!r} log breaks.log
run 1
print "$(f_brk[1]:%.17g) $(f_brk[2]:%.17g) $(f_brk[3]:%.17g) $(f_brk[5]:%.17g) $(bonds)" file vec.txt
"""
    _run(tmp_path, deck)
    now, total, energy, burnt, left = np.loadtxt(tmp_path / "vec.txt")
    assert burnt == 0 and now == total and left == len(bonds) - total
    assert (total > 0) == breaks and len(_broken(tmp_path)) == total
    if breaks:
        r = R0 * scale
        dr = r - R0 * (1 + alpha * dT)
        assert energy == pytest.approx(total * K * dr * dr, rel=1e-9)


# fix hlpm/break ... burn d_Tb expose d_hA d_hAx

BURN_NX, BURN_NY = 8, 5


def _burn_case(tmp_path, ranks):
    """The triangular patch (perturbed: every bond stores energy) with atoms A and B (neighbours)
    above their burning temperatures, C hot but never burning
    (Tb = 0), D below its own; one check, then two more steps: (positions, bonds, angles,
    vector after the first step, after the last, bonds and angles left, d_hA, broken set)."""
    x, bonds, angles = _triangular(BURN_NX, BURN_NY)
    x = x + 0.01 * R0 * np.random.default_rng(5).standard_normal(x.shape)
    n = len(x)
    _data(tmp_path / "data.lmp", x, bonds, angles=angles)
    # 0-based; on 2 ranks A and B lie left of the split, their neighbour A + 1 right of it: it is
    # exposed only through bonds rank 0 holds (stored with their lower ID, A's and B's)
    A, B, C, D = 2 * BURN_NX + 3, BURN_NX + 3, 3 * BURN_NX + 7, BURN_NX + 6
    T, Tb = np.full(n, 300.0), np.zeros(n)
    T[[A, B, C, D]] = [1000.0, 900.0, 2000.0, 500.0]
    Tb[[A, B, D]] = [800.0, 850.0, 800.0]
    hA = np.full(n, 0.1)
    nbA = [b for a, b in bonds if a == A and b != B] + [a for a, b in bonds if b == A]
    hA[nbA[0]] = 5.0  # an exposed atom above its hAx: stays
    hA[B] = 0.0  # B burns behind a shield (it never faced the gas): it exposes nothing
    hAx = 2.0 + 0.01 * np.arange(n)
    sets = "\n".join(f"set atom {i + 1} d_T {float(T[i])!r} d_Tb {float(Tb[i])!r} d_hA {float(hA[i])!r} d_hAx {float(hAx[i])!r}" for i in range(n))
    deck = _head(["T", "Tb", "hA", "hAx"], f"bond_style harmonic\nbond_coeff 1 {K!r} {R0!r}\nangle_style zero\nangle_coeff *",
                 extra="processors 2 1 1" if ranks > 1 else "") + f"""{sets}
fix brk all hlpm/break 1 1 {1.5 * R0!r} log breaks.log burn d_Tb expose d_hA d_hAx
run 1
print "$(f_brk[1]:%.17g) $(f_brk[2]:%.17g) $(f_brk[3]:%.17g) $(f_brk[4]:%.17g) $(f_brk[5]:%.17g)" file vec1.txt
run 2
print "$(f_brk[1]:%.17g) $(f_brk[2]:%.17g) $(f_brk[3]:%.17g) $(f_brk[4]:%.17g) $(f_brk[5]:%.17g) $(bonds) $(angles)" file vec2.txt
{_dump('hA.dump', ['d_hA'])}
"""
    _run(tmp_path, deck, ranks)
    return dict(x=x, bonds=bonds, angles=angles, A=A, B=B, hA=hA, hAx=hAx, vec1=np.loadtxt(tmp_path / "vec1.txt"),
                vec2=np.loadtxt(tmp_path / "vec2.txt"), out_hA=_read(tmp_path / "hA.dump")[:, 0], broken=_broken(tmp_path))


def _check_burn(c):
    x, bonds, A, B = c["x"], c["bonds"], c["A"], c["B"]
    fire = {A, B}
    gone = [(a, b) for a, b in bonds if a in fire or b in fire]
    assert c["broken"] == {(a + 1, b + 1) for a, b in gone}  # every bond of A and B, no other
    assert len(gone) == 11  # 6 + 6, the bond A-B once
    exposed = {a for pair in gone for a in pair if A in pair} - fire  # only A faced the fire (d_hA > 0)
    assert {a for pair in gone for a in pair} - fire - exposed  # some of B's neighbours stay shielded
    expect_hA = c["hA"].copy()
    for i in exposed:
        expect_hA[i] = max(c["hA"][i], c["hAx"][i])
    np.testing.assert_array_equal(c["out_hA"], expect_hA)
    assert np.count_nonzero(c["out_hA"] != c["hA"]) == len(exposed) - 1  # the one already above stays
    gone_set = set(gone)
    lost = [(p, q, r) for p, q, r in c["angles"] if tuple(sorted((p, q))) in gone_set or tuple(sorted((q, r))) in gone_set]
    r = np.linalg.norm(x[bonds[:, 0]] - x[bonds[:, 1]], axis=1)
    energy = float(np.sum([K * (r[k] - R0) ** 2 for k, (a, b) in enumerate(bonds) if (a, b) in gone_set]))
    now, total, released, nang, burnt = c["vec1"]
    assert now == total == burnt == len(gone) and nang == len(lost) and len(lost) > 0
    assert released == pytest.approx(energy, rel=1e-12) and energy > 0
    now2, total2, released2, nang2, burnt2, nbonds, nangles = c["vec2"]
    assert now2 == 0 and (total2, released2, nang2, burnt2) == (total, released, nang, burnt)  # nothing more
    assert nbonds == len(bonds) - len(gone) and nangles == len(c["angles"]) - len(lost)


def test_burn_breaks_every_bond_of_a_burning_atom_and_exposes_its_neighbours(tmp_path):
    """fix hlpm/break ... burn d_Tb expose d_hA d_hAx: atoms A, B (neighbours) at d_T >= d_Tb lose
    all their bonds in the first check (11 bonds, more than one per atom), their angles with them;
    A's neighbours' d_hA become max(d_hA, d_hAx) (A faced the fire, d_hA > 0), B's others keep
    theirs (B, d_hA = 0, burnt behind a shield), and nothing else's changes (nor A's, B's, nor a
    hot atom's with d_Tb = 0); vector [1] [2] [5] count them, [3] their energy; nothing more
    breaks after."""
    _check_burn(_burn_case(tmp_path, 1))


@pytest.mark.mpi
def test_burn_on_two_ranks_as_serial(tmp_path):
    """The same on 2 ranks, with an exposed end that is a ghost on the only rank holding its bonds
    to A and B: the identical broken set, counts and d_hA."""
    (tmp_path / "one").mkdir()
    (tmp_path / "two").mkdir()
    one, two = _burn_case(tmp_path / "one", 1), _burn_case(tmp_path / "two", 2)
    _check_burn(two)
    right = two["x"][:, 0] > 0.5 * (two["x"][:, 0].min() + two["x"][:, 0].max())  # rank 1's atoms
    assert not right[two["A"]] and not right[two["B"]] and right[two["A"] + 1] and two["out_hA"][two["A"] + 1] > 1.0
    assert two["broken"] == one["broken"]
    np.testing.assert_array_equal(two["out_hA"], one["out_hA"])
    np.testing.assert_array_equal(two["vec1"][[0, 1, 3, 4]], one["vec1"][[0, 1, 3, 4]])
