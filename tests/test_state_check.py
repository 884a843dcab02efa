"""The one-pass soundness check of an SPH state (``SPHSolver.is_sound``) against the full
scan it stands in front of (``SPHSolver.health`` plus the driver's scan of every field):
both must call the same states sound, for a state after some steps and for each defect
the scan names (a non-finite value in each field, density <= 0, pressure below the
floor, a particle outside the domain)."""
import numpy as np
import pytest

from hybrid_uwx.core.callbacks import state_problem as _state_problem
from hybrid_uwx.io.case import load_case

MIN_PRESSURE = -1.0e12


def _stepped_solver():
    case = load_case("undex-axisym", ["dx=0.005", "size=0.34", "sponge_width=0.02",
                                      "gauge_standoffs=7,"])
    solver, _ = case.build()
    for _ in range(5):
        solver.advance(solver.stable_dt())
    return solver


def _full_scan(solver):
    """The driver's verdict without the fast path: health, then every output field."""

    class Plain:
        def __init__(self, inner):
            self.health = inner.health
            self.fields = inner.fields

    return _state_problem(Plain(solver), MIN_PRESSURE)


def _spoil(solver, what, i):
    s = solver.particles
    if what == "position":
        s.position[i, 1] = np.nan
    elif what == "outside":
        s.position[i, 0] = 10.0
    elif what == "velocity":
        s.velocity[i, 0] = np.inf
    elif what == "density":
        s.density[i] = np.nan
    elif what == "negative density":
        s.density[i] = -1.0
    elif what == "internal_energy":
        s.internal_energy[i] = np.nan
    elif what == "mass":
        s.mass[i] = np.nan
    elif what == "smoothing_length":
        s.smoothing_length[i] = np.inf
    elif what == "pressure below the floor":
        # detonation products (no cut-off) with a hugely negative energy: p ~ -5e15 Pa
        i = int(np.flatnonzero(s.material == 1)[0])
        s.internal_energy[i] = -1.0e13
    solver._fields = None


def test_a_sound_state_passes_both_checks():
    solver = _stepped_solver()
    assert solver.is_sound(MIN_PRESSURE)
    assert _full_scan(solver) is None


@pytest.mark.parametrize("what", ["position", "outside", "velocity", "density",
                                  "negative density", "internal_energy", "mass",
                                  "smoothing_length", "pressure below the floor"])
def test_every_defect_the_full_scan_names_fails_the_fast_check(what):
    solver = _stepped_solver()
    water = int(np.flatnonzero(solver.particles.material == 0)[10])
    _spoil(solver, what, water)
    assert _full_scan(solver) is not None
    assert not solver.is_sound(MIN_PRESSURE)
