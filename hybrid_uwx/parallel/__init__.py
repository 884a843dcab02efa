"""Runs across MPI ranks (``mpiexec -n N hybrid-uwx run CASE``): the structured FV solver
decomposed into blocks (``decomposition``, ``fv``), their ghost layers exchanged
(``halo``), one global time step, and the root rank driving the run while the others
serve it (``ranks``, ``split``).  mpi4py is imported only under an MPI launcher
(``comm.world``); a single process never touches it, and importing this package loads
neither mpi4py nor the solvers.  User guide: docs/parallel.md."""
from .comm import library_summary, world  # noqa: F401
from .ranks import run_on_ranks  # noqa: F401
