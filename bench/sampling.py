"""Sampling throughput: seconds to sample 1e5 random points from 1e6 cells or particles on
one thread.

Rows: FVSolver on a 100^3 planar grid and on a 1000 x 1000 planar grid (multilinear in cell
centres), SPHSolver on a jittered 100^3 particle lattice (linear MLS over the cell-list
neighbours), asking every field of ``sample``; the criterion is under 2 s a call.  Set
NUMBA_NUM_THREADS=1 for the one-thread figure (the sampling kernels are serial; the solver
set-up is not).  ``time_sampling`` takes any solver with ``sample``, so a row for another
solver (SPH) is one more ``row(...)`` call.
Usage: NUMBA_NUM_THREADS=1 python bench/sampling.py [--points N] [--repeats R] [--small]
"""
import argparse
import os
import time

import numba
import numpy as np

from hybrid_uwx.cases.sph_common import lattice
from hybrid_uwx.eos import IDEAL_GAS, ideal_gas_params
from hybrid_uwx.eos.core import TAIT, tait_params
from hybrid_uwx.fv import FVSolver, box_mesh
from hybrid_uwx.sph.particles import make_particles
from hybrid_uwx.sph.solver import Materials, SPHConfig, SPHSolver

NAMES = ("pressure", "density", "velocity", "internal_energy", "sound_speed", "material")


def time_sampling(solver, points, names=NAMES, repeats=3):
    """Best wall time and best process CPU time [s] of ``solver.sample(points, names)``
    over ``repeats`` calls, after one untimed call (compilation, first touch).  On one
    thread the CPU time is what the call costs on an idle machine, whatever else shares
    the cores; the wall time is what it took here."""
    solver.sample(points, names)
    best, best_cpu = np.inf, np.inf
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        solver.sample(points, names)
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    return best, best_cpu


def smooth_solver(n, ndim):
    """Ideal gas at rest with a smooth pressure and density bump on [0, 1]^ndim."""
    mesh = box_mesh([(0.0, 1.0)] * ndim, [n] * ndim)
    r2 = np.sum((mesh.cell_positions()[:, :ndim] - 0.5) ** 2, axis=1)
    bump = np.exp(-r2 / 0.05)
    cells = mesh.n_cells
    return FVSolver(mesh, IDEAL_GAS, ideal_gas_params(), 1.0 + bump, np.zeros((cells, ndim)),
                    1.0 + 2.0 * bump)


def particle_solver(n):
    """Tait water on a jittered n^3 lattice filling [0, 1]^3, with a smooth density bump."""
    dx = 1.0 / n
    x = lattice([0.0] * 3, [1.0] * 3, dx)
    x += np.random.default_rng(1).uniform(-0.1, 0.1, x.shape) * dx
    rho = 1000.0 * (1.0 + 1e-3 * np.exp(-np.sum((x - 0.5) ** 2, axis=1) / 0.05))
    particles = make_particles(x, density=rho, mass=rho * dx ** 3, smoothing_length=1.3 * dx)
    params = tait_params(1000.0, 50.0, 7.0)
    mats = Materials(kinds=np.array([TAIT]), params=params[None, :],
                     reference_sound_speed=np.array([50.0]), names=["water"])
    cfg = SPHConfig(dim=3, domain_lo=np.zeros(3), domain_hi=np.ones(3), h_over_dx=1.3)
    return SPHSolver(particles, mats, cfg)


def row(label, solver, points, repeats):
    seconds, cpu = time_sampling(solver, points, NAMES, repeats)
    print(f"{label:<24} {solver.n_items:>9d} {len(points):>9d} {seconds:>10.4f} {cpu:>10.4f} "
          f"{len(points) / cpu:>12.3e}", flush=True)
    return seconds


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--small", action="store_true", help="40^3 and 200^2 cells (quick check)")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    points = rng.uniform(0.0, 1.0, (args.points, 3))
    n3, n2 = (40, 200) if args.small else (100, 1000)
    print(f"numba threads {numba.config.NUMBA_NUM_THREADS}, load average "
          f"{os.getloadavg()[0]:.2f}; all fields: {', '.join(NAMES)}")
    print(f"{'solver':<24} {'items':>9} {'points':>9} {'wall s':>10} {'cpu s':>10} {'points/cpu s':>12}")
    row(f"FVSolver {n3}^3", smooth_solver(n3, 3), points, args.repeats)
    row(f"FVSolver {n2}^2", smooth_solver(n2, 2), points, args.repeats)
    row(f"SPHSolver {n3}^3", particle_solver(n3), points, args.repeats)


if __name__ == "__main__":
    main()
