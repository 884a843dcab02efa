"""Shock metrics against analytic pulses with exact integrals."""
import numpy as np
import pytest

from hybrid_uwx.io.shock_metrics import shock_metrics

PEAK = 150.0e6
THETA = 25.0e-6
ARRIVAL = 61.234e-6  # deliberately off the sampling grid
AMBIENT = 1.0e5


def exponential_record(dt, t_end=400e-6):
    t = np.arange(0.0, t_end, dt)
    since = t - ARRIVAL
    q = np.where(since >= 0.0, PEAK * np.exp(-np.maximum(since, 0.0) / THETA), 0.0)
    return t, AMBIENT + q


@pytest.mark.parametrize("dt", [0.1e-6, 0.02e-6])
def test_exponential_pulse_metrics_match_closed_forms(dt):
    t, p = exponential_record(dt)
    metrics = shock_metrics(t, p, p_ambient=AMBIENT, rho0=1000.0, c0=1480.0)
    # the sampled peak lags the jump by at most dt: relative error <= dt/theta
    assert metrics["peak_pa"] == pytest.approx(PEAK, rel=dt / THETA)
    # the half-peak crossing lies on the interpolated jump, within one sample of it
    assert abs(metrics["arrival_s"] - ARRIVAL) <= dt
    # memoryless decay: theta exact up to linear interpolation, O(dt^2/theta)
    assert metrics["theta_s"] == pytest.approx(THETA, abs=dt**2 / THETA + 1e-15)
    # integral_0^{5 theta} P exp(-t/theta) dt = P theta (1 - e^-5); the jump smeared over
    # one sample and the arrival error cost O(P dt)
    impulse_exact = PEAK * THETA * (1.0 - np.exp(-5.0))
    assert metrics["impulse_pa_s"] == pytest.approx(impulse_exact, rel=2.0 * dt / THETA)
    flux_exact = PEAK**2 * THETA / 2.0 * (1.0 - np.exp(-10.0)) / (1000.0 * 1480.0)
    assert metrics["energy_flux_j_m2"] == pytest.approx(flux_exact, rel=2.0 * dt / THETA)
    assert metrics["window_complete"]


def test_zamyshlyaev_shaped_pulse_integrals():
    """q = P exp(-s/theta) for s <= theta, then 0.368 P theta/s (s = t - arrival):
    impulse to 5 theta = P theta [(1 - 1/e) + 0.368 ln 5]."""
    dt = 0.01e-6
    t = np.arange(0.0, 300e-6, dt)
    since = t - ARRIVAL
    safe = np.maximum(since, 1e-30)
    q = np.where(since < 0.0, 0.0,
                 np.where(since <= THETA, PEAK * np.exp(-safe / THETA),
                          0.368 * PEAK * THETA / safe))
    metrics = shock_metrics(t, q, p_ambient=0.0)
    assert metrics["theta_s"] == pytest.approx(THETA, rel=2 * dt / THETA)
    impulse_exact = PEAK * THETA * ((1.0 - np.exp(-1.0)) + 0.368 * np.log(5.0))
    assert metrics["impulse_pa_s"] == pytest.approx(impulse_exact, rel=3 * dt / THETA)
    flux_exact = PEAK**2 * THETA * ((1.0 - np.exp(-2.0)) / 2.0
                                    + 0.368**2 * (1.0 - 1.0 / 5.0)) / (1000.0 * 1480.0)
    assert metrics["energy_flux_j_m2"] == pytest.approx(flux_exact, rel=3 * dt / THETA)


def test_arrival_ignores_precursor_below_half_peak_and_uses_linear_front():
    """A linear front from 0 to P over [t1, t2] crosses P/2 at its midpoint exactly."""
    t = np.linspace(0.0, 200e-6, 20001)
    t1, t2 = 40e-6, 44e-6
    front = np.clip((t - t1) / (t2 - t1), 0.0, 1.0)
    q = PEAK * front * np.exp(-np.maximum(t - t2, 0.0) / THETA)
    q += np.where((t > 20e-6) & (t < 25e-6), 0.3 * PEAK, 0.0)  # precursor below half
    metrics = shock_metrics(t, q, p_ambient=0.0)
    assert metrics["arrival_s"] == pytest.approx(0.5 * (t1 + t2), abs=1e-12)
    assert metrics["peak_time_s"] == pytest.approx(t2, abs=t[1] - t[0])


def test_short_record_flags_incomplete_window_and_no_decay_gives_nan():
    t, p = exponential_record(0.1e-6, t_end=100e-6)
    metrics = shock_metrics(t, p, p_ambient=AMBIENT)
    assert not metrics["window_complete"]
    assert metrics["window_end_s"] == pytest.approx(t[-1])
    rising = shock_metrics(t, AMBIENT + 1e6 * t / t[-1], p_ambient=AMBIENT)
    assert np.isnan(rising["theta_s"]) and np.isnan(rising["impulse_pa_s"])


@pytest.mark.parametrize("window", [2.0 * THETA, 7.5 * THETA])
def test_given_window_integrates_that_long_after_the_arrival(window):
    """integral_0^W P exp(-t/theta) dt = P theta (1 - exp(-W/theta)), whatever theta reads."""
    dt = 0.02e-6
    t, p = exponential_record(dt)
    metrics = shock_metrics(t, p, p_ambient=AMBIENT, window_s=window)
    assert metrics["window_end_s"] == pytest.approx(metrics["arrival_s"] + window, abs=1e-15)
    exact = PEAK * THETA * (1.0 - np.exp(-window / THETA))
    assert metrics["impulse_pa_s"] == pytest.approx(exact, rel=2.0 * dt / THETA)
    assert metrics["theta_s"] == pytest.approx(THETA, abs=dt**2 / THETA + 1e-15)
    with pytest.raises(ValueError, match="window_s"):
        shock_metrics(t, p, p_ambient=AMBIENT, window_s=0.0)
