"""The particle set (``sph.particles.ParticleSet``): every registered array stays aligned
with its particle's id through add, remove and reorder; ids are never reused; the
checkpoint state gives back the same set, the generator's state included."""
import numpy as np
import pytest

from hybrid_uwx.sph.particles import BUFFER, FLUID, ParticleSet, make_particles


def _set(n=10, dim=2):
    x = np.arange(n * dim, dtype=float).reshape(n, dim)
    s = make_particles(x, density=1000.0 + np.arange(n), mass=np.arange(n) + 0.5,
                       smoothing_length=0.1, internal_energy=np.arange(n) * 2.0)
    s.register("indicator", 1.0)
    s.register("mirror", 0.0, (dim,))
    return s


def _signature(s):
    """Each array's rows keyed by id: what a particle 'is', independent of order."""
    return {int(i): {name: np.asarray(a[k]).tolist() for name, a in s.arrays().items()
                     if name != "id"} for k, i in enumerate(s.id)}


def test_take_reorders_every_array_with_its_id():
    s = _set()
    before = _signature(s)
    order = np.random.default_rng(0).permutation(s.n)
    s.take(order)
    assert s.id.tolist() == order.tolist()
    assert _signature(s) == before


def test_remove_and_add_keep_arrays_aligned_and_never_reuse_ids():
    s = _set()
    seen = set(s.id.tolist())
    rng = np.random.default_rng(1)
    for cycle in range(20):
        before = _signature(s)
        gone = s.remove(rng.random(s.n) < 0.3)
        after = _signature(s)
        assert set(after) == set(before) - set(gone.tolist())
        assert all(after[i] == before[i] for i in after)
        k = int(rng.integers(1, 5))
        new = s.add(position=rng.random((k, 2)), density=999.0, mass=1.0,
                    smoothing_length=0.2, kind=BUFFER)
        assert not (set(new.tolist()) & seen), "an id was handed out twice"
        seen |= set(new.tolist())
        assert s.next_id == max(seen) + 1
        rows = np.isin(s.id, new)
        assert np.all(s.kind[rows] == BUFFER) and np.all(s.indicator[rows] == 1.0)
        assert np.all(s.mirror[rows] == 0.0) and np.all(s.velocity[rows] == 0.0)
        s.take(rng.permutation(s.n))
        assert all(_signature(s)[i] == after[i] for i in after)
        assert len(set(s.id.tolist())) == s.n
    assert np.all(s.kind[~np.isin(s.id, np.arange(10))] == BUFFER)
    assert np.all(s.kind[np.isin(s.id, np.arange(10))] == FLUID)


def test_adding_needs_the_arrays_without_a_fill_value():
    s = _set()
    with pytest.raises(ValueError, match="mass"):
        s.add(position=np.zeros((1, 2)), density=1.0, smoothing_length=0.1)
    with pytest.raises(ValueError, match="unknown"):
        s.add(position=np.zeros((1, 2)), density=1.0, mass=1.0, smoothing_length=0.1,
              colour=3)


def test_checkpoint_state_gives_back_the_same_set_and_generator():
    s = _set()
    s.remove(np.arange(s.n) % 3 == 0)
    s.add(position=np.ones((2, 2)), density=1.0, mass=1.0, smoothing_length=0.1)
    s.rng.random(5)
    back = ParticleSet.from_state(s.get_state())
    assert back.names() == s.names()
    for name, a in s.arrays().items():
        np.testing.assert_array_equal(back.arrays()[name], a)
        assert back.arrays()[name].dtype == a.dtype
    assert back.next_id == s.next_id
    np.testing.assert_array_equal(back.rng.random(4), s.rng.random(4))
    # rows made after the restore get the registered fill values
    back.add(position=np.zeros((1, 2)), density=1.0, mass=1.0, smoothing_length=0.1)
    assert back.indicator[-1] == 1.0
