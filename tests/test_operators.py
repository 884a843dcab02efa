"""Renormalised (kernel-gradient-corrected) operators: exactness and convergence."""
import numpy as np
import pytest

from hybrid_uwx.sph.neighbours import find_neighbours
from hybrid_uwx.sph.operators import corrected_divergence, renormalised_gradients


def lattice(n, dim, jitter, rng, size=1.0):
    dx = size / n
    axes = [(np.arange(n) + 0.5) * dx] * dim
    x = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, dim)
    return x + jitter * dx * rng.uniform(-1, 1, x.shape), dx


def gradients(x, dx, field, h_over_dx=2.0, field_b=None):
    n, dim = x.shape
    x3 = np.zeros((n, 3))
    x3[:, :dim] = x
    h = np.full(n, h_over_dx * dx)
    offsets, neighbours = find_neighbours(x3, h, x3, h)
    volume = np.full(n, dx ** dim)
    targets = np.arange(n)
    correction = np.empty((n, 3, 3))
    indicator = np.empty(n)
    ga = np.empty((n, 3))
    gb = np.empty((n, 3))
    fb = field if field_b is None else field_b
    renormalised_gradients(targets, offsets, neighbours, x3, volume, h, dim,
                           np.zeros(n, dtype=np.int64), field, fb, True, correction,
                           indicator, ga, gb, np.zeros((n, 3)), False, np.empty(n))
    return ga[:, :dim], gb[:, :dim], indicator, correction, (targets, offsets, neighbours,
                                                             x3, volume, h)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_corrected_gradient_is_exact_for_linear_fields_on_jittered_particles(dim):
    rng = np.random.default_rng(dim)
    n = {1: 60, 2: 24, 3: 10}[dim]
    x, dx = lattice(n, dim, 0.25, rng)
    slope = np.array([2.0, -5.0, 0.5])[:dim]
    f = 3.0 + x @ slope
    ga, _, indicator, _, _ = gradients(x, dx, f)
    # every particle, edges and corners of the block included (truncated supports)
    assert np.max(np.abs(ga - slope)) < 1e-10 * np.abs(slope).max()


def test_corrected_gradient_is_exact_below_a_free_surface():
    rng = np.random.default_rng(4)
    x, dx = lattice(30, 2, 0.2, rng)
    keep = x[:, 1] < 0.5  # a half-filled box: the top rows have truncated supports
    x = x[keep]
    f = 1.0 - 7.0 * x[:, 0] + 4.0 * x[:, 1]
    ga, _, indicator, _, _ = gradients(x, dx, f)
    assert np.max(np.abs(ga - [-7.0, 4.0])) < 1e-10
    # the free-surface indicator separates the surface row from the interior
    top = x[:, 1] > 0.5 - dx
    inner = (x[:, 1] < 0.5 - 4 * dx) & (x[:, 1] > 4 * dx) & (x[:, 0] > 4 * dx) & (x[:, 0] < 1 - 4 * dx)
    assert np.all(indicator[top] < 0.75)
    assert np.all(indicator[inner] > 0.75)


def test_corrected_divergence_is_exact_for_linear_vector_fields():
    rng = np.random.default_rng(9)
    x, dx = lattice(12, 3, 0.25, rng)
    a = np.array([[1.0, 2.0, -1.0], [0.5, -3.0, 2.0], [4.0, 1.0, 0.25]])
    u = x @ a.T
    n = len(x)
    _, _, _, correction, (targets, offsets, neighbours, x3, volume, h) = gradients(x, dx, u[:, 0])
    div = np.empty(n)
    corrected_divergence(targets, offsets, neighbours, x3, volume, h, 3, correction, u, div)
    assert np.max(np.abs(div - np.trace(a))) < 1e-10


@pytest.mark.parametrize("dim", [2, 3])
def test_corrected_gradient_converges_at_second_order_for_a_smooth_field(dim):
    errors = []
    sizes = [16, 32, 64] if dim == 2 else [16, 24, 32]
    for n in sizes:
        x, dx = lattice(n, dim, 0.0, np.random.default_rng(0))
        k = 2 * np.pi
        f = np.sin(k * x[:, 0]) * np.cos(k * x[:, 1])
        exact = np.stack([k * np.cos(k * x[:, 0]) * np.cos(k * x[:, 1]),
                          -k * np.sin(k * x[:, 0]) * np.sin(k * x[:, 1])], axis=1)
        ga, _, _, _, _ = gradients(x, dx, f)
        # at least one kernel radius (2h) from the block's edges at every resolution
        interior = np.all((x > 0.3) & (x < 0.7), axis=1)
        errors.append(np.sqrt(np.mean((ga[interior, :2] - exact[interior]) ** 2)) / k)
    orders = np.log(np.array(errors[:-1]) / np.array(errors[1:])) / np.log(np.array(sizes[1:]) / np.array(sizes[:-1]))
    assert np.all(orders > 1.8), (errors, orders)


def test_divergence_of_the_renormalisation_pass_matches_corrected_divergence():
    """The divergence contracted in renormalised_gradients is the same sum as
    corrected_divergence (to round-off) on jittered 3D particles, and exact for a linear
    field (truncated supports at the faces included)."""
    rng = np.random.default_rng(7)
    x, dx = lattice(9, 3, 0.25, rng)
    n = x.shape[0]
    h = np.full(n, 1.3 * dx)
    offsets, neighbours = find_neighbours(x, h, x, h)
    volume = np.full(n, dx ** 3)
    grad = np.array([[0.3, -1.2, 0.5], [2.0, 0.1, -0.7], [0.4, 0.9, 1.1]])
    targets = np.arange(n)
    correction = np.empty((n, 3, 3))
    scratch = (np.empty(n), np.empty((n, 3)), np.empty((n, 3)))
    material = np.zeros(n, dtype=np.int64)
    field = np.zeros(n)
    for u, exact in ((x @ grad.T + rng.normal(0.0, 0.05, (n, 3)), None),
                     (x @ grad.T, np.trace(grad))):
        div = np.empty(n)
        renormalised_gradients(targets, offsets, neighbours, x, volume, h, 3, material,
                               field, field, False, correction, *scratch, u, True, div)
        reference = np.empty(n)
        corrected_divergence(targets, offsets, neighbours, x, volume, h, 3, correction, u,
                             reference)
        np.testing.assert_allclose(div, reference, rtol=1e-10,
                                   atol=1e-10 * np.abs(reference).max())
        if exact is not None:
            np.testing.assert_allclose(div, exact, rtol=1e-9)
