"""The coordinate convention of ``Solver.sample`` / ``owns``, shared by every solver.

Points are (m, 3) physical coordinates.  A solver maps them to its own coordinates:

* planar runs and meshes: (x, y, z)[:ndim];
* 1D radial meshes (cylindrical, spherical): r = |x|;
* axisymmetric runs and meshes: (r, z) = (hypot(x, z), y): the y axis is the symmetry
  axis, and a point (r, z, 0) maps to itself.

Velocities come back as Cartesian vectors at the 3D point: a radial component u_r points
along x/|x| (1D radial) or along (x, 0, z)/hypot(x, z) (axisymmetric, u_z along y); on the
axis or at the origin the radial part is 0.
"""
import numpy as np

from .protocol import SAMPLE_NAMES

SCALARS = ("pressure", "density", "internal_energy", "sound_speed")
NAMES = SAMPLE_NAMES


def check_names(names):
    """The requested field names as a tuple; ValueError on an unknown one."""
    names = (names,) if isinstance(names, str) else tuple(names)
    unknown = [n for n in names if n not in NAMES]
    if unknown:
        raise ValueError(f"cannot sample {unknown}; known fields are {list(NAMES)}")
    return names


def as_points(points):
    """Points as a C-contiguous (m, 3) float64 array."""
    pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points must be (m, 3), got shape {pts.shape}")
    return np.ascontiguousarray(pts)


def solver_coordinates(points, geometry, ndim):
    """(m, 3) solver coordinates of (m, 3) points (module docstring), zero beyond ``ndim``."""
    out = np.zeros((points.shape[0], 3))
    if geometry in ("cylindrical", "spherical"):
        out[:, 0] = np.linalg.norm(points, axis=1)
    elif geometry == "axisymmetric":
        out[:, 0] = np.hypot(points[:, 0], points[:, 2])
        out[:, 1] = points[:, 1]
    else:
        out[:, :ndim] = points[:, :ndim]
    return out


def cartesian_velocity(points, geometry, mesh_velocity):
    """(m, 3) Cartesian velocity at the points from the velocity in the solver's axes
    (mesh_velocity (m, 3): u_r for radial meshes, (u_r, u_z) for axisymmetric ones, the
    Cartesian components for planar ones); the radial unit vector is taken at each point."""
    if geometry == "planar":
        return mesh_velocity.copy()
    out = np.zeros_like(mesh_velocity)
    u_r = mesh_velocity[:, 0]
    if geometry == "axisymmetric":
        r = np.hypot(points[:, 0], points[:, 2])
        scale = np.divide(u_r, r, out=np.zeros_like(r), where=r > 0.0)
        out[:, 0] = scale * points[:, 0]
        out[:, 1] = mesh_velocity[:, 1]
        out[:, 2] = scale * points[:, 2]
        return out
    r = np.linalg.norm(points, axis=1)
    scale = np.divide(u_r, r, out=np.zeros_like(r), where=r > 0.0)
    return scale[:, None] * points
