"""Compiling the plugin (CMakeLists.txt beside this file) against the installed lammps wheel.

setup.py's build step calls :func:`build` at ``pip install`` (editable or not); ``python -m
hlpm_lammps.native`` calls it again after an edit of the C++ sources.  Next to the library it
writes hlpmplugin.json, the build's record: the full LAMMPS version, a hash of the headers it was
compiled against, the compiler and its version, the flags and a hash of the sources, which
``hlpm_lammps.native.plugin_path`` compares with what is installed before a run loads it.

This module imports nothing of hlpm_lammps (setup.py loads it by its path, before the package
is installed).
"""

import hashlib
import importlib.metadata
import importlib.util
import json
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
LIBRARY = "hlpmplugin.so"  # LAMMPS' auto-load takes the files of LAMMPS_PLUGIN_PATH named *plugin.so
RECORD = "hlpmplugin.json"
SOURCES = ("*.h", "*.cpp", "CMakeLists.txt")
BUILD_TIMEOUT_S = 900


class BuildError(RuntimeError):
    """The plugin cannot be built here (no compiler, no LAMMPS headers, a compile error)."""


def lammps_dir():
    """The lammps wheel's package folder (holds include/lammps and cmake/LAMMPS)."""
    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.submodule_search_locations:
        raise BuildError("the lammps Python package is not installed")
    folder = Path(list(spec.submodule_search_locations)[0])
    if not (folder / "include" / "lammps" / "fix.h").exists():
        raise BuildError(f"the lammps wheel ships no C++ headers ({folder / 'include' / 'lammps'})")
    return folder


def mpi_include():
    """The folder of mpi.h, the mpich wheel's."""
    try:
        files = importlib.metadata.files("mpich") or []
    except importlib.metadata.PackageNotFoundError:
        files = []
    for f in files:
        if f.name == "mpi.h":
            return Path(f.locate()).resolve().parent
    raise BuildError("mpi.h not found: the mpich wheel is not installed")


def compiler():
    """The C++ compiler: $CXX, else c++, g++ or clang++ on PATH."""
    for name in (os.environ.get("CXX"), "c++", "g++", "clang++"):
        path = name and shutil.which(name)
        if path:
            return path
    raise BuildError("the LAMMPS plugin is compiled at install and needs a C++17 compiler: none found "
                     "(install g++ or clang++, or set CXX)")


def compiler_version(cxx):
    done = subprocess.run([cxx, "--version"], capture_output=True, text=True, timeout=60)
    return done.stdout.splitlines()[0].strip() if done.returncode == 0 and done.stdout else "unknown"


def tree_hash(folder, patterns, recursive=True):
    """sha256 over the names and bytes of the files of folder (and its subfolders, if recursive)
    matching patterns, in name order."""
    h = hashlib.sha256()
    find = Path(folder).rglob if recursive else Path(folder).glob
    for p in sorted({p for pat in patterns for p in find(pat) if p.is_file()}):
        h.update(p.relative_to(folder).as_posix().encode() + b"\0" + p.read_bytes())
    return h.hexdigest()


def headers_hash(lammps=None):
    return tree_hash((lammps or lammps_dir()) / "include" / "lammps", ("*",))


def sources_hash(folder=HERE):
    """The plugin's sources: this folder's files alone (a CMake build tree below it is not one)."""
    return tree_hash(folder, SOURCES, recursive=False)


def _tool(name):
    """A build tool from the build environment (the cmake and ninja wheels) or PATH."""
    scripts = Path(sys.executable).parent
    path = scripts / name if (scripts / name).exists() else shutil.which(name)
    if not path:
        raise BuildError(f"{name} not found: pip installs it from pyproject.toml's build requirements "
                         f"(with --no-build-isolation, install cmake, ninja, lammps and mpich first)")
    return str(path)


def build(outdir, workdir, log=sys.stderr):
    """Configure and compile the plugin in workdir; put hlpmplugin.so and its record into outdir.
    Returns the library's path.  BuildError names what is missing or the compiler's complaint."""
    outdir, workdir = Path(outdir).resolve(), Path(workdir).resolve()
    cxx, lammps, mpi = compiler(), lammps_dir(), mpi_include()
    cmake, ninja = _tool("cmake"), _tool("ninja")
    workdir.mkdir(parents=True, exist_ok=True)
    configure = [cmake, "-S", str(HERE), "-B", str(workdir), "-G", "Ninja", f"-DCMAKE_MAKE_PROGRAM={ninja}",
                 f"-DCMAKE_CXX_COMPILER={cxx}", "-DCMAKE_BUILD_TYPE=Release",
                 f"-DLAMMPS_PYTHON_DIR={lammps}", f"-DMPI_INCLUDE_DIR={mpi}"]
    for cmd in (configure, [cmake, "--build", str(workdir), "--verbose"]):
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=BUILD_TIMEOUT_S)
        if done.returncode != 0:
            raise BuildError(f"building the LAMMPS plugin failed ({Path(cmd[0]).name} {cmd[1]}):\n"
                             f"{(done.stdout + done.stderr)[-4000:]}")
    flags = next((shlex.split(ln) for ln in done.stdout.splitlines() if "hlpm_plugin.cpp" in ln and " -c " in ln), [])
    outdir.mkdir(parents=True, exist_ok=True)
    target = outdir / LIBRARY
    tmp = outdir / f".{LIBRARY}.{os.getpid()}"
    shutil.copyfile(workdir / LIBRARY, tmp)
    os.replace(tmp, target)  # a running process keeps the old file open; the new one takes its name
    record = {
        "library": LIBRARY,
        "lammps_version": importlib.metadata.version("lammps"),
        "lammps_headers_sha256": headers_hash(lammps),
        "compiler": cxx,
        "compiler_version": compiler_version(cxx),
        "flags": [f for f in flags if f.startswith(("-O", "-f", "-std", "-D"))],
        "sources_sha256": sources_hash(),
        "library_sha256": hashlib.sha256(target.read_bytes()).hexdigest(),
        "mpich_version": importlib.metadata.version("mpich"),
    }
    (outdir / RECORD).write_text(json.dumps(record, indent=1) + "\n")
    print(f"hlpm-lammps: built {target} ({record['compiler_version']}, LAMMPS {record['lammps_version']})", file=log)
    return target
