"""The structured FV solver over MPI ranks (``hybrid_uwx.parallel``) gives the fields, gauges
and checkpoints of one process, to 1e-12 relative (in fact bit for bit: every cell reads
the same cells, the time step is a minimum), on 2 and 3 ranks; a checkpoint written on 2
ranks restarts on 1 and on 3 and finishes as the uninterrupted run does.

Each run is a subprocess (``mpiexec -n N``, oversubscribed on a small machine, one numba
thread a rank); the tests skip when mpi4py or mpiexec is not installed."""
import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from hybrid_uwx.io.checkpoint import checkpoint_paths
from hybrid_uwx.io.fields import read_fields
from hybrid_uwx.io.gauges import read_gauges

# the launcher installed beside this Python (the mpich wheel's), else the first on PATH
MPIEXEC = shutil.which("mpiexec", path=os.pathsep.join([str(Path(sys.executable).parent),
                                                        os.environ.get("PATH", "")]))
pytestmark = [
    pytest.mark.mpi,
    pytest.mark.skipif(importlib.util.find_spec("mpi4py") is None,
                       reason="mpi4py is not installed (pip install 'hybrid-uwx[mpi]')"),
    pytest.mark.skipif(MPIEXEC is None, reason="no mpiexec beside Python or on PATH "
                       "(pip install 'hybrid-uwx[mpi]')"),
]

CLI = [sys.executable, "-m", "hybrid_uwx.cli"]
SCHEMES = Path(__file__).with_name("mpi_fv_schemes.py")
TOLERANCE = 1e-12
TUBE = ["shocktube-fv", "--set", "output_dt=0.05", "--set", "checkpoint_every_steps=200",
        "--set", "checkpoint_every_s=0"]
FAR_AXISYM = ["undex-far-fv", "--set", "geometry=axisym", "--set", "dx=0.004"]
FAR_OCTANT = ["undex-far-fv", "--set", "geometry=octant3d", "--set", "dx=0.01"]


def _environment():
    """This process's environment less any MPI launcher's variables (a one-process run
    must not find itself a rank of some world), one numba thread."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("PMI_", "PMIX_", "OMPI_", "MPI_LOCAL", "HYDRA_"))}
    env["NUMBA_NUM_THREADS"] = "1"
    return env


def _launch(ranks, argv, timeout=600):
    # (the timeout only guards against a hang: a cold numba cache compiles for minutes)
    prefix = [MPIEXEC, "-n", str(ranks)] if ranks > 1 else []
    proc = subprocess.run(prefix + argv, capture_output=True, text=True, timeout=timeout,
                          env=_environment())
    return proc


def _run(ranks, case_argv, out):
    argv = CLI + ["run"] + case_argv + ["--out", str(out), "--threads", "1", "--quiet"]
    proc = _launch(ranks, argv)
    assert proc.returncode == 0, proc.stderr
    return out


def _resume(ranks, out):
    proc = _launch(ranks, CLI + ["run", "--resume", str(out), "--threads", "1", "--quiet"])
    assert proc.returncode == 0, proc.stderr


def _relative(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(a)), 1e-300))


def _difference(reference, other):
    """Largest relative difference of the field frames and gauge rows of two run folders
    (the same frame and row times asserted)."""
    frames_a = read_fields(reference / "fields.xdmf")
    frames_b = read_fields(other / "fields.xdmf")
    assert [t for t, _ in frames_a] == [t for t, _ in frames_b]
    worst = 0.0
    for (_, a), (_, b) in zip(frames_a, frames_b):
        for name in ("density", "pressure", "velocity", "internal_energy"):
            worst = max(worst, _relative(a[name], b[name]))
    times_a, gauges_a = read_gauges(reference / "gauges.csv")
    times_b, gauges_b = read_gauges(other / "gauges.csv")
    assert np.array_equal(times_a, times_b)
    return max([worst] + [_relative(gauges_a[k], gauges_b[k]) for k in gauges_a])


def _final_state(out):
    with h5py.File(checkpoint_paths(out)[-1], "r") as f:
        return f["solver/U"][()]


@pytest.fixture(scope="module")
def tube_alone(tmp_path_factory):
    return _run(1, TUBE, tmp_path_factory.mktemp("tube") / "one")


@pytest.mark.parametrize("ranks", [2, 3])
def test_shock_tube_on_ranks_gives_the_fields_gauges_and_state_of_one_process(
        tube_alone, tmp_path, ranks):
    out = _run(ranks, TUBE, tmp_path / f"ranks{ranks}")
    assert _difference(tube_alone, out) <= TOLERANCE
    assert _relative(_final_state(tube_alone), _final_state(out)) <= TOLERANCE
    summary = json.loads((out / "summary.json").read_text())
    assert summary["record"]["mpi_ranks"] == ranks and summary["n_items"] == 400
    one = json.loads((tube_alone / "summary.json").read_text())["conservation"]["final"]
    many = summary["conservation"]["final"]
    for total in ("mass", "energy", "accounted_mass", "accounted_energy"):
        assert many[total] == pytest.approx(one[total], rel=1e-9)


@pytest.mark.parametrize("ranks", [1, 3])
def test_checkpoint_of_two_ranks_restarts_on_another_rank_count(tube_alone, tmp_path, ranks):
    """The 2-rank run's checkpoint at step 200 of 350 (its last, at the end, removed)
    resumed on 1 and on 3 ranks ends with the frames and gauges of the uninterrupted run."""
    out = tmp_path / "two"
    _run(2, TUBE, out)
    newest = checkpoint_paths(out)[-1]
    assert newest.name.endswith("350.h5")
    newest.unlink()
    _resume(ranks, out)
    assert "resumed shocktube-fv from checkpoint_000000200.h5" in (out / "run.log").read_text()
    assert _difference(tube_alone, out) <= TOLERANCE


@pytest.mark.parametrize("case", [FAR_AXISYM, FAR_OCTANT], ids=["axisym", "octant3d"])
def test_far_field_grid_on_three_ranks_gives_the_fields_and_gauges_of_one_process(
        tmp_path, case):
    alone = _run(1, case, tmp_path / "one")
    out = _run(3, case, tmp_path / "three")
    assert _difference(alone, out) <= TOLERANCE


@pytest.mark.parametrize("ranks", [2, 3])
def test_every_time_scheme_decomposed_matches_one_process(ranks):
    """rk2/MUSCL, rk3/WENO5 and split MUSCL-Hancock in 2D with a periodic axis cut by the
    blocks, and rk2 in 3D: fields, samples (points on block faces and outside the grid),
    state to 1e-12; conserved totals to 1e-12 (sums in another order)."""
    proc = _launch(ranks, [sys.executable, str(SCHEMES)])
    assert proc.returncode == 0, proc.stderr
    line = next(s for s in proc.stdout.splitlines() if s.startswith("RESULT "))
    for name, result in json.loads(line[len("RESULT "):]).items():
        assert result["time_equal"], name
        for quantity in ("fields", "gauges", "state", "totals"):
            assert result[quantity] <= TOLERANCE, (name, quantity, result)


def test_a_case_whose_solver_is_not_decomposed_stops_with_one_line(tmp_path):
    proc = _launch(2, CLI + ["run", "undex-1d", "--out", str(tmp_path / "lagrangian"),
                             "--quiet"])
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "does not run on 2 MPI ranks" in lines[0], proc.stderr


def test_a_failing_state_stops_every_rank_with_the_one_process_message(tmp_path):
    """Sod's right state (0.1 Pa) below min_pressure: the message names the global cell,
    rank 0 writes failure.h5, and every rank ends."""
    proc = _launch(2, CLI + ["run", "shocktube-fv", "--set", "min_pressure=0.5", "--out",
                             str(tmp_path / "fails"), "--quiet"])
    assert proc.returncode == 2
    assert "initial state: cell 200 at [0.50125, 0.0, 0.0]: pressure 0.1 Pa" in proc.stderr
    with h5py.File(tmp_path / "fails" / "failure.h5", "r") as f:
        assert f["pressure"].shape == (400,)


def test_more_ranks_than_the_grid_holds_stop_with_one_line(tmp_path):
    proc = _launch(4, CLI + ["run", "shocktube-fv", "--set", "n_cells=10", "--out",
                             str(tmp_path / "small"), "--quiet"])
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "4 MPI ranks are too many" in lines[0], proc.stderr


def test_info_shows_the_mpi_library_and_the_rank_count():
    proc = _launch(2, CLI + ["info"])
    assert proc.returncode == 0, proc.stderr
    rows = {line.split()[0]: line.split(None, 1)[1] for line in proc.stdout.splitlines()
            if line.startswith("  ")}
    assert rows["ranks"] == "2" and rows["mpi"] and rows["mpi4py"]
    assert proc.stdout.count("hybrid-uwx ") == 1  # rank 0 alone prints
