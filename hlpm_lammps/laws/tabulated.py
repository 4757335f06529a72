"""Tabulated axial laws run through ``bond_style table linear N``: lj (F = -G/r^p + H/r^q) and
table (a piecewise-linear force-strain curve); docs/physics.md#lennard-jones-law and docs/physics.md#table-law."""

from dataclasses import dataclass, field

import numpy as np

from .. import lattice as lat
from .. import potentials, tables
from .base import Law

TABLE_FILE = "bonds.table"
TABLE_LO = 0.7  # the table spans [0.7 r_s, max(1.3, 1 + 1.5 eps_max) r_s] of each shell's r_s
TABLE_HI_MIN = 1.3
TABLE_HI_OVER_EPS = 1.5
UNBROKEN_STIFFNESS_STRAIN = 0.05  # without breaking, the stiffest slope is sought up to this strain


@dataclass(frozen=True)
class _Tabulated(Law):
    dt_compression: float = field(kw_only=True)  # compressive strain down to which the stability limit holds

    @classmethod
    def from_case(cls, material, lattice, interaction, eps):
        ks = tuple(potentials.alpha_stiffness(material, lattice))
        shells = lat.SHELLS[lattice.kind]
        tabs = []
        for s, k in zip(shells, ks):
            rs = s * lattice.r0
            force, energy = cls.law(k, rs, interaction)
            hi = rs * max(TABLE_HI_MIN, 1.0 + TABLE_HI_OVER_EPS * (eps or 0.0))
            tabs.append(tables.BondTable.sample(force, energy, TABLE_LO * rs, hi, interaction.table_points))
        bts = cls.make_bond_types(ks, shells, lattice.r0, eps, interaction.eps_compression, tables=tabs)
        return cls(lattice.kind, lattice.r0, shells, ks, bts, None, cls.constants(material, interaction),
                   dt_compression=interaction.dt_compression)

    @staticmethod
    def constants(material, interaction):
        return {}

    def _stiffness(self, bt):
        """Largest |dF/dr| (N/m) of a tabulated bond over strains [-dt_compression, eps_break]."""
        lo = bt.r0 * (1.0 - self.dt_compression)
        hi = bt.r_break if bt.r_break is not None else bt.r0 * (1.0 + UNBROKEN_STIFFNESS_STRAIN)
        t = bt.table
        sel = (t.r >= lo) & (t.r <= hi)
        return float(np.max(np.abs(np.diff(t.f[sel]) / np.diff(t.r[sel]))))

    def omega_max(self, mass, structure=None):
        return potentials.lattice_omega_max(self.kind, max(self._stiffness(bt) for bt in self.bond_types), mass)

    def bond_lines(self, units):
        n = self.bond_types[0].table.n
        return ["bond_style      table linear " + str(n)] + [
            f"bond_coeff      {t + 1} {TABLE_FILE} BOND{t + 1}" for t in range(len(self.bond_types))]

    def write_tables(self, path, case_name):
        """bonds.table for ``bond_style table`` (one section BOND<t> per bond type; SI decks only)."""
        with open(path, "w") as fh:
            fh.write(f"# hlpm_lammps bond tables for case {case_name} (r in m, E in J, F in N, F > 0 repulsive)\n")
            for t, bt in enumerate(self.bond_types):
                bt.table.write(fh, f"BOND{t + 1}")


@dataclass(frozen=True)
class LennardJones(_Tabulated):
    name = "lj"

    @staticmethod
    def law(k, rs, interaction):
        G, H = potentials.lj_constants(k, rs, interaction.p, interaction.q)
        return tables.lj_law(G, H, interaction.p, interaction.q, rs)

    @staticmethod
    def constants(material, interaction):
        return potentials.lj_strength(material.E, interaction.p, interaction.q)


@dataclass(frozen=True)
class Table(_Tabulated):
    name = "table"

    @staticmethod
    def law(k, rs, interaction):
        return tables.piecewise_law(k, rs, interaction.force_table)
