"""The gas bubble of a two-phase SPH run, step by step: ``bubble.csv`` and the summary.

After every step the record takes, from the gas particles (the materials ``gas``):

* the gas volume V = sum m_j / rho_j (Cartesian volumes; in (r, z) the ring masses are
  3D masses, so the same sum is the 3D volume), times the copies the symmetry planes make
  of the simulated part (``copies``); in 2D an area per unit length;
* the equivalent radius, (3 V / (4 pi))^(1/3) in 3D and (r, z), (A / pi)^(1/2) in 2D;
* the volume centroid of the gas (a coordinate on a symmetry plane's normal is 0 by
  symmetry and reported so);
* where ``jet_axis`` is set (a wall-directed jet along an axis: the (r, z) axis, or the
  2D line of symmetry), the jet tip: the point of the bubble's far side (the side away
  from the wall) on the axis, found as the extreme, towards the wall, of the water
  particles within one spacing of the axis and above the bubble's far pole, and its
  velocity component along the axis;
* the ratio of the mean gas to the mean water particle volume at the interface (meridian
  areas in (r, z)): the particles whose nearest particle of the other phase lies within
  1.5 times the larger of the two spacings (scipy's cKDTree), and the number of gas
  particles;
* ``gauges``, the pressure at fixed points (wall gauges) through ``solver.sample``.

``bubble.csv`` has a row at the start and after the first step at or past each multiple
of ``record_dt`` of simulated time (every step when 0); its size at each checkpoint is part of the callback's
state, so a resumed run truncates it there and writes the same bytes.  ``summary()``
gives ``summary.json``'s "bubble": R_max and its time, the first minimum after it (time
and radius) and, with a jet axis, the largest jet-tip speed.
"""
import math
from pathlib import Path

import numpy as np

from ..core.callbacks import TIME_TOLERANCE, Callback
from .particles import FLUID
from .split_merge import interface_volumes

COLUMNS = ("time_s", "volume", "radius_m", "centroid_x_m", "centroid_y_m", "centroid_z_m",
           "jet_tip_m", "jet_speed_m_s", "interface_volume_ratio", "gas_particles")


def gas_volume_and_centroid(particles, gas, dim):
    """(V, centroid (3,)) of the simulated gas particles (rows ``gas``)."""
    vol = particles.mass[gas] / particles.density[gas]
    total = float(vol.sum())
    centroid = np.zeros(3)
    if total > 0.0:
        centroid[:dim] = (vol[:, None] * particles.position[gas]).sum(axis=0) / total
    return total, centroid


class BubbleRecord(Callback):
    """``bubble.csv`` after every step (module docstring).

    ``solver``: an SPHSolver; ``gas``: gas material indices; ``copies``: how many copies
    of the simulated part the symmetry planes make (4 for a quarter plane, 2 for a half
    space in (r, z)); ``mirror_axes``: the axes whose centroid is 0 by symmetry;
    ``radius_dim``: 3 (sphere) or 2 (cylinder); ``jet_axis``: None, or (axis index, wall
    side +1/-1, spacing) for the jet tip; ``gauges``: {name: point} read every row."""

    name = "bubble"

    def __init__(self, solver, gas, copies, mirror_axes=(), radius_dim=3, jet_axis=None,
                 gauges=None, run_dir=None, record_dt=0.0):
        self.solver = solver
        self.record_dt = float(record_dt)
        self.next_time = 0.0
        self.gas = np.atleast_1d(np.asarray(gas, dtype=np.int64))
        self.copies = float(copies)
        self.mirror_axes = tuple(mirror_axes)
        self.radius_dim = int(radius_dim)
        self.jet_axis = jet_axis
        self.gauges = dict(gauges or {})
        self.path = None if run_dir is None else Path(run_dir) / "bubble.csv"
        self.bytes = 0
        self.rows = []

    # ------------------------------------------------------------------ the record
    def _columns(self):
        cols = list(COLUMNS)
        cols += [f"{name}_pressure_pa" for name in self.gauges]
        return cols

    def measure(self):
        """One row (list of floats) of the current state."""
        s = self.solver.particles
        dim = s.dim
        gas = np.flatnonzero((s.kind == FLUID) & np.isin(s.material, self.gas))
        volume, centroid = gas_volume_and_centroid(s, gas, dim)
        for a in self.mirror_axes:
            centroid[a] = 0.0
        volume *= self.copies
        if self.radius_dim == 3:
            radius = (3.0 * volume / (4.0 * math.pi)) ** (1.0 / 3.0)
        else:
            radius = math.sqrt(volume / math.pi)
        tip, speed = self._jet(s, gas)
        row = [self.solver.time, volume, radius, *centroid, tip, speed,
               self._interface_ratio(s, gas), float(gas.size)]
        if self.gauges:
            points = np.array(list(self.gauges.values()), float)
            p = self.solver.sample(points, ("pressure",))["pressure"]
            row += list(map(float, p))
        return row

    def _jet(self, s, gas):
        """(tip position, tip velocity) along the jet axis, NaN without one (module
        docstring)."""
        if self.jet_axis is None or gas.size == 0:
            return math.nan, math.nan
        axis, wall_side, spacing = self.jet_axis
        other = 1 - axis
        x = s.position
        # the bubble's far pole: the gas farthest from the wall on the axis
        near_axis_gas = gas[np.abs(x[gas, other]) < spacing]
        if near_axis_gas.size == 0:
            return math.nan, math.nan
        along = wall_side * x[near_axis_gas, axis]
        water = np.flatnonzero((s.kind == FLUID) & ~np.isin(s.material, self.gas)
                               & (np.abs(x[:, other]) < spacing))
        # water on the axis between the far pole and the gas nearest the wall: the jet
        inside = water[(wall_side * x[water, axis] > along.min())
                       & (wall_side * x[water, axis] < along.max())]
        if inside.size == 0:
            # no water inside yet: the tip is the far pole itself
            k = near_axis_gas[np.argmin(along)]
        else:
            k = inside[np.argmax(wall_side * x[inside, axis])]
        return float(x[k, axis]), float(s.velocity[k, axis])

    def _interface_ratio(self, s, gas):
        """Mean gas over mean water particle volume at the interface (module docstring)."""
        volumes = interface_volumes(s, self.gas, self.solver.config.axisymmetric)
        if volumes is None:
            return math.nan
        return volumes[0] / volumes[1]

    # ------------------------------------------------------------------ callback protocol
    def start(self, loop):
        if self.path is not None and not self.path.exists():
            self.path.write_text(",".join(self._columns()) + "\n")
            self.bytes = self.path.stat().st_size
        if not self.rows and loop.step == 0:
            self._write(self.measure())

    def due(self, loop):
        return self.solver.time >= self.next_time * (1.0 - TIME_TOLERANCE)

    def __call__(self, loop):
        self._write(self.measure())

    def _write(self, row):
        self.rows.append(row)
        if self.record_dt > 0.0:
            self.next_time = (math.floor(row[0] / self.record_dt * (1.0 + TIME_TOLERANCE))
                              + 1.0) * self.record_dt
        if self.path is not None:
            with self.path.open("a") as f:
                f.write(",".join(repr(float(v)) for v in row) + "\n")
            self.bytes = self.path.stat().st_size

    def get_state(self):
        return {"bytes": self.bytes, "next_time": self.next_time}

    def set_state(self, state):
        self.bytes = int(state.get("bytes", 0))
        self.next_time = float(state.get("next_time", 0.0))
        if self.path is not None and self.path.exists():
            with self.path.open("r+b") as f:
                f.truncate(self.bytes)
            self.rows = read_bubble(self.path)[1].tolist()

    # ------------------------------------------------------------------ the figures
    def summary(self):
        if self.path is not None and self.path.exists():
            columns, table = read_bubble(self.path)
        else:
            columns, table = self._columns(), np.array(self.rows)
        return bubble_figures(columns, table)


def read_bubble(path):
    """(column names, table (rows, columns)) of a ``bubble.csv``."""
    path = Path(path)
    columns = path.read_text().splitlines()[0].split(",")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return columns, table.reshape(-1, len(columns))


def first_extrema(t, r):
    """(t_max, R_max, t_min, R_min) of R(t): the first maximum (the largest R before R
    falls back by 5 % of its rise; None while it has not) and the first minimum after it
    (None while R has not yet risen back by 5 % of the fall)."""
    t = np.asarray(t, float)
    r = np.asarray(r, float)
    if r.size < 3:
        return None, None, None, None
    k_max = None
    running = 0
    for k in range(r.size):
        if r[k] > r[running]:
            running = k
        if r[k] < r[running] - 0.05 * (r[running] - r[0]) and r[running] > r[0]:
            k_max = running
            break
    if k_max is None:
        return None, None, None, None
    tail = r[k_max:]
    amplitude = r[k_max] - tail.min()
    k_min = None
    low = 0
    for k in range(tail.size):
        if tail[k] < tail[low]:
            low = k
        if tail[k] > tail[low] + 0.05 * amplitude:
            k_min = k_max + low
            break
    t_max, r_max = float(t[k_max]), float(r[k_max])
    if k_min is None:
        return t_max, r_max, None, None
    return t_max, r_max, float(t[k_min]), float(r[k_min])


def bubble_figures(columns, table):
    """The "bubble" figures of ``summary.json`` from a bubble record."""
    if table.size == 0:
        return {}
    col = {name: table[:, k] for k, name in enumerate(columns)}
    t, r = col["time_s"], col["radius_m"]
    t_max, r_max, t_min, r_min = first_extrema(t, r)
    out = {"initial_radius_m": float(r[0]), "largest_radius_m": float(r.max()),
           "max_radius_m": r_max, "time_of_max_s": t_max,
           "first_min_time_s": t_min, "first_min_radius_m": r_min}
    speed = col["jet_speed_m_s"]
    if np.isfinite(speed).any():
        out["max_jet_speed_m_s"] = float(np.nanmax(np.abs(speed)))
    return out
