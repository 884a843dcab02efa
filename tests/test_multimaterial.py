"""Multi-material SPH: no density diffusion across a material interface, exact charge mass,
volume and energy, and a non-reflecting sponge layer."""
import numpy as np
import pytest

from hybrid_uwx.eos.core import MIE_GRUNEISEN, pressure, sound_speed
from hybrid_uwx.eos.materials import (ambient_state, tnt_detonation_state, tnt_jwl,
                                      water_mie_gruneisen)
from hybrid_uwx.reference.empirical import TNT_DENSITY, charge_radius
from hybrid_uwx.sph.charge import lattice_volume_ratio, octant_lattice, place_charge
from hybrid_uwx.sph.far_field import sponge_coefficient
from hybrid_uwx.sph.solver import Materials, SPHConfig, SPHSolver
from hybrid_uwx.sph.particles import make_particles


def two_water_materials(density_ratio):
    """Two Mie-Gruneisen 'waters' whose reference densities differ by ``density_ratio``:
    at the same pressure 1e5 Pa they sit at rest with a density jump at the interface."""
    kind, light = water_mie_gruneisen()
    heavy = light.copy()
    heavy[0] *= density_ratio
    states = [ambient_state(kind, light), ambient_state(kind, heavy)]
    return Materials(kinds=np.array([kind, kind]), params=np.stack([light, heavy]),
                     reference_sound_speed=np.array([light[1], heavy[1]]),
                     names=["light", "heavy"],
                     ambient_density=np.array([s[0] for s in states]),
                     ambient_energy=np.array([s[1] for s in states])), states


def test_delta_sph_does_not_diffuse_density_across_a_material_interface():
    """A periodic 2D box, half of each material, at rest and in pressure equilibrium with a
    1.63 density jump: the exact solution is rest.  Any cross-material delta-SPH flux
    would change the densities at the interface by O(delta h c dt (jump)/dx^2) per step,
    i.e. ~1e-2 relative after 20 steps; same-material diffusion leaves them at round-off."""
    mats, states = two_water_materials(1.63)
    dx = 0.01
    n = 24
    axis = (np.arange(n) + 0.5) * dx
    x = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1).reshape(-1, 2)
    material = (x[:, 0] > 0.5 * n * dx).astype(np.int64)
    rho = np.array([states[k][0] for k in material])
    e = np.array([states[k][1] for k in material])
    state = make_particles(x, density=rho, mass=rho * dx ** 2, internal_energy=e,
                       smoothing_length=1.3 * dx, material=material)
    cfg = SPHConfig(dim=2, domain_lo=np.zeros(3), domain_hi=np.array([n * dx, n * dx, 0.0]),
                    h_over_dx=1.3, alpha=1.0, beta=2.0, delta=0.1, shifting=False,
                    periodic=(True, True, False))
    solver = SPHSolver(state, mats, cfg)
    rho0 = {i: r for i, r in zip(range(solver.particles.n), solver.particles.density)}
    initial = solver.particles.density.copy()
    for _ in range(20):
        solver.advance(solver.stable_dt())
    change = np.abs(solver.particles.density - initial) / initial
    assert change.max() < 1e-10
    assert np.abs(solver.particles.velocity).max() < 1e-8
    assert rho0  # the state really had particles of both materials
    assert set(np.unique(solver.particles.material)) == {0, 1}


@pytest.mark.parametrize("dx, octant", [(0.005, True), (0.003, True), (0.004, False)])
def test_charge_has_the_exact_mass_volume_and_detonation_energy(dx, octant):
    """Lattice cut to the sphere, masses rescaled: sum m = W (share), sum m/rho =
    (4/3) pi r0^3 (share) and sum m e = W e0 (share), exact to round-off, whatever the
    lattice's own volume error."""
    charge_mass = 0.04
    r0 = charge_radius(charge_mass, TNT_DENSITY)
    fraction = 0.125 if octant else 1.0
    x = octant_lattice(0.05, dx, octant)
    inside, m = place_charge(x, r0, charge_mass, TNT_DENSITY, fraction)
    rho, e0 = tnt_detonation_state(tnt_jwl()[1])
    count = inside.sum()
    assert count * m == pytest.approx(fraction * charge_mass, rel=1e-14)
    assert count * m / rho == pytest.approx(fraction * 4.0 / 3.0 * np.pi * r0 ** 3, rel=1e-13)
    assert count * m * e0 == pytest.approx(fraction * charge_mass * 7.0e9 / 1630.0, rel=1e-13)
    # the rescaling corrects a real error of the cut lattice (a few per cent at these dx)
    assert abs(lattice_volume_ratio(count, dx, r0, fraction) - 1.0) < 0.25
    # no particle on a symmetry plane, and the full lattice is the mirrored octant
    assert np.abs(x).min() == pytest.approx(0.5 * dx)


def plane_pulse_run(sponge_width, t_end):
    """1D Mie-Gruneisen water tube [0, 1] m, a right-going Gaussian pulse (u = p'/(rho c))
    centred at 0.4 m; symmetry plane at x = 0; the right end free, with or without a
    sponge.  Returns (times, pressure at the gauge x = 0.75 m, incident arrival time)."""
    kind, params = water_mie_gruneisen()
    rho0, e0 = ambient_state(kind, params)
    c0 = sound_speed(kind, params, rho0, e0)
    dx = 0.002
    x = ((np.arange(500) + 0.5) * dx)[:, None]
    amplitude = 1.0e6  # Pa
    p_prime = amplitude * np.exp(-((x[:, 0] - 0.4) / 0.03) ** 2)
    rho = rho0 + p_prime / c0 ** 2
    u = p_prime / (rho0 * c0)
    mats = Materials(kinds=np.array([kind]), params=params[None, :],
                     reference_sound_speed=np.array([c0]), names=["water"],
                     ambient_density=np.array([rho0]), ambient_energy=np.array([e0]))
    e = e0 + np.zeros_like(rho)
    # isentropic energy to first order: de = p/rho^2 drho
    e += 1.0e5 / rho0 ** 2 * (rho - rho0)
    state = make_particles(x, velocity=u[:, None], density=rho, mass=rho0 * dx,
                       internal_energy=e, smoothing_length=1.3 * dx)
    state.mass[:] = rho * dx
    cfg = SPHConfig(dim=1, domain_lo=np.zeros(3), domain_hi=np.array([1.0, 0, 0]),
                    h_over_dx=1.3, alpha=0.1, beta=0.0, delta=0.1, shifting=False,
                    mirror_lo=(True, False, False), sponge_width=sponge_width,
                    sponge_strength=10.0)
    solver = SPHSolver(state, mats, cfg)
    times, record = [0.0], [solver.sample(np.array([[0.75, 0.0, 0.0]]))["pressure"][0]]
    while solver.time < t_end:
        solver.advance(solver.stable_dt())
        times.append(solver.time)
        record.append(solver.sample(np.array([[0.75, 0.0, 0.0]]))["pressure"][0])
    return np.array(times), np.array(record) - 1.0e5, (0.75 - 0.4) / c0, amplitude, c0


def test_sponge_layer_reflects_under_five_percent_of_the_incident_pulse():
    """The incident pulse passes the gauge at 0.75 m at ~236 us; its echo from the end of
    the tube (1 m) would be back at ~575 us.  With a 0.15 m sponge the largest pressure
    in the echo window is < 5 % of the incident peak; with a bare free end (the control)
    the echo is a rarefaction of nearly the incident amplitude."""
    t_end = 800e-6
    t, p, arrival, amplitude, c0 = plane_pulse_run(0.15, t_end)
    incident = p[t < arrival + 0.1 / c0].max()
    echo_window = t > arrival + 0.15 / c0
    reflected = np.abs(p[echo_window]).max()
    assert incident > 0.8 * amplitude
    assert reflected < 0.05 * incident
    t, p, arrival, amplitude, c0 = plane_pulse_run(0.0, t_end)
    echo_window = t > arrival + 0.15 / c0
    assert np.abs(p[echo_window]).max() > 0.5 * incident


def test_sponge_coefficient_ramps_quadratically_to_its_maximum():
    width, rate = 0.04, 1.0e5
    d = np.array([0.05, 0.04, 0.02, 0.0, -0.01])
    np.testing.assert_allclose(sponge_coefficient(d, width, rate),
                               [0.0, 0.0, 0.25 * rate, rate, rate])
