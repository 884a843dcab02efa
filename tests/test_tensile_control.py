"""Tensile-instability control (``SPHConfig.tensile_control``, ``sph.equations``): water in
tension takes the difference form of the pressure force.

Reference: a uniform pressure exerts no force, whatever its sign and however the
particles lie.  A periodic box of Tait water at rest on a jittered lattice, at its
reference density, with the background pressure set 2.5 bar above it (the pair sums then
see a uniform tension of 0.1 rho0 c0^2): under the control every particle's acceleration is
0 and the box stays at rest; with the sum form the jitter gives accelerations of order
|p| / (rho h), and the tension pulls neighbours together until particles sit at a few
percent of the spacing from each other (the tensile instability, Swegle et al. 1995)."""
import dataclasses

import numpy as np
import pytest
from scipy.spatial import cKDTree

from hybrid_uwx.cases.sph_common import lattice, tait_water
from hybrid_uwx.io.case import load_case
from hybrid_uwx.sph.axisymmetric import ring_mass
from hybrid_uwx.sph.particles import make_particles
from hybrid_uwx.sph.solver import SPHConfig, SPHSolver

CELLS, DX = 24, 0.01
TENSION = 2.5e5  # Pa below the background: 0.1 rho0 c0^2 at c0 = 50 m/s


def box(tensile_control):
    solver, _ = load_case("periodic-box", [f"cells={CELLS}", f"dx={DX}", "velocity=0.0",
                                           "jitter=0.2", "shifting=false", "c0=50.0"]).build()
    solver.config = dataclasses.replace(solver.config, background_pressure=TENSION,
                                        tensile_control=tensile_control)
    return solver


def acceleration(solver):
    s = solver.particles
    rates = solver._evaluate(s.position.copy(), s.velocity.copy(), s.density.copy(),
                             s.internal_energy.copy(), s.smoothing_length.copy())
    return rates["dv"]


def nearest_distance(solver):
    x = solver.particles.position
    d, _ = cKDTree(x, boxsize=CELLS * DX).query(x, k=2)
    return d[:, 1]


@pytest.mark.parametrize("tensile_control", [True, False])
def test_a_uniform_tension_exerts_no_force_under_the_control(tensile_control):
    solver = box(tensile_control)
    a = np.abs(acceleration(solver)).max()
    scale = TENSION / (1000.0 * solver.particles.smoothing_length[0])
    if tensile_control:
        assert a == 0.0
    else:
        assert a > 0.1 * scale   # the sum form on the jittered lattice


@pytest.mark.parametrize("tensile_control", [True, False])
def test_a_box_in_tension_clumps_only_without_the_control(tensile_control):
    solver = box(tensile_control)
    start = nearest_distance(solver)
    for _ in range(400):
        solver.advance(solver.stable_dt())
    end = nearest_distance(solver)
    if tensile_control:
        assert np.abs(solver.particles.velocity).max() == 0.0
        np.testing.assert_array_equal(end, start)
    else:
        assert end.min() < 0.1 * DX < 0.5 * start.min()


@pytest.mark.parametrize("pressure_force", ["standard", "corrected"])
def test_rings_in_a_uniform_tension_feel_no_force_under_the_control(pressure_force):
    """(r, z): Tait water rings at rest on a jittered lattice from the axis out, periodic in
    z, in a uniform tension of 1 bar.  The control's difference form is the meridian
    gradient over the neighbours' areas with no hoop force, so every ring's acceleration is
    0, next to the axis too; the sum form (ring or corrected) leaves forces there."""
    dx, n = 1e-3, 16
    rng = np.random.default_rng(3)
    x = lattice([0.0, 0.0], [n * dx, n * dx], dx)
    x = np.abs(x + rng.uniform(-0.2, 0.2, x.shape) * dx)
    mats = tait_water({"rho0": 1000.0, "c0": 50.0, "tait_gamma": 7.0})
    mass = ring_mass(x, np.full(len(x), 1000.0), dx * dx)
    out = {}
    for control in (True, False):
        state = make_particles(x, density=1000.0, mass=mass, smoothing_length=2.0 * dx)
        cfg = SPHConfig(dim=2, domain_lo=np.zeros(3), domain_hi=np.array([n * dx, n * dx, 0.0]),
                        h_over_dx=2.0, alpha=0.1, beta=0.0, delta=0.1, shifting=False,
                        mirror_lo=(True, False, False), periodic=(False, True, False),
                        coordinates="axisymmetric", background_pressure=1e5,
                        corrected_force=pressure_force == "corrected",
                        tensile_control=control)
        solver = SPHSolver(state, mats, cfg)
        r = solver.particles.position[solver.fluid, 0]
        inner = r < (n - 4) * dx      # the open outer edge is a free surface
        out[control] = np.abs(solver._first_stage()["dv"][inner]).max()
    scale = 1e5 / (1000.0 * 2.0 * dx)
    assert out[True] < 1e-12 * scale
    assert out[False] > 1e-3 * scale
