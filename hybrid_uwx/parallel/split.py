"""Splitting the root's structured FV solver into the blocks of the ranks (``ranks``
module docstring): each rank gets the grid, the scheme and its block's state, and the root
keeps a ``fv.DistributedFVSolver`` over them all."""
import numpy as np

from ..errors import UserError
from ..fv import flux, kernels
from ..fv.solver import FVSolver
from .comm import world
from .decomposition import layout_for
from .fv import BlockFVSolver, DistributedFVSolver
from .ranks import START


def _send(comm):
    def send(name, args):
        comm.bcast((name, args))
    return send


def _settings(solver):
    """``FVSolver``'s keyword arguments that reproduce ``solver``'s scheme."""
    limiter = {code: name for name, code in kernels.LIMITERS.items()}[solver.limiter]
    flux_name = {code: name for name, code in flux.FLUXES.items()}[solver.flux_kind]
    return {"cfl": solver.cfl, "limiter": limiter, "flux": flux_name, "time": solver.time,
            "characteristic": solver.characteristic, "time_scheme": solver.time_scheme,
            "material": solver.material}


def _check_decomposable(solver, case_name, size):
    """UserError unless ``solver`` is a plain structured FV solver the blocks can carry."""
    if type(solver) is not FVSolver:
        raise UserError(f"case '{case_name}' does not run on {size} MPI ranks: its solver "
                        f"({type(solver).__name__}) is not decomposed; only the structured "
                        "finite-volume solver is. Run it as one process")
    if any(bc.kind == "callback" for bc in solver.boundaries.values()) \
            or solver.stage_hook is not None:
        raise UserError(f"case '{case_name}' does not run on {size} MPI ranks: its FV grid "
                        "is coupled to another solver; coupled runs are not decomposed")


def distribute(solver, case_name="run"):
    """Without an MPI world, ``solver`` itself.  Under one, on the root: split the
    structured FV ``solver`` into one block per rank, send the other ranks theirs and
    return the ``DistributedFVSolver`` over all of them."""
    comm = world()
    if comm is None:
        return solver
    if not comm.is_root:
        raise UserError("under an MPI launcher only rank 0 builds solvers: run the case "
                        "with 'hybrid-uwx run' (the other ranks serve it)")
    _check_decomposable(solver, case_name, comm.size)
    mesh = solver.mesh
    periodic = [solver.boundaries[(d, 0)].kind == "periodic"
                and solver.boundaries[(d, 1)].kind == "periodic" for d in range(mesh.ndim)]
    layout = layout_for(mesh, comm.size, periodic)
    primitives = solver.primitive_fields()
    pieces = [_piece(solver, primitives, layout, rank) for rank in range(comm.size)]
    comm.bcast((START, ()))
    return DistributedFVSolver(build_block(comm, comm.scatter(pieces)), _send(comm))


def _piece(solver, primitives, layout, rank):
    """What rank ``rank`` needs to build its block of ``solver``: the grid, the scheme,
    the block's initial ``primitives`` (``FVSolver.primitive_fields``) and conservative
    state; the root's block carries the outflow so far."""
    mesh = solver.mesh
    start, stop = layout.bounds(rank)
    cells = tuple(slice(int(a), int(b)) for a, b in zip(start, stop))

    def block(a, trailing=()):
        return a.reshape(mesh.shape + trailing)[cells].reshape((-1,) + trailing).copy()

    rho, vel, p, _ = primitives
    return {"layout": layout, "mesh": mesh, "kind": solver.kind, "params": solver.params,
            "boundaries": solver.boundaries, "settings": _settings(solver),
            "density": block(rho), "velocity": block(vel[:, :mesh.ndim], (mesh.ndim,)),
            "pressure": block(p), "U": mesh.interior(solver.U)[(slice(None),) + cells].copy(),
            "steps": solver._steps,
            "outflow": solver.outflow.copy() if rank == 0 else np.zeros_like(solver.outflow)}


def build_block(comm, piece):
    """The ``BlockFVSolver`` of one rank from its piece of ``distribute``, its conservative
    state the root's exactly (not the round trip through the primitives)."""
    block = BlockFVSolver(comm, piece["layout"], piece["mesh"], piece["kind"],
                          piece["params"], piece["density"], piece["velocity"],
                          piece["pressure"], piece["boundaries"], piece["settings"])
    block.mesh.interior(block.U)[...] = piece["U"]
    block._steps = piece["steps"]
    block.outflow[:] = piece["outflow"]
    return block
