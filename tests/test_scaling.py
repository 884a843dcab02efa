"""Hopkinson (cube-root) scaling of the UNDEX cases: with ``charge_mass`` changed and the
spacing scaled with r0, and nothing else set, each case runs, and its gauges at the same
R/r0 read the same peak at times (arrival, decay) and impulses larger by r0'/r0.

The equations (Euler with Mie-Gruneisen water and JWL products, SPH with h proportional
to dx, the sponge of width proportional to r0) have no length scale of their own, so a run
whose every length and time scales with r0 is the same discrete solution up to round-off:
the bound 1e-6 is round-off grown over the run.  The same runs' 7 and 9 r0 gauges then
stand against the 1D reference exactly as they do at 0.04 kg.

One length does not scale: undex-far-fv starts from a 1D run whose outer wall
``fv.undex.profile_from_spherical1d`` puts at max(0.3 m, 1.5 x the start radius), so its
water cells (a whole number of them between r0 and the wall) differ in width by up to half
a cell over the count, and the step at which the front passes the start radius falls at
another phase: the remapped shock sits up to half a 1D cell (r0/180) elsewhere.  Its bound
is 1e-3, the relative shift of the front over the cells of the grid.
"""
import pytest

from hybrid_uwx.driver import run
from hybrid_uwx.io.case import load_case
from hybrid_uwx.reference.empirical import charge_radius

SMALL, LARGE = 0.04, 0.5
RATIO = float(charge_radius(LARGE) / charge_radius(SMALL))  # 2.3208
ROUND_OFF = 1e-6
# t_end in r0 / c: past the 9 r0 peak (arrival 5.94 r0/c) by a little more than one decay
T_END_R0C = 7.5
C0 = 1480.0

# (case, spacing in r0, further settings, bound); the coarsest spacings the cases accept
CASES = [("undex-1d", 0.1, [], ROUND_OFF), ("undex-axisym", 0.5, [], ROUND_OFF),
         ("undex-far-fv", 0.25, [], 1e-3), ("undex-3d", 0.5, ["domain=ball"], ROUND_OFF)]


_RUNS = {}


def _run(tmp_path, name, charge_mass, cells_per_r0, extra):
    """The gauge summary of one run (each run made once per test session)."""
    key = (name, charge_mass, cells_per_r0, tuple(extra))
    if key not in _RUNS:
        r0 = float(charge_radius(charge_mass))
        case = load_case(name, [f"charge_mass={charge_mass}", f"dx={cells_per_r0 * r0}",
                                f"t_end={T_END_R0C * r0 / C0}"] + extra)
        _RUNS[key] = run(case, out=tmp_path / f"{name}-{charge_mass}", quiet=True)["gauges"]
    return _RUNS[key]


def _assert_hopkinson(small, large, bound=ROUND_OFF):
    assert set(small) == set(large) and any("9r0" in key for key in small)
    for key, a in small.items():
        b = large[key]
        assert b["peak_pa"] == pytest.approx(a["peak_pa"], rel=bound), key
        assert b["arrival_s"] == pytest.approx(RATIO * a["arrival_s"], rel=bound), key


@pytest.mark.parametrize("name, cells_per_r0, extra, bound", CASES)
def test_case_scales_with_the_charge(tmp_path, name, cells_per_r0, extra, bound):
    small = _run(tmp_path, name, SMALL, cells_per_r0, extra)
    large = _run(tmp_path, name, LARGE, cells_per_r0, extra)
    _assert_hopkinson(small, large, bound)


@pytest.mark.slow
def test_3d_cube_scales_with_the_charge(tmp_path):
    """The undex-3d default domain (the cube), charge_mass and dx alone changed."""
    _assert_hopkinson(_run(tmp_path, "undex-3d", SMALL, 0.5, []),
                      _run(tmp_path, "undex-3d", LARGE, 0.5, []))


def test_sph_stands_against_the_1d_reference_as_at_0_04_kg(tmp_path):
    """The axisymmetric run's 7 and 9 r0 peaks and arrivals differ from the 1D reference's
    at 0.5 kg by what they differ at 0.04 kg, so the 0.04 kg tolerances hold or fail alike."""
    def differences(charge_mass):
        sph = _run(tmp_path, "undex-axisym", charge_mass, 0.5, [])
        ref = _run(tmp_path, "undex-1d", charge_mass, 0.1, [])
        return {(d, k): (sph[f"{d}_{k}r0"]["peak_pa"] / ref[f"r_{k}r0"]["peak_pa"] - 1,
                         sph[f"{d}_{k}r0"]["arrival_s"] / ref[f"r_{k}r0"]["arrival_s"] - 1)
                for d in "zrd" for k in (7, 9)}
    small, large = differences(SMALL), differences(LARGE)
    for key, (peak, arrival) in small.items():
        assert large[key][0] == pytest.approx(peak, abs=ROUND_OFF), key
        assert large[key][1] == pytest.approx(arrival, abs=ROUND_OFF), key
