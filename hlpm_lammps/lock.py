"""One writer per run folder: an exclusive lock file, ``.hlpm.lock``, holding its holder's pid,
host and start time, taken by hlpm run, resume, analyse and deck before they write (rank 0 under
mpiexec; every rank gets the same answer).  A second writer gets one line naming the holder.  A
lock whose holder is gone (same host, no such process: a kill -9) is taken over; one from another
host cannot be checked and is refused with the command that clears it."""

import json
import os
import socket
import time
from contextlib import contextmanager
from pathlib import Path

from . import _mpi
from .errors import CaseError

NAME = ".hlpm.lock"


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def _take(folder):
    """Create the lock file (O_EXCL); CaseError when a live writer holds it."""
    path = Path(folder) / NAME
    me = {"pid": os.getpid(), "host": socket.gethostname(), "since": time.strftime("%Y-%m-%dT%H:%M:%S")}
    for _ in range(2):  # the second try after a stale lock was removed
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                held = json.loads(path.read_text())
            except (OSError, ValueError):
                held = {}
            if held.get("host") == me["host"] and isinstance(held.get("pid"), int) and not _alive(held["pid"]):
                path.unlink(missing_ok=True)  # its holder is gone
                continue
            who = f"pid {held.get('pid', '?')} on {held.get('host', '?')} since {held.get('since', '?')}"
            raise CaseError(f"{folder}: another hlpm writes into this run folder ({who}); wait for it, or, if that "
                            f"process is gone, remove {path}") from None
        with os.fdopen(fd, "w") as fh:
            json.dump(me, fh)
        return path
    raise CaseError(f"{folder}: could not take its lock {path}")


@contextmanager
def held(folder):
    """The run folder's lock for the block (the folder is made if missing); on rank 0 under
    mpiexec, whose answer every rank raises alike."""
    folder = Path(folder)
    error, path = None, None
    if _mpi.env_rank() == 0:
        try:
            folder.mkdir(parents=True, exist_ok=True)
            path = _take(folder)
        except CaseError as err:
            error = str(err)
        except OSError as err:
            error = f"{folder}: cannot write there ({err.strerror})"
    if _mpi.env_size() > 1:
        error = _mpi.bcast(error)
    if error:
        raise CaseError(error)
    try:
        yield
    finally:
        if path is not None:
            path.unlink(missing_ok=True)
