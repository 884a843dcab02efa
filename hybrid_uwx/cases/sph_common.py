"""Building blocks the SPH case setups share: lattices, Tait water, tanks, solver config."""
import numpy as np

from ..eos.core import TAIT, tait_params
from ..errors import UserError
from ..sph.solver import Materials, SPHConfig, SPHSolver
from ..sph.particles import WALL, ParticleSet, make_particles
from ..sph.walls import box_wall_ghosts


def lattice(lo, hi, dx):
    """Cell-centred square/cubic lattice filling the box [lo, hi] at spacing dx."""
    axes = []
    for a, b in zip(lo, hi):
        n = int(round((b - a) / dx))
        if n < 1:
            raise UserError(f"parameter 'dx' = {dx:g} is larger than the {b - a:g} m it must fill")
        axes.append(a + (np.arange(n) + 0.5) * dx)
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(lo))


def tait_water(case):
    """Material table with one Tait water (rho0, c0, gamma from the case)."""
    params = tait_params(case["rho0"], case["c0"], case["tait_gamma"])
    return Materials(kinds=np.array([TAIT]), params=params[None, :],
                     reference_sound_speed=np.array([case["c0"]]), names=["water"])


def hydrostatic_density(case, depth):
    """Density of Tait water in hydrostatic balance at ``depth`` below the free surface:
    p = rho0 g depth inverted through the Tait law (exact, not linearised)."""
    b = case["rho0"] * case["c0"] ** 2 / case["tait_gamma"]
    return case["rho0"] * (1.0 + case["rho0"] * 9.81 * np.maximum(depth, 0.0) / b) ** (1.0 / case["tait_gamma"])


def config(case, dim, lo, hi, gravity=(0.0, 0.0, 0.0), **extra):
    """SPHConfig from the case's numerical parameters."""
    lo3 = np.zeros(3)
    hi3 = np.zeros(3)
    lo3[:dim] = lo
    hi3[:dim] = hi
    g = np.zeros(3)
    g[:len(gravity)] = gravity
    return SPHConfig(dim=dim, domain_lo=lo3, domain_hi=hi3, h_over_dx=case["h_over_dx"],
                     alpha=case["alpha"], beta=case["beta"], delta=case["delta"],
                     cfl=case["cfl"], time_scheme=case["time_scheme"], gravity=g,
                     shifting=case["shifting"],
                     max_shift_fraction=case["max_shift"],
                     no_slip=case["wall_slip"] == "no-slip", seed=case["seed"], **extra)


def tank_solver(case, fluid, tank_lo, tank_hi, walls, gravity, density_of, domain_hi=None):
    """Solver for fluid particles ``fluid`` (positions) in an axis-aligned tank whose faces
    ``walls`` [(axis, side)] are solid, with densities from ``density_of(positions)``."""
    dx = case["dx"]
    dim = len(tank_lo)
    h = case["h_over_dx"] * dx
    layers = int(np.ceil(2.0 * case["h_over_dx"]))
    # mass rho dx^d: the particle volumes m/rho tile the lattice, so the discrete pressure
    # gradient balances gravity from the first step (a uniform mass rho0 dx^d would leave
    # the volumes rho0/rho too small and the column oscillating)
    rho = density_of(fluid)
    fl = make_particles(fluid, density=rho, mass=rho * dx ** dim, smoothing_length=h)
    gpos, mirror, flip = box_wall_ghosts(tank_lo, tank_hi, dx, layers, walls)
    grho = density_of(gpos)
    gs = make_particles(gpos, density=grho, mass=grho * dx ** dim, smoothing_length=h, kind=WALL)
    state = ParticleSet.concatenate([fl, gs])
    mirrors = np.concatenate([np.zeros((fl.n, dim)), mirror])
    flips = np.concatenate([np.ones((fl.n, dim)), flip])
    lo = np.asarray(tank_lo, float) - layers * dx
    hi = np.asarray(domain_hi if domain_hi is not None else tank_hi, float) + layers * dx
    cfg = config(case, dim, lo, hi, gravity=gravity)
    return SPHSolver(state, tait_water(case), cfg, mirrors, flips)
