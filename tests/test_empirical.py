"""Empirical UNDEX laws against docs/theory.md and Cole's imperial constants."""
import numpy as np
import pytest

from hybrid_uwx.reference.empirical import (EmpiricalRangeWarning, charge_radius,
                                            scaled_distance, zamyshlyaev_peak_pressure,
                                            zamyshlyaev_time_constant,
                                            zamyshlyaev_pressure_history,
                                            cole_peak_pressure, cole_time_constant,
                                            cole_impulse, cole_energy_flux_density)

CHARGE_MASS = 0.04  # kg, test case 1
# docs/theory.md (derived there), quoted to 4 digits: R/r0 -> values
TABLE_1_3 = {
    7: dict(standoff=0.1262, x=2.710, zam_peak=196.8e6, cole_peak=161.7e6,
            zam_theta=26.9e-6, cole_theta=25.4e-6),
    9: dict(standoff=0.1622, x=2.108, zam_peak=135.0e6, cole_peak=121.7e6,
            zam_theta=28.6e-6, cole_theta=26.8e-6),
}
ROUNDING = 0.5  # half a unit in the last quoted digit


def test_charge_radius_of_case_1():
    assert charge_radius(CHARGE_MASS) == pytest.approx(0.01803, abs=ROUNDING * 1e-5)
    # W^(1/3)/r0 = (4 pi rho/3)^(1/3) = 18.97 for TNT
    assert CHARGE_MASS ** (1 / 3) / charge_radius(CHARGE_MASS) == pytest.approx(
        18.97, abs=ROUNDING * 0.01)


@pytest.mark.parametrize("relative_standoff", [7, 9])
def test_peak_and_theta_match_table_1_3(relative_standoff):
    row = TABLE_1_3[relative_standoff]
    standoff = relative_standoff * charge_radius(CHARGE_MASS)
    assert standoff == pytest.approx(row["standoff"], abs=ROUNDING * 1e-4)
    assert scaled_distance(CHARGE_MASS, standoff) == pytest.approx(row["x"], abs=ROUNDING * 1e-3)
    assert zamyshlyaev_peak_pressure(CHARGE_MASS, standoff, strict=True) == pytest.approx(
        row["zam_peak"], abs=ROUNDING * 0.1e6)
    assert zamyshlyaev_time_constant(CHARGE_MASS, standoff, strict=True) == pytest.approx(
        row["zam_theta"], abs=ROUNDING * 0.1e-6)
    # Cole's laws are outside their range here (R/r0 < 12): a warning, same numbers
    with pytest.warns(EmpiricalRangeWarning):
        assert cole_peak_pressure(CHARGE_MASS, standoff) == pytest.approx(
            row["cole_peak"], abs=ROUNDING * 0.1e6)
    with pytest.warns(EmpiricalRangeWarning):
        assert cole_time_constant(CHARGE_MASS, standoff) == pytest.approx(
            row["cole_theta"], abs=ROUNDING * 0.1e-6)


def test_zamyshlyaev_branches_meet_at_twelve_charge_radii():
    """docs/theory.md check: 87.7 MPa (near law) vs 87.9 MPa (far law) at R/r0 = 12."""
    r0 = charge_radius(CHARGE_MASS)
    below = zamyshlyaev_peak_pressure(CHARGE_MASS, 12.0 * r0 * (1 - 1e-12), strict=True)
    above = zamyshlyaev_peak_pressure(CHARGE_MASS, 12.0 * r0 * (1 + 1e-12), strict=True)
    assert below == pytest.approx(87.7e6, abs=0.05e6)
    assert above == pytest.approx(87.9e6, abs=0.05e6)


def test_validity_ranges_raise_when_strict_and_warn_otherwise():
    r0 = charge_radius(CHARGE_MASS)
    with pytest.raises(ValueError):
        zamyshlyaev_peak_pressure(CHARGE_MASS, 3.0 * r0, strict=True)
    with pytest.raises(ValueError):
        zamyshlyaev_time_constant(CHARGE_MASS, 300.0 * r0, strict=True)
    with pytest.raises(ValueError):
        cole_impulse(CHARGE_MASS, 8.0 * r0, strict=True)
    with pytest.warns(EmpiricalRangeWarning):
        zamyshlyaev_peak_pressure(CHARGE_MASS, 3.0 * r0)


# Cole (1948) imperial constants (lb, ft, psi, ms), docs/theory.md
LB = 0.45359237  # kg
FT = 0.3048  # m
PSI = 6894.757  # Pa
IN_LB_PER_IN2 = 4.4482216 * 0.0254 / 0.0254**2  # (lbf in)/in^2 in J/m^2


def imperial_law(constant_si_units, exponent, charge_mass, standoff, mass_scaled):
    """Evaluate K [W_lb^(1/3)] x_imp^alpha with W in lb and R in ft."""
    w_lb = charge_mass / LB
    x_imperial = w_lb ** (1 / 3) / (standoff / FT)
    scale = w_lb ** (1 / 3) if mass_scaled else 1.0
    return constant_si_units * scale * x_imperial**exponent


@pytest.mark.parametrize("standoff", [1.5, 5.0, 20.0])
def test_cole_si_constants_are_the_imperial_laws_converted(standoff):
    charge_mass = 5.0  # kg: r0 = 0.090 m, R/r0 = 17, 55, 222
    r0 = charge_radius(charge_mass)
    assert 12 <= standoff / r0 <= 240
    # SI constants are rounded to 3 digits: allow 0.5 %
    assert cole_peak_pressure(charge_mass, standoff, strict=True) == pytest.approx(
        imperial_law(2.16e4 * PSI, 1.13, charge_mass, standoff, False), rel=5e-3)
    assert cole_time_constant(charge_mass, standoff, strict=True) == pytest.approx(
        imperial_law(0.058e-3, -0.22, charge_mass, standoff, True), rel=5e-3)
    assert cole_impulse(charge_mass, standoff, strict=True) == pytest.approx(
        imperial_law(1.46 * PSI, 0.89, charge_mass, standoff, True), rel=5e-3)
    assert cole_energy_flux_density(charge_mass, standoff, strict=True) == pytest.approx(
        imperial_law(2410.0 * IN_LB_PER_IN2, 2.05, charge_mass, standoff, True), rel=5e-3)


def test_zamyshlyaev_history_shape():
    r0 = charge_radius(CHARGE_MASS)
    standoff = 7.0 * r0
    peak = zamyshlyaev_peak_pressure(CHARGE_MASS, standoff)
    theta = zamyshlyaev_time_constant(CHARGE_MASS, standoff)
    assert zamyshlyaev_pressure_history(-1e-6, CHARGE_MASS, standoff) == 0.0
    assert zamyshlyaev_pressure_history(0.0, CHARGE_MASS, standoff) == pytest.approx(peak)
    # the tail 0.368 P theta/t joins exp(-1) P at t = theta to 0.05 % (0.368 vs 0.36788)
    just_before = zamyshlyaev_pressure_history(theta, CHARGE_MASS, standoff)
    just_after = zamyshlyaev_pressure_history(theta * (1 + 1e-12), CHARGE_MASS, standoff)
    assert just_before == pytest.approx(peak / np.e, rel=1e-12)
    assert just_after == pytest.approx(just_before, rel=5e-4)
    t = np.array([2.0, 5.0]) * theta
    assert np.allclose(zamyshlyaev_pressure_history(t, CHARGE_MASS, standoff),
                       0.368 * peak / np.array([2.0, 5.0]), rtol=1e-12)
