"""The contract between a solver and the time loop (``hybrid_uwx.driver``).

Physics lives apart from the loop: a solver owns its state and knows how to advance it; the
driver owns stepping to ``t_end``, output frames, gauges, checkpoints, progress, health
checks and the run record.  Every solver (SPH 1D/2D/3D/axisymmetric, FV, the 1D spherical
reference, the coupled solver) implements this protocol, so every case runs through the same
loop and gains checkpoints and resume for free.
"""
from typing import Protocol

import numpy as np


class Solver(Protocol):
    """What the driver needs from a solver.

    Attributes
    ----------
    time : float        simulated time [s] of the current state
    n_items : int       number of particles or cells (for progress and the run record)
    """

    time: float
    n_items: int

    def stable_dt(self) -> float:
        """Largest stable time step [s] for the current state."""

    def advance(self, dt: float) -> None:
        """Advance the state by one step of ``dt`` seconds (all stages) and update ``time``."""

    def fields(self) -> dict:
        """Output fields: ``{"position": (n, 3) float64, name: (n,) or (n, 3) array}``.

        Names are shared by all solvers: density, pressure, velocity, internal_energy, mass,
        smoothing_length (SPH), material, kind.  Cell solvers give cell centres as position.
        """

    def probe(self, points: np.ndarray) -> np.ndarray:
        """Pressure [Pa] interpolated at ``points`` (m, 3); used by gauges."""

    def health(self) -> str | None:
        """``None`` when the state is sound, else a one-line message naming the item
        (particle or cell index and position), the quantity and its value (NaN, negative
        density, pressure below the cut-off)."""

    # optional: ``is_sound(min_pressure) -> bool``, True when ``health`` would find nothing
    # and no field is non-finite, no density <= 0 and no pressure below ``min_pressure``;
    # a fast path the driver asks first (``driver._state_problem``)

    def diagnostics(self) -> dict:
        """Conserved totals: ``{"mass": .., "momentum": [..], "energy": ..}``."""

    def get_state(self) -> dict:
        """Everything needed to continue bit-for-bit: arrays and scalars (HDF5-storable)."""

    def set_state(self, state: dict) -> None:
        """Restore what ``get_state`` returned."""
