"""Periodic box of Tait water with random velocities and a jittered lattice (seeded)."""
import numpy as np

from ..sph.solver import SPHSolver
from ..sph.particles import make_particles
from .sph_common import config, lattice, tait_water


def build(case):
    dim = case["dim"]
    dx = case["dx"]
    size = case["cells"] * dx
    rng = np.random.default_rng(case["seed"])
    x = lattice([0.0] * dim, [size] * dim, dx)
    x += rng.uniform(-case["jitter"], case["jitter"], x.shape) * dx
    v = rng.uniform(-case["velocity"], case["velocity"], x.shape)
    rho = np.full(x.shape[0], case["rho0"])
    state = make_particles(x, velocity=v, density=rho, mass=case["rho0"] * dx ** dim,
                       smoothing_length=case["h_over_dx"] * dx)
    cfg = config(case, dim, [0.0] * dim, [size] * dim, periodic=(True, True, True))
    solver = SPHSolver(state, tait_water(case), cfg)
    return solver, {}
