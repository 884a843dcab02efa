"""Every solver satisfies the protocol the loop and the couplers rely on
(``core.protocol.Solver``), and its ``sample`` answers every quantity of
``SAMPLE_NAMES`` with the stated shapes and types, and ``owns`` with a mask."""
import numpy as np
import pytest

import hybrid_uwx
from hybrid_uwx.core.protocol import SAMPLE_NAMES, Solver

CASES = {
    "SPH 2D with walls": ("hydrostatic-2d", ["dx=0.05"]),
    "SPH 3D octant": ("undex-3d", ["dx=0.008", "domain=ball", "size=0.2",
                                    "sponge_width=0.016", "gauge_standoffs=3,"]),
    "SPH (r, z)": ("undex-axisym", ["dx=0.005", "size=0.34", "sponge_width=0.02",
                                    "gauge_standoffs=7,"]),
    "SPH open channel": ("channel-2d", []),
    "FV structured": ("shocktube-fv", ["n_cells=50"]),
    "FV unstructured (FiPy mesh)": ("shocktube-fv", ["n_cells=50", "mesh=fipy"]),
    "FV far field (r, z)": ("undex-far-fv", ["dx=0.004"]),
    "1D spherical reference": ("undex-1d", ["dx=0.001"]),
}


@pytest.mark.parametrize("label", list(CASES))
def test_every_solver_satisfies_the_protocol_and_samples_every_quantity(label):
    name, overrides = CASES[label]
    solver, gauges = hybrid_uwx.load_case(name, overrides).build()
    assert isinstance(solver, Solver)
    points = np.array(list(gauges.values()) or [[0.1, 0.1, 0.0]], dtype=float)
    points = np.concatenate([points, points * 0.5])
    out = solver.sample(points, SAMPLE_NAMES)
    assert list(out) == list(SAMPLE_NAMES)
    m = points.shape[0]
    for quantity in SAMPLE_NAMES:
        shape = (m, 3) if quantity == "velocity" else (m,)
        assert out[quantity].shape == shape, quantity
    assert out["material"].dtype.kind == "i"
    assert out["pressure"].dtype == np.float64
    mask = solver.owns(points)
    assert mask.shape == (m,) and mask.dtype == bool
