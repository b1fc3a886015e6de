"""The paper's helical net-inspection trajectory (eq. "helix"), timed for the controller.

``x = x_c + R cos(w t + theta_0)``, ``y = y_c + R sin(w t + theta_0)``,
``z = z_0 + dz / (2 pi) w t`` with ``w = 2 pi n_turns / T``. The radius is the standoff (default
:data:`aquachat.world.models.DEFAULT_STANDOFF_M`, 3.0 m = net radius 2.5 m + 0.5 m), ``pitch``
the vertical distance per turn (m), ``speed`` the speed along the 3-D path (m/s). The vehicle
heads at the net centre: scenario yaw ``theta + pi``, yaw rate ``w``. Direction
``top-to-bottom`` goes from ``z_top`` down to ``z_bottom``, ``bottom-to-top`` the reverse.
Scenario frame throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from aquachat.guidance.trajectory import TrajectorySample
from aquachat.world.models import DEFAULT_STANDOFF_M

__all__ = ["HelixTrajectory", "DIRECTIONS"]

DIRECTIONS: tuple[str, str] = ("top-to-bottom", "bottom-to-top")


@dataclass(frozen=True)
class HelixTrajectory:
    """Helical inspection path around a vertical cylindrical net.

    Parameters
    ----------
    center : tuple of 2 float
        Net centre (x_c, y_c), m, scenario frame.
    radius : float
        Helix radius = standoff from the centre, m (> 0).
    z_top, z_bottom : float
        Vertical extent, m (z up, z_bottom < z_top).
    pitch : float
        Vertical distance per turn, m (> 0).
    speed : float
        Speed along the path, m/s (> 0).
    direction : str
        ``"top-to-bottom"`` or ``"bottom-to-top"``.
    theta0 : float
        Polar angle of the start point about the centre, rad (0 = east of the centre).
    ccw : bool
        Turn counter-clockwise seen from above (True) or clockwise.
    """

    center: tuple[float, float] = (0.0, 0.0)
    radius: float = DEFAULT_STANDOFF_M
    z_top: float = 0.0
    z_bottom: float = -5.0
    pitch: float = 0.5
    speed: float = 0.25
    direction: str = "top-to-bottom"
    theta0: float = 0.0
    ccw: bool = True

    def __post_init__(self) -> None:
        for name in ("radius", "pitch", "speed"):
            v = getattr(self, name)
            if not math.isfinite(v) or v <= 0:
                raise ValueError(f"HelixTrajectory.{name} = {v!r} must be finite and > 0")
        if not (math.isfinite(self.z_top) and math.isfinite(self.z_bottom)):
            raise ValueError("HelixTrajectory.z_top and z_bottom must be finite")
        if not self.z_bottom < self.z_top:
            raise ValueError(
                f"HelixTrajectory.z_bottom = {self.z_bottom!r} must be below z_top = {self.z_top!r}"
            )
        if self.direction not in DIRECTIONS:
            raise ValueError(
                f"HelixTrajectory.direction = {self.direction!r} must be one of {DIRECTIONS}"
            )
        if len(self.center) != 2 or not all(math.isfinite(c) for c in self.center):
            raise ValueError(
                f"HelixTrajectory.center must be 2 finite numbers, got {self.center!r}"
            )

    @classmethod
    def for_cage(
        cls,
        cage: object,
        *,
        clearance: float = 0.5,
        pitch: float = 0.5,
        speed: float = 0.25,
        direction: str = "top-to-bottom",
        theta0: float = 0.0,
        ccw: bool = True,
    ) -> HelixTrajectory:
        """Helix around a cage (any object with ``x``, ``y``, ``diameter``, ``net_top``,
        ``net_bottom``, e.g. :class:`aquachat.world.models.Cage`): radius = net radius +
        ``clearance`` (m), z over the net's depth range."""
        for name in ("x", "y", "diameter", "net_top", "net_bottom"):
            if not hasattr(cage, name):
                raise TypeError(f"cage has no attribute {name!r}: {cage!r}")
        return cls(
            center=(float(cage.x), float(cage.y)),  # type: ignore[attr-defined]
            radius=float(cage.diameter) / 2.0 + clearance,  # type: ignore[attr-defined]
            z_top=float(cage.net_top),  # type: ignore[attr-defined]
            z_bottom=float(cage.net_bottom),  # type: ignore[attr-defined]
            pitch=pitch,
            speed=speed,
            direction=direction,
            theta0=theta0,
            ccw=ccw,
        )

    # ------------------------------------------------------------------ derived values
    @cached_property
    def height(self) -> float:
        """Vertical extent, m."""
        return self.z_top - self.z_bottom

    @cached_property
    def n_turns(self) -> float:
        """Number of turns = height / pitch."""
        return self.height / self.pitch

    @cached_property
    def turn_length(self) -> float:
        """Path length of one turn, m."""
        return math.hypot(2.0 * math.pi * self.radius, self.pitch)

    @cached_property
    def length(self) -> float:
        """Total path length, m."""
        return self.n_turns * self.turn_length

    @cached_property
    def duration(self) -> float:
        """Time T to fly the helix at ``speed``, s."""
        return self.length / self.speed

    @cached_property
    def omega(self) -> float:
        """Signed angular rate about the centre, rad/s (positive = counter-clockwise)."""
        w = 2.0 * math.pi * self.n_turns / self.duration
        return w if self.ccw else -w

    @cached_property
    def vertical_speed(self) -> float:
        """Signed vertical speed, m/s (negative when descending)."""
        vz = self.height / self.duration
        return -vz if self.direction == "top-to-bottom" else vz

    @property
    def start(self) -> np.ndarray:
        """First point (3,), m."""
        return self.sample(0.0)[0]

    @property
    def start_yaw(self) -> float:
        """Heading at the first point, rad (towards the centre)."""
        return self.sample(0.0)[2]

    @cached_property
    def _z0(self) -> float:
        return self.z_top if self.direction == "top-to-bottom" else self.z_bottom

    def sample(self, t: float) -> TrajectorySample:
        """Reference at time t (s); clamped to [0, duration] with zero velocity outside."""
        dur = self.duration
        inside = 0.0 <= t <= dur
        tc = min(max(t, 0.0), dur)
        w = self.omega
        th = self.theta0 + w * tc
        c = math.cos(th)
        s = math.sin(th)
        vz = self.vertical_speed
        rad = self.radius
        pos = np.array([self.center[0] + rad * c, self.center[1] + rad * s, self._z0 + vz * tc])
        yaw = math.atan2(-s, -c)  # towards the centre = theta + pi
        if inside:
            return pos, np.array([-rad * w * s, rad * w * c, vz]), yaw, w
        return pos, np.zeros(3), yaw, 0.0
