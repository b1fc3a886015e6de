"""The reference interface the task layer tracks: a timed pose in the scenario frame.

:class:`~aquachat.vehicle.sim.TrackingTask` consumes anything that satisfies :class:`Trajectory`
(``duration`` in s and ``sample(t)``); the plant owns this protocol, and the guidance layer
(:mod:`aquachat.guidance`: helix, polyline, trapezoidal timing, sequences) implements it. Nothing
here depends on numba or on any other aquachat module.

Frame: scenario frame (x east, y north, z up, metres; yaw counter-clockwise from +x, radians).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

__all__ = ["Trajectory", "TrajectorySample"]

TrajectorySample = tuple[NDArray[np.float64], NDArray[np.float64], float, float]
"""(position (3,) m, velocity (3,) m/s, yaw rad, yaw rate rad/s), scenario frame."""


@runtime_checkable
class Trajectory(Protocol):
    """A timed reference: position, velocity, yaw and yaw rate in the scenario frame."""

    @property
    def duration(self) -> float:
        """Time (s) at which the trajectory ends (it holds its last pose afterwards)."""
        ...

    def sample(self, t: float) -> TrajectorySample:
        """Reference at time ``t`` (s): ``(pos[3] m, vel[3] m/s, yaw rad, yaw_rate rad/s)``."""
        ...
