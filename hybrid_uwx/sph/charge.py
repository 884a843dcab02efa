"""A spherical explosive charge in water as two SPH materials.

Instantaneous ("constant-volume") detonation (docs/theory.md): at t = 0 the whole charge is
detonation products at the unreacted density rho0 with the detonation energy e0 per unit
mass, so p = p_JWL(rho0, e0) = 8.38 GPa for TNT, and the water around it is at rest in its
ambient state.

Particle placement: one cubic lattice of spacing dx, cell-centred on the charge centre's
octant (points at (k + 1/2) dx), so that the lattice is symmetric under the three symmetry
planes through the centre and no particle lies on a plane.  Lattice points inside the
sphere |x - c| < r0 become products, the rest water.  The N_c product points cover
N_c dx^3, not exactly (4/3) pi r0^3, so the product masses are rescaled to the exact
charge mass, m_c = W / N_c (W / 8 per octant), at density rho0: the charge then has the
right mass, the right volume sum (sum m/rho = W/rho0 = (4/3) pi r0^3) and the right
explosive energy W e0.  Water particles have m = rho_w dx^3.  Smoothing lengths follow
each particle's own volume, h = h_over_dx (m/rho)^(1/3).
"""
import numpy as np


def octant_lattice(half_width, dx, octant):
    """Cell-centred cubic lattice of spacing dx: [0, half_width]^3 (octant) or
    [-half_width, half_width]^3; the full lattice is the octant's mirrored copy."""
    n = int(round(half_width / dx))
    axis = (np.arange(n) + 0.5) * dx
    if not octant:
        axis = np.concatenate([-axis[::-1], axis])
    grid = np.meshgrid(axis, axis, axis, indexing="ij")
    return np.stack(grid, axis=-1).reshape(-1, 3)


def place_charge(positions, radius, charge_mass, charge_density, fraction):
    """Split lattice ``positions`` (n, 3), centred on the charge, into products and water.

    ``fraction`` is the share of the sphere the domain holds (1/8 for an octant).  Returns
    (inside: boolean mask of product particles, product particle mass [kg]).
    """
    inside = np.einsum("ij,ij->i", positions, positions) < radius * radius
    count = int(inside.sum())
    if count == 0:
        raise ValueError("the lattice has no point inside the charge")
    return inside, fraction * charge_mass / count


def lattice_volume_ratio(count, dx, radius, fraction):
    """(lattice volume N dx^3) / (share of the sphere's volume): how far the cut lattice is
    from the true sphere before the masses are rescaled."""
    return count * dx ** 3 / (fraction * 4.0 / 3.0 * np.pi * radius ** 3)
