"""Reading and writing run-directory files: LAMMPS text dumps and the ``series.dat`` table.

``series.dat`` is the file ``fix ave/time`` writes: two ``#`` header lines, the second naming the
columns, then one row per output step.  The reference engine writes the same format.

Hand-written readers on purpose: MDAnalysis' LAMMPSDUMP reader shifts each frame by its box
corner and stores float32, ASE's converts to Angstrom; the analysis needs the file's float64 values
as written (hlpm_lammps.export opens runs in those libraries).
"""

import io
import mmap
import os

import numpy as np


def read_series(path):
    """Columns of series.dat as a dict of 1D arrays (keys as in its header)."""
    names = None
    with open(path) as fh:  # a file object: loadtxt opens a path through numpy's _datasource (gzip, bz2, lzma imports)
        for line in fh:
            if line.startswith("#"):
                names = line[1:].split()
            else:
                break
        fh.seek(0)
        data = np.loadtxt(fh, comments="#", ndmin=2)
    return {name: data[:, i] for i, name in enumerate(names)}


def write_series(path, names, rows):
    """Write columns (names) and rows (2D array) in fix ave/time's format."""
    with open(path, "w") as fh:
        fh.write("# Time-averaged data for fix series\n")
        fh.write("# " + " ".join(names) + "\n")
        rows = np.asarray(rows, float)
        if len(rows):
            fmt = "%d" + " %.17g" * (rows.shape[1] - 1) + "\n"
            fh.write((fmt * len(rows)) % tuple(rows.ravel().tolist()))


class Frame:
    """One frame of a text ``dump custom`` file: its step, box (3, 2) and column names, whether it
    is the file's last, its columns parsed when asked for (only those asked for: parsing the text
    is what reading a dump costs; a call that asks for columns not yet parsed reads the rows again)."""

    def __init__(self, step, box, names, n, text, last):
        self.step, self.box, self.names, self.n, self.last = step, box, names, n, last
        self._text, self._parsed = text, {}

    def columns(self, names=None):
        """{name: float64 array} of the named columns (default all of them), as written."""
        names = self.names if names is None else list(names)
        missing = [nm for nm in names if nm not in self._parsed]
        if missing:
            self._parsed.update(zip(missing, self._parse([self.names.index(nm) for nm in missing])))
        return {nm: self._parsed[nm] for nm in names}

    def _parse(self, usecols):
        if self.n == 0:
            return [np.zeros(0) for _ in usecols]
        # loadtxt's C reader converts only usecols (the same correctly rounded doubles as float())
        arr = np.loadtxt(io.BytesIO(self._text), usecols=usecols, max_rows=self.n, comments=None, ndmin=2)
        if len(arr) != self.n:
            raise ValueError(f"dump frame at step {self.step}: {len(arr)} of its {self.n} rows")
        return list(arr.T)


HEADER = b"ITEM: TIMESTEP"


def _frame_at(mm, at):
    """(the :class:`Frame` whose header starts at byte ``at`` of the mapped file, the next one's offset or -1)."""
    head = []
    for _ in range(9):  # ITEM: TIMESTEP, step, ITEM: NUMBER OF ATOMS, n, ITEM: BOX BOUNDS, 3 box rows, ITEM: ATOMS
        end = mm.find(b"\n", at)
        end = len(mm) if end < 0 else end
        head.append(mm[at:end].decode())
        at = end + 1
    step, n = int(head[1]), int(head[3])
    box = np.array([[float(v) for v in line.split()[:2]] for line in head[5:8]])
    nxt = mm.find(HEADER, at)
    return Frame(step, box, head[8].split()[2:], n, mm[at:nxt if nxt >= 0 else len(mm)], nxt < 0), nxt


def frames(path):
    """Yield a :class:`Frame` for each frame of a text ``dump custom`` file."""
    if os.path.getsize(path) == 0:
        return
    with open(path, "rb") as fh, mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mm:
        at = mm.find(HEADER)
        while at >= 0:
            frame, at = _frame_at(mm, at)
            yield frame


def frame_offsets(path):
    """(byte offsets, steps) of the frames of a text ``dump custom`` file, as int64 arrays: one
    scan for the frame headers, no row read."""
    offsets, steps = [], []
    if os.path.getsize(path):
        with open(path, "rb") as fh, mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mm:
            at = mm.find(HEADER)
            while at >= 0:
                start = mm.find(b"\n", at) + 1
                offsets.append(at)
                steps.append(int(mm[start:mm.find(b"\n", start)]))
                at = mm.find(HEADER, start)
    return np.array(offsets, np.int64), np.array(steps, np.int64)


def frame_at(path, offset):
    """The :class:`Frame` whose header starts at byte ``offset`` (one of :func:`frame_offsets`)."""
    with open(path, "rb") as fh, mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mm:
        return _frame_at(mm, int(offset))[0]


def iter_dump(path):
    """Yield (step, box (3, 2), columns dict) for each frame of a text ``dump custom`` file."""
    for frame in frames(path):
        yield frame.step, frame.box, frame.columns()


def first_frame(path, names=None):
    """(step, box, columns dict) of the first frame (its named columns only), or None."""
    frame = next(frames(path), None)
    return None if frame is None else (frame.step, frame.box, frame.columns(names))


def last_frame(path, names=None):
    """(step, box, columns dict) of the last frame (its named columns only), or None; the frames
    before it are not parsed."""
    frame = None
    for frame in frames(path):
        pass
    return None if frame is None else (frame.step, frame.box, frame.columns(names))


def write_dump_frame(fh, step, box, columns, bounds="ss ss pp", digits=17):
    """Append one frame in LAMMPS ``dump custom`` text format (columns: name -> array; floats with
    ``digits`` significant digits, as ``dump_modify format float %.<digits>g``)."""
    names = list(columns)
    n = len(columns[names[0]])
    fh.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\n")
    fh.write(f"ITEM: BOX BOUNDS {bounds}\n")
    for lo, hi in box:
        fh.write(f"{lo:.16e} {hi:.16e}\n")
    fh.write("ITEM: ATOMS " + " ".join(names) + "\n")
    ints = {"id", "type", "mol"}
    fmt = " ".join("%d" if nm in ints else f"%.{digits}g" for nm in names) + "\n"
    arr = np.column_stack([columns[nm] for nm in names]).astype(float)
    fh.write((fmt * n) % tuple(arr.ravel().tolist()))


SI_MARKER = "outputs_si"


DUMP_DIMS = {"x": "length", "y": "length", "z": "length", "vx": "velocity", "vy": "velocity", "vz": "velocity"}


def outputs_to_si(rundir, length, powers):
    """Rewrite series.dat and dump.lammpstrj of a deck in rescaled lengths (length units per m)
    into SI, once (a marker file records it).  powers: series column -> power of the length unit
    (model.json series_length_powers, from io/columns.py)."""
    from pathlib import Path

    from ..units import DeckUnits

    rundir = Path(rundir)
    units = DeckUnits(length)
    if units.si or (rundir / SI_MARKER).exists():
        return
    s = read_series(rundir / "series.dat")
    names = list(s)
    rows = np.column_stack([s[c] / length ** powers.get(c, 0) for c in names])
    write_series(rundir / "series.dat", names, rows)
    dump = rundir / "dump.lammpstrj"
    if dump.exists():
        frames = list(iter_dump(dump))
        with open(dump, "w") as fh:
            for step, box, cols in frames:
                for c, dim in DUMP_DIMS.items():
                    cols[c] = units.to_si(cols[c], dim)
                write_dump_frame(fh, step, units.to_si(box, "length"), cols)
    (rundir / SI_MARKER).write_text(f"series.dat and dump.lammpstrj converted to SI from lengths in {1 / length:g} m\n")


def wall_from_log(path):
    """Seconds LAMMPS spent in its time loops: the sum of log.lammps' 'Loop time of' lines, or None.

    A regular expression: the wheel's lammps.formats.LogFile reads the thermo columns of each run
    but drops its 'Loop time of' line."""
    import re
    from pathlib import Path

    try:
        text = Path(path).read_text()
    except OSError:
        return None
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on", text)
    return sum(float(t) for t in loops) if loops else None
