"""LAMMPS ``group ... id`` commands for sets of particles (deck.py's loads, thermal_deck.py's held
faces): a leaf of io/, importing neither."""

import numpy as np


def id_ranges(index):
    """LAMMPS id tokens for 0-based indices: contiguous runs as 'a:b' (ids are index + 1)."""
    ids = np.unique(np.asarray(index)) + 1
    if ids.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(ids) != 1)
    starts = np.concatenate([[ids[0]], ids[breaks + 1]])
    ends = np.concatenate([ids[breaks], [ids[-1]]])
    return [f"{a}" if a == b else f"{a}:{b}" for a, b in zip(starts.tolist(), ends.tolist())]


def group_commands(name, index, per_line=40):
    """``group NAME id ...`` lines holding the particles of 0-based ``index``, per_line tokens a line."""
    tokens = id_ranges(index)
    return [f"group           {name} id {' '.join(tokens[i:i + per_line])}" for i in range(0, len(tokens), per_line)]
