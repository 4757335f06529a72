"""Hybrid Lattice Particle Modelling (HLPM) on LAMMPS.

Pipeline: ``case.toml`` -> :class:`~hlpm_lammps.case.Case` -> :func:`~hlpm_lammps.model.build_model`
-> an engine (``lammps`` or ``reference``) -> run directory -> :func:`~hlpm_lammps.analysis.run.analyse`.
All quantities are SI (m, kg, s, N, Pa, J).  Driver scripts: :func:`run` and :class:`Run`
(hlpm_lammps/api.py, docs/api.md).
"""

__version__ = "0.1.0"

from .errors import CaseError  # noqa: E402,F401

_LAZY = {"Case": "case", "load_case": "case", "Model": "model", "build_model": "model", "run": "api", "Run": "api"}


def __getattr__(name):
    """Case, load_case, Model, build_model, run and Run, imported when first asked for: `hlpm
    analyse` and the other readers of a run directory need neither pydantic nor the model (0.45 s),
    and the lmp launcher imports this package at every start."""
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
