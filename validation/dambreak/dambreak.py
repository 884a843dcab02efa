"""Dam break (H = 2L, tank 4L): surge front against Martin & Moyce and Koshizuka & Oka.

Runs the built-in case at the resolutions and wall conditions given, draws the fronts over
the measurements (dambreak_front.png) and writes RESULTS.md: the largest relative error
against each series before the wall impact, and the time lag of each series behind the
computed front (T_exp - T_sph at the same Z: constant for a difference of time origin,
growing for a difference of speed).  With --sensitivity it also reruns the first
resolution, free slip, with the sound speed doubled, a fifth of the artificial viscosity
and a narrower kernel, and measures the front under two other definitions.

    python validation/dambreak/dambreak.py [--cells 25 40] [--walls free-slip no-slip]
                                           [--sensitivity] [--reuse]
"""
import argparse
import json
import subprocess
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import hybrid_uwx
from hybrid_uwx.cases.dambreak_2d import connected_front as package_connected_front
from hybrid_uwx.cases.dambreak_2d import surge_front
from hybrid_uwx.io.fields import read_fields
from hybrid_uwx.reference.dambreak import front_errors, front_lags, surge_front_data

HERE = Path(__file__).resolve().parent
L = 0.146
SENSITIVITY = [{"c0": 34.0}, {"alpha": 0.02}, {"h_over_dx": 1.5}]

DIAGNOSIS = """
## What the figures say

* **Resolution, sound speed, viscosity, kernel** (first two tables): at h/dx = 2 the
  largest free-slip errors fall by 1.4-2.4 points from L/dx = 25 to 40, and move by at
  most 2.6 points with c0 doubled, the artificial viscosity cut five-fold or the kernel
  narrowed to h/dx = 1.5: the weak compressibility, the viscosity and the neighbour count
  are not the cause.
* **Front definition** (last table): counting only the particles connected to the main
  body (within 1.5 spacings of one another) lowers the largest errors by up to 5 points;
  counting only where the layer is at least 0.1 L deep (14.6 mm, 2.5 to 4 spacings)
  roughly halves them against Martin & Moyce, to 12-18%, still above 8%.  Neither is
  adopted: the experiments photographed the leading edge of the water on the plane and
  state no depth, and a depth picked here would be picked by what it gives.  The default
  definition (leading particle edge, `surge_front`) stays.  The thin layer ahead of the
  bulk is itself the frictionless model's answer: a frictionless tongue on the bed, which
  a real front, held back by friction at its tip (Dressler 1952; Whitham 1955), does not
  form.
* **Time origin**: against both Martin & Moyce series the lag stays within 0.26-0.46 (a
  difference of time origin, the signature of a release that is not instantaneous).  A
  fixed release time in seconds would give lags in T = t sqrt(2g/a) in the ratio sqrt(2)
  between the 1.125 in and 2.25 in columns; the measured lags are about equal.  Against
  Koshizuka & Oka (whose series starts at T = 0, Z = 1) the lag grows steadily from 0.06:
  their front is slower, not later.  No time shift is applied to any series: none follows
  from the experiments' own descriptions that are available to us, and the one published
  in a validation (Lethe's VOF example, +0.175 in T against Martin & Moyce) is a fitted
  value for a different solver.
* **No-slip walls** come closer to the measurements, but only because the sole
  viscosity of the model, the artificial one (nu = alpha h c0 / 8, about 2.5e-3 m^2/s at
  L/dx = 25), then acts on the bed: a thousand times water's, so this is not a friction
  model of the experiments.
* **Walls** (column "closest"): no fluid particle comes nearer to a wall than 0.27 (L/25)
  and 0.34 (L/40) spacings with free slip, 0.21 and 0.19 with no slip; shifting stops at
  half a spacing from a wall (`sph.walls.limit_shift_at_walls`), and what comes nearer is
  brought there by the flow (the surge's impact on the far wall, the no-slip tongue on the
  bed).  Without that limit the free-surface particles at the left wall are shifted
  through it from T = 0.33 and the tongue's tip into the bed (0.9 spacings inside the left
  wall by T = 3.2 at L/25).
* **Also seen**, not the cause of the gap: the instantaneous release at c0 = 17 m/s
  leaves the column ringing at its quarter-wave period 4L/c0 = 34 ms, the pressure at the
  bed at x = 0.3 L swinging between about -1.6 and +3.9 kPa (hydrostatic 2.9 kPa) until
  T = 1; with c0 doubled the front moves by 1-2 points only.
* **Data**: the CSV matches PySPH's digitisation (pysph/examples/db_exp_data.py) point
  for point; an independent digitisation of Martin & Moyce n^2 = 2 (Lethe,
  examples/multiphysics/dam-break) agrees with it to about 2% in Z.

The criterion (within 8% before the wall impact) is not met at any resolution or wall
condition.  Closing the gap needs physics the model lacks (water's viscosity with a
wall friction law at the bed, or the release itself), not a different post-processing.
"""


def code_commit():
    """The commit of the checkout (``+local changes`` where the package differs from it)."""
    def git(*argv):
        return subprocess.run(["git", *argv], cwd=HERE, capture_output=True, text=True).stdout
    dirty = git("status", "--porcelain", "--", str(HERE.parents[1] / "hybrid_uwx")).strip()
    return git("rev-parse", "--short", "HEAD").strip() + (" + local changes" if dirty else "")


def run(cells, wall, out_root, reuse=False, **extra):
    overrides = {"dx": L / cells, "wall_slip": wall, "t_end": 0.28, "output_dt": 0.0025}
    overrides.update(extra)
    case = hybrid_uwx.load_case("dambreak-2d", overrides)
    tag = "-".join([f"L{cells}", wall] + [f"{k}{v:g}" for k, v in extra.items()])
    out = out_root / tag
    if reuse and (out / "summary.json").exists():
        summary = json.loads((out / "summary.json").read_text())
    else:
        summary = hybrid_uwx.run(case, out=out, quiet=True)
    frames = list(read_fields(out / "fields.xdmf"))
    T, Z = surge_front(frames, L)
    return T, Z, summary, frames


def connected_front(frames, link=1.5):
    """Leading edge of the largest connected set of fluid particles
    (``cases.dambreak_2d.connected_front``)."""
    return package_connected_front(frames, L, link)


def deep_front(frames, depth=0.1):
    """Largest x (edge of a column one spacing wide) where the fluid layer reaches
    ``depth`` L above the bed."""
    Z = []
    for _, f in frames:
        fluid = f["kind"] == 0
        x = f["position"][fluid]
        dx = np.sqrt(f["mass"][fluid] / f["density"][fluid]).mean()
        # particles a fraction of a spacing inside the left wall count in the first column
        column = np.maximum(np.floor(x[:, 0] / dx).astype(int), 0)
        top = np.full(column.max() + 1, -np.inf)
        np.maximum.at(top, column, x[:, 1] + 0.5 * dx)
        deep = np.nonzero(top >= depth * L)[0]
        Z.append((deep.max() + 1) * dx / L)
    return np.array(Z)


def closest_to_walls(frames, cells):
    """Least distance of a fluid particle to the left wall, the bed or the right wall over
    the frames, in spacings L/cells (negative: inside a wall)."""
    least = np.inf
    for _, f in frames:
        x = f["position"][f["kind"] == 0]
        least = min(least, x[:, 0].min(), x[:, 1].min(), (4 * L - x[:, 0]).min())
    return least * cells / L


def worst(T, Z, data):
    return ", ".join(f"{k}: {100 * np.max(np.abs(e)):.1f}%"
                     for k, (_, e) in front_errors(T, Z, data).items())


def lags(T, Z, data):
    return ", ".join(f"{k}: {lag.min():.2f} to {lag.max():.2f}"
                     for k, (_, lag) in front_lags(T, Z, data).items())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cells", type=int, nargs="+", default=[25, 40],
                    help="particles across the column width L")
    ap.add_argument("--walls", nargs="+", default=["free-slip", "no-slip"])
    ap.add_argument("--sensitivity", action="store_true",
                    help="also rerun the first resolution with c0, alpha, h/dx changed")
    ap.add_argument("--out", default="runs/validation-dambreak")
    ap.add_argument("--reuse", action="store_true",
                    help="read the runs already in --out instead of running them again")
    args = ap.parse_args()
    out = Path(args.out)
    data = surge_front_data()
    fig, ax = plt.subplots(figsize=(7, 5))
    marks = {"mm_a1.125in": "o", "mm_a2.25in": "s", "ko": "^"}
    for name, (t, z) in data.items():
        ax.plot(t, z, marks[name], mfc="none", color="k", label=f"experiment {name}")
    lines = ["# Dam break surge front", "",
             f"`python validation/dambreak/dambreak.py"
             f"{' --sensitivity' if args.sensitivity else ''}` on commit {code_commit()}.", "",
             "Martin & Moyce 1952 (columns 1.125 in and 2.25 in) and Koshizuka & Oka 1996, "
             "T = t sqrt(2g/L), Z = x_front/L, points before the wall impact (Z < 4). "
             "Lag: T_exp - T_sph at the same Z.  Closest: the least distance of a fluid "
             "particle to a wall over the frames (every 2.5 ms), in spacings.", "",
             "| L/dx | walls | particles | wall s | closest | max error vs each series | "
             "lag of each series |",
             "|---|---|---|---|---|---|---|"]
    kept = {}
    for cells in args.cells:
        for wall in args.walls:
            T, Z, summary, frames = run(cells, wall, out, args.reuse)
            kept[(cells, wall)] = (T, frames)
            ax.plot(T, Z, "-", label=f"SPH L/dx={cells}, {wall}")
            lines.append(f"| {cells} | {wall} | {summary['n_particles']} | "
                         f"{summary['wall_s']:.0f} | {closest_to_walls(frames, cells):.2f} | "
                         f"{worst(T, Z, data)} | {lags(T, Z, data)} |")
            print(lines[-1], flush=True)
    if args.sensitivity:
        cells = args.cells[0]
        lines += ["", f"Sensitivity, L/dx = {cells}, free slip (defaults c0 = 17 m/s, "
                  "alpha = 0.1, h/dx = 2):", "",
                  "| change | wall s | max error vs each series | lag of each series |",
                  "|---|---|---|---|"]
        for extra in SENSITIVITY:
            T, Z, summary, _ = run(cells, "free-slip", out, args.reuse, **extra)
            change = ", ".join(f"{k} = {v:g}" for k, v in extra.items())
            lines.append(f"| {change} | {summary['wall_s']:.0f} | {worst(T, Z, data)} | "
                         f"{lags(T, Z, data)} |")
            print(lines[-1], flush=True)
        lines += ["", "Front definitions, free slip (same runs as the first table):", "",
                  "| L/dx | front | max error vs each series | lag of each series |",
                  "|---|---|---|---|"]
        for (cells, wall), (T, frames) in kept.items():
            if wall != "free-slip":
                continue
            for label, Z in [("connected body (links < 1.5 dx)", connected_front(frames)),
                             ("layer at least 0.1 L deep", deep_front(frames))]:
                lines.append(f"| {cells} | {label} | {worst(T, Z, data)} | {lags(T, Z, data)} |")
                print(lines[-1], flush=True)
        lines.append(DIAGNOSIS.rstrip())
    ax.axhline(4.0, color="grey", lw=0.5)
    ax.set_xlabel(r"$T = t\sqrt{2g/L}$")
    ax.set_ylabel(r"$Z = x_{front}/L$")
    ax.set_xlim(0, 3.6)
    ax.set_ylim(0.8, 4.2)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / "dambreak_front.png", dpi=120)
    (HERE / "RESULTS.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
