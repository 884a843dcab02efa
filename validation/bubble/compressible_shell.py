"""Is the incompressible Rayleigh-Plesset shell the right reference for the (r, z) bubble?

``bubble-free-axisym`` models water as Tait with a finite sound speed c0 (600 m/s by
default) and holds p_inf at the free surface of a water ball of radius ``domain_radius``.
Its reference (``reference.bubble.rayleigh_plesset`` with ``outer_radius``) is
incompressible.  This script integrates the same physics in spherical symmetry with the
independent 1D Lagrangian code (``reference.spherical1d``: compatible staggered scheme,
Tait gas p = p_g0 (rho/rho_g0)^gamma_g and Tait water, free outer node at p_inf), started
from the state the SPH case starts from (both phases at rest, the water with the
incompressible shell's pressure field), and prints the first-period figures of both::

    python validation/bubble/compressible_shell.py [--c0 600 1480] [--gas-density 36 3.6]
                                                   [--cells-per-radius 100]

Unlike the Rayleigh-Plesset and Keller-Miksis equations, the 1D model carries the gas's
inertia and its finite sound speed, so it also tells how much the gas density (36 kg/m^3
by default, 3.6 for a ten times lighter gas at the same pressure) moves the period.

The 1D run takes a few minutes at 100 cells per R0.  Its R(t) carries the acoustic
ringing of the closed shell (the free surface reflects), so the extrema are read from the
smoothed record (a running mean over one acoustic transit of R0).
"""
import argparse
import math
import time

import numpy as np

from hybrid_uwx.eos.core import TAIT, density_from_pressure, tait_params
from hybrid_uwx.reference.bubble import rayleigh_plesset
from hybrid_uwx.reference.spherical1d import SphericalCharge1D, cell_volumes

# the case's defaults (hybrid_uwx/cases/_bubble.toml, bubble-free-axisym.toml)
R0 = 0.556
GAS_PRESSURE = 3.0e6
AMBIENT = 1.0e5
GAS_DENSITY = 36.0
GAS_GAMMA = 1.4
WATER_DENSITY = 1000.0
DOMAIN_RADII = 8.0  # domain_radius in R0


def shell_state(model, gas, water, outer_radius):
    """Set the cell masses so that the water starts with the incompressible shell's
    pressure at rest (the SPH case's initial state); the gas at p_g0."""
    centres = model.cell_centres()
    shape = ((1.0 / np.maximum(centres, R0) - 1.0 / outer_radius)
             / (1.0 / R0 - 1.0 / outer_radius))
    pressure = np.where(model.material == 0, GAS_PRESSURE,
                        AMBIENT + (GAS_PRESSURE - AMBIENT) * np.clip(shape, 0.0, None))
    density = np.array([density_from_pressure(TAIT, gas if m == 0 else water, p, 0.0)
                        for m, p in zip(model.material, pressure)])
    volume = np.empty(centres.size)
    cell_volumes(model.radius, volume)
    model.cell_mass[:] = density * volume
    model.node_mass[:] = 0.0
    model.node_mass[:-1] += 0.5 * model.cell_mass
    model.node_mass[1:] += 0.5 * model.cell_mass


def lagrangian_history(c0, gas_density, cells_per_radius, outer_radius, t_end):
    water = tait_params(WATER_DENSITY, c0, 7.0, p_ref=AMBIENT)
    gas_sound = math.sqrt(GAS_GAMMA * GAS_PRESSURE / gas_density)
    gas = tait_params(gas_density, gas_sound, GAS_GAMMA, p_ref=GAS_PRESSURE)
    model = SphericalCharge1D(charge_mass=4.0 / 3.0 * math.pi * R0 ** 3 * gas_density,
                              charge_density=gas_density, cell_size=R0 / cells_per_radius,
                              outer_radius=outer_radius, outer_boundary="free",
                              charge_material=(TAIT, gas), water_material=(TAIT, water),
                              ambient_pressure=AMBIENT, cfl=0.5)
    shell_state(model, gas, water, outer_radius)
    wall = model.interface_node
    times, radii = [0.0], [model.radius[wall]]
    while model.time < t_end:
        model.advance(model.stable_dt())
        times.append(model.time)
        radii.append(model.radius[wall])
    return np.array(times), np.array(radii)


def first_period(t, r, window):
    """(R_max, t_max, R_min, t_min) of the running mean of r over ``window`` seconds."""
    width = 20  # samples per window
    grid = np.arange(0.0, t[-1], window / width)
    r_grid = np.interp(grid, t, r)
    smooth = np.convolve(r_grid, np.ones(width) / width, mode="same")
    k = int(np.argmax(smooth[: grid.size - width]))
    m = k + int(np.argmin(smooth[k: grid.size - width]))
    return smooth[k], grid[k], smooth[m], grid[m]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--c0", type=float, nargs="+", default=[600.0, 1480.0])
    parser.add_argument("--gas-density", type=float, nargs="+", default=[GAS_DENSITY])
    parser.add_argument("--cells-per-radius", type=int, default=100)
    args = parser.parse_args()
    outer = DOMAIN_RADII * R0
    ref = rayleigh_plesset(R0, GAS_PRESSURE, AMBIENT, density=WATER_DENSITY, gamma=GAS_GAMMA,
                           outer_radius=outer)
    print(f"bubble-free-axisym physics, domain {DOMAIN_RADII:g} R0, "
          f"{args.cells_per_radius} cells per R0 in the 1D run")
    print(f"{'model':32s} {'R_max/R0':>9s} {'t_max [s]':>10s} {'R_min/R0':>9s} "
          f"{'period [s]':>10s}")
    print(f"{'Rayleigh-Plesset shell':32s} {ref.max_radius / R0:9.4f} {ref.time_of_max:10.4f} "
          f"{ref.min_radius / R0:9.4f} {ref.time_of_min:10.4f}")
    for c0, gas_density in ((c, g) for c in args.c0 for g in args.gas_density):
        start = time.perf_counter()
        t, r = lagrangian_history(c0, gas_density, args.cells_per_radius, outer,
                                  1.2 * ref.time_of_min)
        r_max, t_max, r_min, t_min = first_period(t, r, R0 / c0)
        label = f"1D Lagrangian, c0 {c0:g}, gas {gas_density:g}"
        print(f"{label:32s} {r_max / R0:9.4f} {t_max:10.4f} {r_min / R0:9.4f} {t_min:10.4f}"
              f"   ({100 * (r_max / ref.max_radius - 1):+.2f} %, "
              f"{100 * (t_min / ref.time_of_min - 1):+.2f} % against the shell; "
              f"{time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
