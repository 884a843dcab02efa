"""The one time loop every solver runs through.

``run(case, out)`` builds the case's solver, then steps it to ``t_end`` while it
  * samples the gauges (flushed to ``gauges.csv`` row by row),
  * writes field frames every ``output_dt`` of simulated time (XDMF + HDF5),
  * writes checkpoints every ``checkpoint_every_steps`` steps or ``checkpoint_every_s``
    wall seconds (and at step 0, at the end, and on SIGINT/SIGTERM before exiting),
  * checks the state after every step (the solver's ``health()``, then NaN/inf in any
    field, density <= 0, pressure below ``min_pressure``) and the time step before it
    (non-finite, below ``min_dt`` or below 1e-6 of the first), and stops with a message
    naming step, time, item and quantity, leaving the last good checkpoint and
    ``failure.h5`` (the failing state),
  * shows progress and writes ``run.log``; at the end writes ``summary.json``.
``run(..., resume=True)`` continues from the newest valid checkpoint of ``out``: gauge rows
and field frames written after that checkpoint are discarded and sampled again, so the
same inputs and thread count give the same arrays and files as an uninterrupted run.
"""
import contextlib
import importlib
import json
import shutil
import signal
import threading
import time
from pathlib import Path

import numpy as np

from .errors import Interrupted, RunFailure, UserError
from .io import checkpoint as ckpt
from .io.case import Case, load_case
from .io.fields import FieldWriter, _atomic_h5
from .io.gauges import GaugeMismatch, GaugeWriter, read_gauges
from .io.records import Progress, now, peak_memory_mb, run_record

__all__ = ["run", "Interrupted"]

# the run stops when the stable step falls below this fraction of the first one
DT_COLLAPSE_FRACTION = 1e-6
RUN_FILES = ("failure.h5", "summary.json", "run.log", "fields.xdmf", "gauges.csv", "case.toml")


class _StopFlag:
    """Records SIGINT/SIGTERM instead of dying, so the loop can checkpoint first.
    Handlers are installed only in the main thread (Python allows no other)."""

    def __init__(self):
        self.signum = None
        self._previous = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                self._previous[s] = signal.signal(s, self._handler)
        return self

    def _handler(self, signum, frame):
        self.signum = signum

    def __exit__(self, *exc):
        for s, h in self._previous.items():
            signal.signal(s, h)


def _prepare_output(out, fresh):
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise UserError(f"output folder '{out}' exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise UserError(f"output folder '{out}' is not writable: {err.strerror}") from None
    if fresh:
        for name in (ckpt.CHECKPOINT_DIR, "fields"):
            shutil.rmtree(out / name, ignore_errors=True)
        for name in RUN_FILES:
            (out / name).unlink(missing_ok=True)
    return out


def _open_resume(out):
    """(out, case, (path, solver_state, driver_state)) of a run folder to continue."""
    out = Path(out)
    if not out.exists():
        raise UserError(f"cannot resume: run folder '{out}' does not exist")
    if not out.is_dir():
        raise UserError(f"cannot resume: '{out}' is not a folder")
    if not (out / "case.toml").is_file():
        raise UserError(f"cannot resume: '{out}' holds no case.toml (not a run folder)")
    case = load_case(out / "case.toml")
    out = _prepare_output(out, fresh=False)
    n_files = len(ckpt.checkpoint_paths(out))
    found = ckpt.latest_checkpoint(out, set_aside=True)
    if found is None:
        raise UserError(f"cannot resume: no valid checkpoint in '{out / ckpt.CHECKPOINT_DIR}' "
                        f"({n_files} checkpoint files, none readable and complete)")
    return out, case, found


def run(case, out="runs/out", resume=False, quiet=False):
    """Run ``case`` (a Case, a built-in name or a TOML path) into folder ``out``; with
    ``resume``, continue the run in ``out`` (``case`` is then ignored: the folder's
    case.toml is used).  Returns the summary dict."""
    with contextlib.ExitStack() as stack:
        stop = stack.enter_context(_StopFlag())
        if resume:
            out, case, found = _open_resume(out)
        else:
            if not isinstance(case, Case):
                case = load_case(case)
            out = _prepare_output(out, fresh=True)
        solver, gauges = case.build()
        names = list(gauges)
        points = np.array([gauges[n] for n in names], dtype=float).reshape(-1, 3)
        log = Progress(out / "run.log", case["t_end"], solver.n_items, quiet=quiet)
        stack.callback(log.close)
        record = run_record()
        if resume:
            state, fields, gauge_writer = _restore(out, case, solver, names, found, record, log)
        else:
            state, fields, gauge_writer = _start(out, case, solver, names, points, record, log)
        stack.callback(gauge_writer.close)
        if not state.get("finished"):
            _loop(out, case, solver, points, state, fields, gauge_writer, log, stop)
    summary = _summary(case, solver, state, record, out, names, gauges)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if not quiet:
        print(f"hybrid-uwx: {case.name} finished: {state['step']} steps, t = {solver.time:.6g} s "
              f"in {state['wall_s']:.1f} s; output in {out}")
    return summary


def _start(out, case, solver, names, points, record, log):
    """A fresh run: case.toml, step-0 gauges, frame and checkpoint."""
    (out / "case.toml").write_text(case.to_toml())
    fields = FieldWriter(out)
    gauge_writer = GaugeWriter(out, names)
    log.message(f"running {case.name}: {solver.n_items} items, t_end = {case['t_end']:g} s, "
                f"output in {out}")
    state = {"step": 0, "frames": [], "gauge_rows": 0, "dt0": None, "wall_s": 0.0,
             "diag0": solver.diagnostics(), "started": now(), "resumed": [],
             "threads": record["threads"], "finished": False}
    problem = _state_problem(solver, case)
    if problem:
        _fail(out, solver, state, f"initial state: {problem}", log)
    _sample(solver, points, gauge_writer, state)
    fields.write(solver.time, solver.fields())
    state["frames"] = fields.frames
    _checkpoint(out, solver, state)
    return state, fields, gauge_writer


def _restore(out, case, solver, names, found, record, log):
    """Continue from a checkpoint: solver state, frames and gauge rows up to it."""
    path, solver_state, state = found
    solver.set_state(solver_state)
    fields = FieldWriter(out, [tuple(f) for f in state["frames"]])
    fields.truncate(len(state["frames"]))
    try:
        gauge_writer = GaugeWriter(out, names, keep_rows=state["gauge_rows"])
    except GaugeMismatch as err:
        raise UserError(f"cannot resume: {err}") from None
    state["resumed"].append({"from": path.name, "step": state["step"], "at": now(),
                             "threads": record["threads"]})
    if state.get("finished"):
        log.message(f"{case.name} in {out} had already finished at step {state['step']}, "
                    f"t = {solver.time:.6g} s; summary written again")
        return state, fields, gauge_writer
    log.message(f"resumed {case.name} from {path.name} at step {state['step']}, "
                f"t = {solver.time:.6g} s")
    if state.get("threads") != record["threads"]:
        log.message(f"warning: the run began with {state.get('threads')} threads and resumes "
                    f"with {record['threads']}: results may differ in the last bits from an "
                    "uninterrupted run")
    return state, fields, gauge_writer


def _loop(out, case, solver, points, state, fields, gauge_writer, log, stop):
    """Step to t_end; checkpoint by steps, wall time, signal and at the end."""
    t_end = case["t_end"]
    output_dt = case["output_dt"]
    clock = time.monotonic()
    last_ckpt = clock
    wall_before = state["wall_s"]

    def wall():
        return wall_before + time.monotonic() - clock

    log.begin(state["step"], solver.time)
    while solver.time < t_end * (1.0 - 1e-12):
        if stop.signum is not None:
            _interrupt(out, solver, state, wall(), log, stop.signum)
        dt = solver.stable_dt()
        if state["dt0"] is None:
            state["dt0"] = dt
        if not np.isfinite(dt) or dt < case["min_dt"] or dt < DT_COLLAPSE_FRACTION * state["dt0"]:
            problem = _state_problem(solver, case) if not np.isfinite(dt) else None
            _fail(out, solver, state, problem or f"time step collapsed to {dt:.3g} s "
                  f"(first step {state['dt0']:.3g} s, min_dt {case['min_dt']:.3g} s)", log)
        next_frame = len(fields.frames) * output_dt if output_dt > 0 else t_end
        dt = min(dt, t_end - solver.time, max(next_frame - solver.time, 0.0) or dt)
        solver.advance(dt)
        state["step"] += 1
        problem = _state_problem(solver, case)
        if problem:
            _fail(out, solver, state, problem, log)
        if state["step"] % case["gauge_every_steps"] == 0:
            _sample(solver, points, gauge_writer, state)
        if output_dt > 0 and solver.time >= next_frame * (1 - 1e-12) and solver.time < t_end * (1 - 1e-12):
            fields.write(solver.time, solver.fields())
        state["frames"] = fields.frames
        log.update(state["step"], solver.time, dt)
        now_clock = time.monotonic()
        by_steps = case["checkpoint_every_steps"] and state["step"] % case["checkpoint_every_steps"] == 0
        by_time = case["checkpoint_every_s"] and now_clock - last_ckpt > case["checkpoint_every_s"]
        if by_steps or by_time:
            state["wall_s"] = wall()
            _checkpoint(out, solver, state)
            last_ckpt = now_clock
        if stop.signum is not None:
            _interrupt(out, solver, state, wall(), log, stop.signum)
    if state["step"] % case["gauge_every_steps"] != 0:
        _sample(solver, points, gauge_writer, state)
    fields.write(solver.time, solver.fields())
    state["frames"] = fields.frames
    state["wall_s"] = wall()
    state["finished"] = True
    _checkpoint(out, solver, state)
    log.update(state["step"], solver.time, 0.0, force=True)


def _interrupt(out, solver, state, wall_s, log, signum):
    state["wall_s"] = wall_s
    path = _checkpoint(out, solver, state)
    name = signal.Signals(signum).name
    message = (f"{name} at step {state['step']}, t = {solver.time:.6g} s: checkpoint "
               f"{path.name} written; resume with: hybrid-uwx run --resume {out}")
    log.message(message, echo=False)
    raise Interrupted(message, signum)


def _state_problem(solver, case):
    """The solver's own health verdict, else the first item with a non-finite field,
    density <= 0 or pressure below ``min_pressure``; None when the state is sound.  A
    solver with a fast ``is_sound(min_pressure)`` answers the common case first."""
    is_sound = getattr(solver, "is_sound", None)
    if is_sound is not None and is_sound(case["min_pressure"]):
        return None
    problem = solver.health()
    if problem:
        return problem
    fields = solver.fields()
    item = "particle" if "smoothing_length" in fields else "cell"
    position = np.asarray(fields["position"])

    def at(i):
        return f"{item} {i} at {np.round(position[i], 6).tolist()}"

    for name, a in fields.items():
        a = np.asarray(a)
        if a.dtype.kind != "f":
            continue
        bad = np.flatnonzero(~np.isfinite(a.reshape(a.shape[0], -1)).all(axis=1))
        if bad.size:
            return f"{at(bad[0])}: {name} is {a[bad[0]].tolist()}"
    if "density" in fields:
        bad = np.flatnonzero(fields["density"] <= 0.0)
        if bad.size:
            return f"{at(bad[0])}: density {fields['density'][bad[0]]:.6g} kg/m^3 <= 0"
    if "pressure" in fields:
        bad = np.flatnonzero(fields["pressure"] < case["min_pressure"])
        if bad.size:
            i = bad[np.argmin(fields["pressure"][bad])]
            return (f"{at(i)}: pressure {fields['pressure'][i]:.6g} Pa below min_pressure "
                    f"{case['min_pressure']:.6g} Pa")
    return None


def _sample(solver, points, writer, state):
    if points.shape[0]:
        writer.write(solver.time, solver.probe(points))
    else:
        writer.write(solver.time, [])
    state["gauge_rows"] = writer.rows


def _checkpoint(out, solver, state):
    driver_state = dict(state)
    driver_state["frames"] = [[t, n, {k: [list(s), kind] for k, (s, kind) in m.items()}]
                              for t, n, m in state["frames"]]
    return ckpt.write_checkpoint(out, state["step"], solver.get_state(), driver_state)


def _fail(out, solver, state, problem, log):
    """Dump the failing state to failure.h5 and stop with a RunFailure."""
    path = Path(out) / "failure.h5"
    _atomic_h5(path, solver.fields(), {"time": solver.time, "step": state["step"],
                                       "problem": problem})
    found = ckpt.latest_checkpoint(out)
    last = found[0].name if found else "none"
    message = (f"step {state['step']}, t = {solver.time:.6g} s: {problem} "
               f"(failing state in {path}, last good checkpoint {last})")
    log.message(f"failed: {message}", echo=False)
    raise RunFailure(message)


def _conservation(d0, d1):
    mass = abs(d1["mass"] - d0["mass"]) / d0["mass"] if d0["mass"] else 0.0
    scale = max(abs(d0["energy"]), 1e-300)
    momentum = np.abs(np.array(d1["momentum"]) - np.array(d0["momentum"])).tolist()
    return {"mass_rel_error": mass, "momentum_abs_change": momentum,
            "energy_rel_error": abs(d1["energy"] - d0["energy"]) / scale,
            "initial": d0, "final": d1}


def _summary(case, solver, state, record, out, names, gauges):
    summary = {"case": case.name, "case_sha256": case.digest(),
               "n_particles": solver.n_items, "n_items": solver.n_items,
               "n_steps": state["step"], "t_end": solver.time, "wall_s": state["wall_s"],
               "threads": record["threads"], "version": record["version"],
               "git_commit": record["git_commit"], "dependencies": record["dependencies"],
               "host": record["host"], "threading_layer": record["threading_layer"],
               "started": state["started"], "finished": now(), "resumed": state["resumed"],
               "peak_memory_mb": peak_memory_mb(), "record": record,
               "conservation": _conservation(state["diag0"], solver.diagnostics())}
    times, table = read_gauges(out / "gauges.csv")
    module = importlib.import_module(f"hybrid_uwx.cases.{case.setup}")
    gauge_summary = {}
    for name in names:
        # a probe with no fluid in reach reads NaN; the peak is over the samples it had
        p = table[f"{name}_pressure_pa"]
        p = p[np.isfinite(p)]
        gauge_summary[name] = {"position_m": list(map(float, gauges[name])),
                               "peak_pa": float(p.max()) if p.size else None}
    if hasattr(module, "summarize"):
        gauge_summary = module.summarize(case, times, table, gauges, gauge_summary)
    summary["gauges"] = gauge_summary
    return summary
