"""The time integrators converge at their order in dt (self-convergence: same particles,
time steps halved, the finest run standing in for the exact-in-time solution of the
semi-discrete equations): the two-stage predictor-corrector at second order, the classic
Runge-Kutta scheme at fourth."""
import numpy as np
import pytest

import hybrid_uwx
from hybrid_uwx.io.fields import read_fields


def final_pressure(tmp_path, scheme, cfl):
    case = hybrid_uwx.load_case("acoustic-pulse", {"dim": 1, "dx": 0.008, "cfl": cfl,
                                                   "time_scheme": scheme, "t_end": 8e-5,
                                                   "checkpoint_every_s": 0.0})
    out = tmp_path / f"{scheme}_cfl{cfl}"
    hybrid_uwx.run(case, out=out, quiet=True)
    t, f = read_fields(out / "fields.xdmf")[-1]
    order = np.argsort(f["position"][:, 0])
    return f["pressure"][order]


@pytest.mark.parametrize("scheme, cfls, reference_cfl, least_order", [
    ("verlet", [0.4, 0.2, 0.1], 0.025, 1.8),
    ("rk4", [0.8, 0.4, 0.2], 0.05, 3.6),
])
def test_time_integrator_converges_at_its_order(tmp_path, scheme, cfls, reference_cfl,
                                                least_order):
    reference = final_pressure(tmp_path, scheme, reference_cfl)
    errors = [np.sqrt(np.mean((final_pressure(tmp_path, scheme, c) - reference) ** 2))
              for c in cfls]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print(scheme, "errors", errors, "orders", orders)
    assert np.all(orders > least_order), (errors, orders)
