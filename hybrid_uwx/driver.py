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
files as an uninterrupted run.  A case's setup module may give callbacks of its own
(``callbacks(case, solver, out)``: open boundaries, a particle manager, a record written
into the run folder ``out``), and
``run(..., extra_callbacks=[...])`` adds more (a coupler's exchange); they run after
``Health`` and before the output callbacks.
"""
import contextlib
import importlib
import json
import tomllib
from importlib import resources
import shutil
import signal
import threading
from pathlib import Path

import numpy as np

from .parallel.split import distribute
from .core import callbacks
from .core.loop import TimeLoop
from .errors import Interrupted, RunFailure, UserError
from .io import checkpoint as ckpt
from .io.case import Case, load_case
from .io.fields import _atomic_h5
from .io.gauges import GaugeMismatch, read_gauges
from .io.records import Progress, now, peak_memory_mb, run_record

__all__ = ["run", "run_solver", "Interrupted"]

# the run settings every case has (``cases/_common.toml``)
SETTINGS = ("t_end", "output_dt", "gauge_dt", "checkpoint_every_steps", "checkpoint_every_s",
            "min_dt", "min_pressure")


def default_settings():
    """The run settings' defaults, as ``cases/_common.toml`` declares them."""
    table = tomllib.loads(resources.files("hybrid_uwx.cases").joinpath("_common.toml")
                          .read_text())
    return {key: spec["default"] for key, spec in table["parameters"].items()
            if key in SETTINGS and key != "t_end"}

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
    with StopFlag() as stop:
        if resume:
            out, case, found = _open_resume(out)
        else:
            if not isinstance(case, Case):
                case = load_case(case)
            out = _prepare_output(out, fresh=True)
            found = None
            (out / "case.toml").write_text(case.to_toml())
        solver, gauges = case.build()
        solver = distribute(solver, case.name)
        module = importlib.import_module(f"hybrid_uwx.cases.{case.setup}")
        if hasattr(module, "callbacks"):
            extra_callbacks = list(module.callbacks(case, solver, out)) + list(extra_callbacks)
        settings = {key: case[key] for key in SETTINGS}
        loop, info, record = _run_folder(solver, out, case.name, settings, gauges,
                                         extra_callbacks, found, quiet, stop)
    summary = _summary(solver, loop, info, record, out, gauges,
                       {"case": case.name, "case_sha256": case.digest()})
    times, table = read_gauges(out / "gauges.csv")
    if hasattr(module, "summarize"):
        summary["gauges"] = module.summarize(case, times, table, gauges, summary["gauges"])
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if not quiet:
        print(f"hybrid-uwx: {case.name} finished: {loop.step} steps, t = {solver.time:.6g} s "
              f"in {loop.wall_s():.1f} s; output in {out}")
    return summary


def run_solver(solver, out, t_end, gauges=None, name="run", resume=False, quiet=True,
               extra_callbacks=(), **settings):
    """Run any solver (``core.protocol.Solver``) into folder ``out`` with the callbacks of
    a case run: gauges ``{name: (x, y, z)}``, frames, checkpoints, health, progress and
    ``summary.json``; ``settings`` are the run settings of a case (``SETTINGS``: t_end
    aside, output_dt, gauge_dt, checkpoint_every_steps, checkpoint_every_s, min_dt,
    min_pressure), defaulting to those of ``_common.toml``.  With ``resume``, ``solver``
    (built as for the first run) continues from the newest valid checkpoint of ``out``.
    Returns the summary dict."""
    unknown = sorted(set(settings) - set(SETTINGS))
    if unknown:
        raise TypeError(f"unknown run settings {unknown}; known: {SETTINGS}")
    resolved = dict(default_settings(), **settings, t_end=float(t_end))
    with StopFlag() as stop:
        out = _prepare_output(out, fresh=not resume)
        found = None
        if resume:
            found = ckpt.latest_checkpoint(out, set_aside=True)
            if found is None:
                raise UserError(f"cannot resume: no valid checkpoint in "
                                f"'{out / ckpt.CHECKPOINT_DIR}'")
        loop, info, record = _run_folder(solver, out, name, resolved, dict(gauges or {}),
                                         extra_callbacks, found, quiet, stop)
    summary = _summary(solver, loop, info, record, out, dict(gauges or {}), {"case": name})
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def _run_folder(solver, out, name, settings, gauges, extra_callbacks, found, quiet, stop):
    """Compose the loop of a run folder, start or restore it, and step it to the end."""
    names = list(gauges)
    points = np.array([gauges[n] for n in names], dtype=float).reshape(-1, 3)
    record = run_record()
    info = callbacks.RunInfo(record["threads"])
    with contextlib.ExitStack() as stack:
        log = Progress(out / "run.log", settings["t_end"], solver.n_items, quiet=quiet)
        stack.callback(log.close)
        gauge_callback = callbacks.Gauges(points, names, settings["gauge_dt"], run_dir=out)
        stack.callback(gauge_callback.close)
        loop = TimeLoop(
            solver, settings["t_end"],
            [info, callbacks.Health(settings["min_pressure"]), *extra_callbacks,
             gauge_callback, callbacks.Frames(out, settings["output_dt"]),
             callbacks.Progress(log),
             callbacks.Checkpoints(out, settings["checkpoint_every_steps"],
                                   settings["checkpoint_every_s"], stop)],
            min_dt=settings["min_dt"], fail=_failure_handler(out, log),
            diagnose=lambda s: callbacks.state_problem(s, settings["min_pressure"]))
        if found is not None:
            _restore(out, name, loop, found, record, log)
        else:
            log.message(f"running {name}: {solver.n_items} items, "
                        f"t_end = {settings['t_end']:g} s, output in {out}")
            loop.start()
        if not loop.finished:
            log.begin(loop.step, solver.time)
            try:
                loop.run()
            except Interrupted as err:
                log.message(str(err), echo=False)
                raise
    return loop, info, record


def _restore(out, name, loop, found, record, log):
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
        log.message(f"{name} in {out} had already finished at step {loop.step}, "
                    f"t = {loop.solver.time:.6g} s; summary written again")
        return
    log.message(f"resumed {name} from {path.name} at step {loop.step}, "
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
    out = {"mass_rel_error": mass, "momentum_abs_change": momentum,
           "energy_rel_error": abs(d1["energy"] - d0["energy"]) / scale,
           "initial": d0, "final": d1}
    if "accounted_mass" in d0 and "accounted_mass" in d1:
        # grids with open faces: the content plus what has left through them
        out["accounted_mass_rel_error"] = (abs(d1["accounted_mass"] - d0["accounted_mass"])
                                           / max(abs(d0["accounted_mass"]), 1e-300))
        out["accounted_energy_rel_error"] = (
            abs(d1["accounted_energy"] - d0["accounted_energy"])
            / max(abs(d0["accounted_energy"]), 1e-300))
    return out


def _summary(solver, loop, info, record, out, gauges, head):
    summary = dict(head)
    summary.update({
        "n_particles": solver.n_items, "n_items": solver.n_items,
        "n_steps": loop.step, "t_end": solver.time, "wall_s": loop.wall_s(),
        "threads": record["threads"], "version": record["version"],
        "git_commit": record["git_commit"], "dependencies": record["dependencies"],
        "host": record["host"], "threading_layer": record["threading_layer"],
        "started": info.state["started"], "finished": now(),
        "resumed": info.state["resumed"], "peak_memory_mb": peak_memory_mb(),
        "record": record,
        "conservation": _conservation(info.state["diag0"], solver.diagnostics())})
    _, table = read_gauges(out / "gauges.csv")
    gauge_summary = {}
    for name in gauges:
        # a gauge with no fluid in reach reads NaN; the peak is over the samples it had
        p = table[f"{name}_pressure_pa"]
        p = p[np.isfinite(p)]
        gauge_summary[name] = {"position_m": list(map(float, gauges[name])),
                               "peak_pa": float(p.max()) if p.size else None}
    summary["gauges"] = gauge_summary
    # callbacks with figures of their own (a bubble record) add them under their name
    for cb in loop.callbacks:
        if hasattr(cb, "summary"):
            summary[cb.name] = cb.summary()
    return summary
