"""Fused FV sweeps: the fused SSP-RK2 step equals the unfused reference loops, and the split
MUSCL-Hancock scheme meets the same acceptance as SSP-RK2 (order, contact, rest state)."""
import numpy as np
import pytest

from hybrid_uwx.eos import IDEAL_GAS, ideal_gas_params
from hybrid_uwx.eos.core import MIE_GRUNEISEN, mie_gruneisen_params
from hybrid_uwx.fv import Boundary, FVSolver, box_mesh, line_mesh
from hybrid_uwx.fv.shocktube import make_shocktube
from fv_reference_loop import ReferenceLoop
from test_fv_geometry import (MATERIALS, MESHES, _simple_wave, rest_solver,
                              spherical_pulse_error)
from test_fv_shocktube import RESOLUTIONS, _observed_order, assert_contact_within_one_percent


def _blast(mesh, kind, params, rho0, p0, **kw):
    """A smooth-edged over-pressure blob at rest in the middle of the mesh."""
    pos = mesh.cell_positions()
    centre = np.array([0.5 * (e[0] + e[-1]) for e in mesh.edges] + [0.0] * (3 - mesh.ndim))
    if mesh.geometry != "planar":
        centre[0] = 0.0
    r = np.linalg.norm(pos - centre, axis=1)
    bump = 1.0 / (1.0 + np.exp((r - 0.25) / 0.02))
    n = mesh.n_cells
    bcs = {(a, s): Boundary("outflow") for a in range(mesh.ndim) for s in (0, 1)}
    if mesh.geometry != "planar":
        bcs[(0, 0)] = Boundary("symmetry")
    return FVSolver(mesh, kind, params, rho0 * (1.0 + 0.5 * bump), np.zeros((n, 3)),
                    p0 * (1.0 + 4.0 * bump), boundaries=bcs, **kw)


# the 3D and Mie-Gruneisen variants compile their own kernels (minutes on a cold cache):
# in the slow set
@pytest.mark.parametrize("characteristic", [True, False])
@pytest.mark.parametrize("case", ["planar2d", "axisymmetric",
                                  pytest.param("planar3d", marks=pytest.mark.slow),
                                  pytest.param("mie_gruneisen1d", marks=pytest.mark.slow)])
def test_fused_rk2_step_equals_reference_loops(case, characteristic):
    """Same scheme, other loop order: equal to round-off (characteristic limiting differs by
    the finite-difference EOS derivatives of the reference, ~1e-7 relative in the slopes)."""
    if case == "mie_gruneisen1d":
        mesh, kind, params, rho0, p0 = (line_mesh(0.0, 1.0, 80, geometry="spherical"),
                                        MIE_GRUNEISEN, mie_gruneisen_params(), 1000.0, 1e5)
        p0 = 1e8
    else:
        mesh = {"planar2d": box_mesh([(0, 1), (0, 1)], [24, 20]),
                "axisymmetric": box_mesh([(0, 1), (0, 1)], [20, 24], geometry="axisymmetric"),
                "planar3d": box_mesh([(0, 1)] * 3, [10, 11, 12])}[case]
        kind, params, rho0, p0 = IDEAL_GAS, ideal_gas_params(), 1.0, 1.0
    fused = _blast(mesh, kind, params, rho0, p0, characteristic=characteristic)
    ref = _blast(mesh, kind, params, rho0, p0, characteristic=characteristic)
    reference = ReferenceLoop(ref)
    for _ in range(6):
        dt = fused.stable_dt()
        fused.advance(dt)
        reference.advance(dt)
    scale = np.max(np.abs(ref.U), axis=(1, 2, 3))[:, None, None, None]
    err = np.max(np.abs(mesh.interior(fused.U - ref.U) / scale))
    assert err < (1e-8 if characteristic else 1e-13)


@pytest.mark.parametrize("preset", ["sod", "water"])
def test_hancock_shock_tube_converges_at_order_08_and_stays_positive(preset):
    errors = []
    for n in RESOLUTIONS:
        case = make_shocktube(preset, n, cfl=0.9)
        s = case.solver
        rho, vel, p, _ = s.primitive_fields()
        solver = FVSolver(s.mesh, s.kind, s.params, rho, vel, p, boundaries=s.boundaries,
                          cfl=0.9, time_scheme="hancock")
        solver.run(case.t_end)
        f = solver.fields()
        x = f["position"][:, 0]
        errors.append(np.mean(np.abs(f["density"] - case.exact(x)["density"])))
        assert f["density"].min() > 0.0 and f["pressure"].min() > 0.0
    order = _observed_order(RESOLUTIONS, errors)
    print(f"hancock {preset}: L1(rho) {errors}, order {order:.3f}")
    assert order >= 0.8


@pytest.mark.parametrize("preset", ["sod", "water"])
def test_hancock_no_oscillation_above_one_percent_at_contact(preset):
    case = make_shocktube(preset, 400)
    s = case.solver
    rho, vel, p, _ = s.primitive_fields()
    solver = FVSolver(s.mesh, s.kind, s.params, rho, vel, p, boundaries=s.boundaries,
                      cfl=0.9, time_scheme="hancock")
    solver.run(case.t_end)
    assert_contact_within_one_percent(case, solver.fields())


def test_hancock_smooth_simple_wave_converges_at_second_order():
    gamma, amplitude, centre, width, t_end = 1.4, 0.05, 0.35, 0.1, 0.3
    cells = (100, 200, 400, 800)
    errors = []
    for n in cells:
        mesh = line_mesh(0.0, 1.0, n)
        x = mesh.cell_positions()[:, 0]
        rho, u, p = _simple_wave(x, 0.0, 1.0, gamma, amplitude, centre, width)
        bcs = {(0, 0): Boundary("outflow"), (0, 1): Boundary("outflow")}
        solver = FVSolver(mesh, IDEAL_GAS, ideal_gas_params(gamma), rho, u[:, None], p,
                          boundaries=bcs, cfl=0.8, time_scheme="hancock")
        solver.run(t_end)
        rho_exact, _, _ = _simple_wave(x, t_end, 1.0, gamma, amplitude, centre, width)
        errors.append(np.mean(np.abs(solver.fields()["density"] - rho_exact)))
    order = _observed_order(cells, errors)
    print(f"hancock simple wave: L1 {errors} order {order:.3f}")
    assert order >= 1.8


def test_hancock_spherical_acoustic_pulse_converges_at_second_order():
    """As the SSP-RK2 test in test_fv_geometry: the predictor carries the 2 u/r terms."""
    cells = (200, 400, 800)
    errors = [spherical_pulse_error(n, cfl=0.8, time_scheme="hancock") for n in cells]
    order = _observed_order(cells, errors)
    print(f"hancock spherical pulse: L1(p) {errors} order {order:.3f}")
    assert order >= 1.8


# every mesh with the first material by default, the other materials in the slow set
@pytest.mark.parametrize("mesh_name", sorted(MESHES))
@pytest.mark.parametrize("material", [m if k == 0 else pytest.param(m, marks=pytest.mark.slow)
                                      for k, m in enumerate(sorted(MATERIALS))])
def test_hancock_uniform_state_at_rest_stays_exactly_at_rest(mesh_name, material):
    mesh, solver = rest_solver(mesh_name, material, time_scheme="hancock")
    before = solver.get_state()["U"].copy()
    for _ in range(10):
        solver.advance(solver.stable_dt())
    assert np.array_equal(mesh.interior(solver.get_state()["U"]), mesh.interior(before))


def test_hancock_resume_from_state_is_bit_for_bit():
    """The sweep order alternates with the step count, which the state carries."""
    mesh = box_mesh([(0, 1), (0, 1)], [20, 16])
    a = _blast(mesh, IDEAL_GAS, ideal_gas_params(), 1.0, 1.0, time_scheme="hancock")
    for _ in range(3):
        a.advance(a.stable_dt())
    state = a.get_state()
    b = _blast(mesh, IDEAL_GAS, ideal_gas_params(), 1.0, 1.0, time_scheme="hancock")
    b.set_state(state)
    for _ in range(3):
        a.advance(a.stable_dt())
        b.advance(b.stable_dt())
    assert np.array_equal(a.U, b.U)
