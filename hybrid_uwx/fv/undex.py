"""UNDEX far field: the FV solver started from a radial profile (1D reference or analytic).

Geometries share one spherically symmetric initial state (rho, u_r, p)(r):

* ``spherical1d``: r in [0, R], centre = symmetry, R = non-reflecting;
* ``axisym``: (r, z) in [0, R]^2 (quarter meridian; z = 0 is a symmetry plane, r = 0 the axis);
* ``octant3d``: (x, y, z) in [0, R]^3 with three symmetry planes.

Outer sides are characteristic non-reflecting boundaries with the ambient state.  Gauges
sit at R_g = 7 r0 and 9 r0 (r0 = 0.01803 m for 0.04 kg TNT at 1630 kg/m^3): on the radius in
1D, along the meridian diagonal and the axis in (r, z), along the cube diagonal and the x
axis in 3D.

The profile callable is the seam to the 1D reference: ``profile(r) -> (rho, u_r, p)`` with
r [m] an array.  ``profile_from_spherical1d`` runs ``hybrid_uwx.reference.spherical1d`` until
its shock reaches ``start_radius`` and remaps its water cells (a ``TabulatedProfile``, which
``cell_average_state`` averages in a compiled loop); the FV far field is
single-material, so inside the product bubble the water state of the first water cell is
extended to the centre (the bubble then acts as a water core at the interface pressure;
all geometries receive the same data, so their comparison is unaffected).
``analytic_pulse`` is a spherical shock-like pulse for fast tests.

Each cell starts from the mean of the conserved variables of the profile over the cell
(``cell_average_state``), not from the profile at the cell centre: the remapped shock is
sharp (a few 0.2 mm Lagrangian cells), and centre values put its discrete front up to half a
cell off, by a different amount along a grid axis and a grid diagonal (at 4 mm the 1D grid
then held 4 % more energy than the profile, the axisymmetric 1 %, and the axis gauge arrived
0.8 % late against the 1D run at the same time step; validation/fv_far_field/DIAGNOSIS.md).
"""
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit, prange

from hybrid_uwx.core.callbacks import Gauges
from hybrid_uwx.core.loop import run_to
from hybrid_uwx.eos.materials import AMBIENT_PRESSURE, ambient_state, water_mie_gruneisen
from hybrid_uwx.io.shock_metrics import shock_metrics

from .boundary import Boundary
from .eos_bridge import specific_energy
from .mesh import StructuredMesh, focused_edges, uniform_edges
from .solver import FVSolver

CHARGE_RADIUS = 0.01803  # m, 0.04 kg TNT at 1630 kg/m^3 (docs/theory.md)
GAUGE_RATIOS = (7.0, 9.0)


def analytic_pulse(shock_radius, peak_pressure=3.0e8, decay_length=0.04, front_width=0.004,
                   material=None, p_ambient=AMBIENT_PRESSURE):
    """Spherical pulse p' = P (R_s / max(r, R_s/2)) exp(-(R_s - r)/L) s(r), with the smooth
    front s = (1 - tanh((r - R_s)/w))/2, u_r = p'/(rho_a c_a), rho = rho_a + p'/c_a^2
    (acoustic outgoing-wave relations; Cole 1948 ch. 2 for the exponential decay behind an
    UNDEX shock, L ~ c theta).  Returns profile(r) -> (rho, u_r, p)."""
    from .eos_bridge import sound_speed
    kind, params = material or water_mie_gruneisen()
    rho_a, e_a = ambient_state(kind, params, p_ambient)
    c_a = sound_speed(kind, params, rho_a, e_a)

    def profile(r):
        r = np.asarray(r, dtype=float)
        front = 0.5 * (1.0 - np.tanh((r - shock_radius) / front_width))
        decay = np.exp(-np.maximum(shock_radius - r, 0.0) / decay_length)
        dp = peak_pressure * shock_radius / np.maximum(r, 0.5 * shock_radius) * decay * front
        return rho_a + dp / c_a ** 2, dp / (rho_a * c_a), p_ambient + dp

    return profile


def profile_from_spherical1d(start_radius, cell_size=2.0e-4, **charge_kw):
    """Run the 1D Lagrangian reference until its shock (largest radius with an overpressure
    above half the peak) reaches ``start_radius``; return (profile, t_start)."""
    from hybrid_uwx.reference.spherical1d import SphericalCharge1D, WATER
    ref = SphericalCharge1D(cell_size=cell_size, outer_radius=max(0.3, 1.5 * start_radius),
                            **charge_kw)
    while True:
        ref.advance(ref.stable_dt())
        f = ref.fields()
        r = np.linalg.norm(f["position"], axis=1)
        dp = f["pressure"] - AMBIENT_PRESSURE
        front = r[np.nonzero(dp > 0.5 * dp.max())[0][-1]]
        if front >= start_radius:
            break
    water = f["material"] == WATER
    order = np.argsort(r[water], kind="stable")
    profile = TabulatedProfile(*(np.ascontiguousarray(a[water][order], dtype=np.float64)
                                 for a in (r, f["density"], f["velocity"][:, 0],
                                           f["pressure"])))
    return profile, ref.time


@dataclass(frozen=True, eq=False)  # arrays: compared by identity, never elementwise
class TabulatedProfile:
    """A radial profile (rho, u_r, p)(r) linear between tabulated radii [m] (increasing), held
    at the first and last values outside them (as ``np.interp``): inside the product bubble
    the first water cell's state extends to the centre.  ``cell_average_state`` averages it
    in a compiled loop, without the sample arrays the general callable needs."""

    radius: np.ndarray
    density: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray

    def __call__(self, r):
        r = np.asarray(r, dtype=float)
        return (np.interp(r, self.radius, self.density), np.interp(r, self.radius, self.velocity),
                np.interp(r, self.radius, self.pressure))


def _subcell_points(edges, radial_power, subdivisions):
    """Midpoints and volume fractions of ``subdivisions`` equal sub-intervals of every cell
    of one axis, both (n, m): the fraction of a sub-interval [a, b] is its exact measure
    (b^(k+1) - a^(k+1)) / (k + 1) over the cell's, k = radial_power (2 for a spherical
    radius, 1 for the axisymmetric r, 0 for a planar axis)."""
    lo, hi = edges[:-1, None], edges[1:, None]
    cuts = lo + (hi - lo) * np.linspace(0.0, 1.0, subdivisions + 1)[None, :]
    k = radial_power + 1
    measure = (cuts[:, 1:] ** k - cuts[:, :-1] ** k) / k
    return 0.5 * (cuts[:, 1:] + cuts[:, :-1]), measure / measure.sum(axis=1, keepdims=True)


def _extreme_points(mesh, pick):
    """Per axis, the coordinate of each cell nearest to (pick = np.minimum) or farthest from
    (np.maximum) the origin, as one-point (centres, fractions) tables for _conserved_means;
    with coordinates >= 0 the cell's nearest and farthest points from the charge are these."""
    out = []
    for edges in mesh.edges:
        a, b = np.abs(edges[:-1]), np.abs(edges[1:])
        x = pick(a, b)
        if pick is np.minimum:
            x = np.where(edges[:-1] * edges[1:] < 0.0, 0.0, x)
        out.append((x[:, None], np.ones((x.size, 1))))
    return out


@njit(cache=True, inline="always")
def _bracket(x, xp, guess):
    """(j, t): x = xp[j] + t (xp[j + 1] - xp[j]) with t in [0, 1], clamped to the table's
    ends (so values are held outside it, as np.interp does).  Starts at interval ``guess``
    (the previous sub-point's: neighbours lie in the same or the next interval) and walks a
    few intervals before it bisects."""
    n = xp.shape[0]
    if x <= xp[0]:
        return 0, 0.0
    if x >= xp[n - 1]:
        return n - 2, 1.0
    j = min(max(guess, 0), n - 2)
    for _ in range(4):
        if x < xp[j]:
            j -= 1
        elif x >= xp[j + 1]:
            j += 1
        else:
            return j, (x - xp[j]) / (xp[j + 1] - xp[j])
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if xp[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo, (x - xp[lo]) / (xp[lo + 1] - xp[lo])


@njit(parallel=True, cache=True)
def _tabulated_means(centres, fractions, index, radius, density, velocity, pressure, kind,
                     params):
    """``_conserved_means`` of a ``TabulatedProfile``: per cell (prange; each writes its own
    row), the weighted sums over its m^ndim sub-points.  centres, fractions: (ndim, n_max, m)."""
    n, nd = index.shape
    m = centres.shape[2]
    m1 = m if nd > 1 else 1
    m2 = m if nd > 2 else 1
    out = np.zeros((n, nd + 2))
    for c in prange(n):
        x = np.zeros(3)
        sums = np.zeros(5)
        j = 0
        i0 = index[c, 0]
        i1 = index[c, 1] if nd > 1 else 0
        i2 = index[c, 2] if nd > 2 else 0
        for a in range(m):
            x[0] = centres[0, i0, a]
            wa = fractions[0, i0, a]
            for b in range(m1):
                wb = wa
                if nd > 1:
                    x[1] = centres[1, i1, b]
                    wb = wa * fractions[1, i1, b]
                for k in range(m2):
                    w = wb
                    if nd > 2:
                        x[2] = centres[2, i2, k]
                        w = wb * fractions[2, i2, k]
                    r = np.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
                    j, t = _bracket(r, radius, j)
                    rho = density[j] + t * (density[j + 1] - density[j])
                    u = velocity[j] + t * (velocity[j + 1] - velocity[j])
                    p = pressure[j] + t * (pressure[j + 1] - pressure[j])
                    e = specific_energy(kind, params, rho, p)
                    sums[0] += w * rho
                    if r > 0.0:
                        for d in range(nd):
                            sums[1 + d] += w * rho * u * x[d] / r
                    sums[nd + 1] += w * rho * (e + 0.5 * u * u)
        for v in range(nd + 2):
            out[c, v] = sums[v]
    return out


def _conserved_means(profile, kind, params, axes, index, chunk_points=2 ** 21):
    """Means of (rho, rho u (ndim), E) over the cells ``index`` (n, ndim) of a radial profile,
    by the sub-points of ``axes`` (per axis: centres (n_d, m), fractions (n_d, m))."""
    from .eos_bridge import specific_energy_array
    nd = index.shape[1]
    m = axes[0][0].shape[1]
    if isinstance(profile, TabulatedProfile):
        n_max = max(a[0].shape[0] for a in axes)
        centres = np.zeros((nd, n_max, m))
        fractions = np.zeros((nd, n_max, m))
        for d, (c, f) in enumerate(axes):
            centres[d, :c.shape[0]] = c
            fractions[d, :f.shape[0]] = f
        return _tabulated_means(centres, fractions, np.ascontiguousarray(index, dtype=np.int64),
                                profile.radius, profile.density, profile.velocity,
                                profile.pressure, int(kind),
                                np.ascontiguousarray(params, dtype=np.float64))
    out = np.empty((index.shape[0], nd + 2))
    step = max(1, chunk_points // m ** nd)
    for start in range(0, index.shape[0], step):  # chunks of cells bound the memory
        idx = index[start:start + step]
        n = idx.shape[0]
        coords = np.empty((n,) + (m,) * nd + (nd,))
        w = np.ones((n,) + (m,) * nd)
        for d in range(nd):
            shape = [n] + [1] * nd
            shape[1 + d] = m
            coords[..., d] = axes[d][0][idx[:, d]].reshape(shape)
            w = w * axes[d][1][idx[:, d]].reshape(shape)
        coords = coords.reshape(n, -1, nd)
        w = w.reshape(n, -1)
        radius = np.sqrt(np.sum(coords ** 2, axis=-1))
        rho, u_r, p = (np.asarray(v, dtype=float).ravel() for v in profile(radius.ravel()))
        e = specific_energy_array(kind, params, rho, p).reshape(w.shape)
        rho = rho.reshape(w.shape)
        u_r = u_r.reshape(w.shape)
        unit = np.divide(coords, radius[..., None], out=np.zeros_like(coords),
                         where=radius[..., None] > 0)
        out[start:start + n, 0] = np.sum(w * rho, axis=1)
        out[start:start + n, 1:nd + 1] = np.sum((w * rho * u_r)[..., None] * unit, axis=1)
        out[start:start + n, nd + 1] = np.sum(w * rho * (e + 0.5 * u_r ** 2), axis=1)
    return out


def cell_average_state(mesh, profile, kind, params, subdivisions=16, tolerance=1e-4):
    """Initial state of every cell as the cell mean of the conserved variables
    (rho, rho u, E = rho e + rho |u|^2 / 2) of a radial profile (rho, u_r, p)(R), R = |x|.

    A finite-volume cell holds the mean of the conserved variables (LeVeque 2002, sec. 4.1);
    values sampled at cell centres instead put a sharp front anywhere within a cell, at a
    different place along a grid axis and a grid diagonal, and give the grid a different
    mass and energy from the profile's.  The means are midpoint rules over equal sub-cells
    with their exact measure (r^2 dr, r dr dz or dx dy dz): 2 per axis in every cell, and
    ``subdivisions`` per axis in the cells where the 2-point and 1-point means, or the values
    at the cell's nearest and farthest points and its centre (second difference), differ by
    more than ``tolerance`` times the range of that variable over the grid (the cells a
    front crosses).  Error: O((dx/2)^2) where the profile is smooth, O(dx/subdivisions) of a jump's
    share of a cell it crosses.  Returns (density (n,), velocity (n, ndim), pressure (n,))
    in cell C order.
    """
    from .eos_bridge import pressure_array
    nd = mesh.ndim
    power = {"spherical": 2, "cylindrical": 1, "axisymmetric": 1}.get(mesh.geometry, 0)

    def axes(m):
        return [_subcell_points(mesh.edges[d], power if d == 0 else 0, m) for d in range(nd)]

    shape = [len(mesh.edges[d]) - 1 for d in range(nd)]
    index = np.stack([g.ravel() for g in np.meshgrid(*map(np.arange, shape), indexing="ij")],
                     axis=1)
    centre = _conserved_means(profile, kind, params, axes(1), index)
    means = _conserved_means(profile, kind, params, axes(2), index)
    span = np.maximum(np.ptp(means, axis=0), 1e-300)
    rough = np.any(np.abs(means - centre) > tolerance * span, axis=1)
    # a jump close to a cell's nearest or farthest point can miss all of its sample points;
    # the second difference of the profile over the cell's radius range [R_min, R_max] sees it
    near = _conserved_means(profile, kind, params, _extreme_points(mesh, np.minimum), index)
    far = _conserved_means(profile, kind, params, _extreme_points(mesh, np.maximum), index)
    rough |= np.any(np.abs(near + far - 2.0 * centre) > tolerance * span, axis=1)
    if subdivisions > 2 and rough.any():
        means[rough] = _conserved_means(profile, kind, params, axes(subdivisions),
                                        index[rough])
    rho = means[:, 0]
    vel = means[:, 1:nd + 1] / rho[:, None]
    e = means[:, nd + 1] / rho - 0.5 * np.sum(vel ** 2, axis=1)
    return rho, vel, pressure_array(kind, params, rho, e)


@dataclass
class UndexFarField:
    """A ready FV solver with its gauges: names, points (m, 3), radii; ``run`` steps it
    through the time loop with the gauges sampled after every step."""

    solver: FVSolver
    geometry: str
    gauge_names: list
    gauge_points: np.ndarray
    gauge_radii: np.ndarray
    p_ambient: float
    times: np.ndarray = None
    samples: np.ndarray = None

    def run(self, t_end, out=None, quiet=True):
        """Step to ``t_end`` through the time loop; returns (times (n,), pressures
        (n, gauges)), the start included.  Without ``out`` in memory
        (``core.loop.run_to``); with ``out`` in that run folder (``driver.run_solver``:
        checkpoints, progress, gauges.csv), resuming a run that was interrupted there."""
        if out is None:
            gauges = Gauges(self.gauge_points, self.gauge_names)
            run_to(self.solver, t_end, [gauges])
            self.times, self.samples = gauges.record.arrays()
            return self.times, self.samples
        from ..driver import run_solver
        from ..io.checkpoint import latest_checkpoint
        from ..io.gauges import read_gauges
        out = Path(out)
        resume = out.is_dir() and latest_checkpoint(out) is not None
        run_solver(self.solver, out, t_end, dict(zip(self.gauge_names, self.gauge_points)),
                   name=f"undex-far-fv {self.geometry}", resume=resume, quiet=quiet)
        times, table = read_gauges(out / "gauges.csv")
        self.times = times
        self.samples = np.stack([table[f"{n}_pressure_pa"] for n in self.gauge_names], axis=1)
        return self.times, self.samples

    def gauge_metrics(self):
        """{name: (peak overpressure [Pa], half-peak arrival time [s])} of the record
        (``io.shock_metrics``)."""
        out = {}
        for g, name in enumerate(self.gauge_names):
            metrics = shock_metrics(self.times, self.samples[:, g], p_ambient=self.p_ambient)
            out[name] = (metrics["peak_pa"], metrics["arrival_s"])
        return out


def make_undex_far_field(geometry, start_radius, dx, initial_profile=None, outer_radius=None,
                         material=None, p_ambient=AMBIENT_PRESSURE, t_start=0.0, cfl=0.5,
                         limiter="mc", charge_radius=CHARGE_RADIUS, subdivisions=16,
                         time_scheme="rk2", fine_band=None, growth=1.05):
    """FV far field in ``geometry`` ("spherical1d", "axisym", "octant3d") with spacing dx [m].

    initial_profile : callable r -> (rho, u_r, p); default ``profile_from_spherical1d`` (the
        1D Lagrangian TNT reference remapped when its shock is at ``start_radius``).
    outer_radius : default 1.25 * 9 r0 (just beyond the outer gauge); multi-D grids also take
        one extent per axis.
    material : (kind, params) of the water; default Mie-Gruneisen.
    subdivisions : sub-cells per axis of the cell means of the initial state in the cells a
        front crosses (``cell_average_state``); 0 samples the profile at the cell centres.
    time_scheme : "rk2" (unsplit) or "hancock" (split), as in ``FVSolver``.
    fine_band : None (uniform cells of about dx), or for multi-D grids (lo, hi) [m], or one
        (lo, hi) per axis: cells of width dx on [lo, hi], growing by at most ``growth`` per
        cell outside it (``mesh.focused_edges``).  A grid fine only where the gauges of one
        direction sit costs a fraction of a uniform one; the band's cells coincide with those
        of the uniform grid of spacing dx that starts at 0.
    Gauges that fall outside the grid are left out.
    """
    kind, params = material or water_mie_gruneisen()
    if initial_profile is None:
        initial_profile, t_start = profile_from_spherical1d(start_radius)
    radius = outer_radius or 1.25 * GAUGE_RATIOS[-1] * charge_radius
    rho_a, e_a = ambient_state(kind, params, p_ambient)
    far = Boundary("nonreflecting", state=(rho_a, (0.0, 0.0, 0.0), p_ambient))
    sym = Boundary("symmetry")
    gauge_r = np.array(GAUGE_RATIOS) * charge_radius
    ndim = {"spherical1d": 1, "axisym": 2, "octant3d": 3}.get(geometry)
    if ndim is None:
        raise ValueError("geometry must be spherical1d, axisym or octant3d")
    extent = np.broadcast_to(np.asarray(radius, dtype=float), (ndim,))
    if fine_band is None:
        edges = [uniform_edges(0.0, e, int(round(e / dx))) for e in extent]
    else:
        if ndim == 1:
            raise ValueError("fine_band is for the multi-D grids")
        bands = np.broadcast_to(np.asarray(fine_band, dtype=float), (ndim, 2))
        edges = [focused_edges(0.0, e, b[0], b[1], dx, growth) for e, b in zip(extent, bands)]
    if geometry == "spherical1d":
        mesh = StructuredMesh("spherical", edges)
        bcs = {(0, 0): sym, (0, 1): far}
        dirs = {"radius": np.array([1.0, 0.0, 0.0])}
    elif geometry == "axisym":
        mesh = StructuredMesh("axisymmetric", edges)
        bcs = {(0, 0): sym, (0, 1): far, (1, 0): sym, (1, 1): far}
        # positions are (r, z, 0): the meridian diagonal and the symmetry axis
        dirs = {"diagonal": np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0),
                "axis": np.array([0.0, 1.0, 0.0])}
    else:
        mesh = StructuredMesh("planar", edges)
        bcs = {(a, 0): sym for a in range(3)}
        bcs.update({(a, 1): far for a in range(3)})
        dirs = {"diagonal": np.ones(3) / np.sqrt(3.0), "axis": np.array([1.0, 0.0, 0.0])}
    if subdivisions:
        rho, vel, p = cell_average_state(mesh, initial_profile, kind, params, subdivisions)
    else:  # point values at the cell centres
        pos = mesh.cell_positions()
        r = np.linalg.norm(pos, axis=1)
        rho, u_r, p = initial_profile(r)
        unit = np.divide(pos, r[:, None], out=np.zeros_like(pos), where=r[:, None] > 0)
        vel = unit[:, :mesh.ndim] * np.asarray(u_r)[:, None]
    solver = FVSolver(mesh, kind, params, rho, vel, p, boundaries=bcs, cfl=cfl,
                      limiter=limiter, time=t_start, time_scheme=time_scheme)
    names, points, radii = [], [], []
    for ratio, rg in zip(GAUGE_RATIOS, gauge_r):
        for dname, d in dirs.items():
            if np.any(rg * d[:ndim] > extent):  # outside the grid
                continue
            names.append(f"{ratio:g}r0_{dname}")
            points.append(rg * d)
            radii.append(rg)
    return UndexFarField(solver, geometry, names, np.array(points), np.array(radii),
                         p_ambient)
