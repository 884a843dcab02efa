"""The corrected pressure force, -(1/rho_i) sum_j (w p_i L_i + p_j L_j) grad W V_j, and the
bulk artificial viscosity q = rho (beta (h D)^2 - alpha c h D), against exact references:
linear acoustics (wave speed c0 on a lattice), the analytic q and p dV work of a uniform
compression, exact conservation of momentum and energy by the semi-discrete sums (drift
falling with the time step)."""
import dataclasses

import numpy as np
import pytest

import hybrid_uwx
from hybrid_uwx.cases import acoustic_pulse
from hybrid_uwx.cases.sph_common import lattice
from hybrid_uwx.eos.core import TAIT, tait_params
from hybrid_uwx.sph.kernels import kernel_and_gradient_factor
from hybrid_uwx.sph.solver import Materials, SPHConfig, SPHSolver
from hybrid_uwx.sph.particles import make_particles
from test_axisymmetric import PULSE_RHO0, axial_pulse_solver

PULSE_CELLS, PULSE_AMPLITUDE = 30, 1e-2


def _run_to(solver, t_end):
    while solver.time < t_end * (1.0 - 1e-12):
        solver.advance(min(solver.stable_dt(), t_end - solver.time))


def _lattice_gradient_sum(h_over_dx, dim=2):
    """-sum_j (x_j - x_i)_x d_x W_ij V_j on the square lattice of unit spacing: the factor
    the uncorrected pressure gradient puts on a linear pressure field."""
    g = np.arange(-6, 7)
    offsets = np.stack(np.meshgrid(*[g] * dim, indexing="ij"), axis=-1).reshape(-1, dim)
    offsets = offsets[np.any(offsets != 0, axis=1)].astype(float)
    total = 0.0
    for q in offsets:
        _, f = kernel_and_gradient_factor(np.linalg.norm(q), 1.0 / h_over_dx, dim)
        total -= f * q[0] * q[0]  # (x_j - x_i)_x = q_x and d_x W = -f q_x
    return total


def _pulse_speed(corrected, h_over_dx=1.3):
    """Speed of the right-going half of a plane pulse in a periodic 2D strip (Tait water,
    no viscosity), from the pressure-weighted centroid at c0 t = 0.25 L."""
    case = hybrid_uwx.load_case("acoustic-pulse", {"dx": 0.005, "h_over_dx": h_over_dx,
                                                   "delta": 0.0})
    solver, _ = acoustic_pulse.build(case)
    solver.config = dataclasses.replace(solver.config, corrected_force=corrected)
    c0, L = case["c0"], case["length"]
    t = 0.25 * L / c0
    _run_to(solver, t)
    x = solver.particles.position[:, 0]
    p = solver.fields()["pressure"]
    right = x > 0.5 * L
    dp = p[right] - np.median(p)
    centroid = np.sum(dp * x[right]) / np.sum(dp)
    return (centroid - 0.5 * L) / t / c0


def test_corrected_force_carries_sound_at_c0_on_a_lattice():
    """Linear acoustics: the pulse travels at c0.  On a lattice with h = 1.3 dx the
    uncorrected gradient sum is m = 0.974 (computed here from the kernel), so the standard
    force carries sound at sqrt(m) c0, 1.3 % slow; the corrected force removes the factor."""
    m = _lattice_gradient_sum(1.3)
    corrected = _pulse_speed(True)
    standard = _pulse_speed(False)
    print("lattice sum", m, "speed / c0: corrected", corrected, "standard", standard)
    assert abs(corrected - 1.0) < 2e-3
    assert abs(standard - np.sqrt(m)) < 2e-3


def _ring_pulse(corrected, cfl, alpha=0.5, viscosity_form="monaghan"):
    """The axial pulse of ``test_axisymmetric`` at 1 % amplitude (every force a pair or hoop
    term), AV on so that the viscous pairs are part of the check, run to c0 t = 0.15.
    Returns the diagnostics before and after."""
    solver, c0 = axial_pulse_solver(PULSE_CELLS, PULSE_AMPLITUDE, alpha=alpha, beta=1.0,
                                    delta=0.0, cfl=cfl, corrected_force=corrected,
                                    viscosity_form=viscosity_form)
    before = solver.diagnostics()
    _run_to(solver, 0.15 / c0)
    return before, solver.diagnostics()


def _ring_pulse_acoustic_energy():
    """sum m p'^2 / (2 rho0^2 c0^2) of the initial pulse (linear acoustics)."""
    solver, c0 = axial_pulse_solver(PULSE_CELLS, PULSE_AMPLITUDE)
    s = solver.particles
    drho = s.density - PULSE_RHO0
    return float(np.sum(s.mass * (c0 * c0 * drho) ** 2 / (2.0 * PULSE_RHO0 ** 2 * c0 ** 2)))


@pytest.mark.parametrize("viscosity_form", ["monaghan", "bulk"])
def test_corrected_ring_force_conserves_axial_momentum_and_energy(viscosity_form):
    """Pairs (w p_i L_i + p_j L_j) are antisymmetric, axis images included, so sum m u_z
    holds to round-off; the energy equation is their exact work, so the energy drift is
    the time integrator's and falls as dt^2 (second order) when the step is halved."""
    drifts = []
    for cfl in (0.2, 0.1):
        before, after = _ring_pulse(True, cfl, viscosity_form=viscosity_form)
        assert after["mass"] == pytest.approx(before["mass"], rel=1e-14)
        mz = abs(after["momentum"][1] - before["momentum"][1])
        assert mz < 1e-13 * abs(before["momentum"][1])
        drifts.append(abs(after["energy"] - before["energy"]))
    # the pulse's acoustic energy, sum m p'^2 / (2 rho0^2 c0^2) (linear acoustics), as scale
    acoustic = _ring_pulse_acoustic_energy()
    print("energy drifts", drifts, "of the pulse energy", acoustic, "order",
          np.log2(drifts[0] / drifts[1]))
    assert drifts[1] < 1e-3 * acoustic
    assert np.log2(drifts[0] / drifts[1]) > 1.5


@pytest.mark.parametrize("dim,cells", [(2, 20), (3, 7)])
def test_corrected_force_conserves_momentum_in_a_periodic_box(dim, cells):
    """Cartesian periodic box with a random velocity field and density noise: the total
    momentum stays at its initial value to round-off."""
    rng = np.random.default_rng(3)
    dx = 1.0 / cells
    x = lattice([0.0] * dim, [1.0] * dim, dx) + rng.uniform(-0.1, 0.1, (cells ** dim, dim)) * dx
    gamma, c0, rho0 = 7.0, 20.0, 1000.0
    params = tait_params(rho0, c0, gamma)
    rho = rho0 * (1.0 + 1e-3 * rng.standard_normal(x.shape[0]))
    state = make_particles(x, velocity=rng.uniform(-1.0, 1.0, x.shape), density=rho,
                       mass=rho * dx ** dim, smoothing_length=1.3 * dx)
    mats = Materials(kinds=np.array([TAIT]), params=params[None, :],
                     reference_sound_speed=np.array([c0]), names=["water"])
    hi = np.array([1.0] * dim + [0.0] * (3 - dim))
    cfg = SPHConfig(dim=dim, domain_lo=np.zeros(3), domain_hi=hi,
                    h_over_dx=1.3, alpha=0.5, delta=0.1, cfl=0.25, shifting=False,
                    periodic=(True,) * dim + (False,) * (3 - dim), corrected_force=True)
    solver = SPHSolver(state, mats, cfg)
    p0 = np.array(solver.diagnostics()["momentum"])
    scale = np.sum(state.mass) * 1.0
    for _ in range(50):
        solver.advance(solver.stable_dt())
    p1 = np.array(solver.diagnostics()["momentum"])
    assert np.abs(p1 - p0).max() < 1e-12 * scale


@pytest.mark.parametrize("dim", [2, 3])
def test_bulk_viscosity_and_its_work_under_uniform_compression(dim):
    """u = -eps x on a jittered block with a free edge: the corrected divergence is exactly
    -d eps on every particle, so the viscous pressure is q = rho (beta (h d eps)^2 + alpha c
    h d eps) and the internal-energy rate is (p + q) d eps / rho, edges included."""
    rng = np.random.default_rng(5)
    cells = 10 if dim == 2 else 6
    dx = 1.0 / cells
    x = lattice([0.0] * dim, [1.0] * dim, dx) + rng.uniform(-0.15, 0.15, (cells ** dim, dim)) * dx
    gamma, c0, rho0 = 7.0, 30.0, 1000.0
    params = tait_params(rho0, c0, gamma)
    eps = 0.4
    rho = np.full(x.shape[0], 1.01 * rho0)
    h = 1.3 * dx
    state = make_particles(x, velocity=-eps * x, density=rho, mass=rho * dx ** dim,
                       smoothing_length=h)
    mats = Materials(kinds=np.array([TAIT]), params=params[None, :],
                     reference_sound_speed=np.array([c0]), names=["water"])
    alpha, beta = 0.3, 1.0
    cfg = SPHConfig(dim=dim, domain_lo=np.zeros(3), domain_hi=np.ones(3), h_over_dx=1.3,
                    alpha=alpha, beta=beta, delta=0.0, shifting=False, corrected_force=True,
                    viscosity_form="bulk")
    solver = SPHSolver(state, mats, cfg)
    s = solver.particles
    rates = solver._evaluate(s.position.copy(), s.velocity.copy(), s.density.copy(),
                             s.internal_energy.copy(), s.smoothing_length.copy())
    rate = dim * eps
    p = rates["p"][0]
    c = rates["c"][0]
    q = rho[0] * (beta * (h * rate) ** 2 + alpha * c * h * rate)
    expected = (p + q) * rate / rho[0]
    print("q", q, "p", p, "de/dt", rates["de"][:3], "expected", expected)
    np.testing.assert_allclose(rates["de"], expected, rtol=1e-9)
    np.testing.assert_allclose(rates["drho"], rho[0] * rate, rtol=1e-9)
