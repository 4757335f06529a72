"""Reading and writing run-directory files: LAMMPS text dumps and the ``series.dat`` table.

``series.dat`` is the file ``fix ave/time`` writes: two ``#`` header lines, the second naming the
columns, then one row per output step.  The reference engine writes the same format.

Hand-written readers on purpose: MDAnalysis' LAMMPSDUMP reader shifts each frame by its box
corner and stores float32, ASE's converts to Angstrom; the analysis needs the file's float64 values
as written (hlpm_lammps.export opens runs in those libraries).
"""

import numpy as np


def read_series(path):
    """Columns of series.dat as a dict of 1D arrays (keys as in its header)."""
    names = None
    with open(path) as fh:
        for line in fh:
            if line.startswith("#"):
                names = line[1:].split()
            else:
                break
    data = np.loadtxt(path, comments="#", ndmin=2)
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


def iter_dump(path):
    """Yield (step, box (3, 2), columns dict) for each frame of a text ``dump custom`` file."""
    with open(path) as fh:
        while True:
            line = fh.readline()
            if not line:
                return
            if not line.startswith("ITEM: TIMESTEP"):
                continue
            step = int(fh.readline())
            fh.readline()
            n = int(fh.readline())
            fh.readline()
            box = np.array([[float(v) for v in fh.readline().split()[:2]] for _ in range(3)])
            names = fh.readline().split()[2:]
            text = "".join(fh.readline() for _ in range(n))
            arr = np.fromstring(text, sep=" ").reshape(n, len(names)) if n else np.zeros((0, len(names)))
            yield step, box, {name: arr[:, i] for i, name in enumerate(names)}


def first_frame(path):
    return next(iter_dump(path), None)


def last_frame(path):
    frame = None
    for frame in iter_dump(path):
        pass
    return frame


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
