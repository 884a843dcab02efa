"""The MPI world of a run, when it has one, behind a small communicator wrapper.

A process started by an MPI launcher (``mpiexec``, ``srun`` with PMI/PMIx) finds the
launcher's variables in its environment; only then is mpi4py imported, so a single process
needs no MPI at all.  ``HYBRID_UWX_MPI=1`` imports it whatever the environment says,
``HYBRID_UWX_MPI=0`` never does.  A world of one rank counts as none: the run is the plain
single-process one.
"""
import os

import numpy as np

from ..errors import UserError

# variables that MPI launchers set in each rank's environment: MPICH and Intel MPI (PMI_*,
# MPI_LOCALNRANKS), Open MPI (OMPI_COMM_WORLD_*), PMIx launchers (PMIX_RANK)
LAUNCHER_VARIABLES = ("PMI_RANK", "PMI_SIZE", "MPI_LOCALNRANKS", "OMPI_COMM_WORLD_SIZE",
                      "PMIX_RANK")
# the variables that give the rank count before MPI is initialised
SIZE_VARIABLES = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "MPI_LOCALNRANKS")
SWITCH = "HYBRID_UWX_MPI"
INSTALL_HINT = "pip install 'hybrid-uwx[mpi]'"

_world = None
_looked = False


def launched():
    """True when this process should join an MPI world (module docstring)."""
    switch = os.environ.get(SWITCH, "").strip()
    if switch in ("0", "1"):
        return switch == "1"
    return any(name in os.environ for name in LAUNCHER_VARIABLES)


def launcher_size():
    """The rank count the launcher announces, 1 when it says none."""
    for name in SIZE_VARIABLES:
        value = os.environ.get(name, "")
        if value.isdigit():
            return int(value)
    return 1


class Communicator:
    """Rank, size and the few collective operations the decomposed solvers use, over an
    mpi4py communicator.  Arrays go as buffers; Python objects (commands, small dicts) are
    pickled.  Rank 0 is the root: it drives the run and writes every file."""

    def __init__(self, comm, mpi):
        self._comm = comm
        self._mpi = mpi
        self.rank = comm.Get_rank()
        self.size = comm.Get_size()
        self.is_root = self.rank == 0

    # ---- objects ------------------------------------------------------------------------
    def bcast(self, obj):
        return self._comm.bcast(obj, root=0)

    def gather(self, obj):
        """[one object per rank] on the root, None elsewhere."""
        return self._comm.gather(obj, root=0)

    def scatter(self, objs):
        """The root's objs[r] on rank r (objs is read on the root only)."""
        return self._comm.scatter(objs, root=0)

    # ---- numbers ------------------------------------------------------------------------
    def reduce_sum(self, values):
        """Element sum over the ranks of a float64 vector, on the root (None elsewhere)."""
        send = np.ascontiguousarray(values, dtype=np.float64)
        recv = np.empty_like(send) if self.is_root else None
        self._comm.Reduce(send, recv, op=self._mpi.SUM, root=0)
        return recv

    def allreduce_min(self, value):
        """The smallest of one float per rank, on every rank; NaN if any rank has NaN (MPI's
        MIN leaves NaN to the order of the comparisons).  Exact: a minimum rounds nothing."""
        send = np.array([1.0 if np.isnan(value) else 0.0, -np.inf if np.isnan(value)
                         else -float(value)])
        recv = np.empty(2)
        self._comm.Allreduce(send, recv, op=self._mpi.MAX)
        return float("nan") if recv[0] > 0.0 else -float(recv[1])

    def all_true(self, flag):
        """True on every rank when ``flag`` is True on every rank."""
        return bool(self._comm.allreduce(int(bool(flag)), op=self._mpi.MIN))

    # ---- neighbours ---------------------------------------------------------------------
    def sendrecv(self, send, dest, recv, source):
        """Send the contiguous array ``send`` to rank ``dest`` while receiving ``recv`` from
        rank ``source``; None for either means no partner on that side (``recv`` is then
        left as it is)."""
        null = self._mpi.PROC_NULL
        self._comm.Sendrecv(send, dest=null if dest is None else dest,
                            recvbuf=recv, source=null if source is None else source)

    def abort(self, code):
        """End every rank of the world at once (a rank that cannot go on)."""
        self._comm.Abort(code)


def world():
    """The run's ``Communicator``, or None for a single process (module docstring)."""
    global _world, _looked
    if _looked:
        return _world
    _looked = True
    if not launched():
        return None
    try:
        from mpi4py import MPI
    except ImportError:
        if launcher_size() > 1:
            raise UserError(f"hybrid-uwx was started as {launcher_size()} MPI ranks but "
                            f"mpi4py is not installed: {INSTALL_HINT}") from None
        return None
    comm = Communicator(MPI.COMM_WORLD, MPI)
    _world = comm if comm.size > 1 else None
    return _world


def library_summary():
    """{"mpi4py": version, "library": first line of the MPI library's version, "ranks": n}
    when mpi4py is importable, else None.  Outside a launcher MPI is not initialised (the
    library version is one of the calls MPI allows before that)."""
    try:
        import mpi4py
    except ImportError:
        return None
    if not launched():
        mpi4py.rc.initialize = False
    from mpi4py import MPI
    library = MPI.Get_library_version().strip().splitlines()[0]
    ranks = MPI.COMM_WORLD.Get_size() if MPI.Is_initialized() else 1
    return {"mpi4py": mpi4py.__version__, "library": " ".join(library.split()), "ranks": ranks}
