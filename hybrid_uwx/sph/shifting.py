"""delta+ particle shifting (Sun, Colagrossi, Marrone & Zhang 2017, CMAME 315:25).

    dx_i = -CFL Ma (2 h_i)^2 sum_j [1 + R (W_ij / W(dx_i))^n] grad_i W_ij V_j

with R = 0.2, n = 4, Ma = U_max / c0 (the sum itself comes from the rates loop).  Which
particles move, and how, is one rule with three outcomes, decided per particle:

* SHIFT_NONE: isolated or splashed particles (free-surface indicator lambda < 0.4);
* SHIFT_TANGENTIAL: the component along a normal n_i is removed, dx <- (I - n n) dx:
  free-surface particles (0.4 <= lambda <= 0.75, n = <grad lambda>/|<grad lambda>|), and,
  in multiphase runs, water particles at a gas interface: those of the solver's
  ``interface_materials`` with a particle of another material in reach, n the direction of
  the colour gradient grad C_i = sum_j (C_j - C_i) grad_i W_ij V_j, C = 1 on the interface
  materials and 0 elsewhere (``interface_normals``; the paper's rule);
* SHIFT_FULL: everything else (interior fluid; gas particles in multiphase runs).

The displacement is capped at ``max_fraction`` of the local spacing (a Xu et al. 2009-style
limit; Sun 2017 gives none).
"""
import math

import numpy as np
from numba import njit, prange

from .kernels import kernel_and_gradient_factor

SHIFT_NONE = 0
SHIFT_TANGENTIAL = 1
SHIFT_FULL = 2

LAMBDA_SPLASH = 0.4
LAMBDA_SURFACE = 0.75


@njit(cache=True, parallel=True)
def classify(indicator, grad_indicator, interface, interface_normal, mode, normal):
    """Fill ``mode`` (nt,) and unit ``normal`` (nt, 3) from the free-surface indicator and
    its gradient; particles flagged in ``interface`` take the tangential rule with
    ``interface_normal`` (the multiphase case of the same rule)."""
    for t in prange(indicator.shape[0]):
        if interface[t]:
            mode[t] = SHIFT_TANGENTIAL
            for a in range(3):
                normal[t, a] = interface_normal[t, a]
            continue
        lam = indicator[t]
        if lam < LAMBDA_SPLASH:
            mode[t] = SHIFT_NONE
        elif lam <= LAMBDA_SURFACE:
            mode[t] = SHIFT_TANGENTIAL
            g = math.sqrt(grad_indicator[t, 0] ** 2 + grad_indicator[t, 1] ** 2
                          + grad_indicator[t, 2] ** 2)
            for a in range(3):
                normal[t, a] = grad_indicator[t, a] / g if g > 0.0 else 0.0
        else:
            mode[t] = SHIFT_FULL


@njit(cache=True, parallel=True)
def displacement(shift_sum, h, coefficient, mode, normal, spacing, max_fraction, out):
    """dx_i = -coefficient (2h_i)^2 shift_sum_i, projected by the mode and capped."""
    for t in prange(shift_sum.shape[0]):
        if mode[t] == SHIFT_NONE:
            out[t, 0] = 0.0
            out[t, 1] = 0.0
            out[t, 2] = 0.0
            continue
        k = -coefficient * 4.0 * h[t] * h[t]
        d0 = k * shift_sum[t, 0]
        d1 = k * shift_sum[t, 1]
        d2 = k * shift_sum[t, 2]
        if mode[t] == SHIFT_TANGENTIAL:
            dn = d0 * normal[t, 0] + d1 * normal[t, 1] + d2 * normal[t, 2]
            d0 -= dn * normal[t, 0]
            d1 -= dn * normal[t, 1]
            d2 -= dn * normal[t, 2]
        size = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        cap = max_fraction * spacing[t]
        if size > cap:
            f = cap / size
            d0 *= f
            d1 *= f
            d2 *= f
        out[t, 0] = d0
        out[t, 1] = d1
        out[t, 2] = d2


@njit(cache=True, parallel=True)
def interface_normals(targets, offsets, neighbours, x, volume, h, colour, dim, flag, normal):
    """For each target t (particle ``targets[t]``, list ``neighbours[offsets[t]:offsets[t +
    1]]`` into the source arrays x (N, 3), volume, h, colour (N,) bool): ``flag[t]`` where
    the target has C = 1 and a source with C = 0 in reach, and ``normal[t]`` the unit
    colour gradient -sum_{C_j = 0} grad_i W_ij V_j / |...| there (module docstring)."""
    for t in prange(targets.shape[0]):
        i = targets[t]
        flag[t] = False
        if not colour[i]:
            continue
        g0 = g1 = g2 = 0.0
        for s in range(offsets[t], offsets[t + 1]):
            j = neighbours[s]
            if colour[j]:
                continue
            d0 = x[i, 0] - x[j, 0]
            d1 = x[i, 1] - x[j, 1]
            d2 = x[i, 2] - x[j, 2]
            r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            if r == 0.0:
                continue
            w, f = kernel_and_gradient_factor(r, 2.0 / (h[i] + h[j]), dim)
            if f == 0.0:
                continue
            k = -f * volume[j]
            g0 += k * d0
            g1 += k * d1
            g2 += k * d2
        size = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
        if size > 0.0:
            flag[t] = True
            normal[t, 0] = g0 / size
            normal[t, 1] = g1 / size
            normal[t, 2] = g2 / size
