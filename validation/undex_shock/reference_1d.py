"""Resolution study of the 1D spherical reference for test case 1 (0.04 kg TNT in water).

Runs ``hybrid_uwx.reference.spherical1d.run_reference`` at several cell sizes to t = 190 us
with gauges at R/r0 = 7 and 9, compares with Zamyshlyaev & Yakovlev, Cole and the arrival
bounds of docs/theory.md (figures for the 0.04 kg charge), and writes ``reference_1d.png`` and ``REFERENCE_1D.md`` beside this
file.  Run it with ``python validation/undex_shock/reference_1d.py`` (about 10 min on 2
cores) or as the slow test ``python -m pytest -m slow validation/undex_shock/reference_1d.py``.
"""
import pathlib
import time
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from hybrid_uwx.io.shock_metrics import shock_metrics  # noqa: E402
from hybrid_uwx.reference.empirical import (EmpiricalRangeWarning, charge_radius,  # noqa: E402
                                            cole_peak_pressure, cole_time_constant,
                                            zamyshlyaev_peak_pressure,
                                            zamyshlyaev_pressure_history,
                                            zamyshlyaev_time_constant)
from hybrid_uwx.reference.spherical1d import SphericalCharge1D, run_reference  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
CHARGE_MASS = 0.04  # kg
RELATIVE_STANDOFFS = (7.0, 9.0)
CELL_SIZES = (4e-4, 2e-4, 1e-4, 5e-5)  # m
T_END = 190e-6  # s, so that arrival + 5 theta fits at 9 r0; reflection-free to ~250 us
OUTER_RADIUS = 0.30  # m, rigid: its echo is back at 7 r0 after ~280 us
C0 = 1480.0
DETONATION_TRANSIT = 2.6e-6  # r0/D, docs/theory.md (figures for the 0.04 kg charge) (absent from a constant-volume burn)
HUGONIOT_ARRIVAL = {7.0: (56e-6, 57e-6), 9.0: (77e-6, 78e-6)}  # docs/theory.md (figures for the 0.04 kg charge) estimate


def resolution_study(cell_sizes=CELL_SIZES):
    """Gauge records, metrics, energy drift and run time for each cell size."""
    r0 = charge_radius(CHARGE_MASS)
    gauges = np.array(RELATIVE_STANDOFFS) * r0
    study = []
    for dx in cell_sizes:
        start = time.perf_counter()
        initial_energy = SphericalCharge1D(CHARGE_MASS, cell_size=dx,
                                           outer_radius=OUTER_RADIUS).diagnostics()["energy"]
        t, p, solver = run_reference(CHARGE_MASS, dx=dx, t_end=T_END, gauge_radii=gauges,
                                     outer_radius=OUTER_RADIUS, return_solver=True)
        diagnostics = solver.diagnostics()
        explosive_energy = CHARGE_MASS * solver.params[0, 6]
        study.append({
            "dx": dx, "cells": solver.n_items, "steps": solver.step_count,
            "seconds": time.perf_counter() - start, "t": t, "p": p,
            "metrics": [shock_metrics(t, p[k]) for k in range(gauges.size)],
            "energy_drift": (diagnostics["energy"] - initial_energy) / explosive_energy,
            "kinetic_fraction": diagnostics["kinetic_energy"] / explosive_energy,
            "interface_radius": diagnostics["interface_radius"],
        })
        print(f"dx = {dx:.1e} m: {solver.n_items} cells, {solver.step_count} steps, "
              f"{study[-1]['seconds']:.0f} s", flush=True)
    return study


def empirical_values():
    """Zamyshlyaev and Cole peak and theta at the gauges."""
    r0 = charge_radius(CHARGE_MASS)
    values = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EmpiricalRangeWarning)  # Cole below 12 r0
        for relative in RELATIVE_STANDOFFS:
            radius = relative * r0
            values[relative] = {
                "zam_peak": zamyshlyaev_peak_pressure(CHARGE_MASS, radius, strict=True),
                "zam_theta": zamyshlyaev_time_constant(CHARGE_MASS, radius, strict=True),
                "cole_peak": cole_peak_pressure(CHARGE_MASS, radius),
                "cole_theta": cole_time_constant(CHARGE_MASS, radius),
            }
    return values


def acceptance(study):
    """The figures of the acceptance criteria, from the two finest runs."""
    r0 = charge_radius(CHARGE_MASS)
    empirical = empirical_values()
    finest, second = study[-1], study[-2]
    rows = {}
    for k, relative in enumerate(RELATIVE_STANDOFFS):
        metrics = finest["metrics"][k]
        law = empirical[relative]
        acoustic = (relative * r0 - r0) / C0 + DETONATION_TRANSIT
        rows[relative] = {
            "peak": metrics["peak_pa"],
            "peak_error": metrics["peak_pa"] / law["zam_peak"] - 1.0,
            "theta": metrics["theta_s"],
            "theta_error": metrics["theta_s"] / law["zam_theta"] - 1.0,
            "peak_change": abs(metrics["peak_pa"] / second["metrics"][k]["peak_pa"] - 1.0),
            "arrival": metrics["arrival_s"],
            "acoustic_bound": acoustic,
            "hugoniot_estimate": HUGONIOT_ARRIVAL[relative],
            "impulse": metrics["impulse_pa_s"],
            "energy_flux": metrics["energy_flux_j_m2"],
            "window_complete": metrics["window_complete"],
            **law,
        }
    return rows


def plot(study, path):
    """p(t) at both gauges for every resolution, with the Zamyshlyaev curve at the arrival."""
    r0 = charge_radius(CHARGE_MASS)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for k, relative in enumerate(RELATIVE_STANDOFFS):
        axis = axes[k]
        for run in study:
            axis.plot(run["t"] * 1e6, (run["p"][k] - 1e5) / 1e6, lw=1,
                      label=f"1D Lagrangian, dx = {run['dx'] * 1e3:g} mm")
        arrival = study[-1]["metrics"][k]["arrival_s"]
        t_law = np.linspace(arrival, T_END, 400)
        axis.plot(t_law * 1e6, zamyshlyaev_pressure_history(
            t_law - arrival, CHARGE_MASS, relative * r0) / 1e6, "k--", lw=1.2,
            label="Zamyshlyaev & Yakovlev (at the 1D arrival)")
        axis.set_title(f"TNT 0.04 kg, R/r0 = {relative:g} (R = {relative * r0 * 100:.2f} cm)")
        axis.set_xlabel("t [us]")
        axis.set_ylabel("overpressure [MPa]")
        axis.set_xlim(40 if relative == 7 else 60, T_END * 1e6)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def write_report(study, rows, path):
    """Markdown tables of the study and the acceptance figures."""
    lines = [
        "# 1D spherical reference for test case 1 (0.04 kg TNT in water)",
        "",
        "Generated by `validation/undex_shock/reference_1d.py` (do not edit by hand).",
        "Solver: `hybrid_uwx.reference.spherical1d` (von Neumann-Richtmyer staggered",
        "Lagrangian grid, quadratic + linear artificial viscosity C_Q = 2.25, C_L = 0.25,",
        "compatible energy update).  JWL TNT (constant-volume burn, 8.38 GPa) in",
        "Mie-Gruneisen water at 1e5 Pa, rigid wall at 0.30 m.  Gauges record the EOS pressure;",
        "tables give the overpressure.  Metrics as in `hybrid_uwx.io.shock_metrics`",
        "(arrival = half-peak crossing, theta = fall to peak/e, integrals to arrival + 5 theta).",
        "",
        "## Resolution study",
        "",
        "| dx [mm] | cells | steps | run [s] | energy drift / E_explosive | KE / E_explosive (t_end)"
        " | P_m 7r0 [MPa] | P_m 9r0 [MPa] | theta 7r0 [us] | theta 9r0 [us] | t_a 7r0 [us]"
        " | t_a 9r0 [us] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for run in study:
        near, far = run["metrics"]
        lines.append(
            f"| {run['dx'] * 1e3:g} | {run['cells']} | {run['steps']} | {run['seconds']:.0f} "
            f"| {run['energy_drift']:.1e} | {run['kinetic_fraction']:.3f} "
            f"| {near['peak_pa'] / 1e6:.1f} | {far['peak_pa'] / 1e6:.1f} "
            f"| {near['theta_s'] * 1e6:.2f} | {far['theta_s'] * 1e6:.2f} "
            f"| {near['arrival_s'] * 1e6:.2f} | {far['arrival_s'] * 1e6:.2f} |")
    finest = study[-1]["dx"] * 1e3
    lines += ["", f"## Acceptance (finest run, dx = {finest:g} mm)", "",
              "| quantity | R/r0 = 7 | R/r0 = 9 | criterion |", "|---|---|---|---|"]
    near, far = rows[7.0], rows[9.0]

    def row(name, key, scale, fmt, criterion):
        lines.append(f"| {name} | {format(near[key] * scale, fmt)} | "
                     f"{format(far[key] * scale, fmt)} | {criterion} |")

    row("P_m 1D [MPa]", "peak", 1e-6, ".1f", "")
    row("P_m Zamyshlyaev [MPa]", "zam_peak", 1e-6, ".1f", "")
    row("P_m error vs Zamyshlyaev [%]", "peak_error", 100, "+.1f", "within +/-10 %")
    row("P_m Cole (outside its range) [MPa]", "cole_peak", 1e-6, ".1f", "for information")
    row("P_m change between the two finest runs [%]", "peak_change", 100, ".2f", "< 1 %")
    row("theta 1D [us]", "theta", 1e6, ".2f", "")
    row("theta Zamyshlyaev [us]", "zam_theta", 1e6, ".2f", "")
    row("theta error vs Zamyshlyaev [%]", "theta_error", 100, "+.1f", "within +/-35 %")
    row("theta Cole [us]", "cole_theta", 1e6, ".2f", "for information")
    row("arrival t_a [us]", "arrival", 1e6, ".2f",
        "below the acoustic bound; compare the Hugoniot estimate")
    row("acoustic bound (R - r0)/c0 + 2.6 us [us]", "acoustic_bound", 1e6, ".1f", "")
    lines.append(f"| Hugoniot estimate [us] | {near['hugoniot_estimate'][0] * 1e6:.0f}-"
                 f"{near['hugoniot_estimate'][1] * 1e6:.0f} | "
                 f"{far['hugoniot_estimate'][0] * 1e6:.0f}-"
                 f"{far['hugoniot_estimate'][1] * 1e6:.0f} | docs/theory.md (figures for the 0.04 kg charge) (an estimate) |")
    row("impulse to 5 theta [Pa s]", "impulse", 1, ".0f", "for information")
    row("energy flux density [J/m^2]", "energy_flux", 1, ".0f", "for information")
    lines.append(f"| record covers arrival + 5 theta | {near['window_complete']} | "
                 f"{far['window_complete']} | |")
    drift = max(abs(run["energy_drift"]) for run in study)
    lines += [
        "",
        f"Largest total-energy drift of all runs: {drift:.1e} of the explosive energy "
        "(criterion 1e-3).",
        "",
        "Notes:",
        "",
        "* The constant-volume burn has no detonation transit (r0/D = 2.6 us): the arrival of a",
        "  centrally initiated charge would be ~2.6 us later.  The 1D arrival precedes the",
        "  Hugoniot estimate of docs/theory.md (figures for the 0.04 kg charge), which extrapolates the near-field law",
        "  (valid from 6 r0) down to the charge surface where the real shock is stronger; the",
        "  7 -> 9 r0 transit time agrees with that estimate's 20-22 us.",
        "* The small compression at ~71 us behind the main shock (at both gauges) is the",
        "  secondary shock of the products (their inner rarefaction reflected at the centre),",
        "  not the outer wall, whose echo reaches the gauges after ~250 us.",
        "* theta comes out shorter than the Zamyshlyaev form, as the spread of its forms in docs/theory.md anticipates",
        "  (that form is uncertain, other attributions give 18-27 us).",
        "",
        "![gauge records](reference_1d.png)",
        "",
    ]
    path.write_text("\n".join(lines))


def main():
    """Run the study, write the figure and the report."""
    study = resolution_study()
    rows = acceptance(study)
    plot(study, HERE / "reference_1d.png")
    write_report(study, rows, HERE / "REFERENCE_1D.md")
    return study, rows


@pytest.mark.slow
def test_high_resolution_reference_meets_acceptance():
    study, rows = main()
    for relative, row in rows.items():
        assert abs(row["peak_error"]) <= 0.10, relative
        assert abs(row["theta_error"]) <= 0.35, relative
        assert row["peak_change"] < 0.01, relative
        assert row["arrival"] < row["acoustic_bound"], relative
    assert max(abs(run["energy_drift"]) for run in study) < 1e-3


if __name__ == "__main__":
    main()
