"""One truth in summary.json (issue 22, item 6): a series row at the last step on both engines
when n_steps is no multiple of outputs.series_every (the rows before it unchanged), so bonds_broken
and the energy balance are the last step's; n_steps counts the steps run; health fails when
nothing ran; every check holds when value <= bound; a failed energy balance names the
protocol.dt_safety estimated to pass."""

import json
import re

import numpy as np
import pytest

from hlpm_lammps.io import deck
from hlpm_lammps.io.dump import read_series
from hlpm_lammps.runner import run_case

from conftest import deck_folder, model, run_lmp, small_fracture, stop_at_call

N = 403  # steps, with series_every = 10: the last row comes 3 steps after the one at 400


def _fracture(*extra):
    return small_fracture(f"protocol.n_steps={N}", 'outputs.metrics=["fracture"]', *extra)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("truth")
    return {e: (base / e, run_case(_fracture(), e, base / e, progress=False)[0]) for e in ("reference", "lammps")}


@pytest.mark.parametrize("engine", ["reference", "lammps"])
def test_last_step_row_and_one_bonds_broken(runs, engine):
    d, s = runs[engine]
    series = read_series(d / "series.dat")
    assert series["TimeStep"].tolist() == list(range(0, 401, 10)) + [N]
    log = np.loadtxt(d / "broken_bonds.dat", ndmin=2)
    assert s["complete"] and s["bonds_broken"] == s["metrics"]["bonds_broken"] == len(log) > 0
    assert series["f_brk[2]"][-1] == s["bonds_broken"]
    e = series["c_ekin"][-1] + series["c_epot"][-1] + series["v_released"][-1] - series["v_work0"][-1] - series["v_work1"][-1]
    assert s["energy"]["final_J"] == pytest.approx(e, rel=1e-12)  # the balance at the last step's row


def test_the_engines_agree_on_the_last_row(runs):
    """The same step, time and count, the energies to round-off (1e-8 of the largest KE + PE)."""
    last = {e: {k: v[-1] for k, v in read_series(runs[e][0] / "series.dat").items()} for e in runs}
    ref, lmp = last["reference"], last["lammps"]
    assert ref["TimeStep"] == lmp["TimeStep"] == N and ref["v_t"] == lmp["v_t"] and ref["f_brk[2]"] == lmp["f_brk[2]"]
    s = read_series(runs["reference"][0] / "series.dat")
    scale = np.max(s["c_ekin"] + s["c_epot"])
    for k in ("c_ekin", "c_epot", "v_released", "v_work0", "v_work1"):
        assert abs(ref[k] - lmp[k]) <= 1e-8 * scale, k


def test_every_other_row_and_file_unchanged(runs, tmp_path, monkeypatch):
    """The deck without its last-row lines (as before them) writes the same bytes in every row but
    the last, and the same dumps and break log."""
    monkeypatch.setattr(deck, "last_row", lambda m: (["# (none)"], []))
    run_case(_fracture(), "lammps", tmp_path / "old", progress=False)
    new = runs["lammps"][0]
    lines = (new / "series.dat").read_bytes().splitlines(keepends=True)
    assert b"".join(lines[:-1]) == (tmp_path / "old" / "series.dat").read_bytes()
    for f in ("dump.lammpstrj", "bonds.dump", "broken_bonds.dat"):
        assert (new / f).read_bytes() == (tmp_path / "old" / f).read_bytes(), f


def test_plain_lmp_writes_the_last_row_too(runs, tmp_path):
    """cd DIR && lmp -in in.lmp: the same series.dat, byte for byte, as the driver's."""
    m = model("poisson_fracture_021", *_fracture_sets())
    deck_folder(m, tmp_path / "d")
    run_lmp(tmp_path / "d")
    assert (tmp_path / "d" / "series.dat").read_bytes() == (runs["lammps"][0] / "series.dat").read_bytes()


def _fracture_sets():
    from conftest import SMALL_FRACTURE

    return (*SMALL_FRACTURE, f"protocol.n_steps={N}", 'outputs.metrics=["fracture"]')


def test_a_multiple_of_series_every_gets_no_extra_lines():
    text = deck.render(model("poisson_fracture_021", *_fracture_sets()[:-2], "protocol.n_steps=400"))
    assert deck.LAST_ROW_FIX not in text and "append series.dat" not in text


@pytest.mark.parametrize("engine", ["reference", "lammps"])
def test_resumed_run_has_the_last_row(runs, engine, monkeypatch, tmp_path):
    """Stopped part-way, analysed (n_steps: the steps run; n_steps_planned: N), then resumed: the
    same series steps as the run that was not stopped, the last one included."""
    from hlpm_lammps.interrupts import Interrupted
    from hlpm_lammps.runner import resume_case

    from hlpm_lammps.analysis.run import analyse

    stop_at_call(monkeypatch, 150 if engine == "reference" else 3)
    with pytest.raises(Interrupted) as stopped:
        run_case(_fracture(), engine, tmp_path / "cut", progress=False, **({"chunks": 8} if engine == "lammps" else {}))
    monkeypatch.undo()
    part = analyse(tmp_path / "cut")
    assert not part["complete"] and part["n_steps"] == part["last_step"] < part["n_steps_planned"] == N
    # the stop waits for the next series row: the last step run is a row, and one bonds_broken
    assert part["last_step"] == stopped.value.step and stopped.value.step % _fracture().outputs.series_every == 0
    assert part["bonds_broken"] == part["metrics"]["bonds_broken"]
    again, _ = resume_case(tmp_path / "cut", progress=False)
    full = runs[engine][1]
    assert again["complete"] and again["n_steps"] == N and again["bonds_broken"] == full["bonds_broken"]
    steps = [read_series(d / "series.dat")["TimeStep"].tolist() for d in (tmp_path / "cut", runs[engine][0])]
    assert steps[0] == steps[1] and steps[0][-1] == N


def test_nothing_ran_is_not_healthy(runs, tmp_path):
    """A run folder that holds step 0 alone (series row and dump frame) is no healthy run."""
    import shutil

    from hlpm_lammps.analysis.run import analyse

    d = tmp_path / "zero"
    shutil.copytree(runs["reference"][0], d)
    text = (d / "series.dat").read_text().splitlines(keepends=True)
    (d / "series.dat").write_text("".join(text[:3]))
    dump = (d / "dump.lammpstrj").read_text()
    (d / "dump.lammpstrj").write_text("ITEM: TIMESTEP" + dump.split("ITEM: TIMESTEP")[1])
    (d / "broken_bonds.dat").write_text("# step id1 id2\n")
    s = analyse(d)
    assert s["n_steps"] == s["last_step"] == 0 and not s["complete"]
    assert not s["health"]["ok"]
    assert not s["health"]["checks"]["nothing_ran"]["ok"] and s["health"]["checks"]["nothing_ran"]["value"] == 1
    assert all(c["ok"] for name, c in s["health"]["checks"].items() if name != "nothing_ran")


def test_every_check_holds_when_value_is_at_most_bound(runs):
    for _, s in runs.values():
        block = s["health"]
        assert block["rule"] == "a check holds when value <= bound"
        for name, c in block["checks"].items():
            assert c["ok"] == (c["value"] <= c["bound"]), name


def test_failed_energy_balance_names_a_dt_safety_that_passes(tmp_path):
    """small_fracture at dt_safety 0.95 drifts by ~2 %: the hint's dt_safety (drift ~ dt^2, with
    a margin) brings it under the bound."""
    s, _ = run_case(small_fracture("protocol.dt_safety=0.95"), "reference", tmp_path / "fast", progress=False)
    check = s["health"]["checks"]["energy_balance"]
    assert not check["ok"] and "estimate" in check["hint"]
    safety = float(re.search(r"protocol\.dt_safety=([0-9.eE+-]+)", check["hint"]).group(1))
    expect = 0.95 * np.sqrt(0.01 / check["value"]) * 0.8
    assert 0.9 * expect <= safety <= expect
    again, _ = run_case(small_fracture(f"protocol.dt_safety={safety}"), "reference", tmp_path / "slow", progress=False)
    assert again["health"]["checks"]["energy_balance"]["ok"]
    from hlpm_lammps.analysis.health import warnings

    line = next(ln for ln in warnings(s["health"]) if ln.startswith("health: energy_balance failed"))
    assert f"protocol.dt_safety={safety:g}" in line


def test_explicit_dt_gets_a_dt_hint():
    from hlpm_lammps.analysis.health import dt_hint

    hint = dt_hint(0.04, {"protocol": {"dt": 1e-7, "dt_safety": 0.5}}, {"dt_s": 1e-7, "dt_stable_s": 2e-7})
    assert hint.startswith("protocol.dt = 4e-08 s")  # 1e-7 x sqrt(0.01 / 0.04) x 0.8
    hint = dt_hint(0.04, {"protocol": {"dt_safety": 0.5}}, {"dt_s": 1e-7, "dt_stable_s": 2e-7})
    assert hint.startswith("--set protocol.dt_safety=0.2 ")
