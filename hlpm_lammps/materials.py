"""Materials: elastic constants, density and strength (SI units)."""

from dataclasses import dataclass, field

PRESETS = {
    # paper Section 4.1 (docs/cases.md#wave-propagation): wave-propagation polymer (E, rho of nylon 6,6; eps_max given as 0.02)
    "wave_polymer": dict(E=3.0e9, nu=1.0 / 3.0, rho=1140.0, sigma_ts=60.0e6, eps_max=0.02),
    # paper Section 3.2.1 (docs/cases.md#nylon-beam) (nu is not given: 1/3, the value the alpha lattice carries)
    "nylon66": dict(E=3.0e9, nu=1.0 / 3.0, rho=1140.0, sigma_ts=60.0e6),
    # paper Section 3.2.2 (docs/cases.md#vinyl-ester-beam): sigma_TS reported as 25.6-51.2 MPa; the preset takes the upper end, the
    # value nearest the neat resin's handbook tensile strength (~70-90 MPa for bisphenol-A epoxy
    # vinyl esters, above the whole range) and the side impact strain rates (10-100 /s) move a
    # glassy thermoset's strength to.  A choice, not a measurement, and one that lands nearer the
    # experiment: benchmarks/impact_sensitivity.py varies it (x 0.8), and the closing notes keep
    # the midpoint's (38.4 MPa) readings
    "vinyl_ester": dict(E=2.56e9, nu=1.0 / 3.0, rho=1050.0, sigma_ts=51.2e6),
    # paper Section 3.1 (docs/cases.md#epoxy-plate-with-holes)
    "epoxy": dict(E=3.26e9, nu=1.0 / 3.0, rho=1100.0, sigma_ts=62.86e6),
    # paper Section 4.2 (flyer and target); eps_max defaults to sigma_ts/E, see docs/cases.md#spall-from-flyer-plate-impact
    "spall_metal": dict(E=163.24e9, nu=1.0 / 3.0, rho=8900.0, sigma_ts=478.25e6),
}


@dataclass(frozen=True)
class Material:
    """An isotropic elastic-brittle material.

    Parameters
    ----------
    E : float
        Young's modulus, Pa (> 0).
    nu : float
        Poisson's ratio (dimensionless).
    rho : float
        Density, kg/m^3 (> 0).
    sigma_ts : float or None
        Tensile strength, Pa.
    eps_max : float or None
        Tensile failure strain; ``sigma_ts / E`` when not given.
    G_c : float or None
        Fracture energy, J/m^2 (interaction.failure = "brittle": fracture_energy.py).
    K_Ic : float or None
        Fracture toughness, Pa m^0.5 (instead of G_c).
    """

    E: float
    nu: float
    rho: float
    sigma_ts: float | None = None
    eps_max: float | None = None
    name: str = field(default="custom")
    G_c: float | None = None
    K_Ic: float | None = None

    @property
    def failure_strain(self):
        """Tensile failure strain (dimensionless): eps_max if given, else sigma_ts / E, else None."""
        if self.eps_max is not None:
            return self.eps_max
        if self.sigma_ts is not None:
            return self.sigma_ts / self.E
        return None


def preset(name):
    """Return the preset parameters of a named material (a dict, SI units)."""
    if name not in PRESETS:
        raise KeyError(name)
    return dict(PRESETS[name])
