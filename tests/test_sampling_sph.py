"""Sampling SPH states at arbitrary points (``SPHSolver.sample`` / ``owns``).

The independent references are the fields themselves: a linear field (density, internal
energy, velocity, and through a Tait EOS with exponent 1 the pressure) must be sampled
exactly in the interior of 2D, 3D and axisymmetric particle sets, jittered so that no
lattice symmetry helps (the fit is first-order consistent); a uniform state must be sampled
exactly up to the edge of the particles (the Shepard fallback and the clipping keep it);
and the axisymmetric velocity must come back rotated into x, y, z.
"""
import numpy as np
import pytest

from hybrid_uwx.cases.sph_common import lattice
from hybrid_uwx.eos.core import TAIT, tait_params
from hybrid_uwx.sph import axisymmetric
from hybrid_uwx.sph.particles import make_particles
from hybrid_uwx.sph.solver import Materials, SPHConfig, SPHSolver

RHO0, C0 = 1000.0, 50.0
GRAD_RHO = np.array([2.0, -1.5, 0.7])     # kg/m^3 per m
GRAD_E = np.array([30.0, 10.0, -20.0])    # J/kg per m
GRAD_U = np.array([[0.5, -0.2, 0.1], [0.3, 0.4, -0.6], [-0.1, 0.2, 0.25]])  # 1/s


def _solver(dim, axisymmetric_run=False, uniform=False, jitter=0.15, seed=1):
    dx = 0.05
    size = [1.0] * dim
    x = lattice([0.0] * dim, size, dx)
    rng = np.random.default_rng(seed)
    x = x + rng.uniform(-jitter, jitter, x.shape) * dx
    x = np.clip(x, 1e-4, None)
    lin = np.zeros((x.shape[0], 3))
    lin[:, :dim] = x
    rho = RHO0 + (0.0 if uniform else lin @ GRAD_RHO)
    e = 1.0e3 + (0.0 if uniform else lin @ GRAD_E)
    v = np.tile([0.3, -0.2, 0.1][:dim], (x.shape[0], 1)) + (
        0.0 if uniform else (lin @ GRAD_U.T)[:, :dim])
    if axisymmetric_run:
        mass = axisymmetric.ring_mass(x, rho, dx * dx)
    else:
        mass = rho * dx ** dim
    particles = make_particles(x, velocity=v, density=rho, mass=mass, internal_energy=e,
                               smoothing_length=1.3 * dx)
    # Tait with exponent 1: p = B (rho/rho0 - 1) + p_ref, linear in the density
    params = tait_params(RHO0, C0, 1.0, 1.0e5)
    mats = Materials(kinds=np.array([TAIT]), params=params[None, :],
                     reference_sound_speed=np.array([C0]), names=["water"])
    hi = np.array(size + [0.0] * (3 - dim))
    cfg = SPHConfig(dim=dim, domain_lo=np.zeros(3), domain_hi=hi, h_over_dx=1.3,
                    coordinates="axisymmetric" if axisymmetric_run else "cartesian")
    return SPHSolver(particles, mats, cfg), params


def _interior_points(dim, n, rng, axisymmetric_run=False):
    """Points at least two supports from every edge, as 3D points; in (r, z) rotated out
    of the meridian plane by a random angle about the y axis."""
    q = rng.uniform(0.3, 0.7, (n, dim))
    pts = np.zeros((n, 3))
    if axisymmetric_run:
        angle = rng.uniform(0.0, 2.0 * np.pi, n)
        pts[:, 0] = q[:, 0] * np.cos(angle)
        pts[:, 2] = q[:, 0] * np.sin(angle)
        pts[:, 1] = q[:, 1]
    else:
        pts[:, :dim] = q
    return pts, q


@pytest.mark.parametrize("dim,axisym", [(2, False), (3, False), (2, True)])
def test_a_linear_field_is_sampled_exactly_in_the_interior(dim, axisym):
    solver, params = _solver(dim, axisym)
    rng = np.random.default_rng(7)
    pts, q = _interior_points(dim, 40, rng, axisym)
    got = solver.sample(pts, ("density", "internal_energy", "pressure", "velocity",
                              "sound_speed", "material"))
    lin = np.zeros((q.shape[0], 3))
    lin[:, :dim] = q
    rho = RHO0 + lin @ GRAD_RHO
    np.testing.assert_allclose(got["density"], rho, rtol=1e-12)
    np.testing.assert_allclose(got["internal_energy"], 1.0e3 + lin @ GRAD_E, rtol=1e-12)
    b = RHO0 * C0 ** 2  # Tait B = rho0 c0^2 / gamma with gamma = 1
    np.testing.assert_allclose(got["pressure"], b * (rho / RHO0 - 1.0) + 1.0e5, rtol=1e-12)
    own = np.tile([0.3, -0.2, 0.1][:dim], (q.shape[0], 1)) + (lin @ GRAD_U.T)[:, :dim]
    if axisym:
        r = q[:, 0]
        expected = np.stack([own[:, 0] * pts[:, 0] / r, own[:, 1], own[:, 0] * pts[:, 2] / r],
                            axis=1)
    else:
        expected = np.zeros((q.shape[0], 3))
        expected[:, :dim] = own
    np.testing.assert_allclose(got["velocity"], expected, rtol=0.0, atol=1e-12)
    # Tait with exponent 1: c^2 = dp/drho = B / rho0 = c0^2 everywhere
    assert np.all(np.abs(got["sound_speed"] - C0) < 1e-9 * C0)
    assert np.all(got["material"] == 0)


@pytest.mark.parametrize("dim,axisym", [(2, False), (3, False), (2, True)])
def test_a_uniform_state_is_sampled_exactly_up_to_the_edges(dim, axisym):
    solver, _ = _solver(dim, axisym, uniform=True)
    rng = np.random.default_rng(3)
    pts = np.zeros((60, 3))
    # points from the middle to just inside the particles' outer edge along every axis
    pts[:, :dim] = rng.uniform(0.0, 1.0, (60, dim))
    pts[:5, :dim] = 0.999
    pts[5:10, :dim] = 0.001
    got = solver.sample(pts, ("density", "internal_energy", "pressure", "velocity"))
    assert np.all(got["density"] == RHO0)
    assert np.all(got["internal_energy"] == 1.0e3)
    assert np.all(got["pressure"] == got["pressure"][0])
    v = np.array([0.3, -0.2, 0.1])
    if not axisym:
        np.testing.assert_array_equal(got["velocity"][:, :dim],
                                      np.broadcast_to(v[:dim], (60, dim)))
    inner = np.all((pts[:, :dim] > 0.1) & (pts[:, :dim] < 0.9), axis=1)
    assert solver.owns(pts[inner]).all()


def test_owns_is_false_beyond_the_particles_and_sampling_there_is_nan():
    solver, _ = _solver(2)
    pts = np.array([[0.5, 0.5, 0.0], [1.5, 0.5, 0.0], [0.5, -0.4, 0.0]])
    assert solver.owns(pts).tolist() == [True, False, False]
    got = solver.sample(pts, ("pressure", "material"))
    assert np.isfinite(got["pressure"][0]) and np.isnan(got["pressure"][1:]).all()
    assert got["material"].tolist()[1:] == [-1, -1]


def test_sampling_an_unknown_quantity_is_refused():
    solver, _ = _solver(2)
    with pytest.raises(ValueError, match="temperature"):
        solver.sample(np.zeros((1, 3)), ("temperature",))
