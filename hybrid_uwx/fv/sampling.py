"""Sampling FV fields at arbitrary 3D points: the multilinear interpolation of the
structured FV solver and the assembly of the samples (the coordinate convention is
``core.coordinates``, shared by every solver)."""
import numpy as np
from numba import njit

from hybrid_uwx.eos.core import pressure_and_sound_speed

from hybrid_uwx.core.coordinates import (SCALARS, as_points, cartesian_velocity,  # noqa: F401
                                          check_names, solver_coordinates)
# columns of the per-point sample arrays of the compiled kernels
DENSITY, U0, U1, U2, ENERGY, PRESSURE, SOUND_SPEED = range(7)
N_COLUMNS = 7
_COLUMN = {"density": DENSITY, "internal_energy": ENERGY, "pressure": PRESSURE,
           "sound_speed": SOUND_SPEED}


def assemble(points, geometry, names, samples, material):
    """{name: array} from the (m, N_COLUMNS) kernel samples (columns U0..U2 in the solver's
    axes); material is the int64 material index per point."""
    out = {}
    for name in names:
        if name == "velocity":
            out[name] = cartesian_velocity(points, geometry, samples[:, U0:U2 + 1])
        elif name == "material":
            out[name] = material
        else:
            out[name] = samples[:, _COLUMN[name]].copy()
    return out


@njit(cache=True, inline="always", error_model="numpy")
def _bracket(grid, x):
    """(i, t): x, clamped to [grid[0], grid[-1]], lies between grid[i] and grid[i + 1] at
    the fraction t; (0, 0.0) on a single-cell axis."""
    n = grid.shape[0]
    if n < 2:
        return 0, 0.0
    x = min(max(x, grid[0]), grid[n - 1])
    i = min(max(np.searchsorted(grid, x) - 1, 0), n - 2)
    return i, (x - grid[i]) / (grid[i + 1] - grid[i])


@njit(cache=True, inline="always", error_model="numpy")
def _lerp(a, b, t):
    """a + t (b - a), written from the nearer end so that t = 0 gives a, t = 1 gives b and
    a = b gives a, each exactly."""
    if t <= 0.5:
        return a + t * (b - a)
    return b - (1.0 - t) * (b - a)


@njit(cache=True, error_model="numpy")
def structured_samples(U, ndim, lo, grid0, grid1, grid2, coords, kind, params, out):
    """out[g] = (rho, u_0, u_1, u_2, e, p, c) at mesh coordinates coords[g], each
    multilinear in the values of the 2^ndim cells whose centres bracket the point; the
    point is clamped to the first and last interior centres of every axis.

    U is the conservative state with ghosts (nvar, N0, N1, N2), lo the first interior
    index per axis, grid_d the interior cell centres of axis d.  Cell values are those of
    ``FVSolver.primitive_fields``: u = m / rho, e = E / rho - |u|^2 / 2, p and c of the EOS
    (kind, params) at (rho, e); u_d is 0 beyond ndim.  The interpolation is nested linear
    (``_lerp``) along axis 0, then 1, then 2, so a uniform field and the value at a cell
    centre come back exactly."""
    ie = ndim + 1
    n_corners = 1 << ndim
    m = coords.shape[0]
    low = np.empty((m, 3), dtype=np.int64)
    frac = np.empty((m, 3))
    key = np.empty(m, dtype=np.int64)
    for g in range(m):
        for d, grid in enumerate((grid0, grid1, grid2)):
            low[g, d], frac[g, d] = _bracket(grid, coords[g, d])
        key[g] = (low[g, 0] * grid1.shape[0] + low[g, 1]) * grid2.shape[0] + low[g, 2]
    # visit the points in cell order: neighbouring points then read neighbouring cells
    # (2 to 3 times faster on 1e6 cells than the points' own order, measured)
    order = np.argsort(key)
    corner = np.zeros((8, N_COLUMNS))
    for g in order:
        a0, a1, a2 = low[g, 0], low[g, 1], low[g, 2]
        b0 = min(a0 + 1, grid0.shape[0] - 1)
        b1 = min(a1 + 1, grid1.shape[0] - 1)
        b2 = min(a2 + 1, grid2.shape[0] - 1)
        t0, t1, t2 = frac[g, 0], frac[g, 1], frac[g, 2]
        for c in range(n_corners):
            i = lo[0] + (b0 if c & 1 else a0)
            j = lo[1] + (b1 if c & 2 else a1)
            k = lo[2] + (b2 if c & 4 else a2)
            rho = U[0, i, j, k]
            kin = 0.0
            for d in range(ndim):
                u = U[1 + d, i, j, k] / rho
                corner[c, U0 + d] = u
                kin += u * u
            e = U[ie, i, j, k] / rho - 0.5 * kin
            p, sound = pressure_and_sound_speed(kind, params, rho, e)
            corner[c, DENSITY] = rho
            corner[c, ENERGY] = e
            corner[c, PRESSURE] = p
            corner[c, SOUND_SPEED] = sound
        # fold the corners pairwise along each axis: corner c takes c + 2^d
        step = 1
        for d in range(ndim):
            t = t0 if d == 0 else (t1 if d == 1 else t2)
            for c in range(0, n_corners, 2 * step):
                for v in range(N_COLUMNS):
                    corner[c, v] = _lerp(corner[c, v], corner[c + step, v], t)
            step *= 2
        for v in range(N_COLUMNS):
            out[g, v] = corner[0, v]


def holding_cells(edges, coords):
    """Index of the cell of an edge array that holds each coordinate (the last cell for a
    coordinate on the last edge), and whether the coordinate lies within [edges[0], edges[-1]]."""
    index = np.clip(np.searchsorted(edges, coords, side="right") - 1, 0, len(edges) - 2)
    return index, (coords >= edges[0]) & (coords <= edges[-1])
