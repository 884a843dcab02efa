"""Gas bubbles in water: two-phase Tait SPH (the seed paper's second test case).

A gas bubble of radius R0 at pressure p_g0 in water at ambient pressure p_inf expands,
overshoots, collapses and rebounds.  Both phases follow Tait laws (barotropic: the
internal energy plays no part):

* water: p = B [(rho/rho0)^7 - 1] + p_inf, B = rho0 c0^2 / 7, weakly compressible with
  the stated sound speed c0 (``c0``);
* gas: p = p_g0 (rho/rho_g0)^gamma_g (the Tait law with B = p_ref = p_g0), the polytropic
  gas with its real sound speed c_g = (gamma_g p_g0 / rho_g0)^(1/2).

Every length is a multiple of R0 and every time of R0 (rho0/p_inf)^(1/2) (``scales``).

**Domain.**  The water is a disc (2D) or ball ((r, z)) of radius ``domain_radius`` about
the bubble, with a free surface held at p_inf: the pair sums take the pressure above the
background p_inf (``SPHConfig.background_pressure``), so the missing neighbours of a
surface particle stand for water at p_inf.  This is the finite shell of the
Rayleigh-Plesset references (``reference.bubble``: p_inf imposed at the outer radius).
The free-field cases simulate one quarter of the plane (2D) or the half space z >= 0
((r, z)), with symmetry planes.

**Wall cases** (``bubble-wall-2d``, ``bubble-wall-axisym``: the seed paper's Fig. 4).  The
bubble's centre lies ``wall_distance`` (d0, R0 by default) above a rigid plane wall, y = 0
in 2D and z = 0 in (r, z) (the wall perpendicular to the axis), and the water is the part
of the disc or ball of radius ``domain_radius`` about the centre above the wall.  The wall
is a symmetry plane (the solver's mirror images): for the inviscid model a free-slip rigid
wall and a mirror plane are the same boundary (the method of images: the flow of a bubble
and its image has no normal velocity on the plane).  A particle that crosses a symmetry
plane is reflected back and counted (``SPHConfig.reflect_at_mirrors``; summary.json's
``mirror_reflections``).  The line x = 0 (2D) or the axis ((r, z)) is the other symmetry
plane.  The initial water pressure is p_inf + (p_g0 - p_inf) (f(d) + f(d')) / (1 +
f(2 d0)), at most p_g0, with f the free-field shape below at the distances d from the
bubble's centre and d' from its image: harmonic where it is below p_g0, with no normal
gradient at the wall, about p_inf at the outer surface and within about 10 % of p_g0 on
the bubble at d0 = R0 (p_g0 at the wall, 0.89 p_g0 at the far pole in 2D), so that the
water starts without a strong acoustic transient.  Wall gauges read the pressure on the
wall at 0, 1 and 2 R0 from the axis; ``bubble.csv`` also has the jet tip on the axis.

**Initial state.**  The gas at rest at rho_g0; the water at rest with the pressure field
of the incompressible shell at that instant,
    3D:  p(r) = p_inf + (p_g0 - p_inf) (1/r - 1/R_out) / (1/R0 - 1/R_out),
    2D:  p(r) = p_inf + (p_g0 - p_inf) ln(R_out/r) / ln(R_out/R0),
(the field that a bubble at rest with wall pressure p_g0 has in incompressible water), its
density from the Tait law.  Started instead at a uniform p_inf, the water would send an
acoustic wave of amplitude ~ p_g0 from the wall, which the free surface reflects.

**Particles.**  Cell-centred lattices whose spacing doubles at each radius of
``level_radii`` (the paper's multi-level resolution: spacing dx near the bubble, 2 dx, 4 dx
farther out).  The levels tile the plane exactly (a cell of a coarse level beyond a
radius is kept, one inside it is cut into its four children), each particle has mass
rho V of its own cell (in (r, z) the ring mass 2 pi r rho dx_k^2) and h = h_over_dx dx_k,
and the variable smoothing length (Benz) keeps h / spacing.  The zones are Lagrangian: a
particle keeps its mass, no particle changes level, so the levels conserve mass and
momentum with nothing to transfer.  The water that lies next to the bubble at R_max
lies at (r^d + R_max^d - R0^d)^(1/d) if it started at r (d = 3, or 2 for the cylinder):
the innermost radius of ``level_radii`` is checked (``check``) to keep at least R0 of
fine water beyond the bubble wall at the Rayleigh-Plesset R_max.

**Gas particles** split 1 -> 4 when their volume (in (r, z) their meridian area) exceeds
2 dx^2 and merge 2 -> 1 below 0.4 dx^2 (``sph.split_merge``), so that the gas spacing
stays near the water's through the expansion and the collapse.  Every particle is shifted
fully by default; with ``interface_shift = "tangential"`` water particles next to the gas
are shifted only along the interface (``SPHConfig.interface_materials``; the seed paper's
rule; docs/bubble.md compares the two).

The record: ``bubble.csv`` and ``summary.json``'s "bubble" (``sph.bubble_record``).
"""
import math

import numpy as np

from ..eos.core import TAIT, density_from_pressure, tait_params
from ..errors import UserError
from ..reference.bubble import rayleigh_plesset, rayleigh_plesset_2d
from ..sph.axisymmetric import ring_mass
from ..sph.bubble_record import BubbleRecord
from ..sph.particles import make_particles
from ..sph.solver import Materials, SPHConfig, SPHSolver
from ..sph.split_merge import GasSplitMerge

WATER = 0
GAS = 1
SCALES_NOTE = "the bubble radius R0 (lengths) and R0 (rho0/p_inf)^(1/2) (times)"
SCALE_LABELS = {"m": "R0", "s": "R0 (rho0/p_inf)^(1/2)"}
# fine water the innermost level must keep beyond the bubble wall at R_max, in R0
MIN_FINE_LAYER = 1.0
# wall gauges of the wall cases, at these distances from the axis in R0
WALL_GAUGES = (0, 1, 2)


def scales(values):
    r0 = float(values["bubble_radius"])
    return {"m": r0, "s": r0 * math.sqrt(values["rho0"] / values["ambient_pressure"])}


def level_radii(case):
    """The radii [m] where the water spacing doubles, from 'level_radii' (in R0; a
    trailing comma makes one radius a list on the command line: --set level_radii=5,)."""
    text = case["level_radii"].strip()
    if not text:
        return []
    try:
        values = [float(v) * case["bubble_radius"] for v in text.split(",") if v.strip()]
    except ValueError:
        raise UserError(f"parameter 'level_radii' = {case['level_radii']!r} must be a comma "
                        "separated list of radii in units of bubble_radius") from None
    if any(b <= a for a, b in zip(values, values[1:])):
        raise UserError(f"parameter 'level_radii' = {case['level_radii']!r} must increase")
    return values


def reference(case, dim):
    """The incompressible-shell reference of the case's own domain: Rayleigh-Plesset
    (sphere, (r, z)) or its 2D form (cylinder), outer radius ``domain_radius``, p_inf
    there."""
    args = (case["bubble_radius"], case["gas_pressure"], case["ambient_pressure"])
    kw = dict(density=case["rho0"], gamma=case["gas_gamma"], outer_radius=case["domain_radius"])
    if dim == 3:
        return rayleigh_plesset(*args, **kw)
    return rayleigh_plesset_2d(*args, **kw)


def check_bubble(case, dim):
    r0 = case["bubble_radius"]
    dx = case["dx"]
    if r0 < 8 * dx:
        raise UserError(f"parameter 'dx' = {dx:g} m is too coarse: the bubble radius "
                        f"{r0:g} m needs at least 8 spacings")
    if not case["gas_pressure"] > 0.0 or not case["ambient_pressure"] > 0.0:
        raise UserError("parameters 'gas_pressure' and 'ambient_pressure' must be > 0")
    radii = level_radii(case)
    r_out = case["domain_radius"]
    if r_out < 2.0 * r0:
        raise UserError(f"parameter 'domain_radius' = {r_out:g} m must be at least twice "
                        f"bubble_radius ({2 * r0:g} m)")
    r_max = reference(case, dim).max_radius
    if r_out < 1.2 * r_max:
        raise UserError(f"parameter 'domain_radius' = {r_out / r0:g} R0 is too small: the "
                        f"bubble reaches {r_max / r0:.2f} R0; set at least 1.2 times that")
    if radii and radii[-1] >= r_out:
        raise UserError(f"parameter 'level_radii' must lie inside domain_radius "
                        f"({r_out / r0:g} R0), got {case['level_radii']!r}")
    if radii:
        # the water next to the wall at R_max started at radius s with s^d - R0^d = R^d - R0^d
        # + ..., so the fine water beyond the wall there reaches (r1^d + R_max^d - R0^d)^(1/d)
        reach = (radii[0] ** dim + r_max ** dim - r0 ** dim) ** (1.0 / dim)
        if reach - r_max < MIN_FINE_LAYER * r0:
            need = (((r_max + MIN_FINE_LAYER * r0) ** dim - r_max ** dim + r0 ** dim)
                    ** (1.0 / dim))
            raise UserError(f"parameter 'level_radii': the first radius "
                            f"({radii[0] / r0:g} R0) leaves {(reach - r_max) / r0:.2f} R0 of "
                            f"fine water beyond the bubble at R_max = {r_max / r0:.2f} R0 "
                            f"(at least {MIN_FINE_LAYER:g} R0); set it to at least "
                            f"{need / r0:.2f} R0")


def graded_lattice(lo, hi, dx, radii, centre):
    """(positions (n, 2), spacings (n,)) of cell-centred lattices on the box [lo, hi]
    whose spacing is dx inside radii[0] of ``centre``, 2 dx inside radii[1], ..., and
    dx 2^len(radii) beyond (module docstring: the levels tile the box)."""
    levels = len(radii)
    coarse = dx * 2 ** levels
    axes = []
    for a, b in zip(lo, hi):
        n = int(math.ceil((b - a) / coarse - 1e-9))
        axes.append(a + (np.arange(n) + 0.5) * coarse)
    cells = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
    spacing = coarse
    kept, kept_spacing = [], []
    for k in range(levels, 0, -1):
        distance = np.linalg.norm(cells - centre, axis=1)
        refine = distance < radii[k - 1]
        kept.append(cells[~refine])
        kept_spacing.append(np.full((~refine).sum(), spacing))
        quarter = 0.25 * spacing
        children = [cells[refine] + np.array([sx * quarter, sy * quarter])
                    for sx in (-1, 1) for sy in (-1, 1)]
        cells = np.concatenate(children) if children else cells[:0]
        spacing *= 0.5
    kept.append(cells)
    kept_spacing.append(np.full(cells.shape[0], spacing))
    return np.concatenate(kept), np.concatenate(kept_spacing)


def materials(case):
    """Tait water (p_inf at rho0) and the Tait (polytropic) gas at (rho_g0, p_g0)."""
    p_inf = case["ambient_pressure"]
    water = tait_params(case["rho0"], case["c0"], case["tait_gamma"], p_ref=p_inf)
    c_gas = math.sqrt(case["gas_gamma"] * case["gas_pressure"] / case["gas_density"])
    # B = rho_g0 c_g^2 / gamma_g = p_g0 and p_ref = B: p = p_g0 (rho / rho_g0)^gamma_g
    gas = tait_params(case["gas_density"], c_gas, case["gas_gamma"], p_ref=case["gas_pressure"])
    return Materials(kinds=np.array([TAIT, TAIT]), params=np.stack([water, gas]),
                     reference_sound_speed=np.array([case["c0"], c_gas]),
                     names=["water", "gas"])


def pressure_shape(case, distance, dim):
    """The incompressible shell's pressure at rest, (p - p_inf)/(p_g0 - p_inf), at
    ``distance`` from the bubble's centre: 1 on the bubble, 0 at the outer radius (module
    docstring)."""
    r0, r_out = case["bubble_radius"], case["domain_radius"]
    d = np.maximum(distance, r0)
    if dim == 3:
        return (1.0 / d - 1.0 / r_out) / (1.0 / r0 - 1.0 / r_out)
    return np.log(r_out / d) / np.log(r_out / r0)


def initial_pressure(case, distance, dim, image_distance=None):
    """The water's initial pressure at ``distance`` from the bubble's centre (and
    ``image_distance`` from its image in a wall, at 2 d0 from the centre): the shell's
    field f(d), or (f(d) + f(d')) / (1 + f(2 d0)), at most p_g0 (module docstring)."""
    shape = pressure_shape(case, distance, dim)
    if image_distance is not None:
        d0 = case["wall_distance"]
        shape = ((shape + pressure_shape(case, image_distance, dim))
                 / (1.0 + pressure_shape(case, 2.0 * d0, dim)))
    shape = np.clip(shape, 0.0, 1.0)
    p_inf, p_g = case["ambient_pressure"], case["gas_pressure"]
    return p_inf + (p_g - p_inf) * shape


def bubble_particles(case, mats, positions, spacing, axisymmetric, centre, image=None):
    """Gas inside R0 of ``centre``, water outside, at the initial state (``image``: the
    centre of the bubble's image in a wall)."""
    dim = 3 if axisymmetric else 2
    distance = np.linalg.norm(positions - centre, axis=1)
    image_distance = None if image is None else np.linalg.norm(positions - image, axis=1)
    gas = distance < case["bubble_radius"]
    p = np.where(gas, case["gas_pressure"],
                 initial_pressure(case, distance, dim, image_distance))
    rho = np.empty(positions.shape[0])
    for m, rows in ((WATER, ~gas), (GAS, gas)):
        rho[rows] = [density_from_pressure(TAIT, mats.params[m], q, 0.0) for q in p[rows]]
    area = spacing ** 2
    mass = ring_mass(positions, rho, area) if axisymmetric else rho * area
    return make_particles(positions, density=rho, mass=mass, pressure=p,
                          smoothing_length=case["h_over_dx"] * spacing,
                          material=np.where(gas, GAS, WATER))


def sph_config(case, lo, hi, axisymmetric, mirror_lo):
    return SPHConfig(dim=2, domain_lo=np.array([*lo, 0.0]), domain_hi=np.array([*hi, 0.0]),
                     h_over_dx=case["h_over_dx"], alpha=case["alpha"], beta=case["beta"],
                     delta=case["delta"], cfl=case["cfl"], time_scheme=case["time_scheme"],
                     shifting=case["shifting"], max_shift_fraction=case["max_shift"],
                     seed=case["seed"], variable_h=True, mirror_lo=mirror_lo,
                     coordinates="axisymmetric" if axisymmetric else "cartesian",
                     background_pressure=case["ambient_pressure"],
                     interface_materials=(WATER,) if case["interface_shift"] == "tangential"
                     else (), gradient_material=GAS,
                     tensile_control=case["tensile_control"],
                     own_phase_correction=case["water_correction"] == "own-phase",
                     cavitation_pressure=case["cavitation_pressure"],
                     reflect_at_mirrors=True)


def centre_height(case):
    """The bubble centre's distance from the plane y = 0 (z = 0): 0 in the free field (a
    symmetry plane through the centre), d0 from the wall."""
    return case["wall_distance"] if is_wall(case) else 0.0


def build(case):
    """Solver and gauges of a bubble case: the quarter plane (2D) or the half space z >= 0
    of the meridian plane ((r, z)) about a free bubble, or the water above the wall
    (module docstring); symmetry planes on both axes."""
    axisymmetric = is_axisymmetric(case)
    r_out = case["domain_radius"]
    d0 = centre_height(case)
    centre = np.array([0.0, d0])
    x, spacing = graded_lattice([0.0, 0.0], [r_out, d0 + r_out], case["dx"], level_radii(case),
                                centre)
    inside = np.linalg.norm(x - centre, axis=1) < r_out
    x, spacing = x[inside], spacing[inside]
    mats = materials(case)
    image = np.array([0.0, -d0]) if is_wall(case) else None
    state = bubble_particles(case, mats, x, spacing, axisymmetric, centre, image)
    hi = [1.5 * r_out, d0 + 1.5 * r_out]
    cfg = sph_config(case, [0.0, 0.0], hi, axisymmetric, (True, True, False))
    solver = SPHSolver(state, mats, cfg)
    return solver, gauges(case)


def gauge_radii(case):
    """Pressure gauges on the y (z) axis: midway between R_max and the outer radius, and
    at 1.5 R0 (inside the bubble's reach: it reads the gas once the bubble passes); both
    on the bubble's far side from a wall."""
    r0 = case["bubble_radius"]
    return (1.5, round(0.5 * (1.0 + case["domain_radius"] / r0) * 2.0) / 2.0)


def wall_gauges(case):
    """{name: point} on the wall at 0, 1 and 2 R0 from the axis (wall cases)."""
    if not is_wall(case):
        return {}
    r0 = case["bubble_radius"]
    return {f"wall_{k}R0": (k * r0, 0.0, 0.0) for k in WALL_GAUGES}


def gauges(case):
    r0, d0 = case["bubble_radius"], centre_height(case)
    out = {f"water_{k:g}R0": (0.0, d0 + k * r0, 0.0) for k in gauge_radii(case)}
    out.update(wall_gauges(case))
    return out


def callbacks(case, solver, out=None):
    """Gas splitting and merging, then the bubble record in the run folder ``out`` (with
    the jet tip on the axis and the wall gauges in the wall cases)."""
    axisymmetric = is_axisymmetric(case)
    wall = is_wall(case)
    # the simulated part is a quarter plane, a half plane above the wall, the half meridian
    # plane z >= 0 (the whole ball: 2 halves) or the meridian plane above the wall (1)
    copies = {(False, False): 4, (True, False): 2, (False, True): 2, (True, True): 1}[
        (axisymmetric, wall)]
    return [GasSplitMerge(solver, [GAS], case["dx"], follow_interface=True),
            BubbleRecord(solver, [GAS], copies, mirror_axes=(0,) if wall else (0, 1),
                         radius_dim=3 if axisymmetric else 2,
                         jet_axis=(1, -1, case["dx"]) if wall else None,
                         gauges=wall_gauges(case), run_dir=out,
                         record_dt=case["bubble_dt"])]


# ------------------------------------------------------------------ the case hooks
# every bubble case names this module as its setup; its geometry follows from its name
GEOMETRY = {"bubble-free-2d": (False, False), "bubble-free-axisym": (True, False),
            "bubble-wall-2d": (False, True), "bubble-wall-axisym": (True, True)}


def is_axisymmetric(case):
    return GEOMETRY[case.name][0]


def is_wall(case):
    return GEOMETRY[case.name][1]


def check(case):
    dim = 3 if is_axisymmetric(case) else 2
    check_bubble(case, dim)
    if is_wall(case) and case["wall_distance"] < case["bubble_radius"]:
        raise UserError(f"parameter 'wall_distance' = {case['wall_distance']:g} m puts the wall "
                        f"inside the bubble: it must be at least bubble_radius "
                        f"({case['bubble_radius']:g} m)")

