"""Pressure -> specific internal energy for any EOS of ``hybrid_uwx.eos``.

Initial data, prescribed and callback boundary states come as (rho, u, p), while the FV state
carries energy.  ``hybrid_uwx.eos.core.energy_from_pressure`` is used when that module provides
it; otherwise e is found by Newton's method on ``pressure(kind, params, rho, e) = p`` with a
finite-difference derivative (every EOS here is affine in e at fixed rho, so it converges in
one or two steps).  A barotropic law (Tait, dp/de = 0) returns e = 0: its energy is passive.
"""
import numpy as np
from numba import njit

from hybrid_uwx.eos import core as _eos

pressure = _eos.pressure
sound_speed = _eos.sound_speed


@njit(cache=True)
def _energy_by_newton(kind, params, rho, p):
    """Solve pressure(kind, params, rho, e) = p for e (Newton, finite-difference slope)."""
    e = 0.0
    for _ in range(30):
        f0 = pressure(kind, params, rho, e) - p
        h = 1e-7 * max(abs(e), 1.0)
        slope = (pressure(kind, params, rho, e + h) - p - f0) / h
        if slope == 0.0:
            return e if _ > 0 else 0.0
        step = f0 / slope
        e -= step
        if abs(step) <= 1e-14 * max(abs(e), 1.0):
            break
    return e


if hasattr(_eos, "energy_from_pressure"):
    specific_energy = _eos.energy_from_pressure
else:
    specific_energy = _energy_by_newton


@njit(cache=True)
def specific_energy_array(kind, params, rho, p):
    """Vectorised e(rho, p) [J/kg] over arrays rho [kg/m^3], p [Pa]."""
    out = np.empty(rho.shape[0])
    for i in range(rho.shape[0]):
        out[i] = specific_energy(kind, params, rho[i], p[i])
    return out


@njit(cache=True)
def pressure_array(kind, params, rho, e):
    """Vectorised pressure(kind, params, rho, e) [Pa]."""
    out = np.empty(rho.shape[0])
    for i in range(rho.shape[0]):
        out[i] = pressure(kind, params, rho[i], e[i])
    return out


@njit(cache=True)
def sound_speed_array(kind, params, rho, e):
    """Vectorised sound_speed(kind, params, rho, e) [m/s]."""
    out = np.empty(rho.shape[0])
    for i in range(rho.shape[0]):
        out[i] = sound_speed(kind, params, rho[i], e[i])
    return out


@njit(cache=True, inline="always", error_model="numpy")
def pressure_sound_speed(kind, params, rho, rhoe):
    """(p [Pa], c [m/s]) from density and internal energy per volume rho e [J/m^3].

    Ideal and stiffened gas in closed form, written with the same operations as
    ``hybrid_uwx.eos.core`` so the values are the same bits (the well-balanced rest state
    relies on face and cell pressures agreeing exactly); other kinds through the dispatch."""
    e = rhoe / rho
    if kind == _eos.IDEAL_GAS:
        gamma = params[0]
        p = max((gamma - 1.0) * rho * e, params[_eos.P_MIN_SLOT])
        return p, np.sqrt(max(gamma * (gamma - 1.0) * e, 0.0))
    if kind == _eos.STIFFENED_GAS:
        gamma = params[0]
        p_law = (gamma - 1.0) * rho * e - gamma * params[1]
        c2 = gamma * (p_law + params[1]) / rho
        return max(p_law, params[_eos.P_MIN_SLOT]), np.sqrt(max(c2, 0.0))
    # one call, not two: separate pressure/sound_speed calls here cost the closed-form
    # branches above ~25 ns per call (measured), the combined call does not
    return _eos.pressure_and_sound_speed(kind, params, rho, e)


@njit(cache=True, inline="always", error_model="numpy")
def pressure_derivatives(kind, params, rho, rhoe, p):
    """kappa = dp/d(rho e) at fixed rho and chi = dp/drho at fixed rho e.

    Exact for ideal and stiffened gas (kappa = gamma - 1, chi = 0); other kinds by one-sided
    differences of the dispatch (exact for laws affine in rho e up to round-off)."""
    if kind == _eos.IDEAL_GAS or kind == _eos.STIFFENED_GAS:
        return params[0] - 1.0, 0.0
    h = 1e-7 * max(abs(rhoe), 1e-3 * abs(p), 1e-300)
    kappa = (pressure(kind, params, rho, (rhoe + h) / rho) - p) / h
    dr = 1e-7 * rho
    chi = (pressure(kind, params, rho + dr, rhoe / (rho + dr)) - p) / dr
    return kappa, chi
