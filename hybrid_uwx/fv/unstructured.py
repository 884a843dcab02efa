"""Face-based compressible FV solver on any ``FaceMesh`` (FiPy meshes via ``fipy_mesh.py``).

Euler equations in conservative variables U = (rho, rho u_x, rho u_y, rho u_z, E) per cell,
for one material of any ``hybrid_uwx.eos`` kind:

* reconstruction: least-squares cell gradients of the primitives (rho, u, rho e), weights
  1/|x_j - x_i|^2 over the face neighbours (Barth & Jespersen 1989; Blazek 2015, sec. 5.3.4),
  limited per cell by Barth-Jespersen (face values inside the neighbours' range) or
  Venkatakrishnan (1995, J. Comput. Phys. 118:120; eps^2 = (K h)^3, h = 2 V / sum_f A_f);
* flux: HLLC (or Rusanov) of ``flux.py`` through the face normal n; the flux functions split
  the velocity into u.n and the tangential rest, which is the rotation into the face frame;
* geometric source: dU_i/dt = -(1/V_i) sum_f s_if A_f (F_f - p_i n_f [momentum only]),
  with s_if n_f the outward normal.  The -p_i n_f term adds p_i sum_f A_f n_f, which is the
  hoop source p dr dz of axisymmetric cells and 2 p r dr of spherical ones in FiPy's measures
  (zero up to round-off on closed planar cells); HLLC returns F = (0, p n, 0) bit for bit on
  a uniform state at rest, so such a state stays exactly at rest in every geometry;
* time: SSP-RK2 (Shu & Osher 1988) with dt = cfl / max_i sum_f A_f (|u_i.n_f| + c_i) / (2 V_i),
  which is cfl / sum_d (|u_d| + c)/dx_d on a Cartesian cell.

Boundary groups of exterior faces take a ``boundary.Boundary``: wall/symmetry (mirror the
face state), outflow (zero gradient), prescribed (fixed state), nonreflecting (characteristic
far field with the ambient state, Thompson 1987 with the Higdon 1986 angle correction, as in
``boundary.py``) and callback (``callback(face_centres (m, 3), t) -> (rho, u (m, 3), p)`` at
every stage, the SPH-FV seam).  A reconstructed face state with a non-positive density or a
non-finite sound speed falls back to the cell average (positivity).

Sampling (``sample``, ``owns``): a point's holding cell is found by a walk across faces from
the nearest cell centres, and (rho, u, rho e) are reconstructed there with the cell's limited
least-squares gradient (``UnstructuredFVSolver.sample``).

Every loop runs over its own output index (faces for fluxes, cells for gradients and
residuals through the cell -> faces CSR), so the prange loops have no shared writes.
"""
import numpy as np
from numba import njit, prange
from scipy.spatial import cKDTree

from hybrid_uwx.eos import energy_from_pressure, pressure_and_sound_speed

from . import sampling
from .boundary import Boundary, far_field_state, state_vector
from .eos_bridge import (pressure_array, pressure_sound_speed, sound_speed_array,
                         specific_energy_array)
from .fipy_mesh import FaceMesh, from_fipy
from .flux import FLUXES, euler_flux
from .kernels import face_state, primitive_state
from ..core.loop import run_to
from .solver import primitive_health

NVAR = 5
FIRST_ORDER, BARTH_JESPERSEN, VENKATAKRISHNAN = range(3)
LIMITERS = {"first_order": FIRST_ORDER, "barth_jespersen": BARTH_JESPERSEN,
            "venkatakrishnan": VENKATAKRISHNAN}
INTERIOR, WALL, OUTFLOW, FIXED, NONREFLECTING = -1, 0, 1, 2, 3
BC_CODES = {"wall": WALL, "symmetry": WALL, "outflow": OUTFLOW, "prescribed": FIXED,
            "callback": FIXED, "nonreflecting": NONREFLECTING}


# ---- kernels --------------------------------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def _cell_primitives(U, W, P, C, kind, params, i):
    """W[i] = (rho, u_x, u_y, u_z, rho e), P[i] = p, C[i] = c of cell i from U[i]."""
    rho = U[i, 0]
    ux, uy, uz, rhoe = primitive_state(rho, U[i, 1], U[i, 2], U[i, 3], U[i, 4])
    W[i, 0] = rho
    W[i, 1] = ux
    W[i, 2] = uy
    W[i, 3] = uz
    W[i, 4] = rhoe
    P[i], C[i] = pressure_sound_speed(kind, params, rho, rhoe)


@njit(parallel=True, cache=True, error_model="numpy")
def primitives(U, W, P, C, kind, params):
    """W = (rho, u_x, u_y, u_z, rho e), P = p, C = c per cell from U."""
    for i in prange(U.shape[0]):
        _cell_primitives(U, W, P, C, kind, params, i)


@njit(cache=True, inline="always", error_model="numpy")
def _neighbour(face_cells, f, i):
    """The cell across face f from cell i (-1 on an exterior face)."""
    a = face_cells[f, 0]
    return face_cells[f, 1] if a == i else a


@njit(cache=True, inline="always", error_model="numpy")
def _cell_gradient(W, G, lsq, cc, face_cells, ptr, cell_faces, i):
    """Least-squares gradient G[i, v] = lsq_i sum_j w_ij (x_j - x_i)(W_j - W_i),
    w = 1/|dx|^2, over the face neighbours j of cell i."""
    for v in range(NVAR):
        for d in range(3):
            G[i, v, d] = 0.0
    for k in range(ptr[i], ptr[i + 1]):
        j = _neighbour(face_cells, cell_faces[k], i)
        if j < 0:
            continue
        dx = cc[j, 0] - cc[i, 0]
        dy = cc[j, 1] - cc[i, 1]
        dz = cc[j, 2] - cc[i, 2]
        w = 1.0 / (dx * dx + dy * dy + dz * dz)
        for v in range(NVAR):
            dq = w * (W[j, v] - W[i, v])
            G[i, v, 0] += dq * dx
            G[i, v, 1] += dq * dy
            G[i, v, 2] += dq * dz
    for v in range(NVAR):
        b0 = G[i, v, 0]
        b1 = G[i, v, 1]
        b2 = G[i, v, 2]
        for d in range(3):
            G[i, v, d] = lsq[i, d, 0] * b0 + lsq[i, d, 1] * b1 + lsq[i, d, 2] * b2


@njit(parallel=True, cache=True, error_model="numpy")
def gradients(W, G, lsq, cc, face_cells, ptr, cell_faces):
    """Least-squares gradients of W in every cell (``_cell_gradient``)."""
    for i in prange(W.shape[0]):
        _cell_gradient(W, G, lsq, cc, face_cells, ptr, cell_faces, i)


@njit(cache=True, inline="always", error_model="numpy")
def _limit_cell_gradient(W, G, cc, fc, face_cells, ptr, cell_faces, limiter, eps2, i):
    """Scale each G[i, v] by its limiter phi in [0, 1]: Barth-Jespersen
    phi = min_f min(1, r_f), r_f = (q_max - q_i)/dq_f or (q_min - q_i)/dq_f, dq_f = G.(x_f - x_i);
    Venkatakrishnan phi_f = (D^2 + eps^2 + 2 dq D) / (D^2 + 2 dq^2 + dq D + eps^2) with
    D = q_max - q_i or q_min - q_i (eps2 per cell)."""
    for v in range(NVAR):
        q = W[i, v]
        q_max = q
        q_min = q
        for k in range(ptr[i], ptr[i + 1]):
            j = _neighbour(face_cells, cell_faces[k], i)
            if j >= 0:
                q_max = max(q_max, W[j, v])
                q_min = min(q_min, W[j, v])
        phi = 1.0
        for k in range(ptr[i], ptr[i + 1]):
            f = cell_faces[k]
            dq = (G[i, v, 0] * (fc[f, 0] - cc[i, 0]) + G[i, v, 1] * (fc[f, 1] - cc[i, 1])
                  + G[i, v, 2] * (fc[f, 2] - cc[i, 2]))
            if dq > 0.0:
                big = q_max - q
            elif dq < 0.0:
                big = q_min - q
            else:
                continue
            if limiter == BARTH_JESPERSEN:
                phi = min(phi, big / dq)
            else:
                num = big * big + eps2[i] + 2.0 * dq * big
                phi = min(phi, num / (big * big + 2.0 * dq * dq + dq * big + eps2[i]))
        phi = max(phi, 0.0)
        for d in range(3):
            G[i, v, d] *= phi


@njit(parallel=True, cache=True, error_model="numpy")
def limit_gradients(W, G, cc, fc, face_cells, ptr, cell_faces, limiter, eps2):
    """Limit the gradient of every cell (``_limit_cell_gradient``)."""
    for i in prange(W.shape[0]):
        _limit_cell_gradient(W, G, cc, fc, face_cells, ptr, cell_faces, limiter, eps2, i)


@njit(cache=True, inline="always", error_model="numpy")
def _face_state(W, G, P, C, i, dx, dy, dz, kind, params):
    """(rho, u_x, u_y, u_z, rho e, p, c, E) of cell i extrapolated by (dx, dy, dz) with its
    gradient; the cell average where the extrapolated state is not admissible
    (``kernels.face_state``)."""
    rho = W[i, 0] + G[i, 0, 0] * dx + G[i, 0, 1] * dy + G[i, 0, 2] * dz
    ux = W[i, 1] + G[i, 1, 0] * dx + G[i, 1, 1] * dy + G[i, 1, 2] * dz
    uy = W[i, 2] + G[i, 2, 0] * dx + G[i, 2, 1] * dy + G[i, 2, 2] * dz
    uz = W[i, 3] + G[i, 3, 0] * dx + G[i, 3, 1] * dy + G[i, 3, 2] * dz
    rhoe = W[i, 4] + G[i, 4, 0] * dx + G[i, 4, 1] * dy + G[i, 4, 2] * dz
    p, c, e_tot = face_state(kind, params, rho, ux, uy, uz, rhoe)
    if c < 0.0:
        rho, ux, uy, uz, rhoe = W[i, 0], W[i, 1], W[i, 2], W[i, 3], W[i, 4]
        p, c = P[i], C[i]
        e_tot = rhoe + 0.5 * rho * (ux * ux + uy * uy + uz * uz)
    return rho, ux, uy, uz, rhoe, p, c, e_tot


@njit(cache=True, inline="always", error_model="numpy")
def _ghost_state(code, rho, ux, uy, uz, p, c, e_tot, nx, ny, nz, sv, oblique, kind, params):
    """Outside state of an exterior face (outward normal n) from the inside face state
    (rho, u, p, c, E).  Wall: the mirror image (|u| and so E unchanged).  Outflow: the inside
    state.

    sv = (rho, u_x, u_y, u_z, rho e, p, c) of the prescribed or ambient state.
    Nonreflecting (Thompson 1987; Higdon 1986): ``boundary.far_field_state`` gives p, the
    normal velocity and the density; tangential velocity from inside.
    """
    if code == WALL:
        un = ux * nx + uy * ny + uz * nz
        ux_b = ux - 2.0 * un * nx
        uy_b = uy - 2.0 * un * ny
        uz_b = uz - 2.0 * un * nz
        return rho, ux_b, uy_b, uz_b, p, c, e_tot
    if code == FIXED:
        e = sv[4] + 0.5 * sv[0] * (sv[1] * sv[1] + sv[2] * sv[2] + sv[3] * sv[3])
        return sv[0], sv[1], sv[2], sv[3], sv[5], sv[6], e
    if code == NONREFLECTING:
        dux = ux - sv[1]
        duy = uy - sv[2]
        duz = uz - sv[3]
        dun = dux * nx + duy * ny + duz * nz
        du2 = dux * dux + duy * duy + duz * duz
        p_b, un_b, rho_b = far_field_state(rho, p, c, dun, du2,
                                           sv[1] * nx + sv[2] * ny + sv[3] * nz, oblique, sv)
        un = ux * nx + uy * ny + uz * nz
        ux_b = ux + (un_b - un) * nx
        uy_b = uy + (un_b - un) * ny
        uz_b = uz + (un_b - un) * nz
        e_b = energy_from_pressure(kind, params, rho_b, p_b)
        p_b, c_b = pressure_and_sound_speed(kind, params, rho_b, e_b)
        return (rho_b, ux_b, uy_b, uz_b, p_b, c_b,
                rho_b * e_b + 0.5 * rho_b * (ux_b * ux_b + uy_b * uy_b + uz_b * uz_b))
    return rho, ux, uy, uz, p, c, e_tot


@njit(parallel=True, cache=True, error_model="numpy")
def face_fluxes(W, G, P, C, cc, fc, fn, face_cells, bc_code, bc_state, oblique, F,
                flux_kind, kind, params):
    """F[f] = numerical flux through face f in the direction of its normal (per unit area)."""
    for f in prange(fn.shape[0]):
        i = face_cells[f, 0]
        j = face_cells[f, 1]
        nx = fn[f, 0]
        ny = fn[f, 1]
        nz = fn[f, 2]
        rl, uxl, uyl, uzl, _, pl, cl, el = _face_state(
            W, G, P, C, i, fc[f, 0] - cc[i, 0], fc[f, 1] - cc[i, 1], fc[f, 2] - cc[i, 2],
            kind, params)
        if j >= 0:
            rr, uxr, uyr, uzr, _, pr, cr, er = _face_state(
                W, G, P, C, j, fc[f, 0] - cc[j, 0], fc[f, 1] - cc[j, 1], fc[f, 2] - cc[j, 2],
                kind, params)
        else:
            rr, uxr, uyr, uzr, pr, cr, er = _ghost_state(
                bc_code[f], rl, uxl, uyl, uzl, pl, cl, el, nx, ny, nz, bc_state[f],
                oblique[f], kind, params)
        f0, f1, f2, f3, f4 = euler_flux(flux_kind, rl, uxl, uyl, uzl, pl, cl, el,
                                        rr, uxr, uyr, uzr, pr, cr, er, nx, ny, nz)
        F[f, 0] = f0
        F[f, 1] = f1
        F[f, 2] = f2
        F[f, 3] = f3
        F[f, 4] = f4


@njit(cache=True, inline="always", error_model="numpy")
def _walk(start, x0, x1, x2, cc, fc, fn, face_cells, ptr, cell_faces, cell_face_sign):
    """The cell holding the point x, found by walking from cell ``start`` across the face
    beyond which x lies farthest; -1 when the walk leaves the mesh through an exterior face
    (or has not arrived after 64 cells).

    A (convex) cell holds x when x lies on the inner side of every face of it,
    s_f n_f . (x - x_f) <= tol_f, tol_f = 1e-10 |x_f - x_i|_1 (points on a face belong to
    both cells; the walk keeps the first one it reaches)."""
    i = start
    for _ in range(64):
        worst = 0.0
        worst_face = -1
        for k in range(ptr[i], ptr[i + 1]):
            f = cell_faces[k]
            beyond = cell_face_sign[k] * (fn[f, 0] * (x0 - fc[f, 0]) + fn[f, 1] * (x1 - fc[f, 1])
                                          + fn[f, 2] * (x2 - fc[f, 2]))
            tol = 1e-10 * (abs(fc[f, 0] - cc[i, 0]) + abs(fc[f, 1] - cc[i, 1])
                           + abs(fc[f, 2] - cc[i, 2]))
            if beyond - tol > worst:
                worst = beyond - tol
                worst_face = f
        if worst_face < 0:
            return i
        i = _neighbour(face_cells, worst_face, i)
        if i < 0:
            return -1
    return -1


@njit(cache=True, error_model="numpy")
def locate(candidates, coords, cc, fc, fn, face_cells, ptr, cell_faces, cell_face_sign, cell,
           inside):
    """cell[g], inside[g]: the cell holding coords[g] (mesh coordinates, zero beyond the
    mesh's dim) and whether there is one.  The walk (``_walk``) starts from each of the
    candidate cells in turn (nearest centres first, which also covers non-convex domains
    where one walk leaves the mesh early); a point no walk places takes the first
    candidate, not inside."""
    for g in range(coords.shape[0]):
        found = -1
        for a in range(candidates.shape[1]):
            found = _walk(candidates[g, a], coords[g, 0], coords[g, 1], coords[g, 2], cc, fc,
                          fn, face_cells, ptr, cell_faces, cell_face_sign)
            if found >= 0:
                break
        inside[g] = found >= 0
        cell[g] = found if found >= 0 else candidates[g, 0]


@njit(cache=True, error_model="numpy")
def reconstruct_at_points(U, W, P, C, G, lsq, eps2, cc, fc, face_cells, ptr, cell_faces,
                          cell, inside, coords, kind, params, out):
    """out[g] = (rho, u_x, u_y, u_z, e, p, c) at coords[g]: the linear reconstruction
    W_i + G_i . (x - x_i) of (rho, u, rho e) in the holding cell i, with the least-squares
    gradient of the residual (``_cell_gradient``) limited by Barth-Jespersen
    (``_limit_cell_gradient``), then e = rho e / rho and p, c of the EOS; the cell average
    where that state is not admissible, or where the point is not inside the mesh.
    W, P, C, G are scratch arrays of the mesh's size: only cell i and its neighbours are
    computed."""
    for g in range(coords.shape[0]):
        i = cell[g]
        _cell_primitives(U, W, P, C, kind, params, i)
        dx = 0.0
        dy = 0.0
        dz = 0.0
        if inside[g]:
            for k in range(ptr[i], ptr[i + 1]):
                j = _neighbour(face_cells, cell_faces[k], i)
                if j >= 0:
                    _cell_primitives(U, W, P, C, kind, params, j)
            _cell_gradient(W, G, lsq, cc, face_cells, ptr, cell_faces, i)
            _limit_cell_gradient(W, G, cc, fc, face_cells, ptr, cell_faces, BARTH_JESPERSEN,
                                 eps2, i)
            dx = coords[g, 0] - cc[i, 0]
            dy = coords[g, 1] - cc[i, 1]
            dz = coords[g, 2] - cc[i, 2]
        else:
            for v in range(NVAR):
                for d in range(3):
                    G[i, v, d] = 0.0
        rho, ux, uy, uz, rhoe, p, c, _ = _face_state(W, G, P, C, i, dx, dy, dz, kind, params)
        out[g, 0] = rho
        out[g, 1] = ux
        out[g, 2] = uy
        out[g, 3] = uz
        out[g, 4] = rhoe / rho
        out[g, 5] = p
        out[g, 6] = c


@njit(parallel=True, cache=True, error_model="numpy")
def residual(F, P, area, fn, vol, ptr, cell_faces, cell_face_sign, R):
    """R_i = -(1/V_i) sum_f s_if A_f (F_f - p_i n_f [momentum]) (module docstring)."""
    for i in prange(vol.shape[0]):
        r0 = 0.0
        r1 = 0.0
        r2 = 0.0
        r3 = 0.0
        r4 = 0.0
        p = P[i]
        for k in range(ptr[i], ptr[i + 1]):
            f = cell_faces[k]
            a = cell_face_sign[k] * area[f]
            r0 -= a * F[f, 0]
            r1 -= a * (F[f, 1] - p * fn[f, 0])
            r2 -= a * (F[f, 2] - p * fn[f, 1])
            r3 -= a * (F[f, 3] - p * fn[f, 2])
            r4 -= a * F[f, 4]
        inv = 1.0 / vol[i]
        R[i, 0] = r0 * inv
        R[i, 1] = r1 * inv
        R[i, 2] = r2 * inv
        R[i, 3] = r3 * inv
        R[i, 4] = r4 * inv


@njit(parallel=True, cache=True, error_model="numpy")
def stage_update(U_out, U0, U1, R, a, dt):
    """U_out = a U0 + (1 - a)(U1 + dt R) (one SSP-RK2 stage)."""
    b = 1.0 - a
    for i in prange(U0.shape[0]):
        for v in range(NVAR):
            U_out[i, v] = a * U0[i, v] + b * (U1[i, v] + dt * R[i, v])


@njit(cache=True, error_model="numpy")
def max_rate(W, C, area, fn, vol, ptr, cell_faces):
    """max_i sum_f A_f (|u_i.n_f| + c_i) / (2 V_i): the inverse CFL time step [1/s]."""
    rate = 0.0
    for i in range(vol.shape[0]):
        s = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            f = cell_faces[k]
            un = W[i, 1] * fn[f, 0] + W[i, 2] * fn[f, 1] + W[i, 3] * fn[f, 2]
            s += area[f] * (abs(un) + C[i])
        rate = max(rate, 0.5 * s / vol[i])
    return rate


# ---- set-up ---------------------------------------------------------------------------------
def least_squares_inverses(mesh: FaceMesh):
    """(nc, 3, 3) inverses of M_i = sum_j w_ij dx dx^T over the mesh's `dim` axes (zero
    elsewhere).  A singular M (a cell with too few neighbours) gets a zero inverse: that
    cell is first order."""
    nc, d = mesh.n_cells, mesh.dim
    cells = mesh.face_cells
    inner = cells[:, 1] >= 0
    a, b = cells[inner, 0], cells[inner, 1]
    dx = mesh.cell_centres[b, :d] - mesh.cell_centres[a, :d]
    w = 1.0 / np.einsum("fi,fi->f", dx, dx)
    outer = w[:, None, None] * dx[:, :, None] * dx[:, None, :]
    m = np.zeros((nc, d, d))
    np.add.at(m, a, outer)
    np.add.at(m, b, outer)
    inv = np.zeros((nc, 3, 3))
    ok = np.linalg.cond(m) < 1e12
    inv[np.ix_(ok, range(d), range(d))] = np.linalg.inv(m[ok])
    return inv


class UnstructuredFVSolver:
    """Face-based FV solver (module docstring) with the ``hybrid_uwx.core.protocol.Solver`` protocol.

    Parameters
    ----------
    mesh : FaceMesh, or a FiPy mesh (converted by ``fipy_mesh.from_fipy(mesh, groups)``)
    kind, params : EOS of the (single) material, as in ``hybrid_uwx.eos``
    density, velocity, pressure : initial primitive state per cell, (n,), (n,) / (n, d) /
        (n, 3), (n,)  [kg/m^3, m/s, Pa]
    boundaries : {group name: Boundary}; groups not named are walls (kinds: wall, symmetry,
        outflow, prescribed, nonreflecting, callback)
    cfl : Courant number of ``stable_dt``
    limiter : "barth_jespersen" (default), "venkatakrishnan" or "first_order"
    flux : "hllc" (default) or "rusanov"
    venkatakrishnan_k : K of eps^2 = (K h)^3
    groups : extra boundary groups for a FiPy mesh (see ``from_fipy``)
    material : index of the solver's material in a multi-material set-up (0 by default), as
        reported by ``fields`` and ``sample``
    """

    def __init__(self, mesh, kind, params, density, velocity, pressure, boundaries=None,
                 cfl=0.5, limiter="barth_jespersen", flux="hllc", time=0.0,
                 venkatakrishnan_k=5.0, groups=None, material=0):
        if not isinstance(mesh, FaceMesh):
            mesh = from_fipy(mesh, groups)
        self.mesh = mesh
        self.material = int(material)
        self._centre_tree = None  # k-d tree of the cell centres, built on the first sample
        self.kind = int(kind)
        self.params = np.ascontiguousarray(params, dtype=np.float64)
        self.cfl = float(cfl)
        self.limiter = LIMITERS[limiter]
        self.flux_kind = FLUXES[flux]
        self.time = float(time)
        self.n_items = mesh.n_cells
        nc, nf = mesh.n_cells, mesh.n_faces
        self._lsq = least_squares_inverses(mesh)
        size = 2.0 * mesh.cell_volumes / np.bincount(
            np.concatenate((mesh.face_cells[:, 0], mesh.face_cells[mesh.face_cells[:, 1] >= 0, 1])),
            weights=np.concatenate((mesh.face_areas,
                                    mesh.face_areas[mesh.face_cells[:, 1] >= 0])),
            minlength=nc)
        self._eps2 = (float(venkatakrishnan_k) * size) ** 3
        self._setup_boundaries(boundaries or {})
        self.U = np.zeros((nc, NVAR))
        self._U1 = np.zeros((nc, NVAR))
        self._W = np.zeros((nc, NVAR))
        self._P = np.zeros(nc)
        self._C = np.zeros(nc)
        self._G = np.zeros((nc, NVAR, 3))
        self._F = np.zeros((nf, NVAR))
        self._R = np.zeros((nc, NVAR))
        self.set_primitive(density, velocity, pressure)

    def _setup_boundaries(self, boundaries):
        m = self.mesh
        unknown = set(boundaries) - set(m.group_names)
        if unknown:
            raise ValueError(f"unknown boundary groups {sorted(unknown)}; the mesh has "
                             f"{list(m.group_names)}")
        self.boundaries = {name: boundaries.get(name, Boundary("wall")) for name in m.group_names}
        self._bc_code = np.full(m.n_faces, INTERIOR, dtype=np.int64)
        self._bc_state = np.zeros((m.n_faces, 7))
        self._oblique = np.zeros(m.n_faces, dtype=np.bool_)
        self._callbacks = []
        for name, bc in self.boundaries.items():
            if bc.kind not in BC_CODES:
                raise ValueError(f"boundary kind {bc.kind!r} is not supported on face meshes; "
                                 f"use one of {sorted(BC_CODES)}")
            faces = m.group_faces(name)
            self._bc_code[faces] = BC_CODES[bc.kind]
            self._oblique[faces] = bc.oblique
            if bc.state is not None:
                self._bc_state[faces] = state_vector(self.kind, self.params, bc.state)
            if bc.kind == "callback":
                self._callbacks.append((faces, bc.callback))

    def _fill_callbacks(self, t):
        """Ghost states of the callback groups at stage time t (the SPH-FV seam)."""
        for faces, callback in self._callbacks:
            rho, vel, p = callback(self.mesh.face_centres[faces], t)
            rho = np.ascontiguousarray(rho, dtype=np.float64).reshape(-1)
            p = np.ascontiguousarray(p, dtype=np.float64).reshape(-1)
            vel = np.asarray(vel, dtype=np.float64).reshape(rho.size, -1)
            e = specific_energy_array(self.kind, self.params, rho, p)
            state = self._bc_state[faces]
            state[:, 0] = rho
            state[:, 1:4] = 0.0
            state[:, 1:1 + min(3, vel.shape[1])] = vel[:, :3]
            state[:, 4] = rho * e
            state[:, 5] = pressure_array(self.kind, self.params, rho, e)
            state[:, 6] = sound_speed_array(self.kind, self.params, rho, e)
            self._bc_state[faces] = state

    # ---- state ------------------------------------------------------------------------------
    def set_primitive(self, density, velocity, pressure):
        """Set U from primitive (rho, u, p) per cell."""
        rho = np.ascontiguousarray(density, dtype=np.float64).reshape(-1)
        p = np.ascontiguousarray(pressure, dtype=np.float64).reshape(-1)
        vel = np.asarray(velocity, dtype=np.float64).reshape(rho.size, -1)
        u = np.zeros((rho.size, 3))
        u[:, :min(3, vel.shape[1])] = vel[:, :3]
        e = specific_energy_array(self.kind, self.params, rho, p)
        self.U[:, 0] = rho
        self.U[:, 1:4] = rho[:, None] * u
        self.U[:, 4] = rho * e + 0.5 * rho * np.einsum("ij,ij->i", u, u)

    def _residual(self, U, t):
        """R = L(U), the semi-discrete right-hand side."""
        m = self.mesh
        primitives(U, self._W, self._P, self._C, self.kind, self.params)
        if self._callbacks:
            self._fill_callbacks(t)
        if self.limiter != FIRST_ORDER:
            gradients(self._W, self._G, self._lsq, m.cell_centres, m.face_cells,
                      m.cell_face_ptr, m.cell_faces)
            limit_gradients(self._W, self._G, m.cell_centres, m.face_centres, m.face_cells,
                            m.cell_face_ptr, m.cell_faces, self.limiter, self._eps2)
        face_fluxes(self._W, self._G, self._P, self._C, m.cell_centres, m.face_centres,
                    m.face_normals, m.face_cells, self._bc_code, self._bc_state, self._oblique,
                    self._F, self.flux_kind, self.kind, self.params)
        residual(self._F, self._P, m.face_areas, m.face_normals, m.cell_volumes,
                 m.cell_face_ptr, m.cell_faces, m.cell_face_sign, self._R)
        return self._R

    # ---- protocol ---------------------------------------------------------------------------
    def stable_dt(self):
        """CFL step cfl / max_i sum_f A_f (|u.n| + c) / (2 V_i)."""
        m = self.mesh
        primitives(self.U, self._W, self._P, self._C, self.kind, self.params)
        return self.cfl / max_rate(self._W, self._C, m.face_areas, m.face_normals,
                                   m.cell_volumes, m.cell_face_ptr, m.cell_faces)

    def advance(self, dt):
        """One SSP-RK2 step: U1 = U + dt L(U); U = (U + U1 + dt L(U1)) / 2."""
        R = self._residual(self.U, self.time)
        stage_update(self._U1, self.U, self.U, R, 0.0, dt)
        R = self._residual(self._U1, self.time + dt)
        stage_update(self.U, self.U, self._U1, R, 0.5, dt)
        self.time += dt

    def primitive_fields(self):
        """(rho, velocity (n, 3), p, e) per cell."""
        rho = self.U[:, 0].copy()
        vel = self.U[:, 1:4] / rho[:, None]
        e = self.U[:, 4] / rho - 0.5 * np.einsum("ij,ij->i", vel, vel)
        return rho, vel, pressure_array(self.kind, self.params, rho, e), e

    def fields(self):
        rho, vel, p, e = self.primitive_fields()
        n = rho.size
        return {"position": self.mesh.cell_centres.copy(), "density": rho, "pressure": p,
                "velocity": vel, "internal_energy": e,
                "material": np.full(n, self.material, dtype=np.int32),
                "kind": np.zeros(n, dtype=np.int32)}

    def _locate(self, points):
        """(points (m, 3), mesh coordinates (m, 3), holding cell (m,), inside (m,))."""
        m = self.mesh
        pts = sampling.as_points(points)
        coords = sampling.solver_coordinates(pts, m.geometry, m.dim)
        if self._centre_tree is None:
            self._centre_tree = cKDTree(m.cell_centres[:, :m.dim])
        k = min(4, m.n_cells)
        _, candidates = self._centre_tree.query(coords[:, :m.dim], k=k)
        candidates = np.ascontiguousarray(np.reshape(candidates, (len(pts), k)), dtype=np.int64)
        cell = np.empty(len(pts), dtype=np.int64)
        inside = np.empty(len(pts), dtype=np.bool_)
        locate(candidates, coords, m.cell_centres, m.face_centres, m.face_normals, m.face_cells,
               m.cell_face_ptr, m.cell_faces, m.cell_face_sign, cell, inside)
        return pts, coords, cell, inside

    def sample(self, points, names=("pressure",)):
        """Fields at points (m, 3): {name: array} for names among "pressure", "density",
        "velocity", "internal_energy", "sound_speed", "material".

        Points map to mesh coordinates as in ``sampling.py`` (planar (x, y, z)[:dim]; 1D
        radial r = |x|; axisymmetric (r, z) = (hypot(x, z), y), the y axis the symmetry
        axis).  The holding cell is found by a walk from the nearest cell centres (scipy's
        cKDTree, built once) across faces; there (rho, u, rho e) are reconstructed
        linearly, W_i + G_i . (x - x_i), with the cell's least-squares gradient limited by
        Barth-Jespersen whatever the solver's limiter (so no sample leaves the range of the
        cell and its face neighbours at a face); then e = rho e / rho and p, c of the EOS at
        that state.  First-order consistent; exact for linear fields in cells whose face
        centres lie between the centres of the cells they join (Cartesian and stretched
        grids, FiPy's cylindrical and spherical grids), except next to exterior faces, where
        the limiter flattens the gradient.  Points outside the mesh take the average of the
        nearest cell.  Scalars (m,) float64; "velocity" (m, 3) Cartesian at the point
        (radial components rotated, 0 on the axis); "material" (m,) int64."""
        names = sampling.check_names(names)
        pts, coords, cell, inside = self._locate(points)
        m = self.mesh
        samples = np.empty((len(pts), sampling.N_COLUMNS))
        # the stage arrays W, P, C, G serve as scratch: every stage recomputes them
        reconstruct_at_points(self.U, self._W, self._P, self._C, self._G, self._lsq,
                              self._eps2, m.cell_centres, m.face_centres, m.face_cells,
                              m.cell_face_ptr, m.cell_faces, cell, inside, coords, self.kind,
                              self.params, samples)
        return sampling.assemble(pts, m.geometry, names, samples,
                                 np.full(len(pts), self.material, dtype=np.int64))

    def owns(self, points):
        """(m,) bool: the point (mapped as in ``sample``) lies in a cell of the mesh (on its
        inner side of every face, to 1e-10 of the cell size)."""
        return self._locate(points)[3]

    def probe(self, points):
        """Pressure at points (m, 3): ``sample(points)["pressure"]``."""
        return self.sample(points, ("pressure",))["pressure"]

    def health(self):
        return primitive_health(*self.primitive_fields(), self.params[-1],
                                lambda: self.mesh.cell_centres)

    def diagnostics(self):
        """Totals over the mesh's own measure (per radian or steradian on curved meshes)."""
        vol = self.mesh.cell_volumes
        return {"mass": float(self.U[:, 0] @ vol),
                "momentum": [float(self.U[:, 1 + d] @ vol) for d in range(3)],
                "energy": float(self.U[:, 4] @ vol)}

    def get_state(self):
        return {"time": self.time, "U": self.U.copy()}

    def set_state(self, state):
        self.time = float(state["time"])
        self.U[...] = state["U"]

    def run(self, t_end, callbacks=(), max_steps=None):
        """Advance to t_end with CFL steps through the time loop (``core.loop.run_to``);
        returns the number of steps."""
        return run_to(self, t_end, callbacks, max_steps=max_steps).step
