"""UNDEX far field on the finite-volume grid, started from the 1D Lagrangian reference when
its shock reaches ``start_radius_over_r0`` charge radii (the remap step of AUTODYN-style
workflows); gauges at R/r0 = 7 and 9 on the axis and the diagonal (see hybrid_uwx.fv.undex)."""
from ..errors import UserError
from ..fv.undex import CHARGE_RADIUS, make_undex_far_field, profile_from_spherical1d
from ..io.shock_metrics import shock_metrics


def check(case):
    if case["outer_radius_over_r0"] * CHARGE_RADIUS / case["dx"] < 20:
        raise UserError(f"parameter 'dx' = {case['dx']:g} is too coarse: the far field needs at "
                        "least 20 cells along its radius")


def build(case):
    profile, t_start = profile_from_spherical1d(case["start_radius_over_r0"] * CHARGE_RADIUS)
    far = make_undex_far_field(case["geometry"], None, case["dx"], initial_profile=profile,
                               outer_radius=case["outer_radius_over_r0"] * CHARGE_RADIUS,
                               t_start=t_start, cfl=case["cfl"],
                               subdivisions=case["initial_subcells"])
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
