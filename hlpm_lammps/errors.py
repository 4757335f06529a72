"""Errors the user can act on (reported by ``hlpm`` as one line, exit code 2)."""

import errno
import re
from contextlib import contextmanager


class CaseError(ValueError):
    """A case file or override that cannot be run; the message names the field."""


# what a writer meets when the disk is full or the folder read-only: one line naming the file
DISK_FULL = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG}
NOT_WRITABLE = {errno.EROFS, errno.EACCES, errno.EPERM}


def write_error(path, err):
    """The CaseError for OSError err met writing path (the disk full, a size limit, a folder or
    file system that refuses writes), or None for any other OSError."""
    why = err.strerror or str(err)
    if err.errno in DISK_FULL:
        return CaseError(f"{path}: cannot write it ({why}): free disk space (or raise the size limit) "
                         "and run the command again")
    if err.errno in NOT_WRITABLE:
        return CaseError(f"{path}: cannot write it ({why}): make the folder writable, or choose another")
    return None


@contextmanager
def writing(path):
    """Writes of the block to path: an OSError of a full disk or a read-only folder becomes
    write_error's CaseError (raised outside the handler, so the OSError's frames go with it)."""
    failed = None
    try:
        yield
    except OSError as err:
        failed = write_error(path, err)  # (the file meant, not a temporary file beside it)
        if failed is None:
            raise
    if failed is not None:
        raise failed


# LAMMPS' own write failures (fix ave/time, dumps), raised by its Python module as Exception("ERROR ...")
_LAMMPS_WRITE = re.compile(r"(Error writing[^:(]*|Cannot open[^:(]*)(?::\s*([^(]*))?")
_LAMMPS_FILES = {"dump traj": "dump.lammpstrj", "dump bonds": "bonds.dump", "out time averaged data": "series.dat"}


def failure_line(exc):
    """The CaseError for an exception a write failure raised outside the writers that convert their
    own (an OSError of DISK_FULL or NOT_WRITABLE, LAMMPS' 'Error writing ...'), or None."""
    if isinstance(exc, OSError):
        return write_error(getattr(exc, "filename", None) or "a file", exc)
    text = str(exc)
    m = _LAMMPS_WRITE.search(text) if text.startswith("ERROR") else None
    if m is None:
        return None
    what, why = m.group(1).strip(), (m.group(2) or "").strip()
    name = next((f for key, f in _LAMMPS_FILES.items() if what.endswith(key)), None)
    return CaseError(f"LAMMPS: {what}{f' ({name})' if name else ''}: {why or 'write failed'}: free disk space (or raise "
                     "the size limit), or make the folder writable, and run the command again")


@contextmanager
def write_failures():
    """The block's write failures met outside the writers that convert their own (failure_line)
    become CaseError, for the API's callers as for the CLI; anything else propagates."""
    failed = None
    try:
        yield
    except CaseError:
        raise
    except Exception as exc:
        failed = failure_line(exc)
        if failed is None:
            raise
    if failed is not None:
        raise failed
