"""Free-field gas bubble in axisymmetric (r, z) SPH: the seed paper's bubble (R0 = 0.556 m,
3 MPa gas in water at 1e5 Pa) without the wall, against the Rayleigh-Plesset equation in
the case's finite water ball (``cases.bubble``)."""
from . import bubble
from .bubble import SCALE_LABELS, SCALES_NOTE, scales  # noqa: F401  (the case hooks)


def check(case):
    bubble.check(case, 3)


def build(case):
    return bubble.build_free(case, axisymmetric=True)


def callbacks(case, solver, out=None):
    return bubble.free_callbacks(case, solver, axisymmetric=True, run_dir=out)
