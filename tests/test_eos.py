"""EOS kernels against analytic values, published data and finite differences."""
import numpy as np
import pytest

from hybrid_uwx.eos import (TAIT, STIFFENED_GAS, IDEAL_GAS, MIE_GRUNEISEN, JWL,
                            P_MIN_SLOT, pressure, unclipped_pressure, sound_speed,
                            pressure_and_sound_speed,
                            energy_from_pressure, density_from_pressure, tait_params,
                            water_tait, water_mie_gruneisen, tnt_jwl,
                            water_stiffened_gas, air, ambient_state, tnt_detonation_state)

WATER_MG_E0 = 1.0e5 / (0.4934 * 1000.0)  # e giving 1e5 Pa at rho0: p = gamma0 rho0 e


def isentropic_derivative_fd(kind, params, rho, e, relative_step=1e-5):
    """Central difference of p along the isentrope tangent de = (p/rho^2) drho."""
    p = unclipped_pressure(kind, params, rho, e)
    h = relative_step * rho
    de = p / (rho * rho) * h
    p_plus = unclipped_pressure(kind, params, rho + h, e + de)
    p_minus = unclipped_pressure(kind, params, rho - h, e - de)
    return (p_plus - p_minus) / (2.0 * h)


STATES = [
    ("tait", water_tait(), 1050.0, 0.0),
    ("stiffened gas", water_stiffened_gas(), 1100.0, 1.0e6),
    ("ideal gas", air(), 1.2, 2.1e5),
    ("mie-gruneisen compressed", water_mie_gruneisen(), 1250.0, 5.0e4),
    ("mie-gruneisen strongly compressed", water_mie_gruneisen(), 1600.0, 6.0e5),
    ("mie-gruneisen tension", water_mie_gruneisen(), 960.0, WATER_MG_E0),
    ("mie-gruneisen expanded, hot", water_mie_gruneisen(), 900.0, 3.0e5),
    ("jwl detonation state", tnt_jwl(), 1630.0, 7.0e9 / 1630.0),
    ("jwl expanded products", tnt_jwl(), 150.0, 1.5e6),
    ("jwl compressed", tnt_jwl(), 2228.0, 6.0e6),
]


@pytest.mark.parametrize("name, material, rho, e", STATES, ids=[s[0] for s in STATES])
def test_sound_speed_matches_finite_difference_isentropic_derivative(name, material, rho, e):
    kind, params = material
    c = sound_speed(kind, params, rho, e)
    c2_fd = isentropic_derivative_fd(kind, params, rho, e)
    # central difference: truncation O(h^2) ~ 1e-10 relative, round-off ~ eps p/(h c^2)
    assert c * c == pytest.approx(c2_fd, rel=1e-6)


def test_mie_gruneisen_sound_speed_is_continuous_at_reference_density():
    kind, params = water_mie_gruneisen()
    rho0 = 1000.0
    c_below = sound_speed(kind, params, rho0 * (1 - 1e-9), WATER_MG_E0)
    c_above = sound_speed(kind, params, rho0 * (1 + 1e-9), WATER_MG_E0)
    assert c_above == pytest.approx(c_below, rel=1e-6)
    # at mu = 0: c^2 = C^2 + a e + p0 gamma0 / rho0
    c2_expected = 1480.0**2 + 1.3937 * WATER_MG_E0 + 1.0e5 * 0.4934 / rho0
    assert c_below**2 == pytest.approx(c2_expected, rel=1e-8)


def test_jwl_constant_volume_detonation_pressure_is_8_38_gpa():
    kind, params = tnt_jwl()
    rho, e = tnt_detonation_state(params)
    assert (rho, e) == (1630.0, pytest.approx(4.294e6, rel=1e-3))
    # docs/theory.md: p(V = 1, E0 = 7e9 J/m^3) = 8.38 GPa, quoted to 3 digits
    assert pressure(kind, params, rho, e) == pytest.approx(8.38e9, abs=0.006e9)


def test_jwl_reproduces_published_chapman_jouguet_state():
    """CJ point of TNT: rho_CJ = 2228 kg/m^3, p_CJ = 21 GPa, D = 6930 m/s (Dobratz &
    Crawford 1985).  On the Rayleigh line e_CJ = e0 + p_CJ (v0 - v_CJ)/2, and the
    CJ condition is D = u_CJ + c_CJ with u_CJ = D (1 - rho0/rho_CJ)."""
    kind, params = tnt_jwl()
    rho0, e0 = 1630.0, 7.0e9 / 1630.0
    rho_cj, p_cj, detonation_speed = 2228.0, 21.0e9, 6930.0
    e_cj = e0 + 0.5 * p_cj * (1.0 / rho0 - 1.0 / rho_cj)
    # the published values carry 2-3 digits: allow 2 %
    assert pressure(kind, params, rho_cj, e_cj) == pytest.approx(p_cj, rel=0.02)
    u_cj = detonation_speed * (1.0 - rho0 / rho_cj)
    assert u_cj + sound_speed(kind, params, rho_cj, e_cj) == pytest.approx(
        detonation_speed, rel=0.02)


def test_mie_gruneisen_ambient_state_gives_one_atmosphere():
    kind, params = water_mie_gruneisen()
    rho, e = ambient_state(kind, params)
    assert rho == 1000.0
    assert e == pytest.approx(WATER_MG_E0, rel=1e-12)
    assert pressure(kind, params, 1000.0, WATER_MG_E0) == pytest.approx(1.0e5, rel=1e-12)


def us_up_hugoniot(eta, c_bulk, s1, s2, s3, rho0):
    """Hugoniot from (rho0, p=0, E=0) of Us = C + S1 up + S2 up^2/Us + S3 up^3/Us^2:
    with eta = up/Us = 1 - rho0/rho, Us = C / (1 - S1 eta - S2 eta^2 - S3 eta^3),
    p_H = rho0 Us up and E_H = p_H eta / 2 (Rankine-Hugoniot energy per initial volume)."""
    shock_speed = c_bulk / (1.0 - s1 * eta - s2 * eta**2 - s3 * eta**3)
    p_h = rho0 * shock_speed * eta * shock_speed
    return p_h, 0.5 * p_h * eta


@pytest.mark.parametrize("eta", [0.01, 0.05, 0.1, 0.2, 0.3])
def test_mie_gruneisen_lies_on_its_us_up_hugoniot(eta):
    kind, params = water_mie_gruneisen()
    rho0 = 1000.0
    p_h, energy_per_volume = us_up_hugoniot(eta, 1480.0, 2.56, -1.986, 0.2268, rho0)
    rho = rho0 / (1.0 - eta)
    assert pressure(kind, params, rho, energy_per_volume / rho0) == pytest.approx(p_h, rel=1e-12)


def test_mie_gruneisen_tension_branch_is_linear():
    kind, params = water_mie_gruneisen()
    mu = -0.02
    e = 300.0
    expected = 1000.0 * 1480.0**2 * mu + (0.4934 + 1.3937 * mu) * 1000.0 * e
    assert pressure(kind, params, 1000.0 * (1 + mu), e) == pytest.approx(expected, rel=1e-13)


def test_cavitation_cut_off_clips_pressure_and_keeps_sound_speed_positive():
    kind, params = water_mie_gruneisen(p_min=0.0)
    rho = 900.0  # mu = -0.1: unclipped p ~ -2.2e8 Pa
    assert unclipped_pressure(kind, params, rho, WATER_MG_E0) < -1e8
    assert pressure(kind, params, rho, WATER_MG_E0) == 0.0
    c = sound_speed(kind, params, rho, WATER_MG_E0)
    assert np.isfinite(c) and 0.9 * 1480.0 < c < 1.1 * 1480.0
    # extreme expansion of the products: c stays finite and positive
    kind, params = tnt_jwl(p_min=0.0)
    c = sound_speed(kind, params, 1e-3, 0.0)
    assert np.isfinite(c) and c > 0.0


def test_gruneisen_factor_is_floored_at_zero_in_deep_tension():
    # gamma0 + a mu changes sign at rho0 (1 - gamma0/a) = 646 kg/m^3; below it the law is
    # the cold term alone: p = rho0 C^2 mu whatever e, and c = C
    kind, params = water_mie_gruneisen()
    rho = 150.0  # a water particle carried into the products (axisymmetric shock run)
    mu = rho / 1000.0 - 1.0
    for e in (-4.4e5, 0.0, 4.46e5):
        assert unclipped_pressure(kind, params, rho, e) == pytest.approx(
            1000.0 * 1480.0**2 * mu, rel=1e-14)
        assert sound_speed(kind, params, rho, e) == pytest.approx(1480.0, rel=1e-14)
    # continuous at the floor: just above it the energy term is nearly gone
    rho_floor = 1000.0 * (1.0 - 0.4934 / 1.3937)
    e = 4.46e5
    above = unclipped_pressure(kind, params, rho_floor * (1 + 1e-9), e)
    cold = 1000.0 * 1480.0**2 * (rho_floor / 1000.0 - 1.0)
    assert above == pytest.approx(cold, rel=1e-8)
    # with the cavitation cut-off the state is clipped and keeps c = C
    kind, params = water_mie_gruneisen(p_min=0.0)
    assert pressure_and_sound_speed(kind, params, rho, e) == pytest.approx((0.0, 1480.0),
                                                                           rel=1e-14)


def test_ideal_and_stiffened_gas_sound_speed_closed_forms():
    kind, params = air()
    rho, e = 1.2, 2.08e5
    p = 0.4 * rho * e
    assert sound_speed(kind, params, rho, e) == pytest.approx(np.sqrt(1.4 * p / rho), rel=1e-13)
    kind, params = water_stiffened_gas()
    rho, e = 1000.0, 1.0e6  # p = 0.76 GPa
    p = 3.4 * rho * e - 4.4 * 6e8
    assert pressure(kind, params, rho, e) == pytest.approx(p, rel=1e-13)
    assert sound_speed(kind, params, rho, e) == pytest.approx(
        np.sqrt(4.4 * (p + 6e8) / rho), rel=1e-13)


INVERSION_STATES = [
    ("stiffened gas", water_stiffened_gas(), 1020.0, 7.0e5),
    ("ideal gas", air(), 3.2, 2.0e6),
    ("mie-gruneisen compressed", water_mie_gruneisen(), 1300.0, 2.0e4),
    ("mie-gruneisen tension", water_mie_gruneisen(), 980.0, WATER_MG_E0),
    ("jwl", tnt_jwl(), 1630.0, 7.0e9 / 1630.0),
    ("jwl expanded", tnt_jwl(), 40.0, 8.0e5),
]


@pytest.mark.parametrize("name, material, rho, e", INVERSION_STATES,
                         ids=[s[0] for s in INVERSION_STATES])
def test_energy_and_density_from_pressure_invert_the_pressure_law(name, material, rho, e):
    kind, params = material
    p = unclipped_pressure(kind, params, rho, e)
    assert energy_from_pressure(kind, params, rho, p) == pytest.approx(e, rel=1e-9)
    assert density_from_pressure(kind, params, p, e) == pytest.approx(rho, rel=1e-9)


def test_tait_inverse_is_analytic_and_energy_free():
    kind, params = TAIT, tait_params(rho0=1000.0, c0=1480.0, gamma=7.0, p_ref=1e5)
    b = 1000.0 * 1480.0**2 / 7.0
    p = 5.0e7
    rho_expected = 1000.0 * ((p - 1e5) / b + 1.0) ** (1.0 / 7.0)
    assert density_from_pressure(kind, params, p, 123.0) == pytest.approx(rho_expected, rel=1e-14)
    assert energy_from_pressure(kind, params, 1010.0, p) == 0.0
    rho, e = ambient_state(*water_tait())
    assert rho == pytest.approx(1000.0, rel=1e-14) and e == 0.0


def test_new_kinds_keep_the_common_cut_off_slot():
    for kind, params in (water_mie_gruneisen(p_min=-1e6), tnt_jwl(p_min=-1e6)):
        assert params.shape == (12,) and params[P_MIN_SLOT] == -1e6
        assert kind in (MIE_GRUNEISEN, JWL)
    assert STIFFENED_GAS != IDEAL_GAS


def test_kernels_are_callable_from_numba():
    from numba import njit

    @njit
    def pressure_of_array(kind, params, rho, e):
        out = np.empty(rho.size)
        for i in range(rho.size):
            out[i] = pressure(kind, params, rho[i], e[i]) + 0.0 * sound_speed(
                kind, params, rho[i], e[i])
        return out

    kind, params = water_mie_gruneisen()
    rho = np.array([990.0, 1000.0, 1100.0])
    e = np.full(3, WATER_MG_E0)
    expected = [pressure(kind, params, r, WATER_MG_E0) for r in rho]
    assert np.allclose(pressure_of_array(kind, params, rho, e), expected, rtol=1e-15)
