"""hybrid_uwx.fv: compressible finite-volume far-field solver (HLLC + MUSCL, any EOS)."""
from .mesh import StructuredMesh, line_mesh, box_mesh, uniform_edges, stretched_edges
from .boundary import Boundary
from .solver import FVSolver, periodic_axes
from .fipy_mesh import FaceMesh, face_mesh, from_fipy
from .unstructured import UnstructuredFVSolver

__all__ = ["StructuredMesh", "line_mesh", "box_mesh", "uniform_edges", "stretched_edges",
           "Boundary", "FVSolver", "periodic_axes", "FaceMesh", "face_mesh", "from_fipy",
           "UnstructuredFVSolver"]
