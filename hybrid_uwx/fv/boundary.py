"""Ghost-cell boundary conditions of the structured FV solver.

Each side of each active axis gets one ``Boundary``.  Ghost cells hold primitive W
(rho, u, rho e); they are filled before every Runge-Kutta stage.

* ``outflow``: zero gradient (copy the boundary cell).
* ``wall`` / ``symmetry``: mirror the cells, reverse the normal velocity (inviscid slip wall;
  on the axis r = 0 of radial meshes and on symmetry planes).
* ``periodic``.
* ``prescribed``: a fixed state (rho, u, p).
* ``nonreflecting``: characteristic far field with ambient state (rho_a, u_a, p_a).  With
  p' = p - p_a, u' = u - u_a, Z = rho c of the boundary cell and u'_n the outward normal part,
  the outgoing invariant w = p' + Z u'_n is kept and the incoming one set from the ambient
  state (Thompson 1987; Hedstrom 1979).  For normal incidence the ghost state is
  p'_b = w / 2, u'_nb = w / (2 Z), which transmits a plane wave exactly in linear acoustics.
  A plane wave at angle theta would reflect (1 - cos theta)/(1 + cos theta) of its amplitude
  (17 % at 45 degrees), so by default (``oblique=True``) the condition is the first-order
  Higdon (1986, Math. Comp. 47:437) condition (cos(theta) d/dt + c d/dn) p = 0 with the angle
  taken from the local velocity perturbation, cos(theta) = |u'_n| / |u'| (an outgoing acoustic
  wave has u' parallel to its direction of travel): p'_b = w / (1 + cos theta),
  u'_nb = cos(theta) p'_b / Z, tangential velocity from the cell.  The density follows the
  isentrope from the upstream side (the cell on outflow, the ambient state on inflow).
* ``callback``: the SPH-FV seam.  ``callback(centres, t)`` receives the ghost-cell centres
  (m, 3) in the mesh's position convention and the stage time [s], and returns
  ``(density (m,), velocity (m, 3), pressure (m,))`` there.  Called at every RK stage.
"""
from dataclasses import dataclass
from typing import Callable

import numpy as np
from numba import njit, prange

from .eos_bridge import pressure, sound_speed, specific_energy, specific_energy_array
from .kernels import cell_index
from .mesh import NG

OUTFLOW, WALL, SYMMETRY, PERIODIC, PRESCRIBED, NONREFLECTING, CALLBACK = range(7)
KINDS = {"outflow": OUTFLOW, "wall": WALL, "symmetry": SYMMETRY, "periodic": PERIODIC,
         "prescribed": PRESCRIBED, "nonreflecting": NONREFLECTING, "callback": CALLBACK}


@dataclass
class Boundary:
    """One boundary side.  ``state`` = (rho, (ux, uy, uz), p) for prescribed/nonreflecting;
    ``callback`` for kind "callback"; ``oblique`` selects the Higdon angle correction."""

    kind: str = "outflow"
    state: tuple | None = None
    callback: Callable | None = None
    oblique: bool = True

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"boundary kind must be one of {sorted(KINDS)}")
        if self.kind in ("prescribed", "nonreflecting") and self.state is None:
            raise ValueError(f"{self.kind} boundary needs state=(rho, (ux, uy, uz), p)")
        if self.kind == "callback" and self.callback is None:
            raise ValueError("callback boundary needs callback(centres, t)")


def state_vector(kind, params, state):
    """(rho, ux, uy, uz, rho e, p, c) of a (rho, u, p) boundary state."""
    rho, vel, p = state
    vel = np.zeros(3) + np.asarray(vel, dtype=float)
    e = specific_energy(kind, params, float(rho), float(p))
    c = sound_speed(kind, params, float(rho), e)
    return np.array([rho, vel[0], vel[1], vel[2], rho * e, p, c], dtype=np.float64)


@njit(parallel=True, cache=True)
def fill_side(W, axis, side, bc, sv, oblique, ndim, lo, hi, kind, params):
    """Fill the NG ghost layers of one side (side 0 = low, 1 = high) for bc kinds other than
    callback.  sv is the state vector of ``state_vector`` for prescribed/nonreflecting."""
    o1 = 1 if axis == 0 else 0
    o2 = 2 if axis != 2 else 1
    nw = ndim + 2
    for a in prange(lo[o1], hi[o1]):
        for b in range(lo[o2], hi[o2]):
            for m in range(NG):
                g = lo[axis] - 1 - m if side == 0 else hi[axis] + m
                gi, gj, gk = cell_index(axis, g, a, b)
                if bc == PRESCRIBED:
                    W[0, gi, gj, gk] = sv[0]
                    for d in range(ndim):
                        W[1 + d, gi, gj, gk] = sv[1 + d]
                    W[nw - 1, gi, gj, gk] = sv[4]
                    continue
                if bc == OUTFLOW or bc == NONREFLECTING:
                    s = lo[axis] if side == 0 else hi[axis] - 1
                elif bc == PERIODIC:
                    s = hi[axis] - 1 - m if side == 0 else lo[axis] + m
                else:  # wall, symmetry: mirror image
                    s = lo[axis] + m if side == 0 else hi[axis] - 1 - m
                si, sj, sk = cell_index(axis, s, a, b)
                for v in range(nw):
                    W[v, gi, gj, gk] = W[v, si, sj, sk]
                if bc == WALL or bc == SYMMETRY:
                    W[1 + axis, gi, gj, gk] = -W[1 + axis, si, sj, sk]
                elif bc == NONREFLECTING:
                    _characteristic(W, gi, gj, gk, si, sj, sk, axis, side, sv, oblique,
                                    ndim, kind, params)


@njit(cache=True, inline="always", error_model="numpy")
def far_field_state(rho, p, c, dun, du2, ambient_un, oblique, sv):
    """(p_b, u_nb, rho_b) of the characteristic far-field condition (module docstring) at a
    boundary face with outward normal n, shared by the structured and face-based solvers.

    Inside state: rho, p, c, its outward normal velocity perturbation u'_n = dun and
    |u'|^2 = du2; ambient state sv = (rho_a, u_a, rho e_a, p_a, c_a) with outward normal
    velocity ambient_un = u_a.n.  u_nb is the outward normal velocity of the ghost state; its
    density follows the isentrope from the cell (u_nb >= 0) or from the ambient state."""
    cos_t = 1.0
    if oblique and du2 > (1e-12 * c) ** 2:
        cos_t = abs(dun) / np.sqrt(du2)
    z = rho * c
    w = (p - sv[5]) + z * dun
    dp_b = w / (1.0 + cos_t)
    p_b = sv[5] + dp_b
    un_b = ambient_un + cos_t * dp_b / z
    if un_b >= 0.0:
        rho_b = rho + (p_b - p) / (c * c)
    else:
        rho_b = sv[0] + (p_b - sv[5]) / (sv[6] * sv[6])
    return p_b, un_b, max(rho_b, 1e-6 * rho)


@njit(cache=True, inline="always")
def _characteristic(W, gi, gj, gk, si, sj, sk, axis, side, sv, oblique, ndim, kind, params):
    """Ghost state of the characteristic far-field condition (module docstring)."""
    rho = W[0, si, sj, sk]
    e = W[ndim + 1, si, sj, sk] / rho
    p = pressure(kind, params, rho, e)
    c = sound_speed(kind, params, rho, e)
    sign = -1.0 if side == 0 else 1.0
    du2 = 0.0
    for d in range(ndim):
        du = W[1 + d, si, sj, sk] - sv[1 + d]
        du2 += du * du
    dun = sign * (W[1 + axis, si, sj, sk] - sv[1 + axis])
    p_b, un_b, rho_b = far_field_state(rho, p, c, dun, du2, sign * sv[1 + axis], oblique, sv)
    W[1 + axis, gi, gj, gk] = sign * un_b
    W[0, gi, gj, gk] = rho_b
    W[ndim + 1, gi, gj, gk] = rho_b * specific_energy(kind, params, rho_b, p_b)


def ghost_centres(mesh, axis, side):
    """Ghost-cell centres of one side as (m, 3) positions, with the (i, j, k) index arrays,
    ordered like the loops of ``fill_side``."""
    idx = []
    for d in range(3):
        if d == axis:
            g = (np.arange(mesh.lo[d] - 1, mesh.lo[d] - 1 - NG, -1) if side == 0
                 else np.arange(mesh.hi[d], mesh.hi[d] + NG))
            idx.append(g)
        else:
            idx.append(np.arange(mesh.lo[d], mesh.hi[d]))
    grids = np.meshgrid(*idx, indexing="ij")
    ii, jj, kk = (g.ravel() for g in grids)
    pos = np.zeros((ii.size, 3))
    for d, ind in enumerate((ii, jj, kk)):
        if d < mesh.ndim:
            pos[:, d] = mesh.centres[d][ind]
    return pos, (ii, jj, kk)


def fill_callback(W, mesh, axis, side, callback, t, kind, params, cache):
    """Fill one side from ``callback(centres, t) -> (rho, velocity (m, 3), p)``."""
    key = (axis, side)
    if key not in cache:
        cache[key] = ghost_centres(mesh, axis, side)
    pos, (ii, jj, kk) = cache[key]
    rho, vel, p = callback(pos, t)
    rho = np.ascontiguousarray(rho, dtype=np.float64).reshape(-1)
    p = np.ascontiguousarray(p, dtype=np.float64).reshape(-1)
    vel = np.asarray(vel, dtype=np.float64).reshape(rho.size, -1)
    e = specific_energy_array(kind, params, rho, p)
    nd = mesh.ndim
    W[0, ii, jj, kk] = rho
    for d in range(nd):
        W[1 + d, ii, jj, kk] = vel[:, d] if d < vel.shape[1] else 0.0
    W[nd + 1, ii, jj, kk] = rho * e
