"""Equation-of-state kernels shared by SPH, FV and the references.

Every equation of state is a pure numba function of (density [kg/m^3], specific internal
energy [J/kg]) returning pressure [Pa] and sound speed [m/s].  A material is described by
an integer ``kind`` and a float64 parameter vector ``params`` of length ``NPARAM``, so a
numba loop over particles or cells can call ``pressure(kind, params, rho, e)`` for any
material without Python objects.  The last slot of every parameter vector is the
cavitation cut-off ``p_min`` (pressure floor; ``-1e300`` means none).

Parameter layouts (slot: meaning):

* TAIT (0): 0 rho0, 1 c0, 2 gamma, 3 p_ref.  p = B[(rho/rho0)^gamma - 1] + p_ref with
  B = rho0 c0^2 / gamma (Batchelor 1967; Monaghan 1994).
* STIFFENED_GAS (1): 0 gamma, 1 p_inf.  p = (gamma - 1) rho e - gamma p_inf
  (Harlow & Amsden 1971; water gamma 4.4, p_inf 6e8 Pa in Saurel & Abgrall 1999).
* IDEAL_GAS (2): 0 gamma.  p = (gamma - 1) rho e.
* MIE_GRUNEISEN (3): 0 rho0, 1 C, 2 S1, 3 S2, 4 S3, 5 gamma0, 6 a.  Us-up shock-Hugoniot
  form (LS-DYNA *EOS_GRUNEISEN; docs/theory.md), mu = rho/rho0 - 1, E = rho0 e:
  mu > 0:  p = rho0 C^2 mu [1 + (1 - gamma0/2) mu - (a/2) mu^2] / D^2 + (gamma0 + a mu) E,
           D = 1 - (S1 - 1) mu - S2 mu^2/(mu + 1) - S3 mu^3/(mu + 1)^2;
  mu <= 0: p = rho0 C^2 mu + (gamma0 + a mu) E.
* JWL (4): 0 rho0, 1 A, 2 B, 3 R1, 4 R2, 5 omega, 6 e0 (detonation energy per mass of the
  unreacted explosive, J/kg; read by initialisation only, not by the pressure).
  p = A(1 - omega eta/R1) exp(-R1/eta) + B(1 - omega eta/R2) exp(-R2/eta) + omega rho e,
  eta = rho/rho0 (Lee, Hornig & Kury 1968; Dobratz & Crawford 1985; docs/theory.md).

Sound speed is the isentropic derivative c^2 = dp/drho|_e + (p/rho^2) dp/de|_rho, written
analytically.  It is evaluated with the *unclipped* pressure (the thermodynamic state), and
for MIE_GRUNEISEN and JWL c^2 is floored at ``SOUND_SPEED_FLOOR**2`` so that it stays finite
and positive in tension or extreme expansion (the floor only matters far outside the
calibrated range: for water in tension c^2 = C^2 + a e + p (gamma0 + a mu) rho0/rho^2 ~ C^2).

The Gruneisen factor gamma0 + a mu of MIE_GRUNEISEN is floored at zero.  The linear form is
a correction about mu = 0; extrapolated far into tension it changes sign below
rho0 (1 - gamma0/a) (646 kg/m^3 for water), where a negative gamma turns the energy
equation unstable: an expanding particle loses energy, and with gamma < 0 a falling e
raises p, which drives the expansion on.  Only water carried into the expanding products
gets there: in the axisymmetric shock runs such a particle (rho 150 kg/m^3 at 2 mm) had
c = 8.5 km/s from the term p k / rho^2 of two negative factors and set the time step of
the whole run, and with the bulk C given to cut-off states instead, one at 1 mm
(rho 24 kg/m^3) blew up.  With the floor such a state has p = rho0 C^2 mu (cut off in a
run with cavitation) and c = C.

MIE_GRUNEISEN, JWL, STIFFENED_GAS and IDEAL_GAS are linear in e, p = p_cold(rho) +
k(rho) e, so ``energy_from_pressure`` inverts them exactly; TAIT ignores e (returns 0).
``density_from_pressure`` is analytic for TAIT, STIFFENED_GAS and IDEAL_GAS and uses a
bracketed Newton iteration for MIE_GRUNEISEN and JWL.  Both invert the unclipped law.
"""
import numpy as np
from numba import njit

NPARAM = 12
P_MIN_SLOT = NPARAM - 1
NO_CUTOFF = -1.0e300
SOUND_SPEED_FLOOR = 1.0  # m/s, lower bound of c for MIE_GRUNEISEN and JWL

TAIT = 0
STIFFENED_GAS = 1
IDEAL_GAS = 2
MIE_GRUNEISEN = 3
JWL = 4


@njit(cache=True)
def tait_pressure(params, rho):
    """Tait law p = B[(rho/rho0)^gamma - 1] + p_ref, B = rho0 c0^2/gamma (Monaghan 1994)."""
    rho0 = params[0]
    c0 = params[1]
    gamma = params[2]
    b = rho0 * c0 * c0 / gamma
    return b * ((rho / rho0) ** gamma - 1.0) + params[3]


@njit(cache=True)
def tait_sound_speed(params, rho):
    """c = c0 (rho/rho0)^((gamma-1)/2), the isentropic derivative of the Tait law."""
    return params[1] * (rho / params[0]) ** (0.5 * (params[2] - 1.0))


@njit(cache=True)
def mie_gruneisen_terms(params, rho):
    """Split of the Mie-Gruneisen law as p = p_cold(rho) + k(rho) e (LS-DYNA *EOS_GRUNEISEN).

    Returns (p_cold, dp_cold/drho, k, dk/drho) with k = max(gamma0 + a mu, 0) rho0,
    mu = rho/rho0 - 1,
    p_cold the Hugoniot term of the module docstring (compression branch for mu > 0,
    linear tension branch for mu <= 0).  Both branches give dp_cold/drho = C^2 at mu = 0.
    """
    rho0 = params[0]
    c_bulk = params[1]
    s1 = params[2]
    s2 = params[3]
    s3 = params[4]
    gamma0 = params[5]
    a = params[6]
    mu = rho / rho0 - 1.0
    k = (gamma0 + a * mu) * rho0
    dk_drho = a
    if k < 0.0:
        # deep tension: the Gruneisen factor floored at zero (module docstring)
        k = 0.0
        dk_drho = 0.0
    if mu > 0.0:
        k1 = 1.0 - 0.5 * gamma0
        numer = mu * (1.0 + k1 * mu - 0.5 * a * mu * mu)
        dnumer = 1.0 + 2.0 * k1 * mu - 1.5 * a * mu * mu
        mp1 = mu + 1.0
        denom = (1.0 - (s1 - 1.0) * mu - s2 * mu * mu / mp1
                 - s3 * mu * mu * mu / (mp1 * mp1))
        ddenom = (-(s1 - 1.0) - s2 * mu * (mu + 2.0) / (mp1 * mp1)
                  - s3 * mu * mu * (mu + 3.0) / (mp1 * mp1 * mp1))
        p_cold = rho0 * c_bulk * c_bulk * numer / (denom * denom)
        # d/drho = (1/rho0) d/dmu
        dp_cold = c_bulk * c_bulk * (dnumer * denom - 2.0 * numer * ddenom) / (denom * denom * denom)
    else:
        p_cold = rho0 * c_bulk * c_bulk * mu
        dp_cold = c_bulk * c_bulk
    return p_cold, dp_cold, k, dk_drho


@njit(cache=True)
def jwl_terms(params, rho):
    """Split of the JWL law as p = p_cold(rho) + k(rho) e (Lee, Hornig & Kury 1968).

    p_cold = A(1 - omega eta/R1) exp(-R1/eta) + B(1 - omega eta/R2) exp(-R2/eta), eta = rho/rho0,
    k = omega rho.  Returns (p_cold, dp_cold/drho, k, dk/drho).
    """
    rho0 = params[0]
    a_coef = params[1]
    b_coef = params[2]
    r1 = params[3]
    r2 = params[4]
    omega = params[5]
    eta = rho / rho0
    exp1 = np.exp(-r1 / eta)
    exp2 = np.exp(-r2 / eta)
    p_cold = (a_coef * (1.0 - omega * eta / r1) * exp1
              + b_coef * (1.0 - omega * eta / r2) * exp2)
    # d/d eta of X(1 - omega eta/R) exp(-R/eta) = X exp(-R/eta)[-omega/R + (1 - omega eta/R) R/eta^2]
    dp_deta = (a_coef * exp1 * (-omega / r1 + (1.0 - omega * eta / r1) * r1 / (eta * eta))
               + b_coef * exp2 * (-omega / r2 + (1.0 - omega * eta / r2) * r2 / (eta * eta)))
    return p_cold, dp_deta / rho0, omega * rho, omega


@njit(cache=True)
def linear_energy_terms(kind, params, rho):
    """(p_cold, dp_cold/drho, k, dk/drho) of an EOS linear in e, p = p_cold(rho) + k(rho) e.

    MIE_GRUNEISEN and JWL as above; STIFFENED_GAS p_cold = -gamma p_inf, k = (gamma - 1) rho;
    IDEAL_GAS p_cold = 0, k = (gamma - 1) rho.  TAIT (no e dependence) gives (p, dp/drho, 0, 0).
    """
    if kind == MIE_GRUNEISEN:
        return mie_gruneisen_terms(params, rho)
    if kind == JWL:
        return jwl_terms(params, rho)
    if kind == STIFFENED_GAS:
        return -params[0] * params[1], 0.0, (params[0] - 1.0) * rho, params[0] - 1.0
    if kind == IDEAL_GAS:
        return 0.0, 0.0, (params[0] - 1.0) * rho, params[0] - 1.0
    if kind == TAIT:
        c = tait_sound_speed(params, rho)
        return tait_pressure(params, rho), c * c, 0.0, 0.0
    return np.nan, np.nan, np.nan, np.nan


@njit(cache=True)
def unclipped_pressure(kind, params, rho, e):
    """Pressure [Pa] of the EOS law itself, before the cavitation cut-off."""
    if kind == TAIT:
        return tait_pressure(params, rho)
    if kind == STIFFENED_GAS:
        return (params[0] - 1.0) * rho * e - params[0] * params[1]
    if kind == IDEAL_GAS:
        return (params[0] - 1.0) * rho * e
    if kind == MIE_GRUNEISEN or kind == JWL:
        p_cold, _, k, _ = linear_energy_terms(kind, params, rho)
        return p_cold + k * e
    return np.nan


@njit(cache=True)
def pressure(kind, params, rho, e):
    """Pressure [Pa] of material (kind, params) at density rho and specific energy e,
    clipped from below at the cavitation cut-off params[P_MIN_SLOT]."""
    return max(unclipped_pressure(kind, params, rho, e), params[P_MIN_SLOT])


@njit(cache=True)
def sound_speed(kind, params, rho, e):
    """Sound speed [m/s] of material (kind, params) at density rho and specific energy e.

    c^2 = dp/drho|_e + (p/rho^2) dp/de|_rho with the unclipped p; floored for MG and JWL.
    """
    if kind == TAIT:
        return tait_sound_speed(params, rho)
    if kind == STIFFENED_GAS:
        # c^2 = gamma (p + p_inf) / rho with the unclipped pressure
        p = (params[0] - 1.0) * rho * e - params[0] * params[1]
        return np.sqrt(max(params[0] * (p + params[1]) / rho, 0.0))
    if kind == IDEAL_GAS:
        return np.sqrt(max(params[0] * (params[0] - 1.0) * e, 0.0))
    if kind == MIE_GRUNEISEN or kind == JWL:
        p_cold, dp_cold, k, dk = linear_energy_terms(kind, params, rho)
        p = p_cold + k * e
        c2 = dp_cold + dk * e + p * k / (rho * rho)
        return np.sqrt(max(c2, SOUND_SPEED_FLOOR * SOUND_SPEED_FLOOR))
    return np.nan


@njit(cache=True)
def pressure_and_sound_speed(kind, params, rho, e):
    """(pressure clipped at the cut-off [Pa], sound speed [m/s]) in one evaluation of the
    EOS terms; same values as ``pressure`` and ``sound_speed``."""
    if kind == MIE_GRUNEISEN or kind == JWL:
        p_cold, dp_cold, k, dk = linear_energy_terms(kind, params, rho)
        p = p_cold + k * e
        c2 = dp_cold + dk * e + p * k / (rho * rho)
        c = np.sqrt(max(c2, SOUND_SPEED_FLOOR * SOUND_SPEED_FLOOR))
        return max(p, params[P_MIN_SLOT]), c
    return pressure(kind, params, rho, e), sound_speed(kind, params, rho, e)


@njit(cache=True)
def energy_from_pressure(kind, params, rho, p):
    """Specific internal energy [J/kg] giving pressure p at density rho.

    Exact inversion e = (p - p_cold(rho)) / k(rho) of the laws linear in e; TAIT returns 0.
    """
    if kind == TAIT:
        return 0.0
    p_cold, _, k, _ = linear_energy_terms(kind, params, rho)
    return (p - p_cold) / k


@njit(cache=True)
def _reference_density(kind, params, p, e):
    """Starting density for the Newton iteration of ``density_from_pressure``."""
    if kind == MIE_GRUNEISEN or kind == JWL:
        return params[0]
    return 1.0


@njit(cache=True)
def density_from_pressure(kind, params, p, e):
    """Density [kg/m^3] at which material (kind, params) with specific energy e has pressure p.

    Analytic for TAIT rho = rho0 [(p - p_ref)/B + 1]^(1/gamma), STIFFENED_GAS
    rho = (p + gamma p_inf)/((gamma - 1) e) and IDEAL_GAS rho = p/((gamma - 1) e).
    MIE_GRUNEISEN and JWL: the root of p(rho, e) - p is bracketed by geometric expansion
    from rho0, then found by Newton steps that fall back to bisection when they leave the
    bracket (relative tolerance 1e-13).  Returns NaN when no bracket is found.
    """
    if kind == TAIT:
        rho0 = params[0]
        gamma = params[2]
        b = rho0 * params[1] * params[1] / gamma
        return rho0 * ((p - params[3]) / b + 1.0) ** (1.0 / gamma)
    if kind == STIFFENED_GAS:
        return (p + params[0] * params[1]) / ((params[0] - 1.0) * e)
    if kind == IDEAL_GAS:
        return p / ((params[0] - 1.0) * e)
    if kind != MIE_GRUNEISEN and kind != JWL:
        return np.nan
    rho_start = _reference_density(kind, params, p, e)
    lo = rho_start
    hi = rho_start
    residual_lo = unclipped_pressure(kind, params, lo, e) - p
    residual_hi = residual_lo
    for _ in range(200):
        if residual_lo <= 0.0:
            break
        lo *= 0.7
        residual_lo = unclipped_pressure(kind, params, lo, e) - p
    for _ in range(200):
        if residual_hi >= 0.0:
            break
        hi *= 1.3
        residual_hi = unclipped_pressure(kind, params, hi, e) - p
    if residual_lo > 0.0 or residual_hi < 0.0:
        return np.nan
    if residual_lo == 0.0:
        return lo
    if residual_hi == 0.0:
        return hi
    rho = 0.5 * (lo + hi)
    for _ in range(200):
        p_cold, dp_cold, k, dk = linear_energy_terms(kind, params, rho)
        residual = p_cold + k * e - p
        if residual > 0.0:
            hi = rho
        else:
            lo = rho
        slope = dp_cold + dk * e
        rho_new = rho - residual / slope if slope > 0.0 else 0.5 * (lo + hi)
        if not (lo < rho_new < hi):
            rho_new = 0.5 * (lo + hi)
        if abs(rho_new - rho) <= 1e-13 * rho or hi - lo <= 1e-14 * hi:
            return rho_new
        rho = rho_new
    return rho


def tait_params(rho0=1000.0, c0=1480.0, gamma=7.0, p_ref=0.0, p_min=NO_CUTOFF):
    """Parameter vector of a Tait material (see the module docstring for the layout)."""
    params = np.zeros(NPARAM)
    params[0:4] = (rho0, c0, gamma, p_ref)
    params[P_MIN_SLOT] = p_min
    return params


def stiffened_gas_params(gamma=4.4, p_inf=6.0e8, p_min=NO_CUTOFF):
    """Parameter vector of a stiffened gas (defaults: water of Saurel & Abgrall 1999)."""
    params = np.zeros(NPARAM)
    params[0:2] = (gamma, p_inf)
    params[P_MIN_SLOT] = p_min
    return params


def ideal_gas_params(gamma=1.4, p_min=NO_CUTOFF):
    """Parameter vector of an ideal gas."""
    params = np.zeros(NPARAM)
    params[0] = gamma
    params[P_MIN_SLOT] = p_min
    return params


def mie_gruneisen_params(rho0=1000.0, c_bulk=1480.0, s1=2.56, s2=-1.986, s3=0.2268,
                         gamma0=0.4934, a=1.3937, p_min=NO_CUTOFF):
    """Parameter vector of a Mie-Gruneisen (Us-up Hugoniot) material.

    Defaults: the common UNDEX water set of docs/theory.md (rho0 1000 kg/m^3, C 1480 m/s,
    S1 2.56, S2 -1.986, S3 0.2268, gamma0 0.4934, a 1.3937).
    """
    params = np.zeros(NPARAM)
    params[0:7] = (rho0, c_bulk, s1, s2, s3, gamma0, a)
    params[P_MIN_SLOT] = p_min
    return params


def jwl_params(rho0=1630.0, A=3.712e11, B=3.231e9, R1=4.15, R2=0.95, omega=0.30,
               e0=7.0e9 / 1630.0, p_min=NO_CUTOFF):
    """Parameter vector of a JWL detonation-products material.

    Defaults: TNT of Dobratz & Crawford 1985 (LLNL UCRL-52997) as in docs/theory.md;
    e0 = E0/rho0 with E0 = 7.0e9 J/m^3, i.e. 4.294e6 J/kg.
    """
    params = np.zeros(NPARAM)
    params[0:7] = (rho0, A, B, R1, R2, omega, e0)
    params[P_MIN_SLOT] = p_min
    return params
