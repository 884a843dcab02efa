"""A run folder around the one time loop (``core.loop.TimeLoop``).

``run(case, out)`` builds the case's solver and steps it to ``t_end`` with the callbacks of
``core.callbacks``, in this order after each step:
  * ``Health``: the solver's ``health()``, then NaN/inf in any field, density <= 0,
    pressure below ``min_pressure`` (the loop checks the time step before it: non-finite,
    below ``min_dt`` or below 1e-6 of the first); a failure names step, time, item and
    quantity, and leaves the last good checkpoint and ``failure.h5`` (the failing state);
  * ``Gauges``: the case's gauges through ``solver.sample``, every step or every
    ``gauge_dt`` of simulated time, flushed to ``gauges.csv`` row by row;
  * ``Frames``: field frames every ``output_dt`` of simulated time (XDMF + HDF5);
  * ``Progress``: the status line and ``run.log``;
  * ``Checkpoints``: every ``checkpoint_every_steps`` steps or ``checkpoint_every_s`` wall
    seconds, at step 0, at the end, and on SIGINT/SIGTERM before exiting.
At the end it writes ``summary.json``.  ``run(..., resume=True)`` continues from the newest
valid checkpoint of ``out``: gauge rows and field frames written after that checkpoint are
discarded and made again, so the same inputs and thread count give the same arrays and
files as an uninterrupted run.  ``run(..., extra_callbacks=[...])`` adds callbacks (a
coupler's exchange, a particle manager) before the output callbacks.
"""
import contextlib
import importlib
import json
import shutil
import signal
import threading
from pathlib import Path

import numpy as np

from .core import callbacks
from .core.loop import TimeLoop
from .errors import Interrupted, RunFailure, UserError
from .io import checkpoint as ckpt
from .io.case import Case, load_case
from .io.fields import _atomic_h5
from .io.gauges import GaugeMismatch, read_gauges
from .io.records import Progress, now, peak_memory_mb, run_record

__all__ = ["run", "Interrupted"]

RUN_FILES = ("failure.h5", "summary.json", "run.log", "fields.xdmf", "gauges.csv", "case.toml")


class StopFlag:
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


def run(case, out="runs/out", resume=False, quiet=False, extra_callbacks=()):
    """Run ``case`` (a Case, a built-in name or a TOML path) into folder ``out``; with
    ``resume``, continue the run in ``out`` (``case`` is then ignored: the folder's
    case.toml is used).  Returns the summary dict."""
    with contextlib.ExitStack() as stack:
        stop = stack.enter_context(StopFlag())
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
        info = callbacks.RunInfo(record["threads"])
        gauge_callback = callbacks.Gauges(points, names, case["gauge_dt"], run_dir=out)
        stack.callback(gauge_callback.close)
        loop = TimeLoop(
            solver, case["t_end"],
            [info, callbacks.Health(case["min_pressure"]), *extra_callbacks, gauge_callback,
             callbacks.Frames(out, case["output_dt"]), callbacks.Progress(log),
             callbacks.Checkpoints(out, case["checkpoint_every_steps"],
                                   case["checkpoint_every_s"], stop)],
            min_dt=case["min_dt"], fail=_failure_handler(out, log),
            diagnose=lambda s: callbacks.state_problem(s, case["min_pressure"]))
        if resume:
            _restore(out, case, loop, found, record, log)
        else:
            (out / "case.toml").write_text(case.to_toml())
            log.message(f"running {case.name}: {solver.n_items} items, "
                        f"t_end = {case['t_end']:g} s, output in {out}")
            loop.start()
        if not loop.finished:
            log.begin(loop.step, solver.time)
            try:
                loop.run()
            except Interrupted as err:
                log.message(str(err), echo=False)
                raise
    summary = _summary(case, solver, loop, info.state, record, out, names, gauges)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if not quiet:
        print(f"hybrid-uwx: {case.name} finished: {loop.step} steps, t = {solver.time:.6g} s "
              f"in {loop.wall_s():.1f} s; output in {out}")
    return summary


def _restore(out, case, loop, found, record, log):
    """Continue from a checkpoint: solver state, loop and callback states (frames and
    gauge rows up to it)."""
    path, solver_state, state = found
    loop.solver.set_state(solver_state)
    try:
        loop.set_state(state)
    except GaugeMismatch as err:
        raise UserError(f"cannot resume: {err}") from None
    info = loop.callbacks[0]
    info.state["resumed"].append({"from": path.name, "step": loop.step, "at": now(),
                                  "threads": record["threads"]})
    if loop.finished:
        log.message(f"{case.name} in {out} had already finished at step {loop.step}, "
                    f"t = {loop.solver.time:.6g} s; summary written again")
        return
    log.message(f"resumed {case.name} from {path.name} at step {loop.step}, "
                f"t = {loop.solver.time:.6g} s")
    if info.state.get("threads") != record["threads"]:
        log.message(f"warning: the run began with {info.state.get('threads')} threads and "
                    f"resumes with {record['threads']}: results may differ in the last bits "
                    "from an uninterrupted run")


def _failure_handler(out, log):
    def fail(loop, problem):
        """Dump the failing state to failure.h5 and stop with a RunFailure."""
        path = Path(out) / "failure.h5"
        _atomic_h5(path, loop.solver.fields(), {"time": loop.solver.time, "step": loop.step,
                                                "problem": problem})
        found = ckpt.latest_checkpoint(out)
        last = found[0].name if found else "none"
        message = (f"step {loop.step}, t = {loop.solver.time:.6g} s: {problem} "
                   f"(failing state in {path}, last good checkpoint {last})")
        log.message(f"failed: {message}", echo=False)
        raise RunFailure(message)
    return fail


def _conservation(d0, d1):
    mass = abs(d1["mass"] - d0["mass"]) / d0["mass"] if d0["mass"] else 0.0
    scale = max(abs(d0["energy"]), 1e-300)
    momentum = np.abs(np.array(d1["momentum"]) - np.array(d0["momentum"])).tolist()
    return {"mass_rel_error": mass, "momentum_abs_change": momentum,
            "energy_rel_error": abs(d1["energy"] - d0["energy"]) / scale,
            "initial": d0, "final": d1}


def _summary(case, solver, loop, info, record, out, names, gauges):
    summary = {"case": case.name, "case_sha256": case.digest(),
               "n_particles": solver.n_items, "n_items": solver.n_items,
               "n_steps": loop.step, "t_end": solver.time, "wall_s": loop.wall_s(),
               "threads": record["threads"], "version": record["version"],
               "git_commit": record["git_commit"], "dependencies": record["dependencies"],
               "host": record["host"], "threading_layer": record["threading_layer"],
               "started": info["started"], "finished": now(), "resumed": info["resumed"],
               "peak_memory_mb": peak_memory_mb(), "record": record,
               "conservation": _conservation(info["diag0"], solver.diagnostics())}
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
