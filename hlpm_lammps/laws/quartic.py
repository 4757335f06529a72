"""``bond_style quartic``: a polynomial bond that breaks itself at Rc = r0 (1 + eps_max);
docs/physics.md#quartic-law."""

from dataclasses import dataclass, field
from typing import ClassVar

from .. import lattice as lat
from .. import potentials
from ..units import deck_number
from .base import Law

QUARTIC_DECK_LENGTH = 1.0e6  # quartic decks measure lengths in micrometres (its LJ core stays inert)


@dataclass(frozen=True)
class Quartic(Law):
    name = "quartic"
    deck_length: ClassVar[float] = QUARTIC_DECK_LENGTH
    needs_pair_style: ClassVar[bool] = True  # LAMMPS' bond_style quartic requires one
    special_lj: ClassVar[str] = "1 1 1"  # its requirement: each intact bond subtracts its pair's pair term
    dt_compression: float = field(kw_only=True)  # compressive strain down to which the stability limit holds

    def lammps_refuses(self, model):
        if not model.breaking:
            return ("interaction.law = 'quartic' with breaking = false: bond_style quartic breaks a bond past Rc "
                    "whatever the case says; set interaction.breaking = true to run it in LAMMPS")
        return None

    def break_lines(self, model):
        return ["# bond_style quartic breaks a bond itself (type 0) once r > Rc: count the bonds left",
                "compute         nbsum all reduce sum c_nb",
                f"variable        nbroken equal round(({2 * model.n_bonds}-c_nbsum)/2)"]

    @classmethod
    def from_case(cls, material, lattice, interaction, eps):
        ks = tuple(potentials.alpha_stiffness(material, lattice))
        shells = lat.SHELLS[lattice.kind]
        e = material.failure_strain  # the polynomial needs it even when breaking is off
        coeffs = [potentials.quartic_constants(k, s * lattice.r0, e) for k, s in zip(ks, shells)]
        bts = cls.make_bond_types(ks, shells, lattice.r0, eps, interaction.eps_compression, quartic=coeffs)
        info = {"quartic_implied_strength_Pa": 4.0 / 27.0 * material.E * e, "quartic_U0_J": [c[4] for c in coeffs]}
        return cls(lattice.kind, lattice.r0, shells, ks, bts, None, info, dt_compression=interaction.dt_compression)

    def omega_max(self, mass, structure=None):
        # d2E/dr2 = K (12 u^2 - 6 (B1 + B2) u + 2 B1 B2) grows in compression: take it at the
        # strain -dt_compression (as for the tabulated laws)
        def stiffest(bt):
            K, b1, b2, rc, _ = bt.quartic
            u = bt.r0 * (1.0 - self.dt_compression) - rc
            return K * (12 * u * u - 6 * (b1 + b2) * u + 2 * b1 * b2)

        return potentials.lattice_omega_max(self.kind, max(stiffest(bt) for bt in self.bond_types), mass)

    def bond_lines(self, units):
        lines = ["bond_style      quartic"]
        for t, bt in enumerate(self.bond_types):
            K, b1, b2, rc, u0 = bt.quartic
            q = [deck_number(K, "energy/length^4", units), deck_number(b1, "length", units),
                 deck_number(b2, "length", units), deck_number(rc, "length", units), deck_number(u0, "energy", units)]
            lines.append(f"bond_coeff      {t + 1} {' '.join(q)}")
        return lines
