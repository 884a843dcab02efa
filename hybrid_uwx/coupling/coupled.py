"""SPH near the charge, finite volumes outside: one solver over both (``core.protocol``).

One coupled step of length dt (the FV step, ``stable_dt``), through the RK stages of the
FV solver (``fv.solver.FVSolver``, time scheme "rk2" or "rk3"):

1. FV stage 1, U1 = U + dt L(U): its ghost cells (``band.Band``) hold the SPH values at
   t, written at the end of the previous step.
2. SPH sub-steps from t to t + dt at the SPH's own stable step.  At the start of each
   sub-step and at each of its RK stages (``SPHSolver.buffer_hook``) the buffer particles
   take density, velocity and internal energy from the FV cells, linear in time between
   U (at t) and the extrapolation of U(t - dt_prev) and U(t) to t + dt (on the first
   step, Heun's predictor U1), sampled at the particles' positions;
   they move with the velocity of the sub-step's start.  (Held over a sub-step instead,
   the buffers lag by half a sub-step: a 1 MPa pulse crossing from SPH to FV then sends
   back 0.6 % of itself at the default Courant numbers, 0.3 % at half the step.)
3. Particle management at t + dt: particles beyond the SPH radius are deleted, particles
   on the lattice of the outer layer are created where the buffer has thinned (inflow),
   kinds follow the depth (fluid inside the buffer, buffer outside).
4. The FV ghost cells of U1 take the SPH values at t + dt (linear MLS over the particles,
   ``SPHSolver.sample``); FV stage 2 completes the step ("rk3": its stage value, at
   t + dt/2, takes the mean of the ghost values at t and t + dt, and stage 3 completes
   it); the ghost cells of the new U take the values at t + dt, and the buffer particles
   the new FV values.

The FV scheme is the unsplit RK2: its stages have times, at which the ghost cells take
the SPH values.  The split MUSCL-Hancock scheme (cheaper per cell and at twice the step in
2D) reads its ghost cells at the step's start only; run FV first and SPH after it with the
buffers between U at t and the new U, it rings where a shock crosses from SPH to FV (a
100 MPa plane shock: +6.3 % over the pure-FV peak followed by a 7 % dip, halving with the
step: first order in time at the band), so it is refused.

Why sub-steps inside the FV step and not a common step: the SPH region is small, its
step is set by the products' sound speed and by h, and the grid is most of the items;
an FV step cut to the SPH step would cost the grid several times more for nothing.  When
the SPH step is the longer one, the SPH takes one sub-step per FV step.

The exchange is not conservative (values are interpolated, fluxes are not matched):
``diagnostics`` reports the coupled totals over the partition at ``band.cut`` (SPH fluid
particles below it, FV cells at or above it) and, with the FV grid's time-integrated
outflow through its outer faces added, the accounted totals, whose drift in
``summary.json`` measures the defect.
"""
import numpy as np
from scipy.spatial import cKDTree

from ..core.coordinates import as_points, check_names
from ..errors import UserError
from ..fv import sampling as fv_sampling
from ..io.fields import GridSet
from ..sph.axisymmetric import ring_mass
from ..sph.kernels import SUPPORT
from ..sph.particles import BUFFER, FLUID, WALL


def _pad3(a):
    out = np.zeros((a.shape[0], 3))
    out[:, :a.shape[1]] = a
    return out


class CoupledSolver:
    """SPH solver ``sph`` and structured FV solver ``fv`` joined by ``band``.

    water : index of the water material in the SPH material table (the FV solver's only
        material; its EOS must be the same)
    spacing : particle spacing of the SPH lattice [m]
    sites : (k, d) lattice positions of the SPH region's outermost layer, where particles
        are created when the buffer thins
    ambient : (density, internal energy) of the water at rest: the FV cells under the SPH
        region (inactive) hold it
    create_distance : a site gets a new particle when no particle is nearer than this many
        spacings (0.8: an inflow that has moved a layer in by 0.8 spacings is refilled)
    """

    def __init__(self, sph, fv, band, water, spacing, sites, ambient, create_distance=0.8):
        if fv.time_scheme not in ("rk2", "rk3"):
            raise UserError("the coupled run needs the FV time scheme 'rk2' or 'rk3' (their "
                            "stages have times, at which the ghost cells take the SPH "
                            "values)")
        if sph.materials.kinds[water] != fv.kind or not np.array_equal(
                sph.materials.params[water], fv.params):
            raise ValueError("the SPH water and the FV material must have the same EOS")
        self.sph = sph
        self.fv = fv
        self.band = band
        self.water = int(water)
        self.spacing = float(spacing)
        self.sites = np.ascontiguousarray(sites, dtype=float).reshape(-1, sph.dim)
        self.create_distance = float(create_distance)
        self.axisymmetric = sph.config.axisymmetric
        self.time = float(sph.time)
        if abs(fv.time - self.time) > 1e-12 * max(abs(self.time), 1.0):
            raise ValueError("the SPH and FV solvers must start at the same time")
        fv.time = self.time
        mesh = fv.mesh
        centres = mesh.cell_positions()
        depth = band.depth(centres)
        self._ghost = np.flatnonzero((depth >= band.fv_inner) & (depth < band.fv_start))
        self._inactive = np.flatnonzero(depth < band.fv_inner)
        self._ghost_points = centres[self._ghost]
        fv.active[...] = (depth >= band.fv_start).reshape(mesh.shape)
        # flat indices of the interior cells in the arrays with ghost layers
        interior = np.indices(mesh.shape).reshape(3, -1)
        full = tuple(interior[d] + mesh.lo[d] for d in range(3))
        self._full_index = np.ravel_multi_index(full, mesh.full_shape)
        rho_a, e_a = ambient
        self._ambient = np.zeros(fv.nvar)
        self._ambient[0] = rho_a
        self._ambient[-1] = rho_a * e_a
        self.sph_steps = 0
        self.created = 0
        self.deleted = 0
        self._ghost_values = None
        self._ghost_start = None
        self._stage = 0
        self._dt = None
        self._U_start = None
        # the previous step's start U and length: the buffers' values at t + dt come from
        # the linear extrapolation of U(t - dt_prev) and U(t) (second order in time, of
        # computed values) rather than from the RK2 predictor U1 (first order)
        self._U_prev = None
        self._dt_prev = None
        self._U_end = None
        self.n_items = sph.n_items + fv.n_items
        # start consistent: kinds by depth, ghost cells from the particles, buffers from
        # the cells
        self._manage(create=False)
        self._ghost_values = self._sph_at_ghosts()
        self._fill(fv.U, self._ghost_values)
        self._impose_buffers(fv.U, fv.U, 0.0)

    # ---- exchange ------------------------------------------------------------------------
    def _sph_at_ghosts(self):
        """SPH (density, velocity (m, ndim) in mesh axes, internal energy) at the FV ghost
        cells; stops the run if a ghost cell is not covered by water."""
        if self._ghost.size == 0:
            return None
        got = self.sph.sample(self._ghost_points,
                              ("density", "velocity", "internal_energy", "material"))
        bad = ~np.isfinite(got["density"]) | (got["material"] != self.water)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            self._problem = (f"FV ghost cell at {np.round(self._ghost_points[i], 6).tolist()} "
                             "is not covered by SPH water (products or a gap in the band)")
        # the ghost points lie in the mesh's canonical plane: the Cartesian velocity's
        # first ndim components are the mesh components there
        return (got["density"], got["velocity"][:, :self.fv.ndim], got["internal_energy"])

    def _fill(self, U, values):
        """Write the ghost cells (SPH values) and the inactive cells (water at rest) of the
        conservative array U (nvar, N0, N1, N2)."""
        flat = U.reshape(U.shape[0], -1)
        if self._inactive.size:
            flat[:, self._full_index[self._inactive]] = self._ambient[:, None]
        if values is None:
            return
        rho, vel, e = values
        cells = self._full_index[self._ghost]
        nd = self.fv.ndim
        flat[0, cells] = rho
        for d in range(nd):
            flat[1 + d, cells] = rho * vel[:, d]
        flat[nd + 1, cells] = rho * (e + 0.5 * (vel * vel).sum(axis=1))

    def _fv_values(self, U, points):
        """FV (rho, velocity (m, 3) Cartesian, e) at 3D points from the conservative array
        U (multilinear, as ``FVSolver.sample``)."""
        fv = self.fv
        m = fv.mesh
        coords = fv_sampling.solver_coordinates(points, m.geometry, m.ndim)
        grids = [np.ascontiguousarray(m.centres[d][m.lo[d]:m.hi[d]]) for d in range(3)]
        out = np.empty((len(points), fv_sampling.N_COLUMNS))
        fv_sampling.structured_samples(U, fv.ndim, m.lo, grids[0], grids[1], grids[2],
                                       coords, fv.kind, fv.params, out)
        vel = fv_sampling.cartesian_velocity(points, m.geometry,
                                             out[:, fv_sampling.U0:fv_sampling.U2 + 1])
        return out[:, fv_sampling.DENSITY], vel, out[:, fv_sampling.ENERGY]

    def _impose_buffers(self, U_start, U_end, theta):
        """Buffer particles take the FV values (1 - theta) U_start + theta U_end at their
        positions; their smoothing length follows their volume (Benz: h ~ V^(1/d))."""
        sph = self.sph
        s = sph.particles
        rows = sph.buffers
        if rows.size == 0:
            return
        points = _pad3(s.position[rows])
        rho, vel, e = self._fv_values(U_start, points)
        if theta > 0.0:
            rho1, vel1, e1 = self._fv_values(U_end, points)
            rho = (1.0 - theta) * rho + theta * rho1
            vel = (1.0 - theta) * vel + theta * vel1
            e = (1.0 - theta) * e + theta * e1
        s.density[rows] = rho
        s.velocity[rows] = vel[:, :sph.dim]
        s.internal_energy[rows] = e
        s.smoothing_length[rows] = sph.config.h_over_dx * self._particle_spacing(rows)
        sph.state_changed()

    def _stage_buffers(self, t, x, v, rho, e, h):
        """The SPH solver's buffer hook: the buffer rows of an RK stage at time t take the
        FV values interpolated in time between U (t0) and U1 (t0 + dt), at the stage
        positions."""
        sph = self.sph
        rows = sph.buffers
        theta = (t - (self._t1 - self._dt)) / self._dt
        points = _pad3(x[rows])
        r0, v0, e0 = self._fv_values(self._U_start, points)
        r1, v1, e1 = self._fv_values(self._U_end, points)
        rho[rows] = (1.0 - theta) * r0 + theta * r1
        v[rows] = ((1.0 - theta) * v0 + theta * v1)[:, :sph.dim]
        e[rows] = (1.0 - theta) * e0 + theta * e1
        volume = sph.particles.mass[rows] / rho[rows]
        if self.axisymmetric:
            spacing = np.sqrt(volume / (2.0 * np.pi * x[rows, 0]))
        else:
            spacing = volume ** (1.0 / sph.dim)
        h[rows] = sph.config.h_over_dx * spacing

    def _particle_spacing(self, rows):
        s = self.sph.particles
        volume = s.mass[rows] / s.density[rows]
        if self.axisymmetric:
            return np.sqrt(volume / (2.0 * np.pi * s.position[rows, 0]))
        return volume ** (1.0 / self.sph.dim)

    def _manage(self, create=True):
        """Delete particles beyond the SPH radius, create particles on the outer lattice
        where none is within ``create_distance`` spacings, set kinds by depth.  Every event
        follows from the positions, in a fixed order, so a resumed run repeats it."""
        sph = self.sph
        s = sph.particles
        band = self.band
        changed = False
        movable = s.kind != WALL
        depth = band.depth(_pad3(s.position))
        gone = movable & (depth >= band.sph_radius)
        if gone.any():
            s.remove(gone)
            self.deleted += int(gone.sum())
            changed = True
        if create and self.sites.size:
            tree = cKDTree(s.position[s.kind != WALL])
            distance, _ = tree.query(self.sites, k=1)
            new = self.sites[distance > self.create_distance * self.spacing]
            if new.size:
                self._create(new)
                changed = True
        movable = s.kind != WALL
        depth = band.depth(_pad3(s.position))
        kind = np.where(movable, np.where(depth < band.buffer_start, FLUID, BUFFER), s.kind)
        if changed or not np.array_equal(kind, s.kind):
            s.kind[:] = kind
            sph.particles_changed()

    def _create(self, positions):
        """New buffer particles of water at ``positions`` with the FV state there and the
        lattice's particle mass."""
        sph = self.sph
        rho, vel, e = self._fv_values(self.fv.U, _pad3(positions))
        dx = self.spacing
        if self.axisymmetric:
            mass = ring_mass(positions, rho, dx * dx)
        else:
            mass = rho * dx ** sph.dim
        sph.particles.add(position=positions, velocity=vel[:, :sph.dim], density=rho,
                          internal_energy=e, mass=mass,
                          smoothing_length=np.full(len(rho), sph.config.h_over_dx * dx),
                          material=self.water, kind=BUFFER)
        self.created += len(rho)

    def _mid_stage(self, U1, t1):
        """The FV solver's stage hook (module docstring, items 2 to 4); for "rk3" its second
        call, at t + dt/2, gives the ghost cells the mean of the SPH values at t and
        t + dt (second order in time, as the stage itself)."""
        self._stage += 1
        if self._stage == 2:
            if self._ghost_values is not None and self._ghost_start is not None:
                self._fill(U1, tuple(0.5 * (a + b) for a, b in
                                     zip(self._ghost_start, self._ghost_values)))
            else:
                self._fill(U1, self._ghost_values)
            return
        t0 = t1 - self._dt
        sph = self.sph
        self._t1 = t1
        if self._U_prev is not None:
            ratio = self._dt / self._dt_prev
            self._U_end = self._U_start + ratio * (self._U_start - self._U_prev)
        else:
            self._U_end = U1
        sph.buffer_hook = self._stage_buffers
        while True:
            remaining = t1 - sph.time
            if remaining <= 1e-9 * self._dt:
                break
            self._impose_buffers(self._U_start, self._U_end, (sph.time - t0) / self._dt)
            stable = sph.stable_dt()
            n = int(np.ceil(remaining / stable * (1.0 - 1e-12)))
            sph.advance(remaining / max(n, 1))
            self.sph_steps += 1
        sph.buffer_hook = None
        self._U_end = None
        sph.time = t1
        self._manage()
        self._ghost_values = self._sph_at_ghosts()
        self._fill(U1, self._ghost_values)

    # ---- protocol -----------------------------------------------------------------------
    def stable_dt(self):
        return self.fv.stable_dt()

    def advance(self, dt):
        fv = self.fv
        self._problem = None
        self._dt = float(dt)
        self._U_start = fv.U.copy()
        self._ghost_start = self._ghost_values
        self._stage = 0
        fv.stage_hook = self._mid_stage
        try:
            fv.advance(dt)
        finally:
            fv.stage_hook = None
        self._fill(fv.U, self._ghost_values)
        self._impose_buffers(fv.U, fv.U, 0.0)
        self._U_prev = self._U_start
        self._dt_prev = self._dt
        self.time = fv.time
        self.sph.time = self.time
        self.n_items = self.sph.n_items + fv.n_items

    def owns(self, points):
        """All True over the union of the regions (the FV mesh or the SPH coverage)."""
        pts = as_points(points)
        sph_side = self.band.depth(pts) < self.band.cut
        return np.where(sph_side, self.sph.owns(pts), self.fv.owns(pts))

    def sample(self, points, names=("pressure",)):
        """Fields at 3D points from whichever region owns each: SPH below the band's
        accounting cut, FV at or above it."""
        names = check_names(names)
        pts = as_points(points)
        sph_side = self.band.depth(pts) < self.band.cut
        out = {}
        parts = {}
        if sph_side.any():
            parts[True] = self.sph.sample(pts[sph_side], names)
        if (~sph_side).any():
            parts[False] = self.fv.sample(pts[~sph_side], names)
        for name in names:
            first = next(iter(parts.values()))[name]
            full = np.empty((len(pts),) + first.shape[1:], dtype=first.dtype)
            for side, got in parts.items():
                full[sph_side if side else ~sph_side] = got[name]
            out[name] = full
        return out

    def probe(self, points):
        return self.sample(points, ("pressure",))["pressure"]

    def fields(self):
        """Two grids: the particles and the FV cells, these with ``active`` (1 where the
        FV solves, 0 under the SPH region: ghost and inactive cells, whose values are the
        SPH's and the ambient water's) to threshold on in ParaView."""
        fv = dict(self.fv.fields())
        fv["active"] = self.fv.active.ravel().astype(np.int32)
        return GridSet(particles=self.sph.fields(), fv=fv)

    def is_sound(self, min_pressure):
        return (self.health() is None and self.sph.is_sound(min_pressure)
                and self.fv.health() is None)

    def health(self):
        if getattr(self, "_problem", None):
            return self._problem
        problem = self._products_in_band()
        if problem:
            return problem
        return self.sph.health() or self.fv.health()

    def _products_in_band(self):
        """A message when a particle of another material than water comes within a kernel
        support of the FV ghost cells (the band carries water only)."""
        s = self.sph.particles
        other = np.flatnonzero((s.material != self.water) & (s.kind != WALL))
        if other.size == 0:
            return None
        depth = self.band.depth(_pad3(s.position[other]))
        reach = depth + SUPPORT * s.smoothing_length[other]
        if reach.max() < self.band.fv_inner:
            return None
        i = other[int(np.argmax(reach))]
        needed = self.band.sph_radius + (reach.max() - self.band.fv_inner)
        return (f"detonation products (particle {int(s.id[i])} at depth {depth.max():.4g} m) "
                f"reached the SPH-FV band at {self.band.fv_inner:.4g} m: set sph_radius to "
                f"at least {1.5 * needed:.4g} m")

    def diagnostics(self):
        """Coupled totals over the partition at ``band.cut`` (SPH fluid particles below,
        FV cells at or above), and each part's own."""
        sph = self.sph
        s = sph.particles
        fl = sph.fluid
        below = fl[self.band.depth(_pad3(s.position[fl])) < self.band.cut]
        m = s.mass[below]
        v = s.velocity[below]
        sph_mass = float(m.sum())
        sph_mom = np.zeros(3)
        sph_mom[:sph.dim] = (m[:, None] * v).sum(axis=0)
        sph_energy = float(np.sum(m * (s.internal_energy[below] + 0.5 * (v * v).sum(axis=1))))
        fv = self.fv
        mesh = fv.mesh
        vol = mesh.cell_volumes()
        depth = self.band.depth(mesh.cell_positions())
        outside = depth >= self.band.cut
        inner = mesh.interior(fv.U).reshape(fv.nvar, -1)
        w = vol * outside
        fv_mass = float(inner[0] @ w)
        fv_mom = np.zeros(3)
        for d in range(fv.ndim):
            fv_mom[d] = inner[1 + d] @ w
        if self.axisymmetric or mesh.geometry != "planar":
            fv_mom[:] = 0.0  # radial momentum has no total; the axial one is kept below
            if mesh.geometry == "axisymmetric":
                fv_mom[1] = inner[2] @ w
        fv_energy = float(inner[fv.ndim + 1] @ w)
        if self.axisymmetric:
            sph_mom[0] = 0.0
        out_mass = float(fv.outflow[0])
        out_energy = float(fv.outflow[fv.ndim + 1])
        mass = sph_mass + fv_mass
        energy = sph_energy + fv_energy
        return {"mass": mass, "momentum": (sph_mom + fv_mom).tolist(),
                "energy": energy, "sph_mass": sph_mass, "fv_mass": fv_mass,
                "sph_energy": sph_energy, "fv_energy": fv_energy,
                "outflow_mass": out_mass, "outflow_energy": out_energy,
                "accounted_mass": mass + out_mass, "accounted_energy": energy + out_energy,
                "particles_created": self.created, "particles_deleted": self.deleted,
                "sph_steps": self.sph_steps}

    def get_state(self):
        out = {"time": self.time, "coupler/created": self.created,
               "coupler/deleted": self.deleted, "coupler/sph_steps": self.sph_steps}
        if self._U_prev is not None:
            out["coupler/U_prev"] = self._U_prev.copy()
            out["coupler/dt_prev"] = self._dt_prev
        out.update({f"sph/{k}": v for k, v in self.sph.get_state().items()})
        out.update({f"fv/{k}": v for k, v in self.fv.get_state().items()})
        return out

    def set_state(self, state):
        self.sph.set_state({k[4:]: v for k, v in state.items() if k.startswith("sph/")})
        self.fv.set_state({k[3:]: v for k, v in state.items() if k.startswith("fv/")})
        self.time = float(state["time"])
        self.created = int(state["coupler/created"])
        self.deleted = int(state["coupler/deleted"])
        self.sph_steps = int(state["coupler/sph_steps"])
        if "coupler/U_prev" in state:
            self._U_prev = np.array(state["coupler/U_prev"], dtype=float)
            self._dt_prev = float(state["coupler/dt_prev"])
        else:
            self._U_prev = self._dt_prev = None
        self.n_items = self.sph.n_items + self.fv.n_items
        # the ghost cells of U were written before the checkpoint; the next step's stage
        # hook samples the particles again
        self._ghost_values = None
