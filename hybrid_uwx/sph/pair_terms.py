"""The pair terms of the SPH right-hand side and of the renormalisation pass, each written
once, as numba functions inlined into both traversals of every pair loop: the per-target
ones (``equations.fluid_rates``, ``operators.renormalised_gradients``: each target sums
its own list) and the pair-once ones (``equations.fluid_rates_pairs``, ``operators.
renormalised_gradients_pairs``: each pair of targets visited once, adding to both).

The physics of each term, and its source, is stated in ``equations`` (continuity with the
delta-SPH term, pressure force, Monaghan viscosity, energy, delta+ shifting),
``sph.axisymmetric`` (the (r, z) ring form) and ``operators`` (renormalisation); each
function below states the formula it evaluates.

A pair (a, b) is seen from its own particle a: dx = x_a - x_b, g = grad_a W_ab = f dx
with f = (dW/dr)/r at h_ab = (h_a + h_b)/2, du = u_a - u_b, and L_a g, L_b g.  Seen from
b, these vectors change sign and L_a g, L_b g trade places, while r, h_ab, W, f, du . g,
du . dx, mu_ab, Pi_ab and c_ab do not, and the delta-SPH pair term changes sign
(``FluidPair``).  ``side_rates`` gives a's rates from the pair; the pair-once traversal
calls it a second time with the vectors reversed and the particles' roles swapped
(``other_rates``), so each term is one formula for both particles.  The renormalisation
terms are the same seen from either particle (``renormalisation_pair``), and each side
adds them times the other particle's volume.

Vectors are 3-tuples (unused components zero), 3x3 matrices 9-tuples by rows: they live
in registers, which lets a traversal hold its target's data across the target's pair
loop (the compiler cannot hoist array loads there, the output arrays might alias them).
"""
import math
from collections import namedtuple

from numba import njit

from .kernels import kernel_and_gradient_factor

ZERO3 = (0.0, 0.0, 0.0)
ZERO9 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

# ---------------------------------------------------------------------------------------
# small vectors


@njit(inline="always")
def row3(a, i):
    """Row i of an (n, 3) array."""
    return (a[i, 0], a[i, 1], a[i, 2])


@njit(inline="always")
def matrix9(a, i):
    """Matrix i of an (n, 3, 3) array, by rows."""
    return (a[i, 0, 0], a[i, 0, 1], a[i, 0, 2], a[i, 1, 0], a[i, 1, 1], a[i, 1, 2],
            a[i, 2, 0], a[i, 2, 1], a[i, 2, 2])


@njit(inline="always")
def plus(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(inline="always")
def minus(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(inline="always")
def scaled(s, a):
    return (s * a[0], s * a[1], s * a[2])


@njit(inline="always")
def negated(a):
    return (-a[0], -a[1], -a[2])


@njit(inline="always")
def plus_scaled(a, s, b):
    """a + s b."""
    return (a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2])


@njit(inline="always")
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(inline="always")
def times(m, a):
    """The matrix m (9-tuple by rows) times the vector a."""
    return (m[0] * a[0] + m[1] * a[1] + m[2] * a[2],
            m[3] * a[0] + m[4] * a[1] + m[5] * a[2],
            m[6] * a[0] + m[7] * a[1] + m[8] * a[2])


@njit(inline="always")
def add_to_row(acc, row, column, a):
    """acc[row, column:column + 3] += a."""
    acc[row, column] += a[0]
    acc[row, column + 1] += a[1]
    acc[row, column + 2] += a[2]


@njit(inline="always")
def row_slice3(acc, row, column):
    return (acc[row, column], acc[row, column + 1], acc[row, column + 2])


# ---------------------------------------------------------------------------------------
# the kernel of a pair


@njit(inline="always")
def pair_kernel(dx, h_a, h_b, dim):
    """(r^2, h_ab, W_ab, f_ab) of the pair with dx = x_a - x_b, at h_ab = (h_a + h_b)/2, so
    that grad_a W_ab = f dx.  f = 0 beyond the support and for coincident particles (no
    direction: the traversals skip the pair)."""
    r2 = dot(dx, dx)
    if r2 == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    h_ab = 0.5 * (h_a + h_b)
    w, f = kernel_and_gradient_factor(math.sqrt(r2), 1.0 / h_ab, dim)
    return r2, h_ab, w, f


@njit(inline="always")
def pair_geometry(own_x, own_h, x, h, j, dim):
    """(dx, r^2, h_ab, W_ab, f_ab) of a target at ``own_x`` with smoothing length ``own_h``
    and source j (``pair_kernel``); the traversals skip the pair where f = 0."""
    dx = minus(own_x, row3(x, j))
    r2, h_ab, w, f = pair_kernel(dx, own_h, h[j], dim)
    return dx, r2, h_ab, w, f


# ---------------------------------------------------------------------------------------
# the rates (``equations``)

# the source fields of the rates loops (every source: targets, images, wall ghosts)
# (p_self: the pressure a particle puts into its own side of a pair's force, ``side_rates``)
FluidSources = namedtuple("FluidSources", "x v rho inv_rho mass volume p p_self c h material "
                          "grad_rho has_grad")
# the scheme's switches and coefficients
RateParameters = namedtuple("RateParameters", "dim alpha beta delta shift_r want_shift "
                            "corrected_force axisym axis_floor gradient_material")
# a target's data, held across its pair loop: x, v, grad_rho 3-tuples, correction its L
# (9-tuple), inv_w_dx 1/W(dx, h), inv_r the floored 1/r of (r, z) runs (0 in Cartesian)
FluidParticle = namedtuple("FluidParticle", "x v rho inv_rho p p_self c h grad_rho material "
                           "mass volume correction inv_w_dx inv_r")
# a pair seen from its own particle a (module docstring): W, g = grad_a W_ab, du = u_a - u_b,
# du_g = du . g, l_own_g = L_a g, l_other_g = L_b g, mu_ab, Pi_ab, and the delta-SPH pair
# term diffusion = delta h_ab c_ab psi_ab . g (minus itself seen from b)
FluidPair = namedtuple("FluidPair", "w g du du_g l_own_g l_other_g mu pi_ab diffusion")
# one particle's sums: the acceleration, the density rate (the corrected divergence term
# rho_a (u_ab . L_a g) V_b and the delta-SPH term), the energy rate, and in (r, z) the
# pair divergence of the standard ring force (flow), the hoop sums S (radial, axial); the
# delta+ shifting sum
Rates = namedtuple("Rates", "force drho work flow hoop shift")

NO_RATES = Rates(ZERO3, 0.0, 0.0, 0.0, (0.0, 0.0), ZERO3)


@njit(inline="always")
def inverse_radius(src, i, par):
    """1/r_i floored at axis_floor h_i next to the axis in (r, z) runs (``sph.
    axisymmetric``), 0 in Cartesian ones."""
    if par.axisym:
        return 1.0 / max(src.x[i, 0], par.axis_floor * src.h[i])
    return 0.0


@njit(inline="always")
def fluid_particle(src, i, correction, inv_w_dx, inv_r):
    """Source i's data as a target (``FluidParticle``)."""
    return FluidParticle(row3(src.x, i), row3(src.v, i), src.rho[i], src.inv_rho[i], src.p[i],
                         src.p_self[i], src.c[i], src.h[i], row3(src.grad_rho, i), src.material[i],
                         src.mass[i], src.volume[i], correction, inv_w_dx, inv_r)


@njit(inline="always")
def monaghan_mu(h_ab, du_dx, r2):
    """mu_ab = h_ab min(u_ab . x_ab, 0) / (|x_ab|^2 + 0.01 h_ab^2) (Monaghan 1992): the
    approaching pairs only, without a branch."""
    return h_ab * min(du_dx, 0.0) / (r2 + 0.01 * h_ab * h_ab)


@njit(inline="always")
def monaghan_pi(mu, c_ab, rho_ab, alpha, beta):
    """Pi_ab = (-alpha c_ab mu_ab + beta mu_ab^2) / rho_ab (Monaghan 1992), symmetric in
    the pair; 0 for separating pairs (mu = 0)."""
    return (-alpha * c_ab * mu + beta * mu * mu) / rho_ab


@njit(inline="always")
def density_gradient_sum(grad_own, src, j):
    """<grad rho>^L_a + <grad rho>^L_b, the target's own gradient twice where source j has
    none of its own (a wall ghost)."""
    if src.has_grad[j]:
        return plus(grad_own, row3(src.grad_rho, j))
    return scaled(2.0, grad_own)


@njit(inline="always")
def density_diffusion(delta, h_ab, c_ab, f, rho_own, rho_other, gradient_sum, g):
    """delta h_ab c_ab psi_ab . grad_a W_ab, psi_ab = 2 (rho_b - rho_a) (x_b - x_a)/r^2
    - (<grad rho>^L_a + <grad rho>^L_b) (Antuono et al. 2010; Marrone et al. 2011), with
    (x_b - x_a) . grad_a W_ab = -f r^2.  Seen from b it changes sign (psi_ba = psi_ab,
    grad_b W_ba = -grad_a W_ab)."""
    return delta * h_ab * c_ab * (-2.0 * f * (rho_other - rho_own) - dot(gradient_sum, g))


@njit(inline="always")
def fluid_pair(own, src, j, dx, r2, h_ab, w, f, l_matrices, l_row, use_l, par):
    """The ``FluidPair`` of the target ``own`` and source j, in reach (``pair_geometry``
    gives dx, r^2, h_ab, W and f).  L_b is row ``l_row`` of ``l_matrices`` where
    ``use_l``, else zero.  The delta-SPH term acts between particles of the same material
    only (``equations``)."""
    g = scaled(f, dx)
    du = minus(own.v, row3(src.v, j))
    l_other = matrix9(l_matrices, l_row) if use_l else ZERO9
    mu = monaghan_mu(h_ab, dot(du, dx), r2)
    c_ab = 0.5 * (own.c + src.c[j])
    rho_j = src.rho[j]
    pi_ab = monaghan_pi(mu, c_ab, 0.5 * (own.rho + rho_j), par.alpha, par.beta)
    diffusion = 0.0
    if par.delta > 0.0 and src.material[j] == own.material:
        diffusion = density_diffusion(par.delta, h_ab, c_ab, f, own.rho, rho_j,
                                      density_gradient_sum(own.grad_rho, src, j), g)
    return FluidPair(w, g, du, dot(du, g), times(own.correction, g), times(l_other, g), mu,
                     pi_ab, diffusion)


@njit(inline="always")
def standard_pressure(p_own, p_other, inv_rho_own, vol_other):
    """The delta-SPH pressure force on a as -P grad_a W_ab, with its work
    (1/2) P u_ab . grad_a W_ab: P = (p_a + p_b) V_b / rho_a (``equations``)."""
    return (p_own + p_other) * vol_other * inv_rho_own


@njit(inline="always")
def ring_pressure(p_own, p_other, weight, inv_rho_own, vol_other, du_g):
    """The variational ring force on a as -P grad_a W_ab, P = (w_ab p_a + p_b) A_b / rho_a,
    w_ab = |r_b| / r_a, and its pair divergence -w_ab u_ab . grad_a W_ab A_b (D_a less the
    hoop term; the work is taken in ``store_rates``) (``sph.axisymmetric``)."""
    return (weight * p_own + p_other) * inv_rho_own * vol_other, -weight * du_g * vol_other


@njit(inline="always")
def corrected_pressure(p_own, p_other, weight, inv_rho_own, vol_other, l_own_g, l_other_g,
                       du):
    """The corrected pressure force on a, -(w_ab p_a L_a + p_b L_b) grad_a W_ab V_b / rho_a,
    and its work w_ab p_a / rho_a u_ab . L_a grad_a W_ab V_b (``equations``; w_ab = 1 in
    Cartesian runs, |r_b| / r_a in (r, z), ``sph.axisymmetric``)."""
    wp = weight * p_own * inv_rho_own * vol_other
    po = p_other * inv_rho_own * vol_other
    force = (-(wp * l_own_g[0] + po * l_other_g[0]), -(wp * l_own_g[1] + po * l_other_g[1]),
             -(wp * l_own_g[2] + po * l_other_g[2]))
    return force, wp * dot(du, l_own_g)


@njit(inline="always")
def gradient_pressure(p_own, p_other, rho_own, rho_other, vol_other, l_own_g, du):
    """The pressure force on a by the corrected gradient over the pair density,
    -(p_b - p_a) L_a grad_a W_ab V_b / rho_ab with rho_ab = (rho_a + rho_b)/2 (0 for a
    uniform pressure on any particle arrangement, exact for a linear one within a phase;
    ``equations``: the light phase of a two-phase run), and its work
    p_a / rho_a u_ab . L_a grad_a W_ab V_b (the p dV of the corrected divergence)."""
    k = 2.0 * (p_other - p_own) * vol_other / (rho_own + rho_other)
    force = (-k * l_own_g[0], -k * l_own_g[1], -k * l_own_g[2])
    return force, p_own / rho_own * vol_other * dot(du, l_own_g)


@njit(inline="always")
def monaghan_viscosity(pi_ab, mass_other, geometric):
    """The Monaghan viscous force on a as -Q grad_a W_ab, with its heating
    (1/2) Q u_ab . grad_a W_ab: Q = m_b Pi_ab (Monaghan 1992), in (r, z) with m_b the areal
    mass rho_b A_b and the pair weight ``geometric`` (r_a + |r_b|) / (2 r_a)
    (``sph.axisymmetric``; 1 in Cartesian runs).  The bulk viscosity enters as pressure
    (``sph.solver``)."""
    return pi_ab * mass_other * geometric


@njit(inline="always")
def shifting_weight(w, inv_w_dx_own, shift_r):
    """1 + R (W_ab / W(dx_a))^4, the delta+ shifting weight (Sun et al. 2017, n = 4)."""
    wr = w * inv_w_dx_own
    wr2 = wr * wr
    return 1.0 + shift_r * wr2 * wr2


@njit(inline="always")
def ring_factors(r_own, r_other, inv_r_own, g, vol_other):
    """(r, z) factors of the pair (``sph.axisymmetric``): the pressure weight |r_b| / r_a,
    the viscosity's (r_a + |r_b|) / (2 r_a), and the pair's terms of the hoop sums
    (|r_b| - r_a) grad_a W_ab A_b (radial, axial components)."""
    dr = (r_other - r_own) * vol_other
    return r_other * inv_r_own, 0.5 * (r_own + r_other) * inv_r_own, (dr * g[0], dr * g[1])


@njit(inline="always")
def interface_weight(rho_own, c_own, rho_other, c_other):
    """The factor of a cross-phase pair's divergence term in two-phase runs,
    2 Z_b / (Z_a + Z_b) with Z = rho c: u_a - u* = Z_b (u_a - u_b) / (Z_a + Z_b) for the
    acoustic interface velocity u* = (Z_a u_a + Z_b u_b) / (Z_a + Z_b) of the pair, and
    the 2 of the Riemann continuity 2 rho_a (u_a - u*) . L_a grad W V_b (``equations``).
    About 2 for a gas particle next to water (the water a moving wall to it), about 0
    for water next to gas."""
    z_own = rho_own * c_own
    z_other = rho_other * c_other
    return 2.0 * z_other / (z_own + z_other)


@njit(inline="always")
def side_rates(pair, g, du, l_own_g, l_other_g, diffusion, rho_own, rho_other, p_own,
               p_self_own, p_other, c_own, c_other, inv_rho_own, vol_other, mass_other, r_own,
               r_other, inv_r_own, inv_w_dx_own, material_own, material_other, par):
    """Particle a's ``Rates`` from the pair (a, b): g, du, L_a g, L_b g and the delta-SPH
    term seen from a, the other terms from ``pair`` (symmetric); r_a, |r_b| and the
    floored 1/r_a in (r, z).  Continuity: rho_a (u_ab . L_a g) V_b (-rho_a times the
    corrected divergence term, weighted by ``interface_weight`` between two materials of a
    two-phase run) and the delta-SPH term times V_b; momentum and energy: the pressure
    force (standard, ring or corrected; the gradient form on particles of
    ``par.gradient_material``) and the Monaghan viscosity with their work; shifting: the
    delta+ sum.  The sum forms (standard, ring, corrected) take a's pressure as
    ``p_self_own``: p_a, or -p_a where the solver's tensile-instability control turns a's
    pair force into the difference form (``SPHConfig.tensile_control``)."""
    weight = 1.0
    geometric = 1.0
    hoop = (0.0, 0.0)
    if par.axisym:
        weight, geometric, hoop = ring_factors(r_own, r_other, inv_r_own, g, vol_other)
    # the forces along grad W are summed before the product with it
    viscous = monaghan_viscosity(pair.pi_ab, mass_other, geometric)
    # two-phase runs: across the interface the other side moves at the acoustic interface
    # velocity, in the continuity and in the p dV work of the gradient form (``equations``)
    # under the tensile-instability control (p_self = -p) the pressure takes the plain
    # difference form: weight 1, on L_a under the corrected force, and in (r, z) no hoop
    # force (``store_rates``), so that a uniform pressure exerts no force
    pressure_weight = weight
    if p_self_own != p_own:
        pressure_weight = 1.0
    cross = 1.0
    if par.gradient_material >= 0 and material_own != material_other:
        cross = interface_weight(rho_own, c_own, rho_other, c_other)
    flow = 0.0
    if material_own == par.gradient_material:
        force, work = gradient_pressure(p_own, p_other, rho_own, rho_other, vol_other, l_own_g,
                                        du)
        force = plus_scaled(force, -viscous, g)
        work = cross * work + 0.5 * viscous * pair.du_g
    elif par.corrected_force:
        if p_self_own != p_own:
            # the difference form on a's correction, -(p_b - p_a) L_a g V_b / rho_a, with
            # the p dV work of the corrected divergence
            force, work = corrected_pressure(-p_own, p_other, 1.0, inv_rho_own, vol_other,
                                             l_own_g, l_own_g, du)
            work = -work
        else:
            force, work = corrected_pressure(p_own, p_other, weight, inv_rho_own, vol_other,
                                             l_own_g, l_other_g, du)
        force = plus_scaled(force, -viscous, g)
        work += 0.5 * viscous * pair.du_g
    elif par.axisym:
        pressure, flow = ring_pressure(p_self_own, p_other, pressure_weight, inv_rho_own,
                                       vol_other, pair.du_g)
        flow *= weight / pressure_weight     # the divergence keeps w_ab
        force = scaled(-(pressure + viscous), g)
        work = 0.5 * viscous * pair.du_g
    else:
        along = standard_pressure(p_self_own, p_other, inv_rho_own, vol_other) + viscous
        force = scaled(-along, g)
        work = 0.5 * along * pair.du_g
    shift = ZERO3
    if par.want_shift:
        shift = scaled(shifting_weight(pair.w, inv_w_dx_own, par.shift_r) * vol_other, g)
    divergence = cross * rho_own * dot(du, l_own_g)
    return Rates(force, (divergence + diffusion) * vol_other, work, flow, hoop, shift)


@njit(inline="always")
def own_rates(pair, own, src, j, par):
    """The target's rates from its pair with source j."""
    return side_rates(pair, pair.g, pair.du, pair.l_own_g, pair.l_other_g, pair.diffusion,
                      own.rho, src.rho[j], own.p, own.p_self, src.p[j], own.c, src.c[j],
                      own.inv_rho, src.volume[j], src.mass[j], own.x[0], abs(src.x[j, 0]),
                      own.inv_r, own.inv_w_dx, own.material, src.material[j], par)


@njit(inline="always")
def other_rates(pair, own, src, j, inv_w_dx_j, inv_r_j, par):
    """Target j's rates from its pair with the target ``own``, from the pair seen from
    ``own``: the vectors reversed, L_a g and L_b g traded, the delta-SPH term negated."""
    return side_rates(pair, negated(pair.g), negated(pair.du), negated(pair.l_other_g),
                      negated(pair.l_own_g), -pair.diffusion, src.rho[j], own.rho, src.p[j],
                      src.p_self[j], own.p, src.c[j], own.c, src.inv_rho[j], own.volume,
                      own.mass, src.x[j, 0], abs(own.x[0]), inv_r_j, inv_w_dx_j,
                      src.material[j], own.material, par)


@njit(inline="always")
def add_rates(a, b):
    return Rates(plus(a.force, b.force), a.drho + b.drho, a.work + b.work, a.flow + b.flow,
                 (a.hoop[0] + b.hoop[0], a.hoop[1] + b.hoop[1]), plus(a.shift, b.shift))


# the columns of a target's sums in the pair-once rates loop: 8 in Cartesian runs without
# shifting (one cache line), 16 with the ring or shifting sums
FORCE, DRHO, WORK, MU, FLOW, HOOP, SHIFT = 0, 3, 4, 5, 6, 7, 10


@njit(inline="always")
def rate_columns(axisym, want_shift):
    return 16 if axisym or want_shift else 8


@njit(inline="always")
def add_rates_to_row(acc, row, rates, mu, par):
    """A target's row of the pair-once sums += rates; its largest -mu_ab so far."""
    add_to_row(acc, row, FORCE, rates.force)
    acc[row, DRHO] += rates.drho
    acc[row, WORK] += rates.work
    acc[row, MU] = max(acc[row, MU], mu)
    if par.axisym:
        acc[row, FLOW] += rates.flow
        acc[row, HOOP] += rates.hoop[0]
        acc[row, HOOP + 1] += rates.hoop[1]
    if par.want_shift:
        add_to_row(acc, row, SHIFT, rates.shift)


@njit(inline="always")
def rates_of_row(acc, row, par):
    """A target's ``Rates`` from its row of the pair-once sums."""
    hoop = (0.0, 0.0)
    flow = 0.0
    if par.axisym:
        flow = acc[row, FLOW]
        hoop = (acc[row, HOOP], acc[row, HOOP + 1])
    shift = row_slice3(acc, row, SHIFT) if par.want_shift else ZERO3
    return Rates(row_slice3(acc, row, FORCE), acc[row, DRHO], acc[row, WORK], flow, hoop,
                 shift)


@njit(inline="always")
def store_rates(t, own, sums, mu_max, gravity, par, drho, dv, de, shift_sum, max_mu):
    """Target t's rates from its sums: drho, dv = force + g, de = work; in (r, z) the hoop
    terms (``sph.axisymmetric``): the hoop force e_r p/(rho r) S and its work, with
    S = e_r . L sum_j (|r_j| - r) grad W A_j under the corrected force (1 away from the
    axis) and the radial hoop sum under the ring force (whose work is then
    -(p/rho)(flow + S u_r/r): the divergence that pairs with the variational forces), and
    -rho u_r/r in the continuity (the corrected meridian divergence plus u_r/r, exact for
    a linear velocity field)."""
    a0, a1, a2 = sums.force
    work = sums.work
    density_rate = sums.drho
    if par.axisym:
        p_rho = own.p * own.inv_rho
        u_r = own.v[0]
        # the difference form of the tensile-instability control has no hoop force
        hoop_force = 0.0 if own.p_self != own.p else 1.0
        if own.material == par.gradient_material:
            # the gradient form has no hoop force; the work keeps the p u_r / r of the
            # divergence
            hoop = own.correction[0] * sums.hoop[0] + own.correction[1] * sums.hoop[1]
            work -= p_rho * u_r * own.inv_r * hoop
        elif par.corrected_force:
            hoop = own.correction[0] * sums.hoop[0] + own.correction[1] * sums.hoop[1]
            a0 += hoop_force * p_rho * own.inv_r * hoop
            work -= p_rho * u_r * own.inv_r * hoop
        else:
            a0 += hoop_force * p_rho * own.inv_r * sums.hoop[0]
            work -= p_rho * (sums.flow + u_r * own.inv_r * sums.hoop[0])
        density_rate -= own.rho * u_r * own.inv_r
    drho[t] = density_rate
    dv[t, 0] = a0 + gravity[0]
    dv[t, 1] = a1 + gravity[1]
    dv[t, 2] = a2 + gravity[2]
    de[t] = work
    shift_sum[t, 0] = sums.shift[0]
    shift_sum[t, 1] = sums.shift[1]
    shift_sum[t, 2] = sums.shift[2]
    max_mu[t] = mu_max


# ---------------------------------------------------------------------------------------
# the renormalisation pass (``operators``)

# a target's data, held across its pair loop: field_a, field_b, vector at the target
RenormalisationParticle = namedtuple("RenormalisationParticle", "x h material a b u")
# the sums of the pass (or one pair's terms): M = sum V_j grad_i W_ij (x) (x_j - x_i) by
# its diagonal and its upper entries (01, 02, 12; M is symmetric), the gradient sums of
# field_a and field_b, sum (f_j - f_i) grad_i W_ij V_j, and the rows of
# U = sum (u_j - u_i) (x) grad_i W_ij V_j
RenormalisationSums = namedtuple("RenormalisationSums", "m_diagonal m_upper grad_a grad_b "
                                 "u0 u1 u2")
NO_RENORMALISATION = RenormalisationSums(ZERO3, ZERO3, ZERO3, ZERO3, ZERO3, ZERO3, ZERO3)
# their columns in the pair-once pass
M_DIAGONAL, M_UPPER, GRAD_A, GRAD_B, U = 0, 3, 6, 9, 12
RENORMALISATION_COLUMNS = 21


@njit(inline="always")
def renormalisation_particle(x, h, material, field_a, field_b, vector, i):
    return RenormalisationParticle(row3(x, i), h[i], material[i], field_a[i], field_b[i],
                                   row3(vector, i))


@njit(inline="always")
def renormalisation_pair(own, dx, f, material, field_a, field_b, vector, j, want_b,
                         want_div):
    """The pair's terms of the target ``own`` and source j, in reach (dx and f from
    ``pair_geometry``), without the volume: -g (x) dx for M, (f_j - f_i) g for the
    gradients (field_a over same-material pairs only, the delta-SPH density gradient),
    (u_j - u_i) (x) g for U, with
    g = grad_i W_ij, dx = x_i - x_j.  Each is the same seen from j (g, dx and the
    differences all change sign), so both particles add it, times the other's volume."""
    g = scaled(f, dx)
    m_diagonal = (-g[0] * dx[0], -g[1] * dx[1], -g[2] * dx[2])
    m_upper = (-g[0] * dx[1], -g[0] * dx[2], -g[1] * dx[2])
    grad_a = scaled(field_a[j] - own.a, g) if material[j] == own.material else ZERO3
    grad_b = scaled(field_b[j] - own.b, g) if want_b else ZERO3
    u0 = u1 = u2 = ZERO3
    if want_div:
        du = minus(row3(vector, j), own.u)
        u0 = scaled(du[0], g)
        u1 = scaled(du[1], g)
        u2 = scaled(du[2], g)
    return RenormalisationSums(m_diagonal, m_upper, grad_a, grad_b, u0, u1, u2)


@njit(inline="always")
def add_scaled_renormalisation(sums, s, terms, want_b, want_div):
    """sums + s terms (the gradient of field_b where ``want_b``, U where ``want_div``)."""
    grad_b = plus_scaled(sums.grad_b, s, terms.grad_b) if want_b else sums.grad_b
    u0, u1, u2 = sums.u0, sums.u1, sums.u2
    if want_div:
        u0 = plus_scaled(u0, s, terms.u0)
        u1 = plus_scaled(u1, s, terms.u1)
        u2 = plus_scaled(u2, s, terms.u2)
    return RenormalisationSums(plus_scaled(sums.m_diagonal, s, terms.m_diagonal),
                               plus_scaled(sums.m_upper, s, terms.m_upper),
                               plus_scaled(sums.grad_a, s, terms.grad_a), grad_b, u0, u1, u2)


@njit(inline="always")
def add_renormalisation_to_row(acc, row, s, terms, want_b, want_div):
    """A target's row of the pair-once sums += s terms."""
    add_to_row(acc, row, M_DIAGONAL, scaled(s, terms.m_diagonal))
    add_to_row(acc, row, M_UPPER, scaled(s, terms.m_upper))
    add_to_row(acc, row, GRAD_A, scaled(s, terms.grad_a))
    if want_b:
        add_to_row(acc, row, GRAD_B, scaled(s, terms.grad_b))
    if want_div:
        add_to_row(acc, row, U, scaled(s, terms.u0))
        add_to_row(acc, row, U + 3, scaled(s, terms.u1))
        add_to_row(acc, row, U + 6, scaled(s, terms.u2))


@njit(inline="always")
def renormalisation_of_row(acc, row):
    return RenormalisationSums(row_slice3(acc, row, M_DIAGONAL), row_slice3(acc, row, M_UPPER),
                               row_slice3(acc, row, GRAD_A), row_slice3(acc, row, GRAD_B),
                               row_slice3(acc, row, U), row_slice3(acc, row, U + 3),
                               row_slice3(acc, row, U + 6))
