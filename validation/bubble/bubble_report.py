"""Gas bubbles: the SPH runs against the bubble-dynamics references, as RESULTS.md and PNGs.

For each free-field run (``bubble-free-axisym``, ``bubble-free-2d``) it reads the run's
``bubble.csv`` and ``case.toml`` and compares the equivalent radius R(t) with:

* the reference of the case's own domain: the incompressible shell (Rayleigh-Plesset
  with the case's outer radius and p_inf there; its 2D form for the cylinder) -- the
  acceptance reference;
* for the sphere, unbounded Keller-Miksis at the model's water sound speed and at
  c = 1500 m/s, and unbounded Rayleigh-Plesset (how far the finite domain and the weak
  compressibility move the figures).

It writes ``RESULTS.md`` (the figures: maximum radius, its time, the first period, the
interface volume ratio's range, particles, steps and wall time), ``free_radius.png``
(R(t) against the references) and ``free_snapshots.png`` (particles coloured by phase
and pressure at set times, like the seed paper's Fig. 4).

    python validation/bubble/bubble_report.py --run RUN_DIR [RUN_DIR ...]

Each RUN_DIR is the output folder of ``hybrid-uwx run bubble-free-axisym`` or
``bubble-free-2d`` (with ``--set`` overrides as wanted; the commands used are in
RESULTS.md).  Runs of ``bubble-wall-2d`` or ``bubble-wall-axisym`` among them get their own
table (R_max, the first minimum and its ratio to the free run's of the same geometry, the
largest jet-tip speed, the peak wall pressures) and ``<case>_snapshots.png`` at the start,
R_max, shortly before and at the first minimum, and the end; at least one free run must
be given.
"""
import argparse
import json
import math
import tomllib
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hybrid_uwx.io.fields import read_fields
from hybrid_uwx.reference.bubble import keller_miksis, rayleigh_plesset, rayleigh_plesset_2d
from hybrid_uwx.sph.bubble_record import bubble_figures, read_bubble

HERE = Path(__file__).resolve().parent
SOUND_SPEED_REAL = 1500.0
# max radius within 2 % and first period within 3 % of the domain's own reference
RADIUS_TOLERANCE = 0.02
PERIOD_TOLERANCE = 0.03


def load_run(folder):
    folder = Path(folder)
    case = tomllib.loads((folder / "case.toml").read_text())  # every resolved value
    case["name"] = case["case"]
    columns, table = read_bubble(folder / "bubble.csv")
    summary = json.loads((folder / "summary.json").read_text())
    return case, columns, table, summary


def references(case):
    """{label: BubbleHistory}: the domain's own reference first."""
    v = case
    args = (v["bubble_radius"], v["gas_pressure"], v["ambient_pressure"])
    kw = dict(density=v["rho0"], gamma=v["gas_gamma"])
    out = {}
    if case["name"].endswith("2d"):
        out["2D Rayleigh-Plesset, same outer radius"] = rayleigh_plesset_2d(
            *args, outer_radius=v["domain_radius"], **kw)
        return out
    out["Rayleigh-Plesset, same outer radius"] = rayleigh_plesset(
        *args, outer_radius=v["domain_radius"], **kw)
    out[f"Keller-Miksis, c = {v['c0']:g} m/s (model's), unbounded"] = keller_miksis(
        *args, sound_speed=v["c0"], **kw)
    out["Keller-Miksis, c = 1500 m/s, unbounded"] = keller_miksis(
        *args, sound_speed=SOUND_SPEED_REAL, **kw)
    out["Rayleigh-Plesset, unbounded"] = rayleigh_plesset(*args, **kw)
    return out


def case_values(case):
    return case


def figures_table(runs):
    lines = ["| run | reference | R_max [m] | error | t(R_max) [s] | first period [s] | error |",
             "|---|---|---|---|---|---|---|"]
    verdicts = []
    for folder, (case, columns, table, summary) in runs.items():
        got = bubble_figures(columns, table)
        refs = references(case)
        lines.append(f"| {case['name']} (SPH) | - | {_fmt(got['max_radius_m'])} | | "
                     f"{_fmt(got['time_of_max_s'])} | {_fmt(got['first_min_time_s'])} | |")
        for k, (label, ref) in enumerate(refs.items()):
            e_r = (got["max_radius_m"] / ref.max_radius - 1.0 if got["max_radius_m"]
                   else math.nan)
            e_t = (got["first_min_time_s"] / ref.time_of_min - 1.0
                   if got["first_min_time_s"] else math.nan)
            lines.append(f"| | {label} | {ref.max_radius:.4f} | {_pct(e_r)} | "
                         f"{ref.time_of_max:.4f} | {ref.time_of_min:.4f} | {_pct(e_t)} |")
            if k == 0:
                verdicts.append((case["name"], e_r, e_t))
    return lines, verdicts


def _pct(e):
    return "-" if not math.isfinite(e) else f"{100 * e:+.2f} %"


def _fmt(v):
    return "not reached" if v is None else f"{v:.4f}"


def run_table(runs):
    # the lattice's gas volume sets the initial equivalent radius (not exactly R0)
    lines = ["| run | dx [m] | c0 [m/s] | gas density [kg/m^3] | initial R / R0 | "
             "particles (start / end) | gas particles (start / max) | steps | wall [s] | "
             "threads | interface V_gas/V_water |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for folder, (case, columns, table, summary) in runs.items():
        v = case_values(case)
        col = {name: table[:, k] for k, name in enumerate(columns)}
        ratio = col["interface_volume_ratio"]
        gas = col["gas_particles"]
        initial = col["radius_m"][0] / v["bubble_radius"]
        lines.append(f"| {case['name']} | {v['dx']:.4g} | {v['c0']:g} | {v['gas_density']:g} | "
                     f"{initial:.4f} | {summary.get('record', {}).get('n_items_start', '-')} / "
                     f"{summary['n_items']} | {int(gas[0])} / {int(gas.max())} | "
                     f"{summary['n_steps']} | {summary['wall_s']:.0f} | {summary['threads']} | "
                     f"{np.nanmin(ratio):.2f} - {np.nanmax(ratio):.2f} |")
    return lines


def plot_radius(runs, path):
    fig, axes = plt.subplots(1, len(runs), figsize=(6 * len(runs), 4.2), squeeze=False)
    for ax, (folder, (case, columns, table, summary)) in zip(axes[0], runs.items()):
        col = {name: table[:, k] for k, name in enumerate(columns)}
        r0 = case_values(case)["bubble_radius"]
        for k, (label, ref) in enumerate(references(case).items()):
            t = np.linspace(0.0, min(col["time_s"][-1], ref.time[-1]), 800)
            ax.plot(t, ref.radius_at(t) / r0, lw=2.0 if k == 0 else 1.0,
                    ls="-" if k == 0 else "--", label=label)
        ax.plot(col["time_s"], col["radius_m"] / r0, "k.", ms=2, label="SPH")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("R / R0")
        ax.set_title(case["name"])
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def is_wall(case):
    return case["name"].startswith("bubble-wall")


def wall_table(walls, frees):
    """The near-wall runs: R_max, the first minimum (and its ratio to that of the free run
    of the same geometry, where one is given), the largest jet-tip speed and the peak
    pressure of each wall gauge."""
    lines = ["| run | dx [m] | R_max [m] | t(R_max) [s] | first minimum [s] | R_min [m] | "
             "minimum / free minimum | largest jet speed [m/s] | peak wall pressure [MPa] |",
             "|---|---|---|---|---|---|---|---|---|"]
    free_min = {case["name"].split("-")[-1]: bubble_figures(columns, table)["first_min_time_s"]
                for case, columns, table, _ in frees.values()}
    for folder, (case, columns, table, summary) in walls.items():
        got = bubble_figures(columns, table)
        free = free_min.get(case["name"].split("-")[-1])
        ratio = (f"{got['first_min_time_s'] / free:.3f}"
                 if free and got["first_min_time_s"] else "-")
        col = {name: table[:, k] for k, name in enumerate(columns)}
        peaks = ", ".join(f"{name[5:-12]} {np.nanmax(col[name]) / 1e6:.2f}"
                          for name in columns if name.startswith("wall_"))
        lines.append(f"| {case['name']} | {case_values(case)['dx']:.4g} | "
                     f"{_fmt(got['max_radius_m'])} | {_fmt(got['time_of_max_s'])} | "
                     f"{_fmt(got['first_min_time_s'])} | {_fmt(got['first_min_radius_m'])} | "
                     f"{ratio} | {got.get('max_jet_speed_m_s', math.nan):.1f} | {peaks} |")
    return lines


def plot_snapshots(folder, case, path, n_frames=5, times=None):
    frames = read_fields(Path(folder) / "fields.xdmf")
    if times is None:
        picks = np.linspace(0, len(frames) - 1, n_frames).round().astype(int)
    else:
        picks = [int(np.argmin([abs(f[0] - t) for f in frames])) for t in times]
        n_frames = len(picks)
    fig, axes = plt.subplots(2, n_frames, figsize=(3.2 * n_frames, 6.4), squeeze=False)
    r_out = case_values(case)["domain_radius"]
    for k, i in enumerate(picks):
        t, f = frames[i]
        x = f["position"]
        gas = f["material"] == 1
        for row, (values, cmap, label) in enumerate((
                (gas.astype(float), "coolwarm", "phase"),
                (f["pressure"] / 1e6, "viridis", "p [MPa]"))):
            ax = axes[row, k]
            sc = ax.scatter(x[:, 0], x[:, 1], c=values, s=0.3, cmap=cmap,
                            vmin=None if row else 0.0, vmax=None if row else 1.0)
            ax.set_aspect("equal")
            ax.set_xlim(0.0, 0.7 * r_out)
            ax.set_ylim(0.0, 0.7 * r_out)
            ax.set_title(f"t = {t:.3f} s" if row == 0 else label, fontsize=8)
            ax.tick_params(labelsize=6)
            if row == 1:
                fig.colorbar(sc, ax=ax, shrink=0.7)
    fig.suptitle(f"{case['name']}: gas (red) and water (blue); pressure")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", nargs="+", required=True, help="run folders of the bubble cases")
    ap.add_argument("--out", default=str(HERE))
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    loaded = {folder: load_run(folder) for folder in args.run}
    runs = {k: v for k, v in loaded.items() if not is_wall(v[0])}
    walls = {k: v for k, v in loaded.items() if is_wall(v[0])}
    fig_lines, verdicts = figures_table(runs)
    plot_radius(runs, out / "free_radius.png")
    first = next(iter(runs))
    plot_snapshots(first, runs[first][0], out / "free_snapshots.png")
    lines = ["# Gas bubbles: SPH against the bubble-dynamics references", "",
             "Regenerated by `python validation/bubble/bubble_report.py --run RUN_DIR ...`; "
             "the runs:", ""]
    for folder, (case, *_rest) in loaded.items():
        v = case_values(case)
        lines.append(f"- `{case['name']}`: dx = {v['dx']:.4g} m, c0 = {v['c0']:g} m/s, "
                     f"domain radius {v['domain_radius']:.4g} m, level radii "
                     f"'{v['level_radii']}' R0, t_end {v['t_end']:.4g} s")
    lines += ["", "## Figures", ""] + fig_lines + ["", "## Runs", ""] + run_table(runs)
    lines += ["", "## Acceptance (against the reference of the case's own domain)", ""]
    for name, e_r, e_t in verdicts:
        ok_r = abs(e_r) <= RADIUS_TOLERANCE
        ok_t = math.isfinite(e_t) and abs(e_t) <= PERIOD_TOLERANCE
        lines.append(f"- {name}: R_max {_pct(e_r)} ({'within' if ok_r else 'outside'} "
                     f"2 %), first period {_pct(e_t)} "
                     f"({'within' if ok_t else 'outside'} 3 %)")
    lines += ["", "![R(t)](free_radius.png)", "", "![snapshots](free_snapshots.png)", ""]
    if walls:
        lines += ["## Near a wall", ""] + wall_table(walls, runs) + [""]
        for folder, (case, columns, table, _summary) in walls.items():
            got = bubble_figures(columns, table)
            t_min = got["first_min_time_s"] or float(table[-1, 0])
            times = [0.0, got["time_of_max_s"] or 0.5 * t_min, 0.94 * t_min, t_min,
                     float(table[-1, 0])]
            name = f"{case['name']}_snapshots.png"
            plot_snapshots(folder, case, out / name, times=times)
            lines += [f"![{case['name']}]({name})", ""]
    (out / "RESULTS.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
