"""Units at one boundary: SI inside the package, the deck's units in data.lmp, in.lmp and the
files LAMMPS writes from them.

Every deck is ``units si`` except that a ``bond_style quartic`` deck measures lengths in
micrometres (docs/physics.md#quartic-law).  Masses and times stay SI, so a quantity of dimension
length^p (velocity and force: p = 1, energy: p = 2, stiffness N/m: p = 0, quartic K J/m^4: p = -2)
is its SI value times ``length ** p`` in the deck.  The data file, the deck, the driver's gathers
and the output conversion all go through :class:`DeckUnits`, so no value can miss its factor.
"""

from dataclasses import dataclass

# power of the length unit in each dimension the package writes to or reads from a deck
POWERS = {"1": 0, "length": 1, "velocity": 1, "force": 1, "energy": 2, "stiffness": 0, "energy/length^4": -2,
          "time": 0, "mass": 0, "count": 0, "damping": 0,
          "temperature": 0}


@dataclass(frozen=True)
class DeckUnits:
    """Deck length units per metre (1: SI)."""

    length: float = 1.0

    @property
    def si(self):
        return self.length == 1.0

    def power(self, dim):
        try:
            return POWERS[dim]
        except KeyError:
            raise ValueError(f"unknown dimension {dim!r}; known: {', '.join(POWERS)}") from None

    def to_deck(self, value, dim):
        """SI value(s) -> deck units (multiplied by length ** p; p < 0 divides, so decks stay exact)."""
        p = self.power(dim)
        return value * self.length**p if p >= 0 else value / self.length ** (-p)

    def to_si(self, value, dim):
        """Deck value(s) -> SI (divided by length ** p)."""
        p = self.power(dim)
        return value / self.length**p if p >= 0 else value * self.length ** (-p)

    def note(self):
        """The deck header's units line."""
        if self.si:
            return "SI (m, kg, s, N, Pa, J)"
        s = self.length
        return (f"SI but lengths in units of {1.0 / s:g} m (velocities, forces x {s:g}, energies x {s * s:g}), "
                "so bond_style quartic's built-in LJ core (sigma = 1 length unit) stays inert")


def deck_number(value, dim, units):
    """An SI value as LAMMPS input in the deck's units, exactly (shortest round-trip repr)."""
    return repr(float(units.to_deck(value, dim)))
