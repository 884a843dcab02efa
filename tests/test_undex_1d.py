"""The undex-1d case (the 1D spherical reference run through the driver): gauges at
R/r0 = 7 and 9, metrics in summary.json against Zamyshlyaev & Yakovlev, the acoustic
arrival bound, and Hopkinson (cube-root) scaling when the charge mass changes."""
import json
import warnings

import numpy as np
import pytest

from hybrid_uwx.driver import run
from hybrid_uwx.io.case import load_case
from hybrid_uwx.reference.empirical import (EmpiricalRangeWarning, charge_radius,
                                            zamyshlyaev_peak_pressure)

C0 = 1480.0
DETONATION_TRANSIT = 2.6e-6  # r0/D (docs/theory.md), an upper allowance


def run_case(tmp_path, charge_mass, dx, t_end, outer_radius=0.3):
    case = load_case("undex-1d", [f"charge_mass={charge_mass}", f"dx={dx}",
                                  f"t_end={t_end}", f"outer_radius={outer_radius}"])
    out = tmp_path / f"w{charge_mass}"
    run(case, out, quiet=True)
    return json.loads((out / "summary.json").read_text())


def test_undex_1d_gauges_follow_zamyshlyaev_and_arrive_before_the_acoustic_bound(tmp_path):
    """At 0.4 mm cells the reference is within 3 % of its converged peak (REFERENCE_1D.md),
    so the +-10 % of Zamyshlyaev's near-field law (its own scatter) applies."""
    summary = run_case(tmp_path, 0.04, 4e-4, 90e-6)
    r0 = charge_radius(0.04)
    gauges = summary["gauges"]
    assert set(gauges) == {"r_7r0", "r_9r0"}
    for name, k in (("r_7r0", 7.0), ("r_9r0", 9.0)):
        g = gauges[name]
        assert g["distance_m"] == pytest.approx(k * r0, rel=1e-12)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", EmpiricalRangeWarning)
            zam = zamyshlyaev_peak_pressure(0.04, k * r0)
        assert g["peak_pa"] == pytest.approx(zam, rel=0.10)
        acoustic = (k * r0 - r0) / C0 + DETONATION_TRANSIT
        assert 0.5 * acoustic < g["arrival_s"] < acoustic
    assert summary["conservation"]["mass_rel_error"] < 1e-14


def test_undex_1d_obeys_hopkinson_scaling_when_the_charge_mass_changes(tmp_path):
    """Cube-root scaling: a charge 8 times heavier has twice the radius; at the same R/r0
    (the gauges move with r0), with the cells and the outer radius scaled too, the peak is the same and the
    arrival time twice as long.  The equations have no length scale, so the discrete
    solutions agree to the round-off of the time-step sequence."""
    small = run_case(tmp_path, 0.04, 4e-4, 60e-6, 0.3)["gauges"]["r_7r0"]
    large = run_case(tmp_path, 0.32, 8e-4, 120e-6, 0.6)["gauges"]["r_7r0"]
    assert large["distance_m"] == pytest.approx(2.0 * small["distance_m"], rel=1e-12)
    assert large["peak_pa"] == pytest.approx(small["peak_pa"], rel=1e-6)
    assert large["arrival_s"] == pytest.approx(2.0 * small["arrival_s"], rel=1e-6)
