"""The LAMMPS input deck, filled from ``templates/in.lmp`` (string.Template placeholders).

The deck runs unchanged with ``lmp -in in.lmp`` and ``mpiexec -n N lmp -in in.lmp``; the Python
driver executes everything above the ``# ---- run ----`` line and then runs in chunks.
"""

import math
from importlib import resources
from string import Template

import numpy as np

from .. import __version__

RUN_MARKER = "# ---- run ----"


def _num(x):
    """A number as LAMMPS input, exactly (shortest round-trip repr)."""
    return repr(float(x))


def id_ranges(index):
    """LAMMPS id tokens for 0-based indices: contiguous runs as 'a:b' (ids are index + 1)."""
    ids = np.unique(np.asarray(index)) + 1
    if ids.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(ids) != 1)
    starts = np.concatenate([[ids[0]], ids[breaks + 1]])
    ends = np.concatenate([ids[breaks], [ids[-1]]])
    return [f"{a}" if a == b else f"{a}:{b}" for a, b in zip(starts.tolist(), ends.tolist())]


def group_commands(name, index, per_line=40):
    tokens = id_ranges(index)
    return [f"group           {name} id {' '.join(tokens[i:i + per_line])}" for i in range(0, len(tokens), per_line)]


def probe_columns(model):
    """(series column name, variable command) pairs of the probes: displacement and velocity."""
    axes = "xyz"[: 3 if model.dimension == 3 else 2]
    out = []
    for p, probe in enumerate(model.probes):
        pid = probe.index + 1
        for a, ax in enumerate(axes):
            out.append((f"v_pr{p}u{ax}", f"variable        pr{p}u{ax} equal "
                                         f"{ax}[{pid}]-({_num(probe.position[a] * model.deck_length)})"))
        for ax in axes:
            out.append((f"v_pr{p}v{ax}", f"variable        pr{p}v{ax} equal v{ax}[{pid}]"))
    return out


def load_columns(model):
    """Series columns of the loads: traction fix energies and constraint reaction sums."""
    cols = []
    for i, load in enumerate(model.loads):
        if load.kind == "traction":
            cols.append(f"f_load{i}")
        elif load.kind == "velocity" and np.any(load.velocity != 0):
            cols += [f"f_load{i}[{a + 1}]" for a in range(3)]
    return cols


def broken_column(model):
    """The series column counting broken bonds: fix bond/break's total, their sum over bond
    types, or a zero when breaking is off."""
    if not model.case.interaction.breaking:
        return "v_nobreak"
    single = len(model.bond_types) == 1 and not model.compressive_failure and not model.quartic
    return "f_brk[2]" if single else "v_nbroken"


def series_columns(model):
    """Column names of series.dat after TimeStep, in order (both engines write these); v_ncomp
    counts the bonds broken in compression, v_edriver the energy (J) the compression and angle
    checks removed (both set by the driver, see engines/lammps.py)."""
    return (["v_t", "c_ekin", "c_epot", broken_column(model)] + load_columns(model)
            + [c for c, _ in probe_columns(model)] + [c for c, _ in impactor_columns(model)]
            + (["v_ncomp"] if model.compressive_failure else [])
            + (["v_edriver"] if model.driver_checks else []))


def series_length_powers(model):
    """Power of the deck's length unit in each series column (energies 2; lengths, velocities and
    forces 1; time and counts 0): the SI value is the deck's over deck_length ** power."""
    def power(name):
        if name in ("c_ekin", "c_epot", "f_impg", "v_edriver") or (name.startswith("f_load") and "[" not in name):
            return 2
        if name.startswith(("f_load", "v_pr", "v_imp")):
            return 1
        return 0

    return {c: power(c) for c in series_columns(model)}


TABLE_FILE = "bonds.table"


def tabulated(model):
    return any(bt.table is not None for bt in model.bond_types)


def _bond_lines(model):
    if model.quartic:
        s = model.deck_length
        lines = ["bond_style      quartic"]
        for t, bt in enumerate(model.bond_types):
            K, b1, b2, rc, u0 = bt.quartic  # energy/length^4, lengths, energy: scaled to the deck's lengths
            lines.append(f"bond_coeff      {t + 1} {_num(K / s**2)} {_num(b1 * s)} {_num(b2 * s)} {_num(rc * s)} {_num(u0 * s**2)}")
        return lines
    if tabulated(model):
        n = model.bond_types[0].table.n
        return ["bond_style      table linear " + str(n)] + [
            f"bond_coeff      {t + 1} {TABLE_FILE} BOND{t + 1}" for t in range(len(model.bond_types))
        ]
    return ["bond_style      harmonic"] + [
        f"bond_coeff      {t + 1} {_num(bt.k / 2.0)} {_num(bt.r0)}" for t, bt in enumerate(model.bond_types)
    ]


def write_tables(model, path):
    """bonds.table for ``bond_style table`` (one section BOND<t> per bond type)."""
    with open(path, "w") as fh:
        fh.write(f"# hlpm_lammps bond tables for case {model.case.name} (r in m, E in J, F in N, F > 0 repulsive)\n")
        for t, bt in enumerate(model.bond_types):
            bt.table.write(fh, f"BOND{t + 1}")


def no_slip(model):
    return model.impactor is not None and model.impactor.gamma_t > 0.0


def _pair_lines(model):
    """Post-fracture contact (type 1-1) and the rigid particles' contacts (1-2, 1-3, ...), all
    ``pair_style harmonic/cut``; rigid particles do not touch each other.  A no-slip impactor adds
    its tangential drag as ``dpd/ext/tstat`` at zero temperature on the 1-2 pair (hybrid/overlay)."""
    lines = []
    rigid = model.rigid
    if model.contact is None and not rigid and not model.quartic:
        return lines
    s = model.deck_length  # pair K (energy / length^2) is the same in any length unit; cut-offs scale
    r0 = model.case.lattice.r0 * s
    drag = no_slip(model)
    hc = "harmonic/cut " if drag else ""
    lines.append("# contact: unbonded pairs closer than the cut-off repel, E = K (rc - r)^2 (bonded pairs excluded)")
    if drag:
        imp = model.impactor
        lines.append("# no-slip impactor: tangential drag -gamma_t (I - n n) dv within the contact cut-off (T = 0: no noise)")
        lines.append(f"pair_style      hybrid/overlay harmonic/cut dpd/ext/tstat 0.0 0.0 {_num(imp.r_cut)} 4928459")
    else:
        lines.append("pair_style      harmonic/cut")
    lines.append(f"pair_coeff      * * {hc}0.0 {_num(r0)}")
    if model.contact is not None:
        lines.append(f"pair_coeff      1 1 {hc}{_num(model.contact.k / 2.0)} {_num(model.contact.r_cut * s)}")
    for t, r in enumerate(rigid):
        if r.shape == "round":  # a flat punch touches through fix wall/region
            lines.append(f"pair_coeff      1 {t + 2} {hc}{_num(r.k / 2.0)} {_num(r.r_cut)}")
    if drag:
        lines.append(f"pair_coeff      1 2 dpd/ext/tstat 0.0 {_num(model.impactor.gamma_t)} 0.0 0.0 {_num(model.impactor.r_cut)}")
    if model.contact is None:
        lines.append("neigh_modify    exclude type 1 1")
    if model.quartic:  # bond_style quartic's requirement; each intact bond subtracts its pair's pair term
        lines.append("special_bonds   lj 1 1 1")
    else:
        lines.append("special_bonds   lj 0 1 1")
    return lines


def impactor_columns(model):
    """(column, variable command) pairs of the impactor: displacement, velocity, total force."""
    if model.impactor is None:
        return []
    pid = model.n_particles + 1
    imp = model.impactor
    out = []
    for a, ax in enumerate("xyz"[: model.dimension]):
        out.append((f"v_impu{ax}", f"variable        impu{ax} equal {ax}[{pid}]-({_num(imp.position[a])})"))
        out.append((f"v_impv{ax}", f"variable        impv{ax} equal v{ax}[{pid}]"))
        out.append((f"v_impf{ax}", f"variable        impf{ax} equal f{ax}[{pid}]"))
    out.append(("f_impg", None))
    return out


def _punch_commands(model):
    """A flat punch: its core cylinder as a region that moves with the impactor particle, fix
    wall/region on the specimen (E = K (r_cut - d)^2, d the distance to the core), and the wall's
    reaction on the impactor (fix addforce after it, so it reads this step's force)."""
    imp = model.impactor
    a = int(np.flatnonzero(imp.axis)[0])  # the impact axis: imp.axis = -up along coordinate a
    up = -imp.axis[a]
    near = imp.position[a] + up * imp.core_offset  # the core's face
    lo, hi = sorted((near, near + up * imp.core_length))
    c1, c2 = (imp.position[b] for b in range(3) if b != a)
    lines = [
        "# flat punch: region = its core cylinder (radius - edge radius, behind the face by the edge radius),",
        "# moved by the impactor's displacement v_impu*; the specimen touches it through fix wall/region",
        "group           specimen type 1",
        f"region          punch cylinder {'xyz'[a]} {_num(c1)} {_num(c2)} {_num(imp.core_radius)} {_num(lo)} {_num(hi)} "
        "side out move v_impux v_impuy v_impuz units box",
        f"fix             punch specimen wall/region punch harmonic {_num(imp.k / 2.0)} 1.0 {_num(imp.r_cut)}",
        "fix_modify      punch energy yes",
    ]
    for b, ax in enumerate("xyz"):
        lines.append(f"variable        punchf{ax} equal f_punch[{b + 1}]")
    lines.append("fix             punchf impactor addforce v_punchfx v_punchfy v_punchfz")
    return lines


def _impactor_commands(model):
    imp = model.impactor
    lines = []
    if imp is not None:
        g = imp.mass * imp.gravity
        lines += [
            "# ---- rigid impactor: one particle of type 2 (mass M), gravity M g on it alone ----",
            "group           impactor type 2",
            *(cmd for _, cmd in impactor_columns(model) if cmd),  # its displacement, velocity, force
            f"velocity        impactor set {_num(imp.velocity[0])} {_num(imp.velocity[1])} {_num(imp.velocity[2])} sum no units box",
            f"fix             impg impactor addforce {_num(g[0])} {_num(g[1])} {_num(g[2])}",
        ]
        if imp.shape == "flat":
            lines += _punch_commands(model)
    if model.supports:
        first = 2 + (imp is not None)
        types = " ".join(str(first + i) for i in range(len(model.supports)))
        lines += [
            "# ---- rigid supports: immobile particles (unilateral contact with the specimen) ----",
            f"group           supports type {types}",
            "fix             supfix supports setforce 0.0 0.0 0.0",
        ]
    return "\n".join(lines) or "# (no impactor, no supports)"


def _angle_lines(model):
    """angle_style and coefficients: harmonic (K = beta / 2, theta0) or cross (kss, kbs0 = kbs1 = 0,
    r0, r0, theta0)."""
    if not model.angle_types:
        return []
    style = model.angle_types[0].style
    lines = [f"angle_style     {style}"]
    for t, at in enumerate(model.angle_types):
        if style == "cross":
            lines.append(f"angle_coeff     {t + 1} {_num(at.kss)} 0.0 0.0 {_num(at.r0)} {_num(at.r0)} {_num(at.theta0_deg)}")
        else:
            lines.append(f"angle_coeff     {t + 1} {_num(at.beta / 2.0)} {_num(at.theta0_deg)}")
    return lines


def comm_cutoff(model, skin):
    reach = max(bt.r_break if bt.r_break is not None else 1.5 * bt.r0 for bt in model.bond_types)
    # fix bond/break needs 1-3 neighbours as ghosts: two bond lengths, plus the skin
    return 2.2 * reach + skin


def render(model):
    """Return the text of in.lmp for the model."""
    case = model.case
    sl = model.deck_length  # deck length units per m: lengths, velocities and forces scale with it
    r0 = case.lattice.r0
    skin = 0.3 * r0 * sl
    groups, loads = [], []
    for i, load in enumerate(model.loads):
        g = f"g_load{i}"
        groups += group_commands(g, load.index)
        if load.kind == "traction":
            f = load.force
            if not np.allclose(f, f[0], rtol=0, atol=0):
                raise ValueError("traction forces must be uniform on a face")
            fx, fy, fz = f[0] * sl
            loads.append(f"fix             load{i} {g} addforce {_num(fx)} {_num(fy)} {_num(fz)}")
        elif load.kind in ("fixed", "velocity"):
            v = load.velocity * sl
            comps = ["0.0" if ax in load.dofs else "NULL" for ax in "xyz"]
            vel = [_num(v[a]) if ax in load.dofs else "NULL" for a, ax in enumerate("xyz")]
            loads.append(f"velocity        {g} set {' '.join(vel)} sum no units box")
            loads.append(f"fix             load{i} {g} setforce {' '.join(comps)}")
        elif load.kind == "initial_velocity":
            v = load.velocity * sl
            loads.append(f"velocity        {g} set {_num(v[0])} {_num(v[1])} {_num(v[2])} sum no units box")
    brk = case.interaction.breaking
    breaks = []
    if model.quartic and not brk:
        from ..case import CaseError

        raise CaseError("interaction.law = 'quartic' with breaking = false: bond_style quartic breaks a bond past Rc "
                        "whatever the case says; set interaction.breaking = true to run it in LAMMPS")
    if brk and model.quartic:
        breaks += ["# bond_style quartic breaks a bond itself (type 0) once r > Rc: count the bonds left",
                   "compute         nbsum all reduce sum c_nb",
                   f"variable        nbroken equal round(({2 * model.n_bonds}-c_nbsum)/2)"]
    elif brk:
        for t, bt in enumerate(model.bond_types):
            name = "brk" if t == 0 else f"brk{t + 1}"
            breaks.append(f"fix             {name} all bond/break {case.interaction.break_every} {t + 1} {_num(bt.r_break)}")
        if model.driver_checks:
            breaks.append("variable        edriver equal 0.0  # J held by what the driver's checks removed (set by it)")
        if model.angle_limits is not None:
            lo, hi = (math.degrees(a) for a in model.angle_limits)
            breaks.append(f"# angle limits [{lo:g}, {hi:g}] deg: the Python driver deletes the angles outside them after")
            breaks.append("# each check step (one angle type per sector of the first arm); plain `lmp -in` does not apply them")
        if model.compressive_failure:
            breaks.append("# compression failure: the Python driver deletes bonds shorter than r0 (1 - eps_compression)")
            breaks.append("# after each check step and counts them here; plain `lmp -in` does not apply it")
            breaks.append("variable        ncomp equal 0")
        if len(model.bond_types) > 1 or model.compressive_failure:
            total = "+".join(["f_brk[2]"] + [f"f_brk{t + 1}[2]" for t in range(1, len(model.bond_types))]
                             + (["v_ncomp"] if model.compressive_failure else []))
            breaks.append(f"variable        nbroken equal {total}")
    else:
        breaks.append("variable        nobreak equal 0")
    cols = series_columns(model)
    subs = dict(
        version=__version__,
        case_name=case.name,
        dimension=2 if model.dimension == 2 else 3,
        boundary="s s p" if model.dimension == 2 else "s s s",
        bond_coeffs="\n".join(
            _bond_lines(model)
            + _angle_lines(model)
            + _pair_lines(model)
        ),
        skin=_num(skin),
        comm_cutoff=_num(comm_cutoff(model, skin / sl) * sl),
        units_note=("SI (m, kg, s, N, Pa, J)" if sl == 1.0 else
                    f"SI but lengths in units of {1.0 / sl:g} m (velocities, forces x {sl:g}, energies x {sl * sl:g}), "
                    "so bond_style quartic's built-in LJ core (sigma = 1 length unit) stays inert"),
        comm_vel=" vel yes" if no_slip(model) else "",
        dt=_num(model.dt),
        groups="\n".join(groups) or "# (none)",
        load_commands="\n".join(loads) or "# (none)",
        enforce2d="fix             plane all enforce2d" if model.dimension == 2 else "",
        break_commands="\n".join(breaks),
        probe_variables="\n".join(cmd for _, cmd in probe_columns(model)),
        impactor_commands=_impactor_commands(model),
        # rigid particles are far bigger than r0; a quartic chain's pair list lives in a box one r0 wide
        neigh_style=("nsq" if model.n_particles < 2000 else "multi") if model.rigid or (
            model.quartic and model.case.lattice.kind == "chain") else "bin",
        series_every=case.outputs.series_every,
        series_values=" ".join(cols),
        dump_every=case.outputs.dump_every,
        bond_dump=(
            "compute         bl all property/local batom1 batom2\n"
            f"dump            bonds all local {case.outputs.dump_every} bonds.dump c_bl[1] c_bl[2]"
            if brk
            else ""
        ),
        thermo_every=case.outputs.thermo_every,
        thermo_extra=broken_column(model),
        n_steps=model.n_steps,
    )
    text = resources.files("hlpm_lammps.templates").joinpath("in.lmp").read_text()
    return Template(text).substitute(subs)


def split_run(text):
    """(setup text, run command) of a deck: the driver runs the setup, then chunks the run."""
    head, _, tail = text.partition(RUN_MARKER)
    run = [ln for ln in tail.splitlines() if ln.strip().startswith("run")]
    return head, run[0] if run else None
