"""Cell-list neighbour search against brute force (scipy cKDTree), images included."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from hybrid_uwx.sph.adaptive_search import find_neighbours_adaptive
from hybrid_uwx.sph.neighbours import build_images, find_neighbours, spatial_order


def brute_force_pairs(qx, qh, sx, sh):
    """Sets of j with |x_q - x_j| < h_q + h_j, from cKDTree candidates within the largest
    possible support, filtered by the exact distance."""
    tree = cKDTree(sx)
    candidates = tree.query_ball_point(qx, qh + sh.max())
    out = []
    for q, cand in enumerate(candidates):
        cand = np.asarray(cand, dtype=int)
        d = np.linalg.norm(sx[cand] - qx[q], axis=1)
        out.append(set(cand[d < qh[q] + sh[cand]].tolist()))
    return out


def point_sets(kind, dim, rng):
    if kind == "random":
        return rng.random((1500, dim))
    if kind == "clustered":
        centres = rng.random((5, dim))
        pts = centres[rng.integers(0, 5, 1500)] + 0.03 * rng.standard_normal((1500, dim))
        return pts
    n = {1: 400, 2: 30, 3: 11}[dim]
    axes = [np.arange(n) / n] * dim
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, dim)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("kind", ["random", "clustered", "lattice"])
@pytest.mark.parametrize("variable_h", [False, True])
def test_cell_list_gives_exactly_the_brute_force_pairs(dim, kind, variable_h):
    rng = np.random.default_rng(7)
    x = point_sets(kind, dim, rng)
    spacing = len(x) ** (-1.0 / dim)
    h = np.full(len(x), 1.37 * spacing)
    if variable_h:
        h *= 0.5 + rng.random(len(x))
    offsets, neighbours = find_neighbours(x, h, x, h)
    expected = brute_force_pairs(x, h, x, h)
    for q in range(len(x)):
        found = neighbours[offsets[q]:offsets[q + 1]]
        assert len(found) == len(set(found.tolist()))
        assert set(found.tolist()) == expected[q]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kind", ["random", "clustered", "lattice"])
@pytest.mark.parametrize("spread", [1.5, 6.0])
def test_adaptive_search_gives_the_brute_force_pairs_with_a_few_large_h(dim, kind, spread):
    """Cells sized for the typical h, a 5 % minority (the expanding products) with h up to
    ``spread`` times larger (6: the two-level search over blocks of cells; 1.5: one level),
    queries distinct from the sources; repeated searches share one scratch buffer, so the
    second, larger one must not see the first's leftovers."""
    rng = np.random.default_rng(11)
    x = point_sets(kind, dim, rng)
    spacing = len(x) ** (-1.0 / dim)
    h = np.full(len(x), 1.3 * spacing)
    big = rng.random(len(x)) < 0.05
    h[big] *= 1.0 + (spread - 1.0) * rng.random(big.sum())
    queries = x[::3] + 0.1 * spacing * rng.standard_normal((len(x[::3]), dim))
    qh = h[::3]
    def pad(a):   # the adaptive search takes 3-column positions (the solver pads them)
        return np.hstack([a, np.zeros((len(a), 3 - dim))])

    for qx, hq in ((queries[:200], qh[:200]), (queries, qh)):
        offsets, neighbours = find_neighbours_adaptive(pad(qx), hq, pad(x), h)
        expected = brute_force_pairs(qx, hq, x, h)
        for q in range(len(qx)):
            found = neighbours[offsets[q]:offsets[q + 1]]
            assert len(found) == len(set(found.tolist()))
            assert set(found.tolist()) == expected[q]


def test_query_points_outside_the_sources_are_handled():
    rng = np.random.default_rng(1)
    src = rng.random((800, 2))
    h = np.full(800, 0.04)
    q = rng.random((100, 2)) * 1.4 - 0.2
    qh = np.full(100, 0.05)
    offsets, neighbours = find_neighbours(q, qh, src, h)
    expected = brute_force_pairs(q, qh, src, h)
    for k in range(100):
        assert set(neighbours[offsets[k]:offsets[k + 1]].tolist()) == expected[k]


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_periodic_images_reproduce_minimum_image_search(dim):
    rng = np.random.default_rng(11)
    n = {1: 300, 2: 900, 3: 1500}[dim]
    x = rng.random((n, dim))
    h = np.full(n, 0.6 * n ** (-1.0 / dim) * 2)
    cutoff = 2 * h.max()
    src, pos, sign = build_images(x, np.zeros(dim), np.ones(dim), [True] * dim,
                                  [False] * dim, [False] * dim, cutoff)
    assert np.all(sign == 1)
    ext = np.concatenate([x, pos])
    ext_h = np.concatenate([h, h[src]])
    owner = np.concatenate([np.arange(n), src])
    offsets, neighbours = find_neighbours(x, h, ext, ext_h)
    tree = cKDTree(x, boxsize=1.0)
    for q in range(n):
        got = sorted(owner[neighbours[offsets[q]:offsets[q + 1]]].tolist())
        ref = sorted(j for j in tree.query_ball_point(x[q], 2 * h[0] * (1 - 1e-12)))
        assert got == ref


def test_mirror_images_are_reflections_with_flipped_normal_component():
    rng = np.random.default_rng(5)
    x = rng.random((500, 2))
    src, pos, sign = build_images(x, [0.0, 0.0], [1.0, 1.0], [False, False],
                                  [True, False], [False, True], 0.1)
    for k in range(len(src)):
        p = x[src[k]]
        expect = p.copy()
        flip = np.ones(2)
        if sign[k, 0] < 0:
            expect[0] = -p[0]
            flip[0] = -1
        if sign[k, 1] < 0:
            expect[1] = 2.0 - p[1]
            flip[1] = -1
        assert np.allclose(pos[k], expect, atol=1e-15)
        assert np.array_equal(sign[k], flip)
    # every particle within the cutoff of a mirror plane has its image, and no others
    near_x = x[:, 0] < 0.1
    near_y = x[:, 1] > 0.9
    expected = near_x.sum() + near_y.sum() + (near_x & near_y).sum()
    assert len(src) == expected


def test_spatial_order_is_a_permutation_grouping_cells():
    rng = np.random.default_rng(2)
    x = rng.random((1000, 3))
    order = spatial_order(x, 0.1)
    assert np.array_equal(np.sort(order), np.arange(1000))
    cells = np.floor((x[order] - x.min(axis=0) + 1e-12) / 0.1).astype(int)
    key = (cells[:, 2] * 100 + cells[:, 1]) * 100 + cells[:, 0]
    assert np.all(np.diff(key) >= 0)
