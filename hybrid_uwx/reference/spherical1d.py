"""Independent 1D spherical reference for a TNT charge in water: Lagrangian finite differences.

Scheme: von Neumann & Richtmyer (1950) staggered Lagrangian grid in spherical symmetry, as
in Wilkins (1964, "Calculation of elastic-plastic flow") without strength.  Nodes carry
radius r_i and velocity u_i (node 0 is the centre, r = 0, u = 0); cells between nodes carry
a fixed mass m_j, specific internal energy e_j, density rho_j = m_j / V_j with
V_j = (4 pi / 3)(r_{j+1}^3 - r_j^3).

* Artificial viscosity, quadratic + linear (von Neumann-Richtmyer; Landshoff 1955), in
  compression only:  q_j = rho_j (C_Q du^2 + C_L c_j |du|) for du = u_{j+1} - u_j < 0,
  with C_Q = 1.5^2 (LS-DYNA default Q1 = 1.5) and C_L = 0.25.  The LS-DYNA default linear
  coefficient 0.06 leaves a post-shock ringing that overshoots the gauge peak by ~10 %
  at 0.4 mm cells; 0.25 damps it to an overshoot below ~1 %, while 0.5 smears the front
  so much that the peak is ~6 % low at 0.4 mm cells (measured for case 1 at R/r0 = 7).
  A scalar q on du is adequate for this diverging flow; it would over-heat a uniformly
  converging one (Caramana, Shashkov & Whalen 1998), which this reference never meets.
* Forces from the compatible ("energy conserving") discretisation of Caramana, Burton,
  Shashkov & Whalen (1998, JCP 146:227): cell j pushes node i with
  F_ij = (p_j + q_j) dV_j/dr_i, dV_j/dr_{j+1} = 4 pi r_{j+1}^2, dV_j/dr_j = -4 pi r_j^2,
  and its internal energy changes by exactly the work of those forces,
  m_j (e_j^{n+1} - e_j^n) = -dt sum_i F_ij (u_i^n + u_i^{n+1})/2.
  Node masses M_i = (m_{i-1} + m_i)/2 are fixed, so total energy sum m e + sum M u^2/2 is
  conserved to round-off (plus the work of the outer boundary pressure, for a free boundary).
* Time integration: predictor (half step with the pressures of t^n) - corrector (full step
  with the half-step pressures), second order.  Time step: the first is
  dt = CFL min_j dr_j / (Q_j + sqrt(Q_j^2 + c_j^2)), Q_j = C_L c_j + C_Q |du_j|, on the
  initial state; each later one is CFL times the same signal time on the previous step's
  half-step state (which saves a separate EOS pass), allowed to grow by at most
  ``DT_GROWTH`` (10 %) over the previous step.  ``SphericalCharge1D`` carries that estimate
  in its state (``next_dt``), so a run through the driver and ``run_reference`` take the
  same steps.

Set-up (instantaneous constant-volume detonation, docs/theory.md): JWL products at
rho0 = 1630 kg/m^3 with e0 (8.38 GPa) for r < r0, Mie-Gruneisen water at rest at
1e5 Pa (rho 1000, e0 = p0/(gamma0 rho0)) out to the outer radius; the charge surface is a
Lagrangian node.  The outer boundary is rigid (u = 0) by default, or free with the ambient
pressure applied; either way it must lie far enough out that its reflection does not
reach the gauges before t_end (0.30 m: back at 7 r0 after ~ 280 us).
"""
import numpy as np
from numba import njit

from hybrid_uwx.eos.core import NPARAM, pressure, pressure_and_sound_speed, sound_speed
from hybrid_uwx.eos.materials import (AMBIENT_PRESSURE, ambient_state, tnt_jwl,
                                      tnt_detonation_state, water_mie_gruneisen)
from hybrid_uwx.core.callbacks import Gauges, Health
from hybrid_uwx.core.loop import run_to
from hybrid_uwx.fv import sampling
from hybrid_uwx.reference.empirical import charge_radius

PRODUCTS = 0
WATER = 1
RIGID = 0
FREE = 1
QUADRATIC_VISCOSITY = 1.5**2  # LS-DYNA Q1 = 1.5, enters squared
LINEAR_VISCOSITY = 0.25  # damps the post-shock ringing left by the LS-DYNA default 0.06
FOUR_PI = 4.0 * np.pi
DT_GROWTH = 1.1  # largest ratio of a time step to the previous one


@njit(cache=True)
def shell_volume(inner_radius, outer_radius):
    """(4 pi/3)(r_out^3 - r_in^3), written as (4 pi/3)(r_out - r_in)(r_out^2 + r_out r_in + r_in^2)
    so that thin shells far from the centre keep their relative precision."""
    return (FOUR_PI / 3.0 * (outer_radius - inner_radius)
            * (outer_radius * outer_radius + outer_radius * inner_radius
               + inner_radius * inner_radius))


@njit(cache=True)
def cell_volumes(radius, volume):
    """V_j = (4 pi/3)(r_{j+1}^3 - r_j^3) for every cell."""
    for j in range(volume.size):
        volume[j] = shell_volume(radius[j], radius[j + 1])


@njit(cache=True)
def cell_thermodynamics(radius, velocity, energy, cell_mass, material, kinds, params,
                        quadratic_viscosity, linear_viscosity, density, pressure_out,
                        sound_speed_out, viscosity_out):
    """Density, EOS pressure, sound speed and artificial viscosity q of every cell:
    q = rho (C_Q du^2 + C_L c |du|) where du = u_{j+1} - u_j < 0, else 0."""
    for j in range(cell_mass.size):
        rho = cell_mass[j] / shell_volume(radius[j], radius[j + 1])
        k = material[j]
        density[j] = rho
        p, c = pressure_and_sound_speed(kinds[k], params[k], rho, energy[j])
        pressure_out[j] = p
        sound_speed_out[j] = c
        du = velocity[j + 1] - velocity[j]
        if du < 0.0:
            viscosity_out[j] = rho * (quadratic_viscosity * du * du - linear_viscosity * c * du)
        else:
            viscosity_out[j] = 0.0


@njit(cache=True)
def nodal_forces(radius, stress, outer_boundary, outer_pressure, force):
    """Net radial force on each node, F_i = 4 pi r_i^2 (P_{i-1} - P_i), P = p + q, with the
    ambient pressure outside a free outer boundary; zero at the centre and a rigid wall."""
    n_cells = stress.size
    force[0] = 0.0
    for i in range(1, n_cells):
        force[i] = FOUR_PI * radius[i] * radius[i] * (stress[i - 1] - stress[i])
    if outer_boundary == FREE:
        force[n_cells] = (FOUR_PI * radius[n_cells] * radius[n_cells]
                          * (stress[n_cells - 1] - outer_pressure))
    else:
        force[n_cells] = 0.0


@njit(cache=True)
def cell_work_rate(radius, stress, velocity, work_rate):
    """Rate of work done on each cell, -P_j dV_j/dt = -P_j 4 pi (r_{j+1}^2 u_{j+1} - r_j^2 u_j),
    i.e. minus the sum over its two nodes of F_ij u_i (compatible with ``nodal_forces``)."""
    for j in range(stress.size):
        work_rate[j] = -stress[j] * FOUR_PI * (radius[j + 1] * radius[j + 1] * velocity[j + 1]
                                               - radius[j] * radius[j] * velocity[j])


@njit(cache=True)
def advance_lagrangian(radius, velocity, energy, cell_mass, node_mass, material, kinds, params,
                       quadratic_viscosity, linear_viscosity, outer_boundary, outer_pressure,
                       dt):
    """One predictor-corrector step of the compatible staggered scheme, in place.

    Returns (work done on the domain by the outer boundary pressure during the step,
    stable dt estimated from the half-step state, which saves a separate EOS pass).
    """
    n_cells = cell_mass.size
    n_nodes = n_cells + 1
    density = np.empty(n_cells)
    eos_pressure = np.empty(n_cells)
    sound = np.empty(n_cells)
    viscosity = np.empty(n_cells)
    stress = np.empty(n_cells)
    force = np.empty(n_nodes)
    work_rate = np.empty(n_cells)

    # predictor: half step with the pressures of t^n
    cell_thermodynamics(radius, velocity, energy, cell_mass, material, kinds, params,
                        quadratic_viscosity, linear_viscosity, density, eos_pressure, sound,
                        viscosity)
    for j in range(n_cells):
        stress[j] = eos_pressure[j] + viscosity[j]
    nodal_forces(radius, stress, outer_boundary, outer_pressure, force)
    cell_work_rate(radius, stress, velocity, work_rate)
    radius_half = np.empty(n_nodes)
    velocity_half = np.empty(n_nodes)
    energy_half = np.empty(n_cells)
    for i in range(n_nodes):
        radius_half[i] = radius[i] + 0.5 * dt * velocity[i]
        velocity_half[i] = velocity[i] + 0.5 * dt * force[i] / node_mass[i]
    velocity_half[0] = 0.0
    if outer_boundary == RIGID:
        velocity_half[n_cells] = 0.0
    for j in range(n_cells):
        energy_half[j] = energy[j] + 0.5 * dt * work_rate[j] / cell_mass[j]

    # corrector: forces at t^{n+1/2}; work with the time-centred velocity (exact balance)
    cell_thermodynamics(radius_half, velocity_half, energy_half, cell_mass, material, kinds,
                        params, quadratic_viscosity, linear_viscosity, density, eos_pressure,
                        sound, viscosity)
    dt_estimate = np.inf
    for j in range(n_cells):
        stress[j] = eos_pressure[j] + viscosity[j]
        dt_estimate = min(dt_estimate, signal_time(
            radius_half[j + 1] - radius_half[j], sound[j],
            velocity_half[j + 1] - velocity_half[j], quadratic_viscosity, linear_viscosity))
    nodal_forces(radius_half, stress, outer_boundary, outer_pressure, force)
    velocity_mean = np.empty(n_nodes)
    for i in range(n_nodes):
        velocity_new = velocity[i] + dt * force[i] / node_mass[i]
        velocity_mean[i] = 0.5 * (velocity[i] + velocity_new)
        velocity[i] = velocity_new
    velocity[0] = 0.0
    velocity_mean[0] = 0.0
    if outer_boundary == RIGID:
        velocity[n_cells] = 0.0
        velocity_mean[n_cells] = 0.0
    cell_work_rate(radius_half, stress, velocity_mean, work_rate)
    for j in range(n_cells):
        energy[j] += dt * work_rate[j] / cell_mass[j]
    boundary_work = 0.0
    if outer_boundary == FREE:
        boundary_work = (-outer_pressure * FOUR_PI * radius_half[n_cells]
                         * radius_half[n_cells] * velocity_mean[n_cells] * dt)
    for i in range(n_nodes):
        radius[i] += dt * velocity_mean[i]
    return boundary_work, dt_estimate


@njit(cache=True)
def signal_time(width, sound, velocity_jump, quadratic_viscosity, linear_viscosity):
    """width / (Q + sqrt(Q^2 + c^2)), Q = C_L c + C_Q |du| in compression: the explicit limit
    of a wave speed c with the viscous diffusion of q (Benson 1992, CMAME 99:235, sec. 3.3)."""
    viscous_speed = linear_viscosity * sound
    if velocity_jump < 0.0:
        viscous_speed -= quadratic_viscosity * velocity_jump
    return width / (viscous_speed + np.sqrt(viscous_speed * viscous_speed + sound * sound))


@njit(cache=True)
def stable_time_step(radius, velocity, energy, cell_mass, material, kinds, params,
                     quadratic_viscosity, linear_viscosity, cfl):
    """dt = CFL min_j signal_time(dr_j, c_j, du_j) over the cells."""
    dt = np.inf
    for j in range(cell_mass.size):
        k = material[j]
        rho = cell_mass[j] / shell_volume(radius[j], radius[j + 1])
        c = sound_speed(kinds[k], params[k], rho, energy[j])
        dt = min(dt, signal_time(radius[j + 1] - radius[j], c, velocity[j + 1] - velocity[j],
                                 quadratic_viscosity, linear_viscosity))
    return cfl * dt


@njit(cache=True)
def gauge_pressures(radius, energy, cell_mass, material, kinds, params, gauge_radii, out):
    """EOS pressure at each gauge radius, linear between cell mid-points (constant beyond
    the first and last mid-points)."""
    n_cells = cell_mass.size
    for g in range(gauge_radii.size):
        target = gauge_radii[g]
        lo = 0
        hi = n_cells - 1
        if target <= 0.5 * (radius[0] + radius[1]):
            hi = 0
        elif target >= 0.5 * (radius[n_cells - 1] + radius[n_cells]):
            lo = n_cells - 1
        else:
            while hi - lo > 1:  # bisection on the monotone cell mid-points
                mid = (lo + hi) // 2
                if 0.5 * (radius[mid] + radius[mid + 1]) <= target:
                    lo = mid
                else:
                    hi = mid
        if hi <= lo:
            j = min(lo, hi)
            rho = cell_mass[j] / shell_volume(radius[j], radius[j + 1])
            out[g] = pressure(kinds[material[j]], params[material[j]], rho, energy[j])
            continue
        centre_lo = 0.5 * (radius[lo] + radius[lo + 1])
        centre_hi = 0.5 * (radius[hi] + radius[hi + 1])
        rho_lo = cell_mass[lo] / shell_volume(radius[lo], radius[lo + 1])
        rho_hi = cell_mass[hi] / shell_volume(radius[hi], radius[hi + 1])
        p_lo = pressure(kinds[material[lo]], params[material[lo]], rho_lo, energy[lo])
        p_hi = pressure(kinds[material[hi]], params[material[hi]], rho_hi, energy[hi])
        weight = (target - centre_lo) / (centre_hi - centre_lo)
        out[g] = p_lo + weight * (p_hi - p_lo)


@njit(cache=True)
def next_time_step(dt_estimate, dt, cfl):
    """The step after one of ``dt``: CFL times the signal time of its half-step state, at
    most ``DT_GROWTH`` times ``dt``."""
    return min(cfl * dt_estimate, DT_GROWTH * dt)


class SphericalCharge1D:
    """TNT sphere in water, 1D spherical Lagrangian reference (follows ``hybrid_uwx.core.protocol.Solver``).

    Parameters
    ----------
    charge_mass : kg (default 0.04, test case 1); charge_density : kg/m^3 (1630).
    cell_size : initial cell width [m] in both materials (default 1e-4); or n_cells, the
        number of cells over [0, outer_radius] (the charge gets round(n r0/R) of them).
    outer_radius : m (default 0.30).  outer_boundary : "rigid" or "free" (ambient pressure).
    charge_material, water_material : (kind, params); defaults ``tnt_jwl()`` and
        ``water_mie_gruneisen()``.
    charge_specific_energy : J/kg of the charge cells (default: e0 of the JWL vector, the
        constant-volume detonation); ambient_pressure : Pa (absolute, default 1e5).
    cfl : Courant number of the time step.

    ``stable_dt()`` is the step rule of the module docstring: ``stable_time_step`` on the
    first call, then the estimate the last ``advance`` left in ``next_dt``.
    """

    def __init__(self, charge_mass=0.04, charge_density=1630.0, cell_size=None, n_cells=None,
                 outer_radius=0.30, outer_boundary="rigid", charge_material=None,
                 water_material=None, charge_specific_energy=None,
                 ambient_pressure=AMBIENT_PRESSURE, cfl=0.5,
                 quadratic_viscosity=QUADRATIC_VISCOSITY, linear_viscosity=LINEAR_VISCOSITY):
        charge_kind, charge_params = charge_material or tnt_jwl()
        water_kind, water_params = water_material or water_mie_gruneisen()
        self.charge_radius = float(charge_radius(charge_mass, charge_density))
        if outer_radius <= self.charge_radius:
            raise ValueError("outer_radius must exceed the charge radius")
        if n_cells is not None:
            cell_size = outer_radius / n_cells
        if cell_size is None:
            cell_size = 1.0e-4
        n_charge = max(2, int(round(self.charge_radius / cell_size)))
        n_water = max(2, int(round((outer_radius - self.charge_radius) / cell_size)))
        radius = np.concatenate((np.linspace(0.0, self.charge_radius, n_charge + 1),
                                 np.linspace(self.charge_radius, outer_radius,
                                             n_water + 1)[1:]))
        self.kinds = np.array([charge_kind, water_kind], dtype=np.int64)
        self.params = np.zeros((2, NPARAM))
        self.params[PRODUCTS] = charge_params
        self.params[WATER] = water_params
        self.material = np.concatenate((np.full(n_charge, PRODUCTS),
                                        np.full(n_water, WATER))).astype(np.int64)
        self.interface_node = n_charge

        water_density, water_energy = ambient_state(water_kind, water_params,
                                                    ambient_pressure)
        if charge_specific_energy is None:
            charge_specific_energy = tnt_detonation_state(charge_params)[1]
        density = np.where(self.material == PRODUCTS, charge_density, water_density)
        volume = np.empty(self.material.size)
        cell_volumes(radius, volume)
        self.cell_mass = density * volume
        self.node_mass = np.zeros(radius.size)
        self.node_mass[:-1] += 0.5 * self.cell_mass
        self.node_mass[1:] += 0.5 * self.cell_mass
        self.radius = radius
        self.velocity = np.zeros(radius.size)
        self.energy = np.where(self.material == PRODUCTS, charge_specific_energy, water_energy)
        self.ambient_pressure = float(ambient_pressure)
        self.outer_boundary = {"rigid": RIGID, "free": FREE}[outer_boundary]
        self.cfl = float(cfl)
        self.quadratic_viscosity = float(quadratic_viscosity)
        self.linear_viscosity = float(linear_viscosity)
        self.time = 0.0
        self.n_items = int(self.material.size)
        self.boundary_work = 0.0
        self.step_count = 0
        self.next_dt = float("nan")  # no step taken yet: stable_dt computes it

    # --- protocol -------------------------------------------------------------------------
    def stable_dt(self):
        """The next time step [s]: ``stable_time_step`` of the current state before the
        first step, then ``next_time_step`` of the last one (module docstring)."""
        if self.next_dt == self.next_dt:  # not NaN
            return self.next_dt
        return float(stable_time_step(self.radius, self.velocity, self.energy, self.cell_mass,
                                      self.material, self.kinds, self.params,
                                      self.quadratic_viscosity, self.linear_viscosity,
                                      self.cfl))

    def advance(self, dt):
        """One predictor-corrector step of ``dt`` seconds."""
        dt = float(dt)
        work, dt_estimate = advance_lagrangian(
            self.radius, self.velocity, self.energy, self.cell_mass, self.node_mass,
            self.material, self.kinds, self.params, self.quadratic_viscosity,
            self.linear_viscosity, self.outer_boundary, self.ambient_pressure, dt)
        self.boundary_work += work
        self.next_dt = float(next_time_step(dt_estimate, dt, self.cfl))
        self.time += dt
        self.step_count += 1

    def _thermodynamics(self):
        """(density, pressure, sound speed, viscosity) of every cell now."""
        n = self.n_items
        density, eos_pressure, sound, viscosity = (np.empty(n), np.empty(n), np.empty(n),
                                                   np.empty(n))
        cell_thermodynamics(self.radius, self.velocity, self.energy, self.cell_mass,
                            self.material, self.kinds, self.params, self.quadratic_viscosity,
                            self.linear_viscosity, density, eos_pressure, sound, viscosity)
        return density, eos_pressure, sound, viscosity

    def cell_centres(self):
        """Radius [m] of the mid-point of every cell."""
        return 0.5 * (self.radius[:-1] + self.radius[1:])

    def fields(self):
        """Cell fields; position is (r, 0, 0) at cell mid-points, velocity radial."""
        density, eos_pressure, _, viscosity = self._thermodynamics()
        n = self.n_items
        position = np.zeros((n, 3))
        position[:, 0] = self.cell_centres()
        velocity = np.zeros((n, 3))
        velocity[:, 0] = 0.5 * (self.velocity[:-1] + self.velocity[1:])
        return {"position": position, "density": density, "pressure": eos_pressure,
                "velocity": velocity, "internal_energy": self.energy.copy(),
                "mass": self.cell_mass.copy(), "material": self.material.copy(),
                "kind": self.kinds[self.material], "artificial_viscosity": viscosity}

    def probe(self, points):
        """EOS pressure [Pa] at radius |x| of each point (m, 3), linear between cell
        mid-points (the artificial viscosity is not part of the gauge pressure)."""
        points = np.atleast_2d(np.asarray(points, dtype=np.float64))
        radii = np.linalg.norm(points, axis=1)
        return self.probe_radii(radii)

    def probe_radii(self, radii):
        """EOS pressure [Pa] at the radii [m], linear between cell mid-points."""
        radii = np.ascontiguousarray(np.atleast_1d(radii), dtype=np.float64)
        out = np.empty(radii.size)
        gauge_pressures(self.radius, self.energy, self.cell_mass, self.material, self.kinds,
                        self.params, radii, out)
        return out

    def sample(self, points, names=("pressure",)):
        """Fields at points (m, 3) [m]: {name: array} for names among "pressure",
        "density", "velocity", "internal_energy", "sound_speed", "material".

        A point maps to its radius r = |x|.  Cell quantities (EOS pressure without the
        artificial viscosity, density, specific internal energy, sound speed) are linear in
        r between cell mid-points and constant beyond the first and last mid-points, as in
        ``probe_radii``; the velocity is linear in r between the nodes that carry it (0 at
        the centre node) and comes back as the Cartesian vector u_r x / |x| (0 at the
        origin); "material" is the material of the cell holding the point (the outermost
        cell beyond the outer node).  Scalars (m,) float64, velocity (m, 3), material
        (m,) int64."""
        names = sampling.check_names(names)
        points = sampling.as_points(points)
        radii = np.linalg.norm(points, axis=1)
        centres = self.cell_centres()
        out = {}
        if any(n in names for n in sampling.SCALARS):
            density, eos_pressure, sound, _ = self._thermodynamics()
            cell_values = {"pressure": eos_pressure, "density": density,
                           "internal_energy": self.energy, "sound_speed": sound}
        for name in names:
            if name == "velocity":
                u_r = np.zeros((radii.size, 3))
                u_r[:, 0] = np.interp(radii, self.radius, self.velocity)
                out[name] = sampling.cartesian_velocity(points, "spherical", u_r)
            elif name == "material":
                cell, _ = sampling.holding_cells(self.radius, radii)
                out[name] = self.material[cell].astype(np.int64)
            else:
                out[name] = np.interp(radii, centres, cell_values[name])
        return out

    def owns(self, points):
        """(m,) bool: |x| of each point (m, 3) lies within the outer node radius."""
        points = np.atleast_2d(np.asarray(points, dtype=np.float64))
        return np.linalg.norm(points, axis=1) <= self.radius[-1]

    def health(self):
        """None when sound, else a message naming the cell and the bad quantity."""
        gaps = np.diff(self.radius)
        if np.any(~(gaps > 0.0)):
            j = int(np.argmin(np.where(np.isfinite(gaps), gaps, -np.inf)))
            return f"cell {j} at r = {self.radius[j]:.6g} m: non-positive width {gaps[j]:.3g} m"
        density, eos_pressure, sound, _ = self._thermodynamics()
        for name, values in (("energy", self.energy), ("pressure", eos_pressure),
                             ("sound speed", sound), ("density", density)):
            bad = np.nonzero(~np.isfinite(values))[0]
            if bad.size:
                j = int(bad[0])
                return f"cell {j} at r = {self.radius[j]:.6g} m: {name} = {values[j]}"
        bad = np.nonzero(~np.isfinite(self.velocity))[0]
        if bad.size:
            i = int(bad[0])
            return f"node {i} at r = {self.radius[i]:.6g} m: velocity = {self.velocity[i]}"
        return None

    def diagnostics(self):
        """Mass, momentum (zero by symmetry), radial momentum, energies [J] and the work done
        by the outer boundary; ``energy`` - ``boundary_work`` is conserved."""
        internal = float(np.sum(self.cell_mass * self.energy))
        kinetic = float(0.5 * np.sum(self.node_mass * self.velocity**2))
        return {"mass": float(np.sum(self.cell_mass)), "momentum": [0.0, 0.0, 0.0],
                "radial_momentum": float(np.sum(self.node_mass * self.velocity)),
                "internal_energy": internal, "kinetic_energy": kinetic,
                "energy": internal + kinetic, "boundary_work": float(self.boundary_work),
                "interface_radius": float(self.radius[self.interface_node])}

    def get_state(self):
        """Arrays and scalars that continue the run bit-for-bit."""
        return {"radius": self.radius.copy(), "velocity": self.velocity.copy(),
                "energy": self.energy.copy(), "cell_mass": self.cell_mass.copy(),
                "node_mass": self.node_mass.copy(), "material": self.material.copy(),
                "kinds": self.kinds.copy(), "params": self.params.copy(),
                "time": self.time, "boundary_work": self.boundary_work,
                "step_count": self.step_count, "interface_node": self.interface_node,
                "next_dt": self.next_dt}

    def set_state(self, state):
        """Restore what ``get_state`` returned."""
        for name in ("radius", "velocity", "energy", "cell_mass", "node_mass", "params"):
            setattr(self, name, np.array(state[name], dtype=np.float64))
        self.material = np.array(state["material"], dtype=np.int64)
        self.kinds = np.array(state["kinds"], dtype=np.int64)
        self.time = float(state["time"])
        self.boundary_work = float(state["boundary_work"])
        self.step_count = int(state["step_count"])
        self.interface_node = int(state["interface_node"])
        self.next_dt = float(state.get("next_dt", float("nan")))
        self.n_items = int(self.material.size)


def run_reference(charge_mass=0.04, dx=1.0e-4, t_end=150.0e-6, gauge_radii=(0.1262, 0.1622),
                  outer_radius=0.30, charge_density=1630.0, return_solver=False,
                  **solver_options):
    """Run ``SphericalCharge1D`` to ``t_end`` through the time loop (``core.loop.run_to``,
    no run folder) with the gauges sampled after every step; an unsound state stops it
    (``RunFailure``).

    Returns (times [s] shape (n,), pressures [Pa] shape (n_gauges, n)), absolute EOS
    pressure (subtract 1e5 Pa for the overpressure), starting with t = 0; with
    ``return_solver`` also the solver in its final state.
    """
    solver = SphericalCharge1D(charge_mass=charge_mass, charge_density=charge_density,
                               cell_size=dx, outer_radius=outer_radius, **solver_options)
    radii = np.atleast_1d(np.asarray(gauge_radii, dtype=np.float64))
    points = np.zeros((radii.size, 3))
    points[:, 0] = radii
    gauges = Gauges(points, [f"r{k}" for k in range(radii.size)])
    run_to(solver, t_end, [Health(), gauges])
    times, pressures = gauges.record.arrays()
    result = (times, np.ascontiguousarray(pressures.T))
    return result + (solver,) if return_solver else result
