"""Unfused loops of the structured FV scheme, the reference the fused sweeps of
``hybrid_uwx.fv.fast_sweep`` are checked against (tests/test_fv_fast.py).

One SSP-RK2 step in separate passes over the grid: primitives, per direction all face fluxes
into an array F, then the divergence with the well-balanced geometric source into R, then the
stage update.  The scheme is the one of the fused sweeps, only the loop order differs:

* arrays are structure-of-arrays (nvar, N0, N1, N2), ghosts included: U = (rho, rho u_0 ..
  rho u_{ndim-1}, E), W = (rho, u_0 .. u_{ndim-1}, rho e), P the cell pressure;
* MUSCL (van Leer 1979) on W with a TVD limiter, characteristic (Toro 2009 section 14.4) or
  componentwise; a face whose reconstructed state is not admissible is first order;
* momentum balance V dm/dt = -(A+ (F+ - p_i) - A- (F- - p_i)), which keeps a uniform state at
  rest bit for bit in every geometry.

The EOS derivatives of the characteristic limiter are one-sided differences of the EOS here,
exact ones in the sweeps, so the two agree to ~1e-7 relative there and to round-off otherwise.
Kernels are serial and not cached: numba keys a cache on its own file, and a stale test kernel
would hide a change in the package kernels it inlines.
"""
import numpy as np
from numba import njit

from hybrid_uwx.fv.eos_bridge import pressure, sound_speed
from hybrid_uwx.fv.flux import euler_flux
from hybrid_uwx.fv.kernels import FIRST_ORDER, face_state, limited_slope, primitive_state


@njit(inline="always", error_model="numpy")
def _face_pair(wm2, wm1, w0, wp1, limiter):
    """Left and right values at the face between cells (m1, 0)."""
    left = wm1 + 0.5 * limited_slope(wm1 - wm2, w0 - wm1, limiter)
    right = w0 - 0.5 * limited_slope(w0 - wm1, wp1 - w0, limiter)
    return left, right


@njit(inline="always", error_model="numpy")
def _pressure_derivatives(kind, params, rho, rhoe, p):
    """kappa = dp/d(rho e) at fixed rho and chi = dp/drho at fixed rho e, by one-sided
    differences of the EOS dispatch (exact for EOS affine in rho e up to round-off)."""
    h = 1e-7 * max(abs(rhoe), 1e-3 * abs(p), 1e-300)
    kappa = (pressure(kind, params, rho, (rhoe + h) / rho) - p) / h
    dr = 1e-7 * rho
    chi = (pressure(kind, params, rho + dr, rhoe / (rho + dr)) - p) / dr
    return kappa, chi


@njit(error_model="numpy")
def primitives(U, W, P, ndim, lo, hi, kind, params):
    """W and P from U on interior cells: u = m/rho, rho e = E - rho |u|^2/2, p = EOS."""
    for i in range(lo[0], hi[0]):
        for j in range(lo[1], hi[1]):
            for k in range(lo[2], hi[2]):
                rho = U[0, i, j, k]
                u = primitive_state(rho, U[1, i, j, k], U[2, i, j, k] if ndim > 1 else 0.0,
                                    U[3, i, j, k] if ndim > 2 else 0.0, U[ndim + 1, i, j, k])
                rhoe = u[3]
                W[0, i, j, k] = rho
                for d in range(ndim):
                    W[1 + d, i, j, k] = u[d]
                W[ndim + 1, i, j, k] = rhoe
                P[i, j, k] = pressure(kind, params, rho, rhoe / rho)


@njit(error_model="numpy")
def wave_coefficients(W, A, ndim, kind, params):
    """A = (c, kappa, chi) on every cell holding a state (ghosts included), for the
    characteristic limiter."""
    n0, n1, n2 = W.shape[1], W.shape[2], W.shape[3]
    for i in range(n0):
        for j in range(n1):
            for k in range(n2):
                rho = W[0, i, j, k]
                if not (rho > 0.0):
                    continue
                rhoe = W[ndim + 1, i, j, k]
                p = pressure(kind, params, rho, rhoe / rho)
                A[0, i, j, k] = sound_speed(kind, params, rho, rhoe / rho)
                kap, chi = _pressure_derivatives(kind, params, rho, rhoe, p)
                A[1, i, j, k] = kap
                A[2, i, j, k] = chi


@njit(inline="always", error_model="numpy")
def _load(W, ndim, i, j, k):
    ux = W[1, i, j, k]
    uy = W[2, i, j, k] if ndim > 1 else 0.0
    uz = W[3, i, j, k] if ndim > 2 else 0.0
    return W[0, i, j, k], ux, uy, uz, W[ndim + 1, i, j, k]


@njit(inline="always", error_model="numpy")
def _char_slopes(m, x, q, d, rho, c, kap, chi, limiter):
    """Limited slopes of (rho, u_x, u_y, u_z, rho e) of cell x from neighbours m, q along d,
    limiting the characteristic amplitudes of the d-direction Euler system (Toro 2009
    section 14.4): with dp = kappa d(rho e) + chi d(rho),
    a1 = (dp - rho c du_d)/(2c^2), a2 = drho - dp/c^2, a3 = (dp + rho c du_d)/(2c^2);
    tangential velocities (and rho e of a barotropic EOS, kappa = 0) componentwise."""
    dr_m = x[0] - m[0]
    dr_p = q[0] - x[0]
    de_m = x[4] - m[4]
    de_p = q[4] - x[4]
    du_m = x[1 + d] - m[1 + d]
    du_p = q[1 + d] - x[1 + d]
    dp_m = kap * de_m + chi * dr_m
    dp_p = kap * de_p + chi * dr_p
    c2 = c * c
    z = rho * c
    a1 = limited_slope((dp_m - z * du_m) / (2.0 * c2), (dp_p - z * du_p) / (2.0 * c2), limiter)
    a2 = limited_slope(dr_m - dp_m / c2, dr_p - dp_p / c2, limiter)
    a3 = limited_slope((dp_m + z * du_m) / (2.0 * c2), (dp_p + z * du_p) / (2.0 * c2), limiter)
    s_rho = a1 + a2 + a3
    s_un = (a3 - a1) * c / rho
    if kap > 0.0:
        s_e = (c2 * (a1 + a3) - chi * s_rho) / kap
    else:
        s_e = limited_slope(de_m, de_p, limiter)
    s_x = limited_slope(x[1] - m[1], q[1] - x[1], limiter) if d != 0 else s_un
    s_y = limited_slope(x[2] - m[2], q[2] - x[2], limiter) if d != 1 else s_un
    s_z = limited_slope(x[3] - m[3], q[3] - x[3], limiter) if d != 2 else s_un
    return s_rho, s_x, s_y, s_z, s_e


@njit(error_model="numpy")
def face_fluxes(W, F, d, ndim, lo, hi, limiter, flux_kind, kind, params, A):
    """Flux through the low face of every cell in direction d (and the last high face).

    F[v, i, j, k] is the flux of conservative variable v through the face between cell
    (i, j, k) - e_d and (i, j, k), in the +e_d direction.  With A (c, kappa, chi per cell,
    3 rows) the limiter acts on characteristic amplitudes, else on W componentwise."""
    char = A.shape[0] == 3
    e0 = 1 if d == 0 else 0
    e1 = 1 if d == 1 else 0
    e2 = 1 if d == 2 else 0
    nx = float(e0)
    ny = float(e1)
    nz = float(e2)
    for i in range(lo[0], hi[0] + e0):
        for j in range(lo[1], hi[1] + e1):
            for k in range(lo[2], hi[2] + e2):
                a = _load(W, ndim, i - 2 * e0, j - 2 * e1, k - 2 * e2)
                b = _load(W, ndim, i - e0, j - e1, k - e2)
                c = _load(W, ndim, i, j, k)
                q = _load(W, ndim, i + e0, j + e1, k + e2)
                if char and limiter != FIRST_ORDER:
                    im, jm, km = i - e0, j - e1, k - e2
                    sb = _char_slopes(a, b, c, d, b[0], A[0, im, jm, km], A[1, im, jm, km],
                                      A[2, im, jm, km], limiter)
                    sc = _char_slopes(b, c, q, d, c[0], A[0, i, j, k], A[1, i, j, k],
                                      A[2, i, j, k], limiter)
                    rl = b[0] + 0.5 * sb[0]
                    uxl = b[1] + 0.5 * sb[1]
                    uyl = b[2] + 0.5 * sb[2]
                    uzl = b[3] + 0.5 * sb[3]
                    el = b[4] + 0.5 * sb[4]
                    rr = c[0] - 0.5 * sc[0]
                    uxr = c[1] - 0.5 * sc[1]
                    uyr = c[2] - 0.5 * sc[2]
                    uzr = c[3] - 0.5 * sc[3]
                    er = c[4] - 0.5 * sc[4]
                else:
                    rl, rr = _face_pair(a[0], b[0], c[0], q[0], limiter)
                    uxl, uxr = _face_pair(a[1], b[1], c[1], q[1], limiter)
                    uyl, uyr = _face_pair(a[2], b[2], c[2], q[2], limiter)
                    uzl, uzr = _face_pair(a[3], b[3], c[3], q[3], limiter)
                    el, er = _face_pair(a[4], b[4], c[4], q[4], limiter)
                pl, cl, tl = face_state(kind, params, rl, uxl, uyl, uzl, el)
                pr, cr, tr = face_state(kind, params, rr, uxr, uyr, uzr, er)
                if cl < 0.0 or cr < 0.0:
                    rl, uxl, uyl, uzl, el = b
                    rr, uxr, uyr, uzr, er = c
                    pl, cl, tl = face_state(kind, params, rl, uxl, uyl, uzl, el)
                    pr, cr, tr = face_state(kind, params, rr, uxr, uyr, uzr, er)
                f = euler_flux(flux_kind, rl, uxl, uyl, uzl, pl, cl, tl,
                               rr, uxr, uyr, uzr, pr, cr, tr, nx, ny, nz)
                F[0, i, j, k] = f[0]
                F[1, i, j, k] = f[1]
                if ndim > 1:
                    F[2, i, j, k] = f[2]
                if ndim > 2:
                    F[3, i, j, k] = f[3]
                F[ndim + 1, i, j, k] = f[4]


@njit(error_model="numpy")
def add_divergence(F, R, P, d, ndim, lo, hi, vol, area, overwrite):
    """R -= (A+ F+ - A- F-)/V for direction d, with the well-balanced pressure source on the
    d-momentum (module docstring).  ``overwrite`` starts R afresh (first direction)."""
    e0 = 1 if d == 0 else 0
    e1 = 1 if d == 1 else 0
    e2 = 1 if d == 2 else 0
    nvar = ndim + 2
    for i in range(lo[0], hi[0]):
        for j in range(lo[1], hi[1]):
            for k in range(lo[2], hi[2]):
                inv_v = 1.0 / (vol[0, i] * vol[1, j] * vol[2, k])
                a_lo = area[3 * d, i] * area[3 * d + 1, j] * area[3 * d + 2, k]
                a_hi = area[3 * d, i + e0] * area[3 * d + 1, j + e1] * area[3 * d + 2, k + e2]
                p = P[i, j, k]
                for v in range(nvar):
                    f_lo = F[v, i, j, k]
                    f_hi = F[v, i + e0, j + e1, k + e2]
                    if v == 1 + d:
                        f_lo -= p
                        f_hi -= p
                    r = -(a_hi * f_hi - a_lo * f_lo) * inv_v
                    if overwrite:
                        R[v, i, j, k] = r
                    else:
                        R[v, i, j, k] += r


@njit(error_model="numpy")
def stage_update(U_out, U0, U, R, a, b, dt, nvar, lo, hi):
    """U_out = a U0 + b (U + dt R) on interior cells (Shu-Osher form of SSP-RK2:
    stage 1 a = 0, b = 1; stage 2 a = b = 1/2; Gottlieb & Shu 1998)."""
    for i in range(lo[0], hi[0]):
        for j in range(lo[1], hi[1]):
            for k in range(lo[2], hi[2]):
                for v in range(nvar):
                    new = U[v, i, j, k] + dt * R[v, i, j, k]
                    if a != 0.0:
                        new = a * U0[v, i, j, k] + b * new
                    U_out[v, i, j, k] = new


class ReferenceLoop:
    """SSP-RK2 steps of an ``FVSolver`` through the unfused loops (module docstring).

    Uses the solver's mesh, EOS, limiter, flux, boundaries and its primitive array W (whose
    ghosts ``FVSolver._fill_ghosts`` fills); keeps its own face, residual and stage arrays."""

    def __init__(self, solver):
        self.solver = solver
        shape = solver.U.shape
        full = solver.mesh.full_shape
        self.U0 = np.zeros(shape)
        self.U1 = np.zeros(shape)
        self.F = np.zeros(shape)
        self.R = np.zeros(shape)
        self.P = np.zeros(full)
        # (c, kappa, chi) per cell for characteristic limiting; an empty array turns it off
        self.A = np.zeros((3,) + full if solver.characteristic else (0, 1, 1, 1))

    def residual(self, U, t):
        """R = L(U): the semi-discrete right-hand side on interior cells at stage time t."""
        s = self.solver
        m = s.mesh
        primitives(U, s._W, self.P, s.ndim, m.lo, m.hi, s.kind, s.params)
        s._fill_ghosts(t, range(s.ndim))
        if self.A.shape[0] == 3:
            wave_coefficients(s._W, self.A, s.ndim, s.kind, s.params)
        for d in range(s.ndim):
            face_fluxes(s._W, self.F, d, s.ndim, m.lo, m.hi, s.limiter, s.flux_kind, s.kind,
                        s.params, self.A)
            add_divergence(self.F, self.R, self.P, d, s.ndim, m.lo, m.hi, m.vol, m.area,
                           d == 0)
        return self.R

    def advance(self, dt):
        """One SSP-RK2 step of the solver's state: U1 = U + dt L(U);
        U = U/2 + (U1 + dt L(U1))/2."""
        s = self.solver
        lo, hi = s.mesh.lo, s.mesh.hi
        s._w_fresh = False
        self.U0[...] = s.U
        R = self.residual(s.U, s.time)
        stage_update(self.U1, self.U0, s.U, R, 0.0, 1.0, dt, s.nvar, lo, hi)
        R = self.residual(self.U1, s.time + dt)
        stage_update(s.U, self.U0, self.U1, R, 0.5, 0.5, dt, s.nvar, lo, hi)
        s._steps += 1
        s.time += dt
