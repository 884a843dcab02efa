"""Open inflow/outflow boundaries by buffer particles (``sph.buffers``, case channel-2d).

A uniform stream is an exact solution of the SPH equations (every pair sum of a uniform
field vanishes), so it must stay uniform to round-off while particles enter through the
inflow buffer, cross the channel and leave past the outflow; the particle count changes
between steps; ids are handed out once; and the mass in the fluid region stays that of
its lattice."""
import numpy as np

import hybrid_uwx
from hybrid_uwx.cases import channel_2d
from hybrid_uwx.core.callbacks import Callback
from hybrid_uwx.core.loop import TimeLoop
from hybrid_uwx.sph.particles import BUFFER, FLUID


def test_a_uniform_stream_stays_uniform_through_inflow_and_outflow():
    case = hybrid_uwx.load_case("channel-2d", ["t_end=0.1"])
    solver, _ = case.build()
    counts = []

    class Count(Callback):
        name = "count"

        def due(self, loop):
            return True

        def __call__(self, loop):
            counts.append(loop.solver.n_items)

    n_fluid = solver.fluid.size
    first_ids = set(solver.particles.id.tolist())
    TimeLoop(solver, case["t_end"], channel_2d.callbacks(case, solver) + [Count()]).run()
    s = solver.particles
    speed = case["speed"]
    assert solver.time == case["t_end"]
    # the stream moved 0.1 m = 5 spacings: five columns in and out
    assert len(set(counts)) > 1, "the particle count never changed"
    assert s.id.max() >= len(first_ids) + 4 * 20
    assert np.unique(s.id).size == s.n
    np.testing.assert_allclose(s.velocity[:, 0], speed, rtol=0, atol=1e-12 * speed)
    np.testing.assert_allclose(s.velocity[:, 1], 0.0, rtol=0, atol=1e-12 * speed)
    np.testing.assert_allclose(s.density, case["rho0"], rtol=1e-12)
    x = s.position[:, 0]
    assert np.all(s.kind[(x >= 0.0) & (x < case["length"])] == FLUID)
    assert np.all(s.kind[(x < 0.0) | (x >= case["length"])] == BUFFER)
    assert solver.fluid.size == n_fluid
