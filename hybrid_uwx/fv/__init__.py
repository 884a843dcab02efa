"""hybrid_uwx.fv: compressible finite-volume far-field solver (HLLC + MUSCL, any EOS)."""
from . import _cache_guard

_cache_guard.check()

from .mesh import StructuredMesh, line_mesh, box_mesh, uniform_edges, stretched_edges  # noqa: E402
from .boundary import Boundary  # noqa: E402
from .solver import FVSolver, periodic_axes  # noqa: E402
from .fipy_mesh import FaceMesh, face_mesh, from_fipy  # noqa: E402
from .unstructured import UnstructuredFVSolver  # noqa: E402
