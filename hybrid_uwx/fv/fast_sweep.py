"""Fused line sweeps of the structured FV scheme: reconstruction, Riemann flux, divergence and
stage update of one grid line in one pass, with no face or residual temporaries.

A sweep in direction d walks every line of cells along d (lines run in parallel: each line
writes only its own cells) with a rolling window of three cells in registers (five for
WENO5, ``_weno_faces``): the face values of a cell are computed once, the face flux once,
and the cell's update is written as soon as both of its faces are known.  Velocities are taken in the face frame
(normal, two tangential), and the flux of ``flux.py`` sees them with the normal n = (1, 0, 0).

Three time schemes use it (``solver.py``):

* unsplit SSP-RK2 and SSP-RK3: per stage one sweep per direction; the first writes the
  residual R, the last adds its part and writes the stage value a U0 + b (U + dt R)
  directly;
* dimensionally split MUSCL-Hancock (van Leer 1979; Toro 2009 section 14.4): per direction one
  sweep whose face values are advanced by half a step with the primitive quasi-linear form,
  W_t = -(A(W) dW/dx)/dx - geometric term, before the flux,
      rho_t = -(u s_rho + rho s_u)/dx - alpha rho u / r
      u_t   = -(u s_u + s_p / rho)/dx,       v_t = -u s_v/dx,  w_t = -u s_w/dx
      (rho e)_t = -(u s_e + (rho e + p) s_u)/dx - alpha (rho e + p) u / r
  with s_p = kappa s_e + chi s_rho, alpha = 1 (cylindrical, axisymmetric r) or 2 (spherical)
  on the radial axis, 0 otherwise; the well-balanced pressure source uses the pressure of the
  predicted cell-centre state.  A uniform state at rest has zero slopes and zero velocity, so
  the predictor changes nothing and the rest state stays exact.

Limiting is characteristic (Toro 2009 section 14.4, as ``kernels._char_slopes``) or
componentwise on W; a face whose reconstructed (or predicted) state is not admissible falls
back to the cell-centre values of W (first order), as in ``kernels.face_fluxes``.
"""
import numpy as np
from numba import njit, prange

from .eos_bridge import pressure_derivatives, pressure_sound_speed
from .flux import euler_flux
from .kernels import FIRST_ORDER, WENO5, cell_index, face_state, limited_slope, primitive_state


@njit(cache=True, inline="always")
def _load(W, d, o1, o2, ndim, i, j, k):
    """(rho, u_normal, u_t1, u_t2, rho e) of a cell in the frame of direction d."""
    t1 = W[1 + o1, i, j, k] if o1 < ndim else 0.0
    t2 = W[1 + o2, i, j, k] if o2 < ndim else 0.0
    return W[0, i, j, k], W[1 + d, i, j, k], t1, t2, W[ndim + 1, i, j, k]


@njit(cache=True, inline="always", error_model="numpy")
def _slopes(m, x, q, c, kap, chi, limiter, characteristic):
    """Limited slopes (per cell, not per metre) of (rho, u_n, u_t1, u_t2, rho e) of cell x;
    characteristic amplitudes of the normal Euler system or componentwise."""
    s_v = limited_slope(x[2] - m[2], q[2] - x[2], limiter)
    s_w = limited_slope(x[3] - m[3], q[3] - x[3], limiter)
    if not characteristic:
        return (limited_slope(x[0] - m[0], q[0] - x[0], limiter),
                limited_slope(x[1] - m[1], q[1] - x[1], limiter), s_v, s_w,
                limited_slope(x[4] - m[4], q[4] - x[4], limiter))
    dr_m = x[0] - m[0]
    dr_p = q[0] - x[0]
    de_m = x[4] - m[4]
    de_p = q[4] - x[4]
    du_m = x[1] - m[1]
    du_p = q[1] - x[1]
    dp_m = kap * de_m + chi * dr_m
    dp_p = kap * de_p + chi * dr_p
    c2 = c * c
    half_inv_c2 = 0.5 / c2
    z = x[0] * c
    a1 = limited_slope((dp_m - z * du_m) * half_inv_c2, (dp_p - z * du_p) * half_inv_c2,
                       limiter)
    a2 = limited_slope(dr_m - dp_m / c2, dr_p - dp_p / c2, limiter)
    a3 = limited_slope((dp_m + z * du_m) * half_inv_c2, (dp_p + z * du_p) * half_inv_c2,
                       limiter)
    s_rho = a1 + a2 + a3
    s_un = (a3 - a1) * c / x[0]
    if kap > 0.0:
        s_e = (c2 * (a1 + a3) - chi * s_rho) / kap
    else:
        s_e = limited_slope(de_m, de_p, limiter)
    return s_rho, s_un, s_v, s_w, s_e


@njit(cache=True, error_model="numpy")
def _weno_z(v0, v1, v2, v3, v4):
    """WENO5-Z value at the face i + 1/2 from the cell values v_{i-2} .. v_{i+2} (Jiang & Shu
    1996, with the weights of Borges, Carmona, Costa & Don 2008): the three third-order
    candidates, their smoothness indicators beta_k, tau = |beta_0 - beta_2| and weights
    d_k (1 + tau / (beta_k + eps)) with d = (1/10, 6/10, 3/10), normalised.  eps scales
    with the square of the stencil's values (beta's units), 1e-10 of it: a smooth stencil
    keeps the linear weights, a flat one beside a jump takes all the weight without the
    ratio overflowing."""
    q0 = (2.0 * v0 - 7.0 * v1 + 11.0 * v2) / 6.0
    q1 = (-v1 + 5.0 * v2 + 2.0 * v3) / 6.0
    q2 = (2.0 * v2 + 5.0 * v3 - v4) / 6.0
    b0 = 13.0 / 12.0 * (v0 - 2.0 * v1 + v2) ** 2 + 0.25 * (v0 - 4.0 * v1 + 3.0 * v2) ** 2
    b1 = 13.0 / 12.0 * (v1 - 2.0 * v2 + v3) ** 2 + 0.25 * (v1 - v3) ** 2
    b2 = 13.0 / 12.0 * (v2 - 2.0 * v3 + v4) ** 2 + 0.25 * (3.0 * v2 - 4.0 * v3 + v4) ** 2
    tau = abs(b0 - b2)
    eps = 1e-10 * (v0 * v0 + v1 * v1 + v2 * v2 + v3 * v3 + v4 * v4) + 1e-300
    a0 = 0.1 * (1.0 + tau / (b0 + eps))
    a1 = 0.6 * (1.0 + tau / (b1 + eps))
    a2 = 0.3 * (1.0 + tau / (b2 + eps))
    return (a0 * q0 + a1 * q1 + a2 * q2) / (a0 + a1 + a2)


@njit(cache=True, error_model="numpy")
def _weno_pair(v0, v1, v3, v4):
    """WENO5-Z values at the low and high faces of a cell whose own value is 0 (the
    reconstruction runs on differences from the cell's state, so a uniform state gives
    faces equal to the cell exactly)."""
    return _weno_z(v4, v3, 0.0, v1, v0), _weno_z(v0, v1, 0.0, v3, v4)


@njit(cache=True, error_model="numpy")
def _linear_differences(y, x):
    """Conservative differences U(y) - U(x) of two cells (rho, u_n, u_t1, u_t2, rho e),
    mapped to primitive differences by the Jacobian dW/dU frozen at x (linear in the cell
    averages, so the reconstruction keeps its order):
        d rho,  d u = (d(rho u) - u d rho)/rho,  d(rho e) = dE - u . d(rho u) + |u|^2/2 d rho."""
    dr = y[0] - x[0]
    dm1 = y[0] * y[1] - x[0] * x[1]
    dm2 = y[0] * y[2] - x[0] * x[2]
    dm3 = y[0] * y[3] - x[0] * x[3]
    ke_y = 0.5 * y[0] * (y[1] * y[1] + y[2] * y[2] + y[3] * y[3])
    ke_x = 0.5 * x[0] * (x[1] * x[1] + x[2] * x[2] + x[3] * x[3])
    d_energy = (y[4] + ke_y) - (x[4] + ke_x)
    inv_r = 1.0 / x[0]
    q2 = x[1] * x[1] + x[2] * x[2] + x[3] * x[3]
    return (dr, (dm1 - x[1] * dr) * inv_r, (dm2 - x[2] * dr) * inv_r,
            (dm3 - x[3] * dr) * inv_r,
            d_energy - x[1] * dm1 - x[2] * dm2 - x[3] * dm3 + 0.5 * q2 * dr)


@njit(cache=True, error_model="numpy")
def _face_from_differences(x, d):
    """The face state (rho, u_n, u_t1, u_t2, rho e) whose conservative variables are
    U(x) + dU/dW(x) d: the inverse of ``_linear_differences``' map, then the exact
    primitives of that conservative state."""
    rho = x[0] + d[0]
    m1 = x[0] * x[1] + x[0] * d[1] + x[1] * d[0]
    m2 = x[0] * x[2] + x[0] * d[2] + x[2] * d[0]
    m3 = x[0] * x[3] + x[0] * d[3] + x[3] * d[0]
    q2 = x[1] * x[1] + x[2] * x[2] + x[3] * x[3]
    dm1 = m1 - x[0] * x[1]
    dm2 = m2 - x[0] * x[2]
    dm3 = m3 - x[0] * x[3]
    energy = (x[4] + 0.5 * x[0] * q2 + d[4] + x[1] * dm1 + x[2] * dm2 + x[3] * dm3
              - 0.5 * q2 * d[0])
    u1, u2, u3, rhoe = primitive_state(rho, m1, m2, m3, energy)
    return rho, u1, u2, u3, rhoe


@njit(cache=True, error_model="numpy")
def _amplitudes(d, kap, chi, c2, z):
    """Characteristic amplitudes (left acoustic, entropy, right acoustic) of the primitive
    differences d with the eigenvectors frozen at the cell: ((dp - z du), 2 c^2 (dr -
    dp/c^2), (dp + z du)) / (2 c^2), dp = kappa d(rho e) + chi d rho."""
    dp = kap * d[4] + chi * d[0]
    half_inv_c2 = 0.5 / c2
    return (dp - z * d[1]) * half_inv_c2, d[0] - dp / c2, (dp + z * d[1]) * half_inv_c2


@njit(cache=True, error_model="numpy")
def _weno_faces(a, m, x, q, b, c, kap, chi, characteristic):
    """Low- and high-face states of cell x by WENO5-Z on the five cells a m x q b.

    The reconstruction runs on the conservative differences from x (cell averages, so the
    order is that of the reconstruction, not capped at two as it is for primitives of the
    averages), taken to primitive differences by the Jacobian frozen at x and, when
    ``characteristic``, to the amplitudes of the normal Euler system frozen at x (as
    ``_slopes``); the face values go back by the inverse maps.  A uniform state has all
    differences zero and faces equal to the cell."""
    da = _linear_differences(a, x)
    dm = _linear_differences(m, x)
    dq = _linear_differences(q, x)
    db = _linear_differences(b, x)
    lo_v, hi_v = _weno_pair(da[2], dm[2], dq[2], db[2])
    lo_w, hi_w = _weno_pair(da[3], dm[3], dq[3], db[3])
    if not characteristic or kap <= 0.0:
        lo_r, hi_r = _weno_pair(da[0], dm[0], dq[0], db[0])
        lo_u, hi_u = _weno_pair(da[1], dm[1], dq[1], db[1])
        lo_e, hi_e = _weno_pair(da[4], dm[4], dq[4], db[4])
        return (_face_from_differences(x, (lo_r, lo_u, lo_v, lo_w, lo_e)),
                _face_from_differences(x, (hi_r, hi_u, hi_v, hi_w, hi_e)))
    c2 = c * c
    z = x[0] * c
    a1, a2, a3 = _amplitudes(da, kap, chi, c2, z)
    m1, m2, m3 = _amplitudes(dm, kap, chi, c2, z)
    q1, q2, q3 = _amplitudes(dq, kap, chi, c2, z)
    b1, b2, b3 = _amplitudes(db, kap, chi, c2, z)
    lo1, hi1 = _weno_pair(a1, m1, q1, b1)
    lo2, hi2 = _weno_pair(a2, m2, q2, b2)
    lo3, hi3 = _weno_pair(a3, m3, q3, b3)
    lo_r = lo1 + lo2 + lo3
    hi_r = hi1 + hi2 + hi3
    low = (lo_r, (lo3 - lo1) * c / x[0], lo_v, lo_w, (c2 * (lo1 + lo3) - chi * lo_r) / kap)
    high = (hi_r, (hi3 - hi1) * c / x[0], hi_v, hi_w, (c2 * (hi1 + hi3) - chi * hi_r) / kap)
    return _face_from_differences(x, low), _face_from_differences(x, high)


@njit(cache=True, inline="always", error_model="numpy")
def _cell_faces(a, m, x, q, b, kind, params, limiter, characteristic, half_nu, geo):
    """Low- and high-face values of cell x (neighbours m, q; a and b one further, read by
    WENO5 only) and the pressure for its source term.

    half_nu = dt / (2 dx) switches the Hancock predictor on (0: none; never with WENO5);
    geo = dt alpha/(2 r) is its geometric part.  Returns (low face, high face, cell
    pressure) with faces as (rho, u_n, u_t1, u_t2, rho e)."""
    p, c = pressure_sound_speed(kind, params, x[0], x[4])
    if limiter == FIRST_ORDER and half_nu == 0.0:
        return x, x, p
    kap, chi = 0.0, 0.0
    if characteristic or half_nu != 0.0:
        kap, chi = pressure_derivatives(kind, params, x[0], x[4], p)
    if limiter == WENO5:
        low, high = _weno_faces(a, m, x, q, b, c, kap, chi, characteristic)
        return low, high, p
    s = _slopes(m, x, q, c, kap, chi, limiter, characteristic)
    r0, u0, v0, w0, e0 = x
    if half_nu != 0.0:
        s_p = kap * s[4] + chi * s[0]
        dr = -half_nu * (u0 * s[0] + r0 * s[1]) - geo * r0 * u0
        du = -half_nu * (u0 * s[1] + s_p / r0)
        dv = -half_nu * u0 * s[2]
        dw = -half_nu * u0 * s[3]
        de = -half_nu * (u0 * s[4] + (e0 + p) * s[1]) - geo * (e0 + p) * u0
        r0 += dr
        u0 += du
        v0 += dv
        w0 += dw
        e0 += de
        if r0 > 0.0:
            p_half, _ = pressure_sound_speed(kind, params, r0, e0)
            if np.isfinite(p_half):
                p = p_half
    low = (r0 - 0.5 * s[0], u0 - 0.5 * s[1], v0 - 0.5 * s[2], w0 - 0.5 * s[3],
           e0 - 0.5 * s[4])
    high = (r0 + 0.5 * s[0], u0 + 0.5 * s[1], v0 + 0.5 * s[2], w0 + 0.5 * s[3],
            e0 + 0.5 * s[4])
    return low, high, p


@njit(cache=True, inline="always", error_model="numpy")
def _face_flux(flux_kind, kind, params, wl, wr, cell_l, cell_r):
    """Riemann flux between face values wl | wr, first order from the cell values if either
    face value is not admissible."""
    pl, cl, el = face_state(kind, params, wl[0], wl[1], wl[2], wl[3], wl[4])
    pr, cr, er = face_state(kind, params, wr[0], wr[1], wr[2], wr[3], wr[4])
    if cl < 0.0 or cr < 0.0:
        wl = cell_l
        wr = cell_r
        pl, cl, el = face_state(kind, params, wl[0], wl[1], wl[2], wl[3], wl[4])
        pr, cr, er = face_state(kind, params, wr[0], wr[1], wr[2], wr[3], wr[4])
    # face-frame velocities: the normal is the first axis
    return euler_flux(flux_kind, wl[0], wl[1], wl[2], wl[3], pl, cl, el,
                      wr[0], wr[1], wr[2], wr[3], pr, cr, er, 1.0, 0.0, 0.0)


@njit(cache=True, inline="always")
def _commit(U, U0, R, out, v, i, j, k, r, a, b, dt, first, last):
    """Add the direction's part r to the residual, or on the last direction write the stage
    value a U0 + b (U + dt R) with a = 1 - b (a = 0: U + dt R), as U0 + b (U + dt R - U0):
    a state at rest (U = U0, R = 0) then stays bit for bit at rest for any weights."""
    total = r if first else R[v, i, j, k] + r
    if last:
        new = U[v, i, j, k] + dt * total
        if a != 0.0:
            base = U0[v, i, j, k]
            new = base + b * (new - base)
        out[v, i, j, k] = new
    else:
        R[v, i, j, k] = total


@njit(parallel=True, cache=True, error_model="numpy")
def sweep(W, U, U0, R, out, a, b, dt, d, ndim, lo, hi, limiter, flux_kind, characteristic,
          kind, params, vol, area, width, radius, alpha, hancock, first, last, edge_flux):
    """One fused sweep in direction d over every line of interior cells.

    W: primitive state with ghosts filled along d; U, U0: stage input and Shu-Osher base;
    R: residual accumulator (written when not ``last``); out: stage output (may alias U or
    U0: each cell is read and written only by its own line).  ``hancock`` adds the half-step
    predictor (module docstring); radius = cell-centre coordinates of axis 0 (ghosts
    included) and alpha its geometric factor (0 planar).  edge_flux (n_lines, 2, 5) takes
    each line's area-weighted flux (mass, normal and tangential momentum in the face frame,
    energy) through its first and last face, the domain's outer faces along d [per s]."""
    o1 = 1 if d == 0 else 0
    o2 = 2 if d != 2 else 1
    n2 = hi[o2] - lo[o2]
    n_lines = (hi[o1] - lo[o1]) * n2
    mom_t1 = 1 + o1
    mom_t2 = 1 + o2
    ie = ndim + 1
    for line in prange(n_lines):
        p1 = lo[o1] + line // n2
        p2 = lo[o2] + line % n2
        vol_t = vol[o1, p1] * vol[o2, p2]
        area_t = area[3 * d + o1, p1] * area[3 * d + o2, p2]
        s = lo[d] - 1
        wide = limiter == WENO5
        i, j, k = cell_index(d, s - 1, p1, p2)
        m = _load(W, d, o1, o2, ndim, i, j, k)
        i, j, k = cell_index(d, s, p1, p2)
        x = _load(W, d, o1, o2, ndim, i, j, k)
        i, j, k = cell_index(d, s + 1, p1, p2)
        q = _load(W, d, o1, o2, ndim, i, j, k)
        # the outer pair of the WENO5 window (MUSCL does not read it)
        y_a = m
        y_b = q
        if wide:
            i, j, k = cell_index(d, s - 2, p1, p2)
            y_a = _load(W, d, o1, o2, ndim, i, j, k)
            i, j, k = cell_index(d, s + 2, p1, p2)
            y_b = _load(W, d, o1, o2, ndim, i, j, k)
        half_nu = 0.5 * dt / width[d, s] if hancock else 0.0
        geo = 0.5 * dt * alpha / radius[s] if hancock and d == 0 and alpha != 0.0 else 0.0
        _, high_prev, p_prev = _cell_faces(y_a, m, x, q, y_b, kind, params, limiter,
                                           characteristic, half_nu, geo)
        cell_prev = x
        f_lo = (0.0, 0.0, 0.0, 0.0, 0.0)
        a_lo = 0.0
        for f in range(lo[d], hi[d] + 1):
            y_a = m
            m = x
            x = q
            if wide:
                q = y_b
                i, j, k = cell_index(d, f + 2, p1, p2)
                y_b = _load(W, d, o1, o2, ndim, i, j, k)
            else:
                i, j, k = cell_index(d, f + 1, p1, p2)
                q = _load(W, d, o1, o2, ndim, i, j, k)
                y_b = q
            half_nu = 0.5 * dt / width[d, f] if hancock else 0.0
            geo = (0.5 * dt * alpha / radius[f] if hancock and d == 0 and alpha != 0.0
                   else 0.0)
            low, high, p_cur = _cell_faces(y_a, m, x, q, y_b, kind, params, limiter,
                                           characteristic, half_nu, geo)
            flux = _face_flux(flux_kind, kind, params, high_prev, low, cell_prev, x)
            a_hi = area[3 * d + d, f] * area_t
            if f == lo[d] or f == hi[d]:
                side = 0 if f == lo[d] else 1
                for v in range(5):
                    edge_flux[line, side, v] = a_hi * flux[v]
            if f > lo[d]:
                # cell f - 1 now has both faces: well-balanced divergence (kernels.py)
                c = f - 1
                i, j, k = cell_index(d, c, p1, p2)
                inv_v = 1.0 / (vol[d, c] * vol_t)
                _commit(U, U0, R, out, 0, i, j, k, -(a_hi * flux[0] - a_lo * f_lo[0]) * inv_v,
                        a, b, dt, first, last)
                r = -(a_hi * (flux[1] - p_prev) - a_lo * (f_lo[1] - p_prev)) * inv_v
                _commit(U, U0, R, out, 1 + d, i, j, k, r, a, b, dt, first, last)
                if o1 < ndim:
                    _commit(U, U0, R, out, mom_t1, i, j, k,
                            -(a_hi * flux[2] - a_lo * f_lo[2]) * inv_v, a, b, dt, first, last)
                if o2 < ndim:
                    _commit(U, U0, R, out, mom_t2, i, j, k,
                            -(a_hi * flux[3] - a_lo * f_lo[3]) * inv_v, a, b, dt, first, last)
                _commit(U, U0, R, out, ie, i, j, k, -(a_hi * flux[4] - a_lo * f_lo[4]) * inv_v,
                        a, b, dt, first, last)
            f_lo = flux
            a_lo = a_hi
            high_prev = high
            p_prev = p_cur
            cell_prev = x


@njit(parallel=True, cache=True, error_model="numpy")
def primitives_rate(U, W, ndim, lo, hi, kind, params, inv_width, split, want_rate):
    """W = (rho, u, rho e) from U on interior cells; returns the CFL rate [1/s] when
    ``want_rate``: max over cells of sum_d (|u_d| + c) inv_width_d (unsplit) or of
    max_d (|u_d| + c) inv_width_d (``split``), else 0.  inv_width is 1/dx per axis, times
    any geometric factor the caller adds (``solver.FVSolver._rate_factors``)."""
    n0 = hi[0] - lo[0]
    rates = np.zeros(n0)
    ie = ndim + 1
    for ii in prange(n0):
        i = lo[0] + ii
        best = 0.0
        inv_w0 = inv_width[0, i]
        for j in range(lo[1], hi[1]):
            inv_w1 = inv_width[1, j] if ndim > 1 else 0.0
            for k in range(lo[2], hi[2]):
                rho = U[0, i, j, k]
                ux, uy, uz, rhoe = primitive_state(rho, U[1, i, j, k],
                                                   U[2, i, j, k] if ndim > 1 else 0.0,
                                                   U[3, i, j, k] if ndim > 2 else 0.0,
                                                   U[ie, i, j, k])
                W[0, i, j, k] = rho
                W[1, i, j, k] = ux
                if ndim > 1:
                    W[2, i, j, k] = uy
                if ndim > 2:
                    W[3, i, j, k] = uz
                W[ie, i, j, k] = rhoe
                if want_rate:
                    _, c = pressure_sound_speed(kind, params, rho, rhoe)
                    sx = (abs(ux) + c) * inv_w0
                    sy = (abs(uy) + c) * inv_w1
                    sz = (abs(uz) + c) * inv_width[2, k] if ndim > 2 else 0.0
                    rate = sx + sy + sz
                    if split:  # the largest, NaN kept
                        rate = sx
                        if not (sy <= rate):
                            rate = sy
                        if not (sz <= rate):
                            rate = sz
                    if not (rate <= best):  # NaN propagates
                        best = rate
        rates[ii] = best
    return rates.max()
