"""The solver's pair loops visit each pair of fluid particles once and add to both
(``equations.fluid_rates_pairs``, ``operators.renormalised_gradients_pairs``, in Cartesian
and (r, z) runs).  Checked against the per-target loops (``equations.fluid_rates``,
``operators.renormalised_gradients``), which sum every target's own list.  Both call the
same pair terms (``sph.pair_terms``): the traversals differ in which pairs they visit, in
the second particle's side of each pair (the vectors reversed, the roles swapped) and in
the scatter, so on the same particles they must agree to round-off, on states with
periodic images, wall ghosts, symmetry planes, axis images, several materials, variable
h, the standard, ring and corrected forces, both viscosity forms and shifting; and the
pair-once sums, whose order the chunks fix, must not depend on the thread count.
"""
import numba
import numpy as np
import pytest

import hybrid_uwx.sph.solver as solver_module
from hybrid_uwx.io.case import load_case
from hybrid_uwx.sph.equations import fluid_rates, fluid_rates_pairs
from hybrid_uwx.sph.neighbours import MIN_CHUNK, pair_chunks
from hybrid_uwx.sph.operators import renormalised_gradients, renormalised_gradients_pairs

CASES = [
    ("periodic-box", ["dim=2", "cells=40", "velocity=1.0"], True),
    ("periodic-box", ["dim=3", "cells=14", "velocity=1.0"], False),
    ("dambreak-2d", ["dx=0.0146"], True),
    ("hydrostatic-2d", [], False),
    ("undex-3d", ["dx=0.009", "size=0.46"], False),
    # (r, z): the corrected ring force with the bulk viscosity (the case's default), and
    # the standard ring force with the Monaghan viscosity, both with shifting
    ("undex-axisym", ["dx=0.009", "size=0.46"], True),
    ("undex-axisym", ["dx=0.009", "size=0.46", "pressure_force=standard",
                      "viscosity_form=monaghan", "alpha=1.0", "beta=2.0"], True),
]
RENORMALISATION_CASES = CASES + [("undex-axisym", ["dx=0.009", "size=0.46"], False)]


def captured_call(name, overrides, want_shift, monkeypatch, which="rates"):
    """The arguments of the solver's pair-once rates (or renormalisation) call at the
    state after two steps, with its outputs as the call left them."""
    solver, _ = load_case(name, overrides).build()
    for _ in range(2):
        solver.advance(solver.stable_dt())
    got = {}
    if which == "rates":
        owner, attr, outputs = solver_module, "fluid_rates_pairs", range(-5, 0)
    else:
        owner, attr, outputs = solver_module.operators, "renormalised_gradients_pairs", \
            (13, 14, 15, 16, 19)
    real = getattr(owner, attr)

    def spy(*args):
        real(*args)
        # copies: the solver edits some outputs afterwards (the sponge, the bulk viscosity)
        args = list(args)
        for k in outputs:
            args[k] = args[k].copy()
        got["args"] = tuple(args)

    monkeypatch.setattr(owner, attr, spy)
    s = solver.particles
    solver._evaluate(s.position.copy(), s.velocity.copy(), s.density.copy(),
                     s.internal_energy.copy(), s.smoothing_length.copy(),
                     want_shift=want_shift)
    return solver, got["args"]


@pytest.mark.parametrize("name, overrides, want_shift", CASES)
def test_pair_once_loop_equals_the_per_target_loop(name, overrides, want_shift, monkeypatch):
    _, args = captured_call(name, overrides, want_shift, monkeypatch)
    targets, target_of, starts, offsets, neighbours = args[:5]
    physics, (drho, dv, de, shift_sum, max_mu) = args[5:-5], args[-5:]
    want = physics[-3]
    nt = targets.size
    reference = [np.empty(nt), np.empty((nt, 3)), np.empty(nt), np.empty((nt, 3)),
                 np.empty(nt)]
    fluid_rates(targets, offsets, neighbours, *physics, *reference)
    names = ["drho", "dv", "de", "shift_sum", "max_mu"] if want else \
        ["drho", "dv", "de", "max_mu"]
    outputs = dict(zip(["drho", "dv", "de", "shift_sum", "max_mu"],
                       [drho, dv, de, shift_sum, max_mu]))
    expected = dict(zip(["drho", "dv", "de", "shift_sum", "max_mu"], reference))
    for key in names:
        scale = np.abs(expected[key]).max()
        assert scale > 0.0, key
        np.testing.assert_allclose(outputs[key], expected[key], rtol=0, atol=1e-12 * scale,
                                   err_msg=key)


@pytest.mark.parametrize("name, overrides, want_shift", RENORMALISATION_CASES)
def test_pair_once_renormalisation_equals_the_per_target_pass(name, overrides, want_shift,
                                                              monkeypatch):
    _, args = captured_call(name, overrides, want_shift, monkeypatch, "renormalisation")
    (targets, target_of, starts, offsets, neighbours, x, volume, h, dim, material, field_a,
     field_b, want_b, correction, indicator, grad_a, grad_b, vector, want_div,
     divergence) = args
    nt = targets.size
    expected = [np.empty((nt, 3, 3)), np.empty(nt), np.empty((nt, 3)), np.empty((nt, 3)),
                np.empty(nt)]
    renormalised_gradients(targets, offsets, neighbours, x, volume, h, dim, material,
                           field_a, field_b, want_b, *expected[:4], vector, want_div,
                           expected[4])
    names = ["correction", "indicator", "grad_rho", "grad_indicator", "divergence"]
    used = [True, True, True, want_b, want_div]
    got_all = [correction, indicator, grad_a, grad_b, divergence]
    # the indicator is the smallest eigenvalue by Smith's closed form, whose acos loses up
    # to half the digits where the eigenvalues nearly coincide (M close to the identity on
    # a lattice): round-off in M of 1e-16 moves it by up to sqrt(1e-16)
    tolerance = {"indicator": 1e-8}
    for key, use, got, ref in zip(names, used, got_all, expected):
        if not use:
            continue
        scale = np.abs(ref).max()
        assert scale > 0.0, key
        np.testing.assert_allclose(got, ref, rtol=0, atol=tolerance.get(key, 1e-12) * scale,
                                   err_msg=key)


@pytest.mark.parametrize("which", ["rates", "renormalisation"])
@pytest.mark.parametrize("name, overrides", [("dambreak-2d", ["dx=0.0146"]),
                                             ("undex-axisym", ["dx=0.009", "size=0.46"])])
def test_pair_once_loops_do_not_depend_on_the_thread_count(name, overrides, which,
                                                           monkeypatch):
    _, args = captured_call(name, overrides, True, monkeypatch, which)
    if which == "rates":
        function, outputs = fluid_rates_pairs, range(len(args) - 5, len(args))
    else:
        function, outputs = renormalised_gradients_pairs, (13, 14, 15, 16, 19)
    threads = numba.get_num_threads()
    results = []
    try:
        for n in sorted({1, threads}):
            numba.set_num_threads(n)
            call = list(args)
            for k in outputs:
                call[k] = np.zeros_like(args[k])   # outputs a pass leaves alone stay 0
            function(*call)
            results.append([call[k] for k in outputs])
    finally:
        numba.set_num_threads(threads)
    for first, other in zip(results[0], results[-1]):
        assert np.array_equal(first, other)


def test_chunks_leave_a_chunk_between_concurrent_writers(monkeypatch):
    _, args = captured_call("periodic-box", ["dim=2", "cells=100", "velocity=1.0"], False,
                            monkeypatch)
    targets, target_of, starts, offsets, neighbours = args[:5]
    assert starts[0] == 0 and starts[-1] == targets.size
    assert (starts.size - 1) % 2 == 0 and starts.size - 1 > 2
    assert np.all(np.diff(starts) >= MIN_CHUNK)
    tj = target_of[neighbours[:offsets[-1]]]
    owner = np.repeat(np.arange(targets.size), np.diff(offsets))
    chunk = np.searchsorted(starts, owner, side="right") - 1
    writes = tj > owner      # the rows a pair adds to besides its own
    # every row written from chunk k lies in chunk k or k + 1
    assert np.all(tj[writes] < starts[np.minimum(chunk[writes] + 2, starts.size - 1)])
    # and the lists are symmetric among the targets, which the loop relies on
    pairs = set(zip(owner[tj >= 0].tolist(), tj[tj >= 0].tolist()))
    assert all((b, a) in pairs for a, b in pairs)


def test_few_targets_make_two_chunks():
    offsets = np.array([0, 2, 4])
    neighbours = np.array([0, 1, 1, 0])
    starts = pair_chunks(offsets, neighbours, np.array([0, 1]))
    assert starts.tolist() == [0, 1, 2]
