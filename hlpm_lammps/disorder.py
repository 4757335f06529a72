"""Disorder, reproducible (docs/physics.md#disorder): scattered bond strengths
(interaction.strength_scatter) and jittered sites (lattice.jitter).

Each bond's failure strain is the mode's eps times a factor w drawn from a distribution of mean 1:
Weibull of modulus m, or normal of coefficient of variation cov (cut at 0.05). The draw is a
function of the bond's two LAMMPS ids and protocol.seed alone: u = splitmix64((id_lo << 32) +
id_hi + seed x 0x9E3779B97F4A7C15) / 2^64. Both engines, any rank count and a resume therefore
see the same strengths.

The strengths are discrete: u picks one of ``strength_classes`` classes of equal probability, and
class c breaks at the distribution's mean over its quantile interval [c/K, (c+1)/K]. So the
factors' mean is 1 exactly, and K classes carry the distribution's shape (16 by default). Each
class is a LAMMPS bond type of its own, with its own fix hlpm/break. The model needs nothing
LAMMPS lacks, and a particle can lose one bond of each class at a check.
"""

import dataclasses
import math

import numpy as np
from scipy import integrate, special

from .errors import CaseError

GOLDEN = 0x9E3779B97F4A7C15
SITE_STREAM = 0xD1B54A32D192ED03  # added to a site's draws: a stream apart from the bonds'
NORMAL_FLOOR = 0.05  # a normal factor is cut here: no bond of zero or negative strength
_MASK = (1 << 64) - 1


def splitmix64(z):
    """splitmix64's finaliser on uint64 (numpy arrays wrap modulo 2^64, as the C form does)."""
    z = np.asarray(z, np.uint64)
    with np.errstate(over="ignore"):
        z = z + np.uint64(GOLDEN)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def _stream(index, seed, stream):
    """u in [0, 1) of each uint64 index of a stream: splitmix64(index + seed x golden + stream) / 2^64."""
    with np.errstate(over="ignore"):
        z = np.asarray(index, np.uint64) + np.uint64((int(seed) * GOLDEN + stream) & _MASK)
    return (splitmix64(z) >> np.uint64(11)).astype(np.float64) * 2.0 ** -53


def uniforms(ids, seed):
    """u in [0, 1) of each bond, (m, 2) LAMMPS ids (either order), and the seed."""
    lo, hi = np.minimum(ids[:, 0], ids[:, 1]).astype(np.uint64), np.maximum(ids[:, 0], ids[:, 1]).astype(np.uint64)
    with np.errstate(over="ignore"):
        return _stream((lo << np.uint64(32)) + hi, seed, 0)


def quantile(kind, u, m=None, cov=None):
    """The mean-1 distribution's quantile at u: Weibull (modulus m) or normal (cov, cut at NORMAL_FLOOR)."""
    if kind == "weibull":
        scale = 1.0 / math.gamma(1.0 + 1.0 / m)
        return scale * (-np.log1p(-u)) ** (1.0 / m)
    return np.maximum(1.0 + cov * math.sqrt(2.0) * special.erfinv(2.0 * u - 1.0), NORMAL_FLOOR)


def class_factors(kind, classes, m=None, cov=None):
    """The strength factor of each class: the distribution's mean over its quantile interval."""
    out = []
    for c in range(classes):
        a, b = c / classes, (c + 1) / classes
        value, _ = integrate.quad(lambda u: float(quantile(kind, np.array(u), m, cov)), a, b, limit=200)
        out.append(value * classes)
    return np.array(out)


def _factors(interaction):
    return class_factors(interaction.strength_scatter, interaction.strength_classes, interaction.weibull_m,
                         interaction.strength_cov)


FIELD_STREAM = 0x94D049BB133111EB  # added to a correlated field's draws: a stream apart from the sites' and bonds'
FEATURES = 512  # the correlated field's cosines
FIELD_ROWS = 16384  # points per block of the field's sum (a block's phases: FIELD_ROWS x FEATURES doubles)


def correlated_uniforms(points, length, seed):
    """u in (0, 1) at points ((m, 3), m): the standard normal CDF of a Gaussian random field of unit
    variance and covariance exp(-d^2 / (2 length^2)), d the distance. The field is a sum of FEATURES
    cosines, sqrt(2 / F) sum_f cos(k_f . x + phi_f), with wave vectors k_f of independent N(0,
    1 / length^2) components and phases uniform in [0, 2 pi) (random Fourier features), all drawn
    from the seed alone: a bond's value is a function of its place and the seed, on any rank."""
    f = np.arange(FEATURES, dtype=np.uint64)
    u1, u2 = (_stream(4 * f + np.uint64(a), seed, FIELD_STREAM) for a in (0, 1))
    u3, u4 = (_stream(4 * f + np.uint64(a), seed, FIELD_STREAM) for a in (2, 3))
    radius = np.sqrt(-2.0 * np.log1p(-u1))  # Box-Muller: two normals from (u1, u2), a third from (u3, u4)
    k = np.column_stack([radius * np.cos(2 * math.pi * u2), radius * np.sin(2 * math.pi * u2),
                         np.sqrt(-2.0 * np.log1p(-u3)) * np.cos(2 * math.pi * u4)]) / length
    phase = 2 * math.pi * _stream(4 * f + np.uint64(FEATURES * 4), seed, FIELD_STREAM)
    field = np.empty(len(points))
    for a in range(0, len(points), FIELD_ROWS):  # blocks: the phases of every point at once would not fit
        block = points[a:a + FIELD_ROWS]
        field[a:a + FIELD_ROWS] = np.cos(block @ k.T + phase).sum(axis=1) * math.sqrt(2.0 / FEATURES)
    return np.clip(0.5 * special.erfc(-field / math.sqrt(2.0)), 0.0, 1.0 - 2.0 ** -53)


def scatter(law, bonds, bond_type, interaction, seed, sites=None):
    """(the law with one bond type per shell and class, the bonds' new types) for
    interaction.strength_scatter; the law and types as they are for "none". A type's break
    distance is s r0 (1 + eps w_c), eps the shell's failure strain; a softening type's peak
    stretch is d0 w_c and its zero-force stretch df / w_c, so that every bond keeps the energy its
    separation dissipates, (1/2) k d0 df, and the crack's G_c. With a correlation length
    the bonds' u come from correlated_uniforms at their midpoints (sites: the perfect lattice's,
    (n, 3) m), else from their ids alone."""
    if interaction.strength_scatter == "none":
        return law, bond_type
    k = interaction.strength_classes
    w = _factors(interaction)
    if interaction.strength_correlation_length:
        u = correlated_uniforms(0.5 * (sites[bonds[:, 0]] + sites[bonds[:, 1]]), interaction.strength_correlation_length, seed)
    else:
        u = uniforms(bonds + 1, seed)
    cls = np.minimum((u * k).astype(np.int64), k - 1)
    types = []
    for bt in law.bond_types:
        if bt.softening is not None:  # the peak scattered, each bond's fracture energy (d0 df) kept
            d0, df = bt.softening
            if d0 * w.max() >= df / w.max():
                raise CaseError(f"interaction.strength_scatter: the strongest class (factor {w.max():.3g}) would peak at "
                                f"{d0 * w.max():.3g} m, past where its force ends ({df / w.max():.3g} m): its tail is too "
                                "short at this r0 for this scatter (refine r0 or narrow the scatter)")
            types += [dataclasses.replace(bt, softening=(d0 * wc, df / wc), r_break=bt.r0 + df / wc) for wc in w]
            continue
        eps = None if bt.r_break is None else bt.r_break / bt.r0 - 1.0
        types += [dataclasses.replace(bt, r_break=None if eps is None else bt.r0 * (1.0 + eps * wc)) for wc in w]
    return dataclasses.replace(law, bond_types=tuple(types)), bond_type * k + cls


def info(interaction, seed):
    """model.json's ``failure.scatter``: the distribution, its classes' factors and the seed (None: no scatter)."""
    if interaction.strength_scatter == "none":
        return None
    return {"kind": interaction.strength_scatter, "classes": interaction.strength_classes, "seed": int(seed),
            "weibull_m": interaction.weibull_m, "cov": interaction.strength_cov, "factors": _factors(interaction).tolist(),
            "correlation_length_m": interaction.strength_correlation_length}


def jitter_offsets(n, dimension, fraction, r0, seed):
    """(n, 3) m: each site's move, uniform in [-fraction r0, fraction r0] along each of the
    lattice's dimension axes (x; x, y; x, y, z), the draw of axis a of the site with LAMMPS id i
    being u = splitmix64((i << 32) + a + seed x golden + SITE_STREAM) / 2^64."""
    out = np.zeros((n, 3))
    if not fraction:
        return out
    ids = np.arange(1, n + 1, dtype=np.uint64)
    for a in range(dimension):
        u = _stream((ids << np.uint64(32)) + np.uint64(a), seed, SITE_STREAM)
        out[:, a] = (2.0 * u - 1.0) * fraction * r0
    return out


def rest_lengths_sq(positions, bonds):
    """Each bond's squared rest length (m^2) at the sites, as bond_style hlpm/harmonic rest forms it."""
    d = positions[bonds[:, 0]] - positions[bonds[:, 1]]
    return d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]
