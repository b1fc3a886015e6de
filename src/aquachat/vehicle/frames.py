"""The one conversion boundary between the scenario frame and the NED frame.

Scenario frame (what users see): x east, y north, z up (0 at the surface, negative below), yaw
``psi_s``
counter-clockwise from +x (east). NED frame (dynamics): x north, y east, z down, yaw ``psi_n``
clockwise
from north. Hence ``x_n = y_s``, ``y_n = x_s``, ``z_n = -z_s``, ``psi_n = pi/2 - psi_s`` (wrapped to
[-pi, pi)) and, for rates, ``psi_n_dot = -psi_s_dot``. The map is its own inverse for positions and
velocities. All functions are vectorised over leading axes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "wrap_angle",
    "scenario_to_ned_position",
    "ned_to_scenario_position",
    "scenario_to_ned_yaw",
    "ned_to_scenario_yaw",
    "scenario_to_ned_yaw_rate",
    "ned_to_scenario_yaw_rate",
]


def wrap_angle(a: ArrayLike) -> NDArray[np.float64]:
    """Wrap angles (rad) to [-pi, pi)."""
    a = np.asarray(a, dtype=float)
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def scenario_to_ned_position(p: ArrayLike) -> NDArray[np.float64]:
    """Scenario (x east, y north, z up) -> NED (x north, y east, z down); shape (..., 3), m or
    m/s."""
    p = np.asarray(p, dtype=float)
    if p.shape[-1:] != (3,):
        raise ValueError(f"position must have last axis of length 3, got shape {p.shape}")
    return np.stack([p[..., 1], p[..., 0], -p[..., 2]], axis=-1)


def ned_to_scenario_position(p: ArrayLike) -> NDArray[np.float64]:
    """NED -> scenario frame; shape (..., 3). Inverse of :func:`scenario_to_ned_position`."""
    return scenario_to_ned_position(p)


def scenario_to_ned_yaw(psi_s: ArrayLike) -> NDArray[np.float64]:
    """Scenario yaw (CCW from east) -> NED yaw (CW from north), rad, wrapped."""
    return wrap_angle(np.pi / 2.0 - np.asarray(psi_s, dtype=float))


def ned_to_scenario_yaw(psi_n: ArrayLike) -> NDArray[np.float64]:
    """NED yaw -> scenario yaw, rad, wrapped. Inverse of :func:`scenario_to_ned_yaw`."""
    return wrap_angle(np.pi / 2.0 - np.asarray(psi_n, dtype=float))


def scenario_to_ned_yaw_rate(r_s: ArrayLike) -> NDArray[np.float64]:
    """Yaw rate scenario -> NED (sign flip), rad/s."""
    return -np.asarray(r_s, dtype=float)


def ned_to_scenario_yaw_rate(r_n: ArrayLike) -> NDArray[np.float64]:
    """Yaw rate NED -> scenario (sign flip), rad/s."""
    return -np.asarray(r_n, dtype=float)
