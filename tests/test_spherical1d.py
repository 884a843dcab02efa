"""1D spherical Lagrangian reference: conservation, rest state, shock physics, convergence."""
import numpy as np
import pytest

from hybrid_uwx.eos import (JWL, MIE_GRUNEISEN, ambient_state, energy_from_pressure,
                            tnt_jwl, water_mie_gruneisen)
from hybrid_uwx.io.shock_metrics import shock_metrics
from hybrid_uwx.reference.empirical import (charge_radius, zamyshlyaev_peak_pressure,
                                            zamyshlyaev_time_constant)
from hybrid_uwx.reference.spherical1d import SphericalCharge1D, run_reference

CHARGE_MASS = 0.04
R0 = charge_radius(CHARGE_MASS)
GAUGES = np.array([7.0, 9.0]) * R0
EXPLOSIVE_ENERGY = CHARGE_MASS * 7.0e9 / 1630.0  # J, E0 V0
C0 = 1480.0
# rigid wall at 0.2 m: the shock reaches it at ~96 us and its echo is back at 9 r0 after
# ~118 us, so a 105 us record is free of reflections
OUTER = 0.20
T_END = 105e-6


@pytest.fixture(scope="module")
def coarse_runs():
    """Gauge records at 0.4 mm and 0.2 mm cells."""
    runs = {}
    for dx in (4e-4, 2e-4):
        t, p = run_reference(CHARGE_MASS, dx=dx, t_end=T_END, gauge_radii=GAUGES,
                             outer_radius=OUTER)
        runs[dx] = [shock_metrics(t, p[k]) for k in range(GAUGES.size)]
    return runs


def test_total_energy_is_conserved_to_round_off():
    """The compatible update balances kinetic and internal energy exactly (Caramana 1998):
    only round-off drift, far below the 0.1 % acceptance."""
    for boundary in ("rigid", "free"):
        t, p, solver = run_reference(CHARGE_MASS, dx=4e-4, t_end=60e-6, gauge_radii=GAUGES,
                                     outer_radius=OUTER, outer_boundary=boundary,
                                     return_solver=True)
        initial = SphericalCharge1D(CHARGE_MASS, cell_size=4e-4, outer_radius=OUTER)
        before = initial.diagnostics()["energy"]
        after = solver.diagnostics()
        assert after["kinetic_energy"] > 0.2 * EXPLOSIVE_ENERGY  # the blast did work
        drift = after["energy"] - after["boundary_work"] - before
        assert abs(drift) < 1e-10 * EXPLOSIVE_ENERGY
        assert after["mass"] == pytest.approx(initial.diagnostics()["mass"], rel=1e-15)


def test_uniform_water_at_rest_stays_at_rest():
    water = water_mie_gruneisen()
    rho, e = ambient_state(*water)
    solver = SphericalCharge1D(CHARGE_MASS, charge_density=rho, charge_material=water,
                               charge_specific_energy=e, cell_size=1e-3, outer_radius=0.1)
    for _ in range(300):
        solver.advance(solver.stable_dt())
    # shell volumes recomputed from radii: round-off pressure noise ~ eps rho c^2
    assert np.max(np.abs(solver.velocity)) < 1e-6
    assert np.max(np.abs(solver.fields()["pressure"] - 1e5)) < 1.0
    assert solver.health() is None


def test_pressure_balanced_products_and_water_stay_at_rest():
    """JWL products at 1630 kg/m^3 with the energy that gives 1e5 Pa against ambient water."""
    kind, params = tnt_jwl()
    e_balanced = energy_from_pressure(kind, params, 1630.0, 1e5)
    solver = SphericalCharge1D(CHARGE_MASS, charge_specific_energy=e_balanced,
                               cell_size=1e-3, outer_radius=0.1)
    for _ in range(300):
        solver.advance(solver.stable_dt())
    assert np.max(np.abs(solver.velocity)) < 1e-6
    assert solver.probe(np.array([[0.0, 0.0, 0.0], [0.03, 0.04, 0.0]])) == pytest.approx(1e5)


def test_peak_and_theta_against_zamyshlyaev_at_coarse_resolution(coarse_runs):
    """Peak within the 10 % of docs/theory.md (the law itself is [R]), theta within 35 %."""
    for k, relative_standoff in enumerate((7, 9)):
        peak_law = zamyshlyaev_peak_pressure(CHARGE_MASS, GAUGES[k], strict=True)
        theta_law = zamyshlyaev_time_constant(CHARGE_MASS, GAUGES[k], strict=True)
        metrics = coarse_runs[2e-4][k]
        assert metrics["peak_pa"] == pytest.approx(peak_law, rel=0.10), relative_standoff
        assert metrics["theta_s"] == pytest.approx(theta_law, rel=0.35), relative_standoff


def test_smeared_peak_differs_by_less_than_the_front_width_effect(coarse_runs):
    """The captured front spans ~4 cells; over that width the pressure behind the shock
    falls by ~ 4 dx / (U_s theta) of the peak, which bounds the resolution change."""
    for k in range(GAUGES.size):
        coarse, fine = coarse_runs[4e-4][k], coarse_runs[2e-4][k]
        speed = 1700.0  # U_s at the gauges (docs/theory.md)
        bound = 4.0 * 4e-4 / (speed * fine["theta_s"])
        assert abs(coarse["peak_pa"] - fine["peak_pa"]) <= bound * fine["peak_pa"]


def test_peak_converges_with_resolution():
    """Successive differences of the 7 r0 peak shrink as the cells halve."""
    peaks = []
    for dx in (4e-4, 2e-4, 1e-4):
        t, p = run_reference(CHARGE_MASS, dx=dx, t_end=56e-6, gauge_radii=GAUGES[:1],
                             outer_radius=0.15)
        peaks.append(shock_metrics(t, p[0])["peak_pa"])
    assert abs(peaks[2] - peaks[1]) < abs(peaks[1] - peaks[0])
    assert abs(peaks[2] - peaks[1]) < 0.02 * peaks[2]


def mie_gruneisen_shock_speed(overpressure):
    """U_s of the water Hugoniot Us = C + S1 up + S2 up^2/Us + S3 up^3/Us^2 (docs/theory.md
    set) at the given shock overpressure p = rho0 Us up, by fixed-point iteration."""
    shock_speed = C0
    for _ in range(200):
        particle_speed = overpressure / (1000.0 * shock_speed)
        shock_speed = (C0 + 2.56 * particle_speed - 1.986 * particle_speed**2 / shock_speed
                       + 0.2268 * particle_speed**3 / shock_speed**2)
    return shock_speed


def test_shock_speed_between_gauges_lies_on_the_hugoniot(coarse_runs):
    """The decaying shock's mean speed from 7 to 9 r0 lies between the Hugoniot speeds of
    its peak pressures at the two gauges."""
    near, far = coarse_runs[2e-4]
    mean_speed = (GAUGES[1] - GAUGES[0]) / (far["arrival_s"] - near["arrival_s"])
    slowest = mie_gruneisen_shock_speed(far["peak_pa"])
    fastest = mie_gruneisen_shock_speed(near["peak_pa"])
    assert slowest < mean_speed < fastest


def test_arrival_times_against_physics_bounds(coarse_runs):
    """Faster than sound (acoustic bound (R - r0)/c0; constant-volume burn has no
    detonation transit), and the 7 -> 9 r0 transit of the Hugoniot estimate of
    docs/theory.md (56-57 us to 77-78 us: 20-22 us)."""
    near, far = coarse_runs[2e-4]
    for metrics, radius in ((near, GAUGES[0]), (far, GAUGES[1])):
        assert metrics["arrival_s"] < (radius - R0) / C0
    assert 20e-6 <= far["arrival_s"] - near["arrival_s"] <= 22e-6


def test_state_round_trip_continues_bit_for_bit():
    solver = SphericalCharge1D(CHARGE_MASS, cell_size=1e-3, outer_radius=0.1)
    for _ in range(20):
        solver.advance(solver.stable_dt())
    saved = solver.get_state()
    for _ in range(10):
        solver.advance(solver.stable_dt())
    reference = solver.fields()["pressure"]
    restored = SphericalCharge1D(CHARGE_MASS, cell_size=1e-3, outer_radius=0.1)
    restored.set_state(saved)
    for _ in range(10):
        restored.advance(restored.stable_dt())
    assert np.array_equal(restored.fields()["pressure"], reference)
    assert restored.time == solver.time
    assert restored.fields()["material"][0] == 0 and restored.kinds[1] == MIE_GRUNEISEN
    assert restored.kinds[0] == JWL
