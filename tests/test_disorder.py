"""Scattered bond strengths (issue 23, item 2: interaction.strength_scatter, docs/physics.md#disorder):
each bond's class is a function of its two ids and the seed alone (checked against a plain-Python
splitmix64); the class factors are the distribution's means over equal-probability intervals
(mean 1); the break distances follow; hlpm verify passes on a Weibull case, serially and on 2
ranks; a resumed Weibull run is the run that went on; the refusals."""

import json
import math

import numpy as np
import pytest
from scipy import stats

from hlpm_lammps import disorder
from hlpm_lammps.case import CaseError
from hlpm_lammps.verify import compare

from conftest import model, resumed_as_whole, small_fracture, small_fracture_verified_on_two_ranks

WEIBULL = ("interaction.strength_scatter='weibull'", "interaction.weibull_m=6")
MASK = (1 << 64) - 1


def _splitmix64(z):
    z = (z + 0x9E3779B97F4A7C15) & MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def _class(a, b, seed, k):
    lo, hi = min(a, b), max(a, b)
    u = (_splitmix64(((lo << 32) + hi + seed * 0x9E3779B97F4A7C15) & MASK) >> 11) * 2.0 ** -53
    return min(int(u * k), k - 1)


@pytest.mark.parametrize("seed", [0, 12345])
def test_each_class_is_a_function_of_the_ids_and_the_seed(seed):
    m = model("poisson_fracture_021", *WEIBULL, f"protocol.seed={seed}")
    k = m.case.interaction.strength_classes
    assert len(m.bond_types) == k
    for (a, b), t in zip(m.bonds[::97].tolist(), m.bond_type[::97].tolist()):
        assert t == _class(a + 1, b + 1, seed, k)
    counts = np.bincount(m.bond_type, minlength=k)
    assert stats.chisquare(counts).pvalue > 1e-3  # equal-probability classes
    other = model("poisson_fracture_021", *WEIBULL, f"protocol.seed={seed + 1}")
    assert np.mean(other.bond_type != m.bond_type) > 0.8


def test_the_factors_and_the_break_distances():
    k, mod = 16, 6.0
    w = disorder.class_factors("weibull", k, m=mod)
    ref = stats.weibull_min(mod, scale=1 / math.gamma(1 + 1 / mod))
    edges = np.linspace(0, 1, k + 1)
    for c in range(k):  # each class's mean: the Weibull's mean over its quantile interval
        lo, hi = ref.ppf(edges[c]), ref.ppf(edges[c + 1])
        mean = ref.expect(lambda x: x, lb=lo, ub=hi, conditional=True)
        assert w[c] == pytest.approx(mean, rel=1e-6)
    assert w.mean() == pytest.approx(1.0, abs=1e-9) and np.all(np.diff(w) > 0)
    n = disorder.class_factors("normal", k, cov=0.2)
    assert n.mean() == pytest.approx(1.0, abs=1e-9) and n.std() == pytest.approx(0.2, rel=0.05)
    plain, scattered = model("poisson_fracture_021"), model("poisson_fracture_021", *WEIBULL)
    eps = plain.bond_types[0].r_break / plain.bond_types[0].r0 - 1
    for c, bt in enumerate(scattered.bond_types):
        assert bt.r_break == pytest.approx(bt.r0 * (1 + eps * w[c]), rel=1e-14) and bt.k == plain.bond_types[0].k
    assert np.array_equal(scattered.bonds, plain.bonds)


def test_verify_passes_on_a_weibull_case(tmp_path):
    out = compare(small_fracture(*WEIBULL), tmp_path)
    assert out["ok"] and out["broken_sets_identical"] and out["bonds_broken"]["lammps"] > 50, out
    info = json.loads((tmp_path / "lammps" / "model.json").read_text())
    assert info["failure"]["scatter"]["kind"] == "weibull" and len(info["failure"]["scatter"]["factors"]) == 16


@pytest.mark.mpi
def test_verify_on_two_ranks(tmp_path):
    assert small_fracture_verified_on_two_ranks(tmp_path / "v", *WEIBULL)["broken_sets_identical"]


@pytest.mark.parametrize("extra,message", [
    (("interaction.strength_scatter='weibull'",), r"^interaction\.strength_scatter = 'weibull' needs interaction\.weibull_m"),
    (("interaction.strength_scatter='normal'",), r"^interaction\.strength_scatter = 'normal' needs interaction\.strength_cov"),
    (("interaction.strength_scatter='normal'", "interaction.strength_cov=0.5", "interaction.failure='softening'",
      "material.G_c=1000"), r"^interaction\.strength_scatter: the strongest class \(factor 1\.9\d\) would peak at"),
    (("interaction.strength_correlation_length=0.001",), r"^interaction\.strength_correlation_length: needs interaction\.strength_scatter"),
    ((*WEIBULL, "interaction.strength_classes=1"), r"^interaction\.strength_classes = 1: must be an integer in \[2, 64\]"),
])
def test_refusals(extra, message):
    with pytest.raises(CaseError, match=message):
        model("poisson_fracture_021", *extra)


def test_thermal_refuses_scatter():
    with pytest.raises(CaseError, match=r"^thermal: interaction\.strength_scatter is not carried"):
        model("microwave_pyrite_calcite", *WEIBULL)


@pytest.mark.parametrize("stop", [3, 4, 5])
def test_a_resumed_weibull_run_is_the_same(monkeypatch, tmp_path, stop):
    """Resumed from a checkpoint written while bonds break: the series and breaks byte for byte.
    (It used to differ in the last digits: the broken bonds left the bond list by a swap with its
    last entry, and a resumed run rebuilds the list in the atoms' order, so some atoms summed
    their forces in another order; they now leave it in order, HLPM::drop_gone.)"""
    whole, cut, broke = resumed_as_whole(monkeypatch, tmp_path, small_fracture(*WEIBULL), stop=stop)
    assert broke > 10
    for f in ("series.dat", "broken_bonds.dat"):
        assert (cut / f).read_bytes() == (whole / f).read_bytes(), f


def test_the_correlated_field_has_its_covariance():
    """correlated_uniforms' field, read back through the normal quantile: unit variance, zero mean,
    and the correlation exp(-d^2 / (2 l^2)) at d = 0.5, 1 and 2 l (40,000 point pairs over a
    domain of 400 l: sampling error ~0.01, the finite feature count's ~1/sqrt(512) = 0.04 at most)."""
    from scipy.special import ndtri

    rng = np.random.default_rng(7)
    length = 1e-3
    x = np.column_stack([rng.uniform(0, 0.4, 40000), rng.uniform(0, 0.4, 40000), np.zeros(40000)])
    g = ndtri(disorder.correlated_uniforms(x, length, seed=3))
    assert abs(g.mean()) < 0.05 and g.std() == pytest.approx(1.0, abs=0.05)
    for d in (0.5, 1.0, 2.0):
        step = np.array([d * length, 0.0, 0.0])
        h = ndtri(disorder.correlated_uniforms(x + step, length, seed=3))
        assert np.corrcoef(g, h)[0, 1] == pytest.approx(math.exp(-d * d / 2), abs=0.06)
    other = ndtri(disorder.correlated_uniforms(x, length, seed=4))
    assert abs(np.corrcoef(g, other)[0, 1]) < 0.05


def test_a_correlation_length_makes_neighbours_alike():
    """With strength_correlation_length = 10 r0, bonds sharing a particle fall in the same class
    far more often than the 1/16 of independent draws; the model records the length."""
    m = model("poisson_fracture_021", *WEIBULL, "interaction.strength_correlation_length=0.004")
    plain = model("poisson_fracture_021", *WEIBULL)
    k = m.case.interaction.strength_classes

    def alike(mod):
        first = {}
        same = total = 0
        for (a, b), t in zip(mod.bonds.tolist(), (mod.bond_type % k).tolist()):
            for p in (a, b):
                if p in first:
                    same += first[p] == t
                    total += 1
                else:
                    first[p] = t
        return same / total

    assert alike(m) > 0.5 and alike(plain) < 0.1
    assert np.bincount(m.bond_type % k, minlength=k).min() > 0
    assert disorder.info(m.case.interaction, 0)["correlation_length_m"] == 0.004


def test_verify_passes_on_a_correlated_weibull_case(tmp_path):
    out = compare(small_fracture(*WEIBULL, "interaction.strength_correlation_length=0.001"), tmp_path)
    assert out["ok"] and out["broken_sets_identical"] and out["bonds_broken"]["lammps"] > 50, out


SOFT_WEIBULL = (*WEIBULL, "interaction.failure='softening'", "material.G_c=1000", "protocol.n_steps=800")


def test_softening_bonds_scatter_their_peak_and_keep_their_energy():
    """Softening with a strength scatter: class c peaks at d0 w_c and ends at df / w_c, so each bond
    dissipates (1/2) k d0 df, the unscattered bond's, and breaks where its force ends."""
    plain, soft = model("poisson_fracture_021", *SOFT_WEIBULL[2:]), model("poisson_fracture_021", *SOFT_WEIBULL)
    d0, df = plain.bond_types[0].softening
    w = disorder.class_factors("weibull", 16, m=6.0)
    for c, bt in enumerate(soft.bond_types):
        assert bt.softening[0] == pytest.approx(d0 * w[c], rel=1e-14) and bt.softening[1] == pytest.approx(df / w[c], rel=1e-14)
        assert bt.softening[0] * bt.softening[1] == pytest.approx(d0 * df, rel=1e-13)
        assert bt.r_break == pytest.approx(bt.r0 + bt.softening[1], rel=1e-15)


def test_verify_passes_on_a_softening_weibull_case(tmp_path):
    out = compare(small_fracture(*SOFT_WEIBULL), tmp_path)
    assert out["ok"] and out["damaged_identical_to_horizon"] and out["bonds_broken"]["lammps"] > 20, out
