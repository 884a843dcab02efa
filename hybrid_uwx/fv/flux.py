"""Approximate Riemann fluxes for the Euler equations with a general convex EOS.

Both fluxes take the two reconstructed face states as (density, velocity vector, pressure,
sound speed, total energy per volume) and a unit normal n; the velocity is used in vector form
(normal part u.n, the rest tangential).  They return the flux through the face in direction n
as (mass, momentum x, y, z, energy).  One function serves every caller: the face-based
unstructured loop passes Cartesian velocities and the face normal, the structured sweeps pass
the velocity in the face frame (normal, tangential 1, tangential 2) with n = (1, 0, 0), and
get the flux in that frame.  The EOS enters only through p and c, which the caller obtains
from ``hybrid_uwx.eos``.
"""
from numba import njit


@njit(cache=True, inline="always", error_model="numpy")
def rusanov_flux(rl, uxl, uyl, uzl, pl, cl, el, rr, uxr, uyr, uzr, pr, cr, er, nx, ny, nz):
    """Local Lax-Friedrichs flux F = (F_L + F_R)/2 - s/2 (U_R - U_L), s = max(|u_n| + c)
    (Rusanov 1961; Toro 2009 eq. 10.56)."""
    unl = uxl * nx + uyl * ny + uzl * nz
    unr = uxr * nx + uyr * ny + uzr * nz
    s = max(abs(unl) + cl, abs(unr) + cr)
    ml = rl * unl
    mr = rr * unr
    f0 = 0.5 * (ml + mr) - 0.5 * s * (rr - rl)
    f1 = 0.5 * (ml * uxl + pl * nx + mr * uxr + pr * nx) - 0.5 * s * (rr * uxr - rl * uxl)
    f2 = 0.5 * (ml * uyl + pl * ny + mr * uyr + pr * ny) - 0.5 * s * (rr * uyr - rl * uyl)
    f3 = 0.5 * (ml * uzl + pl * nz + mr * uzr + pr * nz) - 0.5 * s * (rr * uzr - rl * uzl)
    f4 = 0.5 * ((el + pl) * unl + (er + pr) * unr) - 0.5 * s * (er - el)
    return f0, f1, f2, f3, f4


@njit(cache=True, inline="always", error_model="numpy")
def hllc_flux(rl, uxl, uyl, uzl, pl, cl, el, rr, uxr, uyr, uzr, pr, cr, er, nx, ny, nz):
    """HLLC flux (Toro, Spruce & Speares 1994; Toro 2009 section 10.4, eqs. 10.37-10.39, 10.71).

    Wave speeds S_L = min(u_L - c_L, u_R - c_R), S_R = max(u_L + c_L, u_R + c_R) (Davis 1988,
    Toro eq. 10.48) need no Roe average, so any EOS works.  Contact speed
    S* = [p_R - p_L + rho_L u_L (S_L - u_L) - rho_R u_R (S_R - u_R)] / [rho_L (S_L - u_L) - rho_R (S_R - u_R)].
    Star state U*_K = chi [rho, rho (u_t + S* n), E + (S* - u_K)(rho S* + p/(S_K - u_K))] with
    chi = (S_K - u_K)/(S_K - S*); written this way a uniform state at rest gives chi = 1 and the
    flux (0, p n, 0) bit for bit, which the well-balanced geometric source relies on.
    Falls back to Rusanov where the star densities would not be positive and finite.
    """
    unl = uxl * nx + uyl * ny + uzl * nz
    unr = uxr * nx + uyr * ny + uzr * nz
    sl = min(unl - cl, unr - cr)
    sr = max(unl + cl, unr + cr)
    dl = rl * (sl - unl)
    dr = rr * (sr - unr)
    s_star = (pr - pl + unl * dl - unr * dr) / (dl - dr)
    if not (sl < s_star < sr):  # also catches NaN
        return rusanov_flux(rl, uxl, uyl, uzl, pl, cl, el, rr, uxr, uyr, uzr, pr, cr, er,
                            nx, ny, nz)
    if sl >= 0.0:
        ml = rl * unl
        return (ml, ml * uxl + pl * nx, ml * uyl + pl * ny, ml * uzl + pl * nz,
                (el + pl) * unl)
    if sr <= 0.0:
        mr = rr * unr
        return (mr, mr * uxr + pr * nx, mr * uyr + pr * ny, mr * uzr + pr * nz,
                (er + pr) * unr)
    if s_star >= 0.0:
        r, ux, uy, uz, p, e, un, s = rl, uxl, uyl, uzl, pl, el, unl, sl
    else:
        r, ux, uy, uz, p, e, un, s = rr, uxr, uyr, uzr, pr, er, unr, sr
    chi = (s - un) / (s - s_star)
    rs = chi * r
    if not (rs > 0.0):
        return rusanov_flux(rl, uxl, uyl, uzl, pl, cl, el, rr, uxr, uyr, uzr, pr, cr, er,
                            nx, ny, nz)
    dv = s_star - un  # change of the normal velocity across the S_K wave
    m = r * un
    f0 = m + s * (rs - r)
    f1 = m * ux + p * nx + s * (rs * (ux + dv * nx) - r * ux)
    f2 = m * uy + p * ny + s * (rs * (uy + dv * ny) - r * uy)
    f3 = m * uz + p * nz + s * (rs * (uz + dv * nz) - r * uz)
    es = chi * (e + dv * (r * s_star + p / (s - un)))
    f4 = (e + p) * un + s * (es - e)
    return f0, f1, f2, f3, f4


@njit(cache=True, inline="always", error_model="numpy")
def euler_flux(flux_kind, rl, uxl, uyl, uzl, pl, cl, el, rr, uxr, uyr, uzr, pr, cr, er,
               nx, ny, nz):
    """Dispatch: flux_kind 0 = HLLC, 1 = Rusanov."""
    if flux_kind == 0:
        return hllc_flux(rl, uxl, uyl, uzl, pl, cl, el, rr, uxr, uyr, uzr, pr, cr, er,
                         nx, ny, nz)
    return rusanov_flux(rl, uxl, uyl, uzl, pl, cl, el, rr, uxr, uyr, uzr, pr, cr, er,
                        nx, ny, nz)


FLUXES = {"hllc": 0, "rusanov": 1}
