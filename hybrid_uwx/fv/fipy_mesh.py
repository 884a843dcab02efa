"""FiPy meshes as the geometry source of the unstructured FV solver (``unstructured.py``).

What FiPy (>= 4) does here: it builds the mesh and its measures.  ``from_fipy`` reads, from
any FiPy mesh (Grid1D/2D/3D, CylindricalGrid1D/2D, SphericalGrid1D, Tri2D, Gmsh2D/Gmsh3D from
a .geo script or a .msh file), the cell volumes and centres, face areas, unit normals and
centres, the face -> (cell 0, cell 1) connectivity with its exterior faces, and the named
boundary face sets (``facesLeft`` ... ``facesBack`` of grids, ``physicalFaces`` of Gmsh
meshes), and turns them into plain float64/int64 arrays (``FaceMesh``).  FiPy's cylindrical
and spherical meshes carry the geometry in these measures: face areas and volumes per radian
(r dz, r dr dz) or per steradian (r^2), so one face loop serves planar, axisymmetric and
spherical flows; the hoop source is then p sum_f A_f n_f (``FaceMesh.face_sum``), which the
discrete divergence of a uniform p cancels exactly.

What FiPy does not do here: the time stepping.  FiPy is an implicit PDE solver: it has no
Riemann solvers and no limiters for systems of conservation laws, and explicit convection
through its terms costs about 0.7-1.4 microseconds per cell update (about 3000 times a numba
loop), so it is not the solver; ``unstructured.py`` runs its own numba loop over our arrays.

One correction: for ``SphericalGrid1D`` we take the volume the face areas enclose,
(r_+^3 - r_-^3)/3 per steradian, from the face radii.  FiPy 4.0.3 gives r_c^2 dr on uniform
spacing (a midpoint value, 1/3 short of the exact one in the cell at the origin) and
(r_+^3 - r_-^3)/2 on non-uniform spacing (1.5 times the volume its own areas r^2 bound,
which would slow every wave by a factor 1.5).  All other volumes are FiPy's.

Positions follow ``mesh.py``: (x, y, z) for planar meshes, (r, 0, 0) for 1D radial and
(r, z, 0) for axisymmetric ones (FiPy's x is r, its y the symmetry axis).
"""
from dataclasses import dataclass

import numpy as np

GEOMETRIES = ("planar", "cylindrical", "spherical", "axisymmetric")
# FiPy's named boundary face sets of grids, by the axis they need
_GRID_SIDES = (("left", "facesLeft", 1), ("right", "facesRight", 1),
               ("bottom", "facesBottom", 2), ("top", "facesTop", 2),
               ("front", "facesFront", 3), ("back", "facesBack", 3))
OTHER = "exterior"  # group of exterior faces that no named set claims


@dataclass
class FaceMesh:
    """A finite-volume mesh as arrays (cells c, faces f; all float64 unless said).

    cell_volumes (nc,)       cell measure [m^3, per radian or steradian for curved meshes]
    cell_centres (nc, 3)     cell centres, in the position convention of the module docstring
    face_areas (nf,)         face measure (0 on the axis r = 0 of curved meshes)
    face_normals (nf, 3)     unit normal, pointing from face_cells[:, 0] to face_cells[:, 1]
                             (outward on exterior faces)
    face_centres (nf, 3)
    face_cells (nf, 2) int64 the two cells of each face; -1 as cell 1 on exterior faces
    face_group (nf,) int64   boundary group of an exterior face (index into group_names), -1
                             on interior faces
    group_names              tuple of names of the groups
    cell_face_ptr (nc+1,), cell_faces (m,), cell_face_sign (m,) int64: CSR of each cell's
                             faces; sign +1 where the face normal points out of the cell
    face_sum (nc, 3)         sum_f A_f n_f over the cell's faces, outward (zero for closed
                             planar cells; the hoop term of curved ones)
    dim                      number of space coordinates of the mesh (1, 2, 3)
    geometry                 "planar", "cylindrical", "spherical" or "axisymmetric"
    """

    cell_volumes: np.ndarray
    cell_centres: np.ndarray
    face_areas: np.ndarray
    face_normals: np.ndarray
    face_centres: np.ndarray
    face_cells: np.ndarray
    face_group: np.ndarray
    group_names: tuple
    cell_face_ptr: np.ndarray
    cell_faces: np.ndarray
    cell_face_sign: np.ndarray
    face_sum: np.ndarray
    dim: int
    geometry: str

    @property
    def n_cells(self):
        return int(self.cell_volumes.shape[0])

    @property
    def n_faces(self):
        return int(self.face_areas.shape[0])

    def group_faces(self, name):
        """Indices of the exterior faces in group ``name``."""
        return np.nonzero(self.face_group == self.group_names.index(name))[0]


def _as_points(values, dim):
    """(dim, n) FiPy coordinates -> (n, 3) float64 with zeros in the missing axes."""
    values = np.asarray(values, dtype=np.float64).reshape(dim, -1)
    out = np.zeros((values.shape[1], 3))
    out[:, :dim] = values.T
    return out


def fipy_geometry(mesh):
    """The geometry of a FiPy mesh from its class: "cylindrical" (CylindricalGrid1D),
    "axisymmetric" (CylindricalGrid2D), "spherical" (SphericalGrid1D) or "planar"."""
    names = " ".join(cls.__name__ for cls in type(mesh).__mro__)
    if "Spherical" in names:
        return "spherical"
    if "Cylindrical" in names:
        return "cylindrical" if mesh.dim == 1 else "axisymmetric"
    return "planar"


def _default_groups(mesh, exterior):
    """FiPy's named exterior face sets: physicalFaces of Gmsh meshes, else the grid sides."""
    groups = {}
    physical = getattr(mesh, "physicalFaces", None)
    if physical:
        for name, mask in physical.items():
            groups[str(name)] = np.asarray(mask, dtype=bool) & exterior
        return groups
    for name, attr, need_dim in _GRID_SIDES:
        if mesh.dim >= need_dim:
            groups[name] = np.asarray(getattr(mesh, attr), dtype=bool) & exterior
    return groups


def face_mesh(cell_volumes, cell_centres, face_areas, face_normals, face_centres, face_cells,
              groups=None, dim=3, geometry="planar"):
    """Assemble a ``FaceMesh`` from raw arrays (normals need not be oriented or unit).

    ``face_cells`` (nf, 2) with -1 (or any negative) as cell 1 of exterior faces.  ``groups``
    is an ordered dict {name: boolean mask (nf,) or predicate(face_centres (nf, 3)) -> mask};
    only exterior faces join a group, a later group takes the faces it claims from an earlier
    one, and exterior faces no group claims form the group ``"exterior"``.
    """
    vol = np.ascontiguousarray(cell_volumes, dtype=np.float64)
    cc = np.ascontiguousarray(cell_centres, dtype=np.float64)
    area = np.ascontiguousarray(face_areas, dtype=np.float64)
    normal = np.array(face_normals, dtype=np.float64)
    fc = np.ascontiguousarray(face_centres, dtype=np.float64)
    cells = np.array(face_cells, dtype=np.int64)
    cells[cells[:, 1] < 0, 1] = -1
    nf = area.shape[0]
    nc = vol.shape[0]
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    # orient from cell 0 to cell 1: the normal points away from cell 0's centre (convex cells)
    flip = np.einsum("fi,fi->f", normal, fc - cc[cells[:, 0]]) < 0.0
    normal[flip] *= -1.0
    exterior = cells[:, 1] < 0
    group = np.full(nf, -1, dtype=np.int64)
    names = []
    for name, sel in (groups or {}).items():
        mask = sel(fc) if callable(sel) else sel
        mask = np.asarray(mask, dtype=bool).reshape(nf) & exterior
        if not mask.any():
            continue
        names.append(name)
        group[mask] = len(names) - 1
    if (exterior & (group < 0)).any():
        names.append(OTHER)
        group[exterior & (group < 0)] = len(names) - 1
    # CSR of cell -> faces: every face appears under cell 0 (+1) and, if interior, cell 1 (-1)
    owner = np.concatenate((cells[:, 0], cells[~exterior, 1]))
    faces = np.concatenate((np.arange(nf), np.nonzero(~exterior)[0]))
    sign = np.concatenate((np.ones(nf, dtype=np.int64), -np.ones((~exterior).sum(),
                                                                   dtype=np.int64)))
    order = np.lexsort((faces, owner))
    ptr = np.zeros(nc + 1, dtype=np.int64)
    np.add.at(ptr, owner + 1, 1)
    ptr = np.cumsum(ptr)
    face_sum = np.zeros((nc, 3))
    np.add.at(face_sum, owner, (sign * area[faces])[:, None] * normal[faces])
    return FaceMesh(vol, cc, area, np.ascontiguousarray(normal), fc, cells, group,
                    tuple(names), ptr, np.ascontiguousarray(faces[order]),
                    np.ascontiguousarray(sign[order]), face_sum, int(dim), geometry)


def _exact_spherical_volumes(face_centres, face_cells, n_cells):
    """(r_+^3 - r_-^3)/3 per steradian of each 1D spherical cell from its two face radii."""
    r = np.abs(face_centres[:, 0])
    r_lo = np.full(n_cells, np.inf)
    r_hi = np.zeros(n_cells)
    for side in (0, 1):
        c = face_cells[:, side]
        ok = c >= 0
        np.minimum.at(r_lo, c[ok], r[ok])
        np.maximum.at(r_hi, c[ok], r[ok])
    return (r_hi ** 3 - r_lo ** 3) / 3.0


def from_fipy(mesh, groups=None, geometry=None):
    """``FaceMesh`` of a FiPy mesh (module docstring for what is read and the one correction).

    ``groups``: {name: boolean face mask or predicate(face_centres (nf, 3)) -> mask}, applied
    after FiPy's own named sets (left/right/bottom/top/front/back of grids, physical names of
    Gmsh meshes), so a user group takes its faces from them.  ``geometry`` overrides the one
    read from the mesh class.
    """
    dim = int(mesh.dim)
    geometry = geometry or fipy_geometry(mesh)
    if geometry not in GEOMETRIES:
        raise ValueError(f"geometry must be one of {GEOMETRIES}")
    cell_ids = np.ma.getdata(mesh.faceCellIDs).astype(np.int64)
    masked = np.ma.getmaskarray(mesh.faceCellIDs)
    face_cells = np.stack([cell_ids[0], np.where(masked[1], -1, cell_ids[1])], axis=1)
    exterior = face_cells[:, 1] < 0
    all_groups = _default_groups(mesh, exterior)
    all_groups.update(groups or {})
    fc = _as_points(mesh.faceCenters, dim)
    volumes = np.asarray(mesh.cellVolumes, dtype=np.float64).copy()
    if geometry == "spherical":
        volumes = _exact_spherical_volumes(fc, face_cells, volumes.shape[0])
    return face_mesh(volumes, _as_points(mesh.cellCenters, dim),
                     np.asarray(mesh._faceAreas, dtype=np.float64), _as_points(mesh.faceNormals,
                                                                                dim),
                     fc, face_cells, all_groups, dim=dim, geometry=geometry)
