"""Run records: what a result needs to be traced and repeated, and progress reporting."""
import datetime
import importlib.metadata
import os
import platform
import resource
import socket
import subprocess
import sys
import time
from pathlib import Path

import numba

from .. import __version__

DEPENDENCIES = ("numpy", "numba", "llvmlite", "scipy", "h5py", "meshio", "fipy", "matplotlib")


def dependency_versions():
    out = {"python": platform.python_version()}
    for name in DEPENDENCIES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = None
    return out


def git_commit():
    """The commit of the source tree this package runs from, when it runs from a git
    checkout of this project; None for an installed copy (whose folder may sit inside
    some other repository, e.g. a pyenv clone, whose commit would mean nothing here)."""
    here = Path(__file__).resolve().parents[1]
    try:
        top = subprocess.run(["git", "-C", str(here), "rev-parse", "--show-toplevel"],
                             capture_output=True, text=True, timeout=5)
        if top.returncode != 0 or Path(top.stdout.strip()).resolve() / "hybrid_uwx" != here:
            return None
        out = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=5)
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--", "."],
                               capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    return out.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


@numba.njit(parallel=True, cache=True)
def _touch_threads(n):
    total = 0
    for i in numba.prange(n):
        total += i
    return total


def threading_layer():
    """The numba threading layer in use (omp, tbb or workqueue); numba picks it at the
    first parallel region, so one tiny region is run if none has yet."""
    try:
        return numba.threading_layer()
    except ValueError:
        pass
    try:
        _touch_threads(2)
        return numba.threading_layer()
    except Exception as err:  # a broken layer must not stop a run record
        return f"unavailable ({type(err).__name__}: {err})"


def mpi_ranks():
    """The MPI ranks this run spans: 1 for a single process (``hybrid_uwx.parallel``)."""
    from ..parallel.comm import world
    comm = world()
    return 1 if comm is None else comm.size


def run_record():
    return {"version": __version__, "git_commit": git_commit(),
            "dependencies": dependency_versions(), "threads": numba.get_num_threads(),
            "mpi_ranks": mpi_ranks(),
            "threading_layer": threading_layer(), "host": socket.gethostname(),
            "platform": platform.platform(), "command": sys.argv}


def now():
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def peak_memory_mb():
    """Peak resident memory of this process [MB] (Linux reports ru_maxrss in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def memory_mb():
    """Current resident memory of this process [MB] (/proc/self/statm), else the peak."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2.0 ** 20
    except (OSError, ValueError, IndexError):
        return peak_memory_mb()


class Progress:
    """Live status line on a terminal, and the same line in run.log every few seconds."""

    def __init__(self, log_path, t_end, n_items, quiet=False, every_s=5.0):
        self.log = open(log_path, "a")
        self.t_end = t_end
        self.n_items = n_items
        self.quiet = quiet
        self.tty = sys.stderr.isatty() and not quiet
        self.every_s = every_s
        self.start = time.monotonic()
        self.last_log = -1e9
        self.last_tty = -1e9
        self.start_time = None
        self.start_step = None

    def message(self, text, echo=True):
        """A line in run.log, and on stderr unless quiet or ``echo`` is False."""
        self.log.write(f"{now()} {text}\n")
        self.log.flush()
        if echo and not self.quiet:
            if self.tty:
                sys.stderr.write("\r\x1b[K")
            print(text, file=sys.stderr)

    def begin(self, step, t):
        """Measure rates from (step, t) on: the state this process starts stepping from."""
        self.start_time, self.start_step, self.start = t, step, time.monotonic()

    def update(self, step, t, dt, force=False):
        clock = time.monotonic()
        if self.start_time is None:
            self.start_time, self.start_step, self.start = t, step, clock
        # rates since the first step of this process (a resumed run measures its own)
        elapsed = clock - self.start
        rate = (step - self.start_step) / elapsed if elapsed > 0 else 0.0
        sim_rate = (t - self.start_time) / elapsed if elapsed > 0 else 0.0
        left = (self.t_end - t) / sim_rate if sim_rate > 0 else float("inf")
        line = (f"step {step}  t {t:.6g}/{self.t_end:.6g} s  dt {dt:.3g} s  {rate:.1f} steps/s  "
                f"{self.n_items} items  left {_duration(left)}  mem {memory_mb():.0f} MB")
        if self.tty and (force or clock - self.last_tty > 0.5):
            sys.stderr.write("\r\x1b[K" + line)
            sys.stderr.flush()
            self.last_tty = clock
        if force or clock - self.last_log > self.every_s:
            self.log.write(f"{now()} {line}\n")
            self.log.flush()
            self.last_log = clock

    def close(self):
        if self.tty and self.last_tty > -1e9:
            sys.stderr.write("\n")
            sys.stderr.flush()
        self.log.close()


def _duration(seconds):
    if seconds == float("inf"):
        return "?"
    seconds = int(seconds)
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}h{m:02d}m" if h else f"{m}m{s:02d}s"
