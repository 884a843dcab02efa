"""Halo exchange: the ghost layers of a block on the faces it shares with its neighbours,
filled with the neighbours' cells.

Along an axis each block sends its last ``layers`` interior layers up while receiving its
low ghost layers from below, then its first layers down while receiving its high ghost
layers from above (``Sendrecv``, so no pairing can deadlock).  A slab spans the whole
array across the other axes, ghosts included: exchanging the axes in turn (0, then 1,
then 2) therefore also fills the edge and corner ghosts from the diagonal neighbours,
which the multilinear sampling of points near a block corner reads; the sweeps read only
the ghosts in line with the interior.
"""
import numpy as np


class Halo:
    """The neighbours of one block (``Layout.neighbour``) and the index ranges of its
    interior (``lo``, ``hi``, as ``StructuredMesh``) for arrays (nvar, N0, N1, N2)."""

    def __init__(self, comm, layout, rank, lo, hi):
        self.comm = comm
        self.lo = np.asarray(lo)
        self.hi = np.asarray(hi)
        self.neighbours = [(layout.neighbour(rank, d, 0), layout.neighbour(rank, d, 1))
                           for d in range(3)]

    def _shift(self, array, axis, send, dest, receive, source):
        """Send array[send] along ``axis`` to ``dest``; array[receive] from ``source``."""
        head = (slice(None),) * (1 + axis)
        outgoing = np.ascontiguousarray(array[head + (send,)])
        incoming = np.empty_like(outgoing)
        self.comm.sendrecv(outgoing, dest, incoming, source)
        if source is not None:
            array[head + (receive,)] = incoming

    def exchange(self, array, axis, layers):
        """Fill ``layers`` ghost layers of ``array`` on both shared faces along ``axis``."""
        low, high = self.neighbours[axis]
        if low is None and high is None:
            return
        lo, hi = int(self.lo[axis]), int(self.hi[axis])
        self._shift(array, axis, slice(hi - layers, hi), high, slice(lo - layers, lo), low)
        self._shift(array, axis, slice(lo, lo + layers), low, slice(hi, hi + layers), high)

    def exchange_all(self, array, ndim, layers):
        """``exchange`` along every active axis in turn (edges and corners included)."""
        for axis in range(ndim):
            self.exchange(array, axis, layers)
