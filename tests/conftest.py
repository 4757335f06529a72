"""Shared helpers: the shipped cases, small variants of them, and the environment's executables."""

import os
import re
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest

from hlpm_lammps import build_model, load_case

BIN = Path(sys.executable).parent


def case_path(name):
    return Path(str(resources.files("hlpm_lammps.cases").joinpath(f"{name}.toml")))


def case(name, *overrides):
    return load_case(case_path(name), list(overrides))


def model(name, *overrides):
    return build_model(case(name, *overrides))


def hlpm_env():
    env = dict(os.environ)
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    return env


def small_fracture_verified_on_two_ranks(out, *overrides):
    """`hlpm verify --ranks 2 --quiet --out out` of small_fracture with more --set overrides (a
    subprocess); its JSON, after asserting exit 0."""
    import json
    import subprocess

    sets = [arg for s in (*SMALL_FRACTURE, *overrides) for arg in ("--set", s)]
    p = subprocess.run([str(BIN / "hlpm"), "verify", str(case_path("poisson_fracture_021")), *sets, "--ranks", "2",
                        "--quiet", "--out", str(out)], capture_output=True, text=True, env=hlpm_env(), timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(p.stdout)


@pytest.fixture
def env():
    return hlpm_env()


def deck_folder(m, d):
    """Folder d (made here) with the model's data.lmp and in.lmp; returns the deck's text."""
    from hlpm_lammps.engines.lammps import write_deck
    from hlpm_lammps.io.lammps_data import write_data

    d.mkdir()
    write_data(m, d / "data.lmp")
    write_deck(m, d)
    return (d / "in.lmp").read_text()


def run_lmp(folder, ranks=1, timeout=300):
    """Plain lmp on folder/in.lmp (under mpiexec with ranks > 1), its log in folder/log.lammps."""
    cmd = ([str(BIN / "mpiexec"), "-n", str(ranks)] if ranks > 1 else []) + [
        str(BIN / "lmp"), "-in", "in.lmp", "-log", "log.lammps", "-screen", "none"]
    done = subprocess.run(cmd, cwd=folder, capture_output=True, text=True, env=hlpm_env(), timeout=timeout)
    assert done.returncode == 0, (done.stdout + done.stderr + (folder / "log.lammps").read_text())[-3000:]


def perturbed(m, scale=0.01, seed=7):
    """The model with its specimen particles moved by scale r0 at random (in the lattice's plane
    or line), so every bond carries a force at step 0."""
    import dataclasses

    import numpy as np

    rng = np.random.default_rng(seed)
    d = scale * m.r0 * rng.standard_normal(m.positions.shape)
    if m.dimension == 2:
        d[:, 2] = 0
    if m.kind == "chain":
        d[:, 1] = 0
    return dataclasses.replace(m, positions=m.positions + d)


def run_both(m, tmp_path):
    """Results of the model on both engines (tmp_path/reference, tmp_path/lammps): {engine: Result}."""
    from hlpm_lammps.engines import get_engine

    return {e: get_engine(e).run(m, tmp_path / e, progress=False) for e in ("reference", "lammps")}


def broken(m, result):
    """The bonds (0-based pairs) of the model that are not intact at the end of the run."""
    return set(map(tuple, m.bonds.tolist())) - set(map(tuple, result.bonds.tolist()))


def small_fracture(*extra):
    """poisson_fracture_021 shrunk to a 6 mm plate with a 1 mm hole pulled apart at 2 x 20 m/s for
    400 steps: ~256 particles, some 70 bonds break, under a second on either engine."""
    return case("poisson_fracture_021", *SMALL_FRACTURE, *extra)


SMALL_FRACTURE = ("geometry.bodies.0.size=[0.006, 0.006]", "geometry.bodies.0.holes.0.center=[0.003, 0.003]",
                  "geometry.bodies.0.holes.0.radius=0.001", "loads.0.velocity=[0.0, 20.0, 0.0]",
                  "loads.1.velocity=[0.0, -20.0, 0.0]", "protocol.n_steps=400", "outputs.dump_every=100",
                  "outputs.series_every=10", "outputs.images=false")


def beam(*extra):
    """nylon66_indentation shrunk: a 40 x 6 mm beam (r0 = 1 mm) on two rigid supports under the
    impactor, 1 mm above contact at 5 m/s, for 1.5e-4 s."""
    return case("nylon66_indentation", "geometry.bodies.0.size=[0.04, 0.006]", "lattice.r0=1.0e-3",
                'supports=[{center=[0.005, -0.0055], radius=0.005}, {center=[0.035, -0.0055], radius=0.005}]',
                "impactor.position=[0.02, 0.0109]", "impactor.radius=0.005", "impactor.velocity=[0.0, -5.0]",
                "protocol.duration=1.5e-4", "outputs.dump_every=100", "outputs.series_every=1", *extra)


def plate(*extra):
    """A small clamped plate (2 mm cells, 3 layers) under the flat punch."""
    return case("vinylester_punch_shear", "geometry.bodies.0.size=[0.03, 0.03, 0.006]", "lattice.r0=2.0e-3",
                'loads=[{name="clamp", kind="fixed", where="back", outside_circle=[0.015, 0.015, 0.011]}]',
                "impactor.shape='flat'", "impactor.radius=0.004", "impactor.position=[0.0151, 0.0149, 0.0061]",
                "protocol.duration=6e-5", "outputs.dump_every=100", "outputs.series_every=1", *extra)


def stop_at_call(monkeypatch, n):
    """interrupts.requested answers SIGINT at its n-th call (the engines ask once per chunk or step)."""
    import signal

    from hlpm_lammps import interrupts

    calls = {"n": 0}

    def fake():
        calls["n"] += 1
        return signal.SIGINT if calls["n"] == n else None

    monkeypatch.setattr(interrupts, "requested", fake)


def resumed_as_whole(monkeypatch, tmp_path, c, stop=4, chunks=8):
    """Runs case c on LAMMPS whole and stopped at the stop-th chunk end then resumed (its
    checkpoint); returns (whole folder, resumed folder).  The caller compares their files."""
    from hlpm_lammps.interrupts import Interrupted
    from hlpm_lammps.runner import resume_case, run_case

    run_case(c, "lammps", tmp_path / "whole", progress=False, chunks=chunks)
    with monkeypatch.context() as m:
        stop_at_call(m, stop)
        try:
            run_case(c, "lammps", tmp_path / "cut", progress=False, chunks=chunks)
        except Interrupted:
            pass
        else:
            raise AssertionError("the run was not stopped")
    assert (tmp_path / "cut" / "checkpoint.restart").exists()
    broke = (tmp_path / "cut" / "broken_bonds.dat").read_text().count("\n") - 1
    resume_case(tmp_path / "cut", progress=False)
    return tmp_path / "whole", tmp_path / "cut", broke


RESTART_VERSION = int(re.search(r"constexpr int RESTART_VERSION = (\d+);",
                                (Path(__file__).parents[1] / "hlpm_lammps" / "native" / "hlpm_common.h").read_text())[1])


def tag32(style, version=RESTART_VERSION):
    """hlpm_common.cpp's record tag: FNV-1a of the style's name, then the record version, 31 bits."""
    h = 2166136261
    for c in style.encode():
        h = ((h ^ c) * 16777619) % 2**32
    return ((h ^ version) * 16777619) % 2**32 & 0x7FFFFFFF
