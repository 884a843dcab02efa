"""The time loop and its callbacks (``core.loop``, ``core.callbacks``) on a solver whose
exact answer is known: a uniform state whose pressure grows linearly in time,
p(t) = P0 + RATE t.  Gauge rows on simulated time must sit at exactly k gauge_dt with the
exact pressure there, whatever the step (so a sub-cycled solver gives the same records);
a loop stopped, saved and restored must continue to the same rows; a collapsing step stops
the run with a message naming step and time."""
import numpy as np
import pytest

from hybrid_uwx.core.callbacks import Gauges
from hybrid_uwx.core.loop import TimeLoop, run_to
from hybrid_uwx.core.protocol import Solver
from hybrid_uwx.errors import RunFailure

P0, RATE = 1.0e5, 3.0e7  # Pa, Pa/s


class Ramp:
    """A protocol solver: one uniform cell whose pressure is P0 + RATE t."""

    def __init__(self, dt):
        self.time = 0.0
        self.n_items = 1
        self.dt = dt

    def stable_dt(self):
        return self.dt

    def advance(self, dt):
        self.time += dt

    def sample(self, points, names=("pressure",)):
        m = np.asarray(points).reshape(-1, 3).shape[0]
        return {"pressure": np.full(m, P0 + RATE * self.time)}

    def owns(self, points):
        return np.ones(np.asarray(points).reshape(-1, 3).shape[0], dtype=bool)

    def fields(self):
        return {"position": np.zeros((1, 3)), "pressure": np.array([P0 + RATE * self.time])}

    def health(self):
        return None

    def diagnostics(self):
        return {"mass": 1.0, "momentum": [0.0, 0.0, 0.0], "energy": 1.0}

    def get_state(self):
        return {"time": self.time}

    def set_state(self, state):
        self.time = float(state["time"])


def _rows(dt, gauge_dt, t_end=0.01):
    gauges = Gauges(np.zeros((2, 3)), ["a", "b"], gauge_dt)
    run_to(Ramp(dt), t_end, [gauges])
    return gauges.record.arrays()


def test_the_ramp_satisfies_the_protocol():
    assert isinstance(Ramp(1.0), Solver)


def test_gauge_rows_on_simulated_time_do_not_depend_on_the_step():
    gauge_dt = 1.0e-3
    coarse_t, coarse_p = _rows(3.0e-4, gauge_dt)
    fine_t, fine_p = _rows(7.0e-5, gauge_dt)
    expected_t = np.arange(11) * gauge_dt
    np.testing.assert_allclose(coarse_t, expected_t, rtol=0, atol=1e-15)
    np.testing.assert_allclose(fine_t, expected_t, rtol=0, atol=1e-15)
    exact = P0 + RATE * expected_t
    np.testing.assert_allclose(coarse_p[:, 0], exact, rtol=1e-12)
    np.testing.assert_allclose(fine_p, coarse_p, rtol=1e-12)


def test_without_gauge_dt_there_is_a_row_after_every_step():
    t, p = _rows(3.0e-4, 0.0, t_end=3.0e-3)
    assert t.size == 11  # the start and ten steps (the last one shortened to t_end)
    np.testing.assert_allclose(p[:, 1], P0 + RATE * t, rtol=1e-12)


def test_a_restored_loop_continues_to_the_rows_of_an_uninterrupted_one():
    reference_t, reference_p = _rows(3.0e-4, 1.0e-3)
    gauges = Gauges(np.zeros((2, 3)), ["a", "b"], 1.0e-3)
    first = TimeLoop(Ramp(3.0e-4), 0.01, [gauges], max_steps=17)
    first.start()
    first.run()
    saved, solver_state = first.get_state(), first.solver.get_state()
    rows = gauges.record.rows
    gauges.record.write(-1.0, [0.0, 0.0])  # written after the checkpoint: must go
    solver = Ramp(3.0e-4)
    solver.set_state(solver_state)
    second = TimeLoop(solver, 0.01, [gauges])
    second.set_state(saved)
    assert gauges.record.rows == rows
    second.run()
    t, p = gauges.record.arrays()
    np.testing.assert_array_equal(t, reference_t)
    np.testing.assert_array_equal(p, reference_p)


def test_a_collapsing_step_stops_the_run_naming_step_and_time():
    class Collapsing(Ramp):
        def stable_dt(self):
            return 1.0e-3 if self.time < 2.5e-3 else 1.0e-11

    with pytest.raises(RunFailure, match=r"step 3, t = 0.003 s: time step collapsed"):
        run_to(Collapsing(1.0e-3), 1.0, min_dt=1.0e-9)
