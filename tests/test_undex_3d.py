"""Coarse 3D SPH UNDEX (dx = 5 mm, octant with symmetry planes) against the independent 1D
spherical reference, in the default suite (the run: 11.6 s for 17 172 particles on the
2 idle cores, 2026-12-17, RK4 at cfl 0.6; the issue's limit is 3 min).

To fit the time, the water is the ball of diameter 0.32 m (the case's 'ball' domain, 17k
particles) with a 15 mm sponge, and only the R/r0 = 7 gauges (x, y, z, diagonal) are
recorded, to 66 us (past the SPH peak there).  The full study (dx = 4 and 3 mm, R/r0 = 7
and 9) is ``validation/undex_shock/sph_convergence.py``.

Bounds and where they come from:
* mass: exact (constant particle masses; the charge mass is rescaled exactly);
* energy: conserved by the pair sums, so the drift is the time-integration error; the
  issue's 1 % of the explosive energy (until the shock reaches the sponge);
* arrival (half-peak crossing): within the time the shock needs to cross one kernel
  support, 2h/U_s, U_s ~ 1.7 km/s at 7 r0 (docs/theory.md), i.e. the resolution limit;
* the x, y, z gauges are equivalent under the lattice's symmetry (equal to round-off), and
  the diagonal gauge within the issue's 3 % (sphericity);
* peak: the issue's 20 % at 4 mm and 15 % at 3 mm are one linear law, 5 % per mm of dx,
  i.e. 25 % at 5 mm.  Measured with the case's h = 1.0 dx and RK4 at cfl 0.6: -22.3 %
  (axes) and -20.5 % (diagonal) against 198.3 MPa (-22.1 and -20.6 % with the two-stage
  scheme at cfl 0.3); at h = 1.3 dx it was -28.5 % (an expected failure then).
"""
import json

import numpy as np
import pytest

from hybrid_uwx.driver import run
from hybrid_uwx.io.case import load_case
from hybrid_uwx.io.shock_metrics import shock_metrics
from hybrid_uwx.reference.empirical import charge_radius
from hybrid_uwx.reference.spherical1d import run_reference

DX = 0.005
H_OVER_DX = load_case("undex-3d")["h_over_dx"]
SHOCK_SPEED = 1700.0  # m/s near 7 r0 (docs/theory.md)
CHARGE_MASS = 0.04
EXPLOSIVE_ENERGY_OCTANT = 0.125 * CHARGE_MASS * 7.0e9 / 1630.0  # J


@pytest.fixture(scope="module")
def coarse_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("undex3d")
    case = load_case("undex-3d", [f"dx={DX}", "domain=ball", "size=0.32",
                                  "sponge_width=0.015", "gauge_standoffs=7,", "t_end=6.6e-5"])
    run(case, out, quiet=True)
    return json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def reference():
    """1D reference at 0.2 mm cells (within 1.5 % of its converged peak, REFERENCE_1D.md)."""
    r0 = charge_radius(CHARGE_MASS)
    t, p = run_reference(CHARGE_MASS, dx=2e-4, t_end=66e-6, gauge_radii=[7.0 * r0])
    return shock_metrics(t, p[0])


def test_coarse_undex_3d_conserves_mass_exactly_and_energy_to_one_percent(coarse_run):
    c = coarse_run["conservation"]
    assert c["mass_rel_error"] < 1e-14
    assert c["final"]["mass_products"] == pytest.approx(0.125 * CHARGE_MASS, rel=1e-14)
    drift = abs(c["final"]["energy"] - c["initial"]["energy"]) / EXPLOSIVE_ENERGY_OCTANT
    assert drift < 0.01


def test_coarse_undex_3d_arrival_within_one_kernel_support_of_the_1d_reference(coarse_run,
                                                                               reference):
    allowance = 2.0 * H_OVER_DX * DX / SHOCK_SPEED
    for name in ("x_7r0", "y_7r0", "z_7r0", "d_7r0"):
        g = coarse_run["gauges"][name]
        assert g["distance_m"] == pytest.approx(7.0 * charge_radius(CHARGE_MASS), rel=1e-12)
        assert abs(g["arrival_s"] - reference["arrival_s"]) < allowance


def test_coarse_undex_3d_is_spherical(coarse_run):
    gauges = coarse_run["gauges"]
    axes = np.array([gauges[n]["peak_pa"] for n in ("x_7r0", "y_7r0", "z_7r0")])
    np.testing.assert_allclose(axes, axes[0], rtol=1e-9)
    assert gauges["d_7r0"]["peak_pa"] == pytest.approx(axes[0], rel=0.03)


def test_coarse_undex_3d_peak_within_the_resolution_bound_of_the_1d_reference(coarse_run,
                                                                              reference):
    bound = 0.05 * DX / 1e-3
    for name in ("x_7r0", "d_7r0"):
        peak = coarse_run["gauges"][name]["peak_pa"]
        assert peak == pytest.approx(reference["peak_pa"], rel=bound)
