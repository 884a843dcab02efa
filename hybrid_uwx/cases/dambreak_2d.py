"""Dam break: a column of width L and height 2L collapses in a tank 4L long and 3L high
(open top).  Reference data: surge-front position x/L against t sqrt(2g/L) of Martin &
Moyce (1952) and Koshizuka & Oka (1996), in hybrid_uwx/reference/data."""
import numpy as np
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..errors import UserError
from .sph_common import hydrostatic_density, lattice, tank_solver


def check(case):
    if case["column_width"] < 8 * case["dx"]:
        raise UserError(f"parameter 'dx' = {case['dx']:g} is too coarse: the column needs at "
                        "least 8 particles across its width")


def build(case):
    L = case["column_width"]
    fluid = lattice([0.0, 0.0], [L, 2 * L], case["dx"])
    solver = tank_solver(case, fluid, [0.0, 0.0], [4 * L, 3 * L], [(0, -1), (0, 1), (1, -1)],
                         gravity=(0.0, -9.81),
                         density_of=lambda x: hydrostatic_density(case, np.where(x[:, 0] < L, 2 * L - x[:, 1], 0.0)))
    gauges = {"right_wall_low": (4 * L - case["dx"], 0.2 * L, 0.0)}
    return solver, gauges


def surge_front(frames, column_width, gravity=9.81):
    """(T, Z) from field frames: T = t sqrt(2g/L), Z = x_front / L.

    x_front is the leading edge of the fluid: the largest x_i + sqrt(V_i)/2 over the fluid
    particles, V_i = m_i / rho_i their area.  A particle stands for the square of fluid
    around it, so the edge lies half a spacing ahead of its centre (Z = 1 exactly at
    t = 0, where the column face is).  The experiments read the leading edge of the
    water on the plane from photographs (Martin & Moyce 1952; Koshizuka & Oka 1996), the
    same quantity; validation/dambreak/RESULTS.md gives how much the front moves under
    other definitions (connected body only, a minimum layer depth): less than the gap
    to the measurements."""
    T, Z = [], []
    for t, f in frames:
        fluid = f["kind"] == 0
        x = f["position"][fluid][:, 0]
        half = 0.5 * np.sqrt(f["mass"][fluid] / f["density"][fluid])
        T.append(t * np.sqrt(2 * gravity / column_width))
        Z.append((x + half).max() / column_width)
    return np.array(T), np.array(Z)


def connected_front(frames, column_width, link=1.5):
    """Z = x_front / L of the largest connected set of fluid particles (links shorter than
    ``link`` spacings), the edge half a spacing ahead of its leading particle: a front
    that ignores particles detached ahead of the body (a chain of single particles along
    the bed included)."""
    Z = []
    for _, f in frames:
        fluid = f["kind"] == 0
        x = f["position"][fluid][:, :2]
        half = 0.5 * np.sqrt(f["mass"][fluid] / f["density"][fluid])
        tree = cKDTree(x)
        graph = tree.sparse_distance_matrix(tree, link * 2 * half.max(),
                                            output_type="coo_matrix")
        _, label = connected_components(graph, directed=False)
        body = label == np.argmax(np.bincount(label))
        Z.append((x[body, 0] + half[body]).max() / column_width)
    return np.array(Z)
