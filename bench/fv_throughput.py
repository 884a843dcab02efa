"""FV throughput: cell updates per second (one full time step of one cell = one update).

2D: ideal-gas four-quadrant Riemann problem (Lax & Liu 1998 configuration 3 states) on
1000 x 1000 cells; 3D: the same states split in octants on 150^3 cells.  MUSCL-MC +
HLLC, second order, both time schemes (unsplit SSP-RK2 and split MUSCL-Hancock), and
WENO5-Z with SSP-RK3 (scheme name "weno5-rk3"), with characteristic and componentwise
(primitive) limiting.  Runs with 1 thread and all threads
(numba.set_num_threads), timing each step including its ``stable_dt``.
Usage: python bench/fv_throughput.py [--steps N] [--small] [--schemes rk2,hancock,weno5-rk3]
"""
import argparse
import os
import time

import numba
import numpy as np

from hybrid_uwx.eos import IDEAL_GAS, ideal_gas_params
from hybrid_uwx.fv import Boundary, FVSolver, box_mesh


def quadrant_solver(n, ndim, characteristic=True, time_scheme="rk2", limiter="mc"):
    mesh = box_mesh([(0.0, 1.0)] * ndim, [n] * ndim)
    pos = mesh.cell_positions()
    hi_x = pos[:, 0] > 0.5
    hi_y = pos[:, 1] > 0.5
    rho = np.where(hi_x & hi_y, 1.5, np.where(hi_x | hi_y, 0.5323, 0.138))
    p = np.where(hi_x & hi_y, 1.5, np.where(hi_x | hi_y, 0.3, 0.029))
    vel = np.zeros((len(rho), 3))
    vel[:, 0] = np.where(~hi_x & hi_y, 1.206, np.where(~hi_x & ~hi_y, 1.206, 0.0))
    vel[:, 1] = np.where(hi_x & ~hi_y, 1.206, np.where(~hi_x & ~hi_y, 1.206, 0.0))
    bcs = {(a, s): Boundary("outflow") for a in range(ndim) for s in (0, 1)}
    return FVSolver(mesh, IDEAL_GAS, ideal_gas_params(1.4), rho, vel, p, boundaries=bcs,
                    characteristic=characteristic, time_scheme=time_scheme,
                    limiter=limiter)


def measure(solver, steps):
    solver.advance(0.1 * solver.stable_dt())  # warm-up (compilation, first touch)
    t0 = time.perf_counter()
    for _ in range(steps):
        solver.advance(solver.stable_dt())
    elapsed = time.perf_counter() - t0
    return solver.n_items * steps / elapsed


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--small", action="store_true", help="400^2 and 64^3 (quick check)")
    ap.add_argument("--schemes", default="rk2,hancock")
    ap.add_argument("--limiting", default="characteristic,primitive")
    args = ap.parse_args()
    sizes = [(400, 2), (64, 3)] if args.small else [(1000, 2), (150, 3)]
    all_threads = numba.config.NUMBA_NUM_THREADS
    print(f"cores {os.cpu_count()}, numba threads {all_threads}, "
          f"threading layer {numba.threading_layer() if False else 'auto'}, "
          f"load average {os.getloadavg()[0]:.2f}")
    for n, ndim in sizes:
        for scheme in args.schemes.split(","):
            for lim in args.limiting.split(","):
                limiter, time_scheme = scheme.split("-") if "-" in scheme else ("mc", scheme)
                solver = quadrant_solver(n, ndim, lim == "characteristic", time_scheme,
                                         limiter)
                for threads in sorted({1, all_threads}):
                    numba.set_num_threads(threads)
                    rate = measure(solver, args.steps)
                    print(f"{ndim}D {n}^{ndim} {scheme} ({lim} limiting) threads {threads}: "
                          f"{rate:.3e} cell updates/s, load {os.getloadavg()[0]:.2f}",
                          flush=True)
    numba.set_num_threads(all_threads)


if __name__ == "__main__":
    main()
