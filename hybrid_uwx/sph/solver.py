"""The weakly/fully compressible delta+-SPH solver (state in, rates out, stepped here).

One evaluation of the right-hand side (``_evaluate``):
  1. image particles for periodic axes and symmetry planes (``neighbours.build_images``);
  2. one neighbour search for the fluid particles and the ghosts' mirror points (at the
     step's first evaluation, each support widened by its particle's skin; the step's
     later evaluations take those lists again while no pair can have come into reach,
     ``_pair_lists``);
  3. equations of state for the fluid; wall ghosts take MLS-interpolated values;
  4. renormalisation matrices and the free-surface indicator (``operators``, each pair
     visited once: ``renormalised_gradients_pairs``);
  5. renormalised density gradient and indicator gradient;
  6. the pair loop of ``equations.fluid_rates_pairs`` (each pair once, in (r, z) too).

Time integration: a two-stage, second-order, symplectic predictor-corrector (the
Stormer-Verlet scheme as used by DualSPHysics; Monaghan 2005 for SPH):
  x, u, rho, e -> half step with the rates at t_n; rates at t_{n+1/2};
  u_{n+1} = u_n + dt a_{n+1/2}; x_{n+1} = x_{n+1/2} + dt/2 u_{n+1};
  rho_{n+1} = rho_n + dt Drho_{n+1/2}; e_{n+1} = e_n + dt De_{n+1/2}.
For a linear oscillator its update matrix has determinant one (no artificial growth or
decay), and its order is checked by the acoustic-pulse convergence test.
Or (``time_scheme = "rk4"``, the UNDEX cases' default) the classic four-stage Runge-Kutta
scheme, as in the delta+-SPH papers (Antuono et al. 2012; Sun et al. 2017), on the same
state (x, u, rho, e, h): four evaluations a step instead of two, fourth order in dt
(``tests/test_time_integration.py``), and in the shock runs stable up to cfl 1.  There
(3D octant, 3 mm, 9 r0) the two-stage scheme at cfl 0.3 reads the peak 0.28 points below
its converged-step value, RK4 at cfl 0.6 (the same number of evaluations) 0.04 points
above it (``validation/undex_shock/RESULTS.md``).

Time step (Monaghan 1992; Monaghan 2005): dt = min(cfl min_i h_i / (c_i + |u_i| + 0.6
(alpha c_i + beta mu_i)), 0.25 min_i sqrt(h_i/|a_i|)), with each particle's own sound
speed, so that the step follows the fastest material (detonation products at 5-7 km/s).

Artificial viscosity (``viscosity_form``): "monaghan" (default), the pair term of
``equations``; or "bulk", a scalar viscous pressure added to the pressure of the pair sums,
      q_i = rho_i (beta (h_i D_i)^2 - alpha c_i h_i D_i)   where D_i < 0, else 0,
with D_i the corrected velocity divergence (as ``operators.corrected_divergence``, taken
in the renormalisation pass of ``operators.renormalised_gradients``; plus u_r/r in
(r, z)), the von Neumann-Richtmyer (1950) form with the linear term of Landshoff (1955),
the bulk viscosity of Lagrangian hydrocodes.  Its continuum viscosity for a compression
is alpha c h in every dimension and in (r, z) alike (no lattice or dimension factor: D_i
is exact for linear flow), it acts on compression only (rigid motion and shear give
D_i = 0), and it enters the momentum and energy sums exactly as the pressure does, so
momentum and energy stay conserved; with the corrected force its heating is exactly
-(q_i/rho_i) D_i >= 0 on every particle.  Wall ghosts carry q = 0.  The Monaghan term's
compression viscosity is 3/(2(d + 2)) alpha c h, so bulk alpha = 0.3 matches Monaghan
alpha = 1 in 3D (and in (r, z), where the Monaghan term is scaled by 4/5), 0.375 in 2D.
Its time step uses mu_i = h_i |D_i| in the formula above.

Multi-material runs: every particle carries a material index into ``Materials`` (its own
EOS, reference sound speed and, for the sponge, ambient state) and its own mass.  The
pressure, viscous and divergence terms act between all pairs (the materials push on each
other); the delta-SPH diffusion and the density gradient it uses are same-material only
(see ``equations``), so no mass diffuses across an interface.

Variable smoothing length (``variable_h``): Benz (1990), dh_i/dt = -(h_i/(d rho_i))
drho_i/dt, integrated with the other variables by the step's scheme, the change per step
capped at ``max_h_change`` (docs/theory.md); the neighbour search uses each particle's
h.  In (r, z) h follows the volumetric density, h ~ rho^(-1/3).

Coordinates: Cartesian (1D/2D/3D) or axisymmetric (``coordinates = "axisymmetric"``, 2D
(r, z), particles are rings; the formulation and the axis treatment are in
``sph.axisymmetric``): the same evaluation with the meridian areas A_j as the weights, the
hoop terms in the pair loop, mirror images across the axis r = 0 and reflection there.

Far field: symmetry planes (``mirror_lo``/``mirror_hi``) by mirror images, with particles
that cross one reflected back where ``reflect_at_mirrors`` is set; optionally an
absorbing sponge layer (``sponge_width`` > 0, ``far_field``) on the remaining faces, or on a
sphere of radius ``sponge_radius`` about ``sponge_centre``.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from ..eos.core import pressure as eos_pressure, pressure_and_sound_speed
from . import axisymmetric, far_field, operators, shifting, particle_checks
from .adaptive_search import find_neighbours_adaptive
from .equations import fluid_rates_pairs, inverse_kernel_values
from .kernels import SUPPORT
from .neighbours import build_images, find_neighbours, pair_chunks, spatial_order
from .particles import BUFFER, FLUID, WALL, ParticleSet
from .sampling import COVERAGE, fit_at_points
from .walls import limit_shift_at_walls, mls_interpolate, wall_planes
from ..core.coordinates import SCALARS, as_points, cartesian_velocity, check_names, \
    solver_coordinates
from numba import njit, prange

# relative widening of the supports in the pair lists kept for a step's later stages: every
# particle's support by PAIR_SKIN, plus SKIN_MARGIN times what the particle moved and grew in
# the last step (in units of its h), at most MAX_SKIN in all (``_pair_lists``)
PAIR_SKIN = 0.05
SKIN_MARGIN = 1.5
MAX_SKIN = 1.0
# sampling at up to this many points first keeps the particles near them (gauges)
FEW_POINTS = 64


@njit(cache=True, parallel=True)
def _equation_of_state(material, kinds, params, rho, e, p, c):
    for i in prange(rho.shape[0]):
        m = material[i]
        p[i], c[i] = pressure_and_sound_speed(kinds[m], params[m], rho[i], e[i])


@njit(cache=True, parallel=True)
def _eos_pressure(material, kinds, params, rho, e, p):
    for i in prange(rho.shape[0]):
        m = material[i]
        p[i] = eos_pressure(kinds[m], params[m], rho[i], e[i])


@dataclass
class Materials:
    """Material table: EOS kind and parameter vector per material, its reference sound
    speed c0 [m/s] (for the delta+ Mach number), a name and, for the sponge layer, the
    ambient density [kg/m^3] and specific internal energy [J/kg] it relaxes to."""

    kinds: np.ndarray
    params: np.ndarray
    reference_sound_speed: np.ndarray
    names: list
    ambient_density: np.ndarray = None
    ambient_energy: np.ndarray = None


@dataclass
class SPHConfig:
    """Numerical parameters of an SPH run (all SI)."""

    dim: int
    domain_lo: np.ndarray
    domain_hi: np.ndarray
    h_over_dx: float = 2.0
    alpha: float = 0.1
    beta: float = 0.0
    delta: float = 0.1
    cfl: float = 0.25
    gravity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    shifting: bool = True
    shift_r: float = 0.2
    max_shift_fraction: float = 0.1
    no_slip: bool = False
    periodic: tuple = (False, False, False)
    mirror_lo: tuple = (False, False, False)
    mirror_hi: tuple = (False, False, False)
    # reflect fluid particles that cross a mirror plane back (``_reflect_at_mirror_planes``)
    reflect_at_mirrors: bool = False
    variable_h: bool = False
    max_h_change: float = 0.1
    sponge_width: float = 0.0
    sponge_strength: float = 10.0
    sponge_radius: float = 0.0
    sponge_centre: np.ndarray = field(default_factory=lambda: np.zeros(3))
    coordinates: str = "cartesian"
    seed: int = 0
    axis_floor: float = 0.25
    corrected_force: bool = False
    viscosity_form: str = "monaghan"
    time_scheme: str = "verlet"
    background_pressure: float = 0.0
    interface_materials: tuple = ()
    gradient_material: int = -1
    tensile_control: bool = False
    own_phase_correction: bool = False
    cavitation_pressure: float = -math.inf

    @property
    def axisymmetric(self):
        return self.coordinates == "axisymmetric"

    @property
    def viscosity_scale(self):
        """Factor on alpha and beta in the pair loop: 4/5 in (r, z), 1 otherwise.  The
        continuum limit of the Monaghan term for a compression u_x(x) is the viscosity
        (3/(2(d + 2))) alpha c h, whatever the kernel (the angular mean of n_x^4 is
        3/(d(d + 2)) and the integral of r dW/dr is -d), so the meridian-plane (d = 2)
        sums would be 5/4 as viscous as a 3D run with the same alpha and h; scaled, the
        axisymmetric run discretises the same equations as the 3D one."""
        return 0.8 if self.axisymmetric else 1.0


@njit(cache=True, parallel=True)
def _near_any(x, targets, radius):
    """Mask of the rows of x (n, d) within ``radius`` of any row of targets (t, d)."""
    n = x.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    r2 = radius * radius
    for i in prange(n):
        for t in range(targets.shape[0]):
            d2 = 0.0
            for a in range(x.shape[1]):
                q = x[i, a] - targets[t, a]
                d2 += q * q
            if d2 < r2:
                out[i] = True
                break
    return out


def _mirrored_points(points, lo, hi, mirror_lo, mirror_hi):
    """The points and their reflections in every combination of the active mirror planes
    (an image of a particle reaches a point only if the particle is as near the point's
    reflection)."""
    out = [points]
    for a in range(points.shape[1]):
        more = []
        for q in out:
            if mirror_lo[a]:
                r = q.copy()
                r[:, a] = 2.0 * lo[a] - r[:, a]
                more.append(r)
            if mirror_hi[a]:
                r = q.copy()
                r[:, a] = 2.0 * hi[a] - r[:, a]
                more.append(r)
        out += more
    return np.concatenate(out)


def _pad3(a, fill=0.0):
    out = np.full((a.shape[0], 3), fill)
    out[:, :a.shape[1]] = a
    return out


class SPHSolver:
    """delta+-SPH solver for fluid particles with wall ghosts (see the module docstring).

    ``mirror`` (n, d) holds each wall ghost's mirror point and ``flip`` (n, d) the sign of
    each velocity component given to it (ignored for fluid particles).
    """

    def __init__(self, particles: ParticleSet, materials: Materials, config: SPHConfig,
                 mirror=None, flip=None):
        self.materials = materials
        if config.viscosity_form not in ("monaghan", "bulk"):
            raise ValueError('viscosity_form must be "monaghan" or "bulk"')
        if config.time_scheme not in ("verlet", "rk4"):
            raise ValueError(f"time_scheme must be 'verlet' or 'rk4', got "
                             f"{config.time_scheme!r}")
        if config.coordinates not in ("cartesian", "axisymmetric"):
            raise ValueError(f"coordinates must be 'cartesian' or 'axisymmetric', got "
                             f"{config.coordinates!r}")
        if config.axisymmetric:
            axisymmetric.check_config(config)
            # the axis is a mirror face: images at (-r, z) with u_r -> -u_r
            mirror_lo = list(config.mirror_lo)
            mirror_lo[axisymmetric.RADIUS] = True
            config.mirror_lo = tuple(mirror_lo)
        self.config = config
        self.dim = particles.dim
        self._geometry = "axisymmetric" if config.axisymmetric else "planar"
        dim = self.dim
        # what the solver keeps per particle, beside the state, in the set's registry:
        # each wall ghost's mirror point and the sign given to each velocity component
        # there (ignored for other kinds), the free-surface indicator of the last
        # evaluation (1 = interior), and |displacement| + growth of h over the last step
        # (the pair skins)
        particles.register("mirror", 0.0, (dim,), values=mirror)
        particles.register("flip", 1.0, (dim,), values=flip)
        particles.register("indicator", 1.0)
        particles.register("excursion", 0.0)
        particles.rng = np.random.default_rng(config.seed)
        self.particles = particles
        self.time = 0.0
        self.step = 0
        self.mirror_reflections = 0
        self._stage1 = None
        self._pairs = None
        self._fields = None
        # ``buffer_hook(t, x, v, rho, e, h)``, when set, writes the buffer particles' rows
        # of the stage arrays at the stage time t (their values are imposed from outside,
        # a coupling's: held over a step instead, they lag the outside solution by half a
        # step, and a wave crossing into the outside sends back a part of it)
        self.buffer_hook = None
        # pairs in the lists of every evaluation so far (benchmarks)
        self.pair_count_total = 0
        self._gravity = np.zeros(3)
        self._gravity[:self.dim] = np.asarray(config.gravity, float)[:self.dim]
        self._reorder()

    @property
    def n_items(self):
        return self.particles.n

    # ------------------------------------------------------------------ state handling
    def _reorder(self):
        """Sort particles by cell so that neighbours are close in memory."""
        s = self.particles
        s.take(spatial_order(s.position, SUPPORT * s.smoothing_length.max()))
        self.particles_changed()

    def particles_changed(self):
        """Call after particles were added, removed, reordered or had their kind changed:
        the index arrays of the kinds (``fluid``, ``ghosts``, ``buffers``) are found again
        and every cache of the old set is dropped.  ``_sel`` selects the fluid rows in
        numpy expressions: a slice (views, no copies) when every particle is fluid, as in
        the free-field shock runs, else the index array."""
        kind = self.particles.kind
        self.fluid = np.flatnonzero(kind == FLUID)
        self.ghosts = np.flatnonzero(kind == WALL)
        self.buffers = np.flatnonzero(kind == BUFFER)
        self._sel = slice(None) if self.fluid.size == kind.size else self.fluid
        # the rows whose pressure follows from their own state (all but wall ghosts)
        self._eos_rows = np.flatnonzero(kind != WALL)
        self._stage1 = None
        self._pairs = None
        self._fields = None

    def state_changed(self):
        """Call after values of existing particles were set from outside (a coupling's
        buffer particles): the cached rates and fields of the old values are dropped, the
        pair lists kept."""
        self._stage1 = None
        self._fields = None

    def get_state(self):
        out = self.particles.get_state("particles/")
        out.update({"time": self.time, "step": self.step,
                    "mirror_reflections": self.mirror_reflections})
        return out

    def set_state(self, data):
        self.particles = ParticleSet.from_state(data, "particles/")
        self.time = float(data["time"])
        self.step = int(data["step"])
        self.mirror_reflections = int(data.get("mirror_reflections", 0))
        self.particles_changed()

    # ------------------------------------------------------------------ evaluation
    def _pair_lists(self, x, h, reuse):
        """Images (source index, sign, positions), the 3-column positions of particles
        and images, and the neighbour lists of the fluid particles and the ghosts' mirror
        points among them.

        The first evaluation of a step searches with every support widened by its own
        skin, h_i (1 + s_i), and keeps the lists; the step's later evaluations (``reuse``)
        take them again, with the images moved with their sources, when no pair can have
        come into reach since: every particle's displacement plus the growth of its h
        stays within the skin of its own support (``particle_checks.within_skin``).  Pairs
        beyond the support carry zero kernel weight in every pair loop, so the lists only
        have to hold all pairs.  The skin s_i is PAIR_SKIN plus SKIN_MARGIN times the
        particle's excursion over the last step (|x_new - x_old| + the growth of h) over
        its h, at most MAX_SKIN: the few fast particles (detonation products, whose h also
        grows) get the room their next step needs, so the four RK4 stages keep one list,
        while the slow bulk keeps the narrow base skin and short lists."""
        cfg = self.config
        dim = self.dim
        kept = self._pairs
        if reuse and kept is not None:
            x0, h0, skin, src, img_sign, img_shift, offsets, neighbours = kept
            if particle_checks.within_skin(x, x0, h, h0, skin):
                img_pos = x[src] * img_sign + img_shift
                X = np.concatenate([_pad3(x), _pad3(img_pos)])
                return src, img_sign, img_pos, X, offsets, neighbours
        skin = np.minimum(PAIR_SKIN + SKIN_MARGIN * self.particles.excursion / h, MAX_SKIN)
        widened = h * (1.0 + skin)
        has_images = any(cfg.periodic[:dim]) or any(cfg.mirror_lo[:dim]) \
            or any(cfg.mirror_hi[:dim])
        if has_images:
            src, img_pos, img_sign = build_images(
                x, cfg.domain_lo[:dim], cfg.domain_hi[:dim], cfg.periodic[:dim],
                cfg.mirror_lo[:dim], cfg.mirror_hi[:dim], SUPPORT * widened.max())
        else:
            src = np.zeros(0, dtype=np.int64)
            img_pos = np.zeros((0, dim))
            img_sign = np.ones((0, dim))
        fl = self.fluid
        gh = self.ghosts
        bf = self.buffers
        X = np.concatenate([_pad3(x), _pad3(img_pos)])
        H = np.concatenate([widened, widened[src]])
        # the lists of the fluid particles, then of the ghosts' mirror points, then of the
        # buffer particles (their renormalisation matrices, ``_source_corrections``)
        if gh.size or bf.size:
            queries = np.concatenate([X[fl], _pad3(self.particles.mirror[gh]), X[bf]])
            qh = np.concatenate([widened[fl], widened[gh], widened[bf]])
        else:
            queries = X[:x.shape[0]]
            qh = widened
        offsets, neighbours = self._search(queries, qh, X, H)
        self._pairs = (x.copy(), h.copy(), skin, src, img_sign, img_pos - x[src] * img_sign,
                       offsets, neighbours)
        return src, img_sign, img_pos, X, offsets, neighbours

    def _evaluate(self, x, v, rho, e, h, want_shift=False, reuse=False):
        """Rates for the fluid particles at the real-particle fields (x, v, rho, e, h);
        ``reuse``: the pair lists of the step's first evaluation may serve."""
        cfg = self.config
        s = self.particles
        dim = self.dim
        n = s.n
        v3 = _pad3(v)
        mats = self.materials
        p = np.zeros(n)
        c = np.zeros(n)
        fl = self.fluid
        sel = self._sel
        if isinstance(sel, slice):
            _equation_of_state(s.material, mats.kinds, mats.params, rho, e, p, c)
        else:
            rows = self._eos_rows
            _equation_of_state(s.material[rows], mats.kinds, mats.params, rho[rows], e[rows],
                               p_f := np.empty(rows.size), c_f := np.empty(rows.size))
            p[rows] = p_f
            c[rows] = c_f
        if cfg.cavitation_pressure > -math.inf:
            # the one-fluid cavitation cut-off: no fluid holds a pressure below it
            np.maximum(p, cfg.cavitation_pressure, out=p)
        # images and neighbour lists: fluid targets first, then ghost mirror points
        src, img_sign, img_pos, X, offsets, neighbours = self._pair_lists(x, h, reuse)
        x3 = X[:n]  # the particles' rows (a view: read only)
        sign3 = np.ones((src.size, 3))
        sign3[:, :dim] = img_sign
        H = np.concatenate([h, h[src]])
        kind = np.concatenate([s.kind, s.kind[src]])
        material = np.concatenate([s.material, s.material[src]])
        mass = np.concatenate([s.mass, s.mass[src]])
        gh = self.ghosts
        mirror3 = _pad3(self.particles.mirror[gh])
        self.last_pair_count = int(offsets[-1])  # pairs of this evaluation (benchmarks)
        self.pair_count_total += self.last_pair_count
        nf = fl.size
        ng = gh.size
        fo = offsets[:nf + 1]
        go = offsets[nf:nf + ng + 1] - offsets[nf]
        gn = neighbours[offsets[nf]:offsets[nf + ng]]
        bo = offsets[nf + ng:] - offsets[nf + ng]
        bn = neighbours[offsets[nf + ng]:]

        def extend(a, sign=None):
            ext = a[src]
            if sign is not None:
                ext = ext * sign
            return np.concatenate([a, ext])

        if gh.size:
            RHO = extend(rho)
            V3 = extend(v3, sign3)
            E = extend(e)
            P = extend(p)
            C = extend(c)
            fields_ext = np.stack([RHO, P, E, C, V3[:, 0], V3[:, 1], V3[:, 2]], axis=1)
            interp = np.empty((gh.size, 7))
            mls_interpolate(go, gn, mirror3, h[gh], X, extend(self._weights(s.mass, rho, x)),
                            H, dim, kind == FLUID,
                            fields_ext, interp)
            rho_m, p_m, e_m, c_m = interp[:, 0], interp[:, 1], interp[:, 2], interp[:, 3]
            # ghosts with no fluid in reach keep the reference state
            empty = ~np.isfinite(rho_m)
            p_g = p_m + rho_m * ((x3[gh] - mirror3) @ self._gravity)
            rho_g = rho_m + (p_g - p_m) / np.maximum(c_m, 1e-30) ** 2
            vel = interp[:, 4:4 + dim]
            vel_g = -vel if cfg.no_slip else vel * self.particles.flip[gh]
            rho[gh] = np.where(empty, s.density[gh], rho_g)
            p[gh] = np.where(empty, 0.0, p_g)
            e[gh] = np.where(empty, s.internal_energy[gh], e_m)
            c[gh] = np.where(empty, self.materials.reference_sound_speed[s.material[gh]], c_m)
            v[gh] = np.where(empty[:, None], 0.0, vel_g)
            v3[gh] = _pad3(v[gh])
        RHO = extend(rho)
        V3 = extend(v3, sign3)
        # the pair sums take the pressure above the background: a free surface then holds
        # the background pressure, and a uniform state at it stays at rest
        P = extend(p - cfg.background_pressure if cfg.background_pressure else p)
        C = extend(c)
        volume = extend(self._weights(s.mass, rho, x))
        # mass in the artificial viscosity: planar (areal) mass in (r, z)
        visc_mass = RHO * volume if cfg.axisymmetric else mass
        targets = fl
        correction = np.empty((nf, 3, 3))
        indicator = np.empty(nf)
        # one pass: L, lambda, <grad rho>^L (same material) and, for shifting, the
        # gradient of the previous evaluation's lambda (its normal direction)
        g_f = np.empty((nf, 3))
        grad_lam = np.empty((nf, 3))
        LAM = extend(self.particles.indicator)
        bulk = cfg.viscosity_form == "bulk"
        div = np.empty(nf)
        # the pair loops visit each pair of fluid particles once
        target_of = np.full(X.shape[0], -1, dtype=np.int64)
        target_of[targets] = np.arange(nf)
        chunks = pair_chunks(fo, neighbours, target_of)
        operators.renormalised_gradients_pairs(targets, target_of, chunks, fo, neighbours, X,
                                               volume, H, dim, material, RHO, LAM, want_shift,
                                               correction, indicator, g_f, grad_lam, V3, bulk,
                                               div)
        if cfg.own_phase_correction and cfg.gradient_material >= 0:
            # the dense phase at the interface: L (and its density gradient) over its own
            # phase (``operators.own_phase_corrections``)
            operators.own_phase_corrections(targets, fo, neighbours, X, volume, H, dim,
                                            material, RHO, cfg.gradient_material, correction,
                                            g_f)
        if isinstance(sel, slice):
            grad_rho = g_f
        else:
            grad_rho = np.zeros((n, 3))
            grad_rho[fl] = g_f
        GRAD = extend(grad_rho, sign3)
        # wall ghosts and buffer particles take the target's own density gradient
        own_gradient = kind == FLUID
        drho = np.empty(nf)
        dv = np.empty((nf, 3))
        de = np.empty(nf)
        shift_sum = np.empty((nf, 3))
        max_mu = np.empty(nf)
        spacing = h[sel] / cfg.h_over_dx
        alpha_pairs = cfg.alpha * cfg.viscosity_scale
        beta_pairs = cfg.beta * cfg.viscosity_scale
        bulk_mu = None
        if bulk:
            q, bulk_mu = self._bulk_viscous_pressure(div, x3, v3, rho, c, h)
            q_all = np.zeros(n)
            q_all[fl] = q
            P = P + extend(q_all)
            alpha_pairs = beta_pairs = 0.0
        P_self = P
        if cfg.tensile_control:
            P_self = self._tensile_control(P, targets, material, indicator)
        if cfg.corrected_force:
            source_correction = self._source_corrections(correction, src, sign3, go, gn,
                                                         mirror3, h, X, volume, H, kind,
                                                         bo, bn, material)
        else:
            source_correction = np.zeros((1, 3, 3))
        fluid_rates_pairs(targets, target_of, chunks, fo, neighbours, X, V3, RHO, 1.0 / RHO,
                          visc_mass, volume, P, P_self, C, H, material, correction,
                          source_correction,
                          cfg.corrected_force, GRAD, own_gradient, dim, alpha_pairs, beta_pairs,
                          cfg.delta, self._gravity, inverse_kernel_values(spacing, h[sel], dim),
                          cfg.shift_r, want_shift, cfg.axisymmetric, cfg.axis_floor,
                          cfg.gradient_material, drho, dv, de, shift_sum, max_mu)
        if cfg.sponge_width > 0.0:
            self._sponge(x3, v3, rho, e, drho, dv, de)
        walls = None
        if gh.size and want_shift:
            # the wall planes near each fluid particle, for the shifting limit (``_shift``)
            walls = (fo, neighbours, wall_planes(s.position, s.mirror, s.flip, s.kind, WALL,
                                                 src, img_sign, img_pos))
        if bulk_mu is not None:
            max_mu = bulk_mu
        rates = {"drho": drho, "dv": dv[:, :dim], "de": de, "p": p, "c": c, "max_mu": max_mu,
                 "walls": walls}
        if cfg.variable_h:
            # Benz (1990): dh/dt = -(h / (d rho)) drho/dt.  In (r, z) rings follow the
            # volumetric density, h ~ rho^(-1/3) (sph.axisymmetric): the meridian-area
            # form h ~ (r rho)^(-1/2) diverges for a ring drifting to the axis
            benz_dim = 3 if cfg.axisymmetric else dim
            rates["dh"] = -h[sel] / (benz_dim * rho[sel]) * drho
        self.particles.indicator[sel] = indicator
        if want_shift:
            rates.update(indicator=indicator, grad_indicator=grad_lam, shift_sum=shift_sum)
            if cfg.interface_materials:
                rates["interface"] = (fo, neighbours, X, volume, H, material)
        return rates

    def _tensile_control(self, P, targets, material, indicator):
        """The pressures the targets put into their own side of the pair force under the
        tensile-instability control of Sun et al. (2018, Comput. Phys. Commun. 224:63): a
        particle of a sum-form material (not ``gradient_material``) whose pair pressure
        (above the background) is negative and that lies inside the fluid (free-surface
        indicator above ``LAMBDA_SURFACE``) takes -(p_b - p_a) grad W instead of
        -(p_a + p_b) grad W, the difference form, which has no tensile instability
        (``SPHConfig.tensile_control``); -p_a in its entry here does that.  Free-surface
        particles keep the sum form, which holds the background pressure beyond them."""
        cfg = self.config
        own = P[targets]
        tension = ((own < 0.0) & (indicator > shifting.LAMBDA_SURFACE)
                   & (material[targets] != cfg.gradient_material))
        if not tension.any():
            return P
        out = P.copy()
        out[targets[tension]] = -own[tension]
        return out

    def _bulk_viscous_pressure(self, div, x3, v3, rho, c, h):
        """Bulk artificial viscosity of the fluid particles (module docstring):
        q_i = rho_i (beta (h_i D_i)^2 - alpha c_i h_i D_i) where D_i < 0, with D_i the
        corrected divergence ``div`` of the renormalisation pass (plus u_r/r in (r, z));
        returns q and mu_i = h_i |D_i| of compressing particles for the time step."""
        cfg = self.config
        fl = self._sel
        if cfg.axisymmetric:
            div += v3[fl, 0] / np.maximum(x3[fl, 0], cfg.axis_floor * h[fl])
        hd = h[fl] * np.minimum(div, 0.0)
        return rho[fl] * (cfg.beta * hd * hd - cfg.alpha * c[fl] * hd), -hd

    def _source_corrections(self, correction, src, sign3, ghost_offsets, ghost_neighbours,
                            mirror3, h, X, volume, H, kind, buffer_offsets, buffer_neighbours,
                            material):
        """Renormalisation matrix L of every source of the pair loop: fluid particles their
        own; buffer particles their own too, from their own lists (with a full support
        they balance a uniform pressure on the fluid next to them as fluid would: the
        identity there leaves a net force of the order p (L - 1) that sets a band at rest
        in motion); a wall ghost the L interpolated at its mirror point and reflected
        across the wall, so that a uniform pressure is balanced at walls; images their
        source's reflected S L S (S = diag(sign))."""
        gh = self.ghosts
        bf = self.buffers

        def reflect(a, signs):
            return a * signs[:, :, None] * signs[:, None, :]

        if self.fluid.size == self.particles.n:
            # every particle is fluid, in order: the sources are L and its images
            return np.concatenate([correction, reflect(correction[src], sign3)])
        full = np.broadcast_to(np.eye(3), (self.particles.n, 3, 3)).copy()
        full[self.fluid] = correction
        if bf.size:
            nb = bf.size
            l_bf = np.empty((nb, 3, 3))
            unused = np.empty((nb, 3))
            operators.renormalised_gradients(
                bf, buffer_offsets, buffer_neighbours, X, volume, H, self.dim, material,
                volume, volume, False, l_bf, np.empty(nb), unused, np.empty((nb, 3)),
                np.zeros((X.shape[0], 3)), False, np.empty(nb))
            full[bf] = l_bf
        if not gh.size:
            return np.concatenate([full, reflect(full[src], sign3)])
        # the ghosts' own entries are excluded from the interpolation (fluid sources)
        sources = np.concatenate([full, reflect(full[src], sign3)]).reshape(-1, 9)
        l_gh = np.empty((gh.size, 9))
        mls_interpolate(ghost_offsets, ghost_neighbours, mirror3, h[gh], X, volume, H,
                        self.dim, kind == FLUID, sources, l_gh)
        flip3 = np.ones((gh.size, 3))
        flip3[:, :self.dim] = self.particles.flip[gh]
        l_gh = reflect(l_gh.reshape(-1, 3, 3), flip3)
        ok = np.all(np.isfinite(l_gh), axis=(1, 2))
        full[gh[ok]] = l_gh[ok]
        return np.concatenate([full, reflect(full[src], sign3)])

    def _weights(self, mass, density, positions):
        """SPH weights of real particles: m/rho, or the meridian areas m/(2 pi r rho)
        (images take the weight of the particle they copy)."""
        if self.config.axisymmetric:
            return axisymmetric.meridian_area(mass, density, positions[:, 0])
        return mass / density

    def _search(self, qx, qh, sx, sh):
        """Neighbour lists; with a variable h, cells sized for the typical, not the
        largest, smoothing length (``adaptive_search``)."""
        if self.config.variable_h:
            return find_neighbours_adaptive(qx, qh, sx, sh)
        return find_neighbours(qx, qh, sx, sh)

    def _sponge(self, x3, v3, rho, e, drho, dv, de):
        """Relaxation to ambient in the absorbing layer (``far_field``), added in place."""
        cfg = self.config
        mats = self.materials
        dim = self.dim
        absorb_lo = np.array([not (cfg.periodic[a] or cfg.mirror_lo[a]) for a in range(3)])
        absorb_hi = np.array([not (cfg.periodic[a] or cfg.mirror_hi[a]) for a in range(3)])
        rate_max = cfg.sponge_strength * np.asarray(mats.reference_sound_speed, float) \
            / cfg.sponge_width
        far_field.sponge_rates(self.fluid, x3, v3, rho, e, self.particles.material,
                               np.asarray(mats.ambient_density, float),
                               np.asarray(mats.ambient_energy, float),
                               np.asarray(cfg.domain_lo, float), np.asarray(cfg.domain_hi, float),
                               absorb_lo, absorb_hi, np.asarray(cfg.sponge_centre, float),
                               float(cfg.sponge_radius), float(cfg.sponge_width), rate_max,
                               dim, drho, dv, de)

    def _new_smoothing_length(self, h, rate, dt):
        """h + dt dh/dt with the relative change capped at max_h_change."""
        cap = self.config.max_h_change
        return h * np.clip(1.0 + dt * rate / h, 1.0 - cap, 1.0 + cap)

    # ------------------------------------------------------------------ protocol
    def _first_stage(self):
        if self._stage1 is None:
            s = self.particles
            self._stage1 = self._evaluate(s.position.copy(), s.velocity.copy(),
                                          s.density.copy(), s.internal_energy.copy(),
                                          s.smoothing_length.copy())
        return self._stage1

    def stable_dt(self):
        r = self._first_stage()
        cfg = self.config
        fl = self.fluid
        h = self.particles.smoothing_length
        scale = cfg.viscosity_scale if cfg.viscosity_form == "monaghan" else 1.0
        alpha = cfg.alpha * scale
        beta = cfg.beta * scale
        bound, acc = particle_checks.step_bound(fl, h, r["c"], self.particles.velocity, r["max_mu"],
                                             r["dv"], alpha, beta)
        dt_cv = cfg.cfl * bound
        dt_f = 0.25 * np.sqrt(h[self._sel].min() / acc) if acc > 0 else np.inf
        return float(min(dt_cv, dt_f))

    def advance(self, dt):
        if self.config.time_scheme == "rk4":
            self._advance_rk4(dt)
            return
        s = self.particles
        fl = self._sel
        r1 = self._first_stage()
        x_start = s.position.copy()
        h_start = s.smoothing_length.copy()
        x = s.position.copy()
        v = s.velocity.copy()
        rho = s.density.copy()
        e = s.internal_energy.copy()
        h = s.smoothing_length.copy()
        half = 0.5 * dt
        bf = self.buffers
        x[fl] += half * s.velocity[fl]
        x[bf] += half * s.velocity[bf]
        v[fl] += half * r1["dv"]
        rho[fl] += half * r1["drho"]
        e[fl] += half * r1["de"]
        if self.config.variable_h:
            h[fl] = self._new_smoothing_length(h[fl], r1["dh"], half)
        if self.buffer_hook is not None and bf.size:
            self.buffer_hook(self.time + half, x, v, rho, e, h)
        r2 = self._evaluate(x, v, rho, e, h, want_shift=self.config.shifting, reuse=True)
        new_v = s.velocity.copy()
        new_v[fl] = s.velocity[fl] + dt * r2["dv"]
        x[fl] += half * new_v[fl]
        s.density[fl] += dt * r2["drho"]
        s.internal_energy[fl] += dt * r2["de"]
        if self.config.variable_h:
            s.smoothing_length[fl] = self._new_smoothing_length(s.smoothing_length[fl],
                                                                r2["dh"], dt)
        s.velocity[fl] = new_v[fl]
        # ghosts keep the values interpolated at the half step (for output)
        gh = self.ghosts
        s.velocity[gh] = v[gh]
        s.density[gh] = rho[gh]
        s.internal_energy[gh] = e[gh]
        s.pressure[:] = r2["p"]
        if self.config.shifting:
            x[fl] += self._shift(r2, x)
        s.position[fl] = x[fl]
        s.position[bf] = x_start[bf] + dt * s.velocity[bf]
        self._finish_step(dt, x_start, h_start)

    def _finish_step(self, dt, x_start, h_start):
        s = self.particles
        self.particles.excursion = (np.sqrt(((s.position - x_start) ** 2).sum(axis=1))
                           + np.maximum(s.smoothing_length - h_start, 0.0))
        if self.config.axisymmetric:
            axisymmetric.reflect_at_axis(self.particles.position, self.particles.velocity)
        if self.config.reflect_at_mirrors:
            self.mirror_reflections += self._reflect_at_mirror_planes()
        self._wrap_periodic()
        self.time += dt
        self.step += 1
        self._reorder()

    def _advance_rk4(self, dt):
        """Classic RK4 on (x, u, rho, e, h): stages at t, t + dt/2 (twice) and t + dt,
        weights 1/6, 1/3, 1/3, 1/6.  h moves by the weighted mean of the stage rates,
        capped as in the two-stage scheme; shifting (when on) takes the first midpoint
        stage's sums, as the two-stage scheme takes its midpoint's; wall ghosts keep the
        values interpolated at the last stage (for output)."""
        s = self.particles
        fl = self._sel
        variable_h = self.config.variable_h
        start = (s.position.copy(), s.velocity.copy(), s.density.copy(),
                 s.internal_energy.copy(), s.smoothing_length.copy())
        x0, v0, rho0, e0, h0 = start
        rates = self._first_stage()
        stage_velocity = v0[fl]
        sums = [np.zeros_like(a[fl]) for a in start]
        shift_rates = None
        for fraction, weight in ((0.5, 1.0), (0.5, 2.0), (1.0, 2.0), (None, 1.0)):
            increments = [stage_velocity, rates["dv"], rates["drho"], rates["de"],
                          rates["dh"] if variable_h else None]
            for total, inc in zip(sums, increments):
                if inc is not None:
                    total += weight * inc
            if fraction is None:
                break
            step = fraction * dt
            x, v, rho, e, h = (a.copy() for a in start)
            x[fl] += step * stage_velocity
            x[self.buffers] += step * v0[self.buffers]
            v[fl] += step * rates["dv"]
            rho[fl] += step * rates["drho"]
            e[fl] += step * rates["de"]
            if variable_h:
                h[fl] = self._new_smoothing_length(h0[fl], rates["dh"], step)
            stage_velocity = v[fl]
            if self.buffer_hook is not None and self.buffers.size:
                self.buffer_hook(self.time + step, x, v, rho, e, h)
            want_shift = self.config.shifting and shift_rates is None
            rates = self._evaluate(x, v, rho, e, h, want_shift=want_shift, reuse=True)
            if want_shift:
                shift_rates = rates
        gh = self.ghosts
        s.velocity[gh] = v[gh]
        s.density[gh] = rho[gh]
        s.internal_energy[gh] = e[gh]
        sixth = dt / 6.0
        s.position[fl] = x0[fl] + sixth * sums[0]
        s.velocity[fl] = v0[fl] + sixth * sums[1]
        s.density[fl] = rho0[fl] + sixth * sums[2]
        s.internal_energy[fl] = e0[fl] + sixth * sums[3]
        if variable_h:
            s.smoothing_length[fl] = self._new_smoothing_length(h0[fl], sums[4] / 6.0, dt)
        s.pressure[:] = rates["p"]
        if shift_rates is not None:
            s.position[fl] += self._shift(shift_rates, s.position)
        s.position[self.buffers] = x0[self.buffers] + dt * v0[self.buffers]
        self._finish_step(dt, x0, h0)

    def _wrap_periodic(self):
        """Bring particles that crossed a periodic face back into [lo, hi)."""
        cfg = self.config
        for a in range(self.dim):
            if cfg.periodic[a]:
                lo, hi = cfg.domain_lo[a], cfg.domain_hi[a]
                col = self.particles.position[:, a]
                outside = (col < lo) | (col >= hi)
                if outside.any():
                    col[outside] = lo + np.mod(col[outside] - lo, hi - lo)

    def _shift(self, r, x):
        """delta+ displacement of the fluid particles from the half-step data, the
        particles being at ``x`` (n, d) before it; no shift brings a particle nearer than
        half a spacing to a wall (``walls.limit_shift_at_walls``)."""
        cfg = self.config
        fl = self._sel
        nf = self.fluid.size
        speed = np.linalg.norm(self.particles.velocity[fl], axis=1).max() if nf else 0.0
        c0 = self.materials.reference_sound_speed.max()
        coefficient = cfg.cfl * speed / c0
        mode = np.empty(nf, dtype=np.int64)
        normal = np.zeros((nf, 3))
        interface = np.zeros(nf, dtype=np.bool_)
        interface_normal = np.zeros((nf, 3))
        if cfg.interface_materials:
            offsets, neighbours, X, volume, H, material = r["interface"]
            shifting.interface_normals(self.fluid, offsets, neighbours, X, volume, H,
                                       np.isin(material, cfg.interface_materials), self.dim,
                                       interface, interface_normal)
        shifting.classify(r["indicator"], r["grad_indicator"], interface, interface_normal,
                          mode, normal)
        out = np.empty((nf, 3))
        h = self.particles.smoothing_length[fl]
        shifting.displacement(r["shift_sum"], h, coefficient, mode, normal,
                              h / cfg.h_over_dx, cfg.max_shift_fraction, out)
        if r["walls"] is not None:
            offsets, neighbours, planes = r["walls"]
            limit_shift_at_walls(self.fluid, offsets, neighbours, _pad3(x), *planes,
                                 0.5 * h / cfg.h_over_dx, out)
        return out[:, :self.dim]

    def fields(self):
        """Output fields of the current state (pressure from the EOS); computed once per
        state (the cache is dropped wherever the state changes, with ``_stage1``)."""
        if self._fields is not None:
            return self._fields
        s = self.particles
        fl = self._sel
        p = s.pressure.copy()
        if isinstance(fl, slice):
            _eos_pressure(s.material, self.materials.kinds, self.materials.params,
                          s.density, s.internal_energy, p)
        else:
            rows = self._eos_rows
            tmp_p = np.empty(rows.size)
            _eos_pressure(s.material[rows], self.materials.kinds, self.materials.params,
                          s.density[rows], s.internal_energy[rows], tmp_p)
            p[rows] = tmp_p
        if self.config.cavitation_pressure > -math.inf:
            np.maximum(p, self.config.cavitation_pressure, out=p)
        self._fields = {"position": _pad3(s.position), "velocity": _pad3(s.velocity),
                        "density": s.density, "pressure": p,
                        "internal_energy": s.internal_energy, "mass": s.mass,
                        "smoothing_length": s.smoothing_length, "material": s.material,
                        "kind": s.kind, "id": s.id}
        return self._fields

    def _sampling_sources(self, points, query_h):
        """Sources for sampling at ``points`` (solver coordinates, (m, 3)): the fluid and
        buffer particles within reach of a point or of its mirror images (all of them for
        many points or periodic axes), then their images.  Returns (positions (N, 3), h,
        volumes, particle row of each source, velocity sign (N, 3))."""
        s = self.particles
        cfg = self.config
        dim = self.dim
        rows = self._eos_rows
        h_max = max(float(s.smoothing_length[rows].max()), float(query_h))
        if points.shape[0] <= FEW_POINTS and not any(cfg.periodic[:dim]):
            # few points (gauges): only particles within a support of a point or of its
            # reflections can take part
            reach = _mirrored_points(points[:, :dim], cfg.domain_lo[:dim],
                                     cfg.domain_hi[:dim], cfg.mirror_lo[:dim],
                                     cfg.mirror_hi[:dim])
            near = rows[_near_any(np.ascontiguousarray(s.position[rows]), reach,
                                  SUPPORT * h_max)]
            if near.size:
                rows = near
        x = s.position[rows]
        h = s.smoothing_length[rows]
        volume = self._weights(s.mass[rows], s.density[rows], x)
        sign = np.ones((rows.size, 3))
        if any(cfg.periodic[:dim]) or any(cfg.mirror_lo[:dim]) or any(cfg.mirror_hi[:dim]):
            src, img_pos, img_sign = build_images(x, cfg.domain_lo[:dim], cfg.domain_hi[:dim],
                                                  cfg.periodic[:dim], cfg.mirror_lo[:dim],
                                                  cfg.mirror_hi[:dim], SUPPORT * h_max)
            x = np.concatenate([x, img_pos])
            h = np.concatenate([h, h[src]])
            volume = np.concatenate([volume, volume[src]])
            sign = np.concatenate([sign, _pad3(img_sign, fill=1.0)])
            rows = np.concatenate([rows, rows[src]])
        return _pad3(x), h, volume, rows, sign

    def _fit(self, points, columns):
        """(MLS values of ``columns`` ((array over the particle rows, velocity axis or
        None) each), coverage, particle row of the nearest source (-1: none)) at
        ``points`` (m, 3)."""
        s = self.particles
        q = solver_coordinates(points, self._geometry, self.dim)
        qh = np.full(q.shape[0], np.median(s.smoothing_length[self._eos_rows]))
        x3, h, volume, rows, sign = self._sampling_sources(q, qh[0] if qh.size else 0.0)
        fields = np.empty((rows.size, len(columns)))
        for k, (column, axis) in enumerate(columns):
            fields[:, k] = column[rows] if axis is None else column[rows] * sign[:, axis]
        values, coverage, nearest = fit_at_points(q, qh, x3, h, volume, fields, self.dim)
        return values, coverage, np.where(nearest >= 0, rows[nearest], -1)

    def sample(self, points, names=("pressure",)):
        """``{name: array}`` at 3D ``points`` (m, 3) for names in
        ``core.protocol.SAMPLE_NAMES`` (coordinates: ``core.coordinates``): linear MLS
        over the fluid and buffer particles in reach (``sph.sampling``; NaN where none
        is), the material of the nearest one (-1 where none is)."""
        names = check_names(names)
        points = as_points(points)
        order = self._sampling_order(points)
        if order is not None:
            # many points: visit them in cell order (their sources are then near in
            # memory), answer in the caller's order
            back = np.empty_like(order)
            back[order] = np.arange(order.size)
            out = self.sample(points[order], names)
            return {n: a[back] for n, a in out.items()}
        s = self.particles
        scalars = [n for n in names if n in SCALARS]
        columns = []
        if scalars:
            rows = self._eos_rows
            p = np.zeros(s.n)
            c = np.zeros(s.n)
            p_rows, c_rows = np.empty(rows.size), np.empty(rows.size)
            _equation_of_state(s.material[rows], self.materials.kinds, self.materials.params,
                               s.density[rows], s.internal_energy[rows], p_rows, c_rows)
            p[rows] = p_rows
            c[rows] = c_rows
            source = {"pressure": p, "density": s.density,
                      "internal_energy": s.internal_energy, "sound_speed": c}
            columns = [(source[n], None) for n in scalars]
        if "velocity" in names:
            columns += [(s.velocity[:, a], a) for a in range(self.dim)]
        values, _, nearest = self._fit(points, columns)
        out = {n: values[:, k].copy() for k, n in enumerate(scalars)}
        if "velocity" in names:
            own = np.zeros((points.shape[0], 3))
            own[:, :self.dim] = values[:, len(scalars):]
            out["velocity"] = cartesian_velocity(points, self._geometry, own)
        if "material" in names:
            out["material"] = np.where(nearest >= 0, s.material[nearest], -1)
        return {n: out[n] for n in names}

    def _sampling_order(self, points):
        """The cell order of ``points`` (m, 3) when there are many and they are not in
        it already, else None."""
        if points.shape[0] <= FEW_POINTS:
            return None
        h = float(np.median(self.particles.smoothing_length[self._eos_rows]))
        order = spatial_order(points[:, :self.dim], SUPPORT * h)
        return None if np.all(order[1:] > order[:-1]) else order

    def owns(self, points):
        """True where the fluid and buffer particles cover the point: the kernel sum of
        their volumes there is at least ``sampling.COVERAGE``."""
        points = as_points(points)
        order = self._sampling_order(points)
        if order is not None:
            back = np.empty_like(order)
            back[order] = np.arange(order.size)
            return self.owns(points[order])[back]
        _, coverage, _ = self._fit(points, [])
        return coverage >= COVERAGE

    def is_sound(self, min_pressure):
        """True when neither ``health`` nor the driver's scan of ``fields`` (non-finite
        values, density <= 0, pressure below ``min_pressure``) would find a problem; one
        numba pass, so those slower checks run only to name what went wrong."""
        s = self.particles
        f = self.fields()
        is_fluid = s.kind == FLUID
        margin = SUPPORT * s.smoothing_length.max()
        return bool(particle_checks.is_sound(
            is_fluid, s.position, s.velocity, s.density, s.internal_energy, f["pressure"],
            s.mass, s.smoothing_length, np.asarray(self.config.domain_lo, float)[:self.dim],
            np.asarray(self.config.domain_hi, float)[:self.dim], margin, float(min_pressure)))

    def health(self):
        s = self.particles
        fl = self.fluid
        checks = [("density", s.density[fl]), ("internal_energy", s.internal_energy[fl])]
        for name, a in checks:
            bad = np.flatnonzero(~np.isfinite(a))
            if bad.size:
                i = fl[bad[0]]
                return f"particle {i} at {np.round(s.position[i], 6).tolist()}: {name} is {a[bad[0]]}"
        bad = np.flatnonzero(~np.isfinite(s.velocity[fl]).all(axis=1))
        if bad.size:
            i = fl[bad[0]]
            return f"particle {i} at {np.round(s.position[i], 6).tolist()}: velocity is not finite"
        bad = np.flatnonzero(s.density[fl] <= 0.0)
        if bad.size:
            i = fl[bad[0]]
            return f"particle {i} at {np.round(s.position[i], 6).tolist()}: density {s.density[i]:.6g} <= 0"
        lo = self.config.domain_lo[:self.dim]
        hi = self.config.domain_hi[:self.dim]
        margin = SUPPORT * s.smoothing_length.max()
        out = np.flatnonzero(((s.position[fl] < lo - margin) | (s.position[fl] > hi + margin)).any(axis=1))
        if out.size:
            i = fl[out[0]]
            return f"particle {i} left the domain: position {np.round(s.position[i], 6).tolist()}"
        return None

    def _reflect_at_mirror_planes(self):
        """Reflect, in place, fluid particles that crossed a symmetry plane (``mirror_lo``
        / ``mirror_hi``): x -> 2 x_plane - x and the normal velocity reversed, that is the
        particle and its image trade places, which the symmetric flow cannot tell apart
        (the axis of (r, z) runs, r = 0, the same way).  Returns how many were reflected
        (``mirror_reflections`` counts them over the run: a crossing is a defect of the
        flow next to the plane, which this keeps from growing)."""
        cfg = self.config
        s = self.particles
        count = 0
        for a in range(self.dim):
            for mirrored, plane, side in ((cfg.mirror_lo[a], cfg.domain_lo[a], 1.0),
                                          (cfg.mirror_hi[a], cfg.domain_hi[a], -1.0)):
                if not mirrored:
                    continue
                crossed = side * (s.position[:, a] - plane) < 0.0
                crossed &= s.kind == FLUID
                if crossed.any():
                    s.position[crossed, a] = 2.0 * plane - s.position[crossed, a]
                    s.velocity[crossed, a] *= -1.0
                    count += int(crossed.sum())
        return count

    def diagnostics(self):
        s = self.particles
        fl = self.fluid
        m = s.mass[fl]
        v = s.velocity[fl]
        kinetic = 0.5 * np.sum(m * np.sum(v * v, axis=1))
        internal = np.sum(m * s.internal_energy[fl])
        potential = -np.sum(m * (s.position[fl] @ self._gravity[:self.dim]))
        out = {"mass": float(m.sum()), "momentum": (m[:, None] * v).sum(axis=0).tolist(),
               "energy": float(kinetic + internal + potential),
               "kinetic_energy": float(kinetic), "internal_energy": float(internal)}
        if self.config.reflect_at_mirrors:
            out["mirror_reflections"] = self.mirror_reflections
        material = s.material[fl]
        for k, name in enumerate(self.materials.names):
            sel = material == k
            out[f"mass_{name}"] = float(m[sel].sum())
            out[f"energy_{name}"] = float(np.sum(m[sel] * (s.internal_energy[fl][sel]
                                                            + 0.5 * np.sum(v[sel] ** 2, axis=1))))
        return out
