"""UNDEX far field, symmetry: 2D axisymmetric and 3D octant runs against the 1D spherical run.

All runs start from the same remap of the 1D Lagrangian TNT reference (0.04 kg, shock at
5 r0, ``profile_from_spherical1d``) with cell-mean initial states, and read the gauges at
R/r0 = 7 and 9 on the grid axis and the grid diagonal.  The acceptance: within 2 %
in peak overpressure and 1 % in half-peak arrival time of the 1D spherical run at the same
spacing.

The multi-D time step is cfl dx / (ndim (|u| + c)) (unsplit CFL), 1/2 or 1/3 of the 1D step
at the same cfl, and the 1D peak still changes 2 % between cfl 0.5 and 0.25 at 4 mm.  Each
comparison therefore runs the 1D reference at cfl / ndim, the same time step as the run it is
compared with (same spacing, same step: only the geometry differs); the table also gives the
1D run at the case's cfl 0.5.

    NUMBA_NUM_THREADS=1 python validation/fv_far_field/symmetry.py \
        [--axisym 0.004 0.002 0.001] [--octant3d 0.004] [--reduced-octant3d 0.002]

``--reduced-octant3d`` spacings run on a smaller domain (outer radius 8.5 r0, 26 us, the 7 r0
gauges only) so that a 3D run at 2 mm fits in minutes; its 1D and axisymmetric partners run
on the same domain (the grid then has a slightly different spacing: n = round(R / dx)), as
do the ``--reduced-axisym`` spacings.  ``--focused-octant3d`` spacings run each octant gauge
(``--focused-gauges``, default all four) on a grid of that spacing around the gauge only
(``FOCUSED``, ``compare_focused``): that is how the 3D comparison reaches 0.5 mm here.
Writes RESULTS.md and histories.png into ``--out`` (default: beside this file); the 0.5 mm
runs of 2026-12-17 are in ``fine/``:

    NUMBA_NUM_THREADS=2 python validation/fv_far_field/symmetry.py --axisym 0.0005 \
        --octant3d --reduced-octant3d --reduced-axisym --focused-octant3d 0.0005 \
        --out validation/fv_far_field/fine
"""
import argparse
import datetime
import os
import platform
import subprocess
import time
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hybrid_uwx.fv.undex import CHARGE_RADIUS, make_undex_far_field, profile_from_spherical1d

HERE = Path(__file__).resolve().parent
CFL = 0.5
NDIM = {"spherical1d": 1, "axisym": 2, "octant3d": 3}
FULL = {"outer_r0": 11.25, "duration": 50e-6, "gauges": ("7r0", "9r0")}
REDUCED = {"outer_r0": 8.5, "duration": 26e-6, "gauges": ("7r0",)}
# where each run keeps its run folder (checkpoints, gauges.csv): a rerun after an
# interruption resumes the unfinished run and rereads the finished ones (--runs)
RUNS = Path("runs/fv_far_field")


def _run_folder(geometry, dx, cfl, domain):
    return RUNS / f"{geometry}_dx{dx * 1e3:g}mm_cfl{cfl:g}_{domain}"


def run(geometry, dx, profile, t_start, domain, cfl=CFL):
    """One run: gauge metrics {name: (peak Pa, arrival s)}, histories (t, p), wall s."""
    wall = time.perf_counter()
    far = make_undex_far_field(geometry, None, dx, initial_profile=profile, t_start=t_start,
                               outer_radius=domain["outer_r0"] * CHARGE_RADIUS, cfl=cfl)
    times, samples = far.run(t_start + domain["duration"],
                             out=_run_folder(geometry, dx, cfl, f"{domain['outer_r0']:g}r0"))
    wall = time.perf_counter() - wall
    assert far.solver.health() is None, far.solver.health()
    history = {name: samples[:, g] for g, name in enumerate(far.gauge_names)}
    return far.gauge_metrics(), times, history, wall, far.solver.mesh.n_cells


def compare(geometry, dx, profile, t_start, domain, log):
    """Rows of the table for one geometry and spacing, and the histories to draw."""
    multi = run(geometry, dx, profile, t_start, domain)
    same_dt = run("spherical1d", dx, profile, t_start, domain, cfl=CFL / NDIM[geometry])
    default = run("spherical1d", dx, profile, t_start, domain)
    rows = []
    for gauge in domain["gauges"]:
        p1, t1 = same_dt[0][f"{gauge}_radius"]
        p0, t0 = default[0][f"{gauge}_radius"]
        for direction in ("axis", "diagonal"):
            p, t = multi[0][f"{gauge}_{direction}"]
            rows.append((dx, domain["outer_r0"], geometry, gauge, direction, p1, t1, p, t,
                         100 * (p / p1 - 1), 100 * (t / t1 - 1),
                         100 * (p / p0 - 1), 100 * (t / t0 - 1)))
            log(f"dx {dx * 1e3:g} mm {domain['outer_r0']:g} r0 {geometry} {gauge} {direction}: "
                f"1D {p1 / 1e6:.1f} MPa {t1 * 1e6:.2f} us, run {p / 1e6:.1f} MPa {t * 1e6:.2f} us: "
                f"{rows[-1][9]:+.2f} % / {rows[-1][10]:+.2f} %", flush=True)
    info = {"geometry": geometry, "dx": dx, "cells": multi[4], "wall": multi[3],
            "wall_1d": same_dt[3] + default[3], "domain": domain}
    return rows, info, (multi, same_dt)


# Octant runs on grids fine only around one gauge (``--focused-octant3d``), in r0: the
# remap radius (a parameter of the case: the shock structure forgets it within a few cells,
# DIAGNOSIS.md), the band of cells of width dx and the extent of each axis, the end time.
FOCUSED = {
    ("7r0", "diagonal"): {"remap_r0": 6.0, "band_r0": [(3.2, 4.35)] * 3,
                          "extent_r0": [5.0] * 3, "t_end": 57e-6},
    ("9r0", "diagonal"): {"remap_r0": 8.0, "band_r0": [(4.3, 5.5)] * 3,
                          "extent_r0": [6.3] * 3, "t_end": 78e-6},
    ("7r0", "axis"): {"remap_r0": 6.0, "band_r0": [(5.7, 7.4), (0.0, 0.8), (0.0, 0.8)],
                      "extent_r0": [8.0, 2.5, 2.5], "t_end": 57e-6},
    ("9r0", "axis"): {"remap_r0": 8.0, "band_r0": [(7.7, 9.4), (0.0, 0.8), (0.0, 0.8)],
                      "extent_r0": [10.0, 2.5, 2.5], "t_end": 78e-6},
}
GROWTH = 1.05


def compare_focused(dx, gauge, direction, log, profiles):
    """One octant gauge on a grid of cells of width dx around that gauge only (FOCUSED).

    Outside the band along each axis the cells grow by at most 5 % per cell, towards the
    centre and to the outer faces; gauges outside the grid or in its coarse cells are not
    read.  The 1D partners start from the same remap and run on uniform cells of the same
    width and phase (outer radius a whole number of cells beyond 11.25 r0).  No wave
    reflected at the octant's outer faces reaches the gauge G before the shock: a boundary
    point Q reflects when the shock reaches |Q|, and |Q| + |Q - G| > |G| (the margin is at
    least 1.2 r0 for every run here)."""
    spec = FOCUSED[(gauge, direction)]
    if spec["remap_r0"] not in profiles:
        profiles[spec["remap_r0"]] = profile_from_spherical1d(spec["remap_r0"] * CHARGE_RADIUS)
    profile, t_start = profiles[spec["remap_r0"]]
    extent = [np.ceil(e * CHARGE_RADIUS / dx - 1e-9) * dx for e in spec["extent_r0"]]
    band = [(a * CHARGE_RADIUS, b * CHARGE_RADIUS) for a, b in spec["band_r0"]]
    wall = time.perf_counter()
    far = make_undex_far_field("octant3d", None, dx, initial_profile=profile,
                               t_start=t_start, outer_radius=extent, cfl=CFL,
                               fine_band=band, growth=GROWTH)
    label = f"focused_{gauge}_{direction}"
    times, samples = far.run(spec["t_end"], out=_run_folder("octant3d", dx, CFL, label))
    wall = time.perf_counter() - wall
    assert far.solver.health() is None, far.solver.health()
    p, t = far.gauge_metrics()[f"{gauge}_{direction}"]
    outer_1d = np.ceil(FULL["outer_r0"] * CHARGE_RADIUS / dx - 1e-9) * dx
    ref, wall_1d = {}, 0.0
    for cfl in (CFL / 3, CFL):
        w1 = time.perf_counter()
        f1 = make_undex_far_field("spherical1d", None, dx, initial_profile=profile,
                                  t_start=t_start, outer_radius=outer_1d, cfl=cfl)
        f1.run(spec["t_end"], out=_run_folder("spherical1d", dx, cfl, label))
        ref[cfl] = f1.gauge_metrics()[f"{gauge}_radius"]
        wall_1d += time.perf_counter() - w1
    (p1, t1), (p0, t0) = ref[CFL / 3], ref[CFL]
    row = (dx, f"focused, remap {spec['remap_r0']:g} r0", "octant3d", gauge, direction, p1, t1, p, t,
           100 * (p / p1 - 1), 100 * (t / t1 - 1), 100 * (p / p0 - 1), 100 * (t / t0 - 1))
    log(f"focused octant dx {dx * 1e3:g} mm {gauge} {direction} (remap {spec['remap_r0']:g} "
        f"r0, {far.solver.mesh.shape} cells, {wall:.0f} s): 1D {p1 / 1e6:.2f} MPa "
        f"{t1 * 1e6:.3f} us, run {p / 1e6:.2f} MPa {t * 1e6:.3f} us: {row[9]:+.2f} % / "
        f"{row[10]:+.2f} %", flush=True)
    info = {"geometry": f"octant3d focused, {gauge} {direction}, {far.solver.mesh.shape}",
            "dx": dx, "cells": far.solver.mesh.n_cells, "wall": wall, "wall_1d": wall_1d,
            "domain": {"outer_r0": f"focused, to {max(spec['extent_r0']):g} r0"}}
    return row, info


def draw(histories, path):
    """Pressure histories of the finest run of each geometry at its gauges."""
    fig, axes = plt.subplots(1, len(histories), figsize=(6 * len(histories), 4.5),
                             squeeze=False)
    for ax, ((geometry, dx), (multi, ref)) in zip(axes[0], histories.items()):
        t1, h1 = ref[1], ref[2]
        t, h = multi[1], multi[2]
        for gauge, colour in (("7r0", "C0"), ("9r0", "C3")):
            if f"{gauge}_radius" not in h1:
                continue
            ax.plot(t1 * 1e6, (h1[f"{gauge}_radius"] - 1e5) / 1e6, "-", color="k", lw=1.0,
                    label=f"1D spherical, {gauge}")
            ax.plot(t * 1e6, (h[f"{gauge}_axis"] - 1e5) / 1e6, "--", color=colour,
                    label=f"{geometry} axis, {gauge}")
            ax.plot(t * 1e6, (h[f"{gauge}_diagonal"] - 1e5) / 1e6, ":", color=colour, lw=2,
                    label=f"{geometry} diagonal, {gauge}")
        ax.set_title(f"{geometry}, dx = {dx * 1e3:g} mm (1D at the same time step)")
        ax.set_xlabel("time after detonation [us]")
        ax.set_ylabel("overpressure [MPa]")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def _commit():
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=HERE, text=True,
                              capture_output=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--axisym", type=float, nargs="*", default=[0.004, 0.002, 0.001])
    ap.add_argument("--octant3d", type=float, nargs="*", default=[0.004])
    ap.add_argument("--reduced-octant3d", type=float, nargs="*", default=[0.002])
    ap.add_argument("--reduced-axisym", type=float, nargs="*", default=[0.0005])
    ap.add_argument("--focused-octant3d", type=float, nargs="*", default=[0.0005])
    ap.add_argument("--focused-gauges", nargs="*", default=[f"{g}:{d}" for g, d in FOCUSED],
                    help="which focused octant gauges to run, as gauge:direction")
    ap.add_argument("--out", default=str(HERE))
    ap.add_argument("--runs", default=str(RUNS),
                    help="folder of the run folders (resumed or reread on a rerun)")
    args = ap.parse_args()
    out = Path(args.out)
    global RUNS
    RUNS = Path(args.runs)
    out.mkdir(parents=True, exist_ok=True)  # before the runs, not after an hour of them
    threads = os.environ.get("NUMBA_NUM_THREADS", "all")
    load_before = os.getloadavg()
    started = time.perf_counter()
    wall = time.perf_counter()
    profile, t_start = profile_from_spherical1d(5.0 * CHARGE_RADIUS)
    wall_profile = time.perf_counter() - wall
    plan = [("axisym", dx, FULL) for dx in args.axisym]
    plan += [("octant3d", dx, FULL) for dx in args.octant3d]
    for dx in args.reduced_octant3d:
        plan += [("axisym", dx, REDUCED), ("octant3d", dx, REDUCED)]
    plan += [("axisym", dx, REDUCED) for dx in args.reduced_axisym]
    rows, infos, histories = [], [], {}
    for geometry, dx, domain in plan:
        r, info, hist = compare(geometry, dx, profile, t_start, domain, print)
        rows += r
        infos.append(info)
        if domain is FULL:
            key = (geometry, dx)
            finer = [k for k in histories if k[0] == geometry and k[1] < dx]
            if not finer:
                histories = {k: v for k, v in histories.items() if k[0] != geometry}
                histories[key] = hist
    profiles = {5.0: (profile, t_start)}
    for dx in args.focused_octant3d:
        for gauge, direction in (key.split(":") for key in args.focused_gauges):
            row, info = compare_focused(dx, gauge, direction, print, profiles)
            rows.append(row)
            infos.append(info)
    load_after = os.getloadavg()
    if histories:  # only runs on the full domain are drawn
        draw(histories, out / "histories.png")
    lines = [
        "# UNDEX far field, symmetry: axisymmetric and 3D octant vs 1D spherical",
        "",
        f"Run {datetime.datetime.now():%Y-%m-%d %H:%M} on {platform.node()} "
        f"({os.cpu_count()} cores, NUMBA_NUM_THREADS={threads}), "
        f"commit {_commit()}; load average {load_before[0]:.1f} at the start, "
        f"{load_after[0]:.1f} at the end (the machine is shared: wall times are not "
        f"benchmarks); total {time.perf_counter() - started:.0f} s.",
        "",
        f"Initial state: the 1D Lagrangian reference (0.2 mm cells) remapped at t = "
        f"{t_start * 1e6:.2f} us when its shock is at 5 r0 (r0 = {CHARGE_RADIUS * 1e3:.2f} mm), "
        f"cell means of the conserved variables (16 sub-cells per axis where the front "
        f"crosses a cell; the focused octant runs start from the later remap their domain "
        f"column names); profile {wall_profile:.0f} s.  Scheme: MUSCL (MC limiter, "
        f"characteristic), HLLC, SSP-RK2, cfl {CFL} of the unsplit rate.  Peak: largest "
        f"gauge sample (every step); arrival: half-peak crossing, time after detonation.",
        "",
        "Percent differences: to the 1D run at the same time step (cfl 0.5 / ndim), then "
        "to the 1D run at cfl 0.5.  Acceptance: |peak| <= 2 %, |arrival| <= 1 %.",
        "",
        "| dx | domain | geometry | gauge | direction | 1D peak MPa | 1D arrival us | "
        "peak MPa | arrival us | peak % | arrival % | meets | peak % (1D cfl 0.5) | "
        "arrival % (1D cfl 0.5) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for dx, outer_r0, geometry, gauge, direction, p1, t1, p, t, dp, dt, dp0, dt0 in rows:
        ok = "yes" if abs(dp) <= 2 and abs(dt) <= 1 else "**no**"
        domain = f"{outer_r0:g} r0" if isinstance(outer_r0, float) else outer_r0
        lines.append(f"| {dx * 1e3:g} mm | {domain} | {geometry} | {gauge} | "
                     f"{direction} | {p1 / 1e6:.1f} | {t1 * 1e6:.2f} | {p / 1e6:.1f} | "
                     f"{t * 1e6:.2f} | {dp:+.2f} | {dt:+.2f} | {ok} | {dp0:+.2f} | {dt0:+.2f} |")
    lines += ["", "| dx | domain | geometry | cells | wall s | wall s, both 1D runs |",
              "|---|---|---|---|---|---|"]
    for i in infos:
        domain = i["domain"]["outer_r0"]
        domain = f"{domain:g} r0" if isinstance(domain, float) else domain
        lines.append(f"| {i['dx'] * 1e3:g} mm | {domain} | "
                     f"{i['geometry']} | {i['cells']} | {i['wall']:.0f} | {i['wall_1d']:.0f} |")
    lines += ["", "![pressure histories](histories.png)", ""] if histories else [""]
    (out / "RESULTS.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
