"""Structured finite-volume meshes: planar 1D/2D/3D, cylindrical and spherical 1D, axisymmetric (r, z).

A mesh is a tensor product of 1D edge arrays (uniform or stretched).  Every geometric quantity
the flux loop needs separates into a product of three 1D factors, one per axis:

* cell volume  V(i, j, k)  = vol[0, i] * vol[1, j] * vol[2, k]
* face area    A_d(i, j, k) = area[3 d + 0, i] * area[3 d + 1, j] * area[3 d + 2, k]
  for the face on the low side of cell (i, j, k) in direction d,

so one numba loop serves every geometry: the geometry lives only in these factors (exact
finite-volume measures, not midpoint approximations):

* planar:       V = dx dy dz, A_x = dy dz, ...
* cylindrical:  V = pi (r+^2 - r-^2) per unit length, A_r = 2 pi r_f
* spherical:    V = 4/3 pi (r+^3 - r-^3), A_r = 4 pi r_f^2
* axisymmetric: (axis 0 = r, axis 1 = z) V = pi (r+^2 - r-^2) dz, A_r = 2 pi r_f dz,
  A_z = pi (r+^2 - r-^2).

Arrays carry ``NG`` ghost layers on each side of every active axis; inactive axes have
length 1 and no ghosts.  Positions of cells are reported as (n, 3): (x, y, z) for planar,
(r, 0, 0) for 1D radial and (r, z, 0) for axisymmetric meshes.
"""
from dataclasses import dataclass, field

import numpy as np

NG = 3  # ghost layers: MUSCL reads two cells on each side of a face, WENO5 three
GEOMETRIES = ("planar", "cylindrical", "spherical", "axisymmetric")


def uniform_edges(lo, hi, n):
    """n cells of equal width on [lo, hi]: n + 1 edge coordinates."""
    return np.linspace(lo, hi, n + 1)


def stretched_edges(lo, hi, n, ratio):
    """n cells on [lo, hi] whose widths grow geometrically by ``ratio`` per cell."""
    if ratio == 1.0:
        return uniform_edges(lo, hi, n)
    widths = ratio ** np.arange(n)
    widths *= (hi - lo) / widths.sum()
    edges = lo + np.concatenate(([0.0], np.cumsum(widths)))
    edges[-1] = hi
    return edges


def _graded_widths(length, dx, growth):
    """Widths dx q, dx q^2, ..., dx q^M summing to ``length`` exactly: M is the fewest cells
    that reach it at the ratio ``growth``; q (at most ``growth``) is the root found by
    scipy's brentq."""
    from scipy.optimize import brentq

    def reach(q, m):
        return dx * np.sum(q ** np.arange(1, m + 1))

    m = 1
    while reach(growth, m) < length:
        m += 1
    q = brentq(lambda q: reach(q, m) - length, 0.05, growth, xtol=1e-15)
    widths = dx * q ** np.arange(1, m + 1)
    return widths * (length / widths.sum())


def focused_edges(lo, hi, fine_lo, fine_hi, dx, growth=1.05):
    """Edges on [lo, hi] with cells of width dx on the band [fine_lo, fine_hi] and widths
    growing geometrically (ratio at most ``growth`` per cell) from it towards both ends.

    The band is widened to whole multiples of dx from lo, so its cells coincide with those of
    the uniform grid of spacing dx that starts at lo (same spacing and same grid phase)."""
    if not (lo <= fine_lo < fine_hi <= hi) or dx <= 0.0 or growth < 1.0:
        raise ValueError("focused_edges needs lo <= fine_lo < fine_hi <= hi, dx > 0 and "
                         "growth >= 1")
    k_lo = int(np.floor((fine_lo - lo) / dx + 1e-9))
    k_hi = int(np.ceil((fine_hi - lo) / dx - 1e-9))
    k_hi = min(k_hi, int(np.floor((hi - lo) / dx + 1e-9)))
    band = lo + dx * np.arange(k_lo, k_hi + 1)
    inner = band[0] - lo
    outer = hi - band[-1]
    parts = []
    if inner > 1e-12 * dx:
        parts.append(band[0] - np.cumsum(_graded_widths(inner, dx, growth))[::-1])
        parts[-1][0] = lo
    parts.append(band)
    if outer > 1e-12 * dx:
        tail = band[-1] + np.cumsum(_graded_widths(outer, dx, growth))
        tail[-1] = hi
        parts.append(tail)
    return np.concatenate(parts)


def _with_ghosts(edges):
    """Extend an edge array by NG mirrored cells at each end (widths copied outward)."""
    w_lo = edges[1:NG + 1] - edges[:NG]
    w_hi = edges[-1:-NG - 1:-1] - edges[-2:-NG - 2:-1]
    lo = edges[0] - np.cumsum(w_lo)[::-1]
    hi = edges[-1] + np.cumsum(w_hi)
    return np.concatenate((lo, edges, hi))


@dataclass
class StructuredMesh:
    """Tensor-product mesh with ghost layers; see the module docstring for the factors."""

    geometry: str
    edges: list                     # one interior edge array per active axis
    ndim: int = field(init=False)
    shape: tuple = field(init=False)        # interior cells per axis (length 3)
    full_shape: tuple = field(init=False)   # with ghosts (length 3)
    lo: np.ndarray = field(init=False)      # first interior index per axis
    hi: np.ndarray = field(init=False)      # one past the last interior index
    vol: np.ndarray = field(init=False)     # (3, nmax) volume factors
    area: np.ndarray = field(init=False)    # (9, nmax) face-area factors
    width: np.ndarray = field(init=False)   # (3, nmax) cell widths (CFL)
    centres: list = field(init=False)       # cell-centre coordinates per axis, with ghosts
    full_edges: list = field(init=False)

    def __post_init__(self):
        if self.geometry not in GEOMETRIES:
            raise ValueError(f"geometry must be one of {GEOMETRIES}")
        self.edges = [np.asarray(e, dtype=np.float64) for e in self.edges]
        self.ndim = len(self.edges)
        if self.geometry in ("cylindrical", "spherical") and self.ndim != 1:
            raise ValueError("cylindrical and spherical meshes are 1D (radius)")
        if self.geometry == "axisymmetric" and self.ndim != 2:
            raise ValueError("axisymmetric meshes are 2D (r, z)")
        if self.geometry != "planar" and self.edges[0][0] < 0.0:
            raise ValueError("radial coordinates must be >= 0")
        n = [len(e) - 1 for e in self.edges] + [1] * (3 - self.ndim)
        self.shape = tuple(n)
        self.full_shape = tuple(n[d] + 2 * NG if d < self.ndim else 1 for d in range(3))
        self.lo = np.array([NG if d < self.ndim else 0 for d in range(3)], dtype=np.int64)
        self.hi = self.lo + np.array(n, dtype=np.int64)
        nmax = max(self.full_shape) + 1
        self.full_edges = [_with_ghosts(e) for e in self.edges]
        self.vol = np.ones((3, nmax))
        self.area = np.ones((9, nmax))
        self.width = np.ones((3, nmax))
        self.centres = []
        for d in range(3):
            if d < self.ndim:
                fe = self.full_edges[d]
                self.width[d, :len(fe) - 1] = np.diff(fe)
                self.centres.append(0.5 * (fe[1:] + fe[:-1]))
            else:
                self.centres.append(np.zeros(1))
        self._fill_factors()

    def _fill_factors(self):
        """Exact volumes and face areas of the geometry as 1D factors (module docstring)."""
        radial = self.geometry != "planar"
        for d in range(self.ndim):
            fe = self.full_edges[d]
            nf = len(fe) - 1            # cells along d; low face of cell c is fe[c]
            lo_e, hi_e = fe[:-1], fe[1:]
            if radial and d == 0:
                if self.geometry == "spherical":
                    cell = 4.0 / 3.0 * np.pi * (hi_e ** 3 - lo_e ** 3)
                    face = 4.0 * np.pi * lo_e ** 2
                elif self.geometry == "cylindrical":
                    cell = np.pi * (hi_e ** 2 - lo_e ** 2)
                    face = 2.0 * np.pi * lo_e
                else:  # axisymmetric r
                    cell = np.pi * (hi_e ** 2 - lo_e ** 2)
                    face = 2.0 * np.pi * lo_e
            else:
                cell = hi_e - lo_e
                face = np.ones(nf)
            self.vol[d, :nf] = cell
            for dd in range(3):
                # area of a face normal to dd: its own axis gives `face`, the others `cell`
                # (axisymmetric z face: the annulus pi (r+^2 - r-^2) = the r volume factor)
                self.area[3 * dd + d, :nf] = face if dd == d else cell

    @property
    def n_cells(self):
        return int(np.prod(self.shape))

    def cell_positions(self):
        """Interior cell centres as (n, 3) in C order of (axis 0, axis 1, axis 2)."""
        grids = [self.centres[d][self.lo[d]:self.hi[d]] for d in range(3)]
        mesh = np.meshgrid(*grids, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)

    def cell_volumes(self):
        """Interior cell volumes [m^3] (per unit length for cylindrical), flattened in C order."""
        v = [self.vol[d, self.lo[d]:self.hi[d]] for d in range(3)]
        return (v[0][:, None, None] * v[1][None, :, None] * v[2][None, None, :]).ravel()

    def interior(self, array):
        """View of the interior part of a (..., N0, N1, N2) array."""
        return array[..., self.lo[0]:self.hi[0], self.lo[1]:self.hi[1], self.lo[2]:self.hi[2]]


def line_mesh(lo, hi, n, geometry="planar", ratio=1.0):
    """1D mesh on [lo, hi] with n cells (planar, cylindrical or spherical radius)."""
    return StructuredMesh(geometry, [stretched_edges(lo, hi, n, ratio)])


def box_mesh(bounds, cells, geometry="planar", ratios=None):
    """2D or 3D mesh: bounds = [(lo, hi), ...], cells = [n, ...] per axis; for the
    axisymmetric geometry the axes are (r, z)."""
    ratios = ratios or [1.0] * len(cells)
    edges = [stretched_edges(b[0], b[1], n, q) for b, n, q in zip(bounds, cells, ratios)]
    return StructuredMesh(geometry, edges)
