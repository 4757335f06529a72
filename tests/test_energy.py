"""Energy bookkeeping of a breaking run: KE + PE + energy released by breaks = work of the loads.

The reference engine counts what each break takes from KE + PE: the bond's and its angles'
energy at the check plus dt/2 x the power of their forces on the half-step velocities (the half
kick the removed force no longer gives; forces.ForceField.break_bonds).  Without that term each
break left an O(dt) error (the balance was first order in dt, 1e-3 of the work at 0.025 x the
stability limit); with it the balance is second order, the integrator's own: measured -1.2e-4 of
the work at the default dt, -3.0e-6 at 0.05 and -8.6e-7 at 0.025 x the limit.
"""

from hlpm_lammps.runner import run_case

import pytest

from conftest import case, small_fracture


def _balance(tmp_path, dt_safety, *extra):
    c = case("wave_2d_kinematic", f"protocol.dt_safety={dt_safety}", "outputs.dump_every=1000",
             "outputs.series_every=1", *extra)
    s, _ = run_case(c, "reference", tmp_path / f"dt{dt_safety}", progress=False)
    e = s["energy"]
    assert s["bonds_broken"] > 500 and e["released_method"].startswith("exact")
    assert e["released_by_breaks_J"] > 0
    return (e["final_J"] - e["initial_J"]) / e["work_of_loads_J"]


def test_breaking_run_balances_at_the_default_dt(tmp_path):
    assert abs(_balance(tmp_path, 0.5)) < 1e-3


@pytest.mark.slow
def test_breaking_run_balance_is_second_order(tmp_path):
    coarse = _balance(tmp_path, 0.05)
    fine = _balance(tmp_path, 0.025)
    assert abs(fine) < 1e-5
    assert 2.8 < coarse / fine < 6.0  # second order in dt (4): no O(dt) error is left per break


def test_elastic_run_balances(tmp_path):
    """Without breaking the balance is the integrator's O(dt^2) energy error alone."""
    c = case("wave_2d_kinematic", "interaction.breaking=false", "outputs.dump_every=1000")
    s, _ = run_case(c, "reference", tmp_path / "elastic", progress=False)
    e = s["energy"]
    assert abs(e["final_J"] - e["initial_J"]) / e["work_of_loads_J"] < 1e-3


def test_lammps_counts_removals_as_the_reference_does(tmp_path):
    """A breaking run with angles (small_fracture: the alpha-beta plate, nu = 0.21): fix
    hlpm/break breaks the reference engine's bonds at the same steps, and its count of what the
    bonds and their angles took (energy plus half kick) equals the reference engine's to 1e-6
    (the engines' trajectories agree to ~1e-12 over this run; the angles' half kick is a central
    difference with a relative error ~1e-10); LAMMPS' balance then closes as the reference's,
    with series rows every 10 steps: the pulled edges' work is summed at every step (v_work;
    summed over the series rows it missed 14 % of the breaking plate's ringing)."""
    from hlpm_lammps.analysis.bonds import broken_bond_log

    c = small_fracture()
    out = {e: run_case(c, e, tmp_path / e, progress=False)[0] for e in ("reference", "lammps")}
    assert out["lammps"]["n_angles"] > 0 and out["lammps"]["bonds_broken"] > 50
    logs = [{tuple(r) for r in broken_bond_log(tmp_path / e).tolist()} for e in ("reference", "lammps")]
    assert logs[0] == logs[1]
    ref, lmp = out["reference"]["energy"], out["lammps"]["energy"]
    assert lmp["released_method"].startswith("exact")
    assert lmp["released_by_breaks_J"] == pytest.approx(ref["released_by_breaks_J"], rel=1e-6)
    assert lmp["relative_drift"] == pytest.approx(ref["relative_drift"], abs=1e-6)
    assert lmp["work_of_loads_J"] == pytest.approx(ref["work_of_loads_J"], rel=1e-9)
    assert abs(lmp["relative_drift"]) < 5e-3
