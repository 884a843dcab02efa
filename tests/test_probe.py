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
    xs = np.concatenate([x * np.array(sg) for sg in signs])
    hs, ps, ws = (np.tile(a, len(signs)) for a in (h, p, area))
    hq = np.median(h)
    tree = cKDTree(xs)
    for point, value in zip(points[:, :2], probed):
        near = np.array(tree.query_ball_point(point, hq + hs.max()))
        r = np.linalg.norm(xs[near] - point, axis=1)
        inside = r < hq + hs[near]
        j = near[inside]
        w = np.array([kernel_value(rr, 0.5 * (hq + hh), 2) for rr, hh in zip(r[inside], hs[j])])
        w *= ws[j]
        np.testing.assert_allclose(value, np.sum(w * ps[j]) / np.sum(w), rtol=1e-12)
