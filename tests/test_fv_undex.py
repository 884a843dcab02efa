"""UNDEX far field: axisymmetric and 3D runs against the 1D spherical run at the same spacing.

Measured (validation/fv_far_field/RESULTS.md: the remapped 1D TNT reference at 5 r0, cell-mean
initial state, the 1D run at the multi-D time step), peak / arrival difference to 1D at 7 r0:
axisym axis +0.5/-0.5 % (4 mm), +0.3/-0.2 % (2 mm), +0.2/-0.1 % (1 mm); axisym diagonal
+7.2/+0.8 %, +3.8/+0.3 %, +2.1/+0.1 %, +1.0/+0.0 % (0.5 mm); octant3d axis +0.6/-0.5 %
(4 mm), +0.3/-0.2 % (2 mm), diagonal +9.9/+1.1 %, +5.5/+0.3 %.
The diagonal excess is the 1D peak's convergence seen through the diagonal's finer effective
spacing dx / sqrt(ndim) (validation/fv_far_field/DIAGNOSIS.md); it falls with dx, and the
criterion of 2 % holds at 0.5 mm (axisymmetric) and 0.4 mm (octant), in
validation/fv_far_field/ (README.md there).
"""
import numpy as np
import pytest

from hybrid_uwx.fv.undex import (CHARGE_RADIUS, TabulatedProfile, analytic_pulse,
                                 cell_average_state, make_undex_far_field,
                                 profile_from_spherical1d)

DURATION = 50e-6  # s after the remap: the shock passes 9 r0 and its peak
NDIM = {"spherical1d": 1, "axisym": 2, "octant3d": 3}


@pytest.fixture(scope="module")
def remapped():
    """The 1D Lagrangian TNT reference remapped when its shock is at 5 r0."""
    return profile_from_spherical1d(5 * CHARGE_RADIUS)


def _metrics(remapped, geometry, dx, time_step_of=None):
    """Gauge metrics of one run; ``time_step_of`` a geometry whose unsplit CFL step
    (cfl / ndim) the run takes, so that a 1D run compares at the multi-D time step."""
    profile, t_start = remapped
    cfl = 0.5 / NDIM[time_step_of] if time_step_of else 0.5
    ff = make_undex_far_field(geometry, None, dx, initial_profile=profile, t_start=t_start,
                              cfl=cfl)
    ff.run(t_start + DURATION)
    assert ff.solver.health() is None
    return ff.gauge_metrics()


def test_centre_sampled_initial_state_is_the_radial_profile_in_every_geometry():
    profile = analytic_pulse(5 * CHARGE_RADIUS)
    for geometry in ("spherical1d", "axisym", "octant3d"):
        ff = make_undex_far_field(geometry, 5 * CHARGE_RADIUS, 0.01, profile, subdivisions=0)
        f = ff.solver.fields()
        r = np.linalg.norm(f["position"], axis=1)
        rho, u_r, p = profile(r)
        assert np.allclose(f["pressure"], p, rtol=1e-12)
        radial = np.sum(f["velocity"] * f["position"], axis=1) / np.maximum(r, 1e-300)
        assert np.allclose(radial, u_r, rtol=1e-12, atol=1e-12)


FRONT_RADIUS = 0.0937  # m, off the 1 cm grid's faces
INSIDE, OUTSIDE = (1010.0, 5.0, 3.0e7), (1000.0, 0.0, 1.0e5)  # (rho, u_r, p)


def _step_profile(r):
    inside = np.asarray(r, dtype=float) < FRONT_RADIUS
    return tuple(np.where(inside, a, b) for a, b in zip(INSIDE, OUTSIDE))


# the same jump as a table (the compiled path of cell_average_state): linear over 1e-12 m
_STEP_TABLE = TabulatedProfile(
    *(np.array(v, dtype=float) for v in zip(
        (0.0,) + INSIDE, (FRONT_RADIUS,) + INSIDE, (FRONT_RADIUS + 1e-12,) + OUTSIDE,
        (1.0,) + OUTSIDE)))


@pytest.mark.parametrize("profile", [_step_profile, _STEP_TABLE], ids=["callable", "table"])
@pytest.mark.parametrize("geometry,domain_volume,ball_fraction",
                         [("spherical1d", 4.0 / 3.0 * np.pi, 1.0),
                          ("axisym", np.pi, 0.5), ("octant3d", 1.0, 0.125)])
def test_cell_means_hold_the_mass_and_energy_of_a_sharp_spherical_front(
        geometry, domain_volume, ball_fraction, profile):
    """A jump at R_s: the grid's mass and energy are rho_out V + (rho_in - rho_out) V_ball
    (exact volumes), to the midpoint rule's bound: the sub-cells the front crosses,
    |error| <= jump * A_front * sqrt(ndim) dx / m."""
    from hybrid_uwx.eos.materials import water_mie_gruneisen
    from hybrid_uwx.fv.eos_bridge import specific_energy
    kind, params = water_mie_gruneisen()
    length, dx, m = 0.2, 0.01, 16
    ff = make_undex_far_field(geometry, None, dx, initial_profile=profile,
                              outer_radius=length, subdivisions=m)
    ndim = ff.solver.ndim
    volume = domain_volume * length ** 3
    ball = ball_fraction * 4.0 / 3.0 * np.pi * FRONT_RADIUS ** 3
    area = ball_fraction * 4.0 * np.pi * FRONT_RADIUS ** 2
    energy = [rho * specific_energy(kind, params, rho, p) + 0.5 * rho * u * u
              for rho, u, p in (INSIDE, OUTSIDE)]
    got = ff.solver.diagnostics()
    for name, (inner, outer) in (("mass", (INSIDE[0], OUTSIDE[0])), ("energy", energy)):
        exact = outer * volume + (inner - outer) * ball
        bound = abs(inner - outer) * area * np.sqrt(ndim) * dx / m
        assert abs(got[name] - exact) <= bound, (name, got[name] - exact, bound)


@pytest.mark.parametrize("geometry,cells", [("spherical", 1), ("axisymmetric", 2),
                                            ("planar", 3)])
def test_tabulated_profile_means_are_the_general_means_to_round_off(geometry, cells):
    """The compiled cell means of a TabulatedProfile (numba, per-cell sums) against the
    vectorised numpy means of the same profile as a plain callable, on a decaying profile
    with a sharp front and a table that ends inside the grid (held values beyond it)."""
    from hybrid_uwx.eos.materials import water_mie_gruneisen
    from hybrid_uwx.fv.mesh import StructuredMesh, uniform_edges
    kind, params = water_mie_gruneisen()
    r = np.linspace(0.004, 0.11, 700)
    dp = 2.0e8 * (r < 0.09) * np.exp(-(0.09 - r) / 0.04)
    table = TabulatedProfile(r, 1000.0 + dp / 1500.0 ** 2, dp / 1.5e6, 1.0e5 + dp)
    n = {1: 120, 2: 40, 3: 14}[cells]
    mesh = StructuredMesh(geometry, [uniform_edges(0.0, 0.12, n)] * cells)
    fast = cell_average_state(mesh, table, kind, params)
    plain = cell_average_state(mesh, lambda q: table(q), kind, params)
    for a, b in zip(fast, plain):
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b))


@pytest.mark.slow
@pytest.mark.parametrize("geometry,dx", [("axisym", 0.002), ("axisym", 0.001),
                                         ("octant3d", 0.004)])
def test_axis_gauges_match_spherical_1d_within_2_percent_peak_1_percent_arrival(
        remapped, geometry, dx):
    ref = _metrics(remapped, "spherical1d", dx, time_step_of=geometry)
    multi = _metrics(remapped, geometry, dx)
    for ratio in ("7r0", "9r0"):
        p1, t1 = ref[f"{ratio}_radius"]
        p, t = multi[f"{ratio}_axis"]
        print(geometry, dx, ratio, p / p1 - 1, t / t1 - 1)
        assert abs(p / p1 - 1) < 0.02 and abs(t / t1 - 1) < 0.01


@pytest.mark.slow
def test_diagonal_gauge_mismatch_falls_at_first_order_with_spacing(remapped):
    """The diagonal excess is the 1D peak's own convergence seen through the diagonal's finer
    effective spacing, dx / sqrt(ndim) (validation/fv_far_field/DIAGNOSIS.md), so it falls
    with dx: halving dx must cut it by 0.6 or more, an observed order of at least 0.74
    (axisymmetric, 7 r0: 7.2 % -> 3.8 % from 4 to 2 mm, order 0.92; on the 3D octant's
    diagonal it slows to about 0.63 between 1 and 0.5 mm)."""
    errors = []
    for dx in (0.004, 0.002):
        ref = _metrics(remapped, "spherical1d", dx, time_step_of="axisym")
        multi = _metrics(remapped, "axisym", dx)
        errors.append(max(abs(multi[f"{r}_diagonal"][0] / ref[f"{r}_radius"][0] - 1)
                          for r in ("7r0", "9r0")))
    print("diagonal peak mismatch", errors)
    assert errors[1] < 0.6 * errors[0]
