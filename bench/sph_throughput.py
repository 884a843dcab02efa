"""SPH throughput: full delta+-SPH step on periodic boxes of Tait water.

Prints, for a 2D box of ~1e5 particles and a 3D box of ~2e5 (smaller with --quick), on one
thread and on all threads: particle-steps per second of the full scheme (two right-hand-side
evaluations per step: neighbour search, renormalisation + density gradient, rates pair loop,
shifting), pair evaluations per second over the whole step, the rate of the
continuity + momentum + artificial-viscosity pair loop alone, and peak memory per particle.

    python bench/sph_throughput.py [--quick] [--steps N]
"""
import argparse
import platform
import resource
import time

import numba
import numpy as np

import hybrid_uwx
from hybrid_uwx.sph import equations


def measure(dim, cells, steps, threads):
    numba.set_num_threads(threads)
    case = hybrid_uwx.load_case("periodic-box", {"dim": dim, "cells": cells, "dx": 0.01,
                                                 "velocity": 1.0})
    solver, _ = case.build()
    # warm-up (compilation, buffer sizes)
    solver.advance(solver.stable_dt())
    pair_loop = {"time": 0.0, "pairs": 0}
    original = equations.fluid_rates_pairs

    def timed(*args):
        t0 = time.perf_counter()
        original(*args)
        pair_loop["time"] += time.perf_counter() - t0
        pair_loop["pairs"] += int(args[3][-1])   # list entries (offsets[-1])

    import hybrid_uwx.sph.solver as solver_module
    solver_module.fluid_rates_pairs = timed
    try:
        t0 = time.perf_counter()
        for _ in range(steps):
            solver.advance(solver.stable_dt())
        elapsed = time.perf_counter() - t0
    finally:
        solver_module.fluid_rates_pairs = original
    n = solver.particles.n
    pairs_per_step = pair_loop["pairs"] / steps
    return {"dim": dim, "n": n, "threads": threads, "step_s": elapsed / steps,
            "particle_steps_s": n * steps / elapsed,
            "pairs_per_particle": pairs_per_step / 2 / n,
            "pair_evals_s": pairs_per_step * steps / elapsed,
            "rates_loop_pairs_s": pair_loop["pairs"] / pair_loop["time"],
            "peak_mem_bytes_per_particle": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / n}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small boxes (smoke test)")
    ap.add_argument("--steps", type=int, default=5)
    args = ap.parse_args()
    boxes = [(2, 64), (3, 20)] if args.quick else [(2, 316), (3, 58)]
    threads = sorted({1, numba.config.NUMBA_NUM_THREADS})
    print(f"hybrid-uwx {hybrid_uwx.__version__}, numba {numba.__version__}, "
          f"{platform.processor() or platform.machine()}, {numba.config.NUMBA_NUM_THREADS} threads available")
    print(f"{'case':10s} {'N':>8s} {'thr':>3s} {'s/step':>8s} {'part-steps/s':>13s} "
          f"{'nbrs':>5s} {'pairs/s (step)':>15s} {'pairs/s (rates loop)':>21s} {'B/particle':>11s}")
    for dim, cells in boxes:
        for t in threads:
            r = measure(dim, cells, args.steps, t)
            print(f"{f'{dim}D box':10s} {r['n']:8d} {t:3d} {r['step_s']:8.3f} "
                  f"{r['particle_steps_s']:13.3e} {r['pairs_per_particle']:5.0f} "
                  f"{r['pair_evals_s']:15.3e} {r['rates_loop_pairs_s']:21.3e} "
                  f"{r['peak_mem_bytes_per_particle']:11.0f}")


if __name__ == "__main__":
    main()
