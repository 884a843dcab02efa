"""Finite-volume shock tube on [0, 1] m; gauges sample the pressure at x = 0.25, 0.5, 0.75.

The exact stiffened-gas Riemann solution (hybrid_uwx.reference.riemann) is the reference;
summary.json gets the L1 density error against it at the end time."""
import numpy as np

from ..errors import UserError
from ..fv.shocktube import PRESETS, make_shocktube
from ..io.fields import read_fields


def check(case):
    v = case.values
    if v["n_cells"] > 0:
        v["dx"] = 1.0 / v["n_cells"]
    elif round(1.0 / v["dx"]) < 10:
        raise UserError(f"parameter 'dx' = {v['dx']:g} is too coarse: the tube needs at least 10 cells")
    if v["use_preset_time"]:
        v["t_end"] = PRESETS[v["preset"]]["t_end"]


def build(case):
    n = case["n_cells"] or int(round(1.0 / case["dx"]))
    tube = make_shocktube(case["preset"], n, limiter=case["limiter"], flux=case["flux"],
                          cfl=case["cfl"], mesh_source=case["mesh"])
    return tube.solver, {f"x{x:g}": (x, 0.0, 0.0) for x in (0.25, 0.5, 0.75)}


def density_error(case, run_dir):
    """L1 density error of the last frame of ``run_dir`` against the exact solution."""
    n = case["n_cells"] or int(round(1.0 / case["dx"]))
    tube = make_shocktube(case["preset"], n)
    t, f = read_fields(run_dir / "fields.xdmf")[-1]
    x = f["position"][:, 0]
    exact = tube.exact(x, t)
    return float(np.mean(np.abs(f["density"] - exact["density"])))
