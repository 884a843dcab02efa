"""The structured compressible FV solver (``hybrid_uwx.core.protocol.Solver`` protocol).

Euler equations in conservative variables (rho, rho u, E) on any ``StructuredMesh``: MUSCL
reconstruction of (rho, u, rho e) with a TVD limiter, or WENO5-Z on the conservative
differences from each cell, HLLC (or Rusanov) fluxes through the EOS dispatch of
``hybrid_uwx.eos`` (any ``kind``), well-balanced geometric sources, ghost-cell boundaries
(``boundary.py``).  One material per solver.  Three time schemes, all through the fused
line sweeps of ``fast_sweep.py``:

* ``"rk2"`` (default): unsplit SSP-RK2 (Heun) on the semi-discrete system, CFL on the sum over
  directions of (|u_d| + c)/dx_d;
* ``"rk3"``: unsplit SSP-RK3 (Shu & Osher 1988) with the same CFL rule as "rk2", three
  stages at times t, t + dt, t + dt/2; the time scheme to take with the fifth-order
  ``limiter="weno5"`` reconstruction (SSP-RK2 amplifies the slightly damped waves of a
  fifth-order upwind scheme);
* ``"hancock"``: dimensionally split MUSCL-Hancock, one predictor-corrector sweep per direction
  with the sweep order reversed every step (x y z, z y x, ...: Strang splitting over a pair of
  steps), CFL on the largest single-direction (|u_d| + c)/dx_d.  In 1D it is plain
  MUSCL-Hancock.  About half the work per step of "rk2" and a step up to twice as long in 2D.

``sample`` / ``owns`` read the fields at arbitrary points (``sampling.py``); ``probe`` is the
pressure of ``sample``.
"""
import numpy as np

from . import fast_sweep, kernels, sampling
from .boundary import Boundary, CALLBACK, KINDS, fill_callback, fill_side, state_vector
from ..core.loop import run_to
from .eos_bridge import pressure_array, specific_energy_array
from .flux import FLUXES
from .mesh import StructuredMesh


def primitive_health(rho, vel, p, e, p_min, cell_positions):
    """None if every cell's (rho, u, p, e) is sound, else a line naming the first bad
    cell; ``cell_positions()`` gives the cell centres (called only then)."""
    bad = ~np.isfinite(rho) | (rho <= 0.0) | ~np.isfinite(p) | ~np.isfinite(e)
    bad |= ~np.all(np.isfinite(vel), axis=1)
    if p_min > -1e299:
        # the EOS clips at p_min: a cell whose state lies below the cut-off shows p == p_min
        bad |= p < p_min
    if not bad.any():
        return None
    i = int(np.argmax(bad))
    pos = cell_positions()[i]
    return (f"FV cell {i} at {pos.tolist()}: density {rho[i]:.6g}, pressure {p[i]:.6g}, "
            f"internal energy {e[i]:.6g}")


def mesh_fields(mesh, material, rho, vel, p, e):
    """``FVSolver.fields`` of the primitives (rho, velocity (n, 3), p, e) over the interior
    cells of ``mesh`` in C order."""
    n = rho.size
    return {"edges": [edge.copy() for edge in mesh.edges],
            "position": mesh.cell_positions(), "density": rho, "pressure": p,
            "velocity": vel, "internal_energy": e,
            "material": np.full(n, material, dtype=np.int32),
            "kind": np.zeros(n, dtype=np.int32)}


class FVSolver:
    """Finite-volume solver on a structured mesh.

    Parameters
    ----------
    mesh : StructuredMesh
    kind, params : EOS of the (single) material, as in ``hybrid_uwx.eos``
    density, velocity, pressure : initial primitive state on interior cells, flattened in C
        order (n,), (n, ndim) or (n, 3), (n,)  [kg/m^3, m/s, Pa]
    boundaries : dict {(axis, side): Boundary}; missing sides are walls
    cfl : Courant number of ``stable_dt`` (sum over directions of (|u_d| + c)/dx_d)
    limiter : "mc" (default), "vanleer", "minmod", "first_order", or "weno5": the fifth-order
        WENO-Z reconstruction (``fast_sweep._weno_z``) instead of a limited slope (not with
        "hancock")
    characteristic : limit characteristic amplitudes (default) rather than primitives
    flux : "hllc" (default) or "rusanov"
    time_scheme : "rk2" (default), "rk3" or "hancock" (module docstring)
    material : index of the solver's material in a multi-material set-up (0 by default), as
        reported by ``fields`` and ``sample``

    Attribute ``active``: boolean (n0, n1, n2) mask of the interior cells (``mesh.shape``,
    C order as ``fields``), all True initially.  Its owner (the coupling) clears the cells
    another solver covers; ``owns`` then disowns the points in them.  The time step does not
    read it.
    """

    def __init__(self, mesh: StructuredMesh, kind, params, density, velocity, pressure,
                 boundaries=None, cfl=0.5, limiter="mc", flux="hllc", time=0.0,
                 characteristic=True, time_scheme="rk2", material=0):
        self.mesh = mesh
        self.material = int(material)
        self.active = np.ones(mesh.shape, dtype=bool)
        self.kind = int(kind)
        self.params = np.ascontiguousarray(params, dtype=np.float64)
        self.cfl = float(cfl)
        self.limiter = kernels.LIMITERS[limiter]
        self.flux_kind = FLUXES[flux]
        if time_scheme not in ("rk2", "rk3", "hancock"):
            raise ValueError('time_scheme must be "rk2", "rk3" or "hancock"')
        if time_scheme == "hancock" and limiter == "weno5":
            raise ValueError('limiter "weno5" needs time_scheme "rk2" or "rk3"')
        self.time_scheme = time_scheme
        self.characteristic = bool(characteristic)
        self._split = time_scheme == "hancock"
        self._alpha = {"planar": 0.0, "cylindrical": 1.0, "axisymmetric": 1.0,
                       "spherical": 2.0}[mesh.geometry]
        self._steps = 0
        self._w_fresh = False  # W holds the primitives of the current U (set by stable_dt)
        self._inv_width = self._rate_factors()
        self.time = float(time)
        self.n_items = mesh.n_cells
        self.ndim = mesh.ndim
        self.nvar = self.ndim + 2
        self.boundaries = {}
        for axis in range(self.ndim):
            for side in (0, 1):
                bc = (boundaries or {}).get((axis, side), Boundary("wall"))
                self.boundaries[(axis, side)] = bc
        self._bc_vectors = {}
        for key, bc in self.boundaries.items():
            vec = np.zeros(7)
            if bc.state is not None:
                vec = state_vector(self.kind, self.params, bc.state)
            self._bc_vectors[key] = vec
        shape = (self.nvar,) + mesh.full_shape
        self.U = np.zeros(shape)
        self._W = np.zeros(shape)
        # RK2 stage value and residual (the split scheme updates U in place and needs neither)
        self._U1 = np.zeros(shape if not self._split else (self.nvar, 1, 1, 1))
        self._R = np.zeros(shape if not self._split and self.ndim > 1
                           else (self.nvar, 1, 1, 1))
        self._U2 = np.zeros(shape if time_scheme == "rk3" else (self.nvar, 1, 1, 1))
        # per direction, each grid line's flux through its two outer faces (the sweep's
        # output), and the time-integrated outflow of (rho, rho u, E) through every outer
        # face since the start (mass, momentum per mesh axis, energy)
        self._edge_flux = []
        for d in range(3):
            o1 = 1 if d == 0 else 0
            o2 = 2 if d != 2 else 1
            lines = (mesh.shape[o1] * mesh.shape[o2]) if d < self.ndim else 0
            self._edge_flux.append(np.zeros((lines, 2, 5)))
        self._outflow_step = np.zeros(self.nvar)
        self.outflow = np.zeros(self.nvar)
        # which (axis, side) faces are the domain's outer faces, counted in the outflow (a
        # block of a decomposed grid, ``hybrid_uwx.parallel``, shares some with its neighbours)
        self.outer_sides = np.ones((3, 2), dtype=bool)
        self._ghost_cache = {}
        self._W_time = None
        # ``stage_hook(U_s, t_s)``, when set, may overwrite cells of each RK stage value U_s
        # but the last (at its time t_s: t_n + dt, then for "rk3" t_n + dt/2) before the
        # next stage reads it: the coupling's seam
        self.stage_hook = None
        self.set_primitive(density, velocity, pressure)

    # ---- state --------------------------------------------------------------------------
    def set_primitive(self, density, velocity, pressure):
        """Set interior U from primitive (rho, u, p) given per interior cell."""
        rho = np.ascontiguousarray(density, dtype=np.float64).reshape(-1)
        p = np.ascontiguousarray(pressure, dtype=np.float64).reshape(-1)
        vel = np.asarray(velocity, dtype=np.float64).reshape(rho.size, -1)
        e = specific_energy_array(self.kind, self.params, rho, p)
        nd = self.ndim
        shape = self.mesh.shape
        inner = self.mesh.interior(self.U)
        inner[0] = rho.reshape(shape)
        kin = np.zeros_like(rho)
        for d in range(nd):
            u = vel[:, d] if d < vel.shape[1] else np.zeros_like(rho)
            inner[1 + d] = (rho * u).reshape(shape)
            kin += u * u
        inner[nd + 1] = (rho * e + 0.5 * rho * kin).reshape(shape)
        self._W_time = None
        self._w_fresh = False

    # ---- fused sweeps ---------------------------------------------------------------------
    def _rate_factors(self):
        """1/dx per axis for the CFL rate.  For the split scheme the radial axis also carries
        max(A-, A+) dx / V (3 in the centre cell of a sphere, 2 on the axis of a cylinder):
        there the geometric source makes the explicit predictor-corrector unstable at the
        planar CFL number (measured: CFL 0.8 blows up in the centre cell, 0.4 does not)."""
        m = self.mesh
        inv = 1.0 / m.width
        if self._split and self._alpha != 0.0:
            n = m.full_shape[0]
            a = m.area[0]
            factor = np.maximum(a[:n], a[1:n + 1]) * m.width[0, :n] / m.vol[0, :n]
            inv[0, :n] *= np.maximum(factor, 1.0)
        return np.ascontiguousarray(inv)

    def _primitives(self, U, want_rate=False):
        m = self.mesh
        return fast_sweep.primitives_rate(U, self._W, self.ndim, m.lo, m.hi, self.kind,
                                          self.params, self._inv_width, self._split,
                                          want_rate)

    def _fill_ghosts(self, t, axes):
        m = self.mesh
        for axis in axes:
            for side in (0, 1):
                bc = self.boundaries[(axis, side)]
                code = KINDS[bc.kind]
                if code == CALLBACK:
                    fill_callback(self._W, m, axis, side, bc.callback, t, self.kind,
                                  self.params, self._ghost_cache)
                else:
                    fill_side(self._W, axis, side, code, self._bc_vectors[(axis, side)],
                              bc.oblique, self.ndim, m.lo, m.hi, self.kind, self.params)

    def _sweep(self, d, U, U0, out, a, b, dt, first, last, hancock, weight):
        """One fused sweep; ``weight`` dt is this stage's share of the step in the outflow
        through the outer faces (the RK weights of L at each stage)."""
        m = self.mesh
        edge = self._edge_flux[d]
        fast_sweep.sweep(self._W, U, U0, self._R, out, a, b, dt, d, self.ndim, m.lo, m.hi,
                         self.limiter, self.flux_kind, self.characteristic, self.kind,
                         self.params, m.vol, m.area, m.width, m.centres[0], self._alpha,
                         hancock, first, last, edge)
        # face frame (normal d, tangential o1, o2) to mesh axes; outward: high minus low
        o1 = 1 if d == 0 else 0
        o2 = 2 if d != 2 else 1
        high = edge[:, 1, :].sum(axis=0) if self.outer_sides[d, 1] else np.zeros(5)
        low = edge[:, 0, :].sum(axis=0) if self.outer_sides[d, 0] else np.zeros(5)
        net = high - low
        step = self._outflow_step
        step[0] += weight * dt * net[0]
        for axis, v in ((d, 1), (o1, 2), (o2, 3)):
            if axis < self.ndim:
                step[1 + axis] += weight * dt * net[v]
        step[self.ndim + 1] += weight * dt * net[4]

    def _first_stage(self, dt, weight):
        """U1 = U + dt L(U), the ghosts at t: the first stage of both RK schemes."""
        axes = range(self.ndim)
        last = self.ndim - 1
        if not self._w_fresh:
            self._primitives(self.U)
        self._fill_ghosts(self.time, axes)
        for d in axes:
            self._sweep(d, self.U, self.U, self._U1, 0.0, 1.0, dt, d == 0, d == last, False,
                        weight)

    def _later_stage(self, stage, t_stage, target, a, b, dt, weight):
        """target = a U + b (stage + dt L(stage)), a = 1 - b, the ghosts at the stage's
        time t_stage, after the stage hook has seen the stage value."""
        axes = range(self.ndim)
        last = self.ndim - 1
        if self.stage_hook is not None:
            self.stage_hook(stage, t_stage)
        self._primitives(stage)
        self._fill_ghosts(t_stage, axes)
        for d in axes:
            self._sweep(d, stage, self.U, target, a, b, dt, d == 0, d == last, False, weight)

    def _advance_rk2(self, dt):
        """SSP-RK2 (Heun) in Shu-Osher form: U1 = U + dt L(U); U = U/2 + (U1 + dt L(U1))/2."""
        self._first_stage(dt, 0.5)
        self._later_stage(self._U1, self.time + dt, self.U, 0.5, 0.5, dt, 0.5)

    def _advance_rk3(self, dt):
        """SSP-RK3 in Shu-Osher form: U1 = U + dt L(U); U2 = 3/4 U + 1/4 (U1 + dt L(U1));
        U = 1/3 U + 2/3 (U2 + dt L(U2)); the stage values U1 and U2 stand at t + dt and
        t + dt/2, and the weights of L in the step are 1/6, 1/6 and 2/3."""
        self._first_stage(dt, 1.0 / 6.0)
        self._later_stage(self._U1, self.time + dt, self._U2, 0.75, 0.25, dt, 1.0 / 6.0)
        self._later_stage(self._U2, self.time + 0.5 * dt, self.U, 1.0 / 3.0, 2.0 / 3.0, dt,
                          2.0 / 3.0)

    def _advance_hancock(self, dt):
        """Split MUSCL-Hancock: one predictor-corrector sweep per direction, the order
        reversed every other step; ghosts at the step's start time (the predictor advances
        them with the cells)."""
        order = list(range(self.ndim))
        if self._steps % 2 == 1:
            order.reverse()
        for n, d in enumerate(order):
            if n > 0 or not self._w_fresh:
                self._primitives(self.U)
            self._fill_ghosts(self.time, (d,))
            self._sweep(d, self.U, self.U, self.U, 0.0, 1.0, dt, True, True, True, 1.0)

    # ---- protocol -----------------------------------------------------------------------
    def stable_dt(self):
        """CFL step: cfl / max_cells sum_d (|u_d| + c)/dx_d ("rk2", "rk3") or
        cfl / max_cells max_d (|u_d| + c)/dx_d ("hancock")."""
        rate = self._primitives(self.U, want_rate=True)
        self._w_fresh = True
        return self.cfl / rate

    def advance(self, dt):
        """One step of the time scheme (module docstring)."""
        self._outflow_step[:] = 0.0
        if self._split:
            self._advance_hancock(dt)
        elif self.time_scheme == "rk3":
            self._advance_rk3(dt)
        else:
            self._advance_rk2(dt)
        self._w_fresh = False
        self._steps += 1
        self.time += dt
        self.outflow += self._outflow_step

    def primitive_fields(self):
        """Interior (rho, velocity (n, 3), p, e) as flat arrays."""
        m = self.mesh
        inner = m.interior(self.U)
        rho = inner[0].ravel().copy()
        vel = np.zeros((rho.size, 3))
        kin = np.zeros_like(rho)
        for d in range(self.ndim):
            vel[:, d] = inner[1 + d].ravel() / rho
            kin += vel[:, d] ** 2
        e = (inner[self.ndim + 1].ravel() / rho) - 0.5 * kin
        p = pressure_array(self.kind, self.params, rho, e)
        return rho, vel, p, e

    def fields(self):
        """The mesh as a rectilinear grid (``io.fields``): its ``edges`` in mesh coordinates
        and the cell data in C order over the interior cells; ``position``, the cell
        centres, for readers that take the cells as points (the output leaves it out)."""
        return mesh_fields(self.mesh, self.material, *self.primitive_fields())

    def sample(self, points, names=("pressure",)):
        """Fields at points (m, 3): {name: array} for names among "pressure", "density",
        "velocity", "internal_energy", "sound_speed", "material".

        Points map to mesh coordinates as in ``sampling.py``: planar (x, y, z)[:ndim]; 1D
        radial r = |x|; axisymmetric (r, z) = (hypot(x, z), y), the y axis being the
        symmetry axis, so that positions (r, z, 0) map to themselves.  Each scalar is
        multilinear in the cell-centre values of the 2^ndim cells around the point (the
        cell values of ``primitive_fields``; p and c are interpolated, not evaluated at the
        interpolated state), with the point clamped to the first and last interior centres
        of every axis.  Only those cells are read.  Scalars come back (m,) float64;
        "velocity" (m, 3) Cartesian at the point (radial components rotated, 0 on the axis);
        "material" (m,) int64, the solver's ``material``."""
        names = sampling.check_names(names)
        pts = sampling.as_points(points)
        m = self.mesh
        coords = sampling.solver_coordinates(pts, m.geometry, m.ndim)
        grids = [np.ascontiguousarray(m.centres[d][m.lo[d]:m.hi[d]]) for d in range(3)]
        samples = np.empty((len(pts), sampling.N_COLUMNS))
        sampling.structured_samples(self.U, self.ndim, m.lo, grids[0], grids[1], grids[2],
                                    coords, self.kind, self.params, samples)
        return sampling.assemble(pts, m.geometry, names, samples,
                                 np.full(len(pts), self.material, dtype=np.int64))

    def owns(self, points):
        """(m,) bool: the point (mapped as in ``sample``) lies in the interior of the mesh,
        boundary faces included, and the cell holding it is ``active``."""
        pts = sampling.as_points(points)
        m = self.mesh
        coords = sampling.solver_coordinates(pts, m.geometry, m.ndim)
        index = [np.zeros(len(pts), dtype=np.int64)] * 3
        inside = np.ones(len(pts), dtype=bool)
        for d in range(m.ndim):
            index[d], within = sampling.holding_cells(m.edges[d], coords[:, d])
            inside &= within
        return inside & self.active[index[0], index[1], index[2]]

    def probe(self, points):
        """Pressure at points (m, 3): ``sample(points)["pressure"]``."""
        return self.sample(points, ("pressure",))["pressure"]

    def health(self):
        return primitive_health(*self.primitive_fields(), self.params[-1],
                                self.mesh.cell_positions)

    def diagnostics(self):
        vol = self.mesh.cell_volumes()
        inner = self.mesh.interior(self.U)
        mom = [float(np.dot(inner[1 + d].ravel(), vol)) for d in range(self.ndim)]
        mass = float(np.dot(inner[0].ravel(), vol))
        energy = float(np.dot(inner[self.ndim + 1].ravel(), vol))
        # what the grid holds plus what has left it through its outer faces: constant to
        # round-off, the fluxes between cells cancelling in pairs
        return {"mass": mass, "momentum": mom + [0.0] * (3 - self.ndim), "energy": energy,
                "outflow_mass": float(self.outflow[0]),
                "outflow_energy": float(self.outflow[self.ndim + 1]),
                "accounted_mass": mass + float(self.outflow[0]),
                "accounted_energy": energy + float(self.outflow[self.ndim + 1])}

    def get_state(self):
        return {"time": self.time, "U": self.U.copy(), "steps": self._steps,
                "outflow": self.outflow.copy()}

    def set_state(self, state):
        self.time = float(state["time"])
        self.U[...] = state["U"]
        self._steps = int(state.get("steps", 0))  # the split scheme's sweep order
        self.outflow[:] = state.get("outflow", np.zeros(self.nvar))
        self._w_fresh = False

    def run(self, t_end, callbacks=(), max_steps=None):
        """Advance to t_end with CFL steps through the time loop (``core.loop.run_to``:
        ``callbacks`` after each step, no run folder); returns the number of steps."""
        return run_to(self, t_end, callbacks, max_steps=max_steps).step


def periodic_axes(axes):
    """Boundaries dict making the given axes periodic."""
    return {(a, s): Boundary("periodic") for a in axes for s in (0, 1)}

