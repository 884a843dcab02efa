"""The particle set: one registry of per-particle arrays, with persistent ids.

Row i of every array is particle i.  The core arrays are

    position, velocity (n, d) [m], [m/s]; density [kg/m^3], mass [kg], pressure [Pa],
    internal_energy (specific) [J/kg], smoothing_length [m] (n,); material (n,) index into
    the run's material table; kind (n,): FLUID, WALL (a fixed ghost particle inside a wall,
    Marrone et al. 2011) or BUFFER (values imposed from outside, e.g. by a coupled grid);

and a solver registers what else it keeps per particle (``register``: wall mirror points,
the free-surface indicator, the pair-list excursions, ...).  Reordering (``take``),
removing (``remove``), adding (``add``), checkpoints (``get_state``/``from_state``) and
output go through the registry, so a new per-particle array is one ``register`` call.

Each particle carries an integer ``id`` that never changes and is never reused: ``add``
hands out ``next_id``, ``next_id + 1``, ...  The set also holds the random generator of
every draw made during a run (``rng``), whose state is checkpointed with it, so a resumed
run draws what the uninterrupted run drew.
"""
import json

import numpy as np

FLUID = 0
WALL = 1
BUFFER = 2
KIND_NAMES = {FLUID: "fluid", WALL: "wall ghost", BUFFER: "buffer"}

CORE = ("position", "velocity", "density", "mass", "pressure", "internal_energy",
        "smoothing_length", "material", "kind")
# the fill value of a core array in rows made by ``add`` without a value for it
_CORE_FILL = {"velocity": 0.0, "pressure": 0.0, "internal_energy": 0.0, "material": 0,
              "kind": FLUID}


class ParticleSet:
    """Per-particle arrays in one registry, with persistent ids (module docstring).

    ``arrays``: name -> array with one row per particle (every core name required);
    ``ids`` default to 0 .. n-1 and ``next_id`` to one past the largest id."""

    def __init__(self, arrays, ids=None, next_id=None, rng=None):
        missing = [name for name in CORE if name not in arrays]
        if missing:
            raise ValueError(f"a particle set needs the arrays {missing}")
        n = np.asarray(arrays["position"]).shape[0]
        registry = {}
        for name, a in arrays.items():
            a = np.ascontiguousarray(a)
            if a.shape[0] != n:
                raise ValueError(f"array {name!r} has {a.shape[0]} rows, position has {n}")
            registry[name] = a
        object.__setattr__(self, "_arrays", registry)
        object.__setattr__(self, "_fill", dict(_CORE_FILL))
        ids = np.arange(n, dtype=np.int64) if ids is None else np.asarray(ids, np.int64)
        self.id = np.ascontiguousarray(ids)
        self.next_id = int(next_id) if next_id is not None else int(ids.max(initial=-1) + 1)
        self.rng = rng if rng is not None else np.random.default_rng(0)

    # ------------------------------------------------------------------ registry
    def __getattr__(self, name):
        try:
            return object.__getattribute__(self, "_arrays")[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        if name in self._arrays:
            a = np.ascontiguousarray(value)
            if a.shape[0] != self.n:
                raise ValueError(f"array {name!r} must keep {self.n} rows")
            self._arrays[name] = a
        else:
            object.__setattr__(self, name, value)

    @property
    def n(self):
        return self._arrays["position"].shape[0]

    @property
    def dim(self):
        return self._arrays["position"].shape[1]

    def names(self):
        """Names of every registered array (core first)."""
        return list(self._arrays)

    def register(self, name, fill, tail=(), dtype=np.float64, values=None):
        """Add the per-particle array ``name`` of shape (n, *tail): ``values`` or ``fill``;
        rows made later by ``add`` get ``fill`` unless given."""
        if name in self._arrays or name in ("id",):
            raise ValueError(f"particle array {name!r} is already registered")
        if values is None:
            a = np.full((self.n,) + tuple(tail), fill, dtype=dtype)
        else:
            a = np.ascontiguousarray(values, dtype=dtype).reshape((self.n,) + tuple(tail))
        self._arrays[name] = a
        self._fill[name] = fill

    def arrays(self):
        """Name -> array for every registered array and ``id`` (the arrays themselves)."""
        out = dict(self._arrays)
        out["id"] = self.id
        return out

    # ------------------------------------------------------------------ operations
    def take(self, order):
        """Keep the particles ``order`` (indices) in that order, in every array."""
        order = np.asarray(order)
        for name, a in self._arrays.items():
            self._arrays[name] = np.ascontiguousarray(a[order])
        self.id = np.ascontiguousarray(self.id[order])

    def remove(self, mask):
        """Remove the particles where ``mask`` (n,) is True; returns their ids."""
        mask = np.asarray(mask, dtype=bool)
        gone = self.id[mask]
        self.take(np.flatnonzero(~mask))
        return gone

    def add(self, **values):
        """Append k particles: ``position`` (k, d) and any other registered array by name
        (broadcast to k rows); ``density``, ``mass`` and ``smoothing_length`` are required,
        the rest default to their fill values.  Returns the new ids, ``next_id`` onwards."""
        unknown = sorted(set(values) - set(self._arrays))
        if unknown:
            raise ValueError(f"unknown particle arrays {unknown}")
        position = np.asarray(values["position"], dtype=np.float64).reshape(-1, self.dim)
        k = position.shape[0]
        for name in ("density", "mass", "smoothing_length"):
            if name not in values:
                raise ValueError(f"adding particles needs {name!r}")
        for name, a in self._arrays.items():
            tail = a.shape[1:]
            given = values.get(name, self._fill.get(name))
            if given is None:
                raise ValueError(f"adding particles needs {name!r} (it has no fill value)")
            new = np.broadcast_to(np.asarray(given, dtype=a.dtype), (k,) + tail)
            self._arrays[name] = np.concatenate([a, new])
        ids = np.arange(self.next_id, self.next_id + k, dtype=np.int64)
        self.id = np.concatenate([self.id, ids])
        self.next_id += k
        return ids

    @staticmethod
    def concatenate(sets):
        """One set holding the particles of ``sets`` one after the other (ids 0 .. n-1);
        the arrays registered in every set."""
        names = [name for name in sets[0].names() if all(name in s._arrays for s in sets)]
        return ParticleSet({name: np.concatenate([s._arrays[name] for s in sets])
                            for name in names})

    # ------------------------------------------------------------------ checkpoints
    def get_state(self, prefix="particles/"):
        """Flat HDF5-storable dict: every array, the ids, next_id, the fill values and
        the generator's state."""
        out = {prefix + name: a for name, a in self._arrays.items()}
        out[prefix + "id"] = self.id
        out[prefix + "next_id"] = self.next_id
        out[prefix + "fill"] = json.dumps({k: (v.item() if hasattr(v, "item") else v)
                                           for k, v in self._fill.items()})
        out[prefix + "rng"] = json.dumps(self.rng.bit_generator.state)
        return out

    @classmethod
    def from_state(cls, data, prefix="particles/"):
        """The set ``get_state`` described."""
        skip = {prefix + k for k in ("id", "next_id", "fill", "rng")}
        arrays = {k[len(prefix):]: np.asarray(v) for k, v in data.items()
                  if k.startswith(prefix) and k not in skip}
        ordered = {name: arrays.pop(name) for name in CORE}
        ordered.update(arrays)
        rng = np.random.default_rng()
        rng.bit_generator.state = json.loads(data[prefix + "rng"])
        out = cls(ordered, data[prefix + "id"], int(data[prefix + "next_id"]), rng)
        out._fill.update(json.loads(data[prefix + "fill"]))
        return out


def make_particles(position, velocity=None, density=1000.0, mass=None, pressure=0.0,
                   internal_energy=0.0, smoothing_length=None, material=0, kind=FLUID):
    """A ParticleSet from positions (n, d), broadcasting scalars; ``mass`` and
    ``smoothing_length`` are required (no hidden spacing)."""
    position = np.ascontiguousarray(position, dtype=np.float64)
    n, dim = position.shape

    def full(v, dtype=np.float64):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=dtype), (n,)).copy())

    if velocity is None:
        velocity = np.zeros((n, dim))
    if mass is None or smoothing_length is None:
        raise ValueError("make_particles needs mass and smoothing_length")
    return ParticleSet({
        "position": position,
        "velocity": np.ascontiguousarray(velocity, dtype=np.float64).reshape(n, dim),
        "density": full(density), "mass": full(mass), "pressure": full(pressure),
        "internal_energy": full(internal_energy), "smoothing_length": full(smoothing_length),
        "material": full(material, np.int64), "kind": full(kind, np.int64)})
