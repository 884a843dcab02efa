"""Gauge sampling (``SPHSolver.sample``, FV ``probe``) against brute-force sums.

The SPH sample searches only the particles within one largest support of a point or of its
mirror images, and builds images of those only.  The reference here takes every fluid
particle and its reflections in both symmetry lines of the (r, z) half-plane (r = 0, z = 0),
all pairs from scipy's k-d tree within h_q + h_j, the kernel at (h_q + h_j)/2 and the
meridian-area weights, h_q the median h of the fluid particles, and solves the linear
weighted least-squares fit with numpy: the same fit written without any of the shortcuts.
"""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from hybrid_uwx.io.case import load_case
from hybrid_uwx.sph import axisymmetric
from hybrid_uwx.sph.kernels import kernel_value


def test_sph_sample_equals_a_brute_force_linear_fit_with_mirror_images():
    solver, gauges = load_case("undex-axisym", ["dx=0.005", "size=0.34",
                                                "sponge_width=0.02",
                                                "gauge_standoffs=7,"]).build()
    for _ in range(40):  # the products expand: h now varies over the particles
        solver.advance(solver.stable_dt())
    s = solver.particles
    fl = solver.fluid
    assert s.smoothing_length[fl].max() > 1.5 * s.smoothing_length[fl].min()
    points = np.array(list(gauges.values()) + [[0.0, 0.0, 0.0], [0.002, 0.03, 0.0],
                                               [0.05, 0.001, 0.0], [0.02, 0.01, 0.015]],
                      float)
    sampled = solver.sample(points, ("pressure",))["pressure"]

    x = s.position[fl, :2]
    h = s.smoothing_length[fl]
    p = solver.fields()["pressure"][fl]
    area = axisymmetric.meridian_area(s.mass[fl], s.density[fl], x[:, 0])
    signs = [(1, 1), (-1, 1), (1, -1), (-1, -1)]
    source_x = np.concatenate([x * np.array(sign) for sign in signs])
    source_h, source_p, source_area = (np.tile(a, len(signs)) for a in (h, p, area))
    probe_h = np.median(h)
    tree = cKDTree(source_x)
    meridian = np.stack([np.hypot(points[:, 0], points[:, 2]), points[:, 1]], axis=1)
    for point, value in zip(meridian, sampled):
        near = np.array(tree.query_ball_point(point, probe_h + source_h.max()))
        distance = np.linalg.norm(source_x[near] - point, axis=1)
        inside = distance < probe_h + source_h[near]
        j = near[inside]
        weight = np.array([kernel_value(r, 0.5 * (probe_h + hj), 2)
                           for r, hj in zip(distance[inside], source_h[j])]) * source_area[j]
        basis = np.column_stack([np.ones(j.size), (source_x[j] - point) / probe_h])
        coefficients = np.linalg.solve(basis.T @ (weight[:, None] * basis),
                                       basis.T @ (weight * source_p[j]))
        expected = np.clip(coefficients[0], source_p[j].min(), source_p[j].max())
        np.testing.assert_allclose(value, expected, rtol=1e-9)


@pytest.mark.parametrize("geometry", ["spherical", "axisymmetric", "planar2d", "planar3d"])
def test_fv_probe_is_multilinear_in_the_cell_centres_of_the_whole_grid(geometry):
    """The FV probe reads only the cells around each point; it must equal scipy's
    multilinear interpolation over the pressure of every cell, clamped to the mesh."""
    from scipy.interpolate import RegularGridInterpolator

    from hybrid_uwx.eos import STIFFENED_GAS, stiffened_gas_params
    from hybrid_uwx.fv import FVSolver, box_mesh, line_mesh
    from hybrid_uwx.fv.mesh import StructuredMesh, focused_edges

    rng = np.random.default_rng(7)
    if geometry == "spherical":
        mesh = line_mesh(0.0, 1.0, 30, geometry="spherical", ratio=1.03)
    elif geometry == "axisymmetric":
        mesh = box_mesh([(0.0, 1.0), (-1.0, 1.0)], [13, 17], geometry="axisymmetric",
                        ratios=[1.05, 0.98])
    elif geometry == "planar2d":
        mesh = box_mesh([(0.0, 1.0), (0.0, 2.0)], [11, 9])
    else:
        mesh = StructuredMesh("planar", [focused_edges(0.0, 1.0, 0.3, 0.6, 0.05, 1.2)] * 3)
    n = mesh.n_cells
    kind, params = STIFFENED_GAS, stiffened_gas_params()
    rho = 1000.0 * (1.0 + 0.01 * rng.random(n))
    vel = np.zeros((n, 3))
    vel[:, :mesh.ndim] = rng.normal(0.0, 5.0, (n, mesh.ndim))
    p = 1e5 + 1e7 * rng.random(n)
    solver = FVSolver(mesh, kind, params, rho, vel[:, :mesh.ndim], p)
    points = rng.uniform(-0.2, 2.2, (40, 3))
    points[:4] = 0.0
    points[4, :] = [1.0, 2.0, 1.0]
    if geometry == "spherical":
        coords = np.linalg.norm(points, axis=1)[:, None]
    elif geometry == "axisymmetric":
        coords = np.stack([np.hypot(points[:, 0], points[:, 2]), points[:, 1]], axis=1)
    else:
        coords = points[:, :mesh.ndim]
    grids = [mesh.centres[d][mesh.lo[d]:mesh.hi[d]] for d in range(mesh.ndim)]
    coords = np.stack([np.clip(coords[:, d], grids[d][0], grids[d][-1])
                       for d in range(mesh.ndim)], axis=1)
    _, _, p_all, _ = solver.primitive_fields()
    if mesh.ndim == 1:
        expected = np.interp(coords[:, 0], grids[0], p_all)
    else:
        expected = RegularGridInterpolator(grids, p_all.reshape(mesh.shape[:mesh.ndim]))(coords)
    np.testing.assert_allclose(solver.probe(points), expected, rtol=1e-13, atol=0.0)
