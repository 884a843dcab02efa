"""Hybrid SPH / finite-volume toolkit for near-field underwater explosions.

Library use mirrors the command line::

    import hybrid_uwx
    case = hybrid_uwx.load_case("undex-axisym", ["dx=0.002", "t_end=1e-4"])
    summary = hybrid_uwx.run(case, out="runs/shock")
"""
__version__ = "0.1.0"

from . import _cache_guard  # noqa: E402

_cache_guard.check()


def load_case(case=None, overrides=None):
    """Resolve a built-in case name or a TOML file plus overrides (see hybrid_uwx.io.case);
    no case: the default one, ``hybrid_uwx.io.case.DEFAULT_CASE``."""
    from .io.case import DEFAULT_CASE, load_case as _load
    return _load(DEFAULT_CASE if case is None else case, overrides)


def run(case, out="runs/out", resume=False, quiet=False):
    """Run a case into folder ``out``; returns the summary dict (see hybrid_uwx.driver)."""
    from .driver import run as _run
    return _run(case, out=out, resume=resume, quiet=quiet)
