"""Bit-identical resume after SIGKILL at a random step, beyond the hydrostatic tank of
``test_resume.py``: the axisymmetric UNDEX case (two materials, variable h, sponge), the
3D octant (RK4, two materials, variable h, sponge), the coupled SPH-FV axisymmetric run
(two solvers in one state, SPH sub-steps inside the FV step), the FV shock tube, the open
channel whose particles are added and removed during the run (the particle count changes
between steps, ids keep growing), and a two-phase bubble next to a wall whose gas
particles split (its bubble.csv, with the jet tip and the wall gauges, byte for byte
too).  Each killed run, resumed, must end with every array of its final checkpoint, every
field frame and gauges.csv byte for byte equal to an uninterrupted run of the same case in
another process (one thread both)."""
import json
import os
import random
import shutil
import signal
import subprocess
import time

import numpy as np
import pytest

from hybrid_uwx.io.fields import read_fields
from hybrid_uwx.sph.bubble_record import read_bubble
from test_resume import EXE, _assert_same_run, _final_checkpoint, _gauge_rows

RNG = random.Random(int.from_bytes(os.urandom(4), "little"))
COMMON = ["--set", "checkpoint_every_steps=4", "--set", "checkpoint_every_s=0", "--threads",
          "1", "--quiet"]
CASES = {
    "undex-axisym": ["undex-axisym", "--set", "dx=0.005", "--set", "size=0.34", "--set",
                     "sponge_width=0.02", "--set", "gauge_standoffs=7,", "--set",
                     "t_end=1.2e-5", "--set", "output_dt=4e-6"],
    "undex-3d": ["undex-3d", "--set", "dx=0.008", "--set", "domain=ball", "--set",
                 "size=0.2", "--set", "sponge_width=0.016", "--set", "gauge_standoffs=3,",
                 "--set", "t_end=1.0e-5", "--set", "output_dt=4e-6"],
    "undex-coupled-axisym": ["undex-coupled-axisym", "--set", "dx=0.004", "--set", "fv_dx=0.004",
                             "--set", "sph_radius=0.11", "--set", "fv_extent=0.17", "--set",
                             "gauge_standoffs=7,", "--set", "t_end=2e-5", "--set",
                             "output_dt=8e-6"],
    "shocktube-fv": ["shocktube-fv", "--set", "n_cells=200", "--set", "output_dt=0.05"],
    "channel-2d": ["channel-2d", "--set", "t_end=0.08", "--set", "output_dt=0.02"],
    # two phases next to a wall (a symmetry plane); the gas splits from about 26 ms (its
    # area has doubled)
    "bubble-wall-2d": ["bubble-wall-2d", "--set", "dx=0.0695", "--set", "domain_radius=5.3",
                       "--set", "level_radii=5,", "--set", "t_end=0.032", "--set",
                       "output_dt=0.01", "--set", "bubble_dt=0.002"],
}
# a weaker bubble (3 bar) next to the wall through its first collapse: the gas splits at
# about 0.09 s (its area has doubled) and merges as it comes back (about 0.5 s); minutes
SLOW_CASES = {
    "bubble-wall-2d-merging": ["bubble-wall-2d", "--set", "dx=0.0695", "--set",
                               "domain_radius=3.0", "--set", "level_radii=", "--set",
                               "gas_pressure=3e5", "--set", "t_end=0.6", "--set",
                               "output_dt=0.1", "--set", "bubble_dt=0.01"],
}
CASES.update(SLOW_CASES)


def _run(argv, timeout=1800):
    return subprocess.run(EXE + argv, capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("name", [pytest.param(name, marks=pytest.mark.slow)
                                  if name in SLOW_CASES else name for name in CASES])
def test_resume_after_sigkill_equals_the_uninterrupted_run(name, tmp_path):
    argv = CASES[name] + COMMON
    ref = tmp_path / "reference"
    proc = _run(["run"] + argv + ["--out", str(ref)])
    assert proc.returncode == 0, proc.stderr
    n_steps = _final_checkpoint(ref)[1]["step"]
    target = RNG.randrange(3, n_steps - 2)
    out = tmp_path / "killed"
    run = subprocess.Popen(EXE + ["run"] + argv + ["--out", str(out)],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 1800
    while _gauge_rows(out) < target and run.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    rows = _gauge_rows(out)
    if run.poll() is None:
        run.send_signal(signal.SIGKILL)
    run.communicate(timeout=120)
    print(f"\n{name}: SIGKILL at gauge row {rows} of {n_steps} steps")
    assert run.returncode == -signal.SIGKILL, "the run ended before the kill"
    proc = _run(["run", "--resume", str(out), "--threads", "1", "--quiet"])
    assert proc.returncode == 0, proc.stderr
    _assert_same_run(out, ref)
    if name == "bubble-wall-2d-merging":
        summary = json.loads((ref / "summary.json").read_text())
        events = summary["gas-split-merge"]
        assert events["split"] > 0 and events["merged"] > 0, events
    if name.startswith("bubble-wall-2d"):
        assert (out / "bubble.csv").read_bytes() == (ref / "bubble.csv").read_bytes()
        columns, table = read_bubble(ref / "bubble.csv")
        gas = table[:, columns.index("gas_particles")]
        assert gas[-1] > gas[0], "no gas particle split during the run"
        # every step reflects and counts the particles that crossed the wall (a symmetry
        # plane): none did
        summary = json.loads((ref / "summary.json").read_text())
        assert summary["conservation"]["final"]["mirror_reflections"] == 0
    if name == "channel-2d":
        # particles did come and go: the ids run past the initial count and the count of
        # rows differs between frames or from the ids handed out
        frames = read_fields(ref / "fields.xdmf")
        first, last = frames[0][1], frames[-1][1]
        assert last["id"].max() >= first["id"].size + 10
        assert np.unique(last["id"]).size == last["id"].size
        solver, _ = _final_checkpoint(ref)
        assert int(solver["particles/next_id"]) == last["id"].max() + 1
