"""Empirical shock-wave laws for TNT in water (docs/theory.md), SI units.

Notation: W charge mass [kg], R standoff [m] from the charge centre, x = W^(1/3)/R
[kg^(1/3)/m], r0 the charge radius.  For TNT at 1630 kg/m^3, W^(1/3)/r0 = 18.97, so
R/r0 fixes x = 18.97/(R/r0).

Caveats (docs/theory.md):

* Zamyshlyaev & Yakovlev (1967; US translation 1973) are recalled from secondary
  sources, not the original text.  The near-field peak 44.1 x^1.5 MPa (6 <= R/r0 <= 12)
  is supported by its meeting the far-field branch at R/r0 = 12 (87.7 vs 87.9 MPa); the
  far-field branch 52.4 x^1.13 MPa (12 <= R/r0 <= 240) is Cole's law.  The time constant
  1e-4 W^(1/3) (R/W^(1/3))^0.24 s is the form usually cited but uncertain: other
  attributions give 18-27 us for W = 0.04 kg at R/r0 = 7-9, so compare theta to about
  +/-25 %.  The tail 0.368 P_m theta/t is certain in form for theta < t <~ 5-10 theta; some
  sources add a slow factor that is not included here.
* Cole (1948) constants are imperial (lb, ft, psi, ms) and recalled; the SI constants
  below are converted from them (52.4 MPa is also quoted as 52.16 or 52.12; the energy law
  also as 84.4 kJ/m^2 with exponent 2.04).  They hold for R/r0 >~ 10-12; nearer the
  charge they under-predict the peak.  The shape is exponential only for t <~ theta.

Outside a law's validity range the functions raise ``ValueError`` when ``strict=True``,
and otherwise warn (``EmpiricalRangeWarning``) and return the extrapolated value.
"""
import warnings

import numpy as np

TNT_DENSITY = 1630.0  # kg/m^3

ZAMYSHLYAEV_NEAR_RANGE = (6.0, 12.0)  # R/r0
ZAMYSHLYAEV_FAR_RANGE = (12.0, 240.0)  # R/r0
COLE_RANGE = (12.0, 240.0)  # R/r0; docs/theory.md: valid for R/r0 >~ 10-12

COLE_PEAK_PA = 52.4e6  # P_m = 52.4 MPa x^1.13
COLE_PEAK_EXPONENT = 1.13
COLE_THETA_S = 0.0925e-3  # theta = 0.0925 ms W^(1/3) x^-0.22
COLE_THETA_EXPONENT = -0.22
COLE_IMPULSE_PA_S = 5.75e3  # I = 5.75e3 Pa s W^(1/3) x^0.89
COLE_IMPULSE_EXPONENT = 0.89
COLE_ENERGY_FLUX_J_M2 = 82.5e3  # E = 82.5 kJ/m^2 W^(1/3) x^2.05
COLE_ENERGY_FLUX_EXPONENT = 2.05

ZAMYSHLYAEV_NEAR_PEAK_PA = 44.1e6  # P_m = 44.1 MPa x^1.5, 6 <= R/r0 <= 12
ZAMYSHLYAEV_NEAR_EXPONENT = 1.5
ZAMYSHLYAEV_THETA_S = 1.0e-4  # theta = 1e-4 s W^(1/3) (R/W^(1/3))^0.24
ZAMYSHLYAEV_THETA_EXPONENT = 0.24
ZAMYSHLYAEV_TAIL_FACTOR = 0.368  # p = 0.368 P_m theta/t for t > theta (~ e^-1)


class EmpiricalRangeWarning(UserWarning):
    """An empirical law was evaluated outside its validity range."""


def charge_radius(charge_mass, charge_density=TNT_DENSITY):
    """Radius [m] of a spherical charge, r0 = (3 W / (4 pi rho))^(1/3)."""
    return (3.0 * charge_mass / (4.0 * np.pi * charge_density)) ** (1.0 / 3.0)


def scaled_distance(charge_mass, standoff):
    """Similitude parameter x = W^(1/3)/R [kg^(1/3)/m] (Cole 1948)."""
    return charge_mass ** (1.0 / 3.0) / standoff


def _check_range(law, charge_mass, standoff, charge_density, bounds, strict):
    """Raise (strict) or warn when R/r0 lies outside ``bounds``."""
    relative_standoff = np.asarray(standoff) / charge_radius(charge_mass, charge_density)
    low, high = bounds
    if np.any(relative_standoff < low) or np.any(relative_standoff > high):
        message = (f"{law}: R/r0 = {np.min(relative_standoff):.4g}..."
                   f"{np.max(relative_standoff):.4g} outside its range [{low:g}, {high:g}]")
        if strict:
            raise ValueError(message)
        warnings.warn(message, EmpiricalRangeWarning, stacklevel=3)
    return relative_standoff


def zamyshlyaev_peak_pressure(charge_mass, standoff, charge_density=TNT_DENSITY,
                              strict=False):
    """Peak overpressure [Pa] of Zamyshlyaev & Yakovlev (1967):
    P_m = 44.1 MPa x^1.5 for 6 <= R/r0 <= 12 and 52.4 MPa x^1.13 for 12 < R/r0 <= 240."""
    relative_standoff = _check_range("Zamyshlyaev peak", charge_mass, standoff,
                                     charge_density,
                                     (ZAMYSHLYAEV_NEAR_RANGE[0], ZAMYSHLYAEV_FAR_RANGE[1]),
                                     strict)
    x = scaled_distance(charge_mass, np.asarray(standoff, dtype=np.float64))
    near = ZAMYSHLYAEV_NEAR_PEAK_PA * x ** ZAMYSHLYAEV_NEAR_EXPONENT
    far = COLE_PEAK_PA * x ** COLE_PEAK_EXPONENT
    peak = np.where(relative_standoff <= ZAMYSHLYAEV_NEAR_RANGE[1], near, far)
    return peak[()] if peak.ndim == 0 else peak


def zamyshlyaev_time_constant(charge_mass, standoff, charge_density=TNT_DENSITY,
                              strict=False):
    """Decay constant [s] of Zamyshlyaev & Yakovlev as usually cited (uncertain, +/-25 %):
    theta = 1e-4 W^(1/3) (R/W^(1/3))^0.24, for 6 <= R/r0 <= 240."""
    _check_range("Zamyshlyaev theta", charge_mass, standoff, charge_density,
                 (ZAMYSHLYAEV_NEAR_RANGE[0], ZAMYSHLYAEV_FAR_RANGE[1]), strict)
    cube_root = charge_mass ** (1.0 / 3.0)
    return (ZAMYSHLYAEV_THETA_S * cube_root
            * (np.asarray(standoff, dtype=np.float64) / cube_root)
            ** ZAMYSHLYAEV_THETA_EXPONENT)[()]


def zamyshlyaev_pressure_history(time_since_arrival, charge_mass, standoff,
                                 charge_density=TNT_DENSITY, strict=False):
    """Overpressure [Pa] at time ``time_since_arrival`` [s] after the shock arrives
    (Zamyshlyaev & Yakovlev 1967): P_m exp(-t/theta) for 0 <= t <= theta, then
    0.368 P_m theta/t (meant for t up to ~5-10 theta); 0 before arrival."""
    peak = zamyshlyaev_peak_pressure(charge_mass, standoff, charge_density, strict)
    theta = zamyshlyaev_time_constant(charge_mass, standoff, charge_density, strict)
    t = np.asarray(time_since_arrival, dtype=np.float64)
    safe_t = np.maximum(t, 1e-300)
    history = np.where(t < 0.0, 0.0,
                       np.where(t <= theta, peak * np.exp(-np.maximum(t, 0.0) / theta),
                                ZAMYSHLYAEV_TAIL_FACTOR * peak * theta / safe_t))
    return history[()] if history.ndim == 0 else history


def _cole_law(name, constant, exponent, charge_mass, standoff, charge_density, strict,
              mass_scaled):
    """K [W^(1/3)] x^alpha, the similitude form of Cole (1948)."""
    _check_range(name, charge_mass, standoff, charge_density, COLE_RANGE, strict)
    x = scaled_distance(charge_mass, np.asarray(standoff, dtype=np.float64))
    scale = charge_mass ** (1.0 / 3.0) if mass_scaled else 1.0
    return (constant * scale * x ** exponent)[()]


def cole_peak_pressure(charge_mass, standoff, charge_density=TNT_DENSITY, strict=False):
    """Peak overpressure [Pa], Cole (1948): P_m = 52.4 MPa x^1.13 (2.16e4 psi in lb, ft)."""
    return _cole_law("Cole peak", COLE_PEAK_PA, COLE_PEAK_EXPONENT, charge_mass, standoff,
                     charge_density, strict, mass_scaled=False)


def cole_time_constant(charge_mass, standoff, charge_density=TNT_DENSITY, strict=False):
    """Decay constant [s], Cole (1948): theta = 0.0925 ms W^(1/3) x^-0.22 (0.058 ms imperial)."""
    return _cole_law("Cole theta", COLE_THETA_S, COLE_THETA_EXPONENT, charge_mass, standoff,
                     charge_density, strict, mass_scaled=True)


def cole_impulse(charge_mass, standoff, charge_density=TNT_DENSITY, strict=False):
    """Impulse per area to 5 theta [Pa s], Cole (1948): I = 5.75e3 W^(1/3) x^0.89
    (1.46 psi s imperial)."""
    return _cole_law("Cole impulse", COLE_IMPULSE_PA_S, COLE_IMPULSE_EXPONENT, charge_mass,
                     standoff, charge_density, strict, mass_scaled=True)


def cole_energy_flux_density(charge_mass, standoff, charge_density=TNT_DENSITY,
                             strict=False):
    """Energy flux density to 5 theta [J/m^2], Cole (1948): E = 82.5 kJ/m^2 W^(1/3) x^2.05
    (2410 in lb/in^2 imperial; also quoted as 84.4 with exponent 2.04)."""
    return _cole_law("Cole energy flux", COLE_ENERGY_FLUX_J_M2, COLE_ENERGY_FLUX_EXPONENT,
                     charge_mass, standoff, charge_density, strict, mass_scaled=True)
