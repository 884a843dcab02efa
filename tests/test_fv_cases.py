"""The finite-volume cases run through the common driver like every other solver."""
import numpy as np

import hybrid_uwx
from hybrid_uwx.cases.shocktube_fv import density_error
from hybrid_uwx.fv.shocktube import make_shocktube


def test_shocktube_case_through_the_driver_matches_the_exact_solution(tmp_path):
    for preset in ("sod", "water"):
        case = hybrid_uwx.load_case("shocktube-fv", {"preset": preset, "n_cells": 200,
                                                     "checkpoint_every_s": 0.0})
        summary = hybrid_uwx.run(case, out=tmp_path / preset, quiet=True)
        assert summary["t_end"] == case["t_end"]
        # the scheme is first order at discontinuities: the L1 error of a 200-cell run is a
        # fraction of the density jump times a few cells' width
        tube = make_shocktube(preset, 200)
        exact = tube.exact(np.linspace(0.0, 1.0, 2001), case["t_end"])["density"]
        jump = exact.max() - exact.min()
        error = density_error(case, tmp_path / preset)
        print(preset, "L1 density error", error)
        assert error < 5.0 * jump / 200
        assert summary["conservation"]["mass_rel_error"] < 1e-12


def test_shocktube_case_on_a_fipy_grid_matches_the_structured_run(tmp_path):
    """``--set mesh=fipy``: the face-loop solver on FiPy's Grid1D, through the driver; its
    L1 density error against the exact solution is that of the structured MUSCL run
    (same cells) within 25 %."""
    errors = {}
    for mesh in ("structured", "fipy"):
        case = hybrid_uwx.load_case("shocktube-fv", {"preset": "sod", "n_cells": 200,
                                                     "mesh": mesh, "checkpoint_every_s": 0.0})
        hybrid_uwx.run(case, out=tmp_path / mesh, quiet=True)
        errors[mesh] = density_error(case, tmp_path / mesh)
    print("L1 density errors", errors)
    assert 0.8 < errors["fipy"] / errors["structured"] < 1.25
