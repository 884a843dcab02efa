"""Shock-wave metrics of a pressure record p(t) at a gauge (Cole 1948, ch. 7 definitions).

All quantities refer to the overpressure q(t) = p(t) - p_ambient:

* ``peak_pa``: the largest sample of q.
* ``arrival_s``: the first time before the peak at which q reaches half of the peak, by
  linear interpolation between the two samples that bracket the crossing.  Half the peak
  (not a small threshold) makes the arrival insensitive to numerical precursors and
  ringing ahead of a smeared shock, and it lands mid-front for a front spread over a few
  samples.
* ``theta_s``: decay time constant, the time from the peak sample to the first later
  crossing of q = peak/e, interpolated linearly.  For an exponential q = P exp(-t/theta) it is
  exact whatever the sampling phase of the peak (the exponential is memoryless).
* ``impulse_pa_s``: integral of q dt over the window [arrival, arrival + 5 theta] (Cole's
  "impulse to 5 theta"), trapezoidal rule with the window ends interpolated.
* ``energy_flux_j_m2``: (1/(rho0 c0)) integral of q^2 dt over the same window, the
  acoustic energy flux density of a plane wave (Cole 1948, eq. 7.9 without the afterflow term).

Extra keys: ``peak_time_s`` and ``window_end_s``; ``window_complete`` is False when the
record ends before arrival + 5 theta (the integrals then stop at the record's end).

``window_s`` (optional) replaces the 5 theta of the window by a given duration, so that
records of the same event are integrated over the same time after their own arrival (the
comparison in ``hybrid-uwx validate``: theta, measured from the peak sample, moves with the
rise time of a captured front, and with it the own 5 theta window).
"""
import numpy as np

from hybrid_uwx.eos.materials import AMBIENT_PRESSURE


def _crossing_time(t, q, i_before, i_after, level):
    """Time at which the segment (t[i_before], q[i_before])-(t[i_after], q[i_after])
    reaches ``level`` (linear interpolation)."""
    q0, q1 = q[i_before], q[i_after]
    if q1 == q0:
        return float(t[i_after])
    weight = (level - q0) / (q1 - q0)
    return float(t[i_before] + weight * (t[i_after] - t[i_before]))


def _integrate_window(t, values, t_start, t_stop):
    """Trapezoidal integral of a sampled function over [t_start, t_stop], ends interpolated."""
    inside = (t > t_start) & (t < t_stop)
    times = np.concatenate(([t_start], t[inside], [t_stop]))
    samples = np.concatenate(([np.interp(t_start, t, values)], values[inside],
                              [np.interp(t_stop, t, values)]))
    return float(np.trapezoid(samples, times))


def shock_metrics(t, p, p_ambient=AMBIENT_PRESSURE, rho0=1000.0, c0=1480.0, window_s=None):
    """Peak, arrival, decay constant, impulse and energy flux density of a gauge record.

    Parameters: t [s] increasing sample times, p [Pa] absolute pressure samples,
    p_ambient [Pa] subtracted to get the overpressure, rho0 [kg/m^3] and c0 [m/s] the water
    impedance for the energy flux, window_s [s] the integration window after the arrival
    (None: 5 theta).  See the module docstring for the definitions.
    Returns a dict of floats (NaN where a quantity is undefined, e.g. no decay to peak/e).
    """
    t = np.asarray(t, dtype=np.float64)
    q = np.asarray(p, dtype=np.float64) - p_ambient
    if t.ndim != 1 or t.shape != q.shape or t.size < 2:
        raise ValueError("t and p must be 1D arrays of the same length (>= 2)")
    i_peak = int(np.argmax(q))
    peak = float(q[i_peak])
    result = {"peak_pa": peak, "peak_time_s": float(t[i_peak]), "arrival_s": np.nan,
              "theta_s": np.nan, "impulse_pa_s": np.nan, "energy_flux_j_m2": np.nan,
              "window_end_s": np.nan, "window_complete": False}
    if not peak > 0.0:
        return result

    half = 0.5 * peak
    i_first = int(np.argmax(q[:i_peak + 1] >= half))
    if i_first == 0:
        arrival = float(t[0])
    else:
        arrival = _crossing_time(t, q, i_first - 1, i_first, half)
    result["arrival_s"] = arrival

    decayed = peak / np.e
    below = np.nonzero(q[i_peak:] <= decayed)[0]
    if below.size:
        i_decay = i_peak + int(below[0])
        result["theta_s"] = _crossing_time(t, q, i_decay - 1, i_decay, decayed) - float(t[i_peak])
    if window_s is None:
        if not below.size:
            return result
        window_s = 5.0 * result["theta_s"]
    elif not window_s > 0.0:
        raise ValueError("window_s must be > 0")

    window_end = arrival + window_s
    result["window_complete"] = bool(window_end <= t[-1])
    window_end = min(window_end, float(t[-1]))
    result["window_end_s"] = window_end
    result["impulse_pa_s"] = _integrate_window(t, q, arrival, window_end)
    result["energy_flux_j_m2"] = _integrate_window(t, q * q, arrival, window_end) / (rho0 * c0)
    return result
