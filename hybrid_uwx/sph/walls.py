"""Solid walls by fixed ghost particles (Marrone et al. 2011, CMAME 200:1526).

Ghost particles sit on a lattice inside the wall and never move.  Each one has a mirror
point: its reflection across the wall surface into the fluid (across a corner point for
corner ghosts).  At every stage the fluid fields are interpolated at the mirror points by a
linear moving-least-squares fit (first-order consistent; Shepard where the support is
truncated or the fit ill-conditioned) and given to the ghosts:

* pressure with the hydrostatic correction p_g = p_m + rho_m g . (x_g - x_m), and density
  from the same jump, rho_g = rho_m + (p_g - p_m)/c_m^2;
* velocity: the wall-normal components reversed (no penetration); the tangential ones kept
  (free slip) or reversed too (no slip), the wall being at rest.

The ghosts' pressure is the fluid's own, about zero where a free surface or a thin layer
meets the wall, so it does not hold what delta+ shifting pushes there: the shift of a
free-surface particle is tangential to a normal taken from the indicator gradient, which
the ghosts tilt towards the wall, and step after step it carries the particle through.
``limit_shift_at_walls`` therefore stops every shift at half a spacing from the wall
planes (the place of the first lattice row), and never lets it bring a particle nearer.
"""
import math

import numpy as np
from numba import njit, prange

from .kernels import kernel_value

# the linear fit is used where it is well conditioned (normalised pivot above MIN_PIVOT),
# and its value is bounded by the values of the particles it is fitted to: where the
# support is cut by a free surface as well as by the wall, an unbounded linear fit can
# extrapolate, and a ghost with a spurious negative pressure pulls fluid into the wall.
# (Shepard weights there instead bias the pressure of the ghosts near the surface and
# drive a spurious circulation in a still tank.)
MIN_PIVOT = 1e-3


@njit(cache=True)
def _solve4(a, b):
    """Gaussian elimination with partial pivoting on the 4x4 system a y = b (in place);
    returns the smallest pivot met, relative to the largest diagonal entry."""
    n = 4
    scale = 0.0
    for k in range(n):
        scale = max(scale, abs(a[k, k]))
    smallest = 1e300
    for k in range(n):
        piv = k
        for r in range(k + 1, n):
            if abs(a[r, k]) > abs(a[piv, k]):
                piv = r
        if piv != k:
            for col in range(n):
                tmp = a[k, col]
                a[k, col] = a[piv, col]
                a[piv, col] = tmp
            tmp = b[k]
            b[k] = b[piv]
            b[piv] = tmp
        pivot = a[k, k]
        smallest = min(smallest, abs(pivot) / scale)
        if pivot == 0.0:
            return 0.0
        for r in range(k + 1, n):
            f = a[r, k] / pivot
            for col in range(k, n):
                a[r, col] -= f * a[k, col]
            b[r] -= f * b[k]
    for k in range(n - 1, -1, -1):
        acc = b[k]
        for col in range(k + 1, n):
            acc -= a[k, col] * b[col]
        b[k] = acc / a[k, k]
    return smallest


@njit(cache=True, inline="always")
def _offset_weight(x, j, points, q, hq, h, volume, dim):
    """Offsets (x_j - x_q)/h_q and the weight W(|x_j - x_q|, (h_q + h_j)/2) V_j."""
    d0 = (x[j, 0] - points[q, 0]) / hq
    d1 = (x[j, 1] - points[q, 1]) / hq
    d2 = (x[j, 2] - points[q, 2]) / hq
    r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) * hq
    return d0, d1, d2, kernel_value(r, 0.5 * (hq + h[j]), dim) * volume[j]


@njit(cache=True)
def mls_fit(neighbours, points, q, hq, x, volume, h, dim, include, fields, out):
    """Linear MLS fit of ``fields`` (N, k) at point ``q`` of ``points`` (m, 3) from the
    sources ``neighbours`` flagged in ``include``, into ``out`` (k,): each value clipped to
    the range of the source values; Shepard weights where the fit is ill-conditioned
    (normalised pivot at most MIN_PIVOT); NaN where no source is in reach.  Distances are
    scaled by the point's smoothing length ``hq``, so the pivot test is resolution
    independent."""
    nfield = fields.shape[1]
    a = np.zeros((4, 4))
    b = np.zeros(4)
    wsum = 0.0
    for j in neighbours:
        if not include[j]:
            continue
        d0, d1, d2, w = _offset_weight(x, j, points, q, hq, h, volume, dim)
        wsum += w
        basis = (1.0, d0, d1, d2)
        for u in range(4):
            for v in range(4):
                a[u, v] += w * basis[u] * basis[v]
    for k in range(nfield):
        out[k] = np.nan
    if wsum <= 0.0:
        return
    for u in range(dim + 1, 4):
        a[u, u] = 1.0
    b[0] = 1.0
    linear = _solve4(a, b) > MIN_PIVOT
    low = np.full(nfield, np.inf)
    high = np.full(nfield, -np.inf)
    for k in range(nfield):
        out[k] = 0.0
    for j in neighbours:
        if not include[j]:
            continue
        d0, d1, d2, w = _offset_weight(x, j, points, q, hq, h, volume, dim)
        if w == 0.0:   # listed but out of reach (lists searched with a skin)
            continue
        if linear:
            weight = w * (b[0] + b[1] * d0 + b[2] * d1 + b[3] * d2)
        else:
            weight = w / wsum
        for k in range(nfield):
            out[k] += weight * fields[j, k]
            low[k] = min(low[k], fields[j, k])
            high[k] = max(high[k], fields[j, k])
    for k in range(nfield):
        out[k] = min(max(out[k], low[k]), high[k])


@njit(cache=True, parallel=True)
def mls_interpolate(offsets, neighbours, points, point_h, x, volume, h, dim, include,
                    fields, out):
    """``mls_fit`` at every point of ``points`` (m, 3) into ``out`` (m, k), the sources of
    point q being ``neighbours[offsets[q]:offsets[q + 1]]``."""
    for q in prange(points.shape[0]):
        mls_fit(neighbours[offsets[q]:offsets[q + 1]], points, q, point_h[q], x, volume, h,
                dim, include, fields, out[q])


def box_wall_ghosts(lo, hi, dx, layers, walls):
    """Ghost lattice for an axis-aligned box [lo, hi] whose faces listed in ``walls`` are
    solid.

    ``walls`` is a list of (axis, side) with side -1 for the low face and +1 for the high
    face.  Ghosts fill ``layers`` lattice rows beyond each solid face (and the corner
    regions between solid faces), at the same spacing as the fluid lattice whose first
    row sits dx/2 inside the box.  Returns (positions (n, d), mirror points (n, d), normal
    flip (n, d) with -1 on the axes the mirror crossed).
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    dim = lo.size
    axes = []
    for a in range(dim):
        n_in = int(round((hi[a] - lo[a]) / dx))
        k = np.arange(-layers, n_in + layers)
        axes.append(lo[a] + (k + 0.5) * dx)
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
    solid_lo = np.zeros(dim, dtype=bool)
    solid_hi = np.zeros(dim, dtype=bool)
    for axis, side in walls:
        (solid_lo if side < 0 else solid_hi)[axis] = True
    below = grid < lo
    above = grid > hi
    outside = below | above
    # keep points outside the box only across solid faces
    allowed = ~((below & ~solid_lo) | (above & ~solid_hi))
    keep = outside.any(axis=1) & allowed.all(axis=1)
    pos = grid[keep]
    mirror = pos.copy()
    flip = np.ones_like(pos)
    for a in range(dim):
        b = pos[:, a] < lo[a]
        mirror[b, a] = 2 * lo[a] - pos[b, a]
        flip[b, a] = -1
        t = pos[:, a] > hi[a]
        mirror[t, a] = 2 * hi[a] - pos[t, a]
        flip[t, a] = -1
    return pos, mirror, flip


# ----------------------------------------------------------------------------------------
# Walls that hold: shifting never carries the first fluid layer nearer than half a spacing
#
# The wall surface seen by a fluid particle is made of the reflection planes of the face
# ghosts in its neighbour list (a face ghost is mirrored across one plane; corner ghosts,
# mirrored across a corner point, carry no plane of their own).  Its distance to the wall
# is the least signed distance to those planes, which for the box's convex interior is the
# distance to the nearest face.  The first row of the fluid lattice sits half a spacing,
# r0 = h / (2 h/dx), from the wall (the particle's own cell of fluid ends at the wall).

# most distinct wall planes near one particle (a 3D box corner has three)
MAX_PLANES = 6


def wall_planes(position, mirror, flip, kind, wall_kind, src, img_sign, img_pos):
    """Reflection plane of every source row (particles, then images): whether the row is a
    face ghost (N,), a point on its plane (N, 3) and the plane's unit normal into the fluid
    (N, 3).  A ghost's plane lies halfway between it and its mirror point, normal to the
    segment; an image carries its source's plane, reflected or translated with it."""
    n, dim = position.shape
    faces = (kind == wall_kind) & ((flip < 0.0).sum(axis=1) == 1)
    centre = np.zeros((n, 3))
    normal = np.zeros((n, 3))
    gap = mirror[faces] - position[faces]
    centre[faces, :dim] = position[faces] + 0.5 * gap
    normal[faces, :dim] = gap / np.linalg.norm(gap, axis=1)[:, None]
    half_gap = np.zeros((n, 3))
    half_gap[faces, :dim] = 0.5 * gap
    sign = np.ones((src.size, 3))
    sign[:, :dim] = img_sign
    img_centre = np.zeros((src.size, 3))
    img_centre[:, :dim] = img_pos
    img_centre += half_gap[src] * sign
    return (np.concatenate([faces, faces[src]]), np.concatenate([centre, img_centre]),
            np.concatenate([normal, normal[src] * sign]))


@njit(cache=True)
def _near_planes(i, neighbours, x, is_face, centre, normal, reach, plane_normal,
                 plane_distance):
    """The distinct wall planes of the face ghosts in ``neighbours`` nearer to x_i than
    ``reach``: their normals and signed distances into ``plane_normal`` (MAX_PLANES, 3)
    and ``plane_distance`` (MAX_PLANES,); returns how many."""
    count = 0
    for j in neighbours:
        if not is_face[j]:
            continue
        d = ((x[i, 0] - centre[j, 0]) * normal[j, 0] + (x[i, 1] - centre[j, 1]) * normal[j, 1]
             + (x[i, 2] - centre[j, 2]) * normal[j, 2])
        if d >= reach:
            continue
        known = False
        for k in range(count):
            same = (plane_normal[k, 0] * normal[j, 0] + plane_normal[k, 1] * normal[j, 1]
                    + plane_normal[k, 2] * normal[j, 2])
            if same > 1.0 - 1e-9 and abs(plane_distance[k] - d) <= 1e-9 * reach:
                known = True
                break
        if known or count == MAX_PLANES:
            continue
        for a in range(3):
            plane_normal[count, a] = normal[j, a]
        plane_distance[count] = d
        count += 1
    return count


@njit(cache=True, parallel=True)
def limit_shift_at_walls(targets, offsets, neighbours, x, is_face, centre, normal,
                         half_spacing, shift):
    """Cut the shifting displacements ``shift`` (nt, d) of the targets, in place, so that
    no shift brings a particle nearer to a wall plane than r0 = ``half_spacing`` (nt,), nor
    nearer still if it is already: along each plane's normal n the component s.n is raised
    to at least min(0, r0 - d), d the particle's distance to the plane.  It is the
    free-surface rule of delta+ shifting (Sun et al. 2017, CMAME 315:25: no shift along the
    surface normal) applied at the wall on the wall's side only: shifting regularises the
    particles towards the lattice that the ghosts continue, whose first row is at r0, and a
    shift away from the wall is kept.  Without it, the tangential shift of a free-surface
    particle at a wall (its normal, from the indicator gradient, tilted towards the ghosts)
    carries it into the wall, where the ghosts' free-surface pressure does not push it
    back.  Positions only: mass, momentum and energy are untouched."""
    dim = shift.shape[1]
    for t in prange(targets.shape[0]):
        plane_normal = np.empty((MAX_PLANES, 3))
        plane_distance = np.empty(MAX_PLANES)
        r0 = half_spacing[t]
        # planes the shift (at most a fraction of a spacing) could bring within r0
        count = _near_planes(targets[t], neighbours[offsets[t]:offsets[t + 1]], x, is_face,
                             centre, normal, 2.0 * r0 + 1e-300, plane_normal, plane_distance)
        for k in range(count):
            along = 0.0
            for c in range(dim):
                along += shift[t, c] * plane_normal[k, c]
            least = min(0.0, r0 - plane_distance[k])
            if along < least:
                for c in range(dim):
                    shift[t, c] += (least - along) * plane_normal[k, c]
