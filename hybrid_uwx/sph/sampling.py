"""Sampling SPH fields at arbitrary points (``SPHSolver.sample``, ``SPHSolver.owns``).

The values at a point are the linear moving-least-squares fit of the particles within
reach (``walls.mls_interpolate``: first-order consistent, so a linear field is reproduced
exactly where the fit is well conditioned; Shepard weights where the support is cut, so a
uniform field is reproduced exactly up to the edge of the particles), with the neighbours
found by the cell-list search.  Mirror and periodic images take part, so a point on a
symmetry plane sees a full support.  The material at a point is that of the nearest
particle.  A point is owned where the particles cover it: the kernel sum of their volumes
there, sum_j W(x - x_j, h) V_j, is at least ``COVERAGE`` (1 inside the fluid, about 1/2 on
a free surface).

Coordinates (``core.coordinates``): points are 3D Cartesian (m, 3).  A Cartesian run of
dimension d reads their first d components; an axisymmetric (r, z) run reads
r = hypot(x, z), z = y (the y axis is the symmetry axis; a point (r, z, 0) maps to itself)
and returns the velocity rotated into x, y, z: (u_r x / r, u_z, u_r z / r), with no radial
part on the axis.
"""
import math

import numpy as np

from numba import njit, prange

from .kernels import kernel_value
from .neighbours import _visit, bin_particles, bounding_box, search_arrays
from .walls import mls_fit

# kernel sum of the particle volumes at a point above which the particles own it
COVERAGE = 0.5


@njit(cache=True, parallel=True)
def _fit_at_points(points, point_h, x, h, volume, fields, include, lo, cell_size, shape,
                   cell_start, order, reach, cap, dim, values, coverage, nearest):
    """Per point: its sources by the cell list (``neighbours._visit``, the pair criterion
    |x_q - x_j| < h_q + h_j), then the MLS fit of ``fields`` (``walls.mls_fit``) into
    ``values``, the kernel sum of the volumes into ``coverage`` and the nearest source into
    ``nearest``; no neighbour lists are stored."""
    h_max = h.max()
    for q in prange(points.shape[0]):
        found = np.empty(cap, dtype=np.int64)
        count = _visit(q, points, point_h, x, h, lo, cell_size, shape, cell_start, order,
                       found, 0, cap, reach, h_max)
        if count > cap:
            found = np.empty(count, dtype=np.int64)
            _visit(q, points, point_h, x, h, lo, cell_size, shape, cell_start, order, found,
                   0, count, reach, h_max)
        sources = found[:count]
        if fields.shape[1]:
            mls_fit(sources, points, q, point_h[q], x, volume, h, dim, include, fields,
                    values[q])
        total = 0.0
        best = -1
        best_r = math.inf
        for j in sources:
            d0 = points[q, 0] - x[j, 0]
            d1 = points[q, 1] - x[j, 1]
            d2 = points[q, 2] - x[j, 2]
            r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            total += kernel_value(r, 0.5 * (point_h[q] + h[j]), dim) * volume[j]
            if r < best_r:
                best_r = r
                best = j
        coverage[q] = total
        nearest[q] = best


def fit_at_points(points, point_h, x, h, volume, fields, dim):
    """MLS values (m, k) of ``fields`` (N, k) at ``points`` (m, 3) with smoothing lengths
    ``point_h`` from the sources ``x`` (N, 3), ``h``, ``volume``; the kernel sum of the
    volumes (m,) and the nearest source (m,), -1 where none is in reach."""
    m = points.shape[0]
    values = np.full((m, fields.shape[1]), np.nan)
    coverage = np.zeros(m)
    nearest = np.full(m, -1, dtype=np.int64)
    if m == 0 or x.shape[0] == 0:
        return values, coverage, nearest
    points, point_h, x, h = search_arrays(points, point_h, x, h)
    # cells of half the largest support, two deep (as ``neighbours.find_neighbours``)
    reach = 2
    cell_size = float(point_h.max() + h.max()) / reach
    lo, hi = bounding_box(x)
    lo -= 1e-12
    cell_start, order, shape = bin_particles(x, lo, hi, cell_size)
    _fit_at_points(points, point_h, x, h, np.ascontiguousarray(volume, dtype=np.float64),
                   np.ascontiguousarray(fields, dtype=np.float64),
                   np.ones(x.shape[0], dtype=np.bool_), lo, cell_size, shape, cell_start,
                   order, reach, 256, dim, values, coverage, nearest)
    return values, coverage, nearest
