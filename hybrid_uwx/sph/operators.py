"""Kernel-gradient correction and corrected operators (numba pair loops).

Renormalisation (Bonet & Lok 1999; Randles & Libersky 1996), written as in docs/theory.md:

    M_i = sum_j V_j grad_i W_ij (x) (x_j - x_i),   L_i = M_i^{-1}
    <grad f>_i = sum_j (f_j - f_i) L_i grad_i W_ij V_j      (exact for linear f)

Positions and vectors are stored with three components; unused dimensions are zero and
M's unused diagonal entries are set to one, so one code serves 1D, 2D and 3D.
``renormalised_gradients`` sums each target's own list; ``renormalised_gradients_pairs``
gives the same sums visiting each pair of targets once (the solver's;
``tests/test_pair_once.py`` checks the two against each other); both sum the pair terms of
``pair_terms``.
The free-surface indicator lambda_i is the smallest eigenvalue of the symmetric part of M_i
(Marrone et al. 2010): about 1 inside the fluid, about 0.5 on a free surface.
"""
import math

import numpy as np
from numba import njit, prange

from .pair_terms import (NO_RENORMALISATION, RENORMALISATION_COLUMNS,
                         add_renormalisation_to_row, add_scaled_renormalisation, dot, matrix9,
                         minus, pair_geometry, pair_kernel, renormalisation_of_row,
                         renormalisation_pair, renormalisation_particle, row3, times)

# L falls back to the identity where the smallest eigenvalue of sym(M) is below this:
# particles whose neighbours do not span the space (a splash, a single-row film, a pair).
# A truncated support alone (free surface about 0.5, a corner about 0.2) keeps L.
MIN_EIGENVALUE_RENORMALISATION = 0.1


@njit(cache=True, inline="always")
def inverse3_entries(m00, m01, m02, m10, m11, m12, m20, m21, m22, out):
    """Inverse of [[m00, m01, m02], [m10, ...], ...] into out by cofactors; returns det."""
    c00 = m11 * m22 - m12 * m21
    c01 = m12 * m20 - m10 * m22
    c02 = m10 * m21 - m11 * m20
    det = m00 * c00 + m01 * c01 + m02 * c02
    if det == 0.0:
        return det
    inv = 1.0 / det
    out[0, 0] = c00 * inv
    out[1, 0] = c01 * inv
    out[2, 0] = c02 * inv
    out[0, 1] = (m02 * m21 - m01 * m22) * inv
    out[1, 1] = (m00 * m22 - m02 * m20) * inv
    out[2, 1] = (m01 * m20 - m00 * m21) * inv
    out[0, 2] = (m01 * m12 - m02 * m11) * inv
    out[1, 2] = (m02 * m10 - m00 * m12) * inv
    out[2, 2] = (m00 * m11 - m01 * m10) * inv
    return det


@njit(cache=True)
def inverse3(m, out):
    """Inverse of the 3x3 matrix m into out; returns det(m)."""
    return inverse3_entries(m[0, 0], m[0, 1], m[0, 2], m[1, 0], m[1, 1], m[1, 2],
                            m[2, 0], m[2, 1], m[2, 2], out)


@njit(cache=True)
def min_eigenvalue_sym3(a00, a11, a22, a01, a02, a12):
    """Smallest eigenvalue of a symmetric 3x3 matrix (Smith 1961, trigonometric form)."""
    p1 = a01 * a01 + a02 * a02 + a12 * a12
    if p1 < 1e-30:
        return min(a00, min(a11, a22))
    q = (a00 + a11 + a22) / 3.0
    p2 = (a00 - q) ** 2 + (a11 - q) ** 2 + (a22 - q) ** 2 + 2.0 * p1
    p = math.sqrt(p2 / 6.0)
    b00 = (a00 - q) / p
    b11 = (a11 - q) / p
    b22 = (a22 - q) / p
    b01 = a01 / p
    b02 = a02 / p
    b12 = a12 / p
    r = 0.5 * (b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02)
               + b02 * (b01 * b12 - b11 * b02))
    r = min(max(r, -1.0), 1.0)
    phi = math.acos(r) / 3.0
    return q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)


@njit(cache=True, inline="always")
def pair_gradient(x, i, j, h, volume, dim):
    """(x_i - x_j) components and V_j (dW/dr)/r at h_ij = (h_i + h_j)/2; the factor is
    zero for i = j, so grad_i W_ij V_j = factor * (x_i - x_j) for every pair."""
    dx = minus(row3(x, i), row3(x, j))
    return dx[0], dx[1], dx[2], pair_kernel(dx, h[i], h[j], dim)[3] * volume[j]


@njit(cache=True, parallel=True)
def renormalised_gradients(targets, offsets, neighbours, x, volume, h, dim, material,
                           field_a, field_b, want_b, correction, indicator, grad_a, grad_b,
                           vector, want_div, divergence):
    """One pair pass giving, for each target i: L_i into ``correction`` (nt, 3, 3), the
    free-surface indicator lambda_i into ``indicator`` (nt,), and the corrected gradients
    <grad f>_i = L_i sum_j (f_j - f_i) grad_i W_ij V_j of ``field_a`` (over neighbours of
    i's own material only, as the delta-SPH density gradient needs) into ``grad_a`` and,
    when ``want_b``, of ``field_b`` (all neighbours) into ``grad_b`` (nt, 3); when
    ``want_div``, the corrected divergence of ``vector`` (N, 3) over all neighbours,
    sum_j (u_j - u_i) . L_i grad_i W_ij V_j (``corrected_divergence``), into
    ``divergence`` (nt,).

    L_i multiplies the finished sums, so the matrix and the gradient sums share the pass
    (the divergence as the contraction of L_i with sum_j (u_j - u_i) (x) grad_i W_ij V_j).
    Each target sums its own list; the pair terms are those of ``pair_terms``, as in
    ``renormalised_gradients_pairs``.
    """
    for t in prange(targets.shape[0]):
        _target_renormalisation(t, targets, offsets, neighbours, x, volume, h, dim, material,
                                field_a, field_b, want_b, correction, indicator, grad_a,
                                grad_b, vector, want_div, divergence)


# The loop bodies are plain (not parallel) functions called from the parallel loops (the
# terms inline into them, out of sight of the parallel passes' array analysis, which takes
# tuples for array shapes); they allocate nothing and run without the runtime's reference
# counting (``equations``)
@njit(cache=True, fastmath={"contract", "arcp"}, _nrt=False)
def _target_renormalisation(t, targets, offsets, neighbours, x, volume, h, dim, material,
                            field_a, field_b, want_b, correction, indicator, grad_a, grad_b,
                            vector, want_div, divergence):
    """Target t's sums from its own list, finished."""
    own = renormalisation_particle(x, h, material, field_a, field_b, vector, targets[t])
    sums = NO_RENORMALISATION
    for s in range(offsets[t], offsets[t + 1]):
        j = neighbours[s]
        dx, _, _, _, f = pair_geometry(own.x, own.h, x, h, j, dim)
        if f != 0.0:
            terms = renormalisation_pair(own, dx, f, material, field_a, field_b, vector, j,
                                         want_b, want_div)
            sums = add_scaled_renormalisation(sums, volume[j], terms, want_b, want_div)
    finish_renormalisation(t, sums, dim, correction, indicator, grad_a, grad_b, want_div,
                           divergence)


@njit(cache=True, inline="always")
def finish_renormalisation(t, sums, dim, correction, indicator, grad_a, grad_b, want_div,
                           divergence):
    """From target t's ``pair_terms.RenormalisationSums`` (M by its diagonal and upper
    entries; the two gradient sums; the velocity-gradient sum U by rows) to lambda_t (of
    M, symmetric), L_t = M^-1, the corrected gradients and the divergence."""
    m00, m11, m22 = sums.m_diagonal
    m01, m02, m12 = sums.m_upper
    if dim < 3:
        m22 = 1.0
    if dim < 2:
        m11 = 1.0
    indicator[t] = min_eigenvalue_sym3(m00, m11, m22, m01, m02, m12)
    l = correction[t]
    det = inverse3_entries(m00, m01, m02, m01, m11, m12, m02, m12, m22, l)
    if det <= 0.0 or indicator[t] < MIN_EIGENVALUE_RENORMALISATION:
        for a in range(3):
            for b in range(3):
                l[a, b] = 1.0 if a == b else 0.0
    l9 = matrix9(correction, t)
    ga = times(l9, sums.grad_a)
    gb = times(l9, sums.grad_b)
    for a in range(3):
        grad_a[t, a] = ga[a]
        grad_b[t, a] = gb[a]
    if want_div:
        # sum_ab (u_j - u_i)_a L_ab grad_b = sum_ab L_ab U_ab
        divergence[t] = (dot(row3(l, 0), sums.u0) + dot(row3(l, 1), sums.u1)
                         + dot(row3(l, 2), sums.u2))


@njit(cache=True, parallel=True)
def renormalised_gradients_pairs(targets, target_of, starts, offsets, neighbours, x, volume, h,
                                 dim, material, field_a, field_b, want_b, correction,
                                 indicator, grad_a, grad_b, vector, want_div, divergence):
    """``renormalised_gradients`` (same arguments and outputs, plus ``target_of`` and the
    chunks ``starts`` of ``neighbours.pair_chunks``) with each pair of targets visited
    once, from the smaller target index.  Every sum is of a pair quantity that is the same
    seen from either particle (``pair_terms.renormalisation_pair``), times the other
    particle's volume.  The even chunks run in parallel, then the odd ones
    (``equations.fluid_rates_pairs`` explains why that has no races and sums in the same
    order on any thread count)."""
    nchunk = starts.shape[0] - 1
    acc = np.zeros((targets.shape[0], RENORMALISATION_COLUMNS))
    for phase in range(2):
        for kk in prange((nchunk - phase + 1) // 2):
            _chunk_renormalisation(2 * kk + phase, starts, targets, target_of, offsets,
                                   neighbours, x, volume, h, dim, material, field_a, field_b,
                                   want_b, vector, want_div, acc)
    for k in prange(nchunk):
        _finish_chunk(k, starts, acc, dim, correction, indicator, grad_a, grad_b, want_div,
                      divergence)


@njit(cache=True, fastmath={"contract", "arcp"}, _nrt=False)
def _chunk_renormalisation(k, starts, targets, target_of, offsets, neighbours, x, volume, h,
                           dim, material, field_a, field_b, want_b, vector, want_div, acc):
    """The pairs of chunk k, each from its smaller target index, into the rows ``acc``."""
    for t in range(starts[k], starts[k + 1]):
        i = targets[t]
        own = renormalisation_particle(x, h, material, field_a, field_b, vector, i)
        volume_i = volume[i]
        sums = NO_RENORMALISATION
        for s in range(offsets[t], offsets[t + 1]):
            j = neighbours[s]
            tj = target_of[j]
            if tj >= 0 and tj <= t:
                continue        # visited from tj (or the particle itself)
            dx, _, _, _, f = pair_geometry(own.x, own.h, x, h, j, dim)
            if f == 0.0:
                continue
            terms = renormalisation_pair(own, dx, f, material, field_a, field_b, vector, j,
                                         want_b, want_div)
            sums = add_scaled_renormalisation(sums, volume[j], terms, want_b, want_div)
            if tj >= 0:
                add_renormalisation_to_row(acc, tj, volume_i, terms, want_b, want_div)
        add_renormalisation_to_row(acc, t, 1.0, sums, want_b, want_div)


@njit(cache=True, _nrt=False)
def _finish_chunk(k, starts, acc, dim, correction, indicator, grad_a, grad_b, want_div,
                  divergence):
    for t in range(starts[k], starts[k + 1]):
        finish_renormalisation(t, renormalisation_of_row(acc, t), dim, correction, indicator,
                               grad_a, grad_b, want_div, divergence)


@njit(cache=True, parallel=True)
def corrected_divergence(targets, offsets, neighbours, x, volume, h, dim, correction, vector,
                         divergence):
    """<div u>_i = sum_j (u_j - u_i) . L_i grad_i W_ij V_j into ``divergence`` (nt,)."""
    for t in prange(targets.shape[0]):
        i = targets[t]
        l = correction[t]
        acc = 0.0
        for s in range(offsets[t], offsets[t + 1]):
            j = neighbours[s]
            dx0, dx1, dx2, f = pair_gradient(x, i, j, h, volume, dim)
            if f == 0.0:
                continue
            g0 = f * (l[0, 0] * dx0 + l[0, 1] * dx1 + l[0, 2] * dx2)
            g1 = f * (l[1, 0] * dx0 + l[1, 1] * dx1 + l[1, 2] * dx2)
            g2 = f * (l[2, 0] * dx0 + l[2, 1] * dx1 + l[2, 2] * dx2)
            acc += ((vector[j, 0] - vector[i, 0]) * g0 + (vector[j, 1] - vector[i, 1]) * g1
                    + (vector[j, 2] - vector[i, 2]) * g2)
        divergence[t] = acc


@njit(cache=True, parallel=True)
def own_phase_corrections(targets, offsets, neighbours, x, volume, h, dim, material, density,
                          light, correction, grad_rho):
    """Two-phase runs: for each target not of material ``light`` that has a neighbour of
    another material (the dense phase at the interface), L_t renormalised over the
    neighbours of its own material only, M_t = sum_j V_j (x_j - x_i) (x) grad_i W_ij
    (j of i's material), into ``correction``, and its <grad rho>^L, which is over those
    neighbours already, recomputed with it into ``grad_rho`` (nt, 3).  Where M_t is
    singular or its smallest eigenvalue is below MIN_EIGENVALUE_RENORMALISATION (a
    particle with too few neighbours of its own phase), L_t stays the renormalisation over
    all neighbours.  Targets elsewhere keep both."""
    for t in prange(targets.shape[0]):
        _own_phase_correction(t, targets, offsets, neighbours, x, volume, h, dim, material,
                              density, light, correction, grad_rho)


@njit(cache=True, _nrt=False)
def _own_phase_correction(t, targets, offsets, neighbours, x, volume, h, dim, material,
                          density, light, correction, grad_rho):
    i = targets[t]
    own = material[i]
    if own == light:
        return
    mixed = False
    for s in range(offsets[t], offsets[t + 1]):
        if material[neighbours[s]] != own:
            mixed = True
            break
    if not mixed:
        return
    m00 = m11 = m22 = m01 = m02 = m12 = 0.0
    g0 = g1 = g2 = 0.0
    for s in range(offsets[t], offsets[t + 1]):
        j = neighbours[s]
        if material[j] != own:
            continue
        dx0, dx1, dx2, f = pair_gradient(x, i, j, h, volume, dim)
        if f == 0.0:
            continue
        m00 -= f * dx0 * dx0
        m11 -= f * dx1 * dx1
        m22 -= f * dx2 * dx2
        m01 -= f * dx0 * dx1
        m02 -= f * dx0 * dx2
        m12 -= f * dx1 * dx2
        d = (density[j] - density[i]) * f
        g0 += d * dx0
        g1 += d * dx1
        g2 += d * dx2
    if dim < 3:
        m22 = 1.0
    if dim < 2:
        m11 = 1.0
    if min_eigenvalue_sym3(m00, m11, m22, m01, m02, m12) < MIN_EIGENVALUE_RENORMALISATION:
        return
    # positive definite past the eigenvalue test, so the inverse exists
    l = correction[t]
    inverse3_entries(m00, m01, m02, m01, m11, m12, m02, m12, m22, l)
    grad_rho[t, 0] = l[0, 0] * g0 + l[0, 1] * g1 + l[0, 2] * g2
    grad_rho[t, 1] = l[1, 0] * g0 + l[1, 1] * g1 + l[1, 2] * g2
    grad_rho[t, 2] = l[2, 0] * g0 + l[2, 1] * g1 + l[2, 2] * g2
