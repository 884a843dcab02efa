"""The step's second evaluation reuses the first one's neighbour lists (searched with a
skin): its rates must equal those from a fresh search at the midpoint positions."""
import numpy as np
import pytest

from hybrid_uwx.io.case import load_case


@pytest.mark.parametrize("name, overrides", [
    ("undex-axisym", ["dx=0.009", "size=0.46"]),
    ("undex-3d", ["dx=0.009", "size=0.46"]),
    ("hydrostatic-2d", []),
])
def test_reused_lists_give_the_rates_of_a_fresh_search(name, overrides):
    solver, _ = load_case(name, overrides).build()
    for _ in range(3):
        solver.advance(solver.stable_dt())
    dt = solver.stable_dt()
    first = solver._first_stage()
    s = solver.state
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
    far[fl[0]] += 0.2 * h.min()
    solver._evaluate(far, v.copy(), rho.copy(), e.copy(), h.copy(), reuse=True)
    assert solver._pairs is not kept
