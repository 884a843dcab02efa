"""``hybrid-uwx validate``: the axisymmetric and 3D SPH shock runs against each other and
against independent references, in one table.

Runs (each through the driver, into ``out/<name>``; a finished run is reused and an
interrupted one resumes from its last checkpoint):

* ``axisym``: ``undex-axisym`` at the mode's finest spacing;
* ``axisym_matching``: ``undex-axisym`` at the 3D spacing (the like-for-like comparison),
  run ``TIMING_REPEATS`` times (``axisym_matching_timing<k>``): a run of seconds is timed
  to about 20 % on a two-core machine, so its cost is the median wall time;
* ``sph3d``: ``undex-3d``, octant of a water ball, at the 3D spacing;
* ``reference_1d``: the 1D spherical Lagrangian reference (``reference.spherical1d``) at
  0.1 mm cells;
* Zamyshlyaev & Yakovlev (1967): peak and decay constant; impulse to 5 theta of their
  history (``reference.empirical``).

For each gauge distance R/r0 (7 and 9): peak overpressure, arrival time, decay constant
theta and impulse to 5 theta (``io.shock_metrics``, Cole's definitions), each SPH value
the mean over the gauge directions (axisym: axis, r-axis, 45 degrees; 3D: x, y, z and the
diagonal), with the differences in percent.  The impulse check compares like with like:
every record integrated for the same 5 theta_1D (the 1D reference's) after its own arrival
(``impulse_common_pa_s``).  Each record's own 5 theta window is reported beside it, but
theta is read from the peak sample, and a captured front whose peak sample comes ~2 us
after its half-peak arrival (SPH at 1 mm, against 0.2 us in the reference) reads a theta
10 % short, though it falls to peak/e as soon after its arrival as the reference does
(validation/undex_shock/RESULTS.md): the own windows then integrate over different
durations.  The checks and their tolerances
(``TOLERANCES``) are the issue's acceptance figures; the command exits 0 when all hold,
1 otherwise, naming each failure.
"""
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .driver import run as run_case
from .errors import UserError
from .io.case import load_case
from .io.gauges import read_gauges
from .io.shock_metrics import shock_metrics
from .reference.empirical import (TNT_DENSITY, charge_radius, zamyshlyaev_peak_pressure,
                                  zamyshlyaev_pressure_history, zamyshlyaev_time_constant)
from .reference.spherical1d import run_reference

CHARGE_MASS = 0.04
STANDOFFS = (7.0, 9.0)
METRICS = ("peak_pa", "arrival_s", "theta_s", "impulse_pa_s", "impulse_common_pa_s")


@dataclass(frozen=True)
class Mode:
    """Spacings [m] and extent of one validation mode."""

    axisym_dx: float
    sph3d_dx: float
    size: float = 0.44          # water ball diameter [m]: gauge at 9 r0 + sponge + support
    # the finest axisymmetric run, compared with the 1D reference over the whole impulse
    # window: a water disc large enough that nothing the sponge (inner radius 0.26 m) sends
    # back reaches the 9 r0 gauge (0.162 m) before t_end (measured at 0.44 m: the 9 r0 tail
    # sits 8-10 MPa above the 1D one from 120 us, and its impulse reads 10 % high)
    axisym_size: float = 0.60
    t_end: float = 1.9e-4       # 9 r0 arrival (~73 us) + 5 theta (~105 us)
    reference_dx: float = 1.0e-4


# full: the 3D octant at 3 mm (0.21 M particles, 7.3 min here on two threads, the whole
# mode 12.9 min; the paper's 2 mm, 0.70 M particles, took 30 min to 150 us, so about
# 38 min to 190 us); its runs checkpoint every 5 min and a new call resumes them.
# quick: the same 1 mm axisymmetric run as full (the acceptance spacing of the 1D
# comparison), the like-for-like pair at 4 mm (the cost ratio grows as 1/dx, as the 3D
# count over the ring count: at 5 mm it was 41-42 here, below the 50 of the acceptance)
MODES = {"quick": Mode(axisym_dx=0.001, sph3d_dx=0.004),
         "full": Mode(axisym_dx=0.001, sph3d_dx=0.003)}

# runs of the like-for-like axisymmetric case whose median wall time is its cost (its
# 4 mm run, 3 s, took 2.4-4.0 s in six runs on the idle two-core machine, 2026-12-17)
TIMING_REPEATS = 3

# relative tolerances (fractions) of the acceptance; cost ratio: a lower bound
TOLERANCES = {
    "axisym_vs_reference_peak": 0.05,
    "axisym_vs_reference_arrival": 0.01,
    "axisym_vs_reference_impulse": 0.05,
    "axisym_vs_sph3d_peak": 0.05,
    "axisym_vs_sph3d_arrival": 0.02,
    "axisym_direction_spread_peak": 0.02,
    "reference_vs_zamyshlyaev_peak": 0.10,
    "cost_ratio_sph3d_over_axisym_min": 50.0,
}


def _sph_run(name, case_name, overrides, out, quiet):
    """Run (or reuse, or resume) one SPH case; returns its summary and gauge records.  A
    folder that holds a run of another case (other spacing, size or scheme settings) is
    refused rather than reused or overwritten."""
    folder = Path(out) / name
    case = load_case(case_name, overrides)
    stored = folder / "case.toml"
    if stored.is_file() and load_case(stored).digest() != case.digest():
        raise UserError(f"--out: '{folder}' holds a run of a different {case_name} case than "
                        f"this mode needs; remove it or choose another --out")
    if not (folder / "summary.json").is_file():
        if any(folder.glob("checkpoint_*.h5")):
            run_case(None, out=folder, resume=True, quiet=quiet)
        else:
            run_case(case, out=folder, quiet=quiet)
    summary = json.loads((folder / "summary.json").read_text())
    times, table = read_gauges(folder / "gauges.csv")
    return summary, times, table


def _directional(summary, times, table, standoff, window):
    """Mean of each metric over the gauges at ``standoff`` and the spread of the peaks;
    ``impulse_common_pa_s`` integrates each record for ``window`` [s] after its arrival."""
    keys = [key for key in summary["gauges"] if key.endswith(f"_{standoff:g}r0")]
    gauges = [dict(summary["gauges"][key]) for key in keys]
    for key, g in zip(keys, gauges):
        # no window where the reference record never decays to peak/e (a short t_end)
        g["impulse_common_pa_s"] = (shock_metrics(times, table[f"{key}_pressure_pa"],
                                                  window_s=window)["impulse_pa_s"]
                                    if np.isfinite(window) else float("nan"))
    out = {m: float(np.mean([g[m] for g in gauges])) for m in METRICS}
    peaks = np.array([g["peak_pa"] for g in gauges])
    out["peak_spread"] = float((peaks.max() - peaks.min()) / peaks.mean())
    out["window_complete"] = bool(all(g["window_complete"] for g in gauges))
    out["directions"] = {key.split("_")[0]: {m: g[m] for m in METRICS}
                         for key, g in zip(keys, gauges)}
    return out


def _reference(mode, out):
    """1D spherical reference: gauge records at each standoff (cached in out, together
    with the cell size, end time and gauge radii it was run for: a cache of other settings
    is run again)."""
    r0 = charge_radius(CHARGE_MASS, TNT_DENSITY)
    cache = Path(out) / "reference_1d.npz"
    settings = np.array([mode.reference_dx, mode.t_end] + [k * r0 for k in STANDOFFS])
    if cache.is_file():
        data = np.load(cache)
        if "settings" in data and np.array_equal(data["settings"], settings):
            return data["times"], data["pressures"], float(data["wall_s"]), int(data["cells"])
    start = time.perf_counter()
    times, pressures, solver = run_reference(CHARGE_MASS, dx=mode.reference_dx, t_end=mode.t_end,
                                             gauge_radii=[k * r0 for k in STANDOFFS],
                                             return_solver=True)
    wall = time.perf_counter() - start
    cells = int(solver.cell_mass.size)
    cache.parent.mkdir(parents=True, exist_ok=True)
    np.savez(cache, times=times, pressures=pressures, wall_s=wall, cells=cells,
             settings=settings)
    return times, pressures, wall, cells


def _zamyshlyaev(standoff, arrival, window):
    r0 = charge_radius(CHARGE_MASS, TNT_DENSITY)
    distance = standoff * r0
    theta = float(zamyshlyaev_time_constant(CHARGE_MASS, distance))
    t = np.linspace(0.0, 5.0 * theta, 4001)
    history = zamyshlyaev_pressure_history(t, CHARGE_MASS, distance)
    t_common = np.linspace(0.0, window if np.isfinite(window) else 0.0, 4001)
    common = zamyshlyaev_pressure_history(t_common, CHARGE_MASS, distance)
    return {"peak_pa": float(zamyshlyaev_peak_pressure(CHARGE_MASS, distance)),
            "arrival_s": None, "theta_s": theta,
            "impulse_pa_s": float(np.trapezoid(history, t)),
            "impulse_common_pa_s": (float(np.trapezoid(common, t_common))
                                    if np.isfinite(window) else float("nan")),
            "history": (t + arrival, history)}


def _difference(a, b):
    return a / b - 1.0


def _checks(gauges, cost):
    """[(name, value, tolerance, passed)] of every acceptance check."""
    tol = TOLERANCES
    out = []
    for g in gauges:
        k = g["r_over_r0"]
        axi, matching, s3, ref = g["axisym"], g["axisym_matching"], g["sph3d"], g["reference_1d"]
        for metric, key in (("peak_pa", "peak"), ("arrival_s", "arrival"),
                            ("impulse_common_pa_s", "impulse")):
            d = _difference(axi[metric], ref[metric])
            t = tol[f"axisym_vs_reference_{key}"]
            label = "impulse (5 theta_1D after arrival)" if key == "impulse" else key
            out.append((f"{k:g} r0: axisym {label} vs 1D reference", d, t, abs(d) <= t))
        for metric, key in (("peak_pa", "peak"), ("arrival_s", "arrival")):
            d = _difference(matching[metric], s3[metric])
            t = tol[f"axisym_vs_sph3d_{key}"]
            out.append((f"{k:g} r0: axisym vs 3D {key} (same spacing)", d, t, abs(d) <= t))
        t = tol["axisym_direction_spread_peak"]
        out.append((f"{k:g} r0: axisym peak spread over directions", axi["peak_spread"], t,
                    axi["peak_spread"] <= t))
        d = _difference(ref["peak_pa"], g["zamyshlyaev"]["peak_pa"])
        t = tol["reference_vs_zamyshlyaev_peak"]
        out.append((f"{k:g} r0: 1D reference peak vs Zamyshlyaev", d, t, abs(d) <= t))
    ratio = cost["sph3d"]["wall_s"] / cost["axisym_matching"]["wall_s"]
    t = tol["cost_ratio_sph3d_over_axisym_min"]
    out.append(("cost ratio 3D / axisym wall time (same spacing)", ratio, t, ratio >= t))
    return out


def validate(mode_name="quick", out="runs/validate", quiet=True, log=print):
    """Run the validation; returns the report dict (see ``to_json``)."""
    mode = MODES[mode_name]
    out = Path(out)
    common = [f"t_end={mode.t_end}", "gauge_standoffs=7,9"]
    runs = {}
    plan = (("axisym", "undex-axisym", [f"dx={mode.axisym_dx}", "domain=disc",
                                        f"size={mode.axisym_size}"]),
            ("axisym_matching", "undex-axisym", [f"dx={mode.sph3d_dx}", "domain=disc",
                                                 f"size={mode.size}"]),
            ("sph3d", "undex-3d", [f"dx={mode.sph3d_dx}", "domain=ball", "octant=true",
                                   f"size={mode.size}"]))
    for name, case_name, overrides in plan:
        log(f"validate: {name} ({case_name}, {overrides[0]}) ...")
        runs[name] = _sph_run(name, case_name, overrides + common, out, quiet)
    # the like-for-like axisymmetric run's cost: the median of TIMING_REPEATS runs (docstring)
    name, case_name, overrides = plan[1]
    repeats = [runs[name][0]["wall_s"]]
    for k in range(1, TIMING_REPEATS):
        summary, _, _ = _sph_run(f"{name}_timing{k}", case_name, overrides + common, out,
                                 True)
        repeats.append(summary["wall_s"])
    log("validate: 1D spherical reference ...")
    t1, p1, wall_1d, cells_1d = _reference(mode, out)
    gauges = []
    histories = {}
    for i, k in enumerate(STANDOFFS):
        ref = shock_metrics(t1, p1[i])
        window = 5.0 * ref["theta_s"]
        ref["impulse_common_pa_s"] = ref["impulse_pa_s"]
        entry = {"r_over_r0": k, "common_window_s": window}
        for name, (summary, times, table) in runs.items():
            entry[name] = _directional(summary, times, table, k, window)
        entry["reference_1d"] = {m: ref[m] for m in METRICS}
        entry["reference_1d"]["window_complete"] = bool(ref["window_complete"])
        zam = _zamyshlyaev(k, ref["arrival_s"], window)
        histories[k] = {"zamyshlyaev": zam.pop("history"), "reference_1d": (t1, p1[i] - 1e5)}
        entry["zamyshlyaev"] = zam
        entry["differences"] = {
            f"{name}_vs_reference_1d": {m: _difference(entry[name][m], ref[m]) for m in METRICS}
            for name in runs}
        entry["differences"]["axisym_matching_vs_sph3d"] = {
            m: _difference(entry["axisym_matching"][m], entry["sph3d"][m]) for m in METRICS}
        entry["differences"]["reference_1d_vs_zamyshlyaev"] = {
            m: _difference(ref[m], zam[m])
            for m in ("peak_pa", "theta_s", "impulse_pa_s", "impulse_common_pa_s")}
        for name, (summary, times, table) in runs.items():
            key = next(g for g in summary["gauges"] if g.endswith(f"_{k:g}r0"))
            histories[k][name] = (times, table[f"{key}_pressure_pa"] - 1e5)
        gauges.append(entry)
    cost = {name: {"n_particles": int(summary["n_particles"]), "wall_s": float(summary["wall_s"]),
                   "steps": int(summary["n_steps"])}
            for name, (summary, _, _) in runs.items()}
    cost["axisym_matching"]["wall_s_runs"] = [float(w) for w in repeats]
    cost["axisym_matching"]["wall_s"] = float(np.median(repeats))
    cost["reference_1d"] = {"n_cells": cells_1d, "wall_s": wall_1d}
    checks = _checks(gauges, cost)
    spacings = {"axisym": mode.axisym_dx, "axisym_matching": mode.sph3d_dx,
                "sph3d": mode.sph3d_dx, "reference_1d": mode.reference_dx}
    return {"mode": mode_name, "pass": all(c[3] for c in checks), "gauges": gauges,
            "cost": cost, "tolerances": dict(TOLERANCES), "spacings_m": spacings,
            "settings": asdict(mode),
            "checks": [{"name": n, "value": v, "tolerance": t, "pass": bool(ok)}
                       for n, v, t, ok in checks],
            "_histories": histories}


def to_json(report):
    return {k: v for k, v in report.items() if not k.startswith("_")}


def format_table(report):
    """The report as plain text: one block per gauge distance, the checks, the costs."""
    sp = report["spacings_m"]
    columns = (("axisym", f"axisym {sp['axisym'] * 1e3:g}mm"),
               ("axisym_matching", f"axisym {sp['axisym_matching'] * 1e3:g}mm"),
               ("sph3d", f"3D {sp['sph3d'] * 1e3:g}mm"), ("reference_1d", "1D ref"),
               ("zamyshlyaev", "Zamyshlyaev"))
    scale = {"peak_pa": (1e-6, "peak [MPa]"), "arrival_s": (1e6, "arrival [us]"),
             "theta_s": (1e6, "theta [us]"), "impulse_pa_s": (1.0, "impulse [Pa s]"),
             "impulse_common_pa_s": (1.0, "impulse* [Pa s]")}
    lines = [f"hybrid-uwx validate --{report['mode']}: 0.04 kg TNT, free field"]
    for g in report["gauges"]:
        lines.append("")
        lines.append(f"R/r0 = {g['r_over_r0']:g}".ljust(16)
                     + "".join(label.rjust(14) for _, label in columns)
                     + "  axi-1D  axi3D-3D  1D-Zam")
        d = g["differences"]
        for m in METRICS:
            factor, label = scale[m]
            row = label.ljust(16)
            for key, _ in columns:
                value = g[key][m]
                row += ("-" if value is None else f"{value * factor:.4g}").rjust(14)
            zam = d["reference_1d_vs_zamyshlyaev"].get(m)
            row += f"{d['axisym_vs_reference_1d'][m] * 100:+7.1f}%"
            row += f"{d['axisym_matching_vs_sph3d'][m] * 100:+8.1f}%"
            row += ("       -" if zam is None else f"{zam * 100:+7.1f}%")
            lines.append(row)
        lines.append("peak spread".ljust(16) + "".join(
            (f"{g[key]['peak_spread'] * 100:.1f}%" if "peak_spread" in g[key] else "-").rjust(14)
            for key, _ in columns))
    lines.append("")
    lines.append("impulse: to 5 theta of each record; impulse*: every record for the same "
                 "5 theta_1D after its own arrival")
    lines.append("")
    lines.append("checks:")
    for c in report["checks"]:
        ratio = c["name"].startswith("cost ratio")
        value = f"{c['value']:.1f}" if ratio else f"{c['value'] * 100:+.2f}%"
        bound = f">= {c['tolerance']:g}" if ratio else f"<= {c['tolerance'] * 100:g}%"
        lines.append(f"  {'PASS' if c['pass'] else 'FAIL'}  {c['name']}: {value} ({bound})")
    lines.append("")
    lines.append("cost:")
    for name, c in report["cost"].items():
        count = c.get("n_particles", c.get("n_cells"))
        unit = "particles" if "n_particles" in c else "cells"
        runs = c.get("wall_s_runs")
        each = (" (median of " + ", ".join(f"{w:.1f}" for w in runs) + " s)") if runs else ""
        lines.append(f"  {name:16s} {count:>9d} {unit:9s} {c['wall_s']:9.1f} s{each}")
    return "\n".join(lines)


def write_plots(report, folder):
    """One PNG per gauge distance: the overpressure histories of every run."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    sp = report["spacings_m"]
    labels = {"axisym": f"axisymmetric SPH {sp['axisym'] * 1e3:g} mm",
              "axisym_matching": f"axisymmetric SPH {sp['axisym_matching'] * 1e3:g} mm",
              "sph3d": f"3D SPH {sp['sph3d'] * 1e3:g} mm",
              "reference_1d": "1D spherical reference 0.1 mm",
              "zamyshlyaev": "Zamyshlyaev & Yakovlev (at the 1D arrival)"}
    for k, runs in report["_histories"].items():
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for name, (t, q) in runs.items():
            style = "k--" if name == "zamyshlyaev" else ("k-" if name == "reference_1d" else "-")
            ax.plot(np.asarray(t) * 1e6, np.asarray(q) / 1e6, style, lw=1.2, label=labels[name])
        ax.set_xlabel("time [us]")
        ax.set_ylabel("overpressure [MPa]")
        ax.set_title(f"R/r0 = {k:g} ({report['mode']})")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        path = folder / f"validate_{k:g}r0.png"
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths
