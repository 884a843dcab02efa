"""The face-based FV solver on FiPy meshes (hybrid_uwx.fv.fipy_mesh, hybrid_uwx.fv.unstructured).

References are independent of the code under test: exact geometry of the cells, the exact
Riemann solution (hybrid_uwx.reference.riemann), the rest state, conservation, and the linear
acoustics solution of a spherical pulse, r p'(r, t) = [(r - ct) f(r - ct) + (r + ct) f(r + ct)]/2
with f extended evenly (d'Alembert for r p').
"""
import shutil

import numpy as np
import pytest

import fipy

from hybrid_uwx.eos import (IDEAL_GAS, STIFFENED_GAS, ideal_gas_params,  # noqa: E402
                            stiffened_gas_params)
from hybrid_uwx.fv import UnstructuredFVSolver, from_fipy  # noqa: E402
from hybrid_uwx.fv.boundary import Boundary  # noqa: E402
from hybrid_uwx.fv.shocktube import make_shocktube  # noqa: E402
from hybrid_uwx.reference.riemann import Side, solution  # noqa: E402

SOD_LEFT = Side(1.0, 0.0, 1.0, 1.4)
SOD_RIGHT = Side(0.125, 0.0, 0.1, 1.4)
OUTFLOW_X = {"left": Boundary("outflow"), "right": Boundary("outflow")}


def _observed_order(cells, errors):
    """Least-squares slope of log(error) against log(1/cells)."""
    return np.polyfit(np.log(1.0 / np.asarray(cells, dtype=float)), np.log(errors), 1)[0]


def _sod_solver(mesh, boundaries=OUTFLOW_X, **kw):
    """Sod's tube along x (interface x = 0.5) on any mesh."""
    fm = from_fipy(mesh)
    x = fm.cell_centres[:, 0]
    left = x < 0.5
    n = fm.n_cells
    return UnstructuredFVSolver(fm, IDEAL_GAS, ideal_gas_params(1.4),
                                np.where(left, 1.0, 0.125), np.zeros(n),
                                np.where(left, 1.0, 0.1), boundaries=boundaries, **kw)


def _sod_l1(solver):
    """Volume-weighted mean |rho - rho_exact| at t = 0.2 (the tube has unit length, so this is
    the L1 norm along x)."""
    f = solver.fields()
    exact = solution(SOD_LEFT, SOD_RIGHT, f["position"][:, 0], 0.2, 0.5)["density"]
    w = solver.mesh.cell_volumes
    return float(np.sum(np.abs(f["density"] - exact) * w) / np.sum(w)), f


# ---- geometry ---------------------------------------------------------------------------
def test_fipy_measures_are_the_exact_cell_geometry():
    """Volumes, areas and the hoop term sum_f A_f n_f against the analytic values per radian
    (r dr dz, r_f dz) and per steradian ((r+^3 - r-^3)/3, r_f^2); normals unit and outward."""
    dr, dz = 0.1, 0.25
    axi = from_fipy(fipy.CylindricalGrid2D(nx=5, ny=3, dx=dr, dy=dz))
    r = axi.cell_centres[:, 0]
    assert axi.geometry == "axisymmetric"
    np.testing.assert_allclose(axi.cell_volumes, ((r + dr / 2) ** 2 - (r - dr / 2) ** 2) / 2 * dz,
                               rtol=1e-14)
    np.testing.assert_allclose(axi.face_sum[:, 0], dr * dz, rtol=1e-13)   # hoop term dr dz
    np.testing.assert_allclose(axi.face_sum[:, 1:], 0.0, atol=1e-16)
    sph = from_fipy(fipy.SphericalGrid1D(dx=[0.1, 0.3, 0.2]))
    edges = np.array([0.0, 0.1, 0.4, 0.6])
    np.testing.assert_allclose(sph.cell_volumes, np.diff(edges ** 3) / 3, rtol=1e-14)
    np.testing.assert_allclose(sph.face_sum[:, 0], np.diff(edges ** 2), rtol=1e-14)
    for mesh in (fipy.Grid2D(nx=3, ny=2), fipy.Grid3D(nx=2, ny=2, nz=2), fipy.Tri2D(nx=3, ny=2)):
        fm = from_fipy(mesh)
        np.testing.assert_allclose(np.linalg.norm(fm.face_normals, axis=1), 1.0, rtol=1e-15)
        out = np.einsum("fi,fi->f", fm.face_normals,
                        fm.face_centres - fm.cell_centres[fm.face_cells[:, 0]])
        assert np.all(out > 0.0)
        np.testing.assert_allclose(fm.face_sum, 0.0, atol=1e-14)  # closed planar cells
        # every interior face twice in the cell -> faces table, every exterior face once
        counts = np.bincount(fm.cell_faces, minlength=fm.n_faces)
        np.testing.assert_array_equal(counts, np.where(fm.face_cells[:, 1] >= 0, 2, 1))
    grid = from_fipy(fipy.Grid2D(nx=4, ny=3, dx=0.5, dy=0.2))
    np.testing.assert_allclose(grid.cell_volumes, 0.1, rtol=1e-15)
    assert grid.group_names == ("left", "right", "bottom", "top")
    np.testing.assert_allclose(grid.face_centres[grid.group_faces("top"), 1], 0.6, rtol=1e-15)


def test_user_predicate_groups_take_faces_from_fipy_sets():
    fm = from_fipy(fipy.Grid2D(nx=4, ny=2, dx=0.25, dy=0.5),
                   groups={"inlet": lambda x: (x[:, 0] < 1e-12) & (x[:, 1] < 0.5)})
    inlet = fm.group_faces("inlet")
    assert inlet.size == 1 and fm.face_centres[inlet[0], 1] == 0.25
    assert fm.group_faces("left").size == 1


# ---- Sod ----------------------------------------------------------------------------------
RESOLUTIONS = (100, 200, 400, 800)


# (left, right) states, material and end time of the two shock tubes of issue 5: Sod's and
# the stiffened-gas water column of Saurel & Abgrall (1999), interface at 0.7, 1e9 | 1e5 Pa
TUBES = {
    "sod": (SOD_LEFT, SOD_RIGHT, 0.5, 0.2, IDEAL_GAS, ideal_gas_params(1.4)),
    "water": (Side(1000.0, 0.0, 1.0e9, 4.4, 6.0e8), Side(1000.0, 0.0, 1.0e5, 4.4, 6.0e8), 0.7,
              1.0e-4, STIFFENED_GAS, stiffened_gas_params(4.4, 6.0e8)),
}


@pytest.mark.parametrize("preset", sorted(TUBES))
def test_shock_tube_on_fipy_grid1d_converges_at_order_08_and_stays_positive(preset):
    left, right, x0, t_end, kind, params = TUBES[preset]
    errors = []
    for n in RESOLUTIONS:
        fm = from_fipy(fipy.Grid1D(nx=n, dx=1.0 / n))
        x = fm.cell_centres[:, 0]
        is_left = x < x0
        solver = UnstructuredFVSolver(fm, kind, params,
                                      np.where(is_left, left.density, right.density),
                                      np.zeros(n), np.where(is_left, left.pressure, right.pressure),
                                      boundaries=OUTFLOW_X)
        solver.run(t_end)
        f = solver.fields()
        exact = solution(left, right, x, t_end, x0)["density"]
        errors.append(float(np.mean(np.abs(f["density"] - exact))))
        assert f["density"].min() > 0.0 and f["pressure"].min() > 0.0
    order = _observed_order(RESOLUTIONS, errors)
    print(f"{preset} on Grid1D: L1(rho) {errors}, observed order {order:.3f}")
    assert order >= 0.8


def test_sod_on_fipy_grid1d_matches_the_structured_solver():
    """Both are second-order MUSCL-type schemes with MC-type limiting (Barth-Jespersen on a
    uniform line is the MC limiter of central differences), so at each resolution their errors
    against the exact solution should be the same size: within a factor 1.25."""
    for n in (100, 400):
        solver = _sod_solver(fipy.Grid1D(nx=n, dx=1.0 / n))
        solver.run(0.2)
        ours, _ = _sod_l1(solver)
        case = make_shocktube("sod", n)
        case.solver.run(case.t_end)
        f = case.solver.fields()
        x = f["position"][:, 0]
        theirs = float(np.mean(np.abs(f["density"] - case.exact(x)["density"])))
        print(f"n = {n}: L1 FiPy-mesh solver {ours:.4e}, structured solver {theirs:.4e}")
        assert 0.8 <= ours / theirs <= 1.25


def test_plane_sod_on_grid2d_is_the_1d_solution_in_every_row():
    """With the same time steps, every row of a Grid2D tube (walls above and below) equals the
    Grid1D solution (the y-faces carry no net flux), which the tests above hold to the exact
    solution."""
    n, ny = 100, 3
    one = _sod_solver(fipy.Grid1D(nx=n, dx=1.0 / n))
    two = _sod_solver(fipy.Grid2D(nx=n, ny=ny, dx=1.0 / n, dy=1.0 / n))
    while one.time < 0.2 * (1 - 1e-14):
        dt = min(one.stable_dt(), 0.2 - one.time)
        one.advance(dt)
        two.advance(dt)
    rho1 = one.fields()["density"]
    f2 = two.fields()
    rho2 = f2["density"].reshape(ny, n)   # FiPy numbers cells x fastest
    np.testing.assert_allclose(rho2, np.broadcast_to(rho1, (ny, n)), rtol=1e-12, atol=0)
    assert np.abs(f2["velocity"][:, 1]).max() <= 1e-12


def test_sod_on_triangles_converges():
    """Tri2D (each square cut into four triangles): normals at 45 degrees, three neighbours
    per cell; a tube along x with walls above and below converges to the 1D solution."""
    cells = (40, 80, 160)
    errors = []
    for n in cells:
        solver = _sod_solver(fipy.Tri2D(nx=n, ny=1, dx=1.0 / n, dy=1.0 / n))
        solver.run(0.2)
        err, f = _sod_l1(solver)
        errors.append(err)
        assert f["density"].min() > 0.0 and f["pressure"].min() > 0.0
    order = _observed_order(cells, errors)
    print(f"Sod on Tri2D: L1(rho) {errors}, observed order {order:.3f}")
    assert order >= 0.8


# ---- rest state ---------------------------------------------------------------------------
REST_MESHES = {
    "Grid2D": lambda: fipy.Grid2D(nx=8, ny=6, dx=0.1, dy=0.07),
    "Grid3D": lambda: fipy.Grid3D(nx=4, ny=3, nz=5, dx=0.1, dy=0.2, dz=0.3),
    "CylindricalGrid2D": lambda: fipy.CylindricalGrid2D(nx=8, ny=6, dx=0.1, dy=0.07),
    "CylindricalGrid2D-stretched": lambda: fipy.CylindricalGrid2D(
        dx=[0.01, 0.02, 0.04, 0.08], dy=[0.05, 0.1, 0.05]),
    "CylindricalGrid1D": lambda: fipy.CylindricalGrid1D(nx=10, dx=0.1),
    "SphericalGrid1D": lambda: fipy.SphericalGrid1D(nx=10, dx=0.1),
    "SphericalGrid1D-stretched": lambda: fipy.SphericalGrid1D(dx=[0.1, 0.2, 0.3, 0.5]),
    "Tri2D": lambda: fipy.Tri2D(nx=5, ny=4, dx=0.1, dy=0.1),
}


@pytest.mark.parametrize("boundary", ["wall", "nonreflecting"])
@pytest.mark.parametrize("name", sorted(REST_MESHES))
def test_uniform_state_at_rest_stays_at_rest(name, boundary):
    """Water (stiffened gas) at 1e5 Pa at rest, 20 steps: velocity and pressure change by
    round-off at most, in every cell (including those next to the axis r = 0)."""
    fm = from_fipy(REST_MESHES[name]())
    n = fm.n_cells
    rho0, p0 = 1000.0, 1.0e5
    bcs = {g: Boundary(boundary, state=(rho0, (0.0, 0.0, 0.0), p0)) for g in fm.group_names}
    solver = UnstructuredFVSolver(fm, STIFFENED_GAS, stiffened_gas_params(), np.full(n, rho0),
                                  np.zeros(n), np.full(n, p0), boundaries=bcs)
    c0 = np.sqrt(4.4 * (p0 + 6.0e8) / rho0)
    for _ in range(20):
        solver.advance(solver.stable_dt())
    rho, vel, p, _ = solver.primitive_fields()
    assert np.abs(vel).max() <= 1e-13 * c0
    assert np.abs(p - p0).max() <= 1e-13 * (p0 + 6.0e8)
    assert np.abs(rho - rho0).max() <= 1e-13 * rho0


# ---- curved geometry: a spherical acoustic pulse -------------------------------------------
GAMMA, RHO0, P0 = 1.4, 1.0, 1.0
C0 = np.sqrt(GAMMA * P0 / RHO0)


def _pulse(r, sigma, amplitude=1e-4, r0=0.5):
    return amplitude * P0 * np.exp(-((r - r0) / sigma) ** 2)


def _pulse_exact(r, t, sigma):
    """Linear acoustics of a spherically symmetric pulse at rest (module docstring)."""
    a, b = r - C0 * t, r + C0 * t
    return (a * _pulse(np.abs(a), sigma) + b * _pulse(b, sigma)) / (2.0 * r)


def _pulse_error(mesh, radius, boundaries, sigma, limiter):
    """Volume-weighted L1 error of p' at c t = 0.25 (waves at r = 0.25 and 0.75)."""
    fm = from_fipy(mesh)
    r = radius(fm.cell_centres)
    dp = _pulse(r, sigma)
    solver = UnstructuredFVSolver(fm, IDEAL_GAS, ideal_gas_params(GAMMA), RHO0 + dp / C0 ** 2,
                                  np.zeros(fm.n_cells), P0 + dp, boundaries=boundaries,
                                  limiter=limiter)
    t_end = 0.25 / C0
    solver.run(t_end)
    err = np.abs(solver.fields()["pressure"] - P0 - _pulse_exact(r, t_end, sigma))
    return float(np.sum(err * fm.cell_volumes) / np.sum(fm.cell_volumes))


AMBIENT = Boundary("nonreflecting", state=(RHO0, (0.0, 0.0, 0.0), P0))


@pytest.mark.parametrize("limiter", ["barth_jespersen", "venkatakrishnan"])
@pytest.mark.parametrize("spacing", ["uniform", "alternating"])
def test_spherical_pulse_on_spherical_grid1d_is_second_order(spacing, limiter):
    """SphericalGrid1D, uniform and alternating 0.8/1.2 spacing (FiPy's non-uniform class,
    whose own volumes are 1.5x too large), against linear acoustics: order >= 1.8."""
    cells = (100, 200, 400)
    errors = []
    for n in cells:
        if spacing == "uniform":
            mesh = fipy.SphericalGrid1D(nx=n, dx=1.0 / n)
        else:
            mesh = fipy.SphericalGrid1D(dx=np.where(np.arange(n) % 2 == 0, 0.8, 1.2) / n)
        errors.append(_pulse_error(mesh, lambda c: c[:, 0],
                                   {"left": Boundary("wall"), "right": AMBIENT}, 0.05, limiter))
    order = _observed_order(cells, errors)
    print(f"spherical pulse ({spacing}, {limiter}): L1 {errors}, order {order:.3f}")
    assert order >= 1.8


def test_spherical_pulse_on_cylindrical_grid2d_is_second_order():
    """The same spherical pulse on an axisymmetric (r, z) CylindricalGrid2D, centred on the
    axis at z = 0 (symmetry plane): r p' follows linear acoustics in R = |(r, z)|, so the hoop
    source and the cells next to the axis are checked against an independent solution."""
    cells = (50, 100)
    errors = []
    for n in cells:
        mesh = fipy.CylindricalGrid2D(nx=n, ny=n, dx=1.0 / n, dy=1.0 / n)
        bcs = {"left": Boundary("wall"), "bottom": Boundary("symmetry"), "right": AMBIENT,
               "top": AMBIENT}
        errors.append(_pulse_error(mesh, lambda c: np.hypot(c[:, 0], c[:, 1]), bcs, 0.08,
                                   "barth_jespersen"))
    order = _observed_order(cells, errors)
    print(f"spherical pulse on (r, z): L1 {errors}, order {order:.3f}")
    assert order >= 1.8


def test_nonreflecting_boundary_passes_a_plane_pulse_at_normal_incidence():
    """A right-going simple acoustic wave (u' = p'/(rho c)) leaves through the far-field face;
    what is left in the tube is the reflection: below 2 % of the amplitude (issue 5)."""
    n, amplitude = 200, 1e-3
    fm = from_fipy(fipy.Grid1D(nx=n, dx=1.0 / n))
    x = fm.cell_centres[:, 0]
    dp = amplitude * P0 * np.exp(-((x - 0.7) / 0.05) ** 2)
    solver = UnstructuredFVSolver(fm, IDEAL_GAS, ideal_gas_params(GAMMA), RHO0 + dp / C0 ** 2,
                                  dp / (RHO0 * C0), P0 + dp,
                                  boundaries={"left": Boundary("wall"), "right": AMBIENT})
    solver.run(0.6 / C0)   # the pulse centre is 0.3 past the boundary: 6 widths out
    left_behind = np.abs(solver.fields()["pressure"] - P0).max()
    print(f"reflected {left_behind / (amplitude * P0):.2e} of the amplitude")
    assert left_behind <= 0.02 * amplitude * P0


# ---- protocol, conservation, callback ----------------------------------------------------------
def test_closed_box_conserves_mass_and_energy_and_restores_state():
    """Sod in a box of walls on triangles: mass and energy are sums of face fluxes that cancel
    pairwise, and walls carry no mass or energy flux; get_state/set_state continue bit for bit."""
    solver = _sod_solver(fipy.Tri2D(nx=20, ny=4, dx=0.05, dy=0.05), boundaries={})
    d0 = solver.diagnostics()
    for _ in range(10):
        solver.advance(solver.stable_dt())
    saved = solver.get_state()
    for _ in range(10):
        solver.advance(solver.stable_dt())
    d1 = solver.diagnostics()
    assert abs(d1["mass"] - d0["mass"]) <= 1e-14 * d0["mass"]
    assert abs(d1["energy"] - d0["energy"]) <= 1e-14 * d0["energy"]
    u_after = solver.U.copy()
    solver.set_state(saved)
    for _ in range(10):
        solver.advance(solver.stable_dt())
    np.testing.assert_array_equal(solver.U, u_after)
    assert solver.health() is None
    f = solver.fields()
    assert f["position"].shape == (solver.n_items, 3) and f["velocity"].shape == (solver.n_items, 3)


def test_callback_boundary_receives_face_centres_and_stage_times():
    """The SPH-FV seam: the callback is asked for the state at its group's face centres at
    both stage times; returning the interior state keeps a rest state at rest."""
    n, rho0, p0 = 20, 1.0, 1.0
    calls = []

    def callback(centres, t):
        calls.append((centres.copy(), t))
        m = centres.shape[0]
        return np.full(m, rho0), np.zeros((m, 3)), np.full(m, p0)

    solver = UnstructuredFVSolver(fipy.Grid1D(nx=n, dx=1.0 / n), IDEAL_GAS, ideal_gas_params(),
                                  np.full(n, rho0), np.zeros(n), np.full(n, p0),
                                  boundaries={"left": Boundary("callback", callback=callback),
                                              "right": Boundary("wall")})
    dt = solver.stable_dt()
    solver.advance(dt)
    assert [t for _, t in calls] == [0.0, dt]
    np.testing.assert_array_equal(calls[0][0], [[0.0, 0.0, 0.0]])
    assert np.abs(solver.primitive_fields()[1]).max() == 0.0
    np.testing.assert_allclose(solver.probe(np.array([[0.3, 0.0, 0.0]])), p0, rtol=1e-15)


def test_unknown_group_and_periodic_boundaries_are_refused():
    mesh = fipy.Grid1D(nx=4)
    args = (IDEAL_GAS, ideal_gas_params(), np.ones(4), np.zeros(4), np.ones(4))
    with pytest.raises(ValueError, match="unknown boundary groups"):
        UnstructuredFVSolver(mesh, *args, boundaries={"top": Boundary("wall")})
    with pytest.raises(ValueError, match="not supported"):
        UnstructuredFVSolver(mesh, *args, boundaries={"left": Boundary("periodic")})


# ---- Gmsh ---------------------------------------------------------------------------------------
GMSH_TUBE = """
h = {h};
Point(1) = {{0, 0, 0, h}}; Point(2) = {{1, 0, 0, h}};
Point(3) = {{1, 0.1, 0, h}}; Point(4) = {{0, 0.1, 0, h}};
Line(1) = {{1, 2}}; Line(2) = {{2, 3}}; Line(3) = {{3, 4}}; Line(4) = {{4, 1}};
Curve Loop(1) = {{1, 2, 3, 4}};
Plane Surface(1) = {{1}};
Physical Line("inlet") = {{4}};
Physical Line("outlet") = {{2}};
Physical Line("walls") = {{1, 3}};
Physical Surface("fluid") = {{1}};
"""


@pytest.mark.skipif(not shutil.which("gmsh"),
                    reason="no gmsh executable on PATH (FiPy's Gmsh2D needs it; `pip install "
                           "gmsh` provides one)")
def test_sod_on_an_unstructured_gmsh2d_mesh_converges():
    """A Gmsh triangulation of a 1 x 0.1 tube with physical boundary names: the named groups
    reach the solver, and the L1 density error converges at order >= 0.8."""
    sizes = (0.02, 0.01)
    errors = []
    for h in sizes:
        mesh = fipy.Gmsh2D(GMSH_TUBE.format(h=h))
        assert set(from_fipy(mesh).group_names) == {"inlet", "outlet", "walls"}
        solver = _sod_solver(mesh, boundaries={"inlet": Boundary("outflow"),
                                               "outlet": Boundary("outflow")})
        solver.run(0.2)
        err, f = _sod_l1(solver)
        errors.append(err)
        assert f["density"].min() > 0.0 and f["pressure"].min() > 0.0
    order = np.log(errors[0] / errors[1]) / np.log(sizes[0] / sizes[1])
    print(f"Sod on Gmsh2D: L1(rho) {errors}, observed order {order:.3f}")
    assert order >= 0.8


GMSH_BOX = """
h = 0.15;
Point(1) = {0, 0, 0, h}; Point(2) = {1, 0, 0, h}; Point(3) = {1, 1, 0, h}; Point(4) = {0, 1, 0, h};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
out[] = Extrude {0, 0, 0.5} { Surface{1}; };
Physical Surface("bottom") = {1};
Physical Surface("far") = {out[0], out[2], out[3], out[4], out[5]};
Physical Volume("fluid") = {out[1]};
"""


@pytest.mark.skipif(not shutil.which("gmsh"),
                    reason="no gmsh executable on PATH (FiPy's Gmsh3D needs it; `pip install "
                           "gmsh` provides one)")
def test_gmsh3d_tetrahedra_measure_the_box_and_keep_rest_at_rest():
    """Tetrahedra of a 1 x 1 x 0.5 box: volumes sum to 0.5, cells close, and water at rest with
    a wall below and the ambient far field elsewhere stays at rest."""
    fm = from_fipy(fipy.Gmsh3D(GMSH_BOX))
    assert set(fm.group_names) == {"bottom", "far"}
    np.testing.assert_allclose(fm.cell_volumes.sum(), 0.5, rtol=1e-12)
    np.testing.assert_allclose(fm.face_sum, 0.0, atol=1e-14)
    n, rho0, p0 = fm.n_cells, 1000.0, 1.0e5
    solver = UnstructuredFVSolver(
        fm, STIFFENED_GAS, stiffened_gas_params(), np.full(n, rho0), np.zeros(n),
        np.full(n, p0), boundaries={"far": Boundary("nonreflecting", state=(rho0, (0, 0, 0), p0))})
    for _ in range(10):
        solver.advance(solver.stable_dt())
    _, vel, p, _ = solver.primitive_fields()
    assert np.abs(vel).max() <= 1e-13 * 1700.0 and np.abs(p - p0).max() <= 1e-13 * 6.0e8
