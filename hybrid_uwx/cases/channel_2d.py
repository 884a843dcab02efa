"""A uniform stream through open inflow/outflow boundaries (``sph.buffers``).

Tait water at rest density and uniform velocity fills [0, length) x [0, height), periodic in
y, with buffer layers one kernel support wide beyond x = 0 and x = length.  The exact
solution is the uniform stream itself: the particle sums of a uniform field vanish, so the
state must stay uniform while particles enter, cross and leave, and the particle count
changes as columns are added at the inflow and removed past the outflow."""
import numpy as np

from ..sph.buffers import OpenBoundaries
from ..sph.kernels import SUPPORT
from ..sph.particles import BUFFER, FLUID, make_particles
from ..sph.solver import SPHSolver
from .sph_common import config, lattice, tait_water


def _width(case):
    """Buffer width: the kernel support, in whole spacings."""
    dx = case["dx"]
    return np.ceil(SUPPORT * case["h_over_dx"]) * dx


def build(case):
    dx = case["dx"]
    length, height = case["length"], case["height"]
    width = _width(case)
    x = lattice([-width, 0.0], [length + width, height], dx)
    inside = (x[:, 0] >= 0.0) & (x[:, 0] < length)
    rho0 = case["rho0"]
    v = np.tile([case["speed"], 0.0], (x.shape[0], 1))
    particles = make_particles(x, velocity=v, density=rho0, mass=rho0 * dx * dx,
                               smoothing_length=case["h_over_dx"] * dx,
                               kind=np.where(inside, FLUID, BUFFER))
    cfg = config(case, 2, [-width, 0.0], [length + width, height],
                 periodic=(False, True, False))
    return SPHSolver(particles, tait_water(case), cfg), {
        "centre": [0.5 * length, 0.5 * height, 0.0]}


def callbacks(case, solver, out=None):
    """The open boundaries: inflow at x = 0, outflow at x = length."""
    dx = case["dx"]
    column = lattice([0.0, 0.0], [dx, case["height"]], dx)
    inflow = {"velocity": [case["speed"], 0.0], "density": case["rho0"],
              "internal_energy": 0.0, "mass": case["rho0"] * dx * dx,
              "smoothing_length": case["h_over_dx"] * dx, "material": 0}
    reach = SUPPORT * case["h_over_dx"] * dx
    return [OpenBoundaries(solver, 0, 0.0, case["length"], _width(case), reach, dx, column,
                           inflow)]
