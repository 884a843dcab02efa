"""Non-reflecting far field: an absorbing sponge layer that relaxes the fluid to ambient.

Inside a layer of width W along the absorbing outer boundary, each fluid particle is
relaxed towards the ambient state of its material (docs/theory.md; the "damping zone"
of Israeli & Orszag 1981, JCP 41:115, in the form used for SPH wave tanks, e.g. Altomare
et al. 2017, Coast. Eng. 127:37):

    drho/dt += -sigma(d) (rho - rho_amb),  du/dt += -sigma(d) u,  de/dt += -sigma(d) (e - e_amb),
    sigma(d) = sigma_max ((W - d)/W)^2 for 0 <= d < W, else 0,   sigma_max = S c0 / W,

with c0 the reference sound speed of the particle's material,

where d is the distance of the particle to the nearest absorbing boundary and S the
dimensionless strength.  The quadratic ramp keeps the impedance change per kernel
support small (little reflection from the layer itself); a wave crossing the layer and
back is damped by about exp(-2 S/3) (S = 10: 1e-3).  The layer takes energy out of the
flow, so the total energy is conserved only until the shock reaches it.

The outer boundary is either the faces of the box [lo, hi] flagged in ``absorb_lo`` /
``absorb_hi`` (faces with mirror planes are not absorbing), or, when ``outer_radius`` > 0,
the sphere of that radius about ``centre``.
"""
import math

import numpy as np
from numba import njit, prange


@njit(cache=True)
def boundary_distance(x, lo, hi, absorb_lo, absorb_hi, centre, outer_radius, dim):
    """Distance [m] from point x to the nearest absorbing boundary (1e300 if none)."""
    if outer_radius > 0.0:
        r2 = 0.0
        for a in range(dim):
            d = x[a] - centre[a]
            r2 += d * d
        return outer_radius - math.sqrt(r2)
    best = 1.0e300
    for a in range(dim):
        if absorb_lo[a]:
            best = min(best, x[a] - lo[a])
        if absorb_hi[a]:
            best = min(best, hi[a] - x[a])
    return best


@njit(cache=True, parallel=True)
def sponge_rates(targets, x, v, rho, e, material, ambient_density, ambient_energy, lo, hi,
                 absorb_lo, absorb_hi, centre, outer_radius, width, rate_max, dim,
                 drho, dv, de):
    """Add the relaxation terms of the module docstring to the rates of the targets
    (drho (nt,), dv (nt, 3), de (nt,)), in place; ``rate_max`` (n_materials,) is
    sigma_max of each material."""
    for t in prange(targets.shape[0]):
        i = targets[t]
        d = boundary_distance(x[i], lo, hi, absorb_lo, absorb_hi, centre, outer_radius, dim)
        if d >= width:
            continue
        depth = min((width - d) / width, 1.0)
        m = material[i]
        sigma = rate_max[m] * depth * depth
        drho[t] -= sigma * (rho[i] - ambient_density[m])
        de[t] -= sigma * (e[i] - ambient_energy[m])
        for a in range(dim):
            dv[t, a] -= sigma * v[i, a]


def sponge_coefficient(distance, width, rate_max):
    """sigma(d) [1/s] of the module docstring for an array of distances (for plots/tests)."""
    depth = np.clip((width - np.asarray(distance, float)) / width, 0.0, 1.0)
    return rate_max * depth * depth
