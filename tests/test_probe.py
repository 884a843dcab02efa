"""Pressure probes (``SPHSolver.probe``) against a brute-force Shepard sum.

The probe searches only the particles within one largest support of a probe point or of its
mirror images, and builds images of those only.  The reference here takes every fluid
particle and its reflections in both symmetry lines of the (r, z) half-plane (r = 0, z = 0),
all pairs from scipy's k-d tree within h_q + h_j, the kernel at (h_q + h_j)/2 and the
meridian-area weights, h_q the median h of the fluid particles: the same sum written
without any of the probe's shortcuts.
"""
import numpy as np
from scipy.spatial import cKDTree

from hybrid_uwx.io.case import load_case
from hybrid_uwx.sph import axisymmetric
from hybrid_uwx.sph.kernels import kernel_value


def test_probe_equals_a_brute_force_shepard_sum_with_mirror_images():
    solver, gauges = load_case("undex-axisym", ["dx=0.005", "size=0.34",
                                                "sponge_width=0.02",
                                                "gauge_standoffs=7,"]).build()
    for _ in range(40):  # the products expand: h now varies over the particles
        solver.advance(solver.stable_dt())
    s = solver.state
    fl = solver.fluid
    assert s.smoothing_length[fl].max() > 1.5 * s.smoothing_length[fl].min()
    points = np.array(list(gauges.values()) + [[0.0, 0.0, 0.0], [0.002, 0.03, 0.0],
                                               [0.05, 0.001, 0.0]], float)
    probed = solver.probe(points)

    x = s.position[fl, :2]
    h = s.smoothing_length[fl]
    p = solver.fields()["pressure"][fl]
    area = axisymmetric.meridian_area(s.mass[fl], s.density[fl], x[:, 0])
    signs = [(1, 1), (-1, 1), (1, -1), (-1, -1)]
    source_x = np.concatenate([x * np.array(sign) for sign in signs])
    source_h, source_p, source_area = (np.tile(a, len(signs)) for a in (h, p, area))
    probe_h = np.median(h)
    tree = cKDTree(source_x)
    for point, value in zip(points[:, :2], probed):
        near = np.array(tree.query_ball_point(point, probe_h + source_h.max()))
        distance = np.linalg.norm(source_x[near] - point, axis=1)
        inside = distance < probe_h + source_h[near]
        j = near[inside]
        weight = np.array([kernel_value(r, 0.5 * (probe_h + hj), 2)
                           for r, hj in zip(distance[inside], source_h[j])]) * source_area[j]
        np.testing.assert_allclose(value, np.sum(weight * source_p[j]) / np.sum(weight),
                                   rtol=1e-12)
