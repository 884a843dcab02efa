"""Material presets: each returns ``(kind, params)`` for the kernels of ``eos.core``.

Each preset names its source (docs/theory.md collects them).  The ambient state convention of hybrid_uwx is an *absolute* pressure
``AMBIENT_PRESSURE`` = 1e5 Pa at the reference density, as UNDEX codes usually take it:
for Mie-Gruneisen water the state is (rho0, e0) with e0 = p0 / (gamma0 rho0) = 202.7 J/kg.
"""
import numpy as np

from .core import (TAIT, STIFFENED_GAS, IDEAL_GAS, MIE_GRUNEISEN, JWL, NO_CUTOFF,
                   tait_params, stiffened_gas_params, ideal_gas_params,
                   mie_gruneisen_params, jwl_params, energy_from_pressure,
                   density_from_pressure)

AMBIENT_PRESSURE = 1.0e5  # Pa, absolute (atmospheric, depth ~ 0)


def water_tait(p_min=NO_CUTOFF):
    """Physical Tait water p = B[(rho/rho0)^N - 1] + A with B = 3.31e8 Pa, N = 7.15,
    A = 1e5 Pa, rho0 = 1000 kg/m^3 (FV/GFM UNDEX papers, e.g. Liu, Khoo & Yeo 2003;
    docs/theory.md).  Our layout stores c0 = sqrt(B N / rho0) = 1538 m/s."""
    rho0, b, n = 1000.0, 3.31e8, 7.15
    return TAIT, tait_params(rho0=rho0, c0=np.sqrt(b * n / rho0), gamma=n,
                             p_ref=AMBIENT_PRESSURE, p_min=p_min)


def water_mie_gruneisen(p_min=NO_CUTOFF):
    """Mie-Gruneisen water, the common UNDEX set (LS-DYNA *EOS_GRUNEISEN users, HEU papers;
    docs/theory.md): rho0 1000, C 1480, S1 2.56, S2 -1.986, S3 0.2268, gamma0 0.4934,
    a 1.3937.  Use ``ambient_state`` for the energy giving 1e5 Pa."""
    return MIE_GRUNEISEN, mie_gruneisen_params(rho0=1000.0, c_bulk=1480.0, s1=2.56,
                                               s2=-1.986, s3=0.2268, gamma0=0.4934,
                                               a=1.3937, p_min=p_min)


def tnt_jwl(p_min=NO_CUTOFF):
    """JWL TNT products (Dobratz & Crawford 1985, LLNL UCRL-52997; docs/theory.md):
    rho0 1630, A 3.712e11 Pa, B 3.231e9 Pa, R1 4.15, R2 0.95, omega 0.30,
    E0 = 7.0e9 J/m^3, i.e. e0 = E0/rho0 = 4.294e6 J/kg (slot 6).  D = 6930 m/s,
    P_CJ = 21 GPa.  Constant-volume burn state p(rho0, e0) = 8.38 GPa."""
    return JWL, jwl_params(rho0=1630.0, A=3.712e11, B=3.231e9, R1=4.15, R2=0.95,
                           omega=0.30, e0=7.0e9 / 1630.0, p_min=p_min)


def tnt_detonation_state(params):
    """(rho, e) of an instantaneous constant-volume detonation of a JWL explosive:
    the products at the unreacted density rho0 (slot 0) with e0 (slot 6)."""
    return float(params[0]), float(params[6])


def water_stiffened_gas(p_min=NO_CUTOFF):
    """Stiffened-gas water, gamma 4.4, p_inf 6e8 Pa (Saurel & Abgrall 1999, JCP 150:425)."""
    return STIFFENED_GAS, stiffened_gas_params(gamma=4.4, p_inf=6.0e8, p_min=p_min)


def air(gamma=1.4, p_min=NO_CUTOFF):
    """Air as an ideal gas with gamma = 1.4 (at 1e5 Pa and 1.2 kg/m^3, e = 2.08e5 J/kg)."""
    return IDEAL_GAS, ideal_gas_params(gamma=gamma, p_min=p_min)


def ambient_state(kind, params, p_ambient=AMBIENT_PRESSURE, rho=None):
    """(rho, e) of a material at the ambient absolute pressure ``p_ambient`` [Pa].

    TAIT: rho from the analytic inverse, e = 0 (the law ignores e).
    MIE_GRUNEISEN: rho = rho0 (slot 0) unless given, e = p_ambient/(gamma0 rho0) at rho0.
    Others (stiffened gas, ideal gas, JWL) need ``rho``; e from the exact inverse.
    """
    if kind == TAIT:
        return float(density_from_pressure(kind, params, p_ambient, 0.0)), 0.0
    if rho is None:
        if kind != MIE_GRUNEISEN:
            raise ValueError("ambient_state needs rho for this kind of material")
        rho = float(params[0])
    return float(rho), float(energy_from_pressure(kind, params, rho, p_ambient))
