"""One-dimensional band problems: a plane wave in water crossing an SPH-FV band.

SPH (1D particles, a mirror at x = 0) holds [0, sph_radius); a 1D FV line holds the rest
of [0, length]; the planar band (``band.make_band`` with ``axis`` 0) joins them.  The same
initial profile also starts a pure-SPH run and a pure-FV run over the whole line: the
references the band tests compare the coupled run against (``tests/test_band.py``).

Profiles are plane waves of Mie-Gruneisen water travelling one way: an excess pressure
profile whose every point lies on the Hugoniot of the ambient water (``hugoniot_state``),
so a front starts as a single shock and a smooth pulse as a simple wave.
"""
import numpy as np

from ..eos.core import pressure, sound_speed
from ..eos.materials import ambient_state, water_mie_gruneisen
from ..fv.boundary import Boundary
from ..fv.mesh import StructuredMesh, uniform_edges
from ..fv.solver import FVSolver
from ..sph.particles import make_particles
from ..sph.solver import Materials, SPHConfig, SPHSolver
from .band import make_band
from .coupled import CoupledSolver

P_AMBIENT = 1.0e5


def water():
    """(kind, params, rho_a, e_a, c_a) of the Mie-Gruneisen water at 1e5 Pa."""
    kind, params = water_mie_gruneisen()
    rho_a, e_a = ambient_state(kind, params, P_AMBIENT)
    return kind, params, rho_a, e_a, float(sound_speed(kind, params, rho_a, e_a))


def gaussian_pulse(amplitude, centre, width, direction):
    """p - p_a = amplitude exp(-((x - centre)/width)^2), travelling towards ``direction``
    (+1 or -1)."""
    def excess(x):
        return amplitude * np.exp(-((x - centre) / width) ** 2)
    return excess, direction


def decaying_shock(amplitude, front, decay_length, direction):
    """A shock of ``amplitude`` at ``front`` with an exponential tail of ``decay_length``
    behind it (the profile of an explosion's wave), travelling towards ``direction``."""
    def excess(x):
        behind = (front - x) * direction
        return np.where(behind >= 0.0, amplitude * np.exp(-np.abs(behind) / decay_length), 0.0)
    return excess, direction


def hugoniot_state(excess):
    """(rho, u, e) behind a shock of ``excess`` pressure [Pa] (>= 0) into the ambient water:
    the Mie-Gruneisen Hugoniot Us = C + S1 u + S2 u^2/Us + S3 u^3/Us^2 with
    p - p_a = rho_a Us u (solved by fixed-point iteration, a contraction of ratio about
    S1 u/Us), rho = rho_a Us/(Us - u) and the Rankine-Hugoniot energy
    e = e_a + (p + p_a)(1/rho_a - 1/rho)/2.  Within a weak shock's third-order entropy
    jump this is also the isentrope, so a profile on it is a simple wave."""
    kind, params, rho_a, e_a, c_a = water()
    c, s1, s2, s3 = params[1:5]
    dp = np.maximum(np.asarray(excess, dtype=float), 0.0)
    u = dp / (rho_a * c)
    us = np.full_like(u, c)
    for _ in range(60):
        for _ in range(3):
            us = c + s1 * u + s2 * u * u / us + s3 * u ** 3 / us ** 2
        u = dp / (rho_a * us)
    rho = rho_a * us / (us - u)
    e = e_a + 0.5 * (2.0 * P_AMBIENT + dp) * (1.0 / rho_a - 1.0 / rho)
    return rho, u, e


def profile_state(profile, x):
    """(rho, u, e, p) of the profile at positions x: each point on the Hugoniot of the
    ambient water (``hugoniot_state``), p from the EOS at (rho, e)."""
    excess, direction = profile
    kind, params, rho_a, e_a, c_a = water()
    rho, u, e = hugoniot_state(excess(np.asarray(x, dtype=float)))
    p = np.array([pressure(kind, params, r, ei) for r, ei in zip(rho, e)])
    return rho, direction * u, e, p


def sph_line(profile, length, dx, h_over_dx=1.3, alpha=0.3, beta=1.0, delta=0.1, cfl=0.6):
    """Pure SPH on [0, length): 1D particles at (i + 1/2) dx, mirror at 0, open (no
    particles) beyond ``length``."""
    kind, params, rho_a, e_a, c_a = water()
    x = (np.arange(int(round(length / dx))) + 0.5) * dx
    rho, u, e, p = profile_state(profile, x)
    state = make_particles(x[:, None], density=rho, mass=rho * dx, internal_energy=e,
                           velocity=u[:, None], smoothing_length=h_over_dx * dx)
    mats = Materials(kinds=np.array([kind]), params=params[None, :],
                     reference_sound_speed=np.array([c_a]), names=["water"],
                     ambient_density=np.array([rho_a]), ambient_energy=np.array([e_a]))
    margin = 4.0 * h_over_dx * dx
    cfg = SPHConfig(dim=1, domain_lo=np.zeros(3), domain_hi=np.array([length + margin, 0, 0]),
                    h_over_dx=h_over_dx, alpha=alpha, beta=beta, delta=delta, cfl=cfl,
                    shifting=False, time_scheme="rk4", corrected_force=True,
                    viscosity_form="bulk", mirror_lo=(True, False, False), variable_h=True)
    return SPHSolver(state, mats, cfg)


def fv_line(profile, length, dx, cfl=0.5, limiter="mc", fv_scheme="rk2"):
    """Pure FV on [0, length]: a wall at 0, a non-reflecting end at ``length``."""
    kind, params, rho_a, e_a, c_a = water()
    mesh = StructuredMesh("planar", [uniform_edges(0.0, length, int(round(length / dx)))])
    x = mesh.cell_positions()[:, 0]
    rho, u, e, p = profile_state(profile, x)
    far = Boundary("nonreflecting", state=(rho_a, (0.0, 0.0, 0.0), P_AMBIENT))
    return FVSolver(mesh, kind, params, rho, u[:, None], p,
                    boundaries={(0, 0): Boundary("wall"), (0, 1): far}, cfl=cfl,
                    limiter=limiter, time_scheme=fv_scheme)


def coupled_line(profile, length, sph_radius, dx, band_width=12.0, fv_dx=None,
                 h_over_dx=1.3, fv_scheme="rk2", limiter="mc", **sph_options):
    """SPH on [0, sph_radius), FV on [0, length] (inactive under the SPH), joined by a
    planar band of ``band_width`` SPH spacings."""
    fv_dx = fv_dx or dx
    kind, params, rho_a, e_a, c_a = water()
    sph = sph_line(profile, sph_radius, dx, h_over_dx=h_over_dx, **sph_options)
    fv = fv_line(profile, length, fv_dx, fv_scheme=fv_scheme, limiter=limiter)
    band = make_band(np.zeros(3), sph_radius, band_width, dx, fv_dx, h_over_dx, axis=0)
    n_site = int(round(sph_radius / dx))
    sites = np.array([[(n_site - 0.5) * dx]])
    return CoupledSolver(sph, fv, band, 0, dx, sites, (rho_a, e_a))


def _probe_history(solver, probes, t_end):
    """(times, pressure excess (n, k)) at ``probes`` (k points (k, 3), or k positions x)
    after every step to ``t_end``."""
    probes = np.asarray(probes, dtype=float)
    if probes.ndim == 2:
        points = probes
    else:
        points = np.zeros((len(probes), 3))
        points[:, 0] = probes
    times, values = [], []
    while solver.time < t_end:
        solver.advance(solver.stable_dt())
        times.append(solver.time)
        values.append(solver.sample(points, ("pressure",))["pressure"] - P_AMBIENT)
    return np.array(times), np.array(values)


def band_crossing(wave, direction, amplitude, length_scale, dx=0.5e-3, band_width=12.0,
                  length=0.3, sph_radius=0.1, alpha=0.3, beta=1.0, fv_scheme="rk2",
                  limiter="mc"):
    """A plane wave crossing the band from SPH to FV (``direction`` +1) or from FV to
    SPH (-1), against pure-SPH and pure-FV runs of the same profile and spacing.

    wave : "pulse" (Gaussian of half-width ``length_scale``, centred 2.5 widths before
        the band) or "shock" (front 10 mm before the band, exponential tail of decay
        length ``length_scale``)
    Returns the peak excess pressures at the probe beyond the band (``transmitted``: a
    dict coupled/fv/sph), the largest difference between the coupled and the pure run of
    the incident side at the probe behind the wave (``reflected``: the wave the band
    sends back; the same initial wave is in both runs), the peak of that pure run at the
    band's cut (``incident``) and the initial ``amplitude``.
    """
    probe_band = make_band(np.zeros(3), sph_radius, band_width, dx, dx, 1.3, axis=0)
    profile, behind, beyond, t_end = crossing_set_up(wave, direction, amplitude,
                                                     length_scale, probe_band)
    runs = {"coupled": coupled_line(profile, length, sph_radius, dx, band_width=band_width,
                                    alpha=alpha, beta=beta, fv_scheme=fv_scheme,
                                    limiter=limiter),
            "fv": fv_line(profile, length, dx, fv_scheme=fv_scheme, limiter=limiter),
            "sph": sph_line(profile, length, dx, alpha=alpha, beta=beta)}
    return crossing_figures(runs, np.array([behind, beyond, probe_band.cut]), t_end,
                            direction, amplitude)


def crossing_set_up(wave, direction, amplitude, length_scale, band):
    """(profile, depth of the probe behind the wave, depth of the probe beyond the band,
    end time) of a band-crossing problem (``band_crossing``) over ``band``."""
    first, last = band.fv_start, band.sph_radius
    if wave == "pulse":
        start = first - 2.5 * length_scale if direction > 0 else last + 2.5 * length_scale
        behind = start - 3.0 * length_scale * direction
        beyond = last + 5.0 * length_scale if direction > 0 else first - 5.0 * length_scale
        profile = gaussian_pulse(amplitude, start, length_scale, direction)
        t_end = (abs(beyond - start) + 3.0 * length_scale) / 1480.0
    elif wave == "shock":
        start = first - 0.01 if direction > 0 else last + 0.01
        behind = start - 0.02 * direction
        beyond = last + 0.02 if direction > 0 else first - 0.02
        profile = decaying_shock(amplitude, start, length_scale, direction)
        t_end = abs(beyond - start) / 1480.0 + 15e-6
    else:
        raise ValueError('wave must be "pulse" or "shock"')
    return profile, behind, beyond, t_end


def crossing_figures(runs, probes, t_end, direction, amplitude):
    """Run the coupled, pure-FV and pure-SPH solvers ``runs`` to ``t_end`` with probes
    (behind the wave, beyond the band, at the band's cut) and return the figures of
    ``band_crossing``."""
    histories = {name: _probe_history(s, probes, t_end) for name, s in runs.items()}
    grid = np.linspace(histories["fv"][0][0], t_end, 8000)
    on_grid = {name: np.stack([np.interp(grid, t, v[:, k]) for k in range(3)])
               for name, (t, v) in histories.items()}
    incident_side = "sph" if direction > 0 else "fv"
    reflected = float(np.abs(on_grid["coupled"][0] - on_grid[incident_side][0]).max())
    return {"amplitude": float(amplitude), "reflected": reflected,
            "incident": float(on_grid[incident_side][2].max()),
            "transmitted": {name: float(v[1].max()) for name, v in on_grid.items()},
            "coupled": runs["coupled"], "time": grid, "history": on_grid}
