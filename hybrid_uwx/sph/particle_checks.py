"""Per-particle checks of a step that are not pair sums: the time-step bound, the test
that the kept pair lists still hold every pair in reach, and the soundness check of a
state.

Each is one pass over structure-of-arrays data in numba, in place of chains of numpy
expressions that allocate a temporary per operation (on a 70 000-ring axisymmetric run those
chains cost as much as the pair loops).  They compute exactly what the numpy expressions
they replace computed, in the same floating-point order.  ``within_skin`` replaced a
global bound (twice the largest displacement plus growth under the skin of the smallest
support), which refused the kept lists in the first microseconds of a shock run, where the
fastest particles are the products with the largest h; taking the lists again changes only
the summation order of the pair sums (round-off).
"""
import math

import numpy as np
from numba import njit, prange


@njit(cache=True)
def step_bound(fluid, h, c, velocity, max_mu, dv, alpha, beta):
    """(min_i h_i / (c_i + |u_i| + 0.6 (alpha c_i + beta mu_i)), max_i |a_i|) over the
    fluid particles (Monaghan 1992; 2005): the acoustic-viscous bound (times the Courant
    number) and the largest acceleration for the force bound.  ``fluid`` indexes h, c and
    velocity; max_mu and dv are in fluid order."""
    dim = velocity.shape[1]
    bound = np.inf
    largest = 0.0
    for k in range(fluid.shape[0]):
        i = fluid[k]
        speed2 = 0.0
        for a in range(dim):
            speed2 += velocity[i, a] * velocity[i, a]
        ck = c[i]
        value = h[i] / (ck + math.sqrt(speed2) + 0.6 * (alpha * ck + beta * max_mu[k]))
        if value < bound:
            bound = value
        acc2 = 0.0
        for a in range(dv.shape[1]):
            acc2 += dv[k, a] * dv[k, a]
        acc = math.sqrt(acc2)
        if acc > largest:
            largest = acc
    return bound, largest


@njit(cache=True)
def within_skin(x, x0, h, h0, skin):
    """True when every particle has moved, plus grown its h, by no more than the skin of
    its own support: |x_i - x0_i| + (h_i - h0_i) <= s_i h0_i for all i (``skin`` (n,)).

    Then lists searched at (x0, h0) with every h widened by its own (1 + s_i) still hold
    every pair now in reach: a pair left out had |x0_i - x0_j| >= (1 + s_i) h0_i +
    (1 + s_j) h0_j, so now |x_i - x_j| >= that - |dx_i| - |dx_j| >= h_i + h_j, where the
    kernel is zero.  Images move and grow with their sources, so the same holds for them
    (and for the particles an image set built at x0 leaves out, which were farther than a
    widened support from the mirror)."""
    for i in range(x.shape[0]):
        d2 = 0.0
        for a in range(x.shape[1]):
            q = x[i, a] - x0[i, a]
            d2 += q * q
        if math.sqrt(d2) + (h[i] - h0[i]) > skin[i] * h0[i]:
            return False
    return True


@njit(cache=True, parallel=True)
def is_sound(is_fluid, position, velocity, density, energy, pressure, mass, h, lo, hi,
             margin, min_pressure):
    """True when no particle has a non-finite field, density <= 0 or pressure below
    ``min_pressure``, and no fluid particle lies more than ``margin`` outside [lo, hi]:
    the state passes every check of ``SPHSolver.health`` and of the driver's field scan
    (which then only run, to name the culprit, when this is False)."""
    n = position.shape[0]
    dim = position.shape[1]
    bad = 0
    for i in prange(n):
        ok = (math.isfinite(density[i]) and math.isfinite(energy[i])
              and math.isfinite(pressure[i]) and math.isfinite(mass[i])
              and math.isfinite(h[i]) and density[i] > 0.0 and pressure[i] >= min_pressure)
        for a in range(dim):
            x = position[i, a]
            if not (math.isfinite(x) and math.isfinite(velocity[i, a])):
                ok = False
            elif is_fluid[i] and (x < lo[a] - margin or x > hi[a] + margin):
                ok = False
        if not ok:
            bad += 1
    return bad == 0
