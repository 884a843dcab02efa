"""Gas splitting and merging (``sph.split_merge``): the SPH density of a split lattice
against the unsplit one, conservation through repeated events, ring masses against the
exact sub-cell masses, ids.

The density here is the summation rho_i = sum_j m_j W(|x_i - x_j|, (h_i + h_j)/2) with the
Wendland C2 kernel written out below (the package has no summation-density routine; the
solver evolves the density by continuity), on periodic lattices through scipy's k-d tree,
independent of the code under test."""
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial import cKDTree

import hybrid_uwx
from hybrid_uwx.cases import periodic_box
from hybrid_uwx.core.loop import run_to
from hybrid_uwx.sph import split_merge as sm
from hybrid_uwx.sph.particles import FLUID, WALL, make_particles

GAS, WATER = 1, 0
H_OVER_DX = 2.0  # the SPH cases' default


def wendland(r, h, dim):
    """Wendland C2: alpha_d/h^d (1 - q/2)^4 (2q + 1), q = r/h < 2 (docs/theory.md)."""
    q = r / h
    t = np.clip(1.0 - 0.5 * q, 0.0, None)
    alpha = 7.0 / (4.0 * math.pi) if dim == 2 else 21.0 / (16.0 * math.pi)
    return alpha / h ** dim * t ** 4 * (2.0 * q + 1.0)


def summation_density(x, h, m, box):
    """Kernel sums at every particle (self included) in a periodic box of side ``box``
    ((d,) array; inf along a non-periodic axis is not supported, pass a large box)."""
    dim = x.shape[1]
    tree = cKDTree(x, boxsize=box)
    pairs = tree.query_pairs(2.0 * h.max(), output_type="ndarray")
    d = x[pairs[:, 0]] - x[pairs[:, 1]]
    d -= box * np.round(d / box)
    w = wendland(np.linalg.norm(d, axis=1), 0.5 * (h[pairs[:, 0]] + h[pairs[:, 1]]), dim)
    rho = m * wendland(np.zeros_like(h), h, dim)
    np.add.at(rho, pairs[:, 0], m[pairs[:, 1]] * w)
    np.add.at(rho, pairs[:, 1], m[pairs[:, 0]] * w)
    return rho


def lattice(n, dim, dx):
    g = (np.arange(n) + 0.5) * dx
    return np.stack(np.meshgrid(*[g] * dim, indexing="ij"), axis=-1).reshape(-1, dim)


def gas_lattice(n, dim, dx, rho=1.2, seed=None):
    """A gas lattice (material GAS); with ``seed``, random velocities, energies and
    densities (+-10 %), masses rho dx^d."""
    x = lattice(n, dim, dx)
    k = x.shape[0]
    velocity = np.zeros((k, dim))
    energy = np.full(k, 2.0e5)
    density = np.full(k, rho)
    if seed is not None:
        rng = np.random.default_rng(seed)
        velocity = rng.normal(0.0, 300.0, (k, dim))  # kinetic ~ internal energy
        energy = rng.uniform(1.0e5, 3.0e5, k)
        density = rho * rng.uniform(0.9, 1.1, k)
    return make_particles(x, velocity=velocity, density=density, mass=density * dx ** dim,
                          internal_energy=energy, pressure=1.0e5,
                          smoothing_length=H_OVER_DX * dx, material=GAS)


@pytest.mark.parametrize("dim, n", [(2, 24), (3, 10)])
def test_split_lattice_keeps_its_summation_density(dim, n):
    dx = 0.02
    s = gas_lattice(n, dim, dx)
    box = np.full(dim, n * dx)
    before = summation_density(s.position, s.smoothing_length, s.mass, box)
    sm.split(s, np.arange(s.n))
    assert s.n == n ** dim * 2 ** dim
    after = summation_density(s.position, s.smoothing_length, s.mass, box)
    # the unsplit lattice is uniform: one density everywhere
    assert np.ptp(before) < 1e-12 * before[0]
    error = after / before[0] - 1.0
    assert np.abs(error).max() < 0.01, np.abs(error).max()
    assert np.sqrt(np.mean(error ** 2)) < 0.005


def ring_density(x, h, m, box_z):
    """Volumetric density of rings, sum_j m_j W_ij / (2 pi r_i) with the 2D kernel of the
    meridian plane, images across the axis (-r_j, z_j) included, periodic in z."""
    images = x.copy()
    images[:, 0] *= -1.0
    allx = np.concatenate([x, images])
    allh = np.concatenate([h, h])
    allm = np.concatenate([m, m])
    # a large period in r leaves that axis open
    box = np.array([1e6, box_z])
    shifted = allx + np.array([5e5, 0.0])
    eta = summation_density(shifted, allh, allm, box)[:x.shape[0]]
    return eta / (2.0 * math.pi * x[:, 0])


def test_split_rings_keep_their_summation_density():
    """(r, z) lattice from the axis out to 24 dr, periodic in z, every ring split.  Beyond
    one parent support from the axis the daughters' density is the unsplit one at the same
    radius (the unsplit columns, interpolated in r), away from the open outer edge.  Nearer
    the axis the ring summation itself reads high (about 1.9 rho on the first column, the
    axis error of sum m W / (2 pi r)); the split lattice is the unsplit one at half the
    scale, so there the daughters' column k has the density of the parents' column k."""
    n_r, n_z, dx, rho = 24, 16, 0.02, 1.2
    x = lattice(max(n_r, n_z), 2, dx)
    x = x[(x[:, 0] < n_r * dx) & (x[:, 1] < n_z * dx)]
    mass = 2.0 * math.pi * x[:, 0] * rho * dx * dx
    s = make_particles(x, density=rho, mass=mass, smoothing_length=H_OVER_DX * dx,
                       material=GAS)
    before = ring_density(s.position, s.smoothing_length, s.mass, n_z * dx)
    columns = (np.arange(n_r) + 0.5) * dx
    column_density = np.array([before[np.isclose(s.position[:, 0], r)].mean()
                               for r in columns])
    sm.split(s, np.arange(s.n), axisymmetric=True)
    after = ring_density(s.position, s.smoothing_length, s.mass, n_z * dx)
    r = s.position[:, 0]
    support = 2.0 * H_OVER_DX * dx
    inside = (r > support) & (r < n_r * dx - 2.0 * support)  # two supports from the edge
    error = after[inside] / np.interp(r[inside], columns, column_density) - 1.0
    assert np.abs(error).max() < 0.01, np.abs(error).max()
    assert np.sqrt(np.mean(error ** 2)) < 0.005
    near_axis = column_density[:4]
    daughters = np.array([after[np.isclose(r, c / 2.0)].mean() for c in columns[:4]])
    np.testing.assert_allclose(daughters, near_axis, rtol=1e-6)


def test_ring_daughters_carry_the_masses_of_their_sub_cells():
    """The ring of a cell [r0, r0 + dr] x [z0, z0 + dz] at density rho has the mass
    pi rho (r1^2 - r0^2) dz; each daughter's is that of its quarter cell."""
    dr = dz = 0.1
    rho = 3.0
    centres = np.array([[0.05, 0.0], [0.35, 0.2], [2.05, -1.0]])
    mass = math.pi * rho * ((centres[:, 0] + dr / 2) ** 2 - (centres[:, 0] - dr / 2) ** 2) * dz
    s = make_particles(centres, density=rho, mass=mass, smoothing_length=0.2, material=GAS)
    sm.split(s, np.arange(3), axisymmetric=True)
    r = s.position[:, 0]
    exact = math.pi * rho * ((r + dr / 4) ** 2 - (r - dr / 4) ** 2) * dz / 2
    np.testing.assert_allclose(s.mass, exact, rtol=1e-13)
    np.testing.assert_allclose(s.density, rho)
    area = s.mass / (2.0 * math.pi * r * s.density)
    np.testing.assert_allclose(area, dr * dz / 4, rtol=1e-13)


def test_rings_next_to_the_axis_split_with_half_their_radius_as_offset():
    """A ring nearer the axis than half its spacing (its cell would cross r = 0), but not
    nearer than a quarter of it, splits with the radial offset r/2: daughters at r/2 and
    3r/2, every one at r > 0 with the parent's density, a quarter of its meridian area, the
    masses summing to the parent's, and the axial offset dz/4 as elsewhere."""
    dr = dz = 0.1
    rho = 3.0
    centres = np.array([[0.03, 0.0], [0.049, 0.3], [0.02, 0.6]])
    mass = 2.0 * math.pi * centres[:, 0] * rho * dr * dz
    s = make_particles(centres, density=rho, mass=mass, smoothing_length=0.2, material=GAS)
    # the third, nearer the axis than a quarter of its spacing, is left alone
    assert sm.split_rows(s, [GAS], dr, 0.5, axisymmetric=True).tolist() == [0, 1]
    sm.split(s, np.arange(2), axisymmetric=True)
    s.remove(np.arange(s.n) == 0)  # the unsplit third ring, first after the split
    centres = centres[:2]
    mass = mass[:2]
    r, z = s.position[:, 0], s.position[:, 1]
    for k, (r_p, z_p) in enumerate(centres):
        d = slice(4 * k, 4 * k + 4)
        np.testing.assert_allclose(np.sort(r[d]), [r_p / 2] * 2 + [1.5 * r_p] * 2,
                                   rtol=1e-14)
        np.testing.assert_allclose(np.sort(z[d]), [z_p - dz / 4] * 2 + [z_p + dz / 4] * 2,
                                   rtol=1e-14, atol=1e-15)
        assert s.mass[d].sum() == pytest.approx(mass[k], rel=1e-14)
    np.testing.assert_allclose(s.density, rho)
    area = s.mass / (2.0 * math.pi * r * s.density)
    np.testing.assert_allclose(area, dr * dz / 4, rtol=1e-13)


def totals(s):
    """Mass, momentum (d,), total energy sum m (e + u^2/2), mass moment sum m x (d,), and
    the scale sum m |u| of the momentum."""
    m = s.mass
    u = s.velocity
    return (m.sum(), (m[:, None] * u).sum(axis=0),
            (m * (s.internal_energy + 0.5 * (u * u).sum(axis=1))).sum(),
            (m[:, None] * s.position).sum(axis=0), (m * np.linalg.norm(u, axis=1)).sum())


@pytest.mark.parametrize("dim, axisymmetric", [(2, False), (3, False), (2, True)])
def test_repeated_split_and_merge_conserve_mass_momentum_and_energy(dim, axisymmetric):
    """Five cycles of: split every particle, then merge mutual nearest pairs, pass after
    pass, until no more particles are left than at the start.  After every event mass,
    momentum and total energy agree with the start to 1e-12 (relative; momentum relative
    to sum m |u|), and so does the mass moment sum m x (the centre of mass; in (r, z) only
    its z part: a split keeps the area centroid in r)."""
    dx = 0.01
    s = gas_lattice(8 if dim == 2 else 4, dim, dx, seed=dim + 10 * axisymmetric)
    if axisymmetric:
        s.position[:, 0] += 2.0 * dx  # off the axis: every ring may split
        s.mass = 2.0 * math.pi * s.position[:, 0] * s.density * dx * dx
    n_start = s.n
    mass0, momentum0, energy0, moment0, scale0 = totals(s)
    axes = [1] if axisymmetric else list(range(dim))

    def check():
        mass, momentum, energy, moment, _ = totals(s)
        assert mass == pytest.approx(mass0, rel=1e-12)
        assert np.abs(momentum - momentum0).max() < 1e-12 * scale0
        assert energy == pytest.approx(energy0, rel=1e-12)
        assert np.abs(moment - moment0)[axes].max() < 1e-12 * mass0 * np.abs(
            s.position).max()

    merges = 0
    for cycle in range(5):
        rows = sm.split_rows(s, [GAS], dx, 0.0, axisymmetric)
        assert rows.size > 0
        sm.split(s, rows, axisymmetric)
        check()
        for merge_pass in range(10):
            pairs = sm.merge_pairs(s, [GAS], dx, 1e9, axisymmetric)
            sm.merge(s, pairs, axisymmetric)
            merges += pairs.shape[0]
            check()
            if s.n <= n_start or pairs.shape[0] == 0:
                break
        assert s.n <= n_start
    assert merges > 5 * n_start
    assert np.unique(s.id).size == s.n


def test_merging_a_head_on_pair_turns_its_kinetic_energy_into_heat():
    """Equal masses and energies, opposite velocities +-u: the merged particle is at rest
    half-way, with e + u^2/2, twice the mass, the sum of the volumes and h/Delta kept."""
    x = np.array([[0.0, 0.0], [0.01, 0.0]])
    u = np.array([[40.0, 0.0], [-40.0, 0.0]])
    s = make_particles(x, velocity=u, density=2.0, mass=2.0e-4, internal_energy=1.0e5,
                       smoothing_length=0.02, material=GAS)
    sm.merge(s, [[0, 1]])
    assert s.n == 1
    np.testing.assert_allclose(s.position[0], [0.005, 0.0], rtol=0, atol=1e-18)
    np.testing.assert_allclose(s.velocity[0], 0.0, atol=1e-14)
    assert s.internal_energy[0] == pytest.approx(1.0e5 + 0.5 * 40.0 ** 2, rel=1e-14)
    assert s.mass[0] == pytest.approx(4.0e-4)
    assert s.mass[0] / s.density[0] == pytest.approx(2.0e-4, rel=1e-14)
    # h/Delta = 0.02 / 0.01 on both, and Delta of the merged particle is sqrt(2) 0.01
    assert s.smoothing_length[0] == pytest.approx(0.02 * math.sqrt(2.0), rel=1e-14)


def test_ids_are_fresh_and_never_reused():
    dx = 0.01
    s = gas_lattice(6, 2, dx, seed=3)
    seen = set(s.id.tolist())
    for cycle in range(3):
        next_id = s.next_id
        removed, new = sm.split(s, sm.split_rows(s, [GAS], dx, 0.0))
        assert np.all(new >= next_id) and not seen & set(new.tolist())
        seen |= set(new.tolist())
        assert np.unique(s.id).size == s.n and not set(removed.tolist()) & set(s.id.tolist())
        next_id = s.next_id
        removed, new = sm.merge(s, sm.merge_pairs(s, [GAS], dx, 1e9))
        assert new.size > 0 and np.all(new >= next_id) and not seen & set(new.tolist())
        seen |= set(new.tolist())
        assert np.unique(s.id).size == s.n and not set(removed.tolist()) & set(s.id.tolist())
    assert s.next_id == max(seen) + 1


def test_only_gas_fluid_particles_take_part_and_thresholds_are_checked():
    dx = 0.01
    x = lattice(4, 2, dx)
    material = np.where(x[:, 0] < 2 * dx, GAS, WATER)
    kind = np.where(x[:, 1] < dx, WALL, FLUID)
    s = make_particles(x, density=1.0, mass=3.0 * dx * dx, smoothing_length=0.02,
                       material=material, kind=kind)  # every volume 3 dx^2: above 2 dx^2
    counts = sm.split_and_merge(s, [GAS], dx)
    expected = int(np.sum((material == GAS) & (kind == FLUID)))
    assert counts == {"split": expected, "merged": 0}
    assert s.n == 16 + 3 * expected
    assert np.sum(s.material == WATER) == 8 and np.sum(s.kind == WALL) == 4
    # the defaults' band in 2D: split above 2 dx^2, daughters at 0.5, merge below 0.4
    assert sm.split_volume(2) == pytest.approx(2.0)
    assert sm.merge_volume(2) == pytest.approx(0.4)
    with pytest.raises(ValueError, match="merge at once"):
        sm.check_thresholds(2.0, 0.6, 2)
    with pytest.raises(ValueError, match="merge at once"):
        sm.check_thresholds(2.0 ** 1.5, 0.36, 3)


def test_the_callback_runs_the_events_and_tells_the_solver():
    dx = 0.01
    s = gas_lattice(4, 2, dx)
    s.density[:] *= 0.45  # volumes 2.22 dx^2, above the split volume 2 dx^2
    changed = []
    solver = SimpleNamespace(particles=s, config=SimpleNamespace(axisymmetric=False),
                             particles_changed=lambda: changed.append(True))
    callback = sm.GasSplitMerge(solver, GAS, dx)
    callback(None)
    assert changed and callback.totals == {"split": 16, "merged": 0} and s.n == 64
    state = callback.get_state()
    again = sm.GasSplitMerge(solver, GAS, dx)
    again.set_state(state)
    assert again.totals == callback.totals


def test_rings_split_against_the_area_of_the_water_at_the_interface():
    """(r, z): gas rings of meridian area 0.8 dx^2 below water rings of 0.3 dx^2 (the
    area a water ring next to a bubble grown to 3.3 R0 has).  Against the lattice's dx^2
    nothing splits (0.8 < 2); following the interface the reference is the water's 0.3
    dx^2 (``interface_volumes``: the rows next to the other phase), so every gas ring splits
    (0.8 > 2 x 0.3) and the interface ratio falls from 2.7 into [0.5, 2]."""
    dx, rho_g, rho_w = 0.01, 1.2, 1000.0
    x = lattice(8, 2, dx)
    gas = x[:, 1] < 4 * dx
    area = np.where(gas, 0.8, 0.3) * dx * dx
    rho = np.where(gas, rho_g, rho_w)
    s = make_particles(x, density=rho, mass=2.0 * math.pi * x[:, 0] * rho * area,
                       smoothing_length=H_OVER_DX * dx, material=np.where(gas, GAS, WATER))
    gas_area, water_area = sm.interface_volumes(s, [GAS], axisymmetric=True)
    assert gas_area == pytest.approx(0.8 * dx * dx) and water_area == pytest.approx(0.3 * dx * dx)
    solver = SimpleNamespace(particles=s, config=SimpleNamespace(axisymmetric=True),
                             particles_changed=lambda: None)
    fixed = sm.GasSplitMerge(solver, GAS, dx)
    fixed(None)
    assert fixed.totals == {"split": 0, "merged": 0}
    following = sm.GasSplitMerge(solver, GAS, dx, follow_interface=True)
    assert following.reference() == pytest.approx(math.sqrt(0.3) * dx)
    following(None)
    assert following.totals["split"] == int(gas.sum())
    ratio = np.divide(*sm.interface_volumes(s, [GAS], axisymmetric=True))
    assert 0.5 <= ratio <= 2.0


def test_a_solver_run_goes_on_through_the_events():
    """Periodic box (water standing in for the gas: the events do not look at the EOS)
    whose particles all split at the first step's callback: the run goes on on the new
    set, mass stays exact and momentum to round-off, and the ids stay unique."""
    case = hybrid_uwx.load_case("periodic-box", {"dim": 2, "cells": 10, "t_end": 2e-5,
                                                 "velocity": 5.0, "checkpoint_every_s": 0.0})
    solver, _ = periodic_box.build(case)
    s = solver.particles
    n0 = s.n
    mass0 = s.mass.sum()
    momentum0 = (s.mass[:, None] * s.velocity).sum(axis=0)
    scale = (s.mass * np.linalg.norm(s.velocity, axis=1)).sum()
    # every lattice volume dx^2 exceeds the split volume 0.9 dx^2; daughters (0.25 dx^2)
    # are above the merge volume 0.2 dx^2
    callback = sm.GasSplitMerge(solver, [0], case["dx"], split_at=0.9, merge_at=0.2)
    loop = run_to(solver, case["t_end"], [callback])
    s = solver.particles
    assert loop.step > 3 and callback.totals["split"] == n0
    assert s.n == 4 * n0 - callback.totals["merged"]
    assert s.mass.sum() == pytest.approx(mass0, rel=1e-13)
    momentum = (s.mass[:, None] * s.velocity).sum(axis=0)
    assert np.abs(momentum - momentum0).max() < 1e-12 * scale
    assert np.unique(s.id).size == s.n and np.all(np.isfinite(s.velocity))
