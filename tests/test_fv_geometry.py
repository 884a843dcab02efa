"""FV geometry: well-balanced rest states in every geometry; smooth-flow convergence order."""
import numpy as np
import pytest

from hybrid_uwx.eos import (IDEAL_GAS, MIE_GRUNEISEN, STIFFENED_GAS, ideal_gas_params,
                            stiffened_gas_params)
from hybrid_uwx.eos.core import mie_gruneisen_params
from hybrid_uwx.fv import Boundary, FVSolver, box_mesh, line_mesh
from hybrid_uwx.fv.mesh import StructuredMesh, focused_edges

MESHES = {
    "planar1d": lambda: line_mesh(0.0, 1.0, 40),
    "planar1d_stretched": lambda: line_mesh(0.0, 1.0, 40, ratio=1.05),
    "cylindrical1d": lambda: line_mesh(0.0, 1.0, 40, geometry="cylindrical"),
    "spherical1d": lambda: line_mesh(0.0, 1.0, 40, geometry="spherical"),
    "spherical1d_stretched": lambda: line_mesh(0.0, 1.0, 40, geometry="spherical", ratio=1.04),
    "planar2d": lambda: box_mesh([(0, 1), (0, 2)], [12, 20]),
    "axisymmetric": lambda: box_mesh([(0, 1), (-1, 1)], [16, 20], geometry="axisymmetric"),
    "axisymmetric_stretched": lambda: box_mesh([(0, 1), (-1, 1)], [16, 20],
                                               geometry="axisymmetric", ratios=[1.1, 0.97]),
    "planar3d": lambda: box_mesh([(0, 1), (0, 1), (0, 1)], [8, 9, 10]),
    "planar3d_focused": lambda: StructuredMesh(
        "planar", [focused_edges(0.0, 1.0, 0.3, 0.6, 0.05, 1.2)] * 3),
    "axisymmetric_focused": lambda: StructuredMesh(
        "axisymmetric", [focused_edges(0.0, 1.0, 0.2, 0.5, 0.04, 1.1),
                         focused_edges(-1.0, 1.0, -0.3, 0.3, 0.05, 1.15)]),
}
MATERIALS = {
    "stiffened_water": (STIFFENED_GAS, stiffened_gas_params(), 1000.0, 1.0e5),
    "mie_gruneisen_water": (MIE_GRUNEISEN, mie_gruneisen_params(), 1000.0, 1.0e5),
    "ideal_gas": (IDEAL_GAS, ideal_gas_params(), 1.2, 1.0e5),
}


def rest_solver(mesh_name, material, **options):
    """(mesh, solver) of a uniform state at rest on ``MESHES[mesh_name]`` with wall,
    symmetry and non-reflecting sides (symmetry on the axis or centre)."""
    mesh = MESHES[mesh_name]()
    kind, params, rho0, p0 = MATERIALS[material]
    n = mesh.n_cells
    kinds = ["symmetry", "nonreflecting", "wall"]
    bcs = {}
    for axis in range(mesh.ndim):
        for side in (0, 1):
            k = kinds[(axis + side) % 3]
            if mesh.geometry != "planar" and axis == 0 and side == 0:
                k = "symmetry"  # the axis / centre
            bcs[(axis, side)] = Boundary(k, state=(rho0, (0, 0, 0), p0))
    return mesh, FVSolver(mesh, kind, params, np.full(n, rho0), np.zeros((n, 3)),
                          np.full(n, p0), boundaries=bcs, **options)


def spherical_pulse_error(n, t_end=0.3, **options):
    """L1 pressure error at t_end of the linear outgoing spherical wave from a potential
    phi = g(r - ct)/r on n cells of [0, 1]: p' = rho0 c g'/r, u = g'/r - g/r^2 (Lighthill
    1978, Waves in Fluids, section 1.11), amplitude 1e-5 so the nonlinear error (~1e-10)
    stays far below the discretisation error; ``options`` go to the solver."""
    gamma, rho0, c0 = 1.4, 1.0, 1.0
    p0 = rho0 * c0 ** 2 / gamma
    amp, r_c, w = 1e-5, 0.35, 0.1

    def g(s):
        return amp * w * np.exp(-((s - r_c) / w) ** 2)

    def dg(s):
        return -2.0 * (s - r_c) / w ** 2 * g(s)

    def exact(r, t):
        s = r - c0 * t
        dp = rho0 * c0 * dg(s) / r
        return rho0 + dp / c0 ** 2, dg(s) / r - g(s) / r ** 2, p0 + dp

    mesh = line_mesh(0.0, 1.0, n, geometry="spherical")
    r = mesh.cell_positions()[:, 0]
    rho, u, p = exact(r, 0.0)
    bcs = {(0, 0): Boundary("symmetry"), (0, 1): Boundary("outflow")}
    solver = FVSolver(mesh, IDEAL_GAS, ideal_gas_params(gamma), rho, u[:, None], p,
                      boundaries=bcs, **options)
    solver.run(t_end)
    return np.mean(np.abs(solver.fields()["pressure"] - exact(r, t_end)[2]))


@pytest.mark.parametrize("mesh_name", sorted(MESHES))
@pytest.mark.parametrize("material", sorted(MATERIALS))
def test_uniform_state_at_rest_stays_exactly_at_rest(mesh_name, material):
    """The well-balanced p dA/V source: no velocity appears, bit for bit, axis cells included,
    with wall, symmetry and non-reflecting sides."""
    mesh, solver = rest_solver(mesh_name, material)
    before = solver.get_state()["U"].copy()
    for _ in range(10):
        solver.advance(solver.stable_dt())
    after = solver.get_state()["U"]
    assert np.array_equal(mesh.interior(after), mesh.interior(before))
    assert np.all(solver.fields()["velocity"] == 0.0)


@pytest.mark.parametrize("lo, hi, fine_lo, fine_hi, dx, growth", [
    (0.0, 1.0, 0.3, 0.6, 0.05, 1.2),
    (0.0, 0.1533, 0.0487, 0.1046, 0.1533 / 77, 1.05),
    (-1.0, 2.0, -0.37, 1.41, 0.013, 1.03),
    (0.0, 1.0, 0.0, 0.5, 0.1, 1.1),   # band at the low end: one graded side
])
def test_focused_edges_keep_the_uniform_cells_on_the_band_and_grade_outside(
        lo, hi, fine_lo, fine_hi, dx, growth):
    """Band cells are exactly the uniform grid's cells of width dx from lo; the grid spans
    [lo, hi]; outside the band the widths change by at most ``growth`` per cell."""
    edges = focused_edges(lo, hi, fine_lo, fine_hi, dx, growth)
    widths = np.diff(edges)
    assert edges[0] == lo and edges[-1] == hi and np.all(widths > 0.0)
    uniform = lo + dx * np.arange(int((hi - lo) / dx) + 1)
    inside = edges[(edges >= fine_lo - dx) & (edges <= fine_hi + dx)]
    on_band = np.min(np.abs(inside[:, None] - uniform[None, :]), axis=1)
    assert np.all(on_band <= 1e-12 * (hi - lo))
    band = widths[(edges[:-1] >= fine_lo - dx) & (edges[1:] <= fine_hi + dx)]
    assert band.size >= int((fine_hi - fine_lo) / dx)
    assert np.allclose(band, dx, rtol=1e-9)
    ratio = widths[1:] / widths[:-1]
    assert np.all(ratio <= growth * (1 + 1e-9)) and np.all(ratio >= 1 / growth * (1 - 1e-9))


def _simple_wave(x, t, rho_a, gamma, amplitude, centre, width):
    """Exact right-going isentropic simple wave of an ideal gas (Riemann invariant
    u - 2c/(gamma-1) uniform; each density value moves at u + c; Courant & Friedrichs 1948,
    Landau & Lifshitz section 101): rho(x, t) = rho0(x0) with x = x0 + (u + c)(x0) t, solved
    by Newton on x0 (valid before the wave breaks)."""
    c_a = 1.0

    def initial(x0):
        rho = rho_a * (1.0 + amplitude * np.exp(-((x0 - centre) / width) ** 2))
        c = c_a * (rho / rho_a) ** (0.5 * (gamma - 1.0))
        return rho, c + 2.0 * (c - c_a) / (gamma - 1.0)

    x0 = x - c_a * t
    for _ in range(60):
        h = 1e-7
        _, s = initial(x0)
        _, s2 = initial(x0 + h)
        g = x0 + s * t - x
        x0 = x0 - g / (1.0 + (s2 - s) / h * t)
    rho, _ = initial(x0)
    c = c_a * (rho / rho_a) ** (0.5 * (gamma - 1.0))
    u = 2.0 * (c - c_a) / (gamma - 1.0)
    p = rho_a * c_a ** 2 / gamma * (rho / rho_a) ** gamma
    return rho, u, p


@pytest.mark.parametrize("stretch", [1.0, 1.003])
def test_smooth_simple_wave_converges_at_second_order(stretch):
    gamma, amplitude, centre, width, t_end = 1.4, 0.05, 0.35, 0.1, 0.3
    cells = (100, 200, 400, 800)
    errors = []
    for n in cells:
        # a smooth stretching: the per-cell ratio tends to 1 as the mesh is refined
        mesh = line_mesh(0.0, 1.0, n, ratio=stretch ** (100.0 / n))
        x = mesh.cell_positions()[:, 0]
        rho, u, p = _simple_wave(x, 0.0, 1.0, gamma, amplitude, centre, width)
        bcs = {(0, 0): Boundary("outflow"), (0, 1): Boundary("outflow")}
        solver = FVSolver(mesh, IDEAL_GAS, ideal_gas_params(gamma), rho, u[:, None], p,
                          boundaries=bcs, limiter="mc")
        solver.run(t_end)
        rho_exact, _, _ = _simple_wave(x, t_end, 1.0, gamma, amplitude, centre, width)
        vol = mesh.cell_volumes()
        errors.append(np.sum(np.abs(solver.fields()["density"] - rho_exact) * vol))
    order = np.polyfit(np.log(1.0 / np.asarray(cells)), np.log(errors), 1)[0]
    print(f"simple wave stretch {stretch}: L1 {errors} order {order:.3f}")
    assert order >= 1.8


def test_spherical_acoustic_pulse_converges_at_second_order():
    """The linear spherical wave of ``spherical_pulse_error``."""
    cells = (200, 400, 800)  # 20-80 cells per pulse width: the asymptotic range of MC
    errors = [spherical_pulse_error(n, limiter="mc") for n in cells]
    order = np.polyfit(np.log(1.0 / np.asarray(cells)), np.log(errors), 1)[0]
    print(f"spherical acoustic pulse: L1(p) {errors} order {order:.3f}")
    assert order >= 1.8
