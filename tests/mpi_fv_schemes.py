"""Run under ``mpiexec -n N python tests/mpi_fv_schemes.py`` by ``test_mpi_fv.py``: every
time scheme and reconstruction of the structured FV solver on a 2D planar grid (a periodic
axis, a wall, a non-reflecting far field; 3D too), decomposed over the ranks, against the
same solver on the root alone.  Prints one JSON line: per configuration the largest
relative difference of the fields, the gauge samples and the checkpoint state, and of the
conserved totals."""
import json
import sys

import numpy as np

from hybrid_uwx.core.loop import run_to
from hybrid_uwx.eos import IDEAL_GAS, ideal_gas_params
from hybrid_uwx.fv.boundary import Boundary
from hybrid_uwx.fv.mesh import box_mesh
from hybrid_uwx.fv.solver import FVSolver
from hybrid_uwx.parallel import run_on_ranks
from hybrid_uwx.parallel.split import distribute

SCHEMES = {"rk2-mc": dict(time_scheme="rk2", limiter="mc"),
           "rk3-weno5": dict(time_scheme="rk3", limiter="weno5"),
           "hancock-vanleer": dict(time_scheme="hancock", limiter="vanleer")}
AMBIENT = (1.0, (0.0, 0.0, 0.0), 1.0)


def pulse(cells, options):
    """An off-centre pressure pulse with a cross flow on [0, 1]^ndim, ideal gas 1.4."""
    ndim = len(cells)
    mesh = box_mesh([(0.0, 1.0)] * ndim, cells)
    x = mesh.cell_positions()
    r2 = ((x[:, :ndim] - np.array([0.3, 0.6, 0.45][:ndim])) ** 2).sum(axis=1)
    rho = 1.0 + 0.5 * np.exp(-r2 / 0.01)
    p = 1.0 + 2.0 * np.exp(-r2 / 0.01)
    vel = np.zeros((len(x), ndim))
    vel[:, 0] = 0.3
    bcs = {(0, 0): Boundary("periodic"), (0, 1): Boundary("periodic"),
           (1, 0): Boundary("wall"), (1, 1): Boundary("nonreflecting", state=AMBIENT)}
    if ndim == 3:
        bcs.update({(2, 0): Boundary("symmetry"), (2, 1): Boundary("outflow")})
    return FVSolver(mesh, IDEAL_GAS, ideal_gas_params(1.4), rho, vel, p, boundaries=bcs,
                    cfl=0.4, **options)


def _relative(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(a)), 1e-300))


def compare(cells, options, t_end):
    """Largest relative differences between one process and the blocks (module docstring)."""
    alone = pulse(cells, options)
    shared = distribute(pulse(cells, options), "pulse")
    run_to(alone, t_end)
    run_to(shared, t_end)
    points = np.random.default_rng(1).uniform(-0.05, 1.05, (40, 3))
    points[:4, :2] = [[0.5, 0.5], [1.0 / 3.0, 0.5], [0.5, 2.0 / 3.0], [0.0, 1.0]]
    fields = max(_relative(alone.fields()[k], shared.fields()[k])
                 for k in ("density", "pressure", "velocity", "internal_energy"))
    names = ("pressure", "density", "velocity", "sound_speed")
    gauges = max(_relative(alone.sample(points, names)[k], shared.sample(points, names)[k])
                 for k in names)
    state = _relative(alone.get_state()["U"], shared.get_state()["U"])
    d1, d2 = alone.diagnostics(), shared.diagnostics()
    totals = max(abs(d1[k] - d2[k]) / max(abs(d1[k]), 1e-300)
                 for k in ("mass", "energy", "accounted_mass", "accounted_energy"))
    return {"fields": fields, "gauges": gauges, "state": state, "totals": totals,
            "steps": shared.block._steps, "time_equal": alone.time == shared.time}


def main():
    result = {name: compare((24, 18), options, 0.08) for name, options in SCHEMES.items()}
    result["3d-rk2"] = compare((9, 12, 6), SCHEMES["rk2-mc"], 0.05)
    print("RESULT " + json.dumps(result))
    sys.stdout.flush()


if __name__ == "__main__":
    run_on_ranks(main)
