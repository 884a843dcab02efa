"""Axisymmetric SPH in cylindrical (r, z) coordinates: the formulation and its helpers.

A particle is a ring of mass m_i (the whole ring, kg) at (r_i, z_i) in the meridian
half-plane r >= 0; coordinate 0 is r, coordinate 1 is z.  Its meridian area is
A_i = m_i / (2 pi r_i rho_i), and the 2D SPH operators of the meridian plane use the
weights A_j in place of the Cartesian volumes m_j / rho_j.

**Formulation: the variational (Lagrangian) ring form** of Petschek & Libersky (1993) and
Garcia-Senz, Relano, Cabezon & Bravo (2009, MNRAS 392:346; docs/theory.md), derived from
L = sum_i m_i (u_i^2/2 - e_i(rho_i)) with rho_i = eta_i / (2 pi r_i), but with the density
evolved by its own continuity equation (as in the Cartesian delta-SPH scheme) rather than
by the summation eta_i = sum_j m_j W_ij, and in the volume-weighted (delta-SPH) pair form
of the Cartesian scheme rather than the mass-weighted one.  Writing w_ij = r_j / r_i:

* momentum:
      a_i = -(1/rho_i) sum_j [w_ij p_i + p_j] grad W_ij A_j + e_r (p_i / (rho_i r_i)) S_i,
      S_i = sum_j (r_j - r_i) dW_ij/dr A_j   (= 1 + O(h^2): the discrete d r / d r);
* energy: de_i/dt = -(p_i / rho_i) D_i + viscous work, with the divergence that is the
  variational partner of that force,
      D_i = sum_j w_ij (u_j - u_i) . grad W_ij A_j + S_i u_r,i / r_i;
* continuity: drho_i/dt = -rho_i [sum_j (u_j - u_i) . L_i grad W_ij A_j + u_r,i / r_i]
  + delta-SPH term (Antuono et al. 2010, 2D meridian form on the A_j), L_i the
  renormalisation matrix of the meridian sums: the corrected divergence of the Cartesian
  scheme plus the hoop term, exact for a linear velocity field.

The pair force and D_i are the variational pair, and the hoop force and the hoop term of
D_i carry the same factor S_i, so that pressure work and internal energy exchange exactly
(semi-discrete energy conservation, and no energy pumped into the particles next to the
axis, where a hoop term out of step with the force was measured to drive an instability
of the first column).  The density does not use D_i: D_i, like every uncorrected sum,
scales with the neighbours' areas, so once the ring volumes m/rho stop tiling the plane it
under-reads the expansion by the same factor and the error never heals.  Measured in
``undex-axisym`` at 1 mm with D_i in the continuity, the product rings held half the
volume they spanned by 90 us (no water among them), at about twice the density and three
to six times the pressure of the 1D reference; the corrected divergence (L_i normalises the
areas out) keeps them tiling.  Far from the axis w_ij -> 1 and the force is the
Cartesian -(1/rho_i) sum_j (p_i + p_j) grad W V_j.  The weights carry no density ratio on
purpose: the mass-weighted variant, w_ij = r_j rho_j / (r_i rho_i) with p_j/rho_j in
place of p_j/rho_i (the ring analogue of sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2)), lets
the water masses next to a product ring set that ring's density rate; measured in
``undex-axisym`` it drove the nearly evacuated centre of the expanding products (the 1D
reference falls to 31 kg/m^3 there by 20 us) to negative density at 4 mm.  With S_i summed
rather than set to 1, a uniform pressure gives exactly zero force on a lattice, next to
the axis included:
-(p/(rho r_i)) [sum_j (r_j + r_i) dW/dr A_j - S_i] = -(2 p/rho) sum_j dW/dr A_j = 0.
The pair force between two rings, 2 pi A_i A_j (r_j p_i + r_i p_j) grad W, is
antisymmetric in (i, j), so the axial momentum sum_i m_i u_z,i is conserved to
round-off, the pairs with axis images (below) included (measured in
``tests/test_axisymmetric.py``).  The masses are constant, so the
total mass is exact.

**Corrected ring force** (``SPHConfig.corrected_force``; default of the UNDEX cases
together with the bulk viscosity of ``sph.solver``): the pair term becomes
[w_ij p_i L_i + p_j L_j] grad W_ij A_j, the energy's pair divergence
sum_j w_ij (u_j - u_i) . L_i grad W_ij A_j, and S_i becomes e_r . L_i sum_j (|r_j| - r_i)
grad W_ij A_j, which is 1 wherever the sums are complete (L_i M_i = I).  The ring pair
force 2 pi A_i A_j (r_j p_i L_i + r_i p_j L_j) grad W stays antisymmetric (images take
the reflected S L_j S; axial momentum is conserved to round-off), the energy equation is
still its exact work, and a linear pressure gets its exact gradient, where the plain sum
gives it times the lattice factor 0.974 at h = 1.3 dx (sound 1.3 % slow; physics in
``equations.py``).  Measured in ``undex-axisym`` at 1 mm against the 1D reference, with
the Monaghan viscosity: arrival +1.77/+1.70 % -> +0.93/+0.77 % (7/9 r0), peak
-9.9/-11.6 % -> -8.8/-10.5 %, but the direction spread grows from 1.4/2.1 % to 3.2/3.0 %
(the Monaghan term's dissipation depends on the lattice direction); with the bulk
viscosity (alpha 0.3, beta 1) the spread is 0.3/0.1 % and the peak -4.6/-6.4 %
(``validation/undex_shock/RESULTS.md``).

Further terms:

* artificial viscosity (Monaghan 1992) on the planar masses rho_j A_j, with the pair
  weight (r_i + |r_j|) / (2 r_i), which keeps the axial viscous forces antisymmetric; the
  hoop part of the viscous stress is left out (it is O(h) near a shock only).  alpha and
  beta are scaled by 4/5 (``SPHConfig.viscosity_scale``): the continuum viscosity of the
  term, 3/(2(d + 2)) alpha c h for a compression, is 5/4 as large on the meridian plane
  (d = 2) as in 3D, so scaled the (r, z) run solves the same equations as a 3D run with
  the same alpha and h (measured on lattices in ``tests/test_axisymmetric.py``; at 4 mm
  in ``undex-axisym`` unscaled it put the shock peak 10 % below the 3D run's);
* variable smoothing length (Benz 1990) on the volumetric density: h ~ rho^(-1/3),
  dh/dt = -(h/3) (1/rho) drho/dt.  For the spherical expansion of a charge it grows like
  the meridian spacing, as h ~ sqrt(A) = (m / (2 pi r rho))^(1/2) would; unlike that
  form it stays finite for a ring that drifts towards the axis (sqrt(A) ~ r^(-1/2) at
  fixed mass and density), which was measured to blow up the product rings of
  ``undex-axisym`` at 2 and 4 mm by 20-25 us;
* shifting (delta+), the renormalisation matrix and the renormalised density gradient of
  the delta-SPH term are the 2D ones on the weights A_j.

Why this form: it conserves what the issue asks (mass, axial momentum) and energy, is the
form whose axis behaviour is documented (Garcia-Senz et al. 2009), and keeps the
volumetric density, which the EOS (Mie-Gruneisen, JWL, Tait) needs.

**Axis** (r = 0):
* mirror particles at (-r_j, z_j) with u_r -> -u_r (the solver's mirror images of the
  face r = 0, always on), so that kernel sums near the axis are complete; in the sums an
  image carries the radius |r_j| of the ring it mirrors, so the pair of a ring with
  another ring's image is the mirror of the pair of that ring with the first one's
  image, and together they exchange no energy and no axial momentum: the pair sums
  conserve both with the axis images (the axial momentum to round-off, the energy up to
  the time integration).  (The signed r_j, whose odd extension is smooth, breaks that:
  measured in ``undex-axisym``, the total energy grew by 1.8 % (4 mm) and 0.4 % (2 mm) by
  60 us, whatever the time step, against -0.10 % and -0.03 % with |r_j|; at 2 mm the
  largest shock pressures of the first five columns agree within 2 % from 20 us on, the
  same with either radius.  With the earlier mass-weighted sums |r_j| had put the first
  column's shock peak 17 % high at 2 mm);
* u_r/r: the limit is taken through the floor 1/r_i -> 1/max(r_i, ``axis_floor`` h_i)
  (default 0.25, Spheral's floor); on a lattice the first column sits at dr/2 > 0.25 h
  for h/dr < 2, so the floor only acts on particles that drift onto the axis, where
  u_r ~ r du_r/dr -> 0 keeps u_r/r bounded;
* particles that would cross r = 0 are reflected (r -> -r, u_r -> -u_r).

On a uniform (dr, dz) lattice at r = (k + 1/2) dr the ring masses are
m_i = 2 pi r_i rho_i dr dz, growing linearly with r.
"""
import numpy as np

RADIUS = 0  # coordinate index of r
AXIAL = 1   # coordinate index of z


def meridian_area(mass, density, radius):
    """A = m / (2 pi |r| rho) [m^2] of rings of mass ``mass`` at ``radius``; images at
    negative r have the area of the ring they mirror."""
    return mass / (2.0 * np.pi * np.abs(radius) * density)


def ring_mass(position, density, area):
    """Mass [kg] of rings at ``position`` (n, 2) with meridian ``area`` [m^2]."""
    return 2.0 * np.pi * position[:, RADIUS] * density * area


def reflect_at_axis(position, velocity):
    """Reflect, in place, particles that crossed r = 0 (r -> -r, u_r -> -u_r)."""
    crossed = position[:, RADIUS] < 0.0
    if crossed.any():
        position[crossed, RADIUS] *= -1.0
        velocity[crossed, RADIUS] *= -1.0
    return int(crossed.sum())


def check_config(config):
    """Raise ValueError unless ``config`` describes a valid (r, z) run."""
    if config.dim != 2:
        raise ValueError(f"axisymmetric runs are 2D (r, z), got dim = {config.dim}")
    if config.domain_lo[RADIUS] != 0.0:
        raise ValueError("axisymmetric runs need domain_lo[0] = 0 (the axis r = 0), got "
                         f"{config.domain_lo[RADIUS]:g}")
    if config.periodic[RADIUS]:
        raise ValueError("the radial direction of an axisymmetric run cannot be periodic")
    if not config.axis_floor > 0.0:
        raise ValueError(f"axis_floor must be > 0, got {config.axis_floor:g}")
