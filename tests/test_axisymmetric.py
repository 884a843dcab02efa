"""Axisymmetric (r, z) SPH against exact references: rest state, a spherical acoustic
pulse (exact linear solution), conservation of mass and axial momentum."""
import numpy as np
import pytest

from hybrid_uwx.cases.sph_common import lattice
from hybrid_uwx.eos.core import TAIT, pressure, sound_speed, tait_params
from hybrid_uwx.eos.materials import ambient_state, water_mie_gruneisen
from hybrid_uwx.sph import axisymmetric
from hybrid_uwx.sph.solver import Materials, SPHConfig, SPHSolver
from hybrid_uwx.sph.particles import WALL, ParticleSet, make_particles
from hybrid_uwx.sph.walls import box_wall_ghosts


def _run_to(solver, t_end):
    while solver.time < t_end * (1.0 - 1e-12):
        solver.advance(min(solver.stable_dt(), t_end - solver.time))


@pytest.mark.parametrize("corrected,viscosity_form,h_over_dx",
                         [(False, "monaghan", 1.3), (True, "monaghan", 1.3), (True, "bulk", 1.3),
                          (True, "bulk", 1.0)])
def test_uniform_water_at_rest_stays_at_rest_next_to_the_axis(corrected, viscosity_form,
                                                              h_over_dx):
    """Mie-Gruneisen water at 1e5 Pa in a (r, z) box: axis images, symmetry plane z = 0,
    ghost walls at r = R and z = Z; 1000 steps of the shock-case scheme (AV, delta-SPH,
    variable h, shifting).  Acceptance: p within 0.1 % of ambient, |u| < 1e-6 c."""
    kind, params = water_mie_gruneisen()
    rho0, e0 = ambient_state(kind, params)
    p0 = pressure(kind, params, rho0, e0)
    c0 = sound_speed(kind, params, rho0, e0)
    dx, size, layers = 1e-3, 0.02, 3
    x = lattice([0.0, 0.0], [size, size], dx)
    fluid = make_particles(x, density=rho0, mass=axisymmetric.ring_mass(x, rho0, dx * dx),
                       internal_energy=e0, smoothing_length=h_over_dx * dx)
    gpos, mirror, flip = box_wall_ghosts([0.0, 0.0], [size, size], dx, layers, [(0, 1), (1, 1)])
    ghosts = make_particles(gpos, density=rho0, mass=axisymmetric.ring_mass(gpos, rho0, dx * dx),
                        internal_energy=e0, smoothing_length=h_over_dx * dx, kind=WALL)
    state = ParticleSet.concatenate([fluid, ghosts])
    mats = Materials(kinds=np.array([kind]), params=params[None, :],
                     reference_sound_speed=np.array([c0]), names=["water"],
                     ambient_density=np.array([rho0]), ambient_energy=np.array([e0]))
    hi = size + layers * dx
    cfg = SPHConfig(dim=2, domain_lo=np.zeros(3), domain_hi=np.array([hi, hi, 0.0]),
                    h_over_dx=h_over_dx, alpha=1.0, beta=2.0, delta=0.1, cfl=0.3, shifting=True,
                    mirror_lo=(True, True, False), variable_h=True,
                    coordinates="axisymmetric", corrected_force=corrected,
                    viscosity_form=viscosity_form)
    solver = SPHSolver(state, mats, cfg, np.concatenate([np.zeros((fluid.n, 2)), mirror]),
                       np.concatenate([np.ones((fluid.n, 2)), flip]))
    for _ in range(1000):
        solver.advance(solver.stable_dt())
    fl = solver.particles.kind != WALL
    p = solver.fields()["pressure"][fl]
    first_column = solver.particles.position[fl, 0] < dx
    assert first_column.sum() == 20
    assert np.abs(p / p0 - 1.0).max() < 1e-3
    assert np.abs(solver.particles.velocity[fl]).max() < 1e-6 * c0



def _expanding_two_fluid_rates(light_density):
    """Continuity rates of rings in the linear expanding flow u = (a r, b z): a fluid of
    ``light_density`` below z = 12 dx, water (1000 kg/m^3) above; returns (drho / rho,
    the exact -(2 a + b), positions)."""
    dx, n = 1e-3, 24
    x = lattice([0.0, 0.0], [n * dx, n * dx], dx)
    light = x[:, 1] < 12 * dx
    rho = np.where(light, light_density, 1000.0)
    params = np.stack([tait_params(light_density, 300.0, 1.4),
                       tait_params(1000.0, 1500.0, 7.0)])
    mats = Materials(kinds=np.array([TAIT, TAIT]), params=params,
                     reference_sound_speed=np.array([300.0, 1500.0]), names=["gas", "water"],
                     ambient_density=np.array([light_density, 1000.0]),
                     ambient_energy=np.zeros(2))
    a, b = 3.0, 5.0
    state = make_particles(x, density=rho, mass=axisymmetric.ring_mass(x, rho, dx * dx),
                       velocity=np.stack([a * x[:, 0], b * x[:, 1]], axis=1),
                       smoothing_length=1.3 * dx, material=np.where(light, 0, 1))
    cfg = SPHConfig(dim=2, domain_lo=np.zeros(3), domain_hi=np.array([n * dx, n * dx, 0.0]),
                    h_over_dx=1.3, alpha=1.0, beta=2.0, delta=0.1, shifting=False,
                    mirror_lo=(True, True, False), coordinates="axisymmetric")
    solver = SPHSolver(state, mats, cfg)
    rate = solver._first_stage()["drho"] / solver.particles.density[solver.fluid]
    return rate, -(2.0 * a + b), solver.particles.position[solver.fluid]


def test_continuity_across_a_100_to_1_density_interface():
    """Light rings (10 kg/m^3) under water, interface z = 12 dx, in u = (a r, b z), whose
    exact rate is drho/dt = -rho (2 a + b).  The continuity is the corrected meridian
    divergence on the neighbours' areas A_j plus u_r / r, so the interface must not enter
    and a linear field is differentiated exactly: drho/rho equals that of the same flow in
    one fluid (1000 kg/m^3 throughout) and the exact rate to round-off on every ring, those
    next to the interface, the axis and the truncated outer edges included (a sum weighted
    by the neighbours' masses would be off next to the interface by the density ratio)."""
    rate, exact, pos = _expanding_two_fluid_rates(10.0)
    one_fluid, _, pos1 = _expanding_two_fluid_rates(1000.0)
    assert np.array_equal(pos, pos1)
    assert (np.abs(pos[:, 1] - 0.012) < 0.002).sum() >= 2 * 24
    assert np.abs(rate - one_fluid).max() <= 1e-12 * abs(exact)
    assert np.abs(rate / exact - 1.0).max() < 1e-12


def _viscous_acceleration(dim, axisym):
    """x-acceleration of the centre particle of a 17^dim lattice of Tait water (uniform
    density and pressure) moving with u_x = -eps s + kappa s^2 / 2, s = x - x_centre,
    under the Monaghan term alone (alpha = 1, beta = 0); axisymmetric lattices sit at
    r = 1 m, far from the axis.  Returns (acceleration, c h kappa)."""
    rho0, c0, dx, n = 1000.0, 1500.0, 1e-3, 17
    eps, kappa = 10.0, 2000.0
    params = tait_params(rho0, c0, 7.0)
    mats = Materials(kinds=np.array([TAIT]), params=params[None, :],
                     reference_sound_speed=np.array([c0]), names=["water"],
                     ambient_density=np.array([rho0]), ambient_energy=np.zeros(1))
    lo = np.zeros(dim)
    lo[0] = 1.0 if axisym else 0.0
    x = lattice(list(lo), list(lo + n * dx), dx)
    centre = lo + (n // 2 + 0.5) * dx
    s = x[:, 0] - centre[0]
    v = np.zeros_like(x)
    v[:, 0] = -eps * s + 0.5 * kappa * s * s
    mass = (axisymmetric.ring_mass(x, rho0, dx * dx) if axisym
            else np.full(len(x), rho0 * dx ** dim))
    state = make_particles(x, density=rho0, mass=mass, velocity=v, smoothing_length=1.3 * dx)
    hi = np.zeros(3)
    hi[:dim] = lo + n * dx
    cfg = SPHConfig(dim=dim, domain_lo=np.zeros(3), domain_hi=hi, h_over_dx=1.3, alpha=1.0,
                    beta=0.0, delta=0.0, shifting=False,
                    coordinates="axisymmetric" if axisym else "cartesian")
    solver = SPHSolver(state, mats, cfg)
    pos = solver.particles.position[solver.fluid]
    i = np.argmin(np.linalg.norm(pos - centre, axis=1))
    return solver._first_stage()["dv"][i, 0], c0 * 1.3 * dx * kappa


def test_axisymmetric_artificial_viscosity_is_the_3d_one():
    """The continuum limit of the Monaghan term for a compression u_x(x) is the viscosity
    3/(2(d + 2)) alpha c h (angular mean of n_x^4 = 3/(d(d + 2)), integral of r dW/dr =
    -d): 3/8 alpha c h in a plane, 3/10 in 3D.  Measured on lattices against those
    analytic values (the lattice sums of the Wendland C2 at h = 1.3 dx are within 5 % of
    the integrals), and the (r, z) run, scaled by 4/5, at the 3D value."""
    planar, scale = _viscous_acceleration(2, False)
    cartesian_3d, _ = _viscous_acceleration(3, False)
    rings, _ = _viscous_acceleration(2, True)
    assert planar / (3.0 / 8.0 * scale) == pytest.approx(1.0, abs=0.05)
    assert cartesian_3d / (3.0 / 10.0 * scale) == pytest.approx(1.0, abs=0.05)
    assert rings / (3.0 / 10.0 * scale) == pytest.approx(1.0, abs=0.05)


# spherical acoustic pulse: linear acoustics gives R p'(R, t) = [(R - ct) f(R - ct) +
# (R + ct) f(R + ct)] / 2 for an initial p' = f(R) at rest (d'Alembert for R p')
PULSE_C0 = 50.0
PULSE_RHO0 = 1000.0
PULSE_WIDTH = 0.08
PULSE_AMPLITUDE = 1e-5 * PULSE_RHO0 * PULSE_C0 ** 2


def _pulse(s):
    return PULSE_AMPLITUDE * np.exp(-(s / PULSE_WIDTH) ** 2)


def _exact_pulse(R, t):
    a = R - PULSE_C0 * t
    b = R + PULSE_C0 * t
    return (a * _pulse(a) + b * _pulse(b)) / (2.0 * R)


def _pulse_solver(x, dx, h_over_dx, alpha, edge, **far_field):
    """Tait water rings at ``x`` holding the initial pulse, at rest, in the quarter
    meridian plane [0, edge]^2 (axis images, symmetry plane z = 0)."""
    R = np.hypot(x[:, 0], x[:, 1])
    gamma = 7.0
    params = tait_params(PULSE_RHO0, PULSE_C0, gamma)
    b = PULSE_RHO0 * PULSE_C0 ** 2 / gamma
    rho = PULSE_RHO0 * (1.0 + _pulse(R) / b) ** (1.0 / gamma)
    state = make_particles(x, density=rho, mass=axisymmetric.ring_mass(x, rho, dx * dx),
                       smoothing_length=h_over_dx * dx)
    mats = Materials(kinds=np.array([TAIT]), params=params[None, :],
                     reference_sound_speed=np.array([PULSE_C0]), names=["water"],
                     ambient_density=np.array([PULSE_RHO0]), ambient_energy=np.array([0.0]))
    cfg = SPHConfig(dim=2, domain_lo=np.zeros(3), domain_hi=np.array([edge, edge, 0.0]),
                    h_over_dx=h_over_dx, alpha=alpha, beta=0.0, delta=0.1, cfl=0.25,
                    shifting=False, mirror_lo=(True, True, False),
                    coordinates="axisymmetric", **far_field)
    return SPHSolver(state, mats, cfg)


def _acoustic_pulse_errors(n, t_end=0.4 / PULSE_C0):
    """Spherical pulse centred on the origin in the quarter meridian plane [0, 1]^2 (axis
    images, symmetry plane z = 0); L2 error of p' over 0.15 < R < 0.6 (the reflection off
    the free outer edge has not come back), overall and in 12-degree sectors along the
    axis, at 45 degrees and along the r-axis, relative to the initial peak."""
    dx = 1.0 / n
    solver = _pulse_solver(lattice([0.0, 0.0], [1.0, 1.0], dx), dx, 2.0, 0.0, 1.0)
    _run_to(solver, t_end)
    pos = solver.particles.position
    R = np.hypot(pos[:, 0], pos[:, 1])
    angle = np.degrees(np.arctan2(pos[:, 0], pos[:, 1]))
    error = solver.fields()["pressure"] - _exact_pulse(np.maximum(R, 1e-12), solver.time)
    window = (R > 0.15) & (R < 0.6)
    out = {"all": np.sqrt(np.mean(error[window] ** 2)) / PULSE_AMPLITUDE}
    for name, centre in (("axis", 0.0), ("diagonal", 45.0), ("r-axis", 90.0)):
        sector = window & (np.abs(angle - centre) < 6.0)
        out[name] = np.sqrt(np.mean(error[sector] ** 2)) / PULSE_AMPLITUDE
    return out


def test_spherical_acoustic_pulse_converges_in_every_direction():
    coarse = _acoustic_pulse_errors(80)
    fine = _acoustic_pulse_errors(160)
    orders = {k: np.log2(coarse[k] / fine[k]) for k in coarse}
    print("L2 errors", coarse, fine, "orders", orders)
    # second-order scheme: at least 1.5 overall; every sector converging, the axis included
    assert orders["all"] > 1.5
    assert min(orders.values()) > 1.0
    assert fine["all"] < 0.01


PULSE_RHO0, PULSE_SOUND = 1000.0, 50.0


def axial_pulse_solver(n, amplitude, **config):
    """Tait water (c0 = 50 m/s) on an n x 2n lattice of the full meridian half-plane
    [0, 1] x [-1, 1] (free surface, no walls or symmetry planes), a Gaussian density pulse
    of relative ``amplitude`` centred on the axis at z = 0.2, a uniform axial drift of
    0.5 m/s; ``config`` completes the SPHConfig.  Returns (solver, c0)."""
    dx = 1.0 / n
    x = lattice([0.0, -1.0], [1.0, 1.0], dx)
    rho0, c0 = PULSE_RHO0, PULSE_SOUND
    params = tait_params(rho0, c0, 7.0)
    R = np.hypot(x[:, 0], x[:, 1] - 0.2)
    rho = rho0 * (1.0 + amplitude * np.exp(-(R / 0.15) ** 2))
    state = make_particles(x, velocity=np.tile([0.0, 0.5], (x.shape[0], 1)), density=rho,
                       mass=axisymmetric.ring_mass(x, rho, dx * dx), smoothing_length=1.3 * dx)
    mats = Materials(kinds=np.array([TAIT]), params=params[None, :],
                     reference_sound_speed=np.array([c0]), names=["water"])
    cfg = SPHConfig(dim=2, domain_lo=np.array([0.0, -1.0, 0.0]),
                    domain_hi=np.array([1.0, 1.0, 0.0]), h_over_dx=1.3, shifting=False,
                    coordinates="axisymmetric", **config)
    return SPHSolver(state, mats, cfg), c0


def test_axisymmetric_mass_is_exact_and_axial_momentum_is_conserved():
    """A Tait-water pulse off the centre, on the axis, with a uniform axial drift, in the
    full meridian half-plane (free surface, no walls or symmetry planes): no external
    force, so sum m u_z must stay at its initial value: every pair cancels, those of a
    ring with an axis image included (the image carries its ring's radius |r_j|), so
    the drift is round-off of the total."""
    solver, c0 = axial_pulse_solver(40, 1e-3, alpha=0.1, delta=0.1, cfl=0.25)
    before = solver.diagnostics()
    _run_to(solver, 0.2 / c0)
    after = solver.diagnostics()
    assert after["mass"] == pytest.approx(before["mass"], rel=1e-14)
    drift = abs(after["momentum"][1] - before["momentum"][1])
    print("axial momentum drift", drift, "of", before["momentum"][1])
    assert drift < 1e-13 * abs(before["momentum"][1])


RETURN_BINS = np.arange(0.3, 0.6001, 0.05)


def _pulse_profile_at_return(edge, sponge_width, sponge_strength=10.0):
    """Binned mean p'(R) over 0.3 < R < 0.6 at c t = 1, when the pulse (centred on R = 1)
    is inside the layer and what the layer's inner part (R ~ 0.7) sent back at c t ~ 0.7
    is at R ~ 0.4; the water is the quarter disc R < ``edge``."""
    n = 50
    dx = 1.0 / n
    x = lattice([0.0, 0.0], [edge, edge], dx)
    x = x[np.hypot(x[:, 0], x[:, 1]) < edge]
    solver = _pulse_solver(x, dx, 1.3, 0.1, edge, sponge_width=sponge_width,
                           sponge_radius=edge if sponge_width else 0.0,
                           sponge_strength=sponge_strength)
    _run_to(solver, 1.0 / PULSE_C0)
    pos = solver.particles.position
    R = np.hypot(pos[:, 0], pos[:, 1])
    p = solver.fields()["pressure"]
    which = np.digitize(R, RETURN_BINS) - 1
    inside = (which >= 0) & (which < RETURN_BINS.size - 1)
    return np.bincount(which[inside], p[inside]) / np.bincount(which[inside])


def test_axisymmetric_sponge_absorbs_a_spherical_pulse():
    """The far-field sponge in (r, z): a spherical pulse enters a layer of width 0.5 on
    the circle R = 1.2.  The run is compared with the same run in water of radius 1.5 (whose
    edge is not reached): the difference is what came back.  A returning spherical wave
    grows as 1/R on its way in, so it is scaled by R/0.7 to the layer's inner edge and
    compared there with the incident peak (exact linear solution: 2.45e-2 of the initial
    peak).  Control: a free edge at R = 0.75 sends the pulse back whole into the band."""
    incident = _exact_pulse(0.7, np.linspace(0.5, 0.9, 2001) / PULSE_C0).max()
    centres = 0.5 * (RETURN_BINS[1:] + RETURN_BINS[:-1])
    free = _pulse_profile_at_return(1.5, 0.0)

    def returned(profile):
        return np.abs((profile - free) * centres / 0.7).max() / incident

    absorbed = returned(_pulse_profile_at_return(1.2, 0.5))
    reflected = returned(_pulse_profile_at_return(0.75, 0.0))
    print("returned / incident: with sponge", absorbed, "free edge", reflected)
    # bins of 0.05 average the returned pulse (half-width 0.08) down to about half its peak
    assert reflected > 0.25
    assert absorbed < 0.02
