"""How the ranks of an MPI run share the work: the root runs, the others serve.

Rank 0 runs the command as one process would: it reads the case, builds the solver,
steps the time loop and writes every file.  ``split.distribute`` hands each other rank its
block of the root's solver; from then on every solver call of the root's time loop is sent to
them as a command (a method name and its small arguments, broadcast) and each rank runs the
same collective method of its block (``fv.BlockFVSolver``).  The other ranks do nothing but
``serve``: no case file, no output, no decision of their own, so no choice of the root's
(a checkpoint on wall time, a signal, a failure) can leave the ranks out of step.

When the root is done, or stops on bad input or a failed run, it sends "stop" and the
others return.  An unexpected error on any rank aborts them all (``MPI_Abort``), since the
others may be waiting in a halo exchange that will not come.  SIGINT and SIGTERM are left
to the root, which checkpoints before it stops.
"""
import signal
import sys
import traceback

from ..errors import Interrupted, RunFailure, UserError
from .comm import world

START, STOP = "start", "stop"


def serve(comm):
    """A non-root rank: build the block the root sends, then run each command the root
    broadcasts on it until "stop"."""
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.SIG_IGN)
    from .split import build_block  # (the solver modules, only where they are needed)
    block = None
    try:
        while True:
            name, args = comm.bcast(None)
            if name == STOP:
                return
            if name == START:
                block = build_block(comm, comm.scatter(None))
            else:
                getattr(block, name)(*args)
    except BaseException:
        traceback.print_exc()
        sys.stderr.flush()
        comm.abort(1)


def run_on_ranks(task, *args):
    """``task(*args)`` as the command of this process: as it is without an MPI world;
    on the root, followed by "stop" to the others; on the others, ``serve``."""
    comm = world()
    if comm is None:
        return task(*args)
    if not comm.is_root:
        serve(comm)
        return 0
    try:
        result = task(*args)
    except (UserError, RunFailure, Interrupted):
        # raised between solver calls: the other ranks wait for the next command
        comm.bcast((STOP, ()))
        raise
    except BaseException:
        traceback.print_exc()
        sys.stderr.flush()
        comm.abort(1)
        raise  # (MPI_Abort does not return; should it, the error still ends the rank)
    comm.bcast((STOP, ()))
    return result
