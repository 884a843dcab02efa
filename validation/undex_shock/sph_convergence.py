"""3D SPH UNDEX (case undex-3d, octant) against the 1D spherical reference and
Zamyshlyaev & Yakovlev: resolution study and the paper's Figure 3 (pressure histories at
R/r0 = 7 and 9).

    python validation/undex_shock/sph_convergence.py --dx 0.005 0.004 [--runs DIR]
           [--standoffs 7,9] [--size 0.42] [--t-end 8e-5]

Each dx runs through the driver into DIR/dx<mm> (an existing finished run is reused), with
the ball-shaped water of diameter --size (same gauges, half the particles of the cube) and
a sponge; the 1D reference runs at 0.1 mm cells.  Writes ``sph_convergence.png`` and
the generated table of ``SPH_CONVERGENCE.md`` beside this file (or into --report-dir; the
slow test writes into its temporary folder).  Acceptance (the issue): peak within 20 % of the
1D reference at 4 mm and 15 % at 3 mm, falling with dx; arrival within 3 %; the four
gauges of one R/r0 within 3 %.  As a slow test: ``python -m pytest -m slow`` on this file.
"""
import argparse
import json
import pathlib
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from hybrid_uwx.driver import run  # noqa: E402
from hybrid_uwx.io.case import load_case  # noqa: E402
from hybrid_uwx.io.gauges import read_gauges  # noqa: E402
from hybrid_uwx.io.shock_metrics import shock_metrics  # noqa: E402
from hybrid_uwx.reference.empirical import (EmpiricalRangeWarning, charge_radius,  # noqa: E402
                                            zamyshlyaev_peak_pressure,
                                            zamyshlyaev_pressure_history)
from hybrid_uwx.reference.spherical1d import run_reference  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
CHARGE_MASS = 0.04
AXES = ("x", "y", "z", "d")
PEAK_TOLERANCE = {0.004: 0.20, 0.003: 0.15}
# detonation energy of the octant's charge: JWL E0 = 7.0e9 J/m^3 over 1630 kg/m^3, times its mass (J)
EXPLOSIVE_ENERGY = 0.125 * CHARGE_MASS * 7.0e9 / 1630.0


def sph_run(dx, runs, standoffs, size, sponge, t_end):
    out = pathlib.Path(runs) / f"dx{dx * 1e3:g}mm"
    if not (out / "summary.json").is_file():
        case = load_case("undex-3d", [f"dx={dx}", "domain=ball", f"size={size}",
                                      f"sponge_width={sponge}",
                                      f"gauge_standoffs={','.join(map(str, standoffs))},",
                                      f"t_end={t_end}"])
        run(case, out, quiet=True)
    summary = json.loads((out / "summary.json").read_text())
    times, table = read_gauges(out / "gauges.csv")
    return summary, times, table


def study(dxs, runs, standoffs, size, sponge, t_end):
    r0 = charge_radius(CHARGE_MASS)
    t1, p1 = run_reference(CHARGE_MASS, dx=1e-4, t_end=t_end,
                           gauge_radii=[k * r0 for k in standoffs])
    reference = {k: shock_metrics(t1, p1[i]) for i, k in enumerate(standoffs)}
    rows = []
    for dx in dxs:
        summary, times, table = sph_run(dx, runs, standoffs, size, sponge, t_end)
        c = summary["conservation"]
        row = {"dx": dx, "particles": summary["n_particles"], "steps": summary["n_steps"],
               "wall_s": summary["wall_s"], "times": times, "table": table,
               "t_end": summary["t_end"],
               "energy_drift": (c["final"]["energy"] - c["initial"]["energy"])
               / EXPLOSIVE_ENERGY,
               "mass_error": c["mass_rel_error"], "gauges": {}}
        for k in standoffs:
            g = {a: summary["gauges"][f"{a}_{k:g}r0"] for a in AXES}
            peaks = np.array([g[a]["peak_pa"] for a in AXES])
            arrivals = np.array([g[a]["arrival_s"] for a in AXES])
            row["gauges"][k] = {
                "peak_error": peaks.mean() / reference[k]["peak_pa"] - 1.0,
                "worst_peak_error": float(peaks[np.argmax(np.abs(peaks - reference[k]["peak_pa"]))]
                                          / reference[k]["peak_pa"] - 1.0),
                "arrival_error": arrivals.mean() / reference[k]["arrival_s"] - 1.0,
                "spread": (peaks.max() - peaks.min()) / peaks.mean(),
                "peak_pa": peaks.mean(), "arrival_s": arrivals.mean()}
        rows.append(row)
    return (t1, p1, reference), rows


def figure(ref, rows, standoffs, path):
    t1, p1, _ = ref
    r0 = charge_radius(CHARGE_MASS)
    fig, axes = plt.subplots(1, len(standoffs), figsize=(5.5 * len(standoffs), 4.2))
    axes = np.atleast_1d(axes)
    for ax, (i, k) in zip(axes, enumerate(standoffs)):
        ax.plot(t1 * 1e6, (p1[i] - 1e5) / 1e6, "k-", lw=1.5, label="1D reference (0.1 mm)")
        for row in rows:
            p = row["table"][f"x_{k:g}r0_pressure_pa"]
            ax.plot(row["times"] * 1e6, (p - 1e5) / 1e6, lw=1.2,
                    label=f"3D SPH dx = {row['dx'] * 1e3:g} mm (x axis)")
        ta = ref[2][k]["arrival_s"]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", EmpiricalRangeWarning)
            tau = np.linspace(0.0, t1[-1] - ta, 300)
            zam = zamyshlyaev_pressure_history(tau, CHARGE_MASS, k * r0)
        ax.plot((ta + tau) * 1e6, zam / 1e6, "--", color="grey",
                label="Zamyshlyaev (from the 1D arrival)")
        ax.set_title(f"R/r0 = {k:g} (R = {k * r0 * 1e3:.0f} mm)")
        ax.set_xlabel("t [us]")
        ax.set_ylabel("overpressure [MPa]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def report(ref, rows, standoffs, path):
    lines = ["# 3D SPH UNDEX against the 1D reference (generated by sph_convergence.py)", "",
             "| dx [mm] | particles (octant) | steps | t_end [us] | wall [s] | "
             "energy drift / E_exp | "
             + " | ".join(f"P_m err {k:g}r0 (mean; worst gauge) | t_a err {k:g}r0 | "
                          f"4-gauge spread {k:g}r0" for k in standoffs) + " |",
             "|---|---|---|---|---|---|" + "---|---|---|" * len(standoffs)]
    for r in rows:
        cells = [f"{r['dx'] * 1e3:g}", str(r["particles"]), str(r["steps"]),
                 f"{r['t_end'] * 1e6:g}", f"{r['wall_s']:.0f}", f"{r['energy_drift']:+.2e}"]
        for k in standoffs:
            g = r["gauges"][k]
            cells += [f"{100 * g['peak_error']:+.2f} %; {100 * g['worst_peak_error']:+.3f} %",
                      f"{100 * g['arrival_error']:+.1f} %",
                      f"{100 * g['spread']:.1f} %"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "1D reference (0.1 mm): " + ", ".join(
        f"{k:g} r0: P_m {ref[2][k]['peak_pa'] / 1e6:.1f} MPa, t_a {ref[2][k]['arrival_s'] * 1e6:.2f} us"
        for k in standoffs), "", "![histories](sph_convergence.png)", ""]
    path.write_text("\n".join(lines))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, nargs="+", default=[0.005, 0.004, 0.003])
    parser.add_argument("--runs", default="runs/undex_convergence")
    parser.add_argument("--standoffs", default="7,9")
    parser.add_argument("--size", type=float, default=0.42)
    parser.add_argument("--sponge", type=float, default=0.03)
    parser.add_argument("--t-end", type=float, default=8.0e-5)
    parser.add_argument("--report-dir", default=str(HERE),
                        help="folder of SPH_CONVERGENCE.md and sph_convergence.png")
    args = parser.parse_args(argv)
    standoffs = tuple(float(v) for v in args.standoffs.split(",") if v)
    ref, rows = study(args.dx, args.runs, standoffs, args.size, args.sponge, args.t_end)
    folder = pathlib.Path(args.report_dir)
    figure(ref, rows, standoffs, folder / "sph_convergence.png")
    report(ref, rows, standoffs, folder / "SPH_CONVERGENCE.md")
    print((folder / "SPH_CONVERGENCE.md").read_text())
    return ref, rows


@pytest.mark.slow
def test_sph_converges_to_the_1d_reference(tmp_path):
    # the study of record (SPH_CONVERGENCE.md): 0.44 m ball, 40 mm sponge, to 95 us
    ref, rows = main(["--dx", "0.004", "0.003", "--size", "0.44", "--sponge", "0.04",
                      "--t-end", "9.5e-5", "--runs", str(tmp_path),
                      "--report-dir", str(tmp_path)])
    errors = [abs(r["gauges"][7.0]["peak_error"]) for r in rows]
    assert errors[1] < errors[0]
    for r in rows:
        for g in r["gauges"].values():
            # every gauge, not only the direction mean
            assert abs(g["worst_peak_error"]) < PEAK_TOLERANCE[r["dx"]]
            assert abs(g["arrival_error"]) < 0.03
            assert g["spread"] < 0.03
    # energy until the front reaches the sponge (at about 85 us): the same cases to 80 us
    # (at 95 us the total includes what the sponge has absorbed, 1.3-1.6 %)
    for dx in (0.004, 0.003):
        summary, _, _ = sph_run(dx, tmp_path / "to_80us", (7.0, 9.0), 0.44, 0.04, 8.0e-5)
        c = summary["conservation"]
        assert abs(c["final"]["energy"] - c["initial"]["energy"]) < 0.01 * EXPLOSIVE_ENERGY
        assert c["mass_rel_error"] < 1e-14


if __name__ == "__main__":
    main()
