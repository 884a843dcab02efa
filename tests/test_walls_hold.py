"""Walls that hold: no fluid particle enters a ghost wall on any step of a still tank or of
a dam break, and in still water the first row keeps its lattice place, half a spacing off
the wall (``sph.walls.limit_shift_at_walls``).

Without the shifting limit the dam break's free-surface particles at the left wall are
shifted through it (x < 0 from T = 0.33) and the tongue's into the bed, and a still tank's
first row creeps from 0.5 to 0.29 spacings off the side wall where the free surface meets
it (validation/dambreak/RESULTS.md).
"""
import numpy as np
import pytest

import hybrid_uwx
from hybrid_uwx.core.callbacks import Callback
from hybrid_uwx.core.loop import run_to
from hybrid_uwx.sph.walls import limit_shift_at_walls, wall_planes
from hybrid_uwx.sph.particles import WALL

# still water: the first row stays within the settling's jitter (a few hundredths of a
# spacing) of its lattice place
STILL_CLOSEST = 0.45  # spacings


class WallGap(Callback):
    """After every step, the least distance of a fluid particle to each wall plane
    ``(axis, value, side)``, in spacings (negative: inside the wall)."""

    name = "wall_gap"

    def __init__(self, planes, dx):
        self.planes = planes
        self.dx = dx
        self.steps = 0
        self.least = np.inf

    def due(self, loop):
        return True

    def __call__(self, loop):
        s = loop.solver
        x = s.particles.position[s.fluid]
        for axis, value, side in self.planes:
            gap = (x[:, axis] - value) if side < 0 else (value - x[:, axis])
            self.least = min(self.least, gap.min() / self.dx)
        self.steps += 1


def least_gap(name, overrides, planes):
    case = hybrid_uwx.load_case(name, overrides)
    solver, _ = case.build()
    gap = WallGap(planes(case), case["dx"])
    loop = run_to(solver, case["t_end"], [gap])
    assert gap.steps == loop.step > 0
    print(f"{name}: {loop.step} steps, closest to a wall {gap.least:.3f} dx")
    return gap.least


def test_the_first_row_of_a_still_tank_keeps_its_place_off_the_walls():
    least = least_gap("hydrostatic-2d", {"dx": 0.025, "t_end": 0.25},
                      lambda c: [(0, 0.0, -1), (0, c["width"], 1), (1, 0.0, -1)])
    assert least > STILL_CLOSEST


@pytest.mark.parametrize("wall_slip", ["free-slip", "no-slip"])
def test_no_particle_enters_a_wall_in_a_dam_break(wall_slip):
    L = 0.146
    # L/dx = 10 to T = 2.9, past the left-wall and bed crossings of unheld walls (T = 0.33
    # and 0.41) and the surge's arrival at the far wall (T ~ 2.6)
    least = least_gap("dambreak-2d", {"dx": L / 10, "t_end": 0.25, "wall_slip": wall_slip},
                      lambda c: [(0, 0.0, -1), (0, 4 * L, 1), (1, 0.0, -1)])
    assert least > 0.0


def _bed(dx, rows=3, columns=12):
    """Face ghosts of the bed y = 0 (rows below it), their mirror points and flips."""
    gx, gy = np.meshgrid((np.arange(columns) - columns / 2 + 0.5) * dx,
                         -(np.arange(rows) + 0.5) * dx, indexing="ij")
    ghosts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    mirror = ghosts * [1.0, -1.0]
    flip = np.tile([1.0, -1.0], (ghosts.shape[0], 1))
    return ghosts, mirror, flip


def _one_particle_over_the_bed(height, dx):
    ghosts, mirror, flip = _bed(dx)
    x = np.vstack([[[0.1 * dx, height]], ghosts])
    mirror = np.vstack([[[0.0, 0.0]], mirror])
    flip = np.vstack([[[1.0, 1.0]], flip])
    kind = np.r_[0, np.full(ghosts.shape[0], WALL)]
    planes = wall_planes(x, mirror, flip, kind, WALL, np.zeros(0, np.int64), np.ones((0, 2)),
                         np.zeros((0, 2)))
    x3 = np.zeros((x.shape[0], 3))
    x3[:, :2] = x
    return x3, planes, np.array([0, x.shape[0]]), np.arange(x.shape[0])


def test_shifting_stops_half_a_spacing_from_the_wall():
    dx = 0.01
    x3, planes, offsets, neighbours = _one_particle_over_the_bed(0.55 * dx, dx)
    shift = np.array([[0.02 * dx, -0.1 * dx, 0.0]])
    limit_shift_at_walls(np.array([0]), offsets, neighbours, x3, *planes, np.array([dx / 2]),
                         shift)
    # the normal part stops at the first row's place; the tangential part is kept
    np.testing.assert_allclose(shift[0], [0.02 * dx, -0.05 * dx, 0.0], rtol=1e-12)
    away = np.array([[0.0, 0.05 * dx, 0.0]])
    limit_shift_at_walls(np.array([0]), offsets, neighbours, x3, *planes, np.array([dx / 2]),
                         away)
    np.testing.assert_array_equal(away[0], [0.0, 0.05 * dx, 0.0])
