"""Checkpoints and resume: a run killed at a random moment (SIGKILL), or stopped by
SIGTERM/SIGINT, and resumed, ends with exactly the arrays, field frames and gauge rows of an
uninterrupted run (same thread count: --threads 1); a torn newest checkpoint falls back to
the previous one; the gauges of a killed run are readable up to the kill.

The reference is an uninterrupted run of the same case in a subprocess, so every
comparison is against an independent run, with np.array_equal (bit-for-bit)."""
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from hybrid_uwx.io.checkpoint import checkpoint_paths, read_checkpoint
from hybrid_uwx.io.fields import read_fields
from hybrid_uwx.io.gauges import read_gauges

EXE = [shutil.which("hybrid-uwx")] if shutil.which("hybrid-uwx") else [sys.executable, "-m", "hybrid_uwx.cli"]
K = 7  # checkpoint every K steps
CASE = ["hydrostatic-2d", "--set", "dx=0.05", "--set", "t_end=0.08", "--set", "output_dt=0.01",
        "--set", f"checkpoint_every_steps={K}", "--set", "checkpoint_every_s=0",
        "--threads", "1", "--quiet"]
# kill moments are drawn afresh each session (any moment must work); printed for the record
RNG = random.Random(int.from_bytes(os.urandom(4), "little"))


def _run(argv, timeout=240):
    return subprocess.run(EXE + argv, capture_output=True, text=True, timeout=timeout)


def _gauge_rows(out):
    try:
        with open(Path(out) / "gauges.csv", "rb") as f:
            return max(f.read().count(b"\n") - 1, 0)
    except FileNotFoundError:
        return 0


def _start_and_signal(out, at_row, signum):
    """Start the case, send ``signum`` once gauges.csv holds ``at_row`` rows (one row per
    step), wait for the process; returns (CompletedProcess-like, rows at the signal)."""
    proc = subprocess.Popen(EXE + ["run"] + CASE + ["--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 180
    while _gauge_rows(out) < at_row and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    rows = _gauge_rows(out)
    if proc.poll() is None:
        proc.send_signal(signum)
    stdout, stderr = proc.communicate(timeout=120)
    return proc.returncode, stdout, stderr, rows


def _final_checkpoint(out):
    return read_checkpoint(checkpoint_paths(out)[-1])


def _assert_same_run(out, ref):
    """Every array of the final checkpoint, every field frame and the gauge file of ``out``
    equal those of the uninterrupted run ``ref``; returns the number of arrays compared."""
    solver, driver = _final_checkpoint(out)
    ref_solver, ref_driver = _final_checkpoint(ref)
    assert driver["step"] == ref_driver["step"]
    assert sorted(solver) == sorted(ref_solver)
    compared = 0
    for key in ref_solver:
        assert np.array_equal(np.asarray(solver[key]), np.asarray(ref_solver[key])), key
        compared += 1
    frames, ref_frames = read_fields(Path(out) / "fields.xdmf"), read_fields(Path(ref) / "fields.xdmf")
    assert [t for t, _ in frames] == [t for t, _ in ref_frames]
    for (_, f), (_, g) in zip(frames, ref_frames):
        assert sorted(f) == sorted(g)
        for key in g:
            assert np.array_equal(f[key], g[key]), key
            compared += 1
    assert sorted(p.name for p in (Path(out) / "fields").iterdir()) == \
        sorted(p.name for p in (Path(ref) / "fields").iterdir())
    assert (Path(out) / "gauges.csv").read_bytes() == (Path(ref) / "gauges.csv").read_bytes()
    return compared


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("reference") / "run"
    proc = _run(["run"] + CASE + ["--out", str(out)])
    assert proc.returncode == 0, proc.stderr
    return out


@pytest.fixture(scope="module")
def n_steps(reference):
    return _final_checkpoint(reference)[1]["step"]


@pytest.fixture(scope="module")
def killed(tmp_path_factory, n_steps):
    """Three runs SIGKILLed at distinct random steps: [(folder, rows at the kill)]."""
    # one random step in each third of the run
    thirds = np.linspace(3, n_steps - 5, 4).astype(int)
    targets = [RNG.randrange(a, b) for a, b in zip(thirds[:-1], thirds[1:])]
    print(f"\nSIGKILL targets (gauge rows = steps + 1): {targets} of {n_steps} steps")
    runs = []
    for target in targets:
        out = tmp_path_factory.mktemp(f"killed-{target}") / "run"
        code, _, _, rows = _start_and_signal(out, target, signal.SIGKILL)
        assert code == -signal.SIGKILL, "the run ended before the kill"
        assert not (out / "summary.json").exists()
        runs.append((out, rows))
    return runs


def test_killed_run_keeps_its_gauges_up_to_the_kill(killed, reference):
    _, ref_table = read_gauges(reference / "gauges.csv")
    ref_times, _ = read_gauges(reference / "gauges.csv")
    for out, rows in killed:
        times, table = read_gauges(out / "gauges.csv")
        assert times.size >= rows
        assert np.all(np.diff(times) > 0)
        # every sample written before the kill is the uninterrupted run's sample
        assert np.array_equal(times, ref_times[:times.size])
        for name in ref_table:
            assert np.array_equal(table[name], ref_table[name][:times.size]), name


def test_read_gauges_drops_a_half_written_last_row(killed, reference):
    out, _ = killed[0]
    path = out.parent / "torn-gauges.csv"
    text = (out / "gauges.csv").read_text()
    path.write_text(text + "0.5,12")
    times, _ = read_gauges(path)
    assert times.size == text.count("\n") - 1


def test_resume_after_sigkill_equals_the_uninterrupted_run(killed, reference):
    report = []
    for out, rows in killed:
        # resume a copy, so that the killed folder stays for the torn-write test
        copy = out.parent / "resumed"
        shutil.copytree(out, copy)
        t0 = time.monotonic()
        proc = _run(["run", "--resume", str(copy), "--threads", "1", "--quiet"])
        assert proc.returncode == 0, proc.stderr
        compared = _assert_same_run(copy, reference)
        report.append((rows - 1, compared, round(time.monotonic() - t0, 1)))
    print(f"\nkilled at gauge row (>= step), arrays compared, resume wall s: {report}")


def test_resume_skips_a_torn_or_corrupted_newest_checkpoint(killed, reference):
    out, _ = killed[-1]
    for damage in ("truncate", "flip-data-byte"):
        copy = out.parent / f"torn-{damage}"
        shutil.copytree(out, copy)
        paths = checkpoint_paths(copy)
        assert len(paths) == 2, "two checkpoints are kept"
        older, newest = paths
        if damage == "truncate":
            size = newest.stat().st_size
            with open(newest, "r+b") as f:
                f.truncate(size // 2)
        else:
            with h5py.File(newest, "r") as f:
                offset = f["solver/particles/density"].id.get_offset()
            with open(newest, "r+b") as f:
                f.seek(offset + 3)
                byte = f.read(1)
                f.seek(offset + 3)
                f.write(bytes([byte[0] ^ 0xFF]))
        # a half-written temporary from a kill during a write
        (newest.parent / ".checkpoint_999999999.h5.tmp").write_bytes(b"\x89HDF\r\n partial")
        proc = _run(["run", "--resume", str(copy), "--threads", "1", "--quiet"])
        assert proc.returncode == 0, proc.stderr
        assert f"resumed hydrostatic-2d from {older.name}" in (copy / "run.log").read_text()
        assert not list((copy / "checkpoints").glob("*.tmp"))
        _assert_same_run(copy, reference)


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_sigterm_and_sigint_write_a_checkpoint_and_say_so_in_one_line(tmp_path, reference,
                                                                      n_steps, signum):
    out = tmp_path / "run"
    target = RNG.randrange(3, n_steps - 5)
    code, stdout, stderr, _ = _start_and_signal(out, target, signum)
    lines = stderr.strip().splitlines()
    assert code == 128 + signum, stderr
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    name = signal.Signals(signum).name
    assert name in lines[0] and "--resume" in lines[0]
    # the checkpoint it names holds the step it names
    step = int(lines[0].split(" at step ")[1].split(",")[0])
    newest = checkpoint_paths(out)[-1]
    assert newest.name in lines[0]
    assert read_checkpoint(newest)[1]["step"] == step
    assert _gauge_rows(out) == step + 1
    proc = _run(["run", "--resume", str(out), "--threads", "1", "--quiet"])
    assert proc.returncode == 0, proc.stderr
    _assert_same_run(out, reference)


def test_resume_of_a_finished_run_changes_nothing(reference, tmp_path):
    copy = tmp_path / "done"
    shutil.copytree(reference, copy)
    proc = _run(["run", "--resume", str(copy), "--threads", "1", "--quiet"])
    assert proc.returncode == 0, proc.stderr
    _assert_same_run(copy, reference)
