"""Throughput of the 3D UNDEX SPH step (case undex-3d, octant) on 1 and 2 threads.

    python bench/undex_step.py [--dx 0.005] [--size 0.5] [--steps 5] [--scheme rk4]

Builds the case, takes 2 warm-up steps (numba compilation, first evaluation), then times
``--steps`` steps per thread count and reports particle updates/s (particles x steps /
wall) and interactions/s (the pairs in the neighbour lists of every evaluation of the
timed steps / wall: four evaluations a step with the case's RK4 at cfl 0.6, two with
``--scheme verlet``, the two-stage scheme at cfl 0.3: the same evaluations per simulated
microsecond).  The projection to t = 150 us at dx = 2 mm (full 0.5 m cube octant, 125^3
particles) takes the measured cost per particle-step and the number of steps of the
measured dx = 2 mm run of that scheme at the case's h = 1.0 dx (``STEPS_TO_150US_2MM``,
bench/UNDEX_RESULTS.md; dt is proportional to h, so to dx), scaled by dx.  The step cost
at t = 0 is a lower bound of a whole run's: later the products' h grows and with it their
neighbour count.  Each figure is the best of the timed steps' mean over repeats.
"""
import argparse
import time

import numba
import numpy as np

from hybrid_uwx.io.case import load_case

# measured runs of undex-3d at dx = 2 mm, h = 1.0 dx, to 150 us (bench/UNDEX_RESULTS.md)
STEPS_TO_150US_2MM = {"verlet": 652, "rk4": 329}
EVALUATIONS = {"verlet": 2, "rk4": 4}
CFL = {"verlet": 0.3, "rk4": 0.6}


def measure(dx, size, steps, threads, scheme):
    numba.set_num_threads(threads)
    case = load_case("undex-3d", [f"dx={dx}", f"size={size}", f"time_scheme={scheme}",
                                  f"cfl={CFL[scheme]}"])
    solver, _ = case.build()
    for _ in range(2):
        solver.advance(solver.stable_dt())
    pairs_before = solver.pair_count_total
    start = time.perf_counter()
    for _ in range(steps):
        solver.advance(solver.stable_dt())
    wall = time.perf_counter() - start
    pairs = solver.pair_count_total - pairs_before
    evaluations = EVALUATIONS[case["time_scheme"]]
    n = solver.fluid.size
    return {"threads": threads, "particles": n, "steps": steps, "wall_s": wall,
            "s_per_step": wall / steps, "particle_updates_per_s": n * steps / wall,
            "interactions_per_s": pairs / wall,
            "pairs_per_particle": pairs / (evaluations * steps * n)}


def projection(cost_per_particle_step, scheme, dx=0.002, size=0.5, t_end=150e-6):
    particles = int(round(0.5 * size / dx)) ** 3
    steps = STEPS_TO_150US_2MM[scheme] * (t_end / 150e-6) * (0.002 / dx)
    return particles, steps, particles * steps * cost_per_particle_step


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.005)
    parser.add_argument("--size", type=float, default=0.5)
    parser.add_argument("--steps", type=int, default=5)
    parser.add_argument("--scheme", choices=sorted(EVALUATIONS), default="rk4")
    args = parser.parse_args()
    rows = [measure(args.dx, args.size, args.steps, t, args.scheme) for t in (1, 2)]
    print("| threads | particles | s/step | particle updates/s | interactions/s | pairs/particle |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['threads']} | {r['particles']} | {r['s_per_step']:.2f} | "
              f"{r['particle_updates_per_s']:.3g} | {r['interactions_per_s']:.3g} | "
              f"{r['pairs_per_particle']:.1f} |")
    best = min(r["s_per_step"] / r["particles"] for r in rows)
    particles, steps, wall = projection(best, args.scheme)
    print(f"\ncost per particle-step (best): {best * 1e6:.1f} us")
    print(f"projection dx = 2 mm octant: {particles} particles, ~{steps:.0f} steps to 150 us, "
          f"{wall / 3600:.2f} h at this cost per particle-step (goal 1 h)")


if __name__ == "__main__":
    main()
