"""The step's second evaluation reuses the first one's neighbour lists (searched with a
skin): its rates must equal those from a fresh search at the midpoint positions.  The
shock cases run here with the two-stage scheme at cfl 0.3, whose midpoint stays within
the skin at these states (the half step of their RK4 at cfl 0.6 is twice as far)."""
import numpy as np
import pytest

from hybrid_uwx.io.case import load_case


@pytest.mark.parametrize("name, overrides", [
    ("undex-axisym", ["dx=0.009", "size=0.46", "time_scheme=verlet", "cfl=0.3"]),
    ("undex-3d", ["dx=0.009", "size=0.46", "time_scheme=verlet", "cfl=0.3"]),
    ("hydrostatic-2d", []),
])
def test_reused_lists_give_the_rates_of_a_fresh_search(name, overrides):
    solver, _ = load_case(name, overrides).build()
    for _ in range(3):
        solver.advance(solver.stable_dt())
    dt = solver.stable_dt()
    first = solver._first_stage()
    s = solver.particles
    fl = solver.fluid
    x = s.position.copy()
    v = s.velocity.copy()
    rho = s.density.copy()
    e = s.internal_energy.copy()
    h = s.smoothing_length.copy()
    x[fl] += 0.5 * dt * s.velocity[fl]
    v[fl] += 0.5 * dt * first["dv"]
    rho[fl] += 0.5 * dt * first["drho"]
    e[fl] += 0.5 * dt * first["de"]
    kept = solver._pairs
    reused = solver._evaluate(x.copy(), v.copy(), rho.copy(), e.copy(), h.copy(), reuse=True)
    assert solver._pairs is kept          # the lists were taken again, not searched
    fresh = solver._evaluate(x.copy(), v.copy(), rho.copy(), e.copy(), h.copy(), reuse=False)
    for key in ("drho", "dv", "de"):
        scale = np.abs(fresh[key]).max()
        np.testing.assert_allclose(reused[key], fresh[key], rtol=0, atol=1e-11 * scale)
    # a displacement beyond the skin forces a new search
    solver._pairs = kept
    far = x.copy()
    k = fl[0]
    skin = kept[2]
    far[k, 0] += (skin[k] + 0.2) * h[k]      # past that particle's own skin
    solver._evaluate(far, v.copy(), rho.copy(), e.copy(), h.copy(), reuse=True)
    assert solver._pairs is not kept


@pytest.mark.parametrize("dim", [2, 3])
def test_lists_kept_within_every_particles_skin_hold_every_pair_in_reach(dim):
    """Lists searched at (x0, h0) with each h widened by its own 1 + s_i (skins from 2 %
    to 40 %), particles then moved and their h changed as far as ``within_skin`` allows
    (each by its own share of its skin, large-h particles farther): every pair within
    h_i + h_j now, found by brute force (cKDTree), is in the kept lists; one particle
    pushed past its skin is refused."""
    from scipy.spatial import cKDTree

    from hybrid_uwx.sph.neighbours import find_neighbours
    from hybrid_uwx.sph.particle_checks import within_skin

    rng = np.random.default_rng(7 + dim)
    n = 900 if dim == 2 else 1500
    x0 = rng.uniform(0.0, 1.0, (n, dim))
    h0 = rng.uniform(0.03, 0.09, n) if dim == 2 else rng.uniform(0.06, 0.14, n)
    skin = rng.uniform(0.02, 0.4, n)
    offsets, neighbours = find_neighbours(x0, h0 * (1 + skin), x0, h0 * (1 + skin))
    kept = {(q, int(j)) for q in range(n) for j in neighbours[offsets[q]:offsets[q + 1]]}
    for trial in range(5):
        # split each particle's skin between a displacement and a growth of h
        share = rng.uniform(0.0, 1.0, n)
        direction = rng.normal(size=(n, dim))
        direction /= np.linalg.norm(direction, axis=1)[:, None]
        x = x0 + direction * (share * skin * h0)[:, None] * 0.999
        h = h0 + (1.0 - share) * skin * h0 * 0.999
        assert within_skin(x, x0, h, h0, skin)
        tree = cKDTree(x)
        reach = 2.0 * h.max()
        for i, j in tree.query_pairs(reach):
            if np.linalg.norm(x[i] - x[j]) < h[i] + h[j]:
                assert (i, j) in kept and (j, i) in kept
        # a single particle past its own skin is refused
        bad = x.copy()
        k = int(rng.integers(n))
        bad[k] = x0[k] + direction[k] * skin[k] * h0[k] * 1.01
        assert not within_skin(bad, x0, h0, h0, skin)
