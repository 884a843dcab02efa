"""Shock-tube setups with their exact solutions (``hybrid_uwx.reference.riemann``).

Presets:

* ``sod``: ideal gas gamma = 1.4 on [0, 1], interface 0.5, (rho, u, p) = (1, 0, 1) | (0.125,
  0, 0.1), t_end = 0.2 (Sod 1978).
* ``water``: stiffened-gas water gamma = 4.4, p_inf = 6e8 Pa (Saurel & Abgrall 1999) on
  [0, 1] m, interface 0.7 m as in their water-air tube, rho = 1000 kg/m^3 on both sides,
  p = 1e9 Pa | 1e5 Pa, t_end = 1e-4 s (the shock reaches x = 0.93 m, the rarefaction head
  x = 0.43 m).
"""
from dataclasses import dataclass
from typing import Callable

import numpy as np

from hybrid_uwx.eos import IDEAL_GAS, STIFFENED_GAS, ideal_gas_params, stiffened_gas_params
from hybrid_uwx.reference.riemann import Side, solution

from .boundary import Boundary
from .mesh import line_mesh
from .solver import FVSolver

PRESETS = {
    "sod": dict(kind=IDEAL_GAS, gamma=1.4, p_inf=0.0, left=(1.0, 0.0, 1.0),
                right=(0.125, 0.0, 0.1), x0=0.5, t_end=0.2),
    "water": dict(kind=STIFFENED_GAS, gamma=4.4, p_inf=6.0e8, left=(1000.0, 0.0, 1.0e9),
                  right=(1000.0, 0.0, 1.0e5), x0=0.7, t_end=1.0e-4),
}


@dataclass
class ShockTube:
    """A ready solver, its end time and the exact solution exact(x) -> dict at t_end."""

    solver: FVSolver
    t_end: float
    exact: Callable
    left: Side
    right: Side
    x0: float


def make_shocktube(preset, n_cells, limiter="mc", flux="hllc", cfl=0.5, length=1.0,
                   characteristic=True, mesh_source="structured"):
    """Shock tube ``preset`` ("sod" or "water") on n_cells uniform cells of [0, length].

    ``mesh_source`` "structured" runs ``FVSolver`` on our line mesh; "fipy" runs the
    face-loop ``UnstructuredFVSolver`` on a FiPy ``Grid1D`` (the same cells; ``limiter``
    then names an unstructured limiter, "mc"/"vanleer" mapping to Barth-Jespersen).
    Boundaries are zero-gradient outflow (the waves do not reach them by t_end)."""
    cfg = PRESETS[preset]
    gamma, p_inf = cfg["gamma"], cfg["p_inf"]
    params = (ideal_gas_params(gamma) if cfg["kind"] == IDEAL_GAS
              else stiffened_gas_params(gamma, p_inf))
    mesh = line_mesh(0.0, length, n_cells)
    x = mesh.cell_positions()[:, 0]
    left = Side(*cfg["left"], gamma=gamma, p_inf=p_inf)
    right = Side(*cfg["right"], gamma=gamma, p_inf=p_inf)
    x0 = cfg["x0"] * length
    is_left = x < x0
    rho = np.where(is_left, left.density, right.density)
    u = np.where(is_left, left.velocity, right.velocity)
    p = np.where(is_left, left.pressure, right.pressure)
    if mesh_source == "fipy":
        import fipy

        from .unstructured import UnstructuredFVSolver
        grid = fipy.Grid1D(nx=n_cells, dx=length / n_cells)
        face_limiter = {"mc": "barth_jespersen", "vanleer": "barth_jespersen",
                        "minmod": "barth_jespersen"}.get(limiter, limiter)
        solver = UnstructuredFVSolver(grid, cfg["kind"], params, rho, u[:, None], p,
                                      boundaries={"left": Boundary("outflow"),
                                                  "right": Boundary("outflow")},
                                      cfl=cfl, limiter=face_limiter, flux=flux)
    else:
        bcs = {(0, 0): Boundary("outflow"), (0, 1): Boundary("outflow")}
        solver = FVSolver(mesh, cfg["kind"], params, rho, u[:, None], p, boundaries=bcs,
                          cfl=cfl, limiter=limiter, flux=flux, characteristic=characteristic)
    t_end = cfg["t_end"] * length

    def exact(xq, t=t_end):
        return solution(left, right, xq, t, x0)

    return ShockTube(solver, t_end, exact, left, right, x0)
