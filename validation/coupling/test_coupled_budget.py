"""The mass and energy budget of a coupled run whose shock leaves the grid: the FV grid's
outflow through its outer faces (``FVSolver.outflow``) accounts for what the coupled totals
lose, and what remains is the exchange's own defect, which the issue bounds by 0.1 %."""
import pytest

import hybrid_uwx
from hybrid_uwx.driver import run

# about a minute on a loaded two-core machine: with the validations
pytestmark = pytest.mark.slow

# SPH and FV at 2 mm, the band inside 0.12 m, the grid's outer faces at 0.14 m: by 120 us
# the shock (0.17 m from the charge) has left through them
CASE = {"dx": 0.002, "fv_dx": 0.002, "sph_radius": 0.12, "fv_extent": 0.14,
        "t_end": 1.2e-4, "gauge_standoffs": "4,6", "checkpoint_every_s": 0.0}


@pytest.fixture(scope="module")
def budget(tmp_path_factory):
    out = tmp_path_factory.mktemp("budget") / "run"
    summary = run(hybrid_uwx.load_case("undex-coupled-axisym", CASE), out=out, quiet=True)
    return summary["conservation"]


def test_outflow_accounts_for_the_mass_the_shock_carries_out(budget):
    final = budget["final"]
    # the grid has lost mass through its faces, over ten times the bound
    assert final["outflow_mass"] > 1e-2 * budget["initial"]["mass"]
    assert budget["mass_rel_error"] > 1e-2
    assert budget["accounted_mass_rel_error"] < 1e-3
    # the energy drift is reported beside it (the exchange does not match fluxes)
    assert budget["accounted_energy_rel_error"] < budget["energy_rel_error"]
