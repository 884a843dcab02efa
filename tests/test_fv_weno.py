"""The WENO5-Z reconstruction with SSP-RK3 (``limiter="weno5"``, ``time_scheme="rk3"``): the
acceptance of the MUSCL schemes (shock tubes against the exact Riemann solution, contact,
rest state) and the orders a fifth-order reconstruction with a third-order time scheme
should show on smooth waves, against their exact solutions."""
import numpy as np
import pytest

from hybrid_uwx.eos import IDEAL_GAS, ideal_gas_params
from hybrid_uwx.fv import Boundary, FVSolver, box_mesh, line_mesh
from hybrid_uwx.fv.shocktube import make_shocktube
from test_fv_geometry import (MATERIALS, MESHES, _simple_wave, rest_solver,
                              spherical_pulse_error)
from test_fv_shocktube import RESOLUTIONS, _observed_order, assert_contact_within_one_percent

WENO = {"limiter": "weno5", "time_scheme": "rk3"}


def _tube(preset, n, **kw):
    case = make_shocktube(preset, n)
    s = case.solver
    rho, vel, p, _ = s.primitive_fields()
    solver = FVSolver(s.mesh, s.kind, s.params, rho, vel, p, boundaries=s.boundaries, **kw)
    solver.run(case.t_end)
    return case, solver.fields()


@pytest.mark.parametrize("preset", ["sod", "water"])
def test_weno_shock_tube_converges_stays_positive_and_beats_mc(preset):
    errors = []
    for n in RESOLUTIONS:
        case, f = _tube(preset, n, **WENO)
        x = f["position"][:, 0]
        errors.append(np.mean(np.abs(f["density"] - case.exact(x)["density"])))
        assert f["density"].min() > 0.0 and f["pressure"].min() > 0.0
    order = _observed_order(RESOLUTIONS, errors)
    case, f = _tube(preset, RESOLUTIONS[2])
    x = f["position"][:, 0]
    mc = np.mean(np.abs(f["density"] - case.exact(x)["density"]))
    print(f"weno5-rk3 {preset}: L1(rho) {errors}, order {order:.3f}; mc-rk2 at "
          f"{RESOLUTIONS[2]}: {mc:.3e}")
    assert order >= 0.8
    assert errors[2] < mc


@pytest.mark.parametrize("preset", ["sod", "water"])
def test_weno_no_oscillation_above_one_percent_at_contact(preset):
    case, f = _tube(preset, 400, **WENO)
    assert_contact_within_one_percent(case, f)


def _cell_averages(f, edges, points=5):
    """Gauss-Legendre averages over each cell of f(x) -> tuple of arrays."""
    nodes, weights = np.polynomial.legendre.leggauss(points)
    mid = 0.5 * (edges[1:] + edges[:-1])
    half = 0.5 * (edges[1:] - edges[:-1])
    values = [f(mid + half * z) for z in nodes]
    return tuple(sum(0.5 * w * v[k] for w, v in zip(weights, values))
                 for k in range(len(values[0])))


def test_weno_smooth_simple_wave_converges_at_third_order():
    """A simple wave before it steepens (``test_fv_geometry._simple_wave``), started from
    and compared with exact cell averages (point values would cap the order at two): the
    time scheme's third order at a fixed Courant number bounds the observed order.  The
    wave is narrow enough (tails of 2e-15 at the ends) that the outflow faces add nothing."""
    gamma, amplitude, centre, width, t_end = 1.4, 0.05, 0.35, 0.06, 0.3

    def conserved(t):
        def f(x):
            rho, u, p = _simple_wave(x, t, 1.0, gamma, amplitude, centre, width)
            return rho, rho * u, p / (gamma - 1.0) + 0.5 * rho * u * u
        return f

    cells = (50, 100, 200, 400)
    errors = []
    for n in cells:
        mesh = line_mesh(0.0, 1.0, n)
        rho, u, p = _simple_wave(mesh.cell_positions()[:, 0], 0.0, 1.0, gamma, amplitude,
                                 centre, width)
        bcs = {(0, 0): Boundary("outflow"), (0, 1): Boundary("outflow")}
        solver = FVSolver(mesh, IDEAL_GAS, ideal_gas_params(gamma), rho, u[:, None], p,
                          boundaries=bcs, cfl=0.5, **WENO)
        inner = mesh.interior(solver.U)
        for v, average in enumerate(_cell_averages(conserved(0.0), mesh.edges[0])):
            inner[v] = average.reshape(inner[v].shape)
        solver.run(t_end)
        rho_exact = _cell_averages(conserved(t_end), mesh.edges[0])[0]
        errors.append(np.mean(np.abs(mesh.interior(solver.U)[0].ravel() - rho_exact)))
    order = _observed_order(cells, errors)
    print(f"weno5-rk3 simple wave: L1 {errors} order {order:.3f}")
    assert order >= 2.8


def test_weno_spherical_acoustic_pulse_converges_at_second_order():
    """The geometric source (cell-centre pressure on the area difference) is second order:
    so is the spherical scheme, with a smaller error than MUSCL at the same cells
    (``test_fv_geometry.spherical_pulse_error``)."""
    cells = (100, 200, 400)
    errors = [spherical_pulse_error(n, cfl=0.5, **WENO) for n in cells]
    order = _observed_order(cells, errors)
    mc = spherical_pulse_error(cells[0], cfl=0.5)
    print(f"weno5-rk3 spherical pulse: L1(p) {errors} order {order:.3f}; mc-rk2 {mc:.3e}")
    assert order >= 1.8
    assert errors[0] < mc


@pytest.mark.parametrize("mesh_name", sorted(MESHES))
def test_weno_uniform_state_at_rest_stays_exactly_at_rest(mesh_name):
    """The reconstruction works on differences from the cell's own state: a uniform state
    has faces equal to the cells, and the well-balanced source keeps it exact."""
    mesh, solver = rest_solver(mesh_name, sorted(MATERIALS)[0], **WENO)
    before = solver.get_state()["U"].copy()
    for _ in range(10):
        solver.advance(solver.stable_dt())
    assert np.array_equal(mesh.interior(solver.get_state()["U"]), mesh.interior(before))


def test_weno_with_the_split_scheme_is_refused():
    mesh = line_mesh(0.0, 1.0, 10)
    with pytest.raises(ValueError, match="weno5"):
        FVSolver(mesh, IDEAL_GAS, ideal_gas_params(), np.ones(10), np.zeros((10, 1)),
                 np.ones(10), limiter="weno5", time_scheme="hancock")


@pytest.mark.parametrize("geometry, scheme", [("planar", {}), ("axisymmetric", WENO),
                                              ("spherical", {"time_scheme": "hancock"})])
def test_outflow_through_the_outer_faces_closes_the_mass_and_energy_budget(geometry,
                                                                           scheme):
    """A blast leaving through non-reflecting faces: the grid's content falls by percents,
    content plus the time-integrated outflow (``FVSolver.outflow``) stays constant to
    round-off, whichever time scheme weights the stages."""
    if geometry == "spherical":
        mesh = line_mesh(0.0, 1.0, 80, geometry="spherical")
    else:
        mesh = box_mesh([(0, 1), (0, 1)], [32, 36], geometry=geometry)
    kind, params = IDEAL_GAS, ideal_gas_params()
    pos = mesh.cell_positions()
    r = np.linalg.norm(pos, axis=1)
    n = mesh.n_cells
    bump = 1.0 / (1.0 + np.exp((r - 0.3) / 0.03))
    far = Boundary("nonreflecting", state=(1.0, (0, 0, 0), 1.0))
    bcs = {(a, 1): far for a in range(mesh.ndim)}
    bcs[(0, 0)] = Boundary("symmetry")
    if mesh.ndim > 1:
        bcs[(1, 0)] = far
    solver = FVSolver(mesh, kind, params, 1.0 + bump, np.zeros((n, 3)), 1.0 + 4.0 * bump,
                      boundaries=bcs, **scheme)
    start = solver.diagnostics()
    solver.run(0.8)
    end = solver.diagnostics()
    assert abs(end["mass"] / start["mass"] - 1.0) > 1e-3
    for name in ("accounted_mass", "accounted_energy"):
        assert abs(end[name] / start[name] - 1.0) < 1e-12
