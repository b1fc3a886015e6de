"""Water as water: an ocean current given as a velocity (m/s), with a depth profile and gusts.

The plant sees it through the relative velocity ``nu_r = nu - nu_c`` in damping and added-mass
Coriolis (:func:`aquachat.vehicle.kernels.dyn_row_water`, Fossen 2011 eq. 10.1); this module only
says how fast the water moves where each vehicle is. (The older
:class:`aquachat.vehicle.sim.CurrentModel` is a body *force*; it stays for the detector's
experiments.)

Model, per vehicle at depth ``d`` (m, positive down)::

    V_c(d, t) = profile(d) * V_ref + [g_x(t), g_y(t), 0]

* ``V_ref``: the current at the surface (scenario frame x east, y north, z up, m/s; rotated into
  NED here and into the body frame by the dynamics).
* ``profile``: ``"uniform"`` (1), ``"power"`` (the 1/7 power law of tidal channels,
  ``((h - d) / h) ** (1/7)`` above the seabed at depth ``h``; Soulsby 1997, used for tidal sites),
  or ``"linear"`` (shear to ``bottom_fraction`` at the seabed).
* gusts: each horizontal component a first-order Gauss-Markov process (stationary standard
  deviation ``gust_std`` m/s, correlation time ``gust_time_constant`` s), advanced with the exact
  discretisation ``g <- a g + s sqrt(1 - a^2) n``, ``a = exp(-dt / T)``, ``n`` drawn from the
  passed-in :class:`numpy.random.Generator` (vehicle by vehicle, x then y).

The current is held over each control step (zero-order hold, 20 ms at 50 Hz).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

__all__ = ["PROFILES", "WaterCurrent"]

PROFILES: tuple[str, ...] = ("uniform", "power", "linear")
"""Depth profiles of :class:`WaterCurrent`."""

Profile = Literal["uniform", "power", "linear"]


@dataclass(frozen=True)
class WaterCurrent:
    """Current velocity field (m/s) with a depth profile and Gauss-Markov gusts.

    Parameters
    ----------
    velocity : 3 floats
        Current at the surface in the scenario frame (x east, y north, z up), m/s.
    profile : {"uniform", "power", "linear"}
        Depth profile (module docstring).
    seabed_depth_m : float
        Depth of the seabed ``h`` for the "power" and "linear" profiles, m (> 0).
    bottom_fraction : float
        "linear" profile: fraction of the surface current left at the seabed, in [0, 1].
    gust_std : float
        Stationary standard deviation of each horizontal gust component, m/s (0 = none).
    gust_time_constant : float
        Correlation time of the gusts, s.
    """

    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    profile: Profile = "uniform"
    seabed_depth_m: float = 30.0
    bottom_fraction: float = 0.3
    gust_std: float = 0.0
    gust_time_constant: float = 10.0

    def __post_init__(self) -> None:
        v = np.asarray(self.velocity, dtype=float)
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ValueError(
                f"WaterCurrent.velocity must be 3 finite numbers, got {self.velocity!r}"
            )
        if self.profile not in PROFILES:
            raise ValueError(f"WaterCurrent.profile = {self.profile!r} is not one of {PROFILES}")
        if not math.isfinite(self.seabed_depth_m) or self.seabed_depth_m <= 0.0:
            raise ValueError(f"WaterCurrent.seabed_depth_m = {self.seabed_depth_m!r} must be > 0")
        if not 0.0 <= self.bottom_fraction <= 1.0:
            raise ValueError(
                f"WaterCurrent.bottom_fraction = {self.bottom_fraction!r} is outside [0, 1]"
            )
        if not math.isfinite(self.gust_std) or self.gust_std < 0.0:
            raise ValueError(f"WaterCurrent.gust_std = {self.gust_std!r} must be >= 0")
        if not math.isfinite(self.gust_time_constant) or self.gust_time_constant <= 0.0:
            raise ValueError(
                f"WaterCurrent.gust_time_constant = {self.gust_time_constant!r} must be > 0"
            )

    @property
    def velocity_ned(self) -> NDArray[np.float64]:
        """Surface current in NED (north, east, down), m/s."""
        x, y, z = (float(c) for c in self.velocity)
        return np.array([y, x, -z])

    @property
    def active(self) -> bool:
        """True when the water moves (a mean current or gusts)."""
        return bool(np.any(np.asarray(self.velocity) != 0.0) or self.gust_std > 0.0)

    @property
    def speed(self) -> float:
        """|surface current|, m/s."""
        return float(np.linalg.norm(self.velocity))

    def to_dict(self, *, with_speed: bool = False) -> dict[str, object]:
        """The current as plain data for run and benchmark records (m/s, m, s); with
        ``with_speed`` also the surface speed ``speed_mps``."""
        out: dict[str, object] = {"surface_velocity_mps": list(self.velocity)}
        if with_speed:
            out["speed_mps"] = self.speed
        out.update(profile=self.profile, seabed_depth_m=self.seabed_depth_m,
                   gust_std_mps=self.gust_std, gust_time_constant_s=self.gust_time_constant)
        return out

    def profile_factor(self, depth: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """Fraction of the surface current at ``depth`` (m, positive down), elementwise."""
        d = np.clip(np.asarray(depth, dtype=float), 0.0, self.seabed_depth_m)
        h = self.seabed_depth_m
        if self.profile == "uniform":
            return np.ones_like(d)
        if self.profile == "power":
            return ((h - d) / h) ** (1.0 / 7.0)
        return 1.0 - (1.0 - self.bottom_fraction) * d / h

    def mean_velocity_ned(self, depth: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """Current without gusts at ``depth`` (m, positive down): shape ``depth.shape + (3,)``."""
        f = self.profile_factor(depth)
        return f[..., None] * self.velocity_ned

    def advance_gusts(
        self, gust: NDArray[np.float64], dt: float, rng: np.random.Generator
    ) -> None:
        """Advance gust states ``gust`` (n, 2), NED north/east, m/s, by ``dt`` s in place."""
        if self.gust_std <= 0.0:
            return
        a = math.exp(-dt / self.gust_time_constant)
        s = self.gust_std * math.sqrt(1.0 - a * a)
        for i in range(gust.shape[0]):
            gust[i] = a * gust[i] + s * rng.standard_normal(2)

    def start_gusts(self, n: int, rng: np.random.Generator | None) -> NDArray[np.float64]:
        """Initial gust states (n, 2): drawn from the stationary distribution (zeros if none)."""
        if self.gust_std <= 0.0:
            return np.zeros((n, 2))
        if rng is None:
            raise ValueError("WaterCurrent with gusts needs a numpy.random.Generator")
        return self.gust_std * rng.standard_normal((n, 2))

    def velocity_into(
        self,
        eta: NDArray[np.float64],
        gust: NDArray[np.float64],
        dt: float,
        rng: np.random.Generator | None,
        out: NDArray[np.float64],
    ) -> None:
        """One control step: advance the gusts and write each vehicle's NED water velocity.

        Parameters
        ----------
        eta : ndarray (n, 6)
            NED poses (the depth ``eta[:, 2]`` picks the profile), m / rad.
        gust : ndarray (n, 2)
            Gust states, NED north/east, m/s; advanced in place.
        dt : float
            Step, s.
        rng : numpy.random.Generator or None
            Needed when ``gust_std > 0``.
        out : ndarray (n, 3)
            Output: water velocity in NED, m/s (e.g. :attr:`Physics.water_buffer`).
        """
        if self.gust_std > 0.0:
            if rng is None:
                raise ValueError("WaterCurrent with gusts needs a numpy.random.Generator")
            self.advance_gusts(gust, dt, rng)
        out[:] = self.mean_velocity_ned(eta[:, 2])
        if self.gust_std > 0.0:
            out[:, :2] += gust
