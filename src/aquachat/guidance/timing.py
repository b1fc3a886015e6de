"""A timed trajectory along a polyline with a trapezoidal speed profile (scenario frame).

The arc length ``s(t)`` follows a trapezoidal profile: accelerate at ``accel`` from rest to
``speed``, cruise, decelerate at ``accel`` to rest at the end (a triangle when the path is too
short to reach ``speed``: peak ``sqrt(accel * L)``). The position is the polyline point at
arc length ``s(t)``, the velocity ``ds/dt`` times the unit tangent of the current segment.

Yaw is the horizontal direction of travel of the current segment (held across purely vertical
segments; the first horizontal direction is used before it). It changes stepwise at corners
(yaw rate 0 along a segment). If ``final_yaw`` is given, the yaw blends from the direction of
travel to ``final_yaw`` over the deceleration phase with a smoothstep weight, and ``yaw_rate``
is the exact derivative of that blend.

:class:`TrapezoidalPolylineTrajectory` satisfies :class:`aquachat.vehicle.reference.Trajectory`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["SpeedProfile", "TrapezoidalPolylineTrajectory", "trapezoidal_profile", "wrap_angle"]

FloatArray = NDArray[np.float64]


def wrap_angle(a: float) -> float:
    """Angle wrapped to [-pi, pi) (rad)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class SpeedProfile:
    """Trapezoidal arc-length profile ``s(t)`` over a path of length ``length`` (m).

    Parameters
    ----------
    length : float
        Path length (m), >= 0.
    speed : float
        Cruise speed (m/s), > 0.
    accel : float
        Acceleration and deceleration magnitude (m/s^2), > 0.
    """

    def __init__(self, length: float, speed: float, accel: float) -> None:
        for name, v in (("length", length), ("speed", speed), ("accel", accel)):
            if not math.isfinite(v):
                raise ValueError(f"{name} must be finite, got {v!r}")
        if length < 0:
            raise ValueError(f"length must be >= 0 m, got {length}")
        if speed <= 0:
            raise ValueError(f"speed must be > 0 m/s, got {speed}")
        if accel <= 0:
            raise ValueError(f"accel must be > 0 m/s^2, got {accel}")
        self.length = float(length)
        self.accel = float(accel)
        self.peak_speed = min(float(speed), math.sqrt(self.accel * self.length))
        self.t_accel = self.peak_speed / self.accel
        d_accel = 0.5 * self.accel * self.t_accel**2
        self.t_cruise = (self.length - 2.0 * d_accel) / self.peak_speed if self.peak_speed else 0.0
        self.t_cruise = max(self.t_cruise, 0.0)
        self.duration = 2.0 * self.t_accel + self.t_cruise

    @property
    def t_decel_start(self) -> float:
        """Time (s) at which deceleration begins."""
        return self.t_accel + self.t_cruise

    def __call__(self, t: float) -> tuple[float, float]:
        """Arc length (m) and speed (m/s) at time ``t`` (s); clamped outside [0, duration]."""
        a, ta, vp = self.accel, self.t_accel, self.peak_speed
        if t <= 0.0:
            return 0.0, 0.0
        if t >= self.duration:
            return self.length, 0.0
        if t < ta:
            return 0.5 * a * t * t, a * t
        d_accel = 0.5 * a * ta * ta
        if t < self.t_decel_start:
            return d_accel + vp * (t - ta), vp
        tr = self.duration - t
        return self.length - 0.5 * a * tr * tr, a * tr


def trapezoidal_profile(length: float, speed: float, accel: float) -> SpeedProfile:
    """Build a :class:`SpeedProfile` (see there)."""
    return SpeedProfile(length, speed, accel)


class TrapezoidalPolylineTrajectory:
    """Timed motion along a polyline, starting and ending at rest (scenario frame).

    Parameters
    ----------
    waypoints : array_like, shape (N, 3)
        Polyline (m), N >= 1 (one point: hold it).
    speed : float
        Cruise speed along the path (m/s), > 0.
    accel : float
        Tangential acceleration/deceleration (m/s^2), > 0.
    final_yaw : float, optional
        Heading (rad, CCW from +x) to reach at the end; ``None`` keeps the direction of travel.
    initial_yaw : float, optional
        Heading used while there is no horizontal motion yet (default: the first horizontal
        direction of travel, else ``final_yaw``, else 0).
    """

    def __init__(
        self,
        waypoints: ArrayLike,
        speed: float,
        accel: float,
        final_yaw: float | None = None,
        initial_yaw: float | None = None,
    ) -> None:
        w = np.asarray(waypoints, dtype=float)
        if w.ndim != 2 or w.shape[1] != 3 or w.shape[0] < 1:
            raise ValueError(f"waypoints must have shape (N >= 1, 3), got {w.shape}")
        if not np.all(np.isfinite(w)):
            raise ValueError("waypoints must be finite")
        for name, v in (("final_yaw", final_yaw), ("initial_yaw", initial_yaw)):
            if v is not None and not math.isfinite(v):
                raise ValueError(f"{name} must be finite, got {v!r}")
        seg = np.diff(w, axis=0)
        seg_len = np.linalg.norm(seg, axis=1)
        keep = seg_len > 1e-12
        self._seg = seg[keep]
        self._seg_len = seg_len[keep]
        self._start = w[0].copy()
        self._pts = np.vstack([w[:1], w[1:][keep]]) if w.shape[0] > 1 else w.copy()
        self._cum = np.concatenate([[0.0], np.cumsum(self._seg_len)])
        self.profile = SpeedProfile(float(self._cum[-1]), speed, accel)
        self.final_yaw = None if final_yaw is None else float(final_yaw)
        # per-segment travel yaw
        horiz = [
            math.atan2(s[1], s[0]) if math.hypot(s[0], s[1]) > 1e-9 else None for s in self._seg
        ]
        first = next((h for h in horiz if h is not None), None)
        if initial_yaw is not None:
            y0 = float(initial_yaw)
        elif first is not None:
            y0 = first
        elif final_yaw is not None:
            y0 = float(final_yaw)
        else:
            y0 = 0.0
        yaws: list[float] = []
        last = y0 if first is None or initial_yaw is not None else first
        for h in horiz:
            if h is not None:
                last = h
            yaws.append(last)
        self._seg_yaw = np.array(yaws) if yaws else np.array([y0])
        self._y0 = y0

    # ----------------------------------------------------------------- derived values
    @property
    def duration(self) -> float:
        """Total time (s)."""
        return self.profile.duration

    @property
    def length(self) -> float:
        """Path length (m)."""
        return float(self._cum[-1])

    @property
    def waypoints(self) -> FloatArray:
        """The polyline without zero-length segments (m)."""
        return self._pts.copy()

    def _travel_yaw(self, i: int) -> float:
        return float(self._seg_yaw[min(i, len(self._seg_yaw) - 1)])

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, float, float]:
        """Reference at time ``t`` (s).

        Returns
        -------
        pos : ndarray, shape (3,)
            Position (m).
        vel : ndarray, shape (3,)
            Velocity (m/s).
        yaw : float
            Heading (rad), wrapped to [-pi, pi).
        yaw_rate : float
            Heading rate (rad/s).
        """
        if not math.isfinite(t):
            raise ValueError(f"t must be finite, got {t!r}")
        if len(self._seg_len) == 0:
            yaw = self._y0 if self.final_yaw is None else self.final_yaw
            return self._start.copy(), np.zeros(3), wrap_angle(yaw), 0.0
        s, v = self.profile(t)
        i = int(np.searchsorted(self._cum, s, side="right")) - 1
        i = min(max(i, 0), len(self._seg_len) - 1)
        u = self._seg[i] / self._seg_len[i]
        pos = self._pts[i] + (s - self._cum[i]) * u
        vel = v * u
        yaw = self._travel_yaw(i)
        yaw_rate = 0.0
        if self.final_yaw is not None:
            prof = self.profile
            t_dec = prof.t_accel
            t0 = prof.t_decel_start
            if t >= prof.duration:
                return pos, np.zeros(3), wrap_angle(self.final_yaw), 0.0
            if t > t0 and t_dec > 0.0:
                x = (t - t0) / t_dec
                wgt = x * x * (3.0 - 2.0 * x)
                dwgt = 6.0 * x * (1.0 - x) / t_dec
                delta = wrap_angle(self.final_yaw - yaw)
                yaw = yaw + wgt * delta
                yaw_rate = dwgt * delta
        return pos, vel, wrap_angle(yaw), yaw_rate
