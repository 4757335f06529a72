"""Loading LAMMPS' shared library and finding this process' MPI rank.

The ``lammps`` wheel links ``libmpi.so.12`` from the ``mpich`` wheel, but liblammps' RPATH does
not reach ``<venv>/lib``, so ``from lammps import lammps; lammps()`` fails in a fresh virtual
environment.  Preloading the library with ``RTLD_GLOBAL`` before LAMMPS loads fixes that with no
environment variable set by hand.  The rank barrier goes through mpi4py (checked to run on the same
MPICH as LAMMPS' MPI_COMM_WORLD under the wheel's ``mpiexec -n 2``).
"""

import ctypes
import os
import sys
from pathlib import Path

_preloaded = False


def preload_libmpi():
    """Load ``<sys.prefix>/lib/libmpi.so.12`` globally if it exists (idempotent)."""
    global _preloaded
    if _preloaded:
        return
    for prefix in (sys.prefix, sys.base_prefix):
        lib = Path(prefix) / "lib" / "libmpi.so.12"
        if lib.exists():
            ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
            break
    _preloaded = True


def lammps_class():
    """Return the ``lammps.lammps`` class, after making its MPI library loadable.

    With mpi4py installed, ``lammps()`` imports ``mpi4py.MPI``, which initialises MPI (instead of
    liblammps' own MPI_Init); ask for MPI_THREAD_FUNNELED, not mpi4py's default MULTIPLE: only the
    main thread calls MPI (OpenMP threads only compute)."""
    preload_libmpi()
    import mpi4py

    mpi4py.rc.thread_level = "funneled"  # no effect if mpi4py.MPI was imported already
    from lammps import lammps

    return lammps


def env_rank():
    """MPI rank from the launcher's environment (0 when not launched by mpiexec)."""
    for key in ("PMI_RANK", "OMPI_COMM_WORLD_RANK", "MPI_LOCALRANKID"):
        if key in os.environ:
            return int(os.environ[key])
    return 0


def env_size():
    """MPI world size from the launcher's environment (1 when not launched by mpiexec)."""
    for key in ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE"):
        if key in os.environ:
            return int(os.environ[key])
    return 1


def bin_dir():
    """Folder holding ``lmp`` and ``mpiexec`` of this environment."""
    return Path(sys.executable).parent


def barrier():
    """MPI_Barrier on MPI_COMM_WORLD through mpi4py (no-op when serial).

    Under mpiexec a rank that exits early takes the others down with it, so the ranks wait for
    rank 0 to finish writing the run directory before any of them exits.  mpi4py finds the
    mpich wheel's libmpi, the one LAMMPS runs on (``lammps`` itself imports ``mpi4py.MPI`` when it
    opens an instance, so MPI is initialised by then).
    """
    if env_size() <= 1:
        return
    preload_libmpi()
    from mpi4py import MPI

    if MPI.Is_initialized() and not MPI.Is_finalized():
        MPI.COMM_WORLD.Barrier()


def bcast(value):
    """Rank 0's value on every rank (the value itself when serial): decisions that every rank's
    LAMMPS commands must share, e.g. the driver's next chunk length."""
    if env_size() <= 1:
        return value
    preload_libmpi()
    from mpi4py import MPI

    return MPI.COMM_WORLD.bcast(value, root=0)
