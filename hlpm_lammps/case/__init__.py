"""Case files: schema, validation, ``--set`` overrides and the resolved TOML written back out.

Every number is SI (m, kg, s, Pa, m/s).  A case is read with :func:`load_case`, validated into
frozen pydantic models, and :meth:`Case.to_dict` gives the resolved case (all defaults filled)
that a run directory stores as ``case.toml``.  ``hlpm schema`` prints the JSON Schema.
"""

from ..errors import CaseError  # noqa: F401  (first: the modules below import the physics, which imports it)
from .document import Case  # noqa: F401
from .files import dumps_toml, json_schema, load_case, load_raw  # noqa: F401
from .geometry import BodySpec, GeometrySpec, HoleSpec, RandomHolesSpec  # noqa: F401
from .loading import FACES, LOAD_KINDS, ImpactorSpec, LoadSpec, SupportSpec  # noqa: F401
from .overrides import apply_override, parse_value, set_value  # noqa: F401
from .protocol import METRICS, OutputsSpec, ProbeSpec, ProtocolSpec  # noqa: F401
from .specs import LATTICES, LAWS, InteractionSpec, LatticeSpec, MaterialSpec  # noqa: F401
