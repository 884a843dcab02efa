"""Pointwise kernels shared by the FV loops of ``fast_sweep.py``, ``boundary.py`` and
``unstructured.py``: the primitive state of a cell, the thermodynamic state of a reconstructed
face state with its admissibility, the MUSCL slope limiter, and the index of a cell on a grid
line.

The structured sweeps reconstruct the primitive state of each cell with a limited slope from
its backward and forward differences (van Leer 1979); the limiter codes are also
``FVSolver``'s ``limiter`` argument.
"""
import numpy as np
from numba import njit

from .eos_bridge import pressure_sound_speed

FIRST_ORDER, MINMOD, VAN_LEER, MC, WENO5 = 0, 1, 2, 3, 4
LIMITERS = {"first_order": FIRST_ORDER, "minmod": MINMOD, "vanleer": VAN_LEER, "mc": MC,
            "weno5": WENO5}


@njit(cache=True, inline="always", error_model="numpy")
def limited_slope(dm, dp, limiter):
    """Limited cell slope from the backward and forward differences (Sweby 1984; Toro ch. 13):
    minmod(dm, dp); van Leer 2 dm dp/(dm + dp) for dm dp > 0; MC minmod(2dm, 2dp, (dm+dp)/2)."""
    if limiter == FIRST_ORDER or dm * dp <= 0.0:
        return 0.0
    if limiter == MINMOD:
        return dm if abs(dm) < abs(dp) else dp
    if limiter == VAN_LEER:
        return 2.0 * dm * dp / (dm + dp)
    a = 0.5 * (dm + dp)
    b = 2.0 * dm
    c = 2.0 * dp
    m = min(abs(a), abs(b), abs(c))
    return m if a > 0.0 else -m


@njit(cache=True, inline="always", error_model="numpy")
def primitive_state(rho, mx, my, mz, energy):
    """(u_x, u_y, u_z, rho e) of a cell from its conservative state (rho, rho u, E):
    u = m / rho, rho e = E - rho |u|^2 / 2 (zero momentum components give zero velocity)."""
    ux = mx / rho
    uy = my / rho
    uz = mz / rho
    return ux, uy, uz, energy - 0.5 * rho * (ux * ux + uy * uy + uz * uz)


@njit(cache=True, inline="always", error_model="numpy")
def face_state(kind, params, rho, ux, uy, uz, rhoe):
    """(p, c, E) of a reconstructed state (rho, u, rho e), E = rho e + rho |u|^2 / 2.

    c = -1 flags a state the Riemann solver must not see: rho <= 0, or c or p not finite,
    or c <= 0 (no real sound speed); the caller then falls back to the cell average."""
    if not (rho > 0.0):
        return 0.0, -1.0, 0.0
    p, c = pressure_sound_speed(kind, params, rho, rhoe)
    if not (c > 0.0 and c < np.inf) or not np.isfinite(p):
        return p, -1.0, 0.0
    return p, c, rhoe + 0.5 * rho * (ux * ux + uy * uy + uz * uz)


@njit(cache=True, inline="always")
def cell_index(axis, g, a, b):
    """(i, j, k) of the cell with index g on ``axis`` and (a, b) on the other two axes in
    increasing order (the grid line (a, b) along ``axis``)."""
    if axis == 0:
        return g, a, b
    if axis == 1:
        return a, g, b
    return a, b, g
