"""What a run leaves: XDMF/HDF5 frames at output_dt, summary.json run record, progress on
a terminal and in run.log, ``hybrid-uwx info``, and failures that name step, time, item
and quantity while leaving the last good checkpoint and failure.h5."""
import datetime
import hashlib
import json
import os
import pty
import select
import shutil
import socket
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numba
import numpy as np
import pytest

import hybrid_uwx
from hybrid_uwx.errors import RunFailure
from hybrid_uwx.io.checkpoint import checkpoint_paths, read_checkpoint
from hybrid_uwx.io.fields import read_fields
from hybrid_uwx.sph.solver import SPHSolver

EXE = [shutil.which("hybrid-uwx")] if shutil.which("hybrid-uwx") else [sys.executable, "-m", "hybrid_uwx.cli"]
BOX = ["cells=8", "t_end=1e-4", "output_dt=2e-5"]


def _sets(items):
    return [a for kv in items for a in ("--set", kv)]


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "run"
    proc = subprocess.run(EXE + ["run", "periodic-box", *_sets(BOX), "--threads", "1", "--quiet",
                                 "--out", str(out)], capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "" and proc.stderr == ""  # --quiet
    return out


def test_frames_are_written_every_output_dt_and_the_index_matches_the_files(cli_run):
    frames = read_fields(cli_run / "fields.xdmf")
    times = np.array([t for t, _ in frames])
    # 0, output_dt, 2 output_dt, ... and t_end (1e-4 = 5 output_dt)
    assert np.allclose(times, np.arange(6) * 2e-5, rtol=1e-12, atol=0)
    # every DataItem names an HDF5 dataset of exactly the declared shape (what ParaView reads)
    root = ET.parse(cli_run / "fields.xdmf").getroot()
    items = list(root.iter("DataItem"))
    assert items
    for item in items:
        file_part, dataset = item.text.strip().split(":", 1)
        with h5py.File(cli_run / file_part, "r") as f:
            assert list(f[dataset].shape) == [int(d) for d in item.get("Dimensions").split()]
    # the last frame is the final state of the final checkpoint
    solver, driver = read_checkpoint(checkpoint_paths(cli_run)[-1])
    last = frames[-1][1]
    dim = solver["particles/position"].shape[1]
    assert np.array_equal(last["position"][:, :dim], solver["particles/position"])
    assert np.array_equal(last["density"], solver["particles/density"])
    assert driver["finished"] and frames[-1][0] == solver["time"]


def test_summary_records_versions_commit_threads_host_times_and_case_hash(cli_run):
    summary = json.loads((cli_run / "summary.json").read_text())
    assert summary["version"] == hybrid_uwx.__version__
    assert summary["threads"] == 1
    assert summary["host"] == socket.gethostname()
    assert summary["dependencies"]["numpy"] == np.__version__
    assert summary["dependencies"]["numba"] == numba.__version__
    # the commit is recorded when the CLI runs from a git checkout of this project, and is
    # None for an installed copy (as in CI: pip install . puts it in site-packages)
    # the package the CLI imported: a console script does not put the working folder on
    # sys.path, "python -m" does
    where = cli_run if shutil.which("hybrid-uwx") else Path.cwd()
    package = Path(subprocess.run([sys.executable, "-c", "import hybrid_uwx; print(hybrid_uwx.__file__)"],
                                  capture_output=True, text=True, cwd=where).stdout.strip()).parent
    top = subprocess.run(["git", "-C", str(package), "rev-parse", "--show-toplevel"],
                         capture_output=True, text=True)
    if top.returncode == 0 and Path(top.stdout.strip()).resolve() / "hybrid_uwx" == package.resolve():
        head = subprocess.run(["git", "-C", str(package), "rev-parse", "HEAD"],
                              capture_output=True, text=True).stdout.strip()
        assert summary["git_commit"].split("-")[0] == head
    else:
        assert summary["git_commit"] is None
    started = datetime.datetime.fromisoformat(summary["started"])
    finished = datetime.datetime.fromisoformat(summary["finished"])
    assert started <= finished
    # the hash is of the resolved case as written to case.toml, and of the same Case object
    # that hybrid_uwx.load_case gives for the same overrides
    assert summary["case_sha256"] == hashlib.sha256((cli_run / "case.toml").read_bytes()).hexdigest()
    assert summary["case_sha256"] == hybrid_uwx.load_case("periodic-box", BOX).digest()


def test_library_run_of_the_same_case_object_gives_the_cli_result(cli_run, tmp_path):
    numba.set_num_threads(1)
    case = hybrid_uwx.load_case("periodic-box", BOX)
    summary = hybrid_uwx.run(case, out=tmp_path / "lib", quiet=True)
    assert summary["case_sha256"] == json.loads((cli_run / "summary.json").read_text())["case_sha256"]
    mine, _ = read_checkpoint(checkpoint_paths(tmp_path / "lib")[-1])
    theirs, _ = read_checkpoint(checkpoint_paths(cli_run)[-1])
    for key in theirs:
        assert np.array_equal(np.asarray(mine[key]), np.asarray(theirs[key])), key


def test_progress_is_live_on_a_terminal_and_in_run_log(tmp_path):
    out = tmp_path / "run"
    leader, follower = pty.openpty()
    proc = subprocess.Popen(EXE + ["run", "periodic-box", *_sets(BOX), "--threads", "1",
                                   "--out", str(out)], stdout=subprocess.PIPE, stderr=follower)
    os.close(follower)
    chunks = []
    while True:
        ready, _, _ = select.select([leader], [], [], 120)
        if not ready:
            break
        try:
            data = os.read(leader, 4096)
        except OSError:  # the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    proc.wait(timeout=120)
    os.close(leader)
    terminal = b"".join(chunks).decode()
    assert proc.returncode == 0
    # the live line redraws in place and carries step, time, dt, rate, items, time left, memory
    live = [part for part in terminal.split("\r") if part.startswith("\x1b[Kstep ")]
    assert live, terminal
    for word in ("step ", " t ", " dt ", "steps/s", "items", "left", "MB"):
        assert word in live[-1]
    log = (out / "run.log").read_text()
    n_steps = json.loads((out / "summary.json").read_text())["n_steps"]
    assert f" step {n_steps}  t " in log and "steps/s" in log  # the last step, forced into the log


def _failing_box(out, extra):
    """Run the box with ``extra`` overrides that make it fail; its one stderr line."""
    proc = subprocess.run(EXE + ["run", "periodic-box", *_sets(BOX + extra), "--threads", "1",
                                 "--quiet", "--out", str(out)],
                          capture_output=True, text=True, timeout=240)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    return lines[0]


def test_failure_from_the_cli_names_step_time_particle_and_quantity(tmp_path):
    """A pressure floor of -1 Pa (inside the schema) stops the random-velocity box at once."""
    out = tmp_path / "run"
    line = _failing_box(out, ["min_pressure=-1"])
    for text in ("step 1,", "t = ", "particle ", "pressure", "min_pressure", "failure.h5",
                 "checkpoint_000000000.h5"):
        assert text in line, (text, line)
    with h5py.File(out / "failure.h5", "r") as f:
        assert f.attrs["step"] == 1 and f["pressure"][()].min() < -1.0
    assert read_checkpoint(checkpoint_paths(out)[-1])[1]["step"] == 0


def test_collapsing_time_step_stops_the_run(tmp_path):
    out = tmp_path / "run"
    line = _failing_box(out, ["min_dt=5e-5"])
    assert "step 0," in line and "time step collapsed" in line and "min_dt" in line
    assert (out / "failure.h5").is_file()


def _inject(monkeypatch, at_step, spoil):
    """Make SPHSolver.advance spoil the state after its ``at_step``-th call."""
    original = SPHSolver.advance
    calls = {"n": 0}

    def advance(self, dt):
        original(self, dt)
        calls["n"] += 1
        if calls["n"] == at_step:
            spoil(self)
    monkeypatch.setattr(SPHSolver, "advance", advance)


def _fluid_index(solver):
    return int(solver.fluid[3])


@pytest.mark.parametrize("quantity, spoil", [
    ("density is nan", lambda s: s.particles.density.__setitem__(_fluid_index(s), np.nan)),
    ("density -5 <= 0", lambda s: s.particles.density.__setitem__(_fluid_index(s), -5.0)),
    ("velocity is not finite", lambda s: s.particles.velocity.__setitem__((_fluid_index(s), 0), np.inf)),
    ("left the domain", lambda s: s.particles.position.__setitem__((_fluid_index(s), 0), 50.0)),
])
def test_failure_in_process_leaves_the_last_good_checkpoint_and_the_failing_state(
        tmp_path, monkeypatch, quantity, spoil):
    numba.set_num_threads(1)
    _inject(monkeypatch, 6, spoil)
    case = hybrid_uwx.load_case("periodic-box", BOX + ["checkpoint_every_steps=4"])
    with pytest.raises(RunFailure) as err:
        hybrid_uwx.run(case, out=tmp_path / "run", quiet=True)
    message = str(err.value)
    assert "step 6," in message and "t = " in message and "particle " in message
    assert quantity in message and "checkpoint_000000004.h5" in message
    solver_state, driver = read_checkpoint(checkpoint_paths(tmp_path / "run")[-1])
    assert driver["step"] == 4 and np.isfinite(solver_state["particles/density"]).all()
    with h5py.File(tmp_path / "run" / "failure.h5", "r") as f:
        assert f.attrs["step"] == 6
        density, velocity, position = f["density"][()], f["velocity"][()], f["position"][()]
    spoiled = (~np.isfinite(density)) | (density <= 0) | (~np.isfinite(velocity).all(axis=1)) \
        | (np.abs(position) > 10).any(axis=1)
    assert spoiled.sum() == 1


def test_info_prints_versions_and_the_threading_layer():
    proc = subprocess.run(EXE + ["info"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert hybrid_uwx.__version__ in proc.stdout and numba.__version__ in proc.stdout
    layer = [line.split()[1] for line in proc.stdout.splitlines() if line.split()[:1] == ["threading"]]
    assert layer and layer[0] in ("omp", "tbb", "workqueue"), proc.stdout
