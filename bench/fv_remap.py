"""Remap cost: the cell-mean initial state of `undex-far-fv` (``cell_average_state``).

Times the 1D reference's remap onto one 3D octant grid, the focused grid of the 7 r0
diagonal gauge (band [3.2, 4.35] r0, extent 5 r0, growth 5 %, remap at 6 r0), two ways:
the compiled path of a ``TabulatedProfile`` (1 thread and all threads) and the numpy path
of the same profile as a plain callable.  Also counts the cells refined to 16^3 sub-points.
Usage: python bench/fv_remap.py [--dx 0.001]
"""
import argparse
import os
import time

import numba
import numpy as np

from hybrid_uwx.eos.materials import water_mie_gruneisen
from hybrid_uwx.fv import undex
from hybrid_uwx.fv.mesh import StructuredMesh, focused_edges


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dx", type=float, default=0.001, help="band spacing [m]")
    args = ap.parse_args()
    r0 = undex.CHARGE_RADIUS
    kind, params = water_mie_gruneisen()
    profile, _ = undex.profile_from_spherical1d(6.0 * r0)
    edges = focused_edges(0.0, 5.0 * r0, 3.2 * r0, 4.35 * r0, args.dx, 1.05)
    mesh = StructuredMesh("planar", [edges] * 3)
    refined = []
    original = undex._conserved_means

    def counting(prof, kind_, params_, axes, index, **kw):
        if axes[0][0].shape[1] > 2:
            refined.append(index.shape[0])
        return original(prof, kind_, params_, axes, index, **kw)

    undex._conserved_means = counting
    undex.cell_average_state(mesh, profile, kind, params)  # compile
    all_threads = numba.config.NUMBA_NUM_THREADS
    print(f"cores {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}; grid "
          f"{len(edges) - 1}^3 = {mesh.n_cells} cells, dx {args.dx * 1e3:g} mm, "
          f"{refined[-1]} cells refined to 16^3 sub-points")
    print("| path | threads | wall s | sub-points/s |")
    print("|---|---|---|---|")
    points = refined[-1] * 16 ** 3 + mesh.n_cells * (1 + 8 + 2)
    results = {}
    for name, prof, threads in (("tabulated (numba)", profile, 1),
                                ("tabulated (numba)", profile, all_threads),
                                ("callable (numpy)", lambda r: profile(r), 1)):
        numba.set_num_threads(threads)
        t0 = time.perf_counter()
        results[(name, threads)] = undex.cell_average_state(mesh, prof, kind, params)
        wall = time.perf_counter() - t0
        print(f"| {name} | {threads} | {wall:.1f} | {points / wall:.2e} |")
    base = results[("callable (numpy)", 1)]
    worst = max(float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
                for state in results.values() for a, b in zip(state, base))
    print(f"largest difference to the numpy path, relative to each field's largest value: "
          f"{worst:.1e}")


if __name__ == "__main__":
    main()
