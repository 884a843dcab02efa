"""UNDEX far field on the finite-volume grid, started from the 1D Lagrangian reference when
its shock reaches ``start_radius_over_r0`` charge radii (the remap step of AUTODYN-style
workflows); gauges at R/r0 = 7 and 9 on the axis and the diagonal (see hybrid_uwx.fv.undex).
Every length is in charge radii of ``charge_mass``; dx is the user's and checked."""
from ..errors import UserError
from ..fv.undex import make_undex_far_field, profile_from_spherical1d
from ..io.shock_metrics import shock_metrics
from ..reference.empirical import TNT_DENSITY, charge_radius
from .undex_1d import SCALES_NOTE, scales  # noqa: F401  (the case hooks)

# cell size of the 1D run that is remapped: 0.2 mm at 0.04 kg, scaled with r0
REMAP_CELL_PER_R0 = 2.0e-4 / charge_radius(0.04, TNT_DENSITY)


# the largest coordinate of the innermost gauge (7 r0) along the grid's axis or diagonal
_INNER_GAUGE_REACH = {"spherical1d": 7.0, "axisym": 7.0 / 2 ** 0.5, "octant3d": 7.0 / 3 ** 0.5}


def _radius(case):
    return float(charge_radius(case["charge_mass"], TNT_DENSITY))


def _fine_band(case):
    lo, hi = case["fine_band_lo_over_r0"], case["fine_band_hi_over_r0"]
    r0 = _radius(case)
    return None if lo == 0.0 and hi == 0.0 else (lo * r0, hi * r0)


def check(case):
    outer = case["outer_radius_over_r0"]
    extent = outer * _radius(case)
    if extent / case["dx"] < 20:
        raise UserError(f"parameter 'dx' = {case['dx']:g} m is too coarse for charge_mass = "
                        f"{case['charge_mass']:g} kg: the far field ({outer:g} r0 = "
                        f"{extent:.4g} m) needs at least 20 cells along its radius, dx <= "
                        f"{extent / 20:.4g} m")
    reach = _INNER_GAUGE_REACH[case["geometry"]]
    if outer <= reach:
        raise UserError(f"parameter 'outer_radius_over_r0' = {outer:g} leaves every gauge "
                        f"outside the {case['geometry']} grid: it must exceed {reach:.3g}")
    lo, hi = case["fine_band_lo_over_r0"], case["fine_band_hi_over_r0"]
    if _fine_band(case) is not None:
        if case["geometry"] == "spherical1d":
            raise UserError("parameters 'fine_band_lo_over_r0' / 'fine_band_hi_over_r0' apply "
                            "to the axisym and octant3d grids only: leave them 0 for spherical1d")
        if not lo < hi <= outer:
            raise UserError(f"parameters 'fine_band_lo_over_r0' = {lo:g} and "
                            f"'fine_band_hi_over_r0' = {hi:g} must satisfy lo < hi <= "
                            f"outer_radius_over_r0 = {outer:g}")


def build(case):
    r0 = _radius(case)
    profile, t_start = profile_from_spherical1d(case["start_radius_over_r0"] * r0,
                                                cell_size=REMAP_CELL_PER_R0 * r0,
                                                charge_mass=case["charge_mass"])
    far = make_undex_far_field(case["geometry"], None, case["dx"], initial_profile=profile,
                               outer_radius=case["outer_radius_over_r0"] * r0,
                               charge_radius=r0,
                               t_start=t_start, cfl=case["cfl"],
                               subdivisions=case["initial_subcells"],
                               fine_band=_fine_band(case), growth=case["grid_growth"])
    gauges = {name: tuple(float(v) for v in point) for name, point in zip(far.gauge_names, far.gauge_points)}
    return far.solver, gauges


def summarize(case, times, table, gauges, gauge_summary):
    """Shock figures (peak, arrival, theta, impulse, energy flux) of every gauge."""
    out = {}
    for name, entry in gauge_summary.items():
        p = table[f"{name}_pressure_pa"]
        metrics = shock_metrics(times, p, p_ambient=1.0e5)
        radius = sum(c * c for c in gauges[name]) ** 0.5
        out[name] = {**entry, "distance_m": radius, **{k: float(v) if isinstance(v, (int, float)) else v
                                                        for k, v in metrics.items()}}
    return out
