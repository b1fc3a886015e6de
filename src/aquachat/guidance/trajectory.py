"""Timed reference trajectories in the scenario frame (x east, y north, z up, yaw CCW from east).

A :class:`Trajectory` is anything with ``duration`` (s) and ``sample(t) -> (pos[3], vel[3], yaw,
yaw_rate)``; the vehicle controller tracks it. The protocol belongs to the plant
(:mod:`aquachat.vehicle.reference`) and is re-exported here; the classes below implement it.
:class:`PolylineTrajectory` moves at constant speed along waypoints (e.g. an RRT* path),
:class:`HoldTrajectory` holds a pose, :class:`SequenceTrajectory` chains legs in time and
:class:`WaterHeadingTrajectory` flies another trajectory's positions nose into the relative water
(a crab angle, for a vehicle that cannot hold the water's force on its side).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aquachat.vehicle.reference import Trajectory, TrajectorySample

__all__ = [
    "Trajectory",
    "TrajectorySample",
    "HoldTrajectory",
    "PolylineTrajectory",
    "SequenceTrajectory",
    "WaterHeadingTrajectory",
    "water_heading",
]


@dataclass(frozen=True)
class HoldTrajectory:
    """Hold a fixed position and yaw (scenario frame) for ``duration`` seconds."""

    position: tuple[float, float, float]
    yaw: float = 0.0
    duration: float = 0.0

    def __post_init__(self) -> None:
        p = np.asarray(self.position, dtype=float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(
                f"HoldTrajectory.position must be 3 finite numbers, got {self.position!r}"
            )
        if not math.isfinite(self.duration) or self.duration < 0:
            raise ValueError(f"HoldTrajectory.duration = {self.duration!r} must be >= 0")

    def sample(self, t: float) -> TrajectorySample:
        return np.array(self.position, dtype=float), np.zeros(3), float(self.yaw), 0.0


class PolylineTrajectory:
    """Constant-speed motion along a polyline of waypoints (scenario frame).

    Yaw follows the horizontal direction of travel unless ``yaw`` is given (then it is held).

    Parameters
    ----------
    waypoints : array_like, shape (m, 3)
        Points, m (m >= 1).
    speed : float
        Speed along the path, m/s (> 0).
    yaw : float or None
        Fixed yaw, rad; ``None`` = face the direction of travel.
    """

    def __init__(self, waypoints: ArrayLike, speed: float, yaw: float | None = None) -> None:
        w = np.asarray(waypoints, dtype=float)
        if w.ndim != 2 or w.shape[1] != 3 or w.shape[0] < 1 or not np.all(np.isfinite(w)):
            raise ValueError(f"waypoints must be an (m>=1, 3) finite array, got shape {w.shape}")
        if not math.isfinite(speed) or speed <= 0:
            raise ValueError(f"speed = {speed!r} must be finite and > 0")
        self._w = w
        seg = np.diff(w, axis=0)
        self._len = np.linalg.norm(seg, axis=1)
        self._cum = np.concatenate([[0.0], np.cumsum(self._len)])
        self._speed = float(speed)
        self._yaw = yaw
        yaws = []
        last = 0.0 if yaw is None else float(yaw)
        for s in seg:
            if yaw is None and math.hypot(s[0], s[1]) > 1e-9:
                last = math.atan2(s[1], s[0])
            yaws.append(last)
        self._seg_yaw = np.array(yaws if yaws else [last])

    @property
    def duration(self) -> float:
        return float(self._cum[-1] / self._speed)

    @property
    def length(self) -> float:
        """Path length, m."""
        return float(self._cum[-1])

    def sample(self, t: float) -> TrajectorySample:
        s = min(max(t, 0.0) * self._speed, self._cum[-1])
        if self._w.shape[0] == 1 or self._cum[-1] == 0.0:
            return self._w[-1].copy(), np.zeros(3), float(self._seg_yaw[-1]), 0.0
        i = int(np.searchsorted(self._cum, s, side="right") - 1)
        i = min(max(i, 0), len(self._len) - 1)
        while self._len[i] == 0.0 and i < len(self._len) - 1:
            i += 1
        frac = 0.0 if self._len[i] == 0 else (s - self._cum[i]) / self._len[i]
        pos = self._w[i] + frac * (self._w[i + 1] - self._w[i])
        moving = 0.0 < t * self._speed < self._cum[-1]
        vel = (self._w[i + 1] - self._w[i]) / self._len[i] * self._speed if moving else np.zeros(3)
        return pos, vel, float(self._seg_yaw[i]), 0.0


class SequenceTrajectory:
    """Trajectories flown one after another (e.g. a mission's move_to / inspect_net legs).

    Part ``k`` starts when part ``k - 1`` ends (its own time 0). The reference holds the last
    part's final pose after the end.

    Parameters
    ----------
    parts : sequence of Trajectory
        At least one.
    """

    def __init__(self, parts: list[Trajectory] | tuple[Trajectory, ...]) -> None:
        if len(parts) == 0:
            raise ValueError("parts must contain at least one Trajectory")
        for p in parts:
            if not isinstance(p, Trajectory):
                raise TypeError(f"parts must hold Trajectory objects, got {p!r}")
        self._parts = tuple(parts)
        self._starts = np.concatenate([[0.0], np.cumsum([p.duration for p in parts])])

    @property
    def parts(self) -> tuple[Trajectory, ...]:
        """The legs, in order."""
        return self._parts

    @property
    def start_times(self) -> NDArray[np.float64]:
        """Start time of each leg (s), plus the end time as last entry."""
        return self._starts.copy()

    @property
    def duration(self) -> float:
        return float(self._starts[-1])

    def sample(self, t: float) -> TrajectorySample:
        k = int(np.searchsorted(self._starts, t, side="right") - 1)
        k = min(max(k, 0), len(self._parts) - 1)
        return self._parts[k].sample(t - float(self._starts[k]))


def water_heading(velocity: ArrayLike, water_velocity: ArrayLike) -> float | None:
    """Scenario yaw (rad, CCW from +x) that points the nose along the vehicle's horizontal
    velocity through the water, ``velocity - water_velocity`` (so the water's drag is on surge
    alone); None when that relative velocity is below 1e-9 m/s.

    Parameters
    ----------
    velocity, water_velocity : array_like (2,) or (3,)
        Ground velocity and current, scenario frame, m/s (only x and y used).
    """
    v = np.asarray(velocity, dtype=float).reshape(-1)
    c = np.asarray(water_velocity, dtype=float).reshape(-1)
    rx, ry = float(v[0] - c[0]), float(v[1] - c[1])
    if math.hypot(rx, ry) < 1e-9:
        return None
    return math.atan2(ry, rx)


class WaterHeadingTrajectory:
    """``base``'s positions and velocities flown with the heading into the relative water.

    The yaw at ``t`` is :func:`water_heading` of ``base``'s reference velocity and the declared
    ``water_velocity`` (at rest: nose into the current); ``base``'s own yaw where the relative
    velocity vanishes. With ``final_yaw`` the yaw blends to it over the last ``blend_s``
    seconds (smoothstep weight, the short way round), as
    :class:`~aquachat.guidance.timing.TrapezoidalPolylineTrajectory` does over its
    deceleration. The yaw rate is the smaller of the one-sided differences of the yaw over
    10 ms (the heading is continuous along a segment and steps at the path's corners with the
    velocity, as the base's travel yaw does: the step is not a rate).

    Parameters
    ----------
    base : Trajectory
        The timed path (positions, velocities), m and m/s.
    water_velocity : array_like (2,) or (3,)
        Current, scenario frame, m/s.
    final_yaw : float, optional
        Heading to end with, rad.
    blend_s : float
        Seconds of the blend to ``final_yaw`` (>= 0).
    """

    _H = 0.01  # s, yaw-rate difference step

    def __init__(self, base: Trajectory, water_velocity: ArrayLike,
                 final_yaw: float | None = None, blend_s: float = 0.0) -> None:
        c = np.asarray(water_velocity, dtype=float).reshape(-1)
        if c.shape[0] not in (2, 3) or not np.all(np.isfinite(c)):
            raise ValueError(f"water_velocity must be 2 or 3 finite numbers, got {c.tolist()}")
        if final_yaw is not None and not math.isfinite(final_yaw):
            raise ValueError(f"final_yaw must be finite, got {final_yaw!r}")
        if not (math.isfinite(blend_s) and blend_s >= 0.0):
            raise ValueError(f"blend_s = {blend_s!r} must be finite and >= 0")
        self.base = base
        self.water = (float(c[0]), float(c[1]))
        self.final_yaw = None if final_yaw is None else float(final_yaw)
        self.blend_s = float(blend_s)

    @property
    def duration(self) -> float:
        return float(self.base.duration)

    def _yaw(self, t: float) -> float:
        _, vel, base_yaw, _ = self.base.sample(t)
        yaw = water_heading(vel, self.water)
        yaw = float(base_yaw) if yaw is None else yaw
        if self.final_yaw is not None:
            end = self.duration
            if t >= end:
                return (self.final_yaw + math.pi) % (2.0 * math.pi) - math.pi
            if self.blend_s > 0.0 and t > end - self.blend_s:
                x = (t - (end - self.blend_s)) / self.blend_s
                delta = (self.final_yaw - yaw + math.pi) % (2.0 * math.pi) - math.pi
                yaw += x * x * (3.0 - 2.0 * x) * delta
        return (yaw + math.pi) % (2.0 * math.pi) - math.pi

    def sample(self, t: float) -> TrajectorySample:
        pos, vel, _, _ = self.base.sample(t)
        yaw = self._yaw(t)
        rate = 0.0
        if 0.0 < t < self.duration:
            rates = []
            for other in (max(t - self._H, 0.0), min(t + self._H, self.duration)):
                if other != t:
                    step = (self._yaw(other) - yaw + math.pi) % (2.0 * math.pi) - math.pi
                    rates.append(step / (other - t))
            rate = min(rates, key=abs) if rates else 0.0
        return np.asarray(pos, dtype=float), np.asarray(vel, dtype=float), yaw, rate
