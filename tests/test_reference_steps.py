"""The 1D reference takes the same steps whichever way it is run: stepped by hand with
``SphericalCharge1D.stable_dt``/``advance``, by ``run_reference`` (the time loop in
memory) and through the driver (the ``undex-1d`` case in a run folder), the records are
the same bit for bit."""
import numpy as np

from hybrid_uwx.driver import run
from hybrid_uwx.io.case import load_case
from hybrid_uwx.io.gauges import read_gauges
from hybrid_uwx.reference.empirical import charge_radius
from hybrid_uwx.reference.spherical1d import SphericalCharge1D, run_reference

DX = 4e-4
T_END = 3e-5


def test_stepping_the_solver_reproduces_run_reference_bit_for_bit():
    radii = np.array([7.0, 9.0]) * charge_radius(0.04)
    times, pressures, final = run_reference(0.04, dx=DX, t_end=T_END, gauge_radii=radii,
                                            return_solver=True)
    solver = SphericalCharge1D(0.04, cell_size=DX)
    stepped_t, stepped_p = [0.0], [solver.probe_radii(radii)]
    while solver.time < T_END * (1 - 1e-12):
        solver.advance(min(solver.stable_dt(), T_END - solver.time))
        stepped_t.append(solver.time)
        stepped_p.append(solver.probe_radii(radii))
    np.testing.assert_array_equal(np.array(stepped_t), times)
    np.testing.assert_array_equal(np.array(stepped_p).T, pressures)
    np.testing.assert_array_equal(solver.radius, final.radius)
    assert solver.next_dt == final.next_dt


def test_undex_1d_case_through_the_driver_matches_run_reference(tmp_path):
    case = load_case("undex-1d", [f"dx={DX}", f"t_end={T_END}"])
    run(case, out=tmp_path / "run", quiet=True)
    times, table = read_gauges(tmp_path / "run" / "gauges.csv")
    r0 = charge_radius(case["charge_mass"])
    ref_t, ref_p = run_reference(case["charge_mass"], dx=DX, t_end=T_END,
                                 gauge_radii=[7.0 * r0, 9.0 * r0],
                                 outer_radius=case["outer_radius"], cfl=case["cfl"])
    np.testing.assert_array_equal(times, ref_t)
    np.testing.assert_array_equal(table["r_7r0_pressure_pa"], ref_p[0])
    np.testing.assert_array_equal(table["r_9r0_pressure_pa"], ref_p[1])


def test_the_carried_step_survives_a_state_round_trip():
    solver = SphericalCharge1D(0.04, cell_size=1e-3, outer_radius=0.1)
    for _ in range(5):
        solver.advance(solver.stable_dt())
    restored = SphericalCharge1D(0.04, cell_size=1e-3, outer_radius=0.1)
    restored.set_state(solver.get_state())
    assert restored.stable_dt() == solver.stable_dt()
