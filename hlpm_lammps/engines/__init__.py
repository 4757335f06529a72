"""Engines: one contract (:class:`~hlpm_lammps.engines.base.Engine`), two implementations.

``get_engine("lammps" | "reference")`` returns an object with ``run(model, outdir, *, progress)``
and ``initial_forces(model, workdir)``; both return SI values sorted by particle id.
"""

from .base import ENGINES, Engine, Result

__all__ = ["ENGINES", "Engine", "Result", "get_engine"]


def get_engine(name):
    """The engine called ``name`` (one of :data:`ENGINES`)."""
    if name == "lammps":
        from .lammps import ENGINE
    elif name == "reference":
        from .reference import ENGINE
    else:
        raise ValueError(f"unknown engine {name!r}; choose one of {', '.join(ENGINES)}")
    return ENGINE
