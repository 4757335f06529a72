"""Axial-only laws: alpha (one shell of springs) and two_layer (nearest and second neighbours)."""

import math
from dataclasses import dataclass

from .. import lattice as lat
from .. import potentials
from .base import Law


@dataclass(frozen=True)
class Alpha(Law):
    """Axial springs on the lattice's own shells; the lattice carries one nu (docs/physics.md#alpha-law)."""

    name = "alpha"

    @classmethod
    def from_case(cls, material, lattice, interaction, eps):
        ks = tuple(potentials.alpha_stiffness(material, lattice))
        shells = lat.SHELLS[lattice.kind]
        return cls(lattice.kind, lattice.r0, shells, ks,
                   cls.make_bond_types(ks, shells, lattice.r0, eps, interaction.eps_compression))


@dataclass(frozen=True)
class TwoLayer(Law):
    """Nearest (r0) and second-neighbour (sqrt(3) r0) springs, k1 + 3 k2 = the alpha model's k."""

    name = "two_layer"

    @classmethod
    def from_case(cls, material, lattice, interaction, eps):
        ks = tuple(potentials.two_layer_constants(material, lattice, interaction.k2_over_k1))
        shells = (1.0, math.sqrt(3.0))
        return cls(lattice.kind, lattice.r0, shells, ks,
                   cls.make_bond_types(ks, shells, lattice.r0, eps, interaction.eps_compression))

    def omega_max(self, mass, structure=None):
        r0 = self.r0
        first = [(r0 * math.cos(a), r0 * math.sin(a)) for a in (0, math.pi / 3, 2 * math.pi / 3)]
        second = [(math.sqrt(3) * r0 * math.cos(a), math.sqrt(3) * r0 * math.sin(a))
                  for a in (math.pi / 6, math.pi / 2, 5 * math.pi / 6)]
        return potentials.bz_omega_max(first + second, [self.ks[0]] * 3 + [self.ks[1]] * 3, mass, 2)

    def wave_speed(self, mass):
        k_eff = sum(k * s * s for k, s in zip(self.ks, self.shells))
        return potentials.long_wave_speed(self.kind, k_eff, mass, self.r0)
