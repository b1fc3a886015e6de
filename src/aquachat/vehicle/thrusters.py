"""Thruster model: first-order lag, T200 saturation, health factors, scheduled faults, power.

Each of the six thrusters follows ``tau_i dT_i/dt + T_i = T_desired_i`` (integrated together with
the
rigid body in :func:`aquachat.vehicle.dynamics.rk4_step`); the desired thrust is saturated to the
health-scaled T200 limits ``[-39.9 d_i, 51.4 d_i]`` N at 16 V (positive = the thruster's forward
direction, see :mod:`aquachat.vehicle.thruster_config`). The default time constant 0.2 s is the
one of
the UUV-Simulator BlueROV2 thruster model the paper builds on. A fault sets ``d_i`` at a given time;
a failed thruster (``d_i = 0``) produces exactly 0 N from that instant on.

Electrical power per thruster (for the battery model) is a fit to Blue Robotics' T200 data at 16 V:
``P = 1.00 |F|^1.5`` W forward and ``P = 1.45 |F|^1.5`` W reverse, F in N.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aquachat.vehicle.thruster_config import (
    N_THRUSTERS,
    T200_MAX_FORWARD_N,
    T200_MAX_REVERSE_N,
    thrust_bounds,
)

__all__ = [
    "ThrusterFault",
    "ThrusterParams",
    "health_at",
    "saturate",
    "thruster_power",
    "POWER_COEFF_FORWARD",
    "POWER_COEFF_REVERSE",
]

POWER_COEFF_FORWARD: float = 1.00
"""W / N^1.5, T200 at 16 V, forward thrust."""
POWER_COEFF_REVERSE: float = 1.45
"""W / N^1.5, T200 at 16 V, reverse thrust."""


@dataclass(frozen=True)
class ThrusterFault:
    """A thruster fault that starts at a given time.

    Parameters
    ----------
    thruster : int
        1-based thruster number, 1..6.
    at_s : float
        Onset time, s (>= 0).
    health : float
        Health factor from then on, in [0, 1] (0 = failed, 0.5 = half the thrust range).
    """

    thruster: int
    at_s: float = 0.0
    health: float = 0.0

    def __post_init__(self) -> None:
        if int(self.thruster) != self.thruster or not 1 <= self.thruster <= N_THRUSTERS:
            raise ValueError(
                f"ThrusterFault.thruster = {self.thruster!r} is outside the limit 1..{N_THRUSTERS}"
            )
        if not np.isfinite(self.at_s) or self.at_s < 0.0:
            raise ValueError(f"ThrusterFault.at_s = {self.at_s!r} must be finite and >= 0")
        if not np.isfinite(self.health) or not 0.0 <= self.health <= 1.0:
            raise ValueError(f"ThrusterFault.health = {self.health!r} is outside the limit [0, 1]")

    @property
    def index(self) -> int:
        """0-based column of the thruster in K."""
        return int(self.thruster) - 1

    @property
    def is_failure(self) -> bool:
        """True when the thruster is lost completely (health 0)."""
        return self.health == 0.0


@dataclass(frozen=True)
class ThrusterParams:
    """Thruster bank parameters.

    Parameters
    ----------
    time_constant_s : float
        First-order lag time constant tau of every thruster, s (default 0.2 s).
    max_forward_n, max_reverse_n : float
        T200 limits at 16 V, N (51.4 forward, 39.9 reverse magnitude).
    time_constants_s : 6 floats or None
        Per-thruster lag time constants, s, overriding ``time_constant_s`` (a plant whose
        thrusters differ, see :meth:`perturbed`).
    thrust_coefficient : 6 floats or None
        Thrust each thruster delivers per newton of command (dimensionless, default 1): a
        thrust-per-rpm^2 error of the plant against the controller's map. It scales the
        plant's wrench only; the command bounds stay the nominal T200 limits.
    """

    time_constant_s: float = 0.2
    max_forward_n: float = T200_MAX_FORWARD_N
    max_reverse_n: float = T200_MAX_REVERSE_N
    time_constants_s: tuple[float, ...] | None = None
    thrust_coefficient: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        for name in ("time_constant_s", "max_forward_n", "max_reverse_n"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0.0:
                raise ValueError(f"ThrusterParams.{name} = {v!r} must be finite and > 0")
        for name in ("time_constants_s", "thrust_coefficient"):
            v = getattr(self, name)
            if v is None:
                continue
            a = np.asarray(v, dtype=float)
            if a.shape != (N_THRUSTERS,) or not np.all(np.isfinite(a)) or np.any(a <= 0.0):
                raise ValueError(
                    f"ThrusterParams.{name} = {v!r} must be {N_THRUSTERS} finite numbers > 0"
                )

    @property
    def time_constants(self) -> NDArray[np.float64]:
        """Per-thruster time constants (6,), s."""
        if self.time_constants_s is not None:
            return np.asarray(self.time_constants_s, dtype=float).copy()
        return np.full(N_THRUSTERS, self.time_constant_s)

    @property
    def thrust_coefficients(self) -> NDArray[np.float64]:
        """Delivered thrust per newton of command (6,), dimensionless (ones when nominal)."""
        if self.thrust_coefficient is None:
            return np.ones(N_THRUSTERS)
        return np.asarray(self.thrust_coefficient, dtype=float).copy()

    def perturbed(self, rng: np.random.Generator, fraction: float) -> ThrusterParams:
        """A plant's thrusters: each lag and thrust coefficient times ``1 + U(-fraction,
        fraction)``, drawn from ``rng`` (lags first, then coefficients, thruster 1..6).

        Parameters
        ----------
        rng : numpy.random.Generator
        fraction : float
            Relative error bound, in [0, 1) (0.3 = +-30 %).
        """
        if not np.isfinite(fraction) or not 0.0 <= fraction < 1.0:
            raise ValueError(f"fraction = {fraction!r} is outside the limit [0, 1)")
        lag = self.time_constants * (1.0 + rng.uniform(-fraction, fraction, N_THRUSTERS))
        coeff = self.thrust_coefficients * (1.0 + rng.uniform(-fraction, fraction, N_THRUSTERS))
        return ThrusterParams(
            time_constant_s=self.time_constant_s,
            max_forward_n=self.max_forward_n,
            max_reverse_n=self.max_reverse_n,
            time_constants_s=tuple(float(x) for x in lag),
            thrust_coefficient=tuple(float(x) for x in coeff),
        )

    def bounds(self, health: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Health-scaled bounds ``(lo, hi)`` in N (see :func:`thruster_config.thrust_bounds`)."""
        return thrust_bounds(health, self.max_forward_n, self.max_reverse_n)


def health_at(
    t: float, faults: Iterable[ThrusterFault], initial: ArrayLike | None = None
) -> NDArray[np.float64]:
    """Health vector at time ``t`` (s): later-starting faults override earlier ones.

    Parameters
    ----------
    t : float
        Time, s.
    faults : iterable of ThrusterFault
    initial : array_like, shape (6,), optional
        Health before any fault (default all 1).

    Returns
    -------
    ndarray, shape (6,)
    """
    d = np.ones(N_THRUSTERS) if initial is None else np.array(initial, dtype=float)
    for f in sorted(faults, key=lambda f: f.at_s):
        if t >= f.at_s:
            d[f.index] = f.health
    return d


def saturate(thrust_cmd: ArrayLike, lo: ArrayLike, hi: ArrayLike) -> NDArray[np.float64]:
    """Clip desired thrust to ``[lo, hi]`` (N), elementwise; failed thrusters (lo = hi = 0) give
    0."""
    return np.minimum(np.maximum(np.asarray(thrust_cmd, dtype=float), lo), hi)


def thruster_power(thrust: ArrayLike | Sequence[float]) -> NDArray[np.float64]:
    """Electrical power (W) of T200 thrusters at 16 V from thrust F (N), elementwise.

    ``P = 1.00 |F|^1.5`` for F >= 0 (forward) and ``1.45 |F|^1.5`` for F < 0 (reverse).
    """
    f = np.asarray(thrust, dtype=float)
    coeff = np.where(f >= 0.0, POWER_COEFF_FORWARD, POWER_COEFF_REVERSE)
    return coeff * np.abs(f) ** 1.5
