"""SPH pair loop side by side with PySPH on the same particles (one thread each).

    python bench/pysph_side_by_side.py [--cells 316] [--repeats 5]

Builds the 2D periodic box of ``bench/sph_throughput.py`` (Tait water, random velocities,
h = 2 dx, Wendland C2) and hands the same positions, velocities, densities, masses and
smoothing lengths to PySPH (>= 1.0b2, Cython backend, no OpenMP): Tait EOS, then
``ContinuityEquation`` + ``MomentumEquation`` (Monaghan viscosity, same alpha and beta) with
its ``WendlandQuintic`` kernel (the Wendland C2 function, support 2h) in a periodic
``DomainManager``.  Timed separately, best of ``--repeats``: PySPH's neighbour update and
its equation evaluation; our neighbour search + renormalisation + rates pair loop (one
right-hand-side evaluation of the full scheme) and the rates pair loop alone
(``equations.fluid_rates_pairs``, each pair once), the loop twice: on exact lists (the
pairs within the support, as PySPH's) and on the solver's own lists, searched with its
skins (``PAIR_SKIN`` and ``SKIN_MARGIN``) so that a step's later evaluations may reuse
them (more entries, the extra ones beyond the support).  Pair evaluations per second use the same count for both
codes: the (i, j) pairs within the support, self pairs included (the positions and h are
the same, so is the geometry).  Our pair loop carries more per pair than PySPH's two
equations (energy, the delta-SPH term, the corrected divergence, the shifting sum).

PySPH is not a dependency: install it by hand (``pip install pysph``) to run this.
"""
import argparse
import time

import numba
import numpy as np

import hybrid_uwx
import hybrid_uwx.sph.solver as solver_module
from hybrid_uwx.sph import equations


def ours(case, repeats, exact):
    """Best-of times of our evaluation and of its rates loop, on exact lists or on the
    solver's (searched with its skins)."""
    numba.set_num_threads(1)
    saved = solver_module.PAIR_SKIN, solver_module.SKIN_MARGIN
    if exact:
        solver_module.PAIR_SKIN = solver_module.SKIN_MARGIN = 0.0
    solver, _ = case.build()
    solver.advance(solver.stable_dt())  # compile and warm up
    s = solver.particles
    loop = {"time": []}
    original = equations.fluid_rates_pairs

    def timed(*args):
        t0 = time.perf_counter()
        original(*args)
        loop["time"].append(time.perf_counter() - t0)
        loop["args"] = args

    solver_module.fluid_rates_pairs = timed
    evaluations = []
    try:
        for _ in range(repeats):
            t0 = time.perf_counter()
            solver._evaluate(s.position.copy(), s.velocity.copy(), s.density.copy(),
                             s.internal_energy.copy(), s.smoothing_length.copy())
            evaluations.append(time.perf_counter() - t0)
    finally:
        solver_module.fluid_rates_pairs = original
        solver_module.PAIR_SKIN, solver_module.SKIN_MARGIN = saved
    targets, _, _, offsets, neighbours, x = loop["args"][:6]
    h = loop["args"][13]
    owner = np.repeat(targets, np.diff(offsets))
    j = neighbours[:offsets[-1]]
    within = np.linalg.norm(x[owner] - x[j], axis=1) < h[owner] + h[j]
    return solver, {"evaluation_s": min(evaluations), "loop_s": min(loop["time"]),
                    "pairs": int(within.sum()), "entries": int(offsets[-1])}


def pysph(solver, case, repeats):
    from pysph.base.kernels import WendlandQuintic
    from pysph.base.nnps import DomainManager
    from pysph.base.utils import get_particle_array_wcsph
    from pysph.sph.basic_equations import ContinuityEquation
    from pysph.sph.equation import Group
    from pysph.sph.wc.basic import MomentumEquation, TaitEOS
    from pysph.tools.sph_evaluator import SPHEvaluator

    s = solver.particles
    size = case["cells"] * case["dx"]
    fluid = get_particle_array_wcsph(name="fluid", x=s.position[:, 0], y=s.position[:, 1],
                                     u=s.velocity[:, 0], v=s.velocity[:, 1], rho=s.density,
                                     m=s.mass, h=s.smoothing_length)
    c0 = case["c0"]
    eqs = [Group(equations=[TaitEOS(dest="fluid", sources=None, rho0=case["rho0"], c0=c0,
                                    gamma=case["tait_gamma"])]),
           Group(equations=[ContinuityEquation(dest="fluid", sources=["fluid"]),
                            MomentumEquation(dest="fluid", sources=["fluid"], c0=c0,
                                             alpha=case["alpha"], beta=case["beta"])])]
    domain = DomainManager(xmin=0.0, xmax=size, ymin=0.0, ymax=size, periodic_in_x=True,
                           periodic_in_y=True)
    ev = SPHEvaluator([fluid], eqs, dim=2, kernel=WendlandQuintic(dim=2),
                      domain_manager=domain)
    ev.update()
    ev.evaluate()
    updates, evaluations = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        ev.update()
        updates.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        ev.evaluate()
        evaluations.append(time.perf_counter() - t0)
    return {"update_s": min(updates), "evaluate_s": min(evaluations)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=316)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    case = hybrid_uwx.load_case("periodic-box", {"dim": 2, "cells": args.cells, "dx": 0.01,
                                                 "velocity": 1.0})
    solver, exact = ours(case, args.repeats, True)
    _, skinned = ours(case, args.repeats, False)
    theirs = pysph(solver, case, args.repeats)
    n = solver.particles.n
    pairs = exact["pairs"]
    assert skinned["pairs"] == pairs and exact["entries"] == pairs
    import pysph as pysph_module
    print(f"2D periodic box, {n} particles, {pairs / n:.1f} pairs per particle (self included), "
          f"one thread; hybrid-uwx {hybrid_uwx.__version__}, PySPH {pysph_module.__version__}")
    print(f"{'':58s} {'s':>8s} {'pairs/s':>10s}")
    rows = [("hybrid-uwx rates pair loop, exact lists", exact["loop_s"]),
            (f"hybrid-uwx rates pair loop, skin lists ({skinned['entries'] / n:.1f} entries)",
             skinned["loop_s"]),
            ("hybrid-uwx full evaluation (search + L + loop), exact", exact["evaluation_s"]),
            ("hybrid-uwx full evaluation (search + L + loop), skin", skinned["evaluation_s"]),
            ("PySPH EOS + continuity + momentum/AV", theirs["evaluate_s"]),
            ("PySPH neighbour update + evaluation", theirs["update_s"] + theirs["evaluate_s"])]
    for name, t in rows:
        print(f"{name:58s} {t:8.4f} {pairs / t:10.3e}")
    print(f"pair loop ratio (PySPH's time / ours): exact lists "
          f"{theirs['evaluate_s'] / exact['loop_s']:.2f}, skin lists "
          f"{theirs['evaluate_s'] / skinned['loop_s']:.2f}")


if __name__ == "__main__":
    main()
