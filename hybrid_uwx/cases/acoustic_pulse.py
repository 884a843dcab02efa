"""A plane Gaussian density pulse at rest in a periodic tube (1D) or strip (2D) splits into two pulses of half the
amplitude travelling at +-c0; linear acoustics (d'Alembert) gives the pressure exactly:
p'(x, t) = [p0'(x - c0 t) + p0'(x + c0 t)] / 2 with p0' = c0^2 rho0'."""
import numpy as np

from ..errors import UserError
from ..sph.solver import SPHSolver
from ..sph.particles import make_particles
from .sph_common import config, lattice, tait_water


def initial_density_perturbation(case, x):
    """rho'(x) of the initial pulse, periodic images summed."""
    L = case["length"]
    out = np.zeros_like(x)
    for k in (-1, 0, 1):
        out += np.exp(-((x - 0.5 * L + k * L) / case["width"]) ** 2)
    return case["rho0"] * case["amplitude"] * out


def exact_pressure(case, x, t):
    """Linear-acoustics pressure perturbation [Pa] at positions x and time t."""
    c0 = case["c0"]
    L = case["length"]
    left = np.mod(x - c0 * t, L)
    right = np.mod(x + c0 * t, L)
    return 0.5 * c0 ** 2 * (initial_density_perturbation(case, left)
                            + initial_density_perturbation(case, right))


def check(case):
    if case["width"] < 2 * case["dx"]:
        raise UserError(f"parameter 'dx' = {case['dx']:g} is too coarse for a pulse of width "
                        f"{case['width']:g} m: need at least 2 particles across it")


def build(case):
    L = case["length"]
    dx = case["dx"]
    dim = case["dim"]
    hi = [L] if dim == 1 else [L, case["strip_rows"] * dx]
    x = lattice([0.0] * dim, hi, dx)
    rho = case["rho0"] + initial_density_perturbation(case, x[:, 0])
    state = make_particles(x, density=rho, mass=rho * dx ** dim,
                       smoothing_length=case["h_over_dx"] * dx)
    cfg = config(case, dim, [0.0] * dim, hi, periodic=(True, True, False))
    solver = SPHSolver(state, tait_water(case), cfg)
    return solver, {"centre": (0.5 * L, 0.0, 0.0)}
