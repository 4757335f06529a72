"""The LAMMPS plugin of hlpm_lammps: ``fix hlpm/break`` (fix_hlpm_break.cpp beside this file),
built on first use against the headers of the installed LAMMPS wheel.

The build needs a C++17 compiler (``c++``, or $CXX); the library goes to a cache folder
($HLPM_CACHE, else $XDG_CACHE_HOME/hlpm_lammps, else ~/.cache/hlpm_lammps, else a per-user folder
in the temporary directory when that one cannot be made), named after a hash
of the source, the LAMMPS version, the compiler and its flags, so that a change to any of them
rebuilds it.  Concurrent builds (mpiexec ranks) are safe: each writes a private file and renames it.
"""

import datetime
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from importlib import resources
from pathlib import Path

from ..errors import CaseError

PLUGIN_FILE = "hlpm_break.so"  # the name a run directory's deck loads it by
SOURCE = "fix_hlpm_break.cpp"
# -O3 vectorises angle_style hlpm/cosine's arithmetic; -fno-math-errno lets it vectorise sqrt (no
# errno to set, the same results); -ffp-contract=off keeps a * b + c two roundings where the target
# has FMA, so that the styles give LAMMPS' own results to the last bit everywhere
FLAGS = ["-O3", "-fno-math-errno", "-ffp-contract=off", "-std=c++17", "-fPIC", "-shared"]


def _lammps_dirs():
    """(the wheel's C++ headers, the folder holding mpi.h)."""
    import importlib.util

    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.submodule_search_locations:
        raise CaseError("the lammps Python package is not installed (pip install -e .)")
    include = Path(list(spec.submodule_search_locations)[0]) / "include" / "lammps"
    mpi = next((Path(p) / "include" for p in (sys.prefix, sys.base_prefix) if (Path(p) / "include" / "mpi.h").exists()), None)
    if not (include / "fix.h").exists() or mpi is None:
        raise CaseError(f"cannot build fix hlpm/break: LAMMPS' headers ({include}) or mpi.h (the mpich wheel's) are missing")
    return include, mpi


def _lammps_version():
    """The installed LAMMPS' version string as its plugin loader compares it, e.g. "22 Jul 2025"."""
    from importlib.metadata import version

    ymd = version("lammps").split(".")[:3]  # the wheel's version is year.month.day.update...
    d = datetime.date(*(int(v) for v in ymd))
    return f"{d.day} {d:%b %Y}"


def _cache_dir():
    if os.environ.get("HLPM_CACHE"):
        return Path(os.environ["HLPM_CACHE"])
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "hlpm_lammps"


def plugin_path():
    """The built plugin (built now if missing); CaseError naming the cause if it cannot be."""
    source = resources.files(__name__).joinpath(SOURCE).read_bytes()
    cxx = os.environ.get("CXX") or shutil.which("c++") or shutil.which("g++")
    if not cxx:
        raise CaseError("breaking runs on LAMMPS need fix hlpm/break, built with a C++ compiler: none found "
                        "(install g++ or set CXX)")
    version = _lammps_version()
    key = hashlib.sha256(source + version.encode() + cxx.encode() + " ".join(FLAGS).encode()).hexdigest()[:16]
    out = _cache_dir() / key / PLUGIN_FILE
    if out.exists():
        return out
    include, mpi = _lammps_dirs()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError:  # no writable home: a per-user folder in the temporary directory
        out = Path(tempfile.gettempdir()) / f"hlpm_lammps-{os.getuid()}" / key / PLUGIN_FILE
        if out.exists():
            return out
        out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out.parent) as tmp:
        src = Path(tmp) / SOURCE
        src.write_bytes(source)
        lib = Path(tmp) / PLUGIN_FILE
        cmd = [cxx, *FLAGS, f"-I{include}", f"-I{mpi}",
               f'-DHLPM_LAMMPS_VERSION="{version}"', str(src), "-o", str(lib)]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            raise CaseError(f"building fix hlpm/break failed ({' '.join(cmd[:1])}):\n{done.stderr[-2000:]}")
        os.replace(lib, out)
    return out


def copy_plugin(outdir):
    """Put the plugin beside a run directory's deck (which loads it as ./hlpm_break.so)."""
    dest = Path(outdir) / PLUGIN_FILE
    shutil.copyfile(plugin_path(), dest)
    return dest
