"""Accuracy per second of the structured FV schemes on the far field's problem: a plane water
shock with an exponential tail (Mie-Gruneisen water, ``coupling.line.decaying_shock``)
travelling 45 mm, its peak read by a probe, for each scheme and cell size.

    python bench/fv_schemes.py [--amplitude 1.5e8] [--decay 0.03] [--finest 6.25e-5]

Schemes: mc-rk2 (MUSCL, MC limiter, SSP-RK2), mc-rk3, mc-hancock (split MUSCL-Hancock) and
weno5-rk3 (WENO5-Z on characteristic amplitudes, SSP-RK3), each at Courant number 0.5.
Cells from 2 mm down to ``--finest`` (every scheme but the most expensive stops at twice
that).  The reference peak is the Richardson extrapolation of the two finest weno5-rk3
runs at the first order the peak shows (the front's smearing is first order in the cell
size); the table gives each run's peak error against it and its wall time on one numba
thread (run this script with NUMBA_NUM_THREADS=1 for the figures of docs/performance.md).
The first run of each scheme includes numba compilation or cache loading: it is run
twice and the second timing kept.
"""
import argparse
import time

import numpy as np

from hybrid_uwx.coupling.line import decaying_shock, fv_line

SCHEMES = (("mc", "rk2"), ("mc", "rk3"), ("mc", "hancock"), ("weno5", "rk3"))


def peak(amplitude, decay, dx, limiter, scheme, start=0.08, travel=0.045, length=0.2):
    """(peak excess pressure [Pa] at start + travel - 5 mm, steps, wall seconds)."""
    solver = fv_line(decaying_shock(amplitude, start, decay, +1), length, dx,
                     limiter=limiter, fv_scheme=scheme)
    probe = np.array([[start + travel - 0.005, 0.0, 0.0]])
    t_end = travel / 1500.0
    best = -np.inf
    steps = 0
    clock = time.perf_counter()
    while solver.time < t_end:
        solver.advance(solver.stable_dt())
        steps += 1
        best = max(best, float(solver.probe(probe)[0]))
    return best - 1.0e5, steps, time.perf_counter() - clock


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--amplitude", type=float, default=1.5e8)
    parser.add_argument("--decay", type=float, default=0.03)
    parser.add_argument("--finest", type=float, default=6.25e-5)
    args = parser.parse_args(argv)
    sizes = []
    dx = 2e-3
    while dx >= args.finest * 0.999:
        sizes.append(dx)
        dx *= 0.5
    rows = []
    for limiter, scheme in SCHEMES:
        peak(args.amplitude, args.decay, sizes[0], limiter, scheme)  # compile / load
        for dx in sizes:
            if dx < 1.5 * args.finest and (limiter, scheme) != ("weno5", "rk3"):
                continue
            p, steps, wall = peak(args.amplitude, args.decay, dx, limiter, scheme)
            rows.append((f"{limiter}-{scheme}", dx, p, steps, wall))
    weno = [r for r in rows if r[0] == "weno5-rk3"]
    (_, _, p_coarse, _, _), (_, _, p_fine, _, _) = weno[-2], weno[-1]
    reference = p_fine + (p_fine - p_coarse)  # first order, ratio 2
    print(f"plane shock {args.amplitude / 1e6:g} MPa, decay length {args.decay * 1e3:g} mm, "
          f"45 mm of travel; reference peak {reference / 1e6:.2f} MPa (Richardson, "
          "first order, two finest weno5-rk3)")
    print("| scheme | dx (mm) | peak (MPa) | error | steps | wall (s) |")
    print("|---|---|---|---|---|---|")
    for name, dx, p, steps, wall in rows:
        print(f"| {name} | {dx * 1e3:g} | {p / 1e6:.2f} | {100 * (p / reference - 1):+.1f} % "
              f"| {steps} | {wall:.2f} |")


if __name__ == "__main__":
    main()
