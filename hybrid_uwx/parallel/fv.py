"""The structured FV solver decomposed into blocks, one per MPI rank.

``BlockFVSolver`` is ``fv.solver.FVSolver`` on one block (``decomposition.block_mesh``):
before each sweep the ghost layers on the faces it shares with its neighbours take the
neighbours' primitive state (``halo.Halo``) instead of a boundary condition, and the time
step is the minimum over the ranks of each block's CFL step.  A cell's update reads only
its line's cells within ``NG`` of it, all of which a block then holds with the values the
whole grid has, so every cell comes out bit for bit as on one process, and so does the
global step (a minimum rounds nothing).

Its collective methods (``gather_*``, ``reduce_*``, ``scatter_state``) must be called on
every rank together; the root (rank 0) gets the pieces and ``DistributedFVSolver`` makes
the whole grid's answers of them: the ``core.protocol.Solver`` the time loop, the gauges,
the frames and the checkpoints see on the root.  Fields and checkpoints are global arrays
in the layout of one process, so a checkpoint restarts on any rank count.  Conserved totals
are sums of per-block sums: equal to those of one process to round-off, not bit for bit.
"""
import numpy as np

from ..core.coordinates import as_points, check_names, solver_coordinates
from ..fv import sampling
from ..fv.boundary import Boundary
from ..fv.mesh import NG
from ..fv.solver import FVSolver, mesh_fields
from .decomposition import block_mesh
from .halo import Halo


def _place(target, start, stop, piece):
    """Write a block's C-order cell array (n_block, ...) into the (n0, n1, n2, ...) array
    ``target`` at cells [start, stop)."""
    cells = tuple(int(b - a) for a, b in zip(start, stop))
    index = tuple(slice(int(a), int(b)) for a, b in zip(start, stop))
    target[index] = piece.reshape(cells + piece.shape[1:])


class BlockFVSolver(FVSolver):
    """One rank's block of an ``FVSolver`` grid (module docstring).

    ``settings`` are the keyword arguments of ``FVSolver`` (cfl, limiter, flux, ...);
    ``boundaries`` those of the whole grid; (density, velocity, pressure) the initial state
    of the block's cells in C order."""

    def __init__(self, comm, layout, mesh, kind, params, density, velocity, pressure,
                 boundaries, settings):
        self.comm = comm
        self.layout = layout
        self.global_mesh = mesh
        self.start, self.stop = layout.bounds(comm.rank)
        block = block_mesh(mesh, self.start, self.stop)
        shared = {(d, s) for d in range(mesh.ndim) for s in (0, 1)
                  if layout.neighbour(comm.rank, d, s) is not None}
        # a shared face's ghosts are overwritten by the halo exchange after the boundary
        # conditions have run; "outflow" only gives them a harmless provisional value
        local = {key: bc for key, bc in (boundaries or {}).items() if key not in shared}
        local.update({key: Boundary("outflow") for key in shared})
        super().__init__(block, kind, params, density, velocity, pressure,
                         boundaries=local, **settings)
        for d, s in shared:
            self.outer_sides[d, s] = False
        self.halo = Halo(comm, layout, comm.rank, block.lo, block.hi)

    # ---- stepping (every rank, in step) -------------------------------------------------
    def _fill_ghosts(self, t, axes):
        super()._fill_ghosts(t, axes)
        for axis in axes:
            self.halo.exchange(self._W, axis, NG)

    def stable_dt(self):
        """The smallest CFL step of all blocks: the whole grid's step."""
        return self.comm.allreduce_min(super().stable_dt())

    # ---- collective reads: the pieces on the root ---------------------------------------
    def gather_fields(self):
        """[(start, stop, rho, velocity, p, e) of each block] on the root."""
        return self.comm.gather((self.start, self.stop) + self.primitive_fields())

    def gather_samples(self, points):
        """(m, N_COLUMNS) samples at ``points`` (``FVSolver.sample``) on the root: each
        point is interpolated by the one block whose cell centres bracket it along every
        axis (the first and last blocks also take the points their clamping reaches),
        from its cells and a one-cell halo, so from the same cells as on one process."""
        m = self.mesh
        self.halo.exchange_all(self.U, self.ndim, 1)
        coords = solver_coordinates(as_points(points), m.geometry, m.ndim)
        owned = np.ones(len(coords), dtype=bool)
        lo = m.lo.copy()
        grids = []
        for d in range(3):
            first = d >= m.ndim or self.layout.is_first(self.comm.rank, d)
            last = d >= m.ndim or self.layout.is_last(self.comm.rank, d)
            if not first:
                owned &= coords[:, d] >= m.centres[d][m.lo[d]]
                lo[d] -= 1
            if not last:
                owned &= coords[:, d] < m.centres[d][m.hi[d]]
            grids.append(np.ascontiguousarray(m.centres[d][lo[d]:m.hi[d] + (0 if last else 1)]))
        mine = np.empty((int(owned.sum()), sampling.N_COLUMNS))
        sampling.structured_samples(self.U, self.ndim, lo, grids[0], grids[1], grids[2],
                                    np.ascontiguousarray(coords[owned]), self.kind,
                                    self.params, mine)
        samples = np.zeros((len(coords), sampling.N_COLUMNS))
        samples[owned] = mine
        # one block owns each point, the others add zeros: the sum is exact
        return self.comm.reduce_sum(samples)

    def reduce_diagnostics(self):
        """(mass, momentum x3, energy, outflow mass, outflow energy) summed over blocks."""
        d = FVSolver.diagnostics(self)
        return self.comm.reduce_sum([d["mass"], *d["momentum"], d["energy"],
                                     d["outflow_mass"], d["outflow_energy"]])

    def gather_health(self):
        """[each block's ``FVSolver.health`` verdict] on the root."""
        return self.comm.gather(FVSolver.health(self))

    def reduce_soundness(self, min_pressure):
        """True (on every rank) when no block has a cell ``callbacks.state_problem`` would
        name: finite fields, density > 0, pressure >= min_pressure, a sound EOS state."""
        rho, vel, p, e = self.primitive_fields()
        sound = (FVSolver.health(self) is None and np.isfinite(vel).all()
                 and np.isfinite(e).all() and bool(np.all(rho > 0.0))
                 and bool(np.all(p >= min_pressure)))
        return self.comm.all_true(sound)

    def gather_state(self):
        """[(start, stop, interior U, outflow) of each block] on the root."""
        inner = np.ascontiguousarray(self.mesh.interior(self.U))
        return self.comm.gather((self.start, self.stop, inner, self.outflow.copy()))

    def scatter_state(self, state=None):
        """Set every block from the root's ``state`` (an ``FVSolver.get_state`` of the whole
        grid, any rank count); the root's block carries the whole outflow."""
        pieces = None
        if self.comm.is_root:
            inner = self.global_mesh.interior(np.asarray(state["U"]))
            outflow = np.asarray(state.get("outflow", np.zeros(self.nvar)), float)
            pieces = []
            for rank in range(self.comm.size):
                start, stop = self.layout.bounds(rank)
                index = (slice(None),) + tuple(slice(int(a), int(b))
                                               for a, b in zip(start, stop))
                pieces.append({"time": state["time"], "steps": state.get("steps", 0),
                               "U": np.ascontiguousarray(inner[index]),
                               "outflow": outflow if rank == 0 else np.zeros(self.nvar)})
        piece = self.comm.scatter(pieces)
        full = np.zeros_like(self.U)
        self.mesh.interior(full)[...] = piece["U"]
        FVSolver.set_state(self, dict(piece, U=full))


class DistributedFVSolver:
    """The root's ``core.protocol.Solver`` over all blocks: each call sends its command to
    the other ranks (``send(name, args)``, which ``ranks.serve`` receives), runs the same collective method of the root's block
    and assembles the whole grid's answer (module docstring)."""

    def __init__(self, block, send):
        self.block = block
        self._send = send
        self.mesh = block.global_mesh
        self.ndim = block.ndim
        self.nvar = block.nvar
        self.material = block.material
        self.n_items = self.mesh.n_cells

    def _collective(self, name, *args):
        self._send(name, args)
        return getattr(self.block, name)(*args)

    @property
    def time(self):
        return self.block.time

    def stable_dt(self):
        return self._collective("stable_dt")

    def advance(self, dt):
        self._collective("advance", dt)

    def primitive_fields(self):
        """Interior (rho, velocity (n, 3), p, e) of the whole grid, C order."""
        shape = self.mesh.shape
        rho, p, e = (np.empty(shape) for _ in range(3))
        vel = np.empty(shape + (3,))
        for start, stop, *piece in self._collective("gather_fields"):
            for target, values in zip((rho, vel, p, e), piece):
                _place(target, start, stop, values)
        return rho.ravel(), vel.reshape(-1, 3), p.ravel(), e.ravel()

    def fields(self):
        return mesh_fields(self.mesh, self.material, *self.primitive_fields())

    def sample(self, points, names=("pressure",)):
        """``FVSolver.sample`` over the whole grid."""
        names = check_names(names)
        pts = as_points(points)
        samples = self._collective("gather_samples", pts)
        return sampling.assemble(pts, self.mesh.geometry, names, samples,
                                 np.full(len(pts), self.material, dtype=np.int64))

    def probe(self, points):
        return self.sample(points, ("pressure",))["pressure"]

    def is_sound(self, min_pressure):
        return self._collective("reduce_soundness", float(min_pressure))

    def health(self):
        for rank, problem in enumerate(self._collective("gather_health")):
            if problem:
                return f"block of rank {rank}: {problem}"
        return None

    def diagnostics(self):
        total = self._collective("reduce_diagnostics")
        mass, energy = float(total[0]), float(total[4])
        out_mass, out_energy = float(total[5]), float(total[6])
        return {"mass": mass, "momentum": [float(v) for v in total[1:4]], "energy": energy,
                "outflow_mass": out_mass, "outflow_energy": out_energy,
                "accounted_mass": mass + out_mass, "accounted_energy": energy + out_energy}

    def get_state(self):
        """``FVSolver.get_state`` of the whole grid: U with the ghosts of one process."""
        U = np.zeros((self.nvar,) + self.mesh.full_shape)
        inner = self.mesh.interior(U)
        outflow = np.zeros(self.nvar)
        for start, stop, piece, block_outflow in self._collective("gather_state"):
            index = (slice(None),) + tuple(slice(int(a), int(b)) for a, b in zip(start, stop))
            inner[index] = piece
            outflow += block_outflow
        return {"time": self.block.time, "U": U, "steps": self.block._steps,
                "outflow": outflow}

    def set_state(self, state):
        self._send("scatter_state", ())
        self.block.scatter_state(state)
