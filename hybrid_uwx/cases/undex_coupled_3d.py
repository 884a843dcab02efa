"""Underwater explosion in 3D: an SPH ball around the charge, finite volumes outside
(``coupling``).

The charge and water of ``undex-3d`` (0.04 kg TNT, r0 = 18.0 mm, JWL products at 8.38 GPa
in Mie-Gruneisen water at 1e5 Pa) fill an SPH ball of radius ``sph_radius`` on the
cell-centred cubic lattice of spacing dx (``sph.charge``: products inside r0, their masses
rescaled to the exact charge share); a planar FV grid of cells ``fv_dx`` holds the water of
the cube of half-width ``fv_extent``, its cells under the ball inactive; the band
(``coupling.band``) joins them.  By default (``octant``) the planes x = 0, y = 0, z = 0
are symmetry planes.  With ``wall_distance`` the rigid plane z = wall_distance ends the
FV grid and the z range below it is modelled whole (the octant becomes the quarter
x >= 0, y >= 0), as the axisymmetric case (``undex-coupled-axisym``) models the whole
meridian half-plane.  Gauges at the R/r0 of ``gauge_standoffs`` along x, y, z and the
(1, 1, 1) diagonal (``undex_3d.DIRECTIONS``), those beyond a wall left out, and with a
wall at r = 0, 1, 2 and 4 r0 on it, at (r, 0, wall_distance) (``wall_<k>r0``).
"""
import numpy as np

from ..coupling.band import make_band
from ..coupling.coupled import CoupledSolver
from ..errors import UserError
from ..fv.boundary import Boundary
from ..fv.mesh import StructuredMesh
from ..reference.empirical import TNT_DENSITY, charge_radius
from ..sph.charge import place_charge
from ..sph.particles import make_particles
from ..sph.solver import SPHConfig, SPHSolver
from .undex_1d import SCALES_NOTE, scales, standoffs, summarize  # noqa: F401  (case hooks)
from .undex_3d import DIRECTIONS, PRODUCTS, WATER, materials
from .undex_coupled_axisym import GHOST_CELLS, _edges, far_boundary, water_at_rest
from .undex_coupled_axisym import gauge_points as axisym_gauge_points
from .undex_coupled_axisym import check as check_coupled


def check(case):
    """The rules of ``undex-coupled-axisym`` (same parameters), and the gauges inside the FV
    cube (the axis gauges are its farthest points)."""
    check_coupled(case)
    r0 = charge_radius(case["charge_mass"], TNT_DENSITY)
    far = max(standoffs(case))
    if far * r0 >= case["fv_extent"]:
        raise UserError(f"parameter 'gauge_standoffs' = {case['gauge_standoffs']!r} puts the "
                        f"gauges at {far:g} r0 = {far * r0:.4g} m beyond the FV domain "
                        f"(fv_extent = {case['fv_extent']:g} m)")


def half_axes(case):
    """Per axis, whether only x_d >= 0 is modelled (a symmetry plane at 0): all three in
    the octant, x and y only with a wall, none in the full domain."""
    octant = case["octant"]
    return (octant, octant, octant and case["wall_distance"] <= 0.0)


def gauge_points(case):
    """{name: (x, y, z)} (module docstring)."""
    return axisym_gauge_points(case, DIRECTIONS, wall_axis=2)


def ball_lattice(radius, dx, halves):
    """Points of the cell-centred cubic lattice of spacing dx (``sph.charge``) inside the
    ball |x| < radius, on the side x_d >= 0 of each axis d with ``halves[d]``."""
    n = int(np.ceil(radius / dx))
    half = (np.arange(n) + 0.5) * dx
    full = np.concatenate([-half[::-1], half])
    grid = np.meshgrid(*[half if h else full for h in halves], indexing="ij")
    x = np.stack(grid, axis=-1).reshape(-1, 3)
    return x[np.einsum("ij,ij->i", x, x) < radius * radius]


def build_sph(case, halves):
    """The SPH ball: charge and water particles as in ``undex-3d``, no sponge; and the
    sites of its outermost lattice layer."""
    dx = case["dx"]
    radius = case["sph_radius"]
    r0 = charge_radius(case["charge_mass"], TNT_DENSITY)
    x = ball_lattice(radius, dx, halves)
    inside, charge_particle_mass = place_charge(x, r0, case["charge_mass"], TNT_DENSITY,
                                                0.5 ** sum(halves))
    mats = materials(case)
    rho = np.where(inside, mats.ambient_density[PRODUCTS], mats.ambient_density[WATER])
    e = np.where(inside, mats.ambient_energy[PRODUCTS], mats.ambient_energy[WATER])
    mass = np.where(inside, charge_particle_mass, rho * dx ** 3)
    state = make_particles(x, density=rho, mass=mass, internal_energy=e,
                           smoothing_length=case["h_over_dx"] * (mass / rho) ** (1.0 / 3.0),
                           material=np.where(inside, PRODUCTS, WATER))
    margin = 4.0 * case["h_over_dx"] * dx
    lo = np.array([0.0 if h else -radius - margin for h in halves])
    cfg = SPHConfig(dim=3, domain_lo=lo, domain_hi=np.full(3, radius + margin),
                    h_over_dx=case["h_over_dx"], alpha=case["alpha"], beta=case["beta"],
                    delta=case["delta"], cfl=case["cfl"], shifting=False,
                    time_scheme=case["time_scheme"],
                    corrected_force=case["pressure_force"] == "corrected",
                    viscosity_form=case["viscosity_form"], mirror_lo=tuple(halves),
                    variable_h=case["variable_h"], seed=case["seed"])
    sites = x[np.einsum("ij,ij->i", x, x) >= (radius - dx) ** 2]
    return SPHSolver(state, mats, cfg), mats, sites


def build_fv(case, mats, halves):
    """The FV cube (module docstring): symmetry faces at 0 on the half axes, the wall face
    at z = wall_distance, non-reflecting faces elsewhere."""
    extent = case["fv_extent"]
    wall = case["wall_distance"]
    fine = min(case["fv_fine_radius"], extent)
    edges = []
    for d, h in enumerate(halves):
        hi = wall if d == 2 and wall > 0.0 else extent
        if h:
            edges.append(_edges(0.0, hi, 0.0, min(fine, hi), case))
        else:
            edges.append(_edges(-extent, hi, -fine, min(fine, hi), case))
    mesh = StructuredMesh("planar", edges)
    far, _ = far_boundary(mats)
    bcs = {}
    for d, h in enumerate(halves):
        bcs[(d, 0)] = Boundary("symmetry") if h else far
        bcs[(d, 1)] = far
    if wall > 0.0:
        bcs[(2, 1)] = Boundary("wall")
    return water_at_rest(case, mats, mesh, bcs)


def couple(case, sph, mats, sites, halves):
    """The coupled solver over the SPH ball ``sph`` (``build_sph``) and the FV cube."""
    fv, ambient = build_fv(case, mats, halves)
    band = make_band(np.zeros(3), case["sph_radius"], case["band_width"], case["dx"],
                     case["fv_dx"], case["h_over_dx"], ghost_cells=GHOST_CELLS)
    return CoupledSolver(sph, fv, band, WATER, case["dx"], sites, ambient)


def build(case):
    halves = half_axes(case)
    sph, mats, sites = build_sph(case, halves)
    return couple(case, sph, mats, sites, halves), gauge_points(case)
