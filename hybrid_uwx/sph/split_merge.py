"""Gas particle splitting (1 -> 2^d) and merging (2 -> 1), conservative to round-off.

A gas particle's volume is V = m/rho (Cartesian) or its meridian area A = m/(2 pi r rho)
(axisymmetric rings, ``sph.axisymmetric``), and its spacing Delta = V^(1/d).  Against the
reference volume dx^d of the run (d = 2 in (r, z)):

* **split** (1 -> 4 in 2D and (r, z), 1 -> 8 in 3D) when V > ``split_volume`` dx^d: the
  parent is replaced by daughters at x_p + OFFSET Delta_p (+-1, +-1[, +-1]), with the
  parent's velocity, density, internal energy, material and every other per-particle
  value, and h_d = SMOOTHING_RATIO h_p.  Cartesian daughters carry m_p/2^d.  A ring's
  daughters at radii r_k carry m_k = m_p r_k/(4 r_p), so that all four keep the parent's
  density and have the meridian area A_p/4; these are the exact masses 2 pi rho int r dA
  of the four sub-cells of the parent's cell (a rectangle's int r dA is its area times the
  r of its centre), and they sum to m_p.  The meridian-area centroid stays at x_p, and so
  does the mass centroid in z (the mass centroid in r moves out by (OFFSET Delta)^2 / r_p,
  as the sub-cells' masses say it should).  A ring nearer the axis than 2 OFFSET Delta_p
  (its cell would cross r = 0) takes the radial offset r_p/2 instead (daughters at r_p/2
  and 3 r_p/2): the masses m_p r_k/(4 r_p) still sum to m_p, and each daughter still has
  the parent's density and A_p/4, since the four radii still sum to 4 r_p.  Left unsplit,
  the rings next to the axis of an expanding bubble grew to 2.3 times the water's
  meridian area (``docs/bubble.md``).  A ring nearer the axis than OFFSET Delta_p is not
  split: a ring drifting to the axis keeps its volume 2 pi r A, so its area grows as 1/r,
  and splitting it would cascade, each generation's inner daughters nearer the axis and
  lighter (at R0/10 the (r, z) bubble failed at 80 ms with rings at r = 1e-5 m).
* **merge** (2 -> 1) mutual nearest gas neighbours of one material, both below
  ``merge_volume`` dx^d (Vacondio et al. 2013, CMAME 256:132; PySPH ``FindMergeable``):
  m = m_a + m_b, x and u the mass-weighted means, volume kept (rho = m/(m_a/rho_a +
  m_b/rho_b), pressure the volume-weighted mean until the next equation-of-state pass),
  and the kinetic energy the averaging takes out, (1/2)(m_a m_b/m)|u_a - u_b|^2 >= 0,
  goes into the internal energy: e = (m_a e_a + m_b e_b + that)/m.  h/Delta (mass-weighted
  over the pair) is kept, h = (h/Delta) Delta_merged, the invariant the split keeps.
  The merged particle takes every other per-particle value from the heavier one.

Mass, momentum (every component; in (r, z) the axial one and sum m u_r), total energy
sum m (e + u^2/2) and the centre of mass (gravity's potential energy) are conserved by
each event to round-off (``tests/test_split_merge.py``).  New particles get fresh ids from
the particle set (``ParticleSet.add``), which the checkpoint carries; every event follows
from the particle state alone, so a resumed run repeats it.

**Why OFFSET = 1/4 and SMOOTHING_RATIO = 1/2.**  The density error is that of the
summation rho_i = sum_j m_j W(|x_i - x_j|, (h_i + h_j)/2) (Wendland C2, the solver's
pair h) on a periodic uniform lattice with h = 2 Delta (``h_over_dx`` of the SPH cases),
in four configurations: every particle split, a half-space split (the front between split
and unsplit gas), one particle split, half the particles split at random.  The optimisation
over (OFFSET, SMOOTHING_RATIO) (grid, then Nelder-Mead, on the sum of the squared L2
errors) found:
  * the unconstrained minimum is no split at all (OFFSET -> 0, ratio -> 1: the daughters
    repeat the parent's kernel, error 0), so the density error alone cannot choose both;
  * with OFFSET >= 1/4 the minimum lies near (0.3-0.38, 0.86-0.9), L2 errors 0.02-0.17 %
    (max 0.5 %); but a ratio above 1/2 multiplies h/Delta by 2 ratio per generation, and
    under the solver's variable h (Benz: h/Delta is then a particle invariant) the 2D
    bubble's three generations of splits would take h/Delta from 2 to about 10;
  * with the ratio held at 1/2 (h/Delta invariant: the daughters resolve at their own
    spacing, as the parent did at its own), OFFSET = 1/4 makes a fully split region the
    parent lattice at half the scale, exact to round-off, and the error grows on either
    side (L2 0.26 % at 0.2 and 0.3, 1.0 % at 0.35); the split front's error (L2 3.8 % at
    1/4, 3.3 % at 0.35, max 8.8 %) and that of an isolated split (L2 1.9 %, max 15 %)
    come from the factor 2 between h on the two sides of the front in the pair mean h_ij,
    not from the offset.  In 3D the same: fully split exact at 1/4; front L2 5.5 % (max
    8.8 %), isolated split L2 1.6 % (max 13 %); (0.3, 0.9) would give at most 0.5 %.
So OFFSET = 1/4 (the daughters at the centres of the parent cell's 2^d sub-cells; in (r, z)
the only placement whose ring masses are those of the sub-cells) and SMOOTHING_RATIO = 1/2.
Runs whose h does not carry h/Delta (a fixed h) can pass their own ``smoothing_ratio``.

**Thresholds.**  SPLIT_VOLUME = 2^(d/2) dx^d, so that daughters start at 2^(-d/2) dx^d:
the gas volumes span a band symmetric (in log) about the reference volume, in 2D and (r, z)
[0.5, 2] dx^2, the band of gas to water particle volume a bubble run should keep at the
interface.  MERGE_VOLUME = 0.8 x 2^(-d/2) dx^d: 20 % below the daughters' volume, so that a
split is not undone by the first few-percent compression of the gas, and a merged pair
(below 1.6 x 2^(-d/2), i.e. 0.8 dx^2 in 2D, 0.57 dx^3 in 3D) is well below the split
volume.  ``check_thresholds`` refuses thresholds that would merge fresh daughters at once.
"""
import math

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from ..core.callbacks import Callback
from .neighbours import find_neighbours
from .particles import FLUID

OFFSET = 0.25          # daughters at +-OFFSET Delta_p along each axis
SMOOTHING_RATIO = 0.5  # h_daughter / h_parent
MERGE_MARGIN = 0.8     # merge below this fraction of the daughters' volume
RADIUS = 0             # coordinate index of r in (r, z)
# a particle is at the interface when its nearest particle of the other phase lies within
# this many of the larger of their two spacings (``interface_volumes``)
INTERFACE_REACH = 1.5


def split_volume(dim):
    """Default split threshold: V > 2^(d/2) dx^d (module docstring)."""
    return 2.0 ** (0.5 * dim)


def merge_volume(dim):
    """Default merge threshold: both V < 0.8 x 2^(-d/2) dx^d (module docstring)."""
    return MERGE_MARGIN * 2.0 ** (-0.5 * dim)


def check_thresholds(split_at, merge_at, dim):
    """Raise ValueError unless fresh daughters (split_at / 2^d) lie above ``merge_at``
    (volumes in units of dx^d); then a merged pair, below 2 merge_at < split_at 2^(1-d),
    is below the split volume too."""
    if not split_at / 2.0 ** dim > merge_at:
        raise ValueError(f"daughters of a split ({split_at / 2.0 ** dim:g} dx^d) would merge "
                         f"at once (merge below {merge_at:g} dx^d)")


def off_axis(radius, spacing, offset=OFFSET):
    """Rings far enough from the axis to be split: r >= offset x spacing (module
    docstring)."""
    return radius >= offset * spacing


def particle_volume(position, mass, density, axisymmetric):
    """V = m/rho, or the meridian area m/(2 pi r rho) of rings [m^d]."""
    if axisymmetric:
        return mass / (2.0 * math.pi * np.abs(position[:, RADIUS]) * density)
    return mass / density


def interface_volumes(particles, gas_materials, axisymmetric=False):
    """(mean gas, mean water) particle volume at the interface (meridian areas in (r, z)),
    or None where either phase has no particle there: the fluid particles whose nearest
    fluid particle of the other phase lies within INTERFACE_REACH times the larger of the
    two spacings (scipy's cKDTree)."""
    s = particles
    fluid = s.kind == FLUID
    is_gas = np.isin(s.material, np.asarray(gas_materials))
    gas = np.flatnonzero(fluid & is_gas)
    water = np.flatnonzero(fluid & ~is_gas)
    if gas.size == 0 or water.size == 0:
        return None
    x = s.position
    volume = particle_volume(x, s.mass, s.density, axisymmetric)
    spacing = volume ** (1.0 / s.dim)
    near = []
    for own, other in ((gas, water), (water, gas)):
        d, k = cKDTree(x[other]).query(x[own], k=1)
        reach = INTERFACE_REACH * np.maximum(spacing[own], spacing[other[k]])
        near.append(own[d < reach])
    if near[0].size == 0 or near[1].size == 0:
        return None
    return float(volume[near[0]].mean()), float(volume[near[1]].mean())


@njit(cache=True)
def split_pattern(dim):
    """The 2^d sign patterns (+-1, ..., +-1) of the daughters, one per row."""
    k = 1 << dim
    out = np.empty((k, dim))
    for i in range(k):
        for a in range(dim):
            out[i, a] = 1.0 if (i >> a) & 1 else -1.0
    return out


@njit(cache=True)
def _daughters(position, mass, spacing, h, parents, offset, smoothing_ratio, axisymmetric):
    """Positions, masses and smoothing lengths of the daughters of rows ``parents``, 2^d
    per parent in parent order, and the parent row of each daughter."""
    dim = position.shape[1]
    pattern = split_pattern(dim)
    k = pattern.shape[0]
    n = parents.shape[0] * k
    x = np.empty((n, dim))
    m = np.empty(n)
    hd = np.empty(n)
    parent = np.empty(n, dtype=np.int64)
    for q in range(parents.shape[0]):
        p = parents[q]
        step = offset * spacing[p]
        # next to the axis the radial offset is r_p/2 (module docstring)
        radial = min(step, 0.5 * position[p, RADIUS]) if axisymmetric else step
        for s in range(k):
            row = q * k + s
            for a in range(dim):
                along = radial if a == RADIUS else step
                x[row, a] = position[p, a] + along * pattern[s, a]
            if axisymmetric:
                # ring masses of the sub-cells: same density, a quarter of the area
                m[row] = mass[p] * (x[row, RADIUS] / position[p, RADIUS]) / k
            else:
                m[row] = mass[p] / k
            hd[row] = smoothing_ratio * h[p]
            parent[row] = p
    return x, m, hd, parent


def _replace(particles, old_rows, values):
    """Add the particles ``values`` (every array by name), then remove ``old_rows``;
    returns (removed ids, new ids)."""
    n_old = particles.n
    new_ids = particles.add(**values)
    gone = np.zeros(particles.n, dtype=bool)
    gone[old_rows] = True
    removed = particles.remove(gone)
    assert particles.n == n_old - len(old_rows) + len(new_ids)
    return removed, new_ids


def split(particles, rows, axisymmetric=False, offset=OFFSET,
          smoothing_ratio=SMOOTHING_RATIO):
    """Split the particles ``rows`` (indices) into 2^d daughters each (module docstring).
    Returns (removed ids, new ids)."""
    rows = np.asarray(rows, dtype=np.int64)
    if rows.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    s = particles
    volume = particle_volume(s.position, s.mass, s.density, axisymmetric)
    spacing = volume ** (1.0 / s.dim)
    if axisymmetric and not np.all(off_axis(s.position[rows, RADIUS], spacing[rows], offset)):
        raise ValueError("a ring nearer the axis than offset x its spacing cannot be split")
    x, m, h, parent = _daughters(s.position, s.mass, spacing, s.smoothing_length, rows,
                                 float(offset), float(smoothing_ratio), bool(axisymmetric))
    values = {name: getattr(s, name)[parent] for name in s.names()}
    values.update(position=x, mass=m, smoothing_length=h)
    return _replace(s, rows, values)


@njit(cache=True)
def mutual_nearest_pairs(position, material, offsets, neighbours):
    """(a, b) rows, a < b, of the particles that are each other's nearest neighbour of the
    same material in the CSR lists ``offsets``/``neighbours`` (self entries skipped; ties
    go to the lower row)."""
    n = position.shape[0]
    dim = position.shape[1]
    nearest = np.full(n, -1, dtype=np.int64)
    for i in range(n):
        best = np.inf
        for t in range(offsets[i], offsets[i + 1]):
            j = neighbours[t]
            if j == i or material[j] != material[i]:
                continue
            d2 = 0.0
            for a in range(dim):
                q = position[i, a] - position[j, a]
                d2 += q * q
            if d2 < best or (d2 == best and j < nearest[i]):
                best = d2
                nearest[i] = j
    count = 0
    for i in range(n):
        j = nearest[i]
        if j > i and nearest[j] == i:
            count += 1
    pairs = np.empty((count, 2), dtype=np.int64)
    count = 0
    for i in range(n):
        j = nearest[i]
        if j > i and nearest[j] == i:
            pairs[count, 0] = i
            pairs[count, 1] = j
            count += 1
    return pairs


@njit(cache=True)
def merged_state(position, velocity, mass, density, energy, pressure, h, pairs,
                 axisymmetric):
    """(x, u, m, rho, e, p, h) of the particles merged from ``pairs`` (k, 2) (module
    docstring)."""
    k = pairs.shape[0]
    dim = position.shape[1]
    x = np.empty((k, dim))
    u = np.empty((k, dim))
    m = np.empty(k)
    rho = np.empty(k)
    e = np.empty(k)
    p = np.empty(k)
    hm = np.empty(k)
    for q in range(k):
        a = pairs[q, 0]
        b = pairs[q, 1]
        ma = mass[a]
        mb = mass[b]
        mt = ma + mb
        du2 = 0.0
        for c in range(dim):
            x[q, c] = (ma * position[a, c] + mb * position[b, c]) / mt
            u[q, c] = (ma * velocity[a, c] + mb * velocity[b, c]) / mt
            d = velocity[a, c] - velocity[b, c]
            du2 += d * d
        m[q] = mt
        # the kinetic energy lost to the averaging, (1/2) ma mb / m |ua - ub|^2, as heat
        e[q] = (ma * energy[a] + mb * energy[b] + 0.5 * ma * mb / mt * du2) / mt
        va = ma / density[a]
        vb = mb / density[b]
        rho[q] = mt / (va + vb)
        p[q] = (va * pressure[a] + vb * pressure[b]) / (va + vb)
        if axisymmetric:
            # spacings are square roots of the meridian areas m / (2 pi r rho)
            sa = math.sqrt(va / (2.0 * math.pi * abs(position[a, RADIUS])))
            sb = math.sqrt(vb / (2.0 * math.pi * abs(position[b, RADIUS])))
            sm = math.sqrt((va + vb) / (2.0 * math.pi * abs(x[q, RADIUS])))
        else:
            sa = va ** (1.0 / dim)
            sb = vb ** (1.0 / dim)
            sm = (va + vb) ** (1.0 / dim)
        hm[q] = (ma * h[a] / sa + mb * h[b] / sb) / mt * sm
    return x, u, m, rho, e, p, hm


def merge(particles, pairs, axisymmetric=False):
    """Merge the row pairs ``pairs`` (k, 2), disjoint, each pair of one material, into one
    particle each (module docstring).  Returns (removed ids, new ids)."""
    pairs = np.ascontiguousarray(pairs, dtype=np.int64).reshape(-1, 2)
    if pairs.shape[0] == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    s = particles
    if np.unique(pairs).size != pairs.size:
        raise ValueError("a particle appears in more than one merge pair")
    if np.any(s.material[pairs[:, 0]] != s.material[pairs[:, 1]]):
        raise ValueError("merge pairs must be of one material")
    x, u, m, rho, e, p, h = merged_state(s.position, s.velocity, s.mass, s.density,
                                         s.internal_energy, s.pressure, s.smoothing_length,
                                         pairs, bool(axisymmetric))
    heavier = np.where(s.mass[pairs[:, 0]] >= s.mass[pairs[:, 1]], pairs[:, 0], pairs[:, 1])
    values = {name: getattr(s, name)[heavier] for name in s.names()}
    values.update(position=x, velocity=u, mass=m, density=rho, internal_energy=e,
                  pressure=p, smoothing_length=h)
    return _replace(s, pairs.ravel(), values)


def split_rows(particles, gas_materials, reference_spacing, split_at, axisymmetric=False,
               offset=OFFSET):
    """Rows of the fluid particles of ``gas_materials`` with V > split_at dx^d (rings
    nearer the axis than ``offset`` times their spacing left out, as ``split`` asks)."""
    s = particles
    volume = particle_volume(s.position, s.mass, s.density, axisymmetric)
    gas = (s.kind == FLUID) & np.isin(s.material, np.asarray(gas_materials))
    big = gas & (volume > split_at * reference_spacing ** s.dim)
    if axisymmetric:
        big &= off_axis(s.position[:, RADIUS], volume ** (1.0 / s.dim), offset)
    return np.flatnonzero(big)


def merge_pairs(particles, gas_materials, reference_spacing, merge_at, axisymmetric=False):
    """Row pairs (k, 2) of mutual nearest fluid particles of one of ``gas_materials``,
    both with V < merge_at dx^d and within each other's support (|x_a - x_b| < h_a +
    h_b)."""
    s = particles
    volume = particle_volume(s.position, s.mass, s.density, axisymmetric)
    gas = (s.kind == FLUID) & np.isin(s.material, np.asarray(gas_materials))
    small = np.flatnonzero(gas & (volume < merge_at * reference_spacing ** s.dim))
    if small.size < 2:
        return np.zeros((0, 2), dtype=np.int64)
    x = np.ascontiguousarray(s.position[small])
    h = np.ascontiguousarray(s.smoothing_length[small])
    offsets, neighbours = find_neighbours(x, h, x, h)
    local = mutual_nearest_pairs(x, np.ascontiguousarray(s.material[small]), offsets,
                                 neighbours)
    return small[local]


def split_and_merge(particles, gas_materials, reference_spacing, axisymmetric=False,
                    split_at=None, merge_at=None, offset=OFFSET,
                    smoothing_ratio=SMOOTHING_RATIO):
    """One pass of events: split every gas particle above ``split_at`` dx^d, then merge the
    mutual nearest pairs below ``merge_at`` dx^d (defaults ``split_volume``/
    ``merge_volume``).  Returns the counts {"split": parents, "merged": pairs}."""
    dim = particles.dim
    split_at = split_volume(dim) if split_at is None else float(split_at)
    merge_at = merge_volume(dim) if merge_at is None else float(merge_at)
    check_thresholds(split_at, merge_at, dim)
    rows = split_rows(particles, gas_materials, reference_spacing, split_at, axisymmetric,
                      offset)
    split(particles, rows, axisymmetric, offset, smoothing_ratio)
    pairs = merge_pairs(particles, gas_materials, reference_spacing, merge_at, axisymmetric)
    merge(particles, pairs, axisymmetric)
    return {"split": int(rows.size), "merged": int(pairs.shape[0])}


class GasSplitMerge(Callback):
    """After every step, ``split_and_merge`` on the solver's particles, then
    ``solver.particles_changed()`` when an event happened.  Keeps the event totals (the
    events themselves follow from the particle state, which the checkpoint holds).

    ``follow_interface``: the reference volume dx^d is the mean volume of the water
    particles at the interface (``interface_volumes``; ``reference_spacing`` while there is
    no interface), so that the gas particles there keep within [0.5, 2] of the water's
    volume, the band the thresholds set (module docstring).  In plane 2D and 3D the
    water's volumes hardly change (it is weakly compressible) and this is about the
    lattice's dx^d; in (r, z) the meridian area of a water ring falls as the ring moves
    out (its volume 2 pi r A is kept): next to a bubble of radius R it is about
    dx^2 R0/R, so against a fixed dx^2 the gas there would reach 2 R/R0 times the water's
    area before it splits."""

    name = "gas-split-merge"

    def __init__(self, solver, gas_materials, reference_spacing, split_at=None,
                 merge_at=None, offset=OFFSET, smoothing_ratio=SMOOTHING_RATIO,
                 follow_interface=False):
        self.solver = solver
        self.follow_interface = bool(follow_interface)
        self.gas_materials = np.atleast_1d(np.asarray(gas_materials, dtype=np.int64))
        self.reference_spacing = float(reference_spacing)
        dim = solver.particles.dim
        self.split_at = split_volume(dim) if split_at is None else float(split_at)
        self.merge_at = merge_volume(dim) if merge_at is None else float(merge_at)
        check_thresholds(self.split_at, self.merge_at, dim)
        self.offset = float(offset)
        self.smoothing_ratio = float(smoothing_ratio)
        self.totals = {"split": 0, "merged": 0}

    def due(self, loop):
        return True

    def reference(self):
        """The reference spacing dx of the thresholds now (class docstring)."""
        if not self.follow_interface:
            return self.reference_spacing
        volumes = interface_volumes(self.solver.particles, self.gas_materials,
                                    self.solver.config.axisymmetric)
        if volumes is None:
            return self.reference_spacing
        return volumes[1] ** (1.0 / self.solver.particles.dim)

    def __call__(self, loop):
        counts = split_and_merge(self.solver.particles, self.gas_materials,
                                 self.reference(), self.solver.config.axisymmetric,
                                 self.split_at, self.merge_at, self.offset,
                                 self.smoothing_ratio)
        if counts["split"] or counts["merged"]:
            for key, value in counts.items():
                self.totals[key] += value
            self.solver.particles_changed()

    def get_state(self):
        return dict(self.totals)

    def summary(self):
        """summary.json's "gas-split-merge": the parents split and the pairs merged."""
        return dict(self.totals)

    def set_state(self, state):
        self.totals = {"split": int(state.get("split", 0)), "merged": int(state.get("merged", 0))}
