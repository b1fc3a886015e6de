"""ESC telemetry and motion sensor models of the fault detector (plant side).

What a BlueROV2 can measure of its thrusters: per thruster the ESC telemetry (motor current and
electrical rpm), generated from the *actual* thrust by a :class:`TelemetryModel`, and the body
velocities and accelerations of a :class:`MotionSensorModel`. The detector that reads them is
:class:`aquachat.mission.detection.FaultDetector`.

Sensor model (:class:`TelemetryModel`)
--------------------------------------
* Current: ``I = P(F) / V + b + n`` with ``P`` the T200 power fit
  (:func:`aquachat.vehicle.thrusters.thruster_power`) at ``V = 16 V``, a fixed per-ESC bias
  ``b`` (drawn once from an explicit generator by :meth:`TelemetryModel.with_random_bias`) and
  white Gaussian noise ``n``.
* Rpm (signed): ``rpm = sign(F) sqrt(|F| / k)`` with ``k = F_max / RPM_max^2`` per direction
  (:data:`T200_RPM_AT_MAX`, an assumption: 3500 rpm at the 16 V maximum thrust), plus white noise.
* A failed thruster (cable cut, motor stalled) delivers 0 N and reads ~0 A, 0 rpm.
* A degraded thruster with health ``d`` delivers ``d F`` (a damaged motor / prop: the
  *effectiveness* model). With ``degraded_reads="thrust"`` (default) current and rpm follow the
  delivered thrust, so the telemetry residual sees it; with ``degraded_reads="command"`` (a fouled
  prop that spins at the commanded rpm) they follow the commanded thrust and only the
  motion-based estimator below can see the degradation.

  Note: :meth:`Physics.set_health` models degradation as a *range* reduction (thrust clipped to
  ``d`` times the limits). Such a fault changes nothing while the command stays within the reduced
  range; it shows up only when the thruster saturates, and the estimate then is the delivered /
  expected ratio, an upper bound of ``d``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from aquachat.vehicle.thruster_config import N_THRUSTERS
from aquachat.vehicle.thrusters import (
    POWER_COEFF_FORWARD,
    POWER_COEFF_REVERSE,
    ThrusterParams,
)

__all__ = [
    "T200_RPM_AT_MAX",
    "MotionSensorModel",
    "Telemetry",
    "TelemetryModel",
    "rpm_from_thrust",
    "thrust_from_rpm",
]

T200_RPM_AT_MAX: float = 3500.0
"""Assumed T200 shaft speed at the 16 V maximum thrust (both directions), rpm. Thrust ~ rpm^2."""


def _rpm_coeffs(thrusters: ThrusterParams) -> tuple[float, float]:
    """Thrust per rpm^2 (N / rpm^2), forward and reverse."""
    return (
        thrusters.max_forward_n / T200_RPM_AT_MAX**2,
        thrusters.max_reverse_n / T200_RPM_AT_MAX**2,
    )


def rpm_from_thrust(thrust: ArrayLike, thrusters: ThrusterParams | None = None) -> NDArray:
    """Signed shaft speed (rpm) of T200s producing thrust ``thrust`` (N), elementwise.

    ``rpm = sign(F) sqrt(|F| / k)``, ``k = F_max / RPM_max^2`` per direction.
    """
    kf, kr = _rpm_coeffs(thrusters or ThrusterParams())
    f = np.asarray(thrust, dtype=float)
    k = np.where(f >= 0.0, kf, kr)
    return np.sign(f) * np.sqrt(np.abs(f) / k)


def thrust_from_rpm(rpm: ArrayLike, thrusters: ThrusterParams | None = None) -> NDArray:
    """Thrust (N) from signed shaft speed (rpm), the inverse of :func:`rpm_from_thrust`."""
    kf, kr = _rpm_coeffs(thrusters or ThrusterParams())
    w = np.asarray(rpm, dtype=float)
    return np.where(w >= 0.0, kf, kr) * w * np.abs(w)


def _finite_positive(owner: str, name: str, v: float, *, allow_zero: bool = False) -> None:
    ok = math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)
    if not ok:
        limit = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{owner}.{name} = {v!r} must be finite and {limit}")


@dataclass(frozen=True)
class Telemetry:
    """ESC telemetry of the six thrusters at one instant.

    Attributes
    ----------
    current_a : ndarray (6,)
        Motor current per thruster, A (noisy, biased).
    rpm : ndarray (6,) or None
        Signed shaft speed per thruster, rpm (``None``: the ESCs report current only).
    """

    current_a: NDArray[np.float64]
    rpm: NDArray[np.float64] | None = None


@njit(cache=True)
def _telemetry_kernel(f, h, reads_command, noise, pk, cur, rpm):  # pragma: no cover - compiled
    """cur = P(F)/V + bias + noise, rpm = sign(F) sqrt(|F|/k) + noise (same curves as
    :func:`~aquachat.vehicle.thrusters.thruster_power` and :func:`rpm_from_thrust`).

    pk = [bias (6), V, c_fwd, c_rev, k_fwd, k_rev, sigma_I, sigma_rpm]."""
    n = f.shape[0]
    for i in range(n):
        fi = f[i]
        if reads_command:
            fi = fi / h[i] if h[i] > 0.0 else 0.0
        a = abs(fi)
        c = pk[n + 1] if fi >= 0.0 else pk[n + 2]
        k = pk[n + 3] if fi >= 0.0 else pk[n + 4]
        cur[i] = c * a**1.5 / pk[n] + pk[i] + pk[n + 5] * noise[i]
        w = math.sqrt(a / k)
        rpm[i] = (w if fi >= 0.0 else -w) + pk[n + 6] * noise[n + i]


@dataclass(frozen=True)
class TelemetryModel:
    """Plant-side ESC sensor model: telemetry from the *actual* thrust.

    Parameters
    ----------
    voltage_v : float
        Bus voltage, V (the power fit is for 16 V).
    current_noise_a : float
        Standard deviation of the current noise, A.
    rpm_noise : float
        Standard deviation of the rpm noise, rpm (0 with ``report_rpm`` still reports rpm).
    current_bias_a : 6 floats
        Fixed current offset of each ESC, A.
    report_rpm : bool
        Whether the ESCs report rpm (``Telemetry.rpm`` is ``None`` otherwise).
    degraded_reads : {"thrust", "command"}
        What a degraded (0 < health < 1) thruster's telemetry follows: the delivered thrust
        (damaged motor) or the commanded thrust ``actual / health`` (fouled prop spinning at the
        commanded rpm; invisible to the telemetry detector).
    thrusters : ThrusterParams
        Thrust limits (for the rpm curve).
    """

    voltage_v: float = 16.0
    current_noise_a: float = 0.05
    rpm_noise: float = 15.0
    current_bias_a: tuple[float, ...] = (0.0,) * N_THRUSTERS
    report_rpm: bool = True
    degraded_reads: Literal["thrust", "command"] = "thrust"
    thrusters: ThrusterParams = field(default_factory=ThrusterParams)

    def __post_init__(self) -> None:
        _finite_positive("TelemetryModel", "voltage_v", self.voltage_v)
        _finite_positive("TelemetryModel", "current_noise_a", self.current_noise_a, allow_zero=True)
        _finite_positive("TelemetryModel", "rpm_noise", self.rpm_noise, allow_zero=True)
        b = np.asarray(self.current_bias_a, dtype=float)
        if b.shape != (N_THRUSTERS,) or not np.all(np.isfinite(b)):
            raise ValueError(
                f"TelemetryModel.current_bias_a must be {N_THRUSTERS} finite numbers, "
                f"got {self.current_bias_a!r}"
            )
        if self.degraded_reads not in ("thrust", "command"):
            raise ValueError(
                f"TelemetryModel.degraded_reads = {self.degraded_reads!r} must be 'thrust' or "
                "'command'"
            )
        object.__setattr__(self, "current_bias_a", tuple(float(x) for x in b))
        object.__setattr__(self, "_bias", b)
        kf, kr = _rpm_coeffs(self.thrusters)
        pk = np.concatenate(
            [
                b,
                [
                    self.voltage_v,
                    POWER_COEFF_FORWARD,
                    POWER_COEFF_REVERSE,
                    kf,
                    kr,
                    self.current_noise_a,
                    self.rpm_noise,
                ],
            ]
        )
        object.__setattr__(self, "_pk", pk)

    @classmethod
    def with_random_bias(
        cls, rng: np.random.Generator, bias_std_a: float = 0.02, **kwargs: object
    ) -> TelemetryModel:
        """A model whose per-ESC current biases are drawn from ``N(0, bias_std_a^2)`` (A)."""
        _finite_positive("TelemetryModel", "bias_std_a", bias_std_a, allow_zero=True)
        bias = tuple(float(x) for x in bias_std_a * rng.standard_normal(N_THRUSTERS))
        return cls(current_bias_a=bias, **kwargs)  # type: ignore[arg-type]

    def measure(
        self,
        actual_thrust: NDArray[np.float64],
        commanded_thrust: NDArray[np.float64],
        health_true: NDArray[np.float64],
        rng: np.random.Generator,
    ) -> Telemetry:
        """Telemetry for the actual thrust (6,) N.

        Parameters
        ----------
        actual_thrust : ndarray (6,)
            Thrust the thrusters deliver now, N (the plant's state).
        commanded_thrust : ndarray (6,)
            The allocator's command, N (unused by the default sensor; part of the plant-side
            interface).
        health_true : ndarray (6,)
            The true health (plant side only): 0 reads 0 A / 0 rpm; with
            ``degraded_reads="command"`` a degraded thruster reads ``actual / health``.
        rng : numpy.random.Generator
            Source of the noise.
        """
        f = np.ascontiguousarray(actual_thrust, dtype=np.float64)
        h = np.ascontiguousarray(health_true, dtype=np.float64)
        if f.shape != (N_THRUSTERS,) or h.shape != (N_THRUSTERS,):
            raise ValueError(
                f"actual_thrust and health_true must have shape ({N_THRUSTERS},), got {f.shape} "
                f"and {h.shape}"
            )
        noise = rng.standard_normal(2 * N_THRUSTERS)
        cur = np.empty(N_THRUSTERS)
        rpm = np.empty(N_THRUSTERS)
        _telemetry_kernel(f, h, self.degraded_reads == "command", noise, self._pk, cur, rpm)
        return Telemetry(current_a=cur, rpm=rpm if self.report_rpm else None)

    @property
    def bias(self) -> NDArray[np.float64]:
        """Per-ESC current bias (6,), A."""
        return self._bias.copy()  # type: ignore[attr-defined]


@dataclass(frozen=True)
class MotionSensorModel:
    """Plant-side motion measurements for the motion estimator (DVL/IMU abstraction).

    The velocity is passed exactly; the mean acceleration over a step is the finite difference
    of the true velocity plus white noise (an IMU-grade accelerometer / gyro rate derivative).

    Parameters
    ----------
    accel_noise : float
        Std of the linear acceleration noise, m/s^2.
    angular_accel_noise : float
        Std of the angular acceleration noise, rad/s^2.
    """

    accel_noise: float = 0.05
    angular_accel_noise: float = 0.1

    def __post_init__(self) -> None:
        _finite_positive("MotionSensorModel", "accel_noise", self.accel_noise, allow_zero=True)
        _finite_positive(
            "MotionSensorModel", "angular_accel_noise", self.angular_accel_noise, allow_zero=True
        )

    def measure(
        self,
        nu_prev: NDArray[np.float64],
        nu_now: NDArray[np.float64],
        dt: float,
        rng: np.random.Generator,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(nu, nu_dot_meas)`` for ``FaultDetector.update`` from the body velocities (6,) at the
        start and end of a step of ``dt`` s."""
        n = rng.standard_normal(6)
        sd = np.array([self.accel_noise] * 3 + [self.angular_accel_noise] * 3)
        nu1 = np.array(nu_now, dtype=float)
        return nu1, (nu1 - np.asarray(nu_prev, dtype=float)) / dt + sd * n
