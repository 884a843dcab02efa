"""The pieces of the two-phase bubble runs, each against an independent answer: the graded
lattice tiles its box, the colour-gradient normal of the gas interface is the circle's
radial direction, a free surface at the background pressure keeps water at rest, the
bubble record's volume is the ball's, and bad bubble parameters get one line and exit 2.
"""
import math
import subprocess
import sys

import numpy as np
import pytest

import hybrid_uwx
from hybrid_uwx.cases.bubble import GAS, WATER, graded_lattice
from hybrid_uwx.sph import shifting
from hybrid_uwx.sph.bubble_record import BubbleRecord, first_extrema
from hybrid_uwx.sph.neighbours import find_neighbours


def test_graded_lattice_tiles_its_box_with_spacing_doubling_at_each_radius():
    lo, hi, dx = [0.0, 0.0], [3.2, 3.2], 0.05
    radii = [1.0, 2.0]
    x, spacing = graded_lattice(lo, hi, dx, radii, np.zeros(2))
    # the cells' areas sum to the box's (no gap, no overlap)
    assert np.isclose((spacing ** 2).sum(), 3.2 * 3.2, rtol=1e-12)
    # no two cell centres closer than half the finer spacing of the two
    from scipy.spatial import cKDTree
    d, k = cKDTree(x).query(x, k=2)
    assert np.all(d[:, 1] >= 0.5 * np.minimum(spacing, spacing[k[:, 1]]) * 0.999)
    r = np.linalg.norm(x, axis=1)
    # cells of one level within one coarse cell's diagonal of its radius band
    assert np.all(r[spacing == dx] < radii[0] + 2 * dx * math.sqrt(2))
    assert np.all(r[spacing == 4 * dx] > radii[1] - 4 * dx * math.sqrt(2))
    assert set(np.unique(spacing)) == {dx, 2 * dx, 4 * dx}


def test_interface_normal_of_a_gas_disc_is_radial():
    dx = 0.02
    n = 60
    axis = (np.arange(n) + 0.5 - n / 2) * dx
    x2 = np.stack(np.meshgrid(axis, axis, indexing="ij"), -1).reshape(-1, 2)
    radius = 0.3
    colour = np.linalg.norm(x2, axis=1) >= radius      # water outside the gas disc
    h = np.full(x2.shape[0], 2.0 * dx)
    offsets, neighbours = find_neighbours(x2, h, x2, h)
    x3 = np.zeros((x2.shape[0], 3))
    x3[:, :2] = x2
    targets = np.arange(x2.shape[0])
    flag = np.zeros(x2.shape[0], dtype=np.bool_)
    normal = np.zeros((x2.shape[0], 3))
    shifting.interface_normals(targets, offsets, neighbours, x3, np.full(x2.shape[0], dx * dx),
                               h, colour, 2, flag, normal)
    r = np.linalg.norm(x2, axis=1)
    # flagged: exactly the water within the kernel support (2 h) of some gas particle
    assert not flag[~colour].any()
    assert flag[colour & (r < radius + 3.5 * dx)].all()
    assert not flag[r > radius + 4.0 * dx + 1e-12].any()
    radial = x2[flag] / r[flag, None]
    cos = (normal[flag, :2] * radial).sum(axis=1)
    # the colour gradient points out of the gas: within 10 degrees of radial on the first
    # two layers of water, 20 degrees out to the support's edge, where a water particle
    # reaches only a few gas cells of the lattice's staircase
    first = r[flag] < radius + 2.0 * dx
    print(f"least cos(normal, radial): first layers {cos[first].min():.4f}, all {cos.min():.4f}")
    assert cos[first].min() > math.cos(math.radians(10.0))
    assert cos.min() > math.cos(math.radians(20.0))


def test_free_surface_at_the_background_pressure_keeps_water_at_rest():
    """Gas and water at the ambient pressure in the bubble case's ball: nothing drives a
    flow, and the free surface at p_inf must not start one.  Without the background
    pressure in the pair sums the missing neighbours of a surface particle stand for
    p = 0, and p_inf pushes the surface out."""
    from hybrid_uwx.core.loop import run_to
    overrides = {"dx": 0.0556, "gas_pressure": 1.0e5, "gas_density": 1.2,
                 "domain_radius": 2.5, "level_radii": "", "t_end": 0.005, "output_dt": 0.0}
    speeds = []
    for background in (True, False):
        solver, _ = hybrid_uwx.load_case("bubble-free-axisym", overrides).build()
        if not background:
            solver.config.background_pressure = 0.0
        run_to(solver, overrides["t_end"], [])
        s = solver.particles
        water = s.material == WATER
        speeds.append(np.linalg.norm(s.velocity[water], axis=1).max())
        print(f"background {background}: {solver.step} steps, |u| <= {speeds[-1]:.3g} m/s, "
              f"|p - p_inf| <= {np.abs(s.pressure[water] - 1.0e5).max():.3g} Pa")
    # at rest to round-off, where the surface without the background moves at ~ p_inf t /
    # (rho h) (metres per second)
    assert speeds[0] < 1e-9
    assert speeds[1] > 0.1


def test_bubble_record_volume_of_the_initial_ball():
    # a weak bubble (R_max 1.7 R0), so that a small ball holds it
    case = hybrid_uwx.load_case("bubble-free-axisym", {"dx": 0.0278, "level_radii": "",
                                                       "gas_pressure": 3.0e5,
                                                       "domain_radius": 2.5})
    solver, _ = case.build()
    record = BubbleRecord(solver, [GAS], copies=2, mirror_axes=(0, 1), radius_dim=3)
    row = dict(zip(record._columns(), record.measure()))
    r0 = case["bubble_radius"]
    # the lattice's gas cells approximate the ball to the staircase's error
    assert abs(row["radius_m"] / r0 - 1.0) < 0.01
    assert 0.5 < row["interface_volume_ratio"] < 2.0


def test_first_extrema_of_a_damped_oscillation():
    t = np.linspace(0.0, 3.0, 3001)
    r = 1.0 + 2.0 * np.sin(np.pi * t) ** 2 * np.exp(-0.3 * t)
    t_max, r_max, t_min, r_min = first_extrema(t, r)
    # maximum of sin^2 e^(-0.3 t): tan(pi t) = 2 pi / 0.3 -> t = 0.4848; minimum at t = 1
    assert abs(t_max - (math.atan(2 * math.pi / 0.3) / math.pi)) < 2e-3
    assert abs(t_min - 1.0) < 2e-3 and abs(r_min - 1.0) < 1e-9


@pytest.mark.parametrize("case, override, word", [
    ("bubble-free-axisym", {"dx": 0.2}, "too coarse"),
    ("bubble-free-axisym", {"level_radii": "2,"}, "first radius"),
    ("bubble-free-axisym", {"level_radii": "6,5"}, "must increase"),
    ("bubble-free-axisym", {"domain_radius": 2.0}, "too small"),
    ("bubble-wall-2d", {"wall_distance": 0.3}, "inside the bubble"),
    ("bubble-wall-axisym", {"wall_distance": 0.5}, "inside the bubble"),
])
def test_bad_bubble_parameters_exit_2_with_one_line(tmp_path, case, override, word):
    sets = [a for k, v in override.items() for a in ("--set", f"{k}={v}")]
    res = subprocess.run([sys.executable, "-m", "hybrid_uwx.cli", "run", case,
                          *sets, "--out", str(tmp_path / "o"), "--quiet"],
                         capture_output=True, text=True)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and word in lines[0] and "Traceback" not in res.stderr


def _two_phase_layer(gradient_material, g=5000.0, dx=0.02):
    """Gas over water at rest in hydrostatic balance under gravity g (periodic in x, free
    surfaces far above and below): the exact acceleration is 0 in both phases."""
    from hybrid_uwx.cases.bubble import materials
    from hybrid_uwx.sph.particles import make_particles
    from hybrid_uwx.sph.solver import SPHConfig, SPHSolver
    from hybrid_uwx.eos.core import TAIT, density_from_pressure
    values = {"ambient_pressure": 1.0e5, "rho0": 1000.0, "c0": 600.0, "tait_gamma": 7.0,
              "gas_pressure": 3.0e6, "gas_density": 36.0, "gas_gamma": 1.4}
    mats = materials(values)
    nx, ny = 25, 50
    xs = (np.arange(nx) + 0.5) * dx
    ys = (np.arange(ny) + 0.5 - ny / 2) * dx
    x = np.stack(np.meshgrid(xs, ys, indexing="ij"), -1).reshape(-1, 2)
    gas = x[:, 1] > 0.0
    p_interface = 3.0e6
    rho = np.empty(x.shape[0])
    p = np.empty(x.shape[0])
    # p(y) continuous at y = 0, slope -rho g in each phase (rho from p: a few iterations)
    for m, rows in ((GAS, gas), (WATER, ~gas)):
        r = np.full(rows.sum(), mats.params[m][0])
        for _ in range(20):
            q = p_interface - r * g * x[rows, 1]
            r = np.array([density_from_pressure(TAIT, mats.params[m], v, 0.0) for v in q])
        rho[rows], p[rows] = r, q
    state = make_particles(x, density=rho, mass=rho * dx * dx, pressure=p,
                           smoothing_length=2.0 * dx, material=np.where(gas, GAS, WATER))
    cfg = SPHConfig(dim=2, domain_lo=np.array([0.0, -1.0, 0.0]),
                    domain_hi=np.array([nx * dx, 1.0, 0.0]), h_over_dx=2.0, alpha=0.0,
                    delta=0.0, periodic=(True, False, False), gravity=np.array([0.0, -g, 0.0]),
                    background_pressure=1.0e5, gradient_material=gradient_material)
    solver = SPHSolver(state, mats, cfg)
    rates = solver._first_stage()
    s = solver.particles
    band = np.abs(s.position[solver.fluid, 1]) < 6 * dx
    a = np.linalg.norm(rates["dv"], axis=1)
    m = s.material[solver.fluid]
    return a[band & (m == GAS)].max() / g, a[band & (m == WATER)].max() / g


def test_two_phase_hydrostatic_layer_stays_at_rest_at_the_interface():
    """At a gas-water interface the pressure gradient jumps 28-fold (36 against 1000
    kg/m^3); each phase must still get the one acceleration of the balance, 0.  The sum
    form over the water neighbours hands the gas the water's slope (more than g); the
    gas's pressure force over the pair density (``equations``) cuts that at least
    five-fold.  The water's sum form still feels the gas's shallower slope within its
    support (docs/bubble.md gives the figure)."""
    gas, water = _two_phase_layer(GAS)
    gas_sum, _ = _two_phase_layer(-1)
    print(f"max |a|/g within 6 spacings of the interface: gradient form over rho_ij gas "
          f"{gas:.3f}, water {water:.3f}; sum form for the gas too: gas {gas_sum:.3f}")
    assert gas_sum > 1.0
    assert gas < 0.2 * gas_sum
