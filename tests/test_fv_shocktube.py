"""FV shock tubes against the exact Riemann solution (hybrid_uwx.reference.riemann)."""
import numpy as np
import pytest

from hybrid_uwx.fv.shocktube import make_shocktube
from hybrid_uwx.reference.riemann import star_region

RESOLUTIONS = (100, 200, 400, 800)


def _run(preset, n, **kw):
    case = make_shocktube(preset, n, **kw)
    case.solver.run(case.t_end)
    f = case.solver.fields()
    return case, f


def _observed_order(cells, errors):
    """Least-squares slope of log(error) against log(dx)."""
    return np.polyfit(np.log(1.0 / np.asarray(cells)), np.log(errors), 1)[0]


def _contact_window(case, x):
    """Cells between the rarefaction tail and the shock, 4 cells clear of both."""
    star = star_region(case.left, case.right)
    t = case.t_end
    dx = x[1] - x[0]
    left, right = case.left, case.right
    c_star_l = np.sqrt(left.gamma * (star.pressure + left.p_inf) / star.density_left)
    tail = case.x0 + (star.velocity - c_star_l) * t
    g = right.gamma
    ratio = (star.pressure + right.p_inf) / (right.pressure + right.p_inf)
    shock = case.x0 + (right.velocity + right.sound_speed * np.sqrt(
        (g + 1) / (2 * g) * ratio + (g - 1) / (2 * g))) * t
    return (x > tail + 4 * dx) & (x < shock - 4 * dx), star


def assert_contact_within_one_percent(case, f):
    """Within 20 cells of the contact, clear of the fan tail and the shock: p and u within
    1 % of p*, u*, the density within 1 % of the contact jump outside [rho*_R, rho*_L]."""
    x = f["position"][:, 0]
    window, star = _contact_window(case, x)
    window &= np.abs(x - (case.x0 + star.velocity * case.t_end)) < 20 * (x[1] - x[0])
    assert np.max(np.abs(f["pressure"][window] - star.pressure)) <= 0.01 * star.pressure
    assert np.max(np.abs(f["velocity"][window, 0] - star.velocity)) <= 0.01 * abs(star.velocity)
    lo = min(star.density_left, star.density_right)
    hi = max(star.density_left, star.density_right)
    d = f["density"][window]
    assert d.min() >= lo - 0.01 * (hi - lo) and d.max() <= hi + 0.01 * (hi - lo)


@pytest.mark.parametrize("preset", ["sod", "water"])
def test_density_l1_error_converges_at_order_08(preset):
    errors = []
    for n in RESOLUTIONS:
        case, f = _run(preset, n)
        x = f["position"][:, 0]
        exact = case.exact(x)
        errors.append(np.mean(np.abs(f["density"] - exact["density"])) * (x[-1] - x[0]))
        # positivity: density and pressure stay positive (above the EOS cut-off)
        assert f["density"].min() > 0.0 and f["pressure"].min() > 0.0
    order = _observed_order(RESOLUTIONS, errors)
    print(f"{preset}: L1(rho) {errors}, observed order {order:.3f}")
    assert order >= 0.8


@pytest.mark.parametrize("preset", ["sod", "water"])
@pytest.mark.parametrize("limiter", ["minmod", "vanleer", "mc"])
def test_no_oscillation_above_one_percent_at_contact(preset, limiter):
    """Within 20 cells of the contact (and clear of the fan tail and the shock), p and u stay
    within 1 % of p*, u*, and the density within 1 % of the contact jump outside
    [rho*_R, rho*_L] (no over/undershoot)."""
    case, f = _run(preset, 400, limiter=limiter)
    x = f["position"][:, 0]
    window, star = _contact_window(case, x)
    x_contact = case.x0 + star.velocity * case.t_end
    window &= np.abs(x - x_contact) < 20 * (x[1] - x[0])
    p = f["pressure"][window]
    u = f["velocity"][window, 0]
    rho = f["density"][window]
    assert np.max(np.abs(p - star.pressure)) <= 0.01 * star.pressure
    assert np.max(np.abs(u - star.velocity)) <= 0.01 * abs(star.velocity)
    lo = min(star.density_left, star.density_right)
    hi = max(star.density_left, star.density_right)
    jump = hi - lo
    assert rho.min() >= lo - 0.01 * jump and rho.max() <= hi + 0.01 * jump


def test_rusanov_flux_also_converges_on_sod():
    """The fallback flux alone is a consistent first-order-in-discontinuities scheme."""
    errors = []
    for n in (100, 200, 400):
        case, f = _run("sod", n, flux="rusanov")
        x = f["position"][:, 0]
        errors.append(np.mean(np.abs(f["density"] - case.exact(x)["density"])))
    assert _observed_order((100, 200, 400), errors) >= 0.6
