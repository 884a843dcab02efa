"""The one time loop every run goes through.

``TimeLoop(solver, t_end, callbacks).run()`` steps the solver with its stable step, bounded
by what each callback asks (``max_dt``) and by ``t_end``, and after each step runs the
callbacks that are due, in their order.  The loop checks the step before taking it (not
finite, below ``min_dt`` or below ``DT_COLLAPSE_FRACTION`` of the first step) and hands
any problem to ``fail``.  Its state (step, first step, finished, and each callback's own
state under its name) is what a checkpoint stores beside the solver's, so that a resumed
loop continues exactly where the interrupted one was.

The driver (``hybrid_uwx.driver``) composes the callbacks of a run folder; library code
(tests, validation scripts) uses the loop with in-memory callbacks such as
``callbacks.GaugeRecord``.
"""
import math
import time

from ..errors import RunFailure

# the run stops when the stable step falls below this fraction of the first one
DT_COLLAPSE_FRACTION = 1e-6
# a time within this fraction of the end time counts as the end
END_TOLERANCE = 1e-12


class TimeLoop:
    """Steps ``solver`` to ``t_end`` and runs ``callbacks`` around the steps.

    ``diagnose(solver)`` names what is wrong with a state whose stable step is not
    finite (``callbacks.state_problem``).  ``fail(loop, problem)`` is called with a one-line description when the state or the
    step goes wrong; it must raise (the default raises ``RunFailure`` naming step and
    time).  ``wall_s`` accumulates the wall-clock seconds spent stepping, across resumes."""

    def __init__(self, solver, t_end, callbacks=(), min_dt=0.0, fail=None, max_steps=None,
                 diagnose=None):
        self.solver = solver
        self.t_end = float(t_end)
        self.callbacks = list(callbacks)
        names = [cb.name for cb in self.callbacks]
        if len(set(names)) != len(names):
            raise ValueError(f"callback names must be unique, got {names}")
        self.min_dt = float(min_dt)
        self.max_steps = max_steps
        self._fail = fail
        self._diagnose = diagnose
        self.step = 0
        self.dt0 = None
        self.last_dt = 0.0
        self.finished = False
        self._wall_before = 0.0
        self._clock = None

    # ------------------------------------------------------------------ state
    def wall_s(self):
        """Wall-clock seconds spent in this loop's stepping, including before a resume."""
        if self._clock is None:
            return self._wall_before
        return self._wall_before + time.monotonic() - self._clock

    def get_state(self):
        return {"step": self.step, "dt0": self.dt0, "finished": self.finished,
                "wall_s": self.wall_s(),
                "callbacks": {cb.name: cb.get_state() for cb in self.callbacks}}

    def set_state(self, state):
        self.step = int(state["step"])
        self.dt0 = state["dt0"]
        self.finished = bool(state["finished"])
        self._wall_before = float(state["wall_s"])
        saved = state.get("callbacks", {})
        for cb in self.callbacks:
            if cb.name in saved:
                cb.set_state(saved[cb.name])

    # ------------------------------------------------------------------ stepping
    def fail(self, problem):
        if self._fail is not None:
            self._fail(self, problem)
        raise RunFailure(f"step {self.step}, t = {self.solver.time:.6g} s: {problem}")

    def start(self):
        """A fresh run: every callback's ``start`` (step-0 gauges, frame, checkpoint)."""
        for cb in self.callbacks:
            cb.start(self)

    def at_end(self):
        return self.solver.time >= self.t_end * (1.0 - END_TOLERANCE)

    def done(self):
        return self.at_end() or (self.max_steps is not None and self.step >= self.max_steps)

    def check_dt(self, dt):
        """Stop on a non-finite step or one that has collapsed."""
        if self.dt0 is None:
            self.dt0 = dt
        if not math.isfinite(dt):
            problem = self._diagnose(self.solver) if self._diagnose is not None else None
            self.fail(problem or f"time step is {dt}")
        if dt < self.min_dt or dt < DT_COLLAPSE_FRACTION * self.dt0:
            self.fail(f"time step collapsed to {dt:.3g} s (first step {self.dt0:.3g} s, "
                      f"min_dt {self.min_dt:.3g} s)")

    def run(self):
        """Step to ``t_end`` (unless the loop had finished), then every ``finish``; with
        ``max_steps``, stop after that many steps in all, unfinished."""
        if self.finished:
            return
        self._clock = time.monotonic()
        try:
            while not self.done():
                dt = self.solver.stable_dt()
                self.check_dt(dt)
                bound = min([self.t_end - self.solver.time]
                            + [cb.max_dt(self) for cb in self.callbacks])
                self.solver.advance(min(dt, bound))
                self.last_dt = min(dt, bound)
                self.step += 1
                for cb in self.callbacks:
                    if cb.due(self):
                        cb(self)
            if self.at_end():  # (not when stopped by max_steps: it can go on)
                self.finished = True
                for cb in self.callbacks:
                    cb.finish(self)
        finally:
            self._wall_before = self.wall_s()
            self._clock = None


def run_to(solver, t_end, callbacks=(), **options):
    """Step ``solver`` to ``t_end`` through a ``TimeLoop`` (no run folder); returns the
    loop (its ``step`` is the number of steps taken, its callbacks hold what they
    recorded)."""
    loop = TimeLoop(solver, t_end, callbacks, **options)
    loop.start()
    loop.run()
    return loop
