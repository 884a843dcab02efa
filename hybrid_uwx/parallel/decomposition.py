"""Block decomposition of a structured grid along its axes.

The ranks form a Cartesian array of blocks, ``blocks[d]`` along axis d (their product is
the rank count), numbered in C order over the block coordinates; along each axis the cells
split into contiguous runs whose lengths differ by at most one (the first ``n % p`` one
longer).  ``choose_blocks`` takes the split with the fewest cells on the faces between
blocks, among those whose every block has at least ``NG`` cells along a split axis (the
ghost layers a block lends its neighbour).

``block_mesh`` is a block's own ``StructuredMesh``: the geometric factors, widths and
centres of its cells and of its ghost layers are slices of the global mesh's, so that a
ghost layer on a face shared with a neighbour has the neighbour's geometry and every sum
the solver forms on a block is the one it forms on the whole grid.
"""
import itertools
from dataclasses import dataclass

import numpy as np

from ..errors import UserError
from ..fv.mesh import NG, StructuredMesh


def _factorisations(size, ndim):
    """Every (p_0, ..., p_{ndim-1}) of positive integers whose product is ``size``."""
    divisors = [p for p in range(1, size + 1) if size % p == 0]
    for head in itertools.product(divisors, repeat=ndim - 1):
        rest = size // int(np.prod(head)) if head else size
        if int(np.prod(head)) * rest == size:
            yield tuple(head) + (rest,)


def choose_blocks(shape, ndim, size):
    """Blocks per axis (length 3, 1 beyond ndim) for ``size`` ranks on a grid of
    ``shape`` interior cells (module docstring); UserError if no split leaves every block
    ``NG`` cells deep."""
    best = None
    for split in _factorisations(size, ndim):
        if any(p > 1 and shape[d] // p < NG for d, p in enumerate(split)):
            continue
        # cells on the faces between blocks: (p_d - 1) planes of the other axes' cells
        faces = sum((p - 1) * int(np.prod([shape[o] for o in range(ndim) if o != d]))
                    for d, p in enumerate(split))
        if best is None or faces < best[0]:
            best = (faces, split)
    if best is None:
        raise UserError(f"{size} MPI ranks are too many for a grid of "
                        f"{' x '.join(str(n) for n in shape[:ndim])} cells: every block needs "
                        f"at least {NG} cells along each split axis")
    return best[1] + (1,) * (3 - ndim)


@dataclass(frozen=True)
class Layout:
    """Blocks of a grid of ``shape`` interior cells (length 3): ``blocks`` per axis;
    ``periodic[d]`` wraps the blocks of axis d into a ring."""

    shape: tuple
    blocks: tuple
    periodic: tuple

    @property
    def size(self):
        return int(np.prod(self.blocks))

    def coords(self, rank):
        return tuple(int(c) for c in np.unravel_index(rank, self.blocks))

    def bounds(self, rank):
        """(start, stop): the block's first and one-past-last global interior cell per
        axis, int64 arrays of length 3."""
        start = np.zeros(3, dtype=np.int64)
        stop = np.ones(3, dtype=np.int64)
        for d, c in enumerate(self.coords(rank)):
            n, p = self.shape[d], self.blocks[d]
            base, extra = divmod(n, p)
            start[d] = c * base + min(c, extra)
            stop[d] = start[d] + base + (1 if c < extra else 0)
        return start, stop

    def is_first(self, rank, axis):
        return self.coords(rank)[axis] == 0

    def is_last(self, rank, axis):
        return self.coords(rank)[axis] == self.blocks[axis] - 1

    def neighbour(self, rank, axis, side):
        """The rank across the block's low (side 0) or high (side 1) face along ``axis``,
        None on the grid's outer face or where the axis is not split."""
        if self.blocks[axis] == 1:
            return None
        coords = list(self.coords(rank))
        coords[axis] += 1 if side else -1
        if not 0 <= coords[axis] < self.blocks[axis]:
            if not self.periodic[axis]:
                return None
            coords[axis] %= self.blocks[axis]
        return int(np.ravel_multi_index(coords, self.blocks))


def layout_for(mesh, size, periodic):
    """The ``Layout`` of ``size`` ranks over ``mesh``; ``periodic`` per active axis."""
    flags = tuple(bool(periodic[d]) if d < mesh.ndim else False for d in range(3))
    return Layout(tuple(mesh.shape), choose_blocks(mesh.shape, mesh.ndim, size), flags)


def block_mesh(mesh, start, stop):
    """The ``StructuredMesh`` of the global interior cells [start, stop) of ``mesh`` (module
    docstring); its full index 0 is the global full index ``start``."""
    edges = [mesh.edges[d][start[d]:stop[d] + 1] for d in range(mesh.ndim)]
    block = StructuredMesh(mesh.geometry, edges)
    for d in range(mesh.ndim):
        first, cells = int(start[d]), block.full_shape[d]
        # each factor row with its one-past-the-end entry, as the global rows have it
        span = slice(first, first + cells + 1)
        block.vol[d, :cells + 1] = mesh.vol[d, span]
        block.width[d, :cells + 1] = mesh.width[d, span]
        for normal in range(3):
            block.area[3 * normal + d, :cells + 1] = mesh.area[3 * normal + d, span]
        block.centres[d] = mesh.centres[d][first:first + cells].copy()
        block.full_edges[d] = mesh.full_edges[d][first:first + cells + 1].copy()
    return block
