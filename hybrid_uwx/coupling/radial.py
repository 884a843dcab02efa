"""Radial band problems: a spherical or cylindrical wave in water crossing a circular
SPH-FV band.

* "spherical": axisymmetric (r, z) SPH rings on a quarter disc (mirrors at the axis and at
  z = 0) of radius ``sph_radius``, a 1D spherical FV line outside;
* "cylindrical": 2D planar SPH on a quarter disc (mirrors at x = 0 and y = 0), a 2D planar
  FV grid (symmetry faces at 0) outside, whose ghost and inactive cells follow the circle
  as a staircase.

The same radial profile (``line.profile_state`` at the distance from the centre, the
velocity radial) starts a pure-SPH run on a disc of radius ``length`` and a pure-FV run
over the whole grid: the references of ``tests/test_band.py``.  The initial wave is on
the Hugoniot of the ambient water point by point, which for a spherical or cylindrical
wave is one-way only to leading order in width/radius: the small counter-wave it starts
is in every run alike.
"""
import numpy as np

from ..fv.boundary import Boundary
from ..fv.mesh import StructuredMesh, uniform_edges
from ..fv.solver import FVSolver
from ..sph.axisymmetric import ring_mass
from ..sph.particles import make_particles
from ..sph.solver import Materials, SPHConfig, SPHSolver
from .band import make_band
from .coupled import CoupledSolver
from .line import P_AMBIENT, crossing_figures, crossing_set_up, profile_state, water

GEOMETRIES = ("spherical", "cylindrical")
PROBE_ANGLE = np.radians(30.0)  # off the grid axes and off the lattice diagonal


def _quarter_lattice(radius, dx):
    n = int(round(radius / dx))
    r = (np.arange(n) + 0.5) * dx
    x = np.stack(np.meshgrid(r, r, indexing="ij"), axis=-1).reshape(-1, 2)
    return x[np.einsum("ij,ij->i", x, x) < radius * radius]


def sph_disc(profile, radius, dx, geometry, h_over_dx=1.3, alpha=0.3, beta=1.0, delta=0.1,
             cfl=0.6):
    """Pure SPH on the quarter disc of ``radius`` (module docstring)."""
    kind, params, rho_a, e_a, c_a = water()
    x = _quarter_lattice(radius, dx)
    distance = np.sqrt(np.einsum("ij,ij->i", x, x))
    rho, u, e, p = profile_state(profile, distance)
    velocity = u[:, None] * x / distance[:, None]
    axisymmetric = geometry == "spherical"
    mass = ring_mass(x, rho, dx * dx) if axisymmetric else rho * dx * dx
    state = make_particles(x, density=rho, mass=mass, internal_energy=e, velocity=velocity,
                           smoothing_length=h_over_dx * dx)
    mats = Materials(kinds=np.array([kind]), params=params[None, :],
                     reference_sound_speed=np.array([c_a]), names=["water"],
                     ambient_density=np.array([rho_a]), ambient_energy=np.array([e_a]))
    margin = 4.0 * h_over_dx * dx
    cfg = SPHConfig(dim=2, domain_lo=np.zeros(3),
                    domain_hi=np.array([radius + margin, radius + margin, 0.0]),
                    h_over_dx=h_over_dx, alpha=alpha, beta=beta, delta=delta, cfl=cfl,
                    shifting=False, time_scheme="rk4", corrected_force=True,
                    viscosity_form="bulk", mirror_lo=(True, True, False), variable_h=True,
                    coordinates="axisymmetric" if axisymmetric else "cartesian")
    return SPHSolver(state, mats, cfg)


def fv_grid(profile, length, dx, geometry, cfl=0.5, fv_scheme="rk2", limiter="mc"):
    """Pure FV: the 1D spherical line [0, length] or the 2D square [0, length]^2."""
    kind, params, rho_a, e_a, c_a = water()
    n = int(round(length / dx))
    edges = uniform_edges(0.0, length, n)
    far = Boundary("nonreflecting", state=(rho_a, (0.0, 0.0, 0.0), P_AMBIENT))
    sym = Boundary("symmetry")
    if geometry == "spherical":
        mesh = StructuredMesh("spherical", [edges])
        bcs = {(0, 0): sym, (0, 1): far}
    else:
        mesh = StructuredMesh("planar", [edges, edges])
        bcs = {(0, 0): sym, (0, 1): far, (1, 0): sym, (1, 1): far}
    centres = mesh.cell_positions()
    distance = np.sqrt(np.einsum("ij,ij->i", centres, centres))
    rho, u, e, p = profile_state(profile, distance)
    unit = centres[:, :mesh.ndim] / np.maximum(distance, 1e-300)[:, None]
    return FVSolver(mesh, kind, params, rho, u[:, None] * unit, p, boundaries=bcs, cfl=cfl,
                    limiter=limiter, time_scheme=fv_scheme)


def coupled_disc(profile, length, sph_radius, dx, geometry, band_width=12.0, h_over_dx=1.3,
                 fv_scheme="rk2", limiter="mc", **sph_options):
    """SPH on the quarter disc of ``sph_radius``, FV over the whole grid (inactive under
    the SPH), joined by a radial band of ``band_width`` SPH spacings."""
    kind, params, rho_a, e_a, c_a = water()
    sph = sph_disc(profile, sph_radius, dx, geometry, h_over_dx=h_over_dx, **sph_options)
    fv = fv_grid(profile, length, dx, geometry, fv_scheme=fv_scheme, limiter=limiter)
    band = make_band(np.zeros(3), sph_radius, band_width, dx, dx, h_over_dx)
    x = _quarter_lattice(sph_radius, dx)
    sites = x[np.einsum("ij,ij->i", x, x) >= (sph_radius - dx) ** 2]
    return CoupledSolver(sph, fv, band, 0, dx, sites, (rho_a, e_a))


def radial_crossing(geometry, wave, direction, amplitude, length_scale, dx=1.0e-3,
                    band_width=12.0, length=0.15, sph_radius=0.06, alpha=0.3, beta=1.0,
                    fv_scheme="rk2", limiter="mc"):
    """``line.band_crossing`` for the radial band: outgoing (``direction`` +1, SPH to FV)
    or converging (-1, FV to SPH) waves, probes on the ray at ``PROBE_ANGLE``.
    ``reflected`` is the wave sent back, read behind the incident one and carried to the
    band's radius by acoustic spreading (``reflected_at_probe``: as read)."""
    if geometry not in GEOMETRIES:
        raise ValueError(f"geometry must be one of {GEOMETRIES}")
    band = make_band(np.zeros(3), sph_radius, band_width, dx, dx, 1.3)
    profile, behind, beyond, t_end = crossing_set_up(wave, direction, amplitude,
                                                     length_scale, band)
    if behind <= 0.0:
        raise ValueError(f"the probe behind the wave falls at {behind:g} m, not beyond the "
                         "centre: take a shorter length_scale or a larger sph_radius")
    ray = np.array([np.cos(PROBE_ANGLE), np.sin(PROBE_ANGLE), 0.0])
    points = np.array([behind, beyond, band.cut])[:, None] * ray[None, :]
    runs = {"coupled": coupled_disc(profile, length, sph_radius, dx, geometry,
                                    band_width=band_width, alpha=alpha, beta=beta,
                                    fv_scheme=fv_scheme, limiter=limiter),
            "fv": fv_grid(profile, length, dx, geometry, fv_scheme=fv_scheme,
                          limiter=limiter),
            "sph": sph_disc(profile, length, dx, geometry, alpha=alpha, beta=beta)}
    got = crossing_figures(runs, points, t_end, direction, amplitude)
    # the reflected wave is read at the probe behind the incident one and compared with
    # the incident peak at the band: carried back to the band's radius by the acoustic
    # spreading of the wave between them (amplitude ~ r^-1 spherical, r^-1/2 cylindrical)
    power = 1.0 if geometry == "spherical" else 0.5
    got["reflected_at_probe"] = got["reflected"]
    got["reflected"] = got["reflected"] * (behind / band.cut) ** power
    return got
