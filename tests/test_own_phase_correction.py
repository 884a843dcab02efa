"""The water's renormalisation over its own phase at a gas interface
(``SPHConfig.own_phase_correction``, ``operators.own_phase_corrections``).

Reference: the linear expanding flow u = (a x, b y) has drho/dt = -rho (a + b) everywhere.
Gas (10 kg/m^3, 300 m/s) below y = 12 dx, water (1000 kg/m^3, 1500 m/s) above, in plane
2D with symmetry planes on x = 0 and y = 0.  In a two-phase run the water's continuity
gives the gas neighbours the weight 2 Z_g/(Z_g + Z_w) = 0.004 (``pair_terms.
interface_weight``), so next to the gas it sums over about half a kernel of water: with L
over all neighbours its rate there is about half the exact one; with L over the water
alone it is exact up to that 0.4 % weight.  Away from the interface both agree."""
import numpy as np

from hybrid_uwx.cases.sph_common import lattice
from hybrid_uwx.eos.core import TAIT, tait_params
from hybrid_uwx.sph.particles import make_particles
from hybrid_uwx.sph.solver import Materials, SPHConfig, SPHSolver

DX, N = 1e-3, 24
A, B = 3.0, 5.0
GAS, WATER = 0, 1


def rates(own_phase):
    x = lattice([0.0, 0.0], [N * DX, N * DX], DX)
    gas = x[:, 1] < 12 * DX
    rho = np.where(gas, 10.0, 1000.0)
    params = np.stack([tait_params(10.0, 300.0, 1.4), tait_params(1000.0, 1500.0, 7.0)])
    mats = Materials(kinds=np.array([TAIT, TAIT]), params=params,
                     reference_sound_speed=np.array([300.0, 1500.0]), names=["gas", "water"],
                     ambient_density=np.array([10.0, 1000.0]), ambient_energy=np.zeros(2))
    state = make_particles(x, density=rho, mass=rho * DX * DX,
                           velocity=np.stack([A * x[:, 0], B * x[:, 1]], axis=1),
                           smoothing_length=2.0 * DX, material=np.where(gas, GAS, WATER))
    cfg = SPHConfig(dim=2, domain_lo=np.zeros(3), domain_hi=np.array([N * DX, N * DX, 0.0]),
                    h_over_dx=2.0, alpha=0.0, beta=0.0, delta=0.0, shifting=False,
                    mirror_lo=(True, True, False), gradient_material=GAS,
                    own_phase_correction=own_phase)
    solver = SPHSolver(state, mats, cfg)
    s = solver.particles
    rate = solver._first_stage()["drho"] / s.density[solver.fluid]
    return rate, s.position[solver.fluid], s.material[solver.fluid]


def test_water_next_to_gas_expands_at_the_exact_rate_with_its_own_phase_renormalisation():
    exact = -(A + B)
    own, x, material = rates(True)
    every, _, _ = rates(False)
    y = x[:, 1]
    # water rows within a kernel support (4 dx) of the interface, and away from the open
    # outer edges (a free surface: its truncated kernel is not the interface's)
    water = material == WATER
    edge = (x[:, 0] < (N - 5) * DX) & (y < (N - 5) * DX)
    interface = water & edge & (y < 16 * DX)
    inner = water & edge & (y >= 16 * DX)
    assert interface.sum() >= 4 * 18
    assert np.abs(own[interface] / exact - 1.0).max() < 0.01
    assert np.abs(every[interface] / exact - 1.0).max() > 0.3
    np.testing.assert_allclose(own[inner], every[inner], rtol=1e-12)
    np.testing.assert_allclose(own[inner] / exact, 1.0, rtol=1e-10)
