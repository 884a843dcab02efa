"""Free-field gas cylinder in plane 2D SPH: the bubble of ``bubble-free-axisym`` as a
cylinder, against the 2D Rayleigh-Plesset equation at the same outer radius
(``cases.bubble``)."""
from . import bubble
from .bubble import SCALE_LABELS, SCALES_NOTE, scales  # noqa: F401  (the case hooks)


def check(case):
    bubble.check(case, 2)


def build(case):
    return bubble.build_free(case, axisymmetric=False)


def callbacks(case, solver, out=None):
    return bubble.free_callbacks(case, solver, axisymmetric=False, run_dir=out)
