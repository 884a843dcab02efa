"""Pointwise kernels shared by the FV loops: the MUSCL slope limiter.

``fast_sweep.py`` reconstructs the primitive state of each cell with a limited slope from its
backward and forward differences (van Leer 1979); the limiter codes are also the solver's
``limiter`` argument.
"""
from numba import njit

FIRST_ORDER, MINMOD, VAN_LEER, MC = 0, 1, 2, 3
LIMITERS = {"first_order": FIRST_ORDER, "minmod": MINMOD, "vanleer": VAN_LEER, "mc": MC}


@njit(cache=True, inline="always", error_model="numpy")
def limited_slope(dm, dp, limiter):
    """Limited cell slope from the backward and forward differences (Sweby 1984; Toro ch. 13):
    minmod(dm, dp); van Leer 2 dm dp/(dm + dp) for dm dp > 0; MC minmod(2dm, 2dp, (dm+dp)/2)."""
    if limiter == FIRST_ORDER or dm * dp <= 0.0:
        return 0.0
    if limiter == MINMOD:
        return dm if abs(dm) < abs(dp) else dp
    if limiter == VAN_LEER:
        return 2.0 * dm * dp / (dm + dp)
    a = 0.5 * (dm + dp)
    b = 2.0 * dm
    c = 2.0 * dp
    m = min(abs(a), abs(b), abs(c))
    return m if a > 0.0 else -m
