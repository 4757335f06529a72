"""LAMMPS data file (``atom_style angle``, SI units) written from a Model, fast for 1e6 atoms.

Columns: Atoms ``id mol type x y z`` (mol = body + 1).  Only standard sections, so MDAnalysis and
OVITO read it.  Coordinates are written with 17 significant digits so they read back bit for bit.
"""

import numpy as np

from ..errors import writing
from ..units import DeckUnits

SI = DeckUnits()


def _rows(fmt, arr):
    """Format the rows of a float array with one %-format string (in C, no per-row Python)."""
    if len(arr) == 0:
        return ""
    return (fmt * len(arr)) % tuple(np.asarray(arr, float).ravel().tolist())


def write_data(model, path, units=SI):
    """units: the deck's (model.units) for a LAMMPS run; SI by default (the reference engine's topology file)."""
    n, m = model.n_particles, model.n_bonds
    rigid = model.rigid
    allpos = units.to_deck(model.all_positions, "length")
    lo = allpos.min(axis=0)
    hi = allpos.max(axis=0)
    r0 = units.to_deck(model.r0, "length")
    pad = np.array([r0, r0, r0])
    if model.dimension == 2:
        lo[2], hi[2], pad[2] = -0.5 * r0, 0.5 * r0, 0.0
    lo, hi = lo - pad, hi + pad
    head = [
        f"hlpm_lammps data file: case {model.name} (units si" + ("" if units.si else f", lengths in {1 / units.length:g} m") + ")",
        "",
        f"{n + len(rigid)} atoms",
        f"{m} bonds",
        f"{model.n_angles} angles",
        f"{1 + len(rigid)} atom types",
        f"{len(model.bond_types)} bond types",
        f"{len(model.angle_types)} angle types",
        "",
        f"{float(lo[0])!r} {float(hi[0])!r} xlo xhi",
        f"{float(lo[1])!r} {float(hi[1])!r} ylo yhi",
        f"{float(lo[2])!r} {float(hi[2])!r} zlo zhi",
        "",
        "Masses",
        "",
        f"1 {float(model.mass)!r}",
    ] + [f"{t + 2} {float(r.mass)!r}" for t, r in enumerate(rigid)] + [
        "",
        "Atoms # angle",
        "",
        "",
    ]
    ids = np.arange(1, n + 1)
    atoms = np.column_stack([ids, model.body + 1, np.ones(n), allpos[:n]])
    bonds = np.column_stack([np.arange(1, m + 1), model.bond_type + 1, model.bonds + 1])
    with writing(path), open(path, "w") as fh:  # a full disk or a read-only folder: CaseError naming the file
        fh.write("\n".join(head))
        fh.write(_rows("%d %d %d %.17g %.17g %.17g\n", atoms))
        for t, r in enumerate(rigid):
            fh.write(_rows("%d %d %d %.17g %.17g %.17g\n", np.array([[n + 1 + t, 0, t + 2, *allpos[n + t]]])))
        if m:
            fh.write("\nBonds\n\n")
            fh.write(_rows("%d %d %d %d\n", bonds))
        if model.n_angles:
            na = model.n_angles
            angles = np.column_stack([np.arange(1, na + 1), model.angle_type + 1, model.angles + 1])
            fh.write("\nAngles\n\n")
            fh.write(_rows("%d %d %d %d %d\n", angles))
