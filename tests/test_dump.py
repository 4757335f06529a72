"""The dump reader: frames parsed lazily, column by column, to the values written."""

import numpy as np
import pytest

from hlpm_lammps.io.dump import first_frame, frames, iter_dump, last_frame, write_dump_frame


def _write(path, steps, n=5):
    rng = np.random.default_rng(3)
    written = []
    with open(path, "w") as fh:
        for step in steps:
            cols = {"id": np.arange(1, n + 1), "type": np.ones(n), "x": rng.normal(size=n), "y": rng.normal(size=n) * 1e-7,
                    "z": np.zeros(n), "vx": rng.normal(size=n) * 1e3, "vy": -rng.random(n), "vz": np.zeros(n), "v_fd": rng.random(n)}
            box = np.array([[-1.0, 1.0], [-2.0, 2.0], [-0.5, 0.5]]) * (1 + step)
            write_dump_frame(fh, step, box, cols)
            written.append((step, box, cols))
    return written


def test_frames_read_back_what_was_written(tmp_path):
    path = tmp_path / "dump.lammpstrj"
    written = _write(path, [0, 10, 20])
    for (step, box, cols), got in zip(written, iter_dump(path), strict=True):
        assert got[0] == step and np.array_equal(got[1], box)
        assert list(got[2]) == list(cols) and all(np.array_equal(got[2][k], cols[k]) for k in cols)
    frame = next(frames(path))
    part = frame.columns(("vy", "x"))
    assert list(part) == ["vy", "x"] and np.array_equal(part["x"], written[0][2]["x"])
    assert np.array_equal(frame.columns()["v_fd"], written[0][2]["v_fd"])
    step, _, cols = last_frame(path, ("y",))
    assert step == 20 and list(cols) == ["y"] and np.array_equal(cols["y"], written[-1][2]["y"])
    assert first_frame(path)[0] == 0


def test_empty_and_truncated_dumps(tmp_path):
    empty = tmp_path / "empty.lammpstrj"
    empty.write_text("")
    assert first_frame(empty) is None and last_frame(empty) is None
    path = tmp_path / "cut.lammpstrj"
    _write(path, [0, 10])
    lines = path.read_text().splitlines(keepends=True)
    for cut in ("".join(lines[:-2]), "".join(lines[:-1]) + lines[-1][:7]):  # rows lost, a row cut short
        path.write_text(cut)
        with pytest.raises(ValueError):
            list(iter_dump(path))
