"""The 1D reference's gauge figures against its cell size (the table "The 1D reference
against its cell size" of docs/validation.md).

    python validation/undex_shock/reference_convergence.py [--finest 5e-5]

Runs ``run_reference`` for the 0.04 kg charge, wall at 0.30 m, to 210 us, at 0.4, 0.2, 0.1
and (by default) 0.05 mm cells, gauges at 5, 7, 9 and 12 r0, and prints the markdown table
and the halving changes.  The 0.05 mm run takes about 5 min on two cores.
"""
import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from hybrid_uwx.io.shock_metrics import shock_metrics  # noqa: E402
from hybrid_uwx.reference.empirical import charge_radius  # noqa: E402
from hybrid_uwx.reference.spherical1d import run_reference  # noqa: E402

STANDOFFS = (5.0, 7.0, 9.0, 12.0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--finest", type=float, default=5e-5, help="finest cell size [m]")
    args = parser.parse_args()
    r0 = charge_radius(0.04)
    spacings = [4e-4, 2e-4, 1e-4] + ([args.finest] if args.finest < 1e-4 else [])
    rows = []
    for dx in spacings:
        start = time.perf_counter()
        t, p = run_reference(0.04, dx=dx, t_end=2.1e-4, gauge_radii=[k * r0 for k in STANDOFFS])
        wall = time.perf_counter() - start
        rows.append((dx, [shock_metrics(t, p[i]) for i in range(len(STANDOFFS))], t.size - 1, wall))
    print("| cells [mm] | " + " | ".join(f"{k:g} r0" for k in STANDOFFS) + " | steps | wall [s] |")
    print("|---|" + "---|" * (len(STANDOFFS) + 2))
    for dx, metrics, steps, wall in rows:
        print(f"| {dx * 1e3:g} | " + " | ".join(f"{m['peak_pa'] / 1e6:.2f}" for m in metrics)
              + f" | {steps} | {wall:.1f} |")
    (_, coarse, _, _), (_, fine, _, _) = rows[-2], rows[-1]
    print("halving:", ", ".join(f"{f['peak_pa'] / c['peak_pa'] - 1:+.2%}" for c, f in zip(coarse, fine)))


if __name__ == "__main__":
    main()
