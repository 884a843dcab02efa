"""Underwater explosion in axisymmetric (r, z): SPH around the charge, finite volumes
outside (``coupling``).

The charge and water of ``undex-axisym`` (0.04 kg TNT, r0 = 18.0 mm, JWL products at
8.38 GPa in Mie-Gruneisen water at 1e5 Pa) fill an SPH disc of radius ``sph_radius`` on
the meridian lattice of spacing dx; an axisymmetric FV grid of cells ``fv_dx`` holds the
water out to ``fv_extent`` in r and z, its cells under the SPH disc inactive; the band
(``coupling.band``) joins them.  Without a wall the plane z = 0 is a symmetry plane (half
space); with ``wall_distance`` the whole meridian half-plane is modelled and the FV grid
ends at the rigid plane z = wall_distance.  Gauges at the R/r0 of ``gauge_standoffs`` on
the axis (z), on the r-axis (r) and at 45 degrees (d), those beyond a wall left out, and
with a wall at r = 0, 1, 2 and 4 r0 on it (``wall_<k>r0``).
"""
import numpy as np

from ..coupling.band import make_band
from ..coupling import couple
from ..eos.core import pressure
from ..errors import UserError
from ..fv.boundary import Boundary
from ..fv.mesh import StructuredMesh, focused_edges, uniform_edges
from ..fv.solver import FVSolver
from ..reference.empirical import TNT_DENSITY, charge_radius
from ..sph.solver import SPHConfig, SPHSolver
from .undex_1d import SCALES_NOTE, scales, standoffs, summarize  # noqa: F401  (case hooks)
from .undex_1d import check_spacing
from .undex_3d import WATER, materials
from .undex_axisym import DIRECTIONS, charge_rings, meridian_lattice

WALL_GAUGE_RADII = (0.0, 1.0, 2.0, 4.0)  # r/r0 of the gauges on the wall
GHOST_CELLS = 3


def check(case):
    check_spacing(case)
    standoffs(case)
    r0 = charge_radius(case["charge_mass"], TNT_DENSITY)
    radius = case["sph_radius"]
    if radius <= 1.5 * r0:
        raise UserError(f"parameter 'sph_radius' = {radius:g} m must exceed 1.5 r0 = "
                        f"{1.5 * r0:.4g} m (the products expand to about 2 r0)")
    if radius + 4.0 * case["fv_dx"] >= case["fv_extent"]:
        raise UserError(f"parameter 'sph_radius' = {radius:g} m reaches beyond the FV domain "
                        f"(fv_extent = {case['fv_extent']:g} m): it must be smaller by a few "
                        "cells")
    wall = case["wall_distance"]
    if wall > 0.0:
        if wall <= r0:
            raise UserError(f"parameter 'wall_distance' = {wall:g} m puts the wall inside the "
                            f"charge (r0 = {r0:.4g} m)")
        if wall < radius + GHOST_CELLS * case["fv_dx"]:
            raise UserError(f"parameter 'wall_distance' = {wall:g} m puts the wall inside the "
                            f"SPH region (sph_radius = {radius:g} m): it must be at least "
                            f"{radius + GHOST_CELLS * case['fv_dx']:.4g} m, or sph_radius "
                            "smaller")
        if wall >= case["fv_extent"]:
            raise UserError(f"parameter 'wall_distance' = {wall:g} m is beyond the FV domain "
                            f"(fv_extent = {case['fv_extent']:g} m)")
    # the band's own checks (width, room inside the disc)
    make_band(np.zeros(3), radius, case["band_width"], case["dx"], case["fv_dx"],
              case["h_over_dx"], ghost_cells=GHOST_CELLS)


def gauge_points(case, directions=DIRECTIONS, wall_axis=1):
    """{name: point}: the gauge shells along ``directions`` ({name: unit vector in the
    case's coordinates}: (r, z) here, (x, y, z) in 3D), those at or beyond a wall
    (``wall_axis`` the coordinate it is perpendicular to) left out, and the wall gauges
    at k r0 from the axis along the first coordinate (module docstring)."""
    r0 = charge_radius(case["charge_mass"], TNT_DENSITY)
    wall = case["wall_distance"]
    out = {}
    for k in standoffs(case):
        for axis, d in directions.items():
            point = tuple(float(k * r0 * c) for c in d) + (0.0,) * (3 - len(d))
            if wall > 0.0 and point[wall_axis] >= wall:
                continue
            out[f"{axis}_{k:g}r0"] = point
    if wall > 0.0:
        for k in WALL_GAUGE_RADII:
            point = [k * r0, 0.0, 0.0]
            point[wall_axis] = wall
            out[f"wall_{k:g}r0"] = tuple(point)
    return out


def _edges(lo, hi, fine_lo, fine_hi, case):
    dx = case["fv_dx"]
    if case["fv_fine_radius"] <= 0.0:
        return uniform_edges(lo, hi, int(round((hi - lo) / dx)))
    return focused_edges(lo, hi, fine_lo, fine_hi, dx, case["fv_growth"])


def build_sph(case, half_space):
    """(SPH solver, materials): the SPH disc, charge and water rings as in
    ``undex-axisym``, no sponge."""
    dx = case["dx"]
    radius = case["sph_radius"]
    x = meridian_lattice(radius, dx, half_space)
    x = x[np.einsum("ij,ij->i", x, x) < radius * radius]
    mats = materials(case)
    state = charge_rings(case, x, mats, half_space)
    margin = 4.0 * case["h_over_dx"] * dx
    lo = np.array([0.0, 0.0 if half_space else -radius - margin, 0.0])
    hi = np.array([radius + margin, radius + margin, 0.0])
    cfg = SPHConfig(dim=2, domain_lo=lo, domain_hi=hi, h_over_dx=case["h_over_dx"],
                    alpha=case["alpha"], beta=case["beta"], delta=case["delta"],
                    cfl=case["cfl"], shifting=False, time_scheme=case["time_scheme"],
                    corrected_force=case["pressure_force"] == "corrected",
                    viscosity_form=case["viscosity_form"],
                    mirror_lo=(True, half_space, False), variable_h=case["variable_h"],
                    coordinates="axisymmetric", seed=case["seed"])
    return SPHSolver(state, mats, cfg), mats


def far_boundary(mats):
    """(non-reflecting FV boundary towards the ambient water, (rho, e, p) of that water)."""
    rho_a = mats.ambient_density[WATER]
    e_a = mats.ambient_energy[WATER]
    p_a = float(pressure(mats.kinds[WATER], mats.params[WATER], rho_a, e_a))
    return Boundary("nonreflecting", state=(rho_a, (0.0, 0.0, 0.0), p_a)), (rho_a, e_a, p_a)


def water_at_rest(case, mats, mesh, boundaries):
    """(FV solver of the case's water at rest on ``mesh``, (rho, e) of that water): the
    scheme, Courant number and EOS the coupled cases share."""
    _, (rho_a, e_a, p_a) = far_boundary(mats)
    n = mesh.n_cells
    limiter, scheme = case["fv_scheme"].split("-")
    solver = FVSolver(mesh, mats.kinds[WATER], mats.params[WATER], np.full(n, rho_a),
                      np.zeros((n, mesh.ndim)), np.full(n, p_a), boundaries=boundaries,
                      cfl=case["fv_cfl"], limiter=limiter, time_scheme=scheme,
                      material=WATER)
    return solver, (rho_a, e_a)


def build_fv(case, mats, half_space):
    """(FV solver, (rho, e) of the ambient water): the axisymmetric grid (module
    docstring), water at rest everywhere."""
    extent = case["fv_extent"]
    wall = case["wall_distance"]
    fine = case["fv_fine_radius"]
    edges_r = _edges(0.0, extent, 0.0, fine, case)
    if half_space:
        edges_z = _edges(0.0, extent, 0.0, fine, case)
    else:
        z_hi = wall if wall > 0.0 else extent
        edges_z = _edges(-extent, z_hi, -fine, min(fine, z_hi), case)
    mesh = StructuredMesh("axisymmetric", [edges_r, edges_z])
    far, _ = far_boundary(mats)
    sym = Boundary("symmetry")
    bcs = {(0, 0): sym, (0, 1): far,
           (1, 0): sym if half_space else far,
           (1, 1): Boundary("wall") if wall > 0.0 else far}
    return water_at_rest(case, mats, mesh, bcs)


def build(case):
    half_space = case["wall_distance"] <= 0.0
    sph, mats = build_sph(case, half_space)
    fv, _ = build_fv(case, mats, half_space)
    solver = couple(sph, fv, case["sph_radius"], case["band_width"], case["dx"],
                    water=WATER, ghost_cells=GHOST_CELLS)
    return solver, gauge_points(case)
