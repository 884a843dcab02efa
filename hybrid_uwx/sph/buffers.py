"""Open boundaries by buffer particles: inflow and outflow through two faces of one axis.

Particles beyond either face of the fluid region [lo, hi) along ``axis`` are BUFFER
particles: they carry imposed values (they get no rates, and move with their own velocity,
``SPHSolver``), so the fluid next to a face sees a full kernel support of the outer state.
After every step (a ``core.loop`` callback):
  * a particle inside [lo, hi) becomes FLUID, one outside becomes BUFFER;
  * a particle whose support no longer reaches the fluid, at ``hi + reach`` or beyond, is
    removed (``reach`` the kernel support radius);
  * where the inflow buffer has moved in by a spacing, a new column of buffer particles
    with the inflow state is added at ``lo - width``, one spacing behind the last column,
    on the transverse lattice of the first one (so the inflow lattice stays regular).
Every event follows from the particle positions alone, so a resumed run repeats them
exactly; the ids of new particles come from the particle set.
"""
import numpy as np

from ..core.callbacks import Callback
from .particles import BUFFER, FLUID, WALL


class OpenBoundaries(Callback):
    """Inflow at ``lo``, outflow at ``hi`` along ``axis`` (module docstring).

    ``transverse`` (k, d) holds the positions of one inflow column (its ``axis`` component
    is ignored); ``inflow`` the imposed state of new particles: velocity (d,), density,
    internal_energy, mass, smoothing_length, material."""

    name = "open-boundaries"

    def __init__(self, solver, axis, lo, hi, width, reach, spacing, transverse, inflow):
        self.solver = solver
        self.axis = int(axis)
        self.lo = float(lo)
        self.hi = float(hi)
        self.width = float(width)
        self.reach = float(reach)
        self.spacing = float(spacing)
        self.transverse = np.array(transverse, dtype=float)
        self.inflow = dict(inflow)

    def due(self, loop):
        return True

    def __call__(self, loop):
        s = self.solver.particles
        a = self.axis
        movable = s.kind != WALL
        changed = False
        gone = movable & (s.position[:, a] >= self.hi + self.reach)
        if gone.any():
            s.remove(gone)
            changed = True
        movable = s.kind != WALL
        x = s.position[:, a]
        inlet = movable & (x < self.lo)
        last = x[inlet].min() if inlet.any() else self.lo
        while last >= self.lo - self.width + self.spacing:
            last -= self.spacing
            column = self.transverse.copy()
            column[:, a] = last
            s.add(position=column, kind=BUFFER, **self.inflow)
            changed = True
        movable = s.kind != WALL
        x = s.position[:, a]
        inside = (x >= self.lo) & (x < self.hi)
        kind = np.where(movable, np.where(inside, FLUID, BUFFER), s.kind)
        if changed or not np.array_equal(kind, s.kind):
            s.kind[:] = kind
            self.solver.particles_changed()
