"""Our FV solver against Clawpack's PyClaw on the same 2D Euler problems, same grid, same
initial data, same final time, runs interleaved so both see the same machine load.

Problems (the set-ups of PyClaw's ``euler_2d`` examples, rebuilt here through PyClaw's
public API; the initial data is computed once by this script and given to both codes):

* ``quadrants``: four-quadrant Riemann problem (Liska & Wendroff 2003, configuration 3 of
  Lax & Liu) on [0, 1]^2, 400 x 400, states split at x = y = 0.8, t = 0.8, zero-gradient sides.
  PyClaw: ``ClawSolver2D(euler_4wave_2D)`` (Roe), its default options (dimensional
  splitting, minmod wave limiter, CFL 0.9/1.0).
* ``shock_bubble``: a Mach-2-ish planar shock (p = 5 behind, 1 ahead) hitting a light bubble
  (rho 0.1, radius 0.2) in axisymmetric (z, r) coordinates, z in [0, 2] x r in [0, 0.5],
  640 x 160, t = 0.6; inflow at z = 0, axis at r = 0, zero gradient elsewhere.  PyClaw:
  ``ClawSolver2D(euler_5wave_2D)`` with MC limiters, CFL 0.45/0.5, and the geometric source
  -(1/r)(rho v, rho u v, rho v^2, v (E + p)) by a split midpoint step (written here in numpy,
  as PyClaw's example does).  Bubble-edge cells carry the area fraction of the bubble
  (8 x 8 sub-samples per cell).

Ours: ``FVSolver`` with MUSCL-MC (characteristic limiting unless ``--primitive``) + HLLC in
both time schemes: ``hancock`` (split MUSCL-Hancock at PyClaw's CFL number) and ``rk2``
(unsplit SSP-RK2, CFL 0.5 on the sum over directions, our default).  One cell update = one
full time step of one cell, for both codes (accepted steps only: PyClaw also spends work on
steps it rejects).  Agreement check: L1 distance of the final densities, relative to the
mean density, next to the L1 change of PyClaw's own density since t = 0 (the size of the
evolution), to show both codes solved the same problem.

Usage: python bench/pyclaw_side_by_side.py [--repeat 2] [--time-fraction 1.0]
       [--schemes hancock,rk2] [--threads 1,2] [--problems quadrants,shock_bubble]
"""
import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numba  # noqa: E402
import numpy as np  # noqa: E402

from hybrid_uwx.eos import IDEAL_GAS, ideal_gas_params  # noqa: E402
from hybrid_uwx.fv import Boundary, FVSolver, box_mesh  # noqa: E402

try:
    from clawpack import pyclaw, riemann
except ImportError:  # the peer is a bench-only tool, never a dependency
    pyclaw = None

GAMMA = 1.4


# ---- problems: primitive initial data on a (nx, ny) cell-centred grid ---------------------
def quadrants_problem():
    n = 400
    x = (np.arange(n) + 0.5) / n
    X, Y = np.meshgrid(x, x, indexing="ij")
    right, top = X >= 0.8, Y >= 0.8
    rho = np.select([right & top, ~right & top, ~right & ~top], [1.5, 0.532258064516129,
                    0.137992831541219], 0.532258064516129)
    u = np.where(~right, 1.206045378311055, 0.0)
    v = np.where(~top, 1.206045378311055, 0.0)
    p = np.select([right & top, ~right & ~top], [1.5, 0.029032258064516], 0.3)
    return dict(name="quadrants", lower=(0.0, 0.0), upper=(1.0, 1.0), cells=(n, n),
                t_end=0.8, rho=rho, u=u, v=v, p=p, cfl_pyclaw=(0.9, 1.0))


def _post_shock(p_behind=5.0):
    """Density and velocity behind a shock of pressure p_behind moving into rho = p = 1
    (Rankine-Hugoniot for an ideal gas, Toro 2009 section 3.1.3)."""
    g = GAMMA
    rho = (g - 1.0 + p_behind * (g + 1.0)) / (g + 1.0 + (g - 1.0) * p_behind)
    u = (p_behind - 1.0) / np.sqrt(g) / np.sqrt(0.5 * (g + 1.0) / g * p_behind
                                               + 0.5 * (g - 1.0) / g)
    return rho, u, p_behind


def shock_bubble_problem(sub=8):
    nz, nr = 640, 160
    dz, dr = 2.0 / nz, 0.5 / nr
    z = (np.arange(nz) + 0.5) * dz
    r = (np.arange(nr) + 0.5) * dr
    Z, R = np.meshgrid(z, r, indexing="ij")
    # bubble area fraction by sub-sampling each cell
    offs = (np.arange(sub) + 0.5) / sub - 0.5
    frac = np.zeros_like(Z)
    for a in offs:
        for b in offs:
            frac += ((Z + a * dz - 0.5) ** 2 + (R + b * dr) ** 2 <= 0.2 ** 2)
    frac /= sub * sub
    rho_s, u_s, p_s = _post_shock()
    behind = Z < 0.2
    rho = np.where(behind, rho_s, 0.1 * frac + 1.0 * (1.0 - frac))
    u = np.where(behind, u_s, 0.0)
    p = np.where(behind, p_s, 1.0)
    return dict(name="shock_bubble", lower=(0.0, 0.0), upper=(2.0, 0.5), cells=(nz, nr),
                t_end=0.6, rho=rho, u=u, v=np.zeros_like(rho), p=p, cfl_pyclaw=(0.45, 0.5),
                inflow=(rho_s, u_s, p_s))


# ---- PyClaw -------------------------------------------------------------------------------
def _radial_source(solver, state, dt):
    """Axisymmetric geometric source (y = r) by an explicit midpoint step."""
    q = state.q
    r = state.aux[0]

    def rate(q):
        rho = q[0]
        u = q[1] / rho
        v = q[2] / rho
        p = (GAMMA - 1.0) * (q[3] - 0.5 * rho * (u * u + v * v))
        return np.stack([q[2], rho * u * v, rho * v * v, v * (q[3] + p)]) / r

    half = q[:4] - 0.5 * dt * rate(q)
    q[:4] -= dt * rate(np.concatenate([half, q[4:]]))


def pyclaw_run(prob, t_end):
    num_eqn = 4 if prob["name"] == "quadrants" else 5
    if prob["name"] == "quadrants":
        solver = pyclaw.ClawSolver2D(riemann.euler_4wave_2D)
        solver.transverse_waves = 2
        solver.all_bcs = pyclaw.BC.extrap
    else:
        solver = pyclaw.ClawSolver2D(riemann.euler_5wave_2D)
        solver.limiters = [4, 4, 4, 4, 2]
        solver.step_source = _radial_source
        solver.source_split = 1
        rho_s, u_s, p_s = prob["inflow"]

        def inflow(state, dim, t, qbc, auxbc, num_ghost):
            qbc[0, :num_ghost] = rho_s
            qbc[1, :num_ghost] = rho_s * u_s
            qbc[2, :num_ghost] = 0.0
            qbc[3, :num_ghost] = p_s / (GAMMA - 1.0) + 0.5 * rho_s * u_s ** 2
            qbc[4, :num_ghost] = 0.0

        solver.user_bc_lower = inflow
        solver.bc_lower[0] = pyclaw.BC.custom
        solver.bc_upper[0] = pyclaw.BC.extrap
        solver.bc_lower[1] = pyclaw.BC.wall
        solver.bc_upper[1] = pyclaw.BC.extrap
        solver.aux_bc_lower = [pyclaw.BC.extrap] * 2
        solver.aux_bc_upper = [pyclaw.BC.extrap] * 2
    solver.cfl_desired, solver.cfl_max = prob["cfl_pyclaw"]
    solver.max_steps = 10 ** 6
    domain = pyclaw.Domain(list(prob["lower"]), list(prob["upper"]), list(prob["cells"]))
    state = pyclaw.State(domain, num_eqn, 1 if num_eqn == 5 else 0)
    state.problem_data["gamma"] = GAMMA
    rho, u, v, p = prob["rho"], prob["u"], prob["v"], prob["p"]
    state.q[0] = rho
    state.q[1] = rho * u
    state.q[2] = rho * v
    state.q[3] = p / (GAMMA - 1.0) + 0.5 * rho * (u * u + v * v)
    if num_eqn == 5:
        state.q[4] = 0.0
        state.aux[0] = domain.grid.p_centers[1]
    solution = pyclaw.Solution(state, domain)
    solver.setup(solution)
    solver.dt = 1e-4
    t0 = time.perf_counter()
    status = solver.evolve_to_time(solution, t_end)
    wall = time.perf_counter() - t0
    return wall, status["numsteps"], np.array(solution.state.q[0])


# ---- ours ---------------------------------------------------------------------------------
def our_solver(prob, scheme, characteristic):
    nx, ny = prob["cells"]
    rho, u, v, p = (prob[k].ravel() for k in ("rho", "u", "v", "p"))
    params = ideal_gas_params(GAMMA)
    if prob["name"] == "quadrants":
        mesh = box_mesh(list(zip(prob["lower"], prob["upper"])), [nx, ny])
        vel = np.stack([u, v, np.zeros_like(u)], axis=1)
        bcs = {(a, s): Boundary("outflow") for a in (0, 1) for s in (0, 1)}
        cfl = prob["cfl_pyclaw"][0] if scheme == "hancock" else 0.5
    else:
        # our axisymmetric axes are (r, z): transpose PyClaw's (z, r) data
        mesh = box_mesh([(prob["lower"][1], prob["upper"][1]),
                         (prob["lower"][0], prob["upper"][0])], [ny, nx],
                        geometry="axisymmetric")
        tr = [prob[k].T.ravel() for k in ("rho", "u", "v", "p")]
        rho, u, v, p = tr
        vel = np.stack([v, u, np.zeros_like(u)], axis=1)
        rho_s, u_s, p_s = prob["inflow"]
        bcs = {(0, 0): Boundary("symmetry"), (0, 1): Boundary("outflow"),
               (1, 0): Boundary("prescribed", state=(rho_s, (0.0, u_s, 0.0), p_s)),
               (1, 1): Boundary("outflow")}
        cfl = prob["cfl_pyclaw"][0] if scheme == "hancock" else 0.5
    return FVSolver(mesh, IDEAL_GAS, params, rho, vel, p, boundaries=bcs, cfl=cfl,
                    limiter="mc", characteristic=characteristic, time_scheme=scheme)


def our_run(prob, scheme, characteristic, t_end, threads):
    numba.set_num_threads(threads)
    solver = our_solver(prob, scheme, characteristic)
    t0 = time.perf_counter()
    steps = solver.run(t_end)
    wall = time.perf_counter() - t0
    rho = solver.fields()["density"].reshape(solver.mesh.shape[:2])
    if prob["name"] == "shock_bubble":
        rho = rho.T
    return wall, steps, rho


def warm_up(prob, schemes, characteristic, threads):
    """Compile (or load from cache) our kernels before timing."""
    small = dict(prob)
    for scheme in schemes:
        for t in threads:
            numba.set_num_threads(t)
            s = our_solver(small, scheme, characteristic)
            s.advance(1e-6)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--time-fraction", type=float, default=1.0,
                    help="run both codes to this fraction of the final time")
    ap.add_argument("--schemes", default="hancock,rk2")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--problems", default="quadrants,shock_bubble")
    ap.add_argument("--primitive", action="store_true", help="componentwise limiting")
    args = ap.parse_args()
    schemes = args.schemes.split(",")
    threads = [int(t) for t in args.threads.split(",")]
    characteristic = not args.primitive
    limiting = "characteristic" if characteristic else "primitive"
    print(f"load average {os.getloadavg()}, cores {os.cpu_count()}, "
          f"pyclaw {'available' if pyclaw else 'NOT importable: running ours only'}")
    makers = {"quadrants": quadrants_problem, "shock_bubble": shock_bubble_problem}
    rows = []
    for name in args.problems.split(","):
        prob = makers[name]()
        t_end = prob["t_end"] * args.time_fraction
        n_cells = prob["cells"][0] * prob["cells"][1]
        warm_up(prob, schemes, characteristic, threads)
        results = {}
        rho0 = prob["rho"]
        for rep in range(args.repeat):
            if pyclaw is not None:
                wall, steps, rho = pyclaw_run(prob, t_end)
                results.setdefault(("PyClaw 5.14", 1), []).append((wall, steps, rho))
                print(f"  {name} rep {rep} PyClaw: {wall:.2f} s, {steps} steps, "
                      f"{n_cells * steps / wall:.3e} cell updates/s", flush=True)
            for scheme in schemes:
                for t in threads:
                    wall, steps, rho = our_run(prob, scheme, characteristic, t_end, t)
                    results.setdefault((f"ours {scheme}", t), []).append((wall, steps, rho))
                    print(f"  {name} rep {rep} ours {scheme} {t} thr: {wall:.2f} s, {steps} "
                          f"steps, {n_cells * steps / wall:.3e} cell updates/s", flush=True)
        ref = results.get(("PyClaw 5.14", 1))
        for (label, t), runs in results.items():
            wall = min(r[0] for r in runs)
            steps = runs[0][1]
            rho = runs[0][2]
            if ref is not None:
                rho_ref = ref[0][2]
                scale = np.mean(rho_ref)
                diff = np.mean(np.abs(rho - rho_ref)) / scale
                change = np.mean(np.abs(rho_ref - rho0)) / scale
                check = f"{diff:.2%} (evolution {change:.0%})"
            else:
                check = "n/a"
            rows.append((name, label, t, steps, wall, n_cells * steps / wall, check))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    print(f"\nload average after: {os.getloadavg()}; our limiting: MC, {limiting}")
    print("| problem | code | threads | steps | wall [s] | cell updates/s | "
          "L1(rho - rho_PyClaw)/mean rho |")
    print("|---|---|---|---|---|---|---|")
    for name, label, t, steps, wall, rate, check in rows:
        print(f"| {name} | {label} | {t} | {steps} | {wall:.2f} | {rate:.2e} | {check} |")


if __name__ == "__main__":
    main()
