"""series.dat's time column is TimeStep x dt to the last bit on both engines, however the LAMMPS
driver splits the run into run commands (LAMMPS' own `time` sums dt at every run command, so its
last bits followed the driver's wall-clock chunks and series.dat changed from run to run)."""

import json

import numpy as np

from hlpm_lammps.io.dump import read_series
from hlpm_lammps.runner import run_case

from conftest import small_fracture


def test_time_column_is_step_times_dt_whatever_the_chunks(tmp_path):
    c = small_fracture("protocol.n_steps=300", "outputs.series_every=7")
    texts = {}
    for name, engine, options in (("one", "lammps", {"chunks": 1}), ("seven", "lammps", {"chunks": 7}),
                                  ("reference", "reference", {})):
        summary, _ = run_case(c, engine, tmp_path / name, progress=False, **options)
        assert summary["complete"]
        texts[name] = (tmp_path / name / "series.dat").read_bytes()
        s = read_series(tmp_path / name / "series.dat")
        dt = json.loads((tmp_path / name / "model.json").read_text())["dt_s"]
        texts[name + "_t"] = s["v_t"]
        assert len(s["v_t"]) > 40 and np.array_equal(s["v_t"], s["TimeStep"] * dt)  # exactly
    assert texts["one"] == texts["seven"]  # the whole file, every column, byte for byte
    assert np.array_equal(texts["one_t"], texts["reference_t"])
