"""The build step that compiles hlpm_lammps' LAMMPS plugin at pip install (editable or not).

setuptools, not scikit-build-core: the project's flat layout maps templates/ and cases/ into the
package (pyproject.toml), which setuptools' editable installs already handle, and an editable
install builds the extension in place (hlpm_lammps/native/hlpmplugin.so), where the lammps.plugins
entry point finds it.  The compile itself is CMake's (hlpm_lammps/native/CMakeLists.txt).
"""

import importlib.util
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

_spec = importlib.util.spec_from_file_location("_hlpm_build", Path(__file__).parent / "hlpm_lammps" / "native" / "build.py")
_build = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_build)


class BuildPlugin(build_ext):
    """build_ext for the one 'extension', the plugin, named as LAMMPS' auto-load wants it."""

    def get_ext_filename(self, fullname):
        return str(Path(*fullname.split(".")[:-1]) / _build.LIBRARY)

    def build_extension(self, ext):
        out = Path(self.get_ext_fullpath(ext.name)).resolve().parent
        try:
            _build.build(out, Path(self.build_temp).resolve() / "hlpmplugin")
        except _build.BuildError as err:
            raise SystemExit(f"hlpm-lammps: {err}") from None
        self._built = out

    def copy_extensions_to_source(self):
        """An editable install: the library into the source tree (setuptools' copy), and its record."""
        super().copy_extensions_to_source()
        import shutil

        shutil.copyfile(self._built / _build.RECORD, Path(__file__).resolve().parent / "hlpm_lammps" / "native" / _build.RECORD)


setup(ext_modules=[Extension("hlpm_lammps.native.hlpmplugin", sources=[])], cmdclass={"build_ext": BuildPlugin})
