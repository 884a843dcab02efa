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

from numba import njit, prange

from .kernels import kernel_value

# kernel sum of the particle volumes at a point above which the particles own it
COVERAGE = 0.5


@njit(cache=True, parallel=True)
def coverage_and_nearest(offsets, neighbours, points, point_h, x, volume, h, dim, include,
                         coverage, nearest):
    """Per point: sum_j W(|x_q - x_j|, (h_q + h_j)/2) V_j over the included sources, and
    the index of the nearest included source in reach (-1 if none)."""
    for q in prange(points.shape[0]):
        total = 0.0
        best = -1
        best_r = math.inf
        for s in range(offsets[q], offsets[q + 1]):
            j = neighbours[s]
            if not include[j]:
                continue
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
