"""python -m hlpm_lammps.native: compile the plugin again in place (after an edit of its C++
sources in an editable checkout), as pip install does."""

import sys
import tempfile

from .build import BuildError, build
from . import HERE


def main():
    with tempfile.TemporaryDirectory() as work:
        try:
            build(HERE, work)
        except BuildError as err:
            print(f"hlpm-lammps: {err}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
