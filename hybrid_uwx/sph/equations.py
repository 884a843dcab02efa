"""The delta-SPH right-hand side: continuity, momentum, energy (numba pair loops).

For each fluid particle i, with V_j = m_j / rho_j, grad_i W_ij the kernel gradient at the
symmetric smoothing length h_ij = (h_i + h_j)/2 and L_i the renormalisation matrix:

* continuity (Antuono et al. 2010, CPC 181:532; Marrone et al. 2011, CMAME 200:1526), with
  the corrected velocity divergence and the delta-SPH diffusive term built on the
  renormalised density gradient <grad rho>^L:
      drho_i/dt = -rho_i sum_j (u_j - u_i) . L_i grad_i W_ij V_j
                  + delta h_ij c_ij sum_j psi_ij . grad_i W_ij V_j,
      psi_ij = 2 (rho_j - rho_i) (x_j - x_i)/|x_j - x_i|^2 - (<grad rho>^L_i + <grad rho>^L_j)
  applied between particles of the same material only, so no mass diffuses across an
  interface.  How: the pair term is skipped when material[j] != material[i], and
  <grad rho>^L (``operators.renormalised_gradients``) sums own-material neighbours only.
  Why: across a material interface the density jumps at equal pressure (TNT products at
  1630 kg/m^3 against water at 1000, and any ratio later), so psi_ij would be a large
  spurious "gradient" driving mass from the dense to the light side: it would change
  both materials' pressures, smear the interface, and move mass between EOSs (docs/theory.md
  3.3, multiphase practice).  The term exists to damp high-frequency noise within one
  continuum, which needs no cross-material pairs; c_ij = (c_i + c_j)/2 is the local sound
  speed (compressible multiphase practice) so the term scales with each material's own
  stiffness;
* momentum, the delta-SPH pressure form plus Monaghan (1992) artificial viscosity:
      du_i/dt = -(1/rho_i) sum_j (p_i + p_j) grad_i W_ij V_j - sum_j m_j Pi_ij grad_i W_ij + g
      Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij  if u_ij . x_ij < 0, else 0,
      mu_ij = h_ij u_ij . x_ij / (|x_ij|^2 + 0.01 h_ij^2);
* energy, the work of the same pressure and viscous forces (so that internal plus kinetic
  energy is conserved by the semi-discrete pair sums):
      de_i/dt = (1/(2 rho_i)) sum_j (p_i + p_j) u_ij . grad_i W_ij V_j
                + (1/2) sum_j m_j Pi_ij u_ij . grad_i W_ij.

With ``corrected_force`` (``pressure_force = "corrected"``, the UNDEX cases' default) the
pressure force and its work use the renormalisation matrices of both particles,
      du_i/dt = -(1/rho_i) sum_j (p_i L_i + p_j L_j) grad_i W_ij V_j + viscosity,
      de_i/dt = (p_i/rho_i) sum_j u_ij . L_i grad_i W_ij V_j + viscous heating:
the pair term is still antisymmetric (momentum is conserved), the energy equation is still
its exact work (energy is conserved), its pressure work is -(p_i/rho_i) times the
corrected divergence of the continuity (so the expansion follows p dV), and a linear
pressure field gets its exact gradient on a lattice.  The standard sum gives that gradient
times m = -sum_j (x_j - x_i)_x d_x W_ij V_j, which is 0.974 in 2D and 0.979 in 3D at
h = 1.3 dx (Wendland C2), so sound runs at sqrt(m) c0, 1.1-1.3 % slow
(``tests/test_corrected_force.py``).  Images take their source's reflected S L S and wall
ghosts the L interpolated at their mirror point, reflected (``SPHSolver._evaluate``), so a
uniform pressure stays balanced at walls and axes.  Cost: nine more loads per pair.

The same loop also sums the delta+ shifting vector of Sun et al. 2017 (CMAME 315:25),
sum_j [1 + R (W_ij / W(dx_i))^4] grad_i W_ij V_j (n = 4), so shifting needs no extra
pair pass; it is summed only when ``want_shift`` is set.

Two-phase runs (``gradient_material``, the gas of the bubble cases): the particles of the
light phase take the pressure force in gradient form over the pair density,
      du_i/dt = -sum_j (p_j - p_i) L_i grad_i W_ij V_j / rho_ij,  rho_ij = (rho_i + rho_j)/2,
with its work (p_i/rho_i) sum_j u_ij . L_i grad_i W_ij V_j and no hoop force in (r, z);
the dense phase keeps the forms above.  Why: at a gas-water interface the pressure is
continuous but its gradient jumps by the density ratio (grad p / rho is the one
acceleration both sides share); the sum form over the water neighbours hands the gas the
water's slope, and divided by the gas density that is an acceleration up to rho_w/rho_g
too large (at t = 0 of the 3 MPa bubble the gas next to the wall got 13 times the wall's
acceleration, and the gas broke up within ten milliseconds).  Over rho_ij the pair with a
water particle gives the gas an acceleration of the water's order, and between gas
particles the term is the corrected gradient, 0 for a uniform pressure on any
arrangement.  Keeping the sum form for the gas-gas pairs does not work: near the
interface their one-sided sums push the gas out as at a free surface.  The cost: the
gas-water pair forces are no longer equal and opposite, so momentum is conserved up to
the gas's share of the interface pairs.  In the same runs the continuity treats a pair of
particles of two materials as the Riemann continuity does, 2 rho_a (u_a - u*) . L_a
grad W V_b, with the acoustic interface velocity u* = (Z_a u_a + Z_b u_b)/(Z_a + Z_b),
Z = rho c: the pair's divergence term is weighted by 2 Z_b/(Z_a + Z_b)
(``pair_terms.interface_weight``).  For a gas particle next to water that is about 2:
the water is a moving wall to it, and the factor 2 extrapolates the gas's own velocity
field to the neighbour (the interface at the pair's midpoint), where the plain sum
averages the two phases' velocity gradients over the kernel and the gas next to the
water expands too little (its divergence is 2 Rdot/R in a 2D bubble, the water's 0).
For water next to gas it is about 0 (Z_g/Z_w is 0.02 at the start of the 3 MPa bubble):
with the gas's full weight the water layer in contact with the gas lost density and went
into tension while the gas behind it was at several times its pressure (2D bubble at
15 ms: 0.17 MPa against 1.54, docs/bubble.md).  The gas still sees the water approach
and recede, so the phases stay in contact; leaving the water out of the gas's divergence
altogether breaks the bubble up within 20 ms.

Tensile-instability control (``SPHConfig.tensile_control``, Sun et al. 2018, Comput.
Phys. Commun. 224:63): where a particle of a sum-form material is in tension (its pressure
above the background negative) and lies inside the fluid (free-surface indicator above
``shifting.LAMBDA_SURFACE``), its pressure force takes the difference form
      du_i/dt = -sum_j (p_j - p_i) grad_i W_ij V_j / rho_i
(the corrected and ring forms likewise, with -p_i in place of p_i): the sum form between
two particles in tension attracts them, and the particles of a region in tension pair up
and open voids (Swegle et al. 1995); the difference form is 0 for a uniform pressure of
either sign.  The solver hands the pair loops the pressure each particle puts into its own
side of the pair (``p_self``: -p_i there, p_i elsewhere).  Free-surface particles keep the
sum form, which stands for the background pressure beyond them.  The cost is momentum
conservation in the regions in tension (the pair forces there are not opposite).

Every pair contribution is computed from (x_i - x_j), which is exactly antisymmetric, so
the momentum sum over all particles cancels to round-off (but for the gradient form and
the tensile-instability control above).

Each of these pair terms is one function of ``pair_terms``; this module holds the two
traversals that sum them: ``fluid_rates`` (each target sums its own list) and
``fluid_rates_pairs`` (each pair of targets once, added to both: the solver's, in
Cartesian and (r, z) runs; ``tests/test_pair_once.py`` checks the two against each other).
"""
import numpy as np
from numba import njit, prange

from .kernels import kernel_value
from .pair_terms import (MU, NO_RATES, FluidSources, RateParameters, add_rates,
                         add_rates_to_row, fluid_pair, fluid_particle, inverse_radius,
                         matrix9, other_rates, own_rates, pair_geometry, rate_columns,
                         rates_of_row, store_rates)


@njit(cache=True, parallel=True)
def fluid_rates(targets, offsets, neighbours, x, v, rho, inv_rho, mass, volume, p, p_self, c,
                h, material, correction, source_correction, corrected_force, grad_rho,
                grad_rho_self, dim, alpha, beta, delta, gravity, inv_w_dx, shift_r, want_shift,
                axisym, axis_floor, gradient_material, drho, dv, de, shift_sum, max_mu):
    """Fill drho (nt,), dv (nt, 3), de (nt,), shift_sum (nt, 3), max_mu (nt,) for the
    targets, each target summing its own list.  Every array but ``correction`` (nt, 3, 3),
    the targets' L, and ``inv_w_dx`` (nt,), 1/W(dx_t, h_t), is indexed by source (images
    and wall ghosts included): ``inv_rho`` is 1/rho, ``volume`` the weight V_j = m_j/rho_j
    (the meridian area A_j in (r, z)), ``mass`` the mass of the artificial viscosity (the
    areal mass rho_j A_j in (r, z)), ``source_correction`` every source's L (used with
    ``corrected_force``), ``p_self`` the pressure each source puts into its own side of
    a pair (``p``, or -p under the tensile-instability control), ``grad_rho`` (N, 3) <grad rho>^L, where ``grad_rho_self`` says
    which sources have their own (wall ghosts take the target's).  ``axisym``: the (r, z)
    ring form of ``sph.axisymmetric``, 1/r_i floored at ``axis_floor`` h_i.  The pair
    terms are those of ``pair_terms``, as in ``fluid_rates_pairs``."""
    src = FluidSources(x, v, rho, inv_rho, mass, volume, p, p_self, c, h, material, grad_rho,
                       grad_rho_self)
    par = RateParameters(dim, alpha, beta, delta, shift_r, want_shift, corrected_force,
                         axisym, axis_floor, gradient_material)
    for t in prange(targets.shape[0]):
        _target_rates(t, targets, offsets, neighbours, src, par, correction, source_correction,
                      inv_w_dx, gravity, drho, dv, de, shift_sum, max_mu)


# The loop bodies are plain (not parallel) functions called from the parallel loops: the
# terms inline into them, out of sight of the parallel passes' array analysis (which takes
# tuples for array shapes).  They allocate nothing and run without the runtime's reference
# counting (``_nrt=False``), which would otherwise count every array handed to a term
# inside a tuple on every pair (measured: the loop at half speed)
@njit(cache=True, fastmath={"contract", "arcp"}, _nrt=False)
def _target_rates(t, targets, offsets, neighbours, src, par, correction, source_correction,
                  inv_w_dx, gravity, drho, dv, de, shift_sum, max_mu):
    """Target t's rates from its own list."""
    i = targets[t]
    own = fluid_particle(src, i, matrix9(correction, t), inv_w_dx[t],
                         inverse_radius(src, i, par))
    sums = NO_RATES
    mu_max = 0.0
    for s in range(offsets[t], offsets[t + 1]):
        j = neighbours[s]
        dx, r2, h_ab, w, f = pair_geometry(own.x, own.h, src.x, src.h, j, par.dim)
        if f != 0.0:
            pair = fluid_pair(own, src, j, dx, r2, h_ab, w, f, source_correction, j,
                              par.corrected_force, par)
            sums = add_rates(sums, own_rates(pair, own, src, j, par))
            mu_max = max(mu_max, -pair.mu)
    store_rates(t, own, sums, mu_max, gravity, par, drho, dv, de, shift_sum, max_mu)


# ----------------------------------------------------------------------------------------
# The same rates, each pair evaluated once
#
# Every pair term is built from quantities that are symmetric in the pair (r, h_ij, W, the
# grad factor f, mu_ij, c_ij, rho_ij, Pi_ij) and from the antisymmetric dx, grad W and
# u_ij, so the contribution of a pair to its second particle follows from the one to its
# first (``pair_terms.other_rates``) at the cost of the accumulation and the few products
# that differ (L_j grad W, the weights of the second particle).  The loop below therefore
# visits a pair of fluid targets once, from the one with the smaller target index, and
# adds to both; a source that is not a target (a periodic or mirror image, a wall ghost)
# gets nothing and is visited from its target as before.  Scatter without races: the
# targets are cut into consecutive chunks, each at least as long as the reach of its
# targets' lists (the largest target index a chunk's pairs write to lies below the start
# of the next-but-one chunk), and the even chunks run in parallel, then the odd ones.  The
# chunks depend only on the lists, not on the thread count, so every sum is taken in the
# same order on any number of threads: the answer does not depend on the thread count
# (``neighbours.pair_chunks``).  Requires symmetric lists (j in the list of i if and only
# if i in the list of j), which the pair criterion |x_i - x_j| < h_i + h_j gives
# (``neighbours``).

@njit(cache=True, parallel=True)
def inverse_kernel_values(r, h, dim):
    """1 / W(r_t, h_t) for each t (the shifting weight's reference W(dx))."""
    out = np.empty(r.shape[0])
    for t in prange(r.shape[0]):
        out[t] = 1.0 / kernel_value(r[t], h[t], dim)
    return out


@njit(cache=True, parallel=True)
def fluid_rates_pairs(targets, target_of, starts, offsets, neighbours, x, v, rho, inv_rho,
                      mass, volume, p, p_self, c, h, material, correction, source_correction,
                      corrected_force, grad_rho, grad_rho_self, dim, alpha, beta, delta,
                      gravity, inv_w_dx, shift_r, want_shift, axisym, axis_floor,
                      gradient_material, drho, dv, de, shift_sum, max_mu):
    """The rates of ``fluid_rates`` (same arguments and outputs, plus ``target_of``, which
    maps a source to its target index or -1, and the chunks ``starts`` of ``pair_chunks``),
    each pair of targets evaluated once and added to both (``pair_terms.own_rates`` and
    ``other_rates``); in (r, z) as in Cartesian runs.  The second target's L_j is its own
    row of ``correction``; a source that is not a target takes ``source_correction``."""
    nt = targets.shape[0]
    nchunk = starts.shape[0] - 1
    src = FluidSources(x, v, rho, inv_rho, mass, volume, p, p_self, c, h, material, grad_rho,
                       grad_rho_self)
    par = RateParameters(dim, alpha, beta, delta, shift_r, want_shift, corrected_force,
                         axisym, axis_floor, gradient_material)
    # each target's sums in one row (``pair_terms.rate_columns``)
    acc = np.zeros((nt, rate_columns(axisym, want_shift)))
    inv_r = np.zeros(nt)
    if axisym:
        for t in prange(nt):
            inv_r[t] = inverse_radius(src, targets[t], par)
    for phase in range(2):
        for kk in prange((nchunk - phase + 1) // 2):
            _chunk_rates(2 * kk + phase, starts, targets, target_of, offsets, neighbours, src,
                         par, correction, source_correction, inv_w_dx, inv_r, acc)
    for k in prange(nchunk):
        _store_rows(k, starts, targets, src, par, correction, inv_w_dx, inv_r, acc, gravity,
                    drho, dv, de, shift_sum, max_mu)


@njit(cache=True, fastmath={"contract", "arcp"}, _nrt=False)
def _chunk_rates(k, starts, targets, target_of, offsets, neighbours, src, par, correction,
                 source_correction, inv_w_dx, inv_r, acc):
    """The pairs of chunk k, each from its smaller target index, into the rows ``acc``."""
    for t in range(starts[k], starts[k + 1]):
        own = fluid_particle(src, targets[t], matrix9(correction, t), inv_w_dx[t], inv_r[t])
        sums = NO_RATES
        mu_max = 0.0
        for s in range(offsets[t], offsets[t + 1]):
            j = neighbours[s]
            tj = target_of[j]
            if tj >= 0 and tj <= t:
                continue        # visited from tj (or the particle itself)
            both = tj >= 0
            if both:
                l_matrices, l_row, use_l = correction, tj, True
            else:
                l_matrices, l_row, use_l = source_correction, j, par.corrected_force
            dx, r2, h_ab, w, f = pair_geometry(own.x, own.h, src.x, src.h, j, par.dim)
            if f == 0.0:
                continue
            pair = fluid_pair(own, src, j, dx, r2, h_ab, w, f, l_matrices, l_row, use_l, par)
            sums = add_rates(sums, own_rates(pair, own, src, j, par))
            mu_max = max(mu_max, -pair.mu)
            if both:
                rates_j = other_rates(pair, own, src, j, inv_w_dx[tj], inv_r[tj], par)
                add_rates_to_row(acc, tj, rates_j, -pair.mu, par)
        add_rates_to_row(acc, t, sums, mu_max, par)


@njit(cache=True, fastmath={"contract", "arcp"}, _nrt=False)
def _store_rows(k, starts, targets, src, par, correction, inv_w_dx, inv_r, acc, gravity, drho,
                dv, de, shift_sum, max_mu):
    """The rates of chunk k's targets from their rows of the pair-once sums."""
    for t in range(starts[k], starts[k + 1]):
        own = fluid_particle(src, targets[t], matrix9(correction, t), inv_w_dx[t], inv_r[t])
        store_rates(t, own, rates_of_row(acc, t, par), acc[t, MU], gravity, par, drho, dv, de,
                    shift_sum, max_mu)
