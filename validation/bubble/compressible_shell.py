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

from hybrid_uwx.cases import bubble
from hybrid_uwx.eos.core import TAIT, density_from_pressure
from hybrid_uwx.io.case import load_case
from hybrid_uwx.reference.spherical1d import SphericalCharge1D, cell_volumes

CASE = "bubble-free-axisym"


def shell_state(model, case, gas, water):
    """Set the cell masses so that the 1D run starts from the SPH case's initial state
    (``cases.bubble.initial_pressure``: the water at the incompressible shell's pressure at
    rest; the gas at p_g0)."""
    centres = model.cell_centres()
    pressure = np.where(model.material == 0, case["gas_pressure"],
                        bubble.initial_pressure(case, centres, 3))
    density = np.array([density_from_pressure(TAIT, gas if m == 0 else water, p, 0.0)
                        for m, p in zip(model.material, pressure)])
    volume = np.empty(centres.size)
    cell_volumes(model.radius, volume)
    model.cell_mass[:] = density * volume
    model.node_mass[:] = 0.0
    model.node_mass[:-1] += 0.5 * model.cell_mass
    model.node_mass[1:] += 0.5 * model.cell_mass


def lagrangian_history(case, cells_per_radius, t_end):
    """(t, R) of the bubble wall in the 1D run of ``case``'s physics and domain."""
    mats = bubble.materials(case)
    water, gas = mats.params[bubble.WATER], mats.params[bubble.GAS]
    r0, rho_g = case["bubble_radius"], case["gas_density"]
    model = SphericalCharge1D(charge_mass=4.0 / 3.0 * math.pi * r0 ** 3 * rho_g,
                              charge_density=rho_g, cell_size=r0 / cells_per_radius,
                              outer_radius=case["domain_radius"], outer_boundary="free",
                              charge_material=(TAIT, gas), water_material=(TAIT, water),
                              ambient_pressure=case["ambient_pressure"], cfl=0.5)
    shell_state(model, case, gas, water)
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
    defaults = load_case(CASE)
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--c0", type=float, nargs="+", default=[600.0, 1480.0])
    parser.add_argument("--gas-density", type=float, nargs="+",
                        default=[defaults["gas_density"]])
    parser.add_argument("--cells-per-radius", type=int, default=100)
    args = parser.parse_args()
    r0 = defaults["bubble_radius"]
    ref = bubble.reference(defaults, 3)
    print(f"{CASE} physics at its defaults, domain {defaults['domain_radius'] / r0:g} R0, "
          f"{args.cells_per_radius} cells per R0 in the 1D run")
    print(f"{'model':32s} {'R_max/R0':>9s} {'t_max [s]':>10s} {'R_min/R0':>9s} "
          f"{'period [s]':>10s}")
    print(f"{'Rayleigh-Plesset shell':32s} {ref.max_radius / r0:9.4f} {ref.time_of_max:10.4f} "
          f"{ref.min_radius / r0:9.4f} {ref.time_of_min:10.4f}")
    for c0, gas_density in ((c, g) for c in args.c0 for g in args.gas_density):
        case = load_case(CASE, {"c0": c0, "gas_density": gas_density})
        start = time.perf_counter()
        t, r = lagrangian_history(case, args.cells_per_radius, 1.2 * ref.time_of_min)
        r_max, t_max, r_min, t_min = first_period(t, r, r0 / c0)
        label = f"1D Lagrangian, c0 {c0:g}, gas {gas_density:g}"
        print(f"{label:32s} {r_max / r0:9.4f} {t_max:10.4f} {r_min / r0:9.4f} {t_min:10.4f}"
              f"   ({100 * (r_max / ref.max_radius - 1):+.2f} %, "
              f"{100 * (t_min / ref.time_of_min - 1):+.2f} % against the shell; "
              f"{time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
