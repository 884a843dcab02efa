"""The 1D spherical reference (``reference.spherical1d.SphericalCharge1D``) as a case:
a TNT sphere, instantaneously detonated, in Mie-Gruneisen water; gauges at R/r0 = 7 and 9
(``gauge_standoffs``).  ``scales`` and ``check_spacing`` serve every UNDEX case: their
lengths and end time default to multiples of r0 and r0 / c, the spacing is checked.

``summarize`` (shared with ``undex_3d``) turns each gauge record into the shock metrics of
``io.shock_metrics`` (Cole 1948 definitions) of the overpressure p - 1e5 Pa.
"""
import numpy as np

from ..eos.materials import AMBIENT_PRESSURE
from ..errors import UserError
from ..io.shock_metrics import shock_metrics
from ..reference.empirical import TNT_DENSITY, charge_radius
from ..reference.spherical1d import SphericalCharge1D

RELATIVE_STANDOFFS = (7.0, 9.0)
WATER_DENSITY = 1000.0  # kg/m^3, impedance rho0 c0 of the energy flux
WATER_SOUND_SPEED = 1480.0  # m/s, c0 of the Mie-Gruneisen water: the time unit r0 / c
SCALES_NOTE = ("the charge radius r0 = (3 W / (4 pi 1630 kg/m^3))^(1/3) (lengths, m) and of "
               "r0 / c, c = 1480 m/s (times, s); dx does not scale: it is checked against r0")


def scales(values):
    """Units of the scaled defaults of the UNDEX cases: {"m": r0, "s": r0 / c} of the
    charge (Hopkinson scaling: lengths and times in proportion to r0)."""
    r0 = float(charge_radius(values["charge_mass"], TNT_DENSITY))
    return {"m": r0, "s": r0 / WATER_SOUND_SPEED}


def standoffs(case):
    """R/r0 of the gauge shells, from the 'gauge_standoffs' text (default 7 and 9)."""
    try:
        values = tuple(float(v) for v in case["gauge_standoffs"].split(",") if v.strip())
    except ValueError:
        values = ()
    if not values or min(values) <= 1.0:
        raise UserError(f"parameter 'gauge_standoffs' = {case['gauge_standoffs']!r} must be "
                        "comma-separated numbers R/r0 > 1, e.g. \"7,9\"")
    return values


def check_spacing(case, cells_per_radius=2):
    """dx stays the user's choice (it sets the cost): too coarse for the charge is refused."""
    r0 = charge_radius(case["charge_mass"], TNT_DENSITY)
    if case["dx"] > r0 / cells_per_radius:
        raise UserError(f"parameter 'dx' = {case['dx']:g} m is too coarse for charge_mass = "
                        f"{case['charge_mass']:g} kg: its radius r0 = {r0:.4g} m needs dx <= "
                        f"r0/{cells_per_radius} = {r0 / cells_per_radius:.4g} m")


def check(case):
    r0 = charge_radius(case["charge_mass"], TNT_DENSITY)
    check_spacing(case)
    far = max(standoffs(case))
    if case["outer_radius"] <= far * r0:
        raise UserError(f"parameter 'outer_radius' = {case['outer_radius']:g} m must exceed the "
                        f"farthest gauge, {far:g} r0 = {far * r0:.4g} m")


def build(case):
    solver = SphericalCharge1D(charge_mass=case["charge_mass"], charge_density=TNT_DENSITY,
                               cell_size=case["dx"], outer_radius=case["outer_radius"],
                               outer_boundary=case["outer_boundary"], cfl=case["cfl"])
    r0 = solver.charge_radius
    gauges = {f"r_{k:g}r0": (k * r0, 0.0, 0.0) for k in standoffs(case)}
    return solver, gauges


def summarize(case, times, table, gauges, gauge_summary):
    """Per gauge: position, distance R from the charge centre (the origin), R/r0 and the
    shock metrics of its record (ambient pressure subtracted)."""
    r0 = charge_radius(case["charge_mass"], TNT_DENSITY)
    out = {}
    for name, position in gauges.items():
        p = table[f"{name}_pressure_pa"]
        distance = float(np.linalg.norm(position))
        metrics = shock_metrics(times, p, p_ambient=AMBIENT_PRESSURE, rho0=WATER_DENSITY,
                                c0=WATER_SOUND_SPEED)
        out[name] = {"position_m": [float(v) for v in position], "distance_m": distance,
                     "relative_standoff": distance / r0, **metrics}
    return out
