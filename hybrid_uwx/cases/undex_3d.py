"""Free-field underwater explosion in 3D SPH (the issue's test case 1 by default).

A TNT sphere (0.04 kg, 1630 kg/m^3, r0 = 18.0 mm by default) at the centre of a water cube
(0.5 m, 27.74 r0, by default),
detonated instantaneously (``sph.charge``): JWL products at 8.38 GPa in Mie-Gruneisen water
at 1e5 Pa.  By default one octant is simulated, with symmetry planes x = 0, y = 0, z = 0
(mirror images); the outer faces carry an absorbing sponge layer (``sph.far_field``).
Gauges at R/r0 = 7 and 9 along the x, y, z axes and the diagonal, R from the charge centre.
"""
import numpy as np

from ..eos.core import JWL, MIE_GRUNEISEN, pressure, sound_speed
from ..eos.materials import ambient_state, tnt_detonation_state, tnt_jwl, water_mie_gruneisen
from ..errors import UserError
from ..reference.empirical import TNT_DENSITY, charge_radius
from ..sph.charge import octant_lattice, place_charge
from ..sph.solver import Materials, SPHConfig, SPHSolver
from ..sph.particles import make_particles
from .undex_1d import RELATIVE_STANDOFFS, check_spacing, standoffs
from .undex_1d import SCALES_NOTE, scales, summarize  # noqa: F401  (the case hooks)

WATER = 0
PRODUCTS = 1
DIRECTIONS = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
              "d": tuple(np.full(3, 1.0 / np.sqrt(3.0)))}


def gauge_points(charge_mass, relative_standoffs=RELATIVE_STANDOFFS):
    """{name: (x, y, z)}: each R/r0 along the x, y, z axes and the (1,1,1) diagonal."""
    r0 = charge_radius(charge_mass, TNT_DENSITY)
    return {f"{axis}_{k:g}r0": tuple(float(k * r0 * c) for c in direction)
            for k in relative_standoffs for axis, direction in DIRECTIONS.items()}


def check(case):
    r0 = charge_radius(case["charge_mass"], TNT_DENSITY)
    half = 0.5 * case["size"]
    far_standoff = max(standoffs(case))
    check_spacing(case)
    far = far_standoff * r0
    if far + case["sponge_width"] + 2.0 * case["h_over_dx"] * case["dx"] > half:
        raise UserError(f"parameter 'size' = {case['size']:g} m is too small: the gauge at "
                        f"{far_standoff:g} r0 = {far:.4g} m plus the sponge "
                        f"({case['sponge_width']:g} m) and a kernel support must fit in the "
                        f"half-width {half:g} m")


def materials(case):
    """Water (Mie-Gruneisen, cavitation floor) and TNT products (JWL), with their ambient
    states and reference sound speeds."""
    water_kind, water_params = water_mie_gruneisen(p_min=case["cavitation_pressure"])
    products_kind, products_params = tnt_jwl()
    rho_w, e_w = ambient_state(water_kind, water_params)
    rho_c, e_c = tnt_detonation_state(products_params)
    c_products = sound_speed(products_kind, products_params, rho_c, e_c)
    return Materials(kinds=np.array([water_kind, products_kind]),
                     params=np.stack([water_params, products_params]),
                     reference_sound_speed=np.array([water_params[1], c_products]),
                     names=["water", "products"],
                     ambient_density=np.array([rho_w, rho_c]),
                     ambient_energy=np.array([e_w, e_c]))


def build(case):
    dx = case["dx"]
    octant = case["octant"]
    half = 0.5 * case["size"]
    r0 = charge_radius(case["charge_mass"], TNT_DENSITY)
    x = octant_lattice(half, dx, octant)
    if case["domain"] == "ball":
        x = x[np.einsum("ij,ij->i", x, x) < half * half]
    inside, charge_particle_mass = place_charge(x, r0, case["charge_mass"], TNT_DENSITY,
                                                0.125 if octant else 1.0)
    mats = materials(case)
    rho = np.where(inside, mats.ambient_density[PRODUCTS], mats.ambient_density[WATER])
    e = np.where(inside, mats.ambient_energy[PRODUCTS], mats.ambient_energy[WATER])
    mass = np.where(inside, charge_particle_mass, rho * dx ** 3)
    material = np.where(inside, PRODUCTS, WATER)
    p = np.array([pressure(mats.kinds[k], mats.params[k], r, s)
                  for k, r, s in ((WATER, rho[~inside][0], e[~inside][0]),
                                  (PRODUCTS, rho[inside][0], e[inside][0]))])
    state = make_particles(x, density=rho, mass=mass, internal_energy=e, pressure=p[material],
                       smoothing_length=case["h_over_dx"] * (mass / rho) ** (1.0 / 3.0),
                       material=material)
    lo = np.zeros(3) if octant else np.full(3, -half)
    cfg = SPHConfig(dim=3, domain_lo=lo, domain_hi=np.full(3, half),
                    h_over_dx=case["h_over_dx"], alpha=case["alpha"], beta=case["beta"],
                    delta=case["delta"], cfl=case["cfl"], shifting=False,
                    time_scheme=case["time_scheme"],
                    corrected_force=case["pressure_force"] == "corrected",
                    viscosity_form=case["viscosity_form"],
                    mirror_lo=(octant,) * 3, variable_h=case["variable_h"],
                    sponge_width=case["sponge_width"], sponge_strength=case["sponge_strength"],
                    sponge_radius=half if case["domain"] == "ball" else 0.0)
    return SPHSolver(state, mats, cfg), gauge_points(case["charge_mass"], standoffs(case))
