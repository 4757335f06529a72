"""A file path as one argument of a LAMMPS command (a leaf module: the plugin loader and the
deck's file rewriting both use it)."""

from pathlib import Path

from ..errors import CaseError


def lammps_path(path):
    """path as one LAMMPS command argument: absolute and quoted (LAMMPS substitutes no variable
    and sees no comment inside quotes, and takes spaces as part of the word).  CaseError for a
    path no quoting keeps whole (both quote characters) or that LAMMPS' dump reads as a pattern
    (``*``: one file per step, ``%``: one per rank)."""
    text = str(Path(path).resolve())
    bad = [c for c in "*%\n" if c in text]
    if bad or ('"' in text and "'" in text):
        raise CaseError(f"{text}: LAMMPS cannot name this path in a command (it holds {bad or 'both quotes'}); "
                        "choose a run folder without them")
    quote = "'" if '"' in text else '"'
    return f"{quote}{text}{quote}"
