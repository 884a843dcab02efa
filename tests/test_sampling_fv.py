"""Sampling of the FV solvers and the 1D reference (``sample``, ``owns``).

References: linear fields, which multilinear interpolation in cell centres and linear
reconstruction with an exact least-squares gradient reproduce to round-off; uniform states;
the rotation of the radial velocity into x, y, z by hand; the cell values of ``fields``.
"""
import fipy
import numpy as np
import pytest

from hybrid_uwx.eos import IDEAL_GAS, STIFFENED_GAS, ideal_gas_params, stiffened_gas_params
from hybrid_uwx.fv import FVSolver, UnstructuredFVSolver, box_mesh, from_fipy, line_mesh
from hybrid_uwx.fv.eos_bridge import sound_speed_array
from hybrid_uwx.fv.mesh import StructuredMesh, stretched_edges
from hybrid_uwx.reference.spherical1d import SphericalCharge1D

GAMMA = 1.4
NAMES = ("pressure", "density", "velocity", "internal_energy", "sound_speed", "material")
# linear fields f(q) = f0 + grad . q in solver coordinates q (at most 3 of them)
RHO = (1.0, np.array([0.3, -0.2, 0.1]))
P = (2.0, np.array([0.5, 0.25, -0.4]))
E = (5.0, np.array([-1.0, 0.7, 0.3]))
VELOCITY = [(0.1, np.array([0.2, 0.05, -0.1])), (-0.05, np.array([0.1, -0.2, 0.15])),
            (0.02, np.array([-0.1, 0.1, 0.2]))]


def _linear(field, q):
    f0, grad = field
    return f0 + q @ grad[:q.shape[1]]


def _structured_mesh(name):
    if name == "planar1d":
        return StructuredMesh("planar", [stretched_edges(-1.0, 1.0, 23, 1.04)])
    if name == "planar2d":
        return StructuredMesh("planar", [stretched_edges(-1.0, 1.0, 17, 1.05),
                                         stretched_edges(0.0, 2.0, 13, 0.97)])
    if name == "planar3d":
        return box_mesh([(-1.0, 1.0), (0.0, 1.0), (-0.5, 0.5)], [9, 8, 7],
                        ratios=[1.05, 1.0, 0.95])
    if name == "axisymmetric":
        return box_mesh([(0.0, 1.0), (-1.0, 1.0)], [15, 19], geometry="axisymmetric",
                        ratios=[1.03, 1.0])
    return line_mesh(0.0, 1.0, 31, geometry=name, ratio=1.02)


def _physical_points(coords, geometry, rng):
    """(m, 3) points with the given solver coordinates (m, ndim), at random azimuths."""
    m = len(coords)
    if geometry == "planar":
        points = rng.uniform(-3.0, 3.0, (m, 3))  # the coordinates beyond ndim are ignored
        points[:, :coords.shape[1]] = coords
        return points
    if geometry == "axisymmetric":
        phi = rng.uniform(0.0, 2.0 * np.pi, m)
        return np.stack([coords[:, 0] * np.cos(phi), coords[:, 1],
                         coords[:, 0] * np.sin(phi)], axis=1)
    direction = rng.normal(size=(m, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    return coords[:, :1] * direction


def _cartesian(points, geometry, u_mesh):
    """Velocity in x, y, z from the solver-axis components, written out per geometry."""
    if geometry == "planar":
        out = np.zeros((len(points), 3))
        out[:, :u_mesh.shape[1]] = u_mesh
        return out
    if geometry == "axisymmetric":
        r = np.hypot(points[:, 0], points[:, 2])
        return np.stack([u_mesh[:, 0] * points[:, 0] / r, u_mesh[:, 1],
                         u_mesh[:, 0] * points[:, 2] / r], axis=1)
    return u_mesh[:, :1] * points / np.linalg.norm(points, axis=1)[:, None]


def _linear_state(q, ndim, energy_linear):
    """rho, u (m, ndim) and p of the linear fields at solver coordinates q; with
    ``energy_linear`` e is the linear field and p = (gamma - 1) rho e, else p is."""
    rho = _linear(RHO, q)
    u = np.stack([_linear(VELOCITY[d], q) for d in range(ndim)], axis=1)
    p = (GAMMA - 1.0) * rho * _linear(E, q) if energy_linear else _linear(P, q)
    return rho, u, p


def _check(got, expected):
    scale = np.max(np.abs(expected))
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12 * scale)


@pytest.mark.parametrize("name", ["planar1d", "planar2d", "planar3d", "axisymmetric",
                                  "spherical", "cylindrical"])
@pytest.mark.parametrize("energy_linear", [False, True])
def test_structured_sample_is_exact_for_linear_fields(name, energy_linear):
    """Every channel is multilinear in its own cell values: with rho, u, p linear the
    density, velocity and pressure come back exactly, with rho, u, e linear the energy."""
    rng = np.random.default_rng(3)
    mesh = _structured_mesh(name)
    nd = mesh.ndim
    centres = mesh.cell_positions()[:, :nd]
    rho, u, p = _linear_state(centres, nd, energy_linear)
    solver = FVSolver(mesh, IDEAL_GAS, ideal_gas_params(GAMMA), rho, u, p)
    lo = [mesh.centres[d][mesh.lo[d]] for d in range(nd)]
    hi = [mesh.centres[d][mesh.hi[d] - 1] for d in range(nd)]
    q = rng.uniform(lo, hi, (300, nd))
    q[:nd + 1] = np.array(hi)  # corners of the interpolation range
    if mesh.geometry != "planar":
        q[:, 0] = np.maximum(q[:, 0], 1e-3)  # off the axis: the radial direction is defined
    points = _physical_points(q, mesh.geometry, rng)
    got = solver.sample(points, NAMES)
    rho_q, u_q, p_q = _linear_state(q, nd, energy_linear)
    _check(got["density"], rho_q)
    _check(got["velocity"], _cartesian(points, mesh.geometry, u_q))
    if energy_linear:
        _check(got["internal_energy"], _linear(E, q))
    else:
        _check(got["pressure"], p_q)
    assert got["material"].dtype == np.int64 and np.all(got["material"] == 0)
    for name_ in ("pressure", "density", "internal_energy", "sound_speed"):
        assert got[name_].shape == (300,) and got[name_].dtype == np.float64
    assert got["velocity"].shape == (300, 3)


@pytest.mark.parametrize("name", ["planar2d", "planar3d", "axisymmetric", "spherical"])
def test_structured_sample_at_cell_centres_equals_fields_and_probe_is_its_pressure(name):
    rng = np.random.default_rng(5)
    mesh = _structured_mesh(name)
    n = mesh.n_cells
    vel = rng.normal(0.0, 3.0, (n, mesh.ndim))
    solver = FVSolver(mesh, STIFFENED_GAS, stiffened_gas_params(), 1000.0 + rng.random(n),
                      vel, 1e5 + 1e7 * rng.random(n), material=2)
    fields = solver.fields()
    pos = fields["position"]
    got = solver.sample(pos, NAMES)  # positions (r, 0, 0) and (r, z, 0) map to themselves
    for key in ("pressure", "density", "internal_energy"):
        assert np.array_equal(got[key], fields[key])
    np.testing.assert_allclose(got["velocity"], fields["velocity"], rtol=1e-15, atol=1e-15)
    rho, _, _, e = solver.primitive_fields()
    np.testing.assert_allclose(got["sound_speed"],
                               sound_speed_array(solver.kind, solver.params, rho, e),
                               rtol=1e-15)
    assert np.all(got["material"] == 2) and np.all(fields["material"] == 2)
    samples = rng.uniform(-0.5, 2.5, (50, 3))
    assert np.array_equal(solver.probe(samples), solver.sample(samples)["pressure"])


@pytest.mark.parametrize("name", ["planar1d", "planar2d", "planar3d", "axisymmetric",
                                  "spherical"])
def test_structured_uniform_state_is_sampled_exactly_up_to_and_beyond_the_boundaries(name):
    rng = np.random.default_rng(11)
    mesh = _structured_mesh(name)
    n = mesh.n_cells
    u0 = np.array([3.0, -2.0, 1.0])[:mesh.ndim]
    if mesh.geometry != "planar":
        u0 = np.zeros(mesh.ndim)  # a uniform radial velocity is not a uniform field
    solver = FVSolver(mesh, STIFFENED_GAS, stiffened_gas_params(), np.full(n, 1000.0),
                      np.tile(u0, (n, 1)), np.full(n, 2e5))
    points = rng.uniform(-2.0, 2.5, (400, 3))
    edges = [e for e in mesh.edges]
    points[0, :mesh.ndim] = [e[0] for e in edges]
    points[1, :mesh.ndim] = [e[-1] for e in edges]
    got = solver.sample(points, NAMES)
    cell = solver.fields()
    for key in ("pressure", "density", "internal_energy"):
        assert np.all(got[key] == cell[key][0])
    expected_u = np.zeros(3)
    expected_u[:mesh.ndim] = u0
    assert np.all(got["velocity"] == expected_u)
    assert np.all(got["sound_speed"] == got["sound_speed"][0])


def test_velocity_rotation_in_axisymmetric_and_radial_meshes():
    """u_r along (x, 0, z)/hypot(x, z) and u_z along y; u_r along x/|x| for radial meshes;
    no radial part on the axis or at the origin."""
    axi = box_mesh([(0.0, 1.0), (-1.0, 1.0)], [10, 12], geometry="axisymmetric")
    n = axi.n_cells
    solver = FVSolver(axi, IDEAL_GAS, ideal_gas_params(), np.ones(n),
                      np.tile([2.0, -3.0], (n, 1)), np.ones(n))
    points = np.array([[0.3, 0.2, 0.4], [0.0, 0.1, 0.5], [-0.5, -0.3, 0.0], [0.0, 0.4, 0.0]])
    u = solver.sample(points, ("velocity",))["velocity"]
    np.testing.assert_allclose(u, [[2.0 * 0.6, -3.0, 2.0 * 0.8], [0.0, -3.0, 2.0],
                                   [-2.0, -3.0, 0.0], [0.0, -3.0, 0.0]], rtol=1e-14,
                               atol=1e-14)
    sph = line_mesh(0.0, 1.0, 20, geometry="spherical")
    solver = FVSolver(sph, IDEAL_GAS, ideal_gas_params(), np.ones(20), np.full((20, 1), 5.0),
                      np.ones(20))
    points = np.array([[0.3, 0.0, 0.4], [0.0, -0.6, 0.0], [0.0, 0.0, 0.0]])
    u = solver.sample(points, ("velocity",))["velocity"]
    np.testing.assert_allclose(u, [[3.0, 0.0, 4.0], [0.0, -5.0, 0.0], [0.0, 0.0, 0.0]],
                               rtol=1e-14, atol=1e-14)


def test_structured_owns_inside_outside_and_inactive_points():
    mesh = box_mesh([(0.0, 1.0), (0.0, 2.0)], [10, 20])
    n = mesh.n_cells
    solver = FVSolver(mesh, IDEAL_GAS, ideal_gas_params(), np.ones(n), np.zeros((n, 2)),
                      np.ones(n))
    points = np.array([[0.55, 1.05, 7.0],   # inside (z is not a coordinate of a 2D mesh)
                       [0.0, 0.0, 0.0],     # on the boundary: inside
                       [1.0, 2.0, 0.0],
                       [-0.01, 1.0, 0.0],   # outside
                       [0.5, 2.01, 0.0],
                       [0.95, 0.05, 0.0]])  # in cell (9, 0), deactivated below
    assert solver.owns(points).tolist() == [True, True, True, False, False, True]
    solver.active[9, 0, 0] = False
    assert solver.owns(points).tolist() == [True, True, True, False, False, False]
    solver.active.reshape(-1)[5 * 20 + 10] = False  # cell (5, 10) by its index in fields()
    assert not solver.owns(points[:1])[0]

    axi = box_mesh([(0.0, 1.0), (-1.0, 1.0)], [10, 20], geometry="axisymmetric")
    solver = FVSolver(axi, IDEAL_GAS, ideal_gas_params(), np.ones(200), np.zeros((200, 2)),
                      np.ones(200))
    points = np.array([[0.6, 0.5, 0.7], [0.6, 0.5, 0.9], [0.0, -1.0, 0.0], [0.1, 1.2, 0.0]])
    assert solver.owns(points).tolist() == [True, False, True, False]
    shell = line_mesh(0.2, 1.0, 16, geometry="spherical")
    solver = FVSolver(shell, IDEAL_GAS, ideal_gas_params(), np.ones(16), np.zeros((16, 1)),
                      np.ones(16))
    points = np.array([[0.1, 0.0, 0.0], [0.3, 0.3, 0.3], [0.6, 0.6, 0.6]])
    assert solver.owns(points).tolist() == [False, True, False]


def test_unknown_names_and_bad_points_are_refused():
    mesh = line_mesh(0.0, 1.0, 8)
    solver = FVSolver(mesh, IDEAL_GAS, ideal_gas_params(), np.ones(8), np.zeros((8, 1)),
                      np.ones(8))
    with pytest.raises(ValueError, match="temperature"):
        solver.sample(np.zeros((1, 3)), ("temperature",))
    with pytest.raises(ValueError, match="shape"):
        solver.sample(np.zeros((4, 2)))


# ---- unstructured ----------------------------------------------------------------------------
def _fipy_mesh(name):
    if name == "grid1d":
        return fipy.Grid1D(dx=np.linspace(0.03, 0.06, 24)), "planar"
    if name == "grid2d":
        return fipy.Grid2D(dx=0.1, dy=0.08, nx=12, ny=14), "planar"
    if name == "grid3d":
        return fipy.Grid3D(dx=0.1, dy=0.12, dz=0.09, nx=7, ny=6, nz=8), "planar"
    if name == "tri2d":
        return fipy.Tri2D(dx=0.1, dy=0.1, nx=10, ny=10), "planar"
    if name == "cylindrical2d":
        return fipy.CylindricalGrid2D(dx=0.05, dy=0.1, nx=14, ny=12), "axisymmetric"
    return fipy.SphericalGrid1D(dx=0.04, nx=25), "spherical"


def _linear_unstructured(name, limiter):
    """Ideal-gas solver on a FiPy mesh with rho, u, p linear at the cell centres."""
    fmesh, geometry = _fipy_mesh(name)
    mesh = from_fipy(fmesh)
    rho, u, p = _linear_state(mesh.cell_centres[:, :mesh.dim], mesh.dim, False)
    return UnstructuredFVSolver(mesh, IDEAL_GAS, ideal_gas_params(GAMMA), rho, u, p,
                                limiter=limiter), geometry


@pytest.mark.parametrize("name", ["grid1d", "grid2d", "grid3d", "cylindrical2d",
                                  "spherical1d"])
@pytest.mark.parametrize("limiter", ["barth_jespersen", "venkatakrishnan", "first_order"])
def test_unstructured_sample_is_exact_for_linear_fields(name, limiter):
    """Ideal gas with rho, u, p linear: rho e = p/(gamma - 1) is linear too, so the linear
    reconstruction of (rho, u, rho e) in the holding cell is exact (Barth-Jespersen leaves
    the gradient alone away from exterior faces on these grids, whatever the solver's
    limiter) and p, e, c follow."""
    rng = np.random.default_rng(13)
    solver, geometry = _linear_unstructured(name, limiter)
    mesh = solver.mesh
    nd = mesh.dim
    # the interior: more than one boundary cell from the exterior faces
    lo = mesh.face_centres[:, :nd].min(axis=0)
    hi = mesh.face_centres[:, :nd].max(axis=0)
    widths = np.abs(mesh.face_centres[mesh.face_cells[:, 1] < 0, :nd]
                    - mesh.cell_centres[mesh.face_cells[mesh.face_cells[:, 1] < 0, 0], :nd])
    margin = 2.5 * widths.max(axis=0)
    q = rng.uniform(lo + margin, hi - margin, (200, nd))
    points = _physical_points(q, geometry, rng)
    assert solver.owns(points).all()
    got = solver.sample(points, NAMES)
    rho_q, u_q, p_q = _linear_state(q, nd, False)
    _check(got["density"], rho_q)
    _check(got["pressure"], p_q)
    _check(got["internal_energy"], p_q / ((GAMMA - 1.0) * rho_q))
    _check(got["sound_speed"], np.sqrt(GAMMA * p_q / rho_q))
    _check(got["velocity"], _cartesian(points, geometry, u_q))
    assert got["material"].dtype == np.int64 and np.all(got["material"] == 0)


def test_unstructured_sample_on_triangles_is_first_order():
    """On FiPy's crossed triangles Barth-Jespersen clips even a linear field: the samples
    are exact at the centroids and within half a cell's variation of the field elsewhere."""
    rng = np.random.default_rng(23)
    solver, _ = _linear_unstructured("tri2d", "barth_jespersen")
    q = rng.uniform(0.05, 0.95, (400, 2))
    points = np.zeros((400, 3))
    points[:, :2] = q
    got = solver.sample(points, ("density",))["density"]
    h = 0.1 / np.sqrt(2.0)  # the largest centroid-to-vertex distance of these triangles
    error = np.abs(got - _linear(RHO, q))
    assert error.max() < 0.5 * np.linalg.norm(RHO[1][:2]) * h
    at_centres = solver.sample(solver.mesh.cell_centres, ("density",))["density"]
    np.testing.assert_allclose(at_centres, solver.U[:, 0], rtol=1e-15)


@pytest.mark.parametrize("name", ["grid2d", "tri2d", "cylindrical2d", "spherical1d"])
def test_unstructured_uniform_state_is_sampled_exactly_everywhere(name):
    rng = np.random.default_rng(17)
    fmesh, geometry = _fipy_mesh(name)
    mesh = from_fipy(fmesh)
    n = mesh.n_cells
    u0 = np.zeros(3) if geometry != "planar" else np.array([1.0, -2.0, 0.0])
    solver = UnstructuredFVSolver(mesh, STIFFENED_GAS, stiffened_gas_params(),
                                  np.full(n, 1000.0), np.tile(u0, (n, 1)), np.full(n, 3e5),
                                  material=4)
    points = rng.uniform(-0.3, 1.8, (300, 3))
    got = solver.sample(points, NAMES)
    cell = solver.fields()
    for key in ("pressure", "density", "internal_energy", "sound_speed"):
        assert np.all(got[key] == got[key][0])
    for key in ("pressure", "density", "internal_energy"):
        # fields() forms e = E/rho - |u|^2/2, the solver (and its samples) (E - rho |u|^2/2)/rho
        np.testing.assert_allclose(got[key], cell[key][0], rtol=1e-15)
    assert np.all(got["velocity"] == u0)
    assert np.all(got["material"] == 4)


def test_unstructured_owns_and_velocity_rotation():
    mesh = from_fipy(fipy.Grid2D(dx=0.1, dy=0.1, nx=10, ny=5))
    solver = UnstructuredFVSolver(mesh, IDEAL_GAS, ideal_gas_params(), np.ones(50),
                                  np.zeros((50, 3)), np.ones(50))
    points = np.array([[0.55, 0.25, 3.0], [0.0, 0.0, 0.0], [1.0, 0.5, 0.0],
                       [1.01, 0.2, 0.0], [0.5, -0.01, 0.0], [-3.0, 7.0, 0.0]])
    assert solver.owns(points).tolist() == [True, True, True, False, False, False]
    tri = from_fipy(fipy.Tri2D(dx=0.1, dy=0.1, nx=6, ny=6))
    solver = UnstructuredFVSolver(tri, IDEAL_GAS, ideal_gas_params(), np.ones(tri.n_cells),
                                  np.zeros((tri.n_cells, 3)), np.ones(tri.n_cells))
    inside = np.random.default_rng(1).uniform(0.001, 0.599, (500, 3))
    assert solver.owns(inside).all()
    assert not solver.owns(inside + [0.6, 0.0, 0.0]).any()

    axi = from_fipy(fipy.CylindricalGrid2D(dx=0.1, dy=0.1, nx=5, ny=10))
    n = axi.n_cells
    solver = UnstructuredFVSolver(axi, IDEAL_GAS, ideal_gas_params(), np.ones(n),
                                  np.tile([2.0, -3.0, 0.0], (n, 1)), np.ones(n))
    points = np.array([[0.18, 0.2, 0.24], [0.0, 0.5, 0.0], [0.3, 0.5, 0.45]])
    r = np.hypot(0.3, 0.45)  # outside r = 0.5: the nearest cell's average
    np.testing.assert_allclose(solver.sample(points, ("velocity",))["velocity"],
                               [[1.2, -3.0, 1.6], [0.0, -3.0, 0.0],
                                [2.0 * 0.3 / r, -3.0, 2.0 * 0.45 / r]], rtol=1e-14)
    assert solver.owns(points).tolist() == [True, True, False]


# ---- 1D reference ----------------------------------------------------------------------------
def test_reference_sample_is_linear_between_cell_centres_and_nodes():
    rng = np.random.default_rng(19)
    solver = SphericalCharge1D(n_cells=200, outer_radius=0.3)
    for _ in range(30):
        solver.advance(solver.stable_dt())
    radii = np.concatenate(([0.0, 1e-5, 0.3, 0.35], rng.uniform(0.0, 0.3, 200)))
    direction = rng.normal(size=(len(radii), 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    points = radii[:, None] * direction
    got = solver.sample(points, NAMES)
    np.testing.assert_allclose(got["pressure"], solver.probe_radii(radii), rtol=1e-13)
    f = solver.fields()
    centres = f["position"][:, 0]
    for key in ("density", "internal_energy", "pressure"):
        np.testing.assert_allclose(got[key], np.interp(radii, centres, f[key]), rtol=1e-14)
    u_r = np.interp(radii, solver.radius, solver.velocity)
    np.testing.assert_allclose(got["velocity"], u_r[:, None] * direction, rtol=1e-14,
                               atol=1e-14 * np.abs(u_r).max())
    assert np.all(got["velocity"][0] == 0.0)
    cell = np.minimum(np.searchsorted(solver.radius, radii, side="right") - 1,
                      solver.n_items - 1)
    assert got["material"].dtype == np.int64
    assert np.array_equal(got["material"], solver.material[cell])
    assert solver.owns(points).tolist() == (radii <= solver.radius[-1]).tolist()
    assert not solver.owns(np.array([[0.0, 0.31, 0.0]]))[0]
