"""Neighbour search for strongly varying smoothing lengths (expanding detonation products).

Same pair criterion and CSR output as ``neighbours.find_neighbours`` (|x_q - x_j| <
h_q + h_j), but the cells do not have to hold the largest support.  The cell side is
c = 2 h_typ (h_typ the median source h), and each cell k records the largest h of its
sources, H_k.  Query q visits the cells within (h_q + H) / c cells of its own (H = max_k
H_k) and skips every cell whose box lies farther than h_q + H_k from it (exact
point-to-box distance), so it checks the particles of only those cells that can hold a
partner.  With one smoothing length everywhere this is the usual 27-cell search; where
a few particles (the products) have h several times the water's, the water particles
still scan ~27 cells instead of cells sized for the largest h, which would cost
(H / h_typ)^3 times more distance checks (the cell-list cost of Dominguez et al. 2011
grows with the cell volume).
"""
import math

import numpy as np
from numba import njit, prange

from .neighbours import (_compress, _gap as _box_gap, bin_particles, bounding_box,
                         empty_lists, search_arrays, search_buffer)


@njit(cache=True)
def cell_max_h(sh, cell_start, order):
    """Largest smoothing length of the sources of each cell (0 for an empty cell)."""
    ncell = cell_start.shape[0] - 1
    out = np.zeros(ncell)
    for k in range(ncell):
        best = 0.0
        for s in range(cell_start[k], cell_start[k + 1]):
            best = max(best, sh[order[s]])
        out[k] = best
    return out


@njit(cache=True)
def _scan_cells(x0, x1, x2, hq, lo, c, shape, cell_start, order, hcell, sx, sh,
                cz0, cz1, cy0, cy1, cx0, cx1, buffer, start, cap, count):
    """Append to ``buffer[start:start + cap]`` the sources j of the cells in the box
    [cx0, cx1] x [cy0, cy1] x [cz0, cz1] with |x_q - x_j| < h_q + h_j, skipping every
    cell farther than h_q + (its largest h); returns the updated count (which may pass
    ``cap``: the caller then searches again with more room)."""
    for cz in range(cz0, cz1 + 1):
        gz = _box_gap(x2, lo[2], c, cz)
        for cy in range(cy0, cy1 + 1):
            gy = _box_gap(x1, lo[1], c, cy)
            base = (cz * shape[1] + cy) * shape[0]
            for cx in range(cx0, cx1 + 1):
                k = base + cx
                if cell_start[k] == cell_start[k + 1]:
                    continue
                # every source lies inside its cell's box (lo is the sources' minimum)
                gx = _box_gap(x0, lo[0], c, cx)
                limit = hq + hcell[k]
                if gx * gx + gy * gy + gz * gz >= limit * limit:
                    continue
                for s in range(cell_start[k], cell_start[k + 1]):
                    j = order[s]
                    d0 = x0 - sx[j, 0]
                    d1 = x1 - sx[j, 1]
                    d2 = x2 - sx[j, 2]
                    support = hq + sh[j]
                    if d0 * d0 + d1 * d1 + d2 * d2 < support * support:
                        if count < cap:
                            buffer[start + count] = j
                        count += 1
    return count


@njit(cache=True, parallel=True)
def _search(qx, qh, sx, sh, lo, c, shape, cell_start, order, hcell, hmax, cap, buffer):
    nq = qx.shape[0]
    counts = np.zeros(nq, dtype=np.int64)
    for i in prange(nq):
        x0 = qx[i, 0]
        x1 = qx[i, 1]
        x2 = qx[i, 2]
        hq = qh[i]
        reach = int(math.ceil((hq + hmax) / c))
        c0 = min(max(int(math.floor((x0 - lo[0]) / c)), 0), shape[0] - 1)
        c1 = min(max(int(math.floor((x1 - lo[1]) / c)), 0), shape[1] - 1)
        c2 = min(max(int(math.floor((x2 - lo[2]) / c)), 0), shape[2] - 1)
        counts[i] = _scan_cells(x0, x1, x2, hq, lo, c, shape, cell_start, order, hcell, sx, sh,
                                max(c2 - reach, 0), min(c2 + reach, shape[2] - 1),
                                max(c1 - reach, 0), min(c1 + reach, shape[1] - 1),
                                max(c0 - reach, 0), min(c0 + reach, shape[0] - 1),
                                buffer, i * cap, cap, 0)
    return counts, buffer


@njit(cache=True)
def block_max_h(hcell, shape, block):
    """Largest h of the sources of each block of block^3 cells, and the block grid shape."""
    bshape = np.empty(3, dtype=np.int64)
    for a in range(3):
        bshape[a] = (shape[a] + block - 1) // block
    out = np.zeros(bshape[0] * bshape[1] * bshape[2])
    for cz in range(shape[2]):
        for cy in range(shape[1]):
            for cx in range(shape[0]):
                k = (cz * shape[1] + cy) * shape[0] + cx
                b = ((cz // block) * bshape[1] + cy // block) * bshape[0] + cx // block
                out[b] = max(out[b], hcell[k])
    return out, bshape


@njit(cache=True)
def _cell_range(xa, reach, lo, c, n, first, last):
    """Cells [a, b] of one axis within ``reach`` of coordinate xa, inside [first, last]."""
    a = max(int(math.floor((xa - reach - lo) / c)), first, 0)
    b = min(int(math.floor((xa + reach - lo) / c)), last, n - 1)
    return a, b


@njit(cache=True, parallel=True)
def _search_blocks(qx, qh, sx, sh, lo, c, shape, cell_start, order, hcell, block, bshape,
                   hblock, hmax, cap, buffer):
    """``_search`` with a coarse level: blocks of block^3 cells, each with the largest h of
    its sources.  A query scans the blocks within h_q + H, skips those farther than h_q +
    H_block, and in each remaining block only the cells within h_q + H_block of it: a
    water particle far from the products scans about its 27 cells whatever the products'
    h, where the one-level search scans (2 ceil((h_q + H)/c) + 1)^3 cells."""
    nq = qx.shape[0]
    counts = np.zeros(nq, dtype=np.int64)
    bc = block * c
    for i in prange(nq):
        x0 = qx[i, 0]
        x1 = qx[i, 1]
        x2 = qx[i, 2]
        hq = qh[i]
        big = hq + hmax
        count = 0
        z0, z1 = _cell_range(x2, big, lo[2], bc, bshape[2], 0, bshape[2] - 1)
        y0, y1 = _cell_range(x1, big, lo[1], bc, bshape[1], 0, bshape[1] - 1)
        x0b, x1b = _cell_range(x0, big, lo[0], bc, bshape[0], 0, bshape[0] - 1)
        for bz in range(z0, z1 + 1):
            bgz = _box_gap(x2, lo[2], bc, bz)
            for by in range(y0, y1 + 1):
                bgy = _box_gap(x1, lo[1], bc, by)
                for bx in range(x0b, x1b + 1):
                    hb = hblock[(bz * bshape[1] + by) * bshape[0] + bx]
                    if hb == 0.0:
                        continue
                    bgx = _box_gap(x0, lo[0], bc, bx)
                    near = hq + hb
                    if bgx * bgx + bgy * bgy + bgz * bgz >= near * near:
                        continue
                    cz0, cz1 = _cell_range(x2, near, lo[2], c, shape[2], bz * block,
                                           bz * block + block - 1)
                    cy0, cy1 = _cell_range(x1, near, lo[1], c, shape[1], by * block,
                                           by * block + block - 1)
                    cx0, cx1 = _cell_range(x0, near, lo[0], c, shape[0], bx * block,
                                           bx * block + block - 1)
                    count = _scan_cells(x0, x1, x2, hq, lo, c, shape, cell_start, order,
                                        hcell, sx, sh, cz0, cz1, cy0, cy1, cx0, cx1,
                                        buffer, i * cap, cap, count)
        counts[i] = count
    return counts, buffer


# cells per block side of the coarse level, and the h ratio from which it pays
BLOCK = 4
BLOCK_FROM_H_RATIO = 2.0

_capacity = {"cap": 96}


def find_neighbours_adaptive(query_x, query_h, source_x, source_h):
    """CSR neighbour lists (offsets, neighbours) of 3-column query points among 3-column
    sources, |x_q - x_j| < h_q + h_j (see the module docstring)."""
    query_x, query_h, source_x, source_h = search_arrays(query_x, query_h, source_x, source_h)
    if source_x.shape[0] == 0 or query_x.shape[0] == 0:
        return empty_lists(query_x.shape[0])
    cell = 2.0 * float(np.median(source_h))
    lo, hi = bounding_box(source_x)
    lo -= 1e-12
    cell_start, order, shape = bin_particles(source_x, lo, hi, cell)
    hcell = cell_max_h(source_h, cell_start, order)
    hmax = float(source_h.max())
    blocks = hmax > BLOCK_FROM_H_RATIO * 0.5 * cell
    if blocks:
        hblock, bshape = block_max_h(hcell, shape, BLOCK)
    while True:
        cap = _capacity["cap"]
        buffer = search_buffer(query_x.shape[0] * cap)
        if blocks:
            counts, buffer = _search_blocks(query_x, query_h, source_x, source_h, lo, cell,
                                            shape, cell_start, order, hcell, BLOCK, bshape,
                                            hblock, hmax, cap, buffer)
        else:
            counts, buffer = _search(query_x, query_h, source_x, source_h, lo, cell, shape,
                                     cell_start, order, hcell, hmax, cap, buffer)
        most = int(counts.max())
        if most <= cap:
            return _compress(counts, buffer, cap)
        _capacity["cap"] = int(most * 1.25) + 1
