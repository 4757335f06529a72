"""The Python API for driver scripts: :func:`run` builds and runs a case, :class:`Run` reads a run
directory (docs/api.md).

    import hlpm_lammps as h
    r = h.run("cases/wave_1d_dynamic.toml", out="runs/w")
    print(r.summary["complete"], r.series["time_s"][-1])
    print(h.Run.open("runs/w").to_atoms()[-1])

A Run is read-only and lazy: opening one checks that the folder holds a run and reads nothing
else; each attribute reads its file when first asked for and keeps what it read.  The CLI's
``hlpm run``, ``resume``, ``analyse``, ``report`` and ``export`` go through it.  SI units throughout.
"""

from collections.abc import Mapping, Sequence
from functools import cached_property
from pathlib import Path
from types import MappingProxyType

import numpy as np

from . import _mpi
from .errors import write_failures


def case_from(case_or_path, set=None):  # noqa: A002 - the CLI's --set
    """A Case from a Case or the path of a case .toml, with set's {dotted key: value} overrides:
    a str value is read as ``--set KEY=VALUE`` reads its text (a TOML literal, else a bare
    string), any other value is taken as it is.  A file's overrides go onto its own tables (as the
    CLI's), a Case's onto its resolved tables (Case.to_dict); CaseError for a bad one."""
    from .case import Case, load_raw, parse_value, set_value

    if isinstance(case_or_path, Case):
        if not set:
            return case_or_path
        raw = case_or_path.to_dict()
    else:
        raw = load_raw(case_or_path)
    for key, value in (set or {}).items():
        set_value(raw, key, parse_value(value) if isinstance(value, str) else value)
    return Case.from_dict(raw)


def run(case_or_path, engine="lammps", out=None, set=None, overwrite=False, progress=True, **options):  # noqa: A002
    """Build, run and analyse a case into a run directory (``hlpm run``); returns its :class:`Run`.

    case_or_path: a Case or the path of a case .toml; set: overrides (:func:`case_from`); engine:
    "lammps" or "reference"; out: the run directory (default runs/<case name>, from the working
    directory, which is never changed); overwrite: replace a run already in out (else CaseError);
    progress: the cost estimate and a progress bar on stderr.  options: ``allow_large=True``
    (past budget.py's limits), ``checkpoint_every=STEPS``, and the LAMMPS driver's own
    (``chunks``, ``timing``, ``perturb``).  A signal stops the run with interrupts.Interrupted
    once :func:`hlpm_lammps.interrupts.install` has been called (the CLI does), else as Python does.

    Under ``mpiexec -n N`` every rank calls it and LAMMPS runs on all of them.  It returns on every
    rank once rank 0 has written summary.json (the ranks wait for it), a Run of the same folder:
    path, case (the Case given, in memory) and result (the engine's final state, gathered on every
    rank) on every rank; summary, series, frames and the rest are read from the files rank 0 wrote
    when a rank first asks, so on rank > 0 they need the folder visible there (one machine, or a
    shared file system).  ``Run.rank`` says which rank holds it."""
    from .runner import default_outdir, run_case

    case = case_from(case_or_path, set)
    out = Path(out) if out is not None else default_outdir(case)
    with write_failures():  # a full disk or a read-only folder: CaseError naming the file
        _, result = run_case(case, engine=engine, outdir=out, progress=progress, overwrite=overwrite, **options)
    return Run(out, case=case, result=result, check=False)


class Series(Mapping):
    """series.dat's columns by name, each a read-only float64 (counts and steps: int64) numpy array
    in SI with one value per row (every outputs.series_every steps, and the last step).

    Names: results.h5's for the main ones (step, time_s, kinetic_J, potential_J, work_of_loads_J,
    bonds_broken, released_by_breaks_J; a thermal run's heating_time_s, max_temperature_K,
    particles_burned, relaxation_residual_N), then series.dat's own header names (TimeStep, v_t,
    c_ekin, the probes' v_pr0ux, ...; docs/outputs.md#seriesdat).  ``units``: {name: SI unit},
    "1" for counts, steps and fractions ("?" for a column model.json does not list)."""

    def __init__(self, columns, units):
        self._columns = {}
        for name, a in columns.items():
            a = np.array(a)
            a.flags.writeable = False
            self._columns[name] = a
        self.units = MappingProxyType(dict(units))

    def __getitem__(self, name):
        return self._columns[name]

    def __iter__(self):
        return iter(self._columns)

    def __len__(self):
        return len(self._columns)

    def __repr__(self):
        return f"Series({len(next(iter(self._columns.values()), ()))} rows: {', '.join(self._columns)})"


class Frames(Sequence):
    """dump.lammpstrj's frames, read when asked for: ``len()``, ``[i]`` (negative too), iteration.

    A frame is an io.dump.Frame: ``.step``, ``.box`` ((3, 2) m, the shrink-wrapped box),
    ``.names``, ``.n`` and ``.columns(names=None)`` -> {name: float64 array as dumped, SI} (id, type,
    x y z m, vx vy vz m/s, v_fd the fracture density, a thermal run's d_T K), parsing only the
    columns asked for.  ``steps`` (int64) and ``times_s`` (steps x dt_s, s) come from one scan of
    the file for its frame headers; no row is read until a frame's columns are."""

    def __init__(self, path, dt_s):
        self.path, self.dt_s = Path(path), float(dt_s)

    @cached_property
    def _index(self):
        from .io.dump import frame_offsets

        return frame_offsets(self.path)

    @property
    def steps(self):
        return self._index[1]

    @property
    def times_s(self):
        return self._index[1] * self.dt_s

    def __len__(self):
        return len(self._index[0])

    def __getitem__(self, i):
        from .io.dump import frame_at

        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        return frame_at(self.path, self._index[0][i])

    def __iter__(self):
        from .io.dump import frames

        return frames(self.path)

    def __repr__(self):
        return f"Frames({self.path}, {len(self)} frames)"


class Run:
    """A run directory, read-only and lazy: no attribute can be set, and each reads its file when
    first asked for (functools.cached_property), so opening a 1e6-particle run reads nothing large.

    - ``path``: the folder (absolute Path); ``rank``: this process's MPI rank.
    - ``case``: the Case of its case.toml (the resolved case the run used).
    - ``model_info``: model.json as a dict (dt_s, n_particles, bodies, probes, series_units, ...).
    - ``summary``: summary.json as a dict, or None where the folder has none (a run made by
      ``lmp -in in.lmp`` and not analysed yet, or one that stopped before its first outputs):
      :meth:`analyse` writes it (as ``hlpm analyse``; it reads every dump frame).
    - ``series``: :class:`Series`, series.dat by column name in SI (a bond_style quartic deck
      run by plain lmp and not analysed yet is converted from micrometres as it is read).
    - ``frames``: :class:`Frames`, dump.lammpstrj's frames.
    - ``result``: the engine's final state (engines.base.Result) of a Run that :func:`run` or
      :meth:`resume` returned; None for a Run opened from a folder.
    """

    def __init__(self, path, *, case=None, result=None, check=True):
        """The run in folder path; check: CaseError unless it holds one (``Run.open``'s checks)."""
        from .rundir import require_rundir

        path = Path(path)
        if check:
            require_rundir(path)
        object.__setattr__(self, "path", path.absolute())
        object.__setattr__(self, "result", result)
        if case is not None:
            self.__dict__["case"] = case  # cached_property's own slot

    @classmethod
    def open(cls, path):
        """The run in folder path, made by ``hlpm run`` or by ``hlpm deck`` and ``lmp -in in.lmp``;
        CaseError unless it holds one (model.json, case.toml, series.dat and dump.lammpstrj)."""
        return cls(path)

    def __setattr__(self, name, value):
        raise AttributeError(f"Run is read-only: {name} cannot be set")

    def __delattr__(self, name):
        raise AttributeError(f"Run is read-only: {name} cannot be deleted")

    def __repr__(self):
        return f"Run({str(self.path)!r})"

    @property
    def rank(self):
        return _mpi.env_rank()

    @cached_property
    def case(self):
        from .rundir import read_case

        return read_case(self.path)

    @cached_property
    def model_info(self):
        from .rundir import read_json

        return read_json(self.path / "model.json")  # CaseError naming a damaged one (its line)

    @cached_property
    def summary(self):
        from .rundir import read_json

        path = self.path / "summary.json"
        return read_json(path) if path.exists() else None

    @cached_property
    def series(self):
        from .analysis.energy import energy_balance
        from .analysis.results_h5 import named_series
        from .io.dump import SI_MARKER, read_series

        info = self.model_info
        raw = read_series(self.path / "series.dat")
        length = info.get("deck_length_per_m", 1.0)
        if length != 1.0 and not (self.path / SI_MARKER).exists():  # plain lmp's quartic deck, not analysed yet
            powers = info["series_length_powers"]
            raw = {c: a / length ** powers.get(c, 0) for c, a in raw.items()}
        units = {"TimeStep": "1", "released": "J", **info.get("series_units", {})}  # released: a reference quartic run's
        named = named_series(raw, energy_balance(self.path, raw, info), info["series_columns"][3])
        columns = {name: a for name, (a, _) in named.items()} | raw
        return Series(columns, {name: u for name, (_, u) in named.items()} | {c: units.get(c, "?") for c in raw})

    @cached_property
    def frames(self):
        self._require_si()
        return Frames(self.path / "dump.lammpstrj", self.model_info["dt_s"])

    def _require_si(self):
        """CaseError for the dump of a quartic deck (micrometres) that no analysis has converted yet."""
        from .errors import CaseError
        from .io.dump import SI_MARKER

        if self.model_info.get("deck_length_per_m", 1.0) != 1.0 and not (self.path / SI_MARKER).exists():
            raise CaseError(f"{self.path}: its dump is in the deck's micrometres; run hlpm analyse {self.path} first")

    def to_atoms(self):
        """One ase.Atoms per dump frame, SI (export.to_atoms: positions m, arrays velocity_m_s,
        fracture_density, type, body, rigid, id, a thermal run's temperature_K; info step, time_s)."""
        from .export import to_atoms

        self._require_si()
        return to_atoms(self.path)

    def universe(self):
        """The run as an MDAnalysis.Universe (export.universe: lengths in m, velocities in m/s,
        times in ps, float32 positions; data.lmp's topology, every dump frame)."""
        from .export import universe

        self._require_si()
        return universe(self.path)

    def write_extxyz(self, path):
        """The frames as extended XYZ at path (``hlpm export --format extxyz``); returns the frame count."""
        from .export import write_extxyz

        self._require_si()
        return write_extxyz(self.path, path)

    def write_vtu(self, folder):
        """One .vtu per dump frame and a .pvd time series into folder (``hlpm export --format
        vtu``, vtu.write_vtu); returns the .pvd's path."""
        from .vtu import write_vtu

        self._require_si()
        return write_vtu(self.path, folder)

    def analyse(self, engine=None):
        """Write results.h5 and summary.json (``hlpm analyse``; engine: the summary's label,
        default engine.json's, else lammps); returns a new Run of the folder, with that summary."""
        from .analysis.run import analyse
        from .lock import held

        with held(self.path):
            analyse(self.path, engine=engine)
        return Run(self.path, result=self.result, check=False)

    def resume(self, progress=True, keep_checkpoints=False):
        """Continue the run from its checkpoint on the engine that wrote it, then analyse it
        (``hlpm resume``); returns a new Run of the folder (a complete run: nothing runs).
        CaseError when the checkpoint was written for another case.toml, model or build.
        Under mpiexec as :func:`run`."""
        from .runner import resume_case

        with write_failures():
            _, result = resume_case(self.path, progress=progress, keep_checkpoints=keep_checkpoints)
        return Run(self.path, result=result, check=False)

    def report(self, out=None):
        """``hlpm report`` of this run: report.md and its pictures in folder out (default the run
        folder's parent; the run folder itself is not written); returns report.md's path."""
        return report([self], out)


def report(runs, out=None):
    """``hlpm report`` of several runs (Runs or folders) into one report.md in folder out (default
    the first run's parent); returns its path.  CaseError for a run without summary.json."""
    from .analysis.report import report as write_report

    folders = []
    for r in runs:
        if not isinstance(r, Run):
            Run.open(r)  # the same refusals as Run.open; the folder goes on as given (report.md's links)
        folders.append(r.path if isinstance(r, Run) else Path(r))
    return write_report(folders, out)
