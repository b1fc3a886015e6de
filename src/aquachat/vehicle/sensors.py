"""Navigation sensors of a BlueROV2: what the controller can know, how often, how wrong, how late.

Each sensor has a rate (Hz), white noise (1 sigma), a bias (drawn once, optionally drifting as a
first-order Gauss-Markov process) and a latency (s): a sample taken at ``t`` arrives at
``t + latency`` and carries its validity time ``t``. All randomness comes from the
:class:`numpy.random.Generator` passed to :class:`SensorBank`.

Defaults and where they come from (public data sheets; what a sheet does not state is marked
*assumed*):

* :class:`PositionFixSensor` -- acoustic positioning. Water Linked Underwater GPS G2 (short
  baseline, ~1 % of slant range, update ~1-4 Hz) and Blueprint/Water Linked USBL systems quote
  0.05-0.1 m at the ranges of a net pen (5-30 m). Default 0.05 m at 1 Hz, 0.25 s latency
  (*assumed*: acoustic travel plus processing), 2 % dropped fixes (*assumed*).
* :class:`DvlSensor` -- Water Linked DVL A50: velocity resolution 0.1 mm/s, long-term accuracy
  about 1 % +- 0.1 cm/s, 4-15 Hz, bottom lock from 0.05 to 50 m altitude. Default 0.01 m/s at
  5 Hz (the issue's figure, which also covers mounting and scale errors), 0.1 s latency
  (*assumed*), bottom-lock losses as a two-state Markov chain (one loss per 120 s of 3 s mean,
  *assumed*; near nets and in turbid water lock is lost more often).
* :class:`DepthSensor` -- Blue Robotics Bar30 (MS5837-30BA): resolution 0.2 mbar (2 mm of
  water), accuracy +-200 mbar absolute but ~+-1 cm relative after calibration at the surface.
  Default 0.01 m noise, 0.01 m bias, 10 Hz, 0.05 s latency.
* :class:`AttitudeSensor` -- IMU + compass (the Pixhawk/Navigator MEMS IMU and magnetometer of a
  BlueROV2, fused by ArduSub's EKF): roll/pitch ~0.01 rad, body rates ~0.005 rad/s, compass yaw
  0.02 rad (the issue's figure) plus a drifting yaw bias (steel of cages and the vehicle's own
  currents; Gauss-Markov 0.01 rad, 300 s, *assumed*), 25 Hz, 0.02 s latency; accelerometers
  0.02 m/s^2 noise and 0.005 m/s^2 bias after calibration (MEMS IMUs of the ICM-20602 class quote
  ~100 ug/sqrt(Hz) noise density; vibration and gravity-compensation error are *assumed* to
  dominate), every control step.

ESC telemetry is not a navigation sensor; what a scenario declares (:data:`ESC_TELEMETRY`:
``"none"`` for the stock Basic ESC, ``"current"``, ``"rpm+current"``) is carried by
:class:`SensorSuite` for the fault detector (:mod:`aquachat.mission.telemetry` models it).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from aquachat.vehicle.dynamics import rotation_matrix

__all__ = [
    "ESC_TELEMETRY",
    "AttitudeSensor",
    "DepthSensor",
    "DvlSensor",
    "EscTelemetry",
    "Measurement",
    "PositionFixSensor",
    "SENSOR_SUITES",
    "SensorBank",
    "SensorSuite",
    "realistic_suite",
]

EscTelemetry = Literal["none", "current", "rpm+current"]
ESC_TELEMETRY: tuple[str, ...] = ("none", "current", "rpm+current")
"""What a vehicle's ESCs report: nothing (stock Basic ESC), motor current, or rpm and current."""


def _check(name: str, value: float, *, positive: bool = False) -> None:
    if not math.isfinite(value) or value < 0.0 or (positive and value == 0.0):
        need = "> 0" if positive else ">= 0"
        raise ValueError(f"{name} = {value!r} must be finite and {need}")


@dataclass(frozen=True)
class PositionFixSensor:
    """Acoustic position fix (USBL / Underwater GPS): NED north and east, m.

    Parameters
    ----------
    rate_hz : float
        Fixes per second.
    noise_std : float
        White noise per horizontal axis, m (1 sigma).
    bias_std : float
        Per-axis bias drawn once, m (calibration of the topside antenna, 1 sigma).
    latency_s : float
        Age of a fix when it arrives, s.
    dropout : float
        Probability that a fix is lost (multipath near nets), in [0, 1).
    """

    rate_hz: float = 1.0
    noise_std: float = 0.05
    bias_std: float = 0.0
    latency_s: float = 0.25
    dropout: float = 0.02

    def __post_init__(self) -> None:
        _check("PositionFixSensor.rate_hz", self.rate_hz, positive=True)
        for n in ("noise_std", "bias_std", "latency_s"):
            _check(f"PositionFixSensor.{n}", getattr(self, n))
        if not 0.0 <= self.dropout < 1.0:
            raise ValueError(f"PositionFixSensor.dropout = {self.dropout!r} is outside [0, 1)")


@dataclass(frozen=True)
class DvlSensor:
    """Doppler velocity log in bottom lock: body velocity over ground ``[u, v, w]``, m/s.

    Parameters
    ----------
    rate_hz, noise_std, bias_std, latency_s
        As :class:`PositionFixSensor` (m/s).
    lock_loss_per_s : float
        Rate of bottom-lock losses, 1/s (0 = never).
    mean_outage_s : float
        Mean duration of a loss, s (exponential).
    """

    rate_hz: float = 5.0
    noise_std: float = 0.01
    bias_std: float = 0.001
    latency_s: float = 0.1
    lock_loss_per_s: float = 1.0 / 120.0
    mean_outage_s: float = 3.0

    def __post_init__(self) -> None:
        _check("DvlSensor.rate_hz", self.rate_hz, positive=True)
        for n in ("noise_std", "bias_std", "latency_s", "lock_loss_per_s"):
            _check(f"DvlSensor.{n}", getattr(self, n))
        _check("DvlSensor.mean_outage_s", self.mean_outage_s, positive=True)


@dataclass(frozen=True)
class DepthSensor:
    """Pressure depth (Bar30): NED down, m."""

    rate_hz: float = 10.0
    noise_std: float = 0.01
    bias_std: float = 0.01
    latency_s: float = 0.05

    def __post_init__(self) -> None:
        _check("DepthSensor.rate_hz", self.rate_hz, positive=True)
        for n in ("noise_std", "bias_std", "latency_s"):
            _check(f"DepthSensor.{n}", getattr(self, n))


@dataclass(frozen=True)
class AttitudeSensor:
    """IMU + compass: roll, pitch, yaw (rad) and body rates p, q, r (rad/s).

    Parameters
    ----------
    rate_hz, latency_s
        As :class:`PositionFixSensor`.
    tilt_noise_std : float
        Roll and pitch noise, rad.
    yaw_noise_std : float
        Compass yaw noise, rad.
    yaw_bias_std, yaw_bias_time_s : float
        Drifting compass bias: Gauss-Markov, stationary std (rad) and correlation time (s).
    rate_noise_std, rate_bias_std : float
        Gyro noise and per-axis bias drawn once, rad/s.
    accel_noise_std, accel_bias_std : float
        Accelerometer (gravity-compensated body acceleration ``d nu[:3] / dt``) noise and
        per-axis bias drawn once, m/s^2; delivered every control step (the IMU runs at 100 Hz
        and more) as an ``"accel"`` reading, or not at all when ``accel_noise_std`` is None.
    """

    rate_hz: float = 25.0
    tilt_noise_std: float = 0.01
    yaw_noise_std: float = 0.02
    yaw_bias_std: float = 0.01
    yaw_bias_time_s: float = 300.0
    rate_noise_std: float = 0.005
    rate_bias_std: float = 0.001
    latency_s: float = 0.02
    accel_noise_std: float | None = 0.02
    accel_bias_std: float = 0.005

    def __post_init__(self) -> None:
        _check("AttitudeSensor.rate_hz", self.rate_hz, positive=True)
        _check("AttitudeSensor.yaw_bias_time_s", self.yaw_bias_time_s, positive=True)
        for n in ("tilt_noise_std", "yaw_noise_std", "yaw_bias_std", "rate_noise_std",
                  "rate_bias_std", "latency_s", "accel_bias_std"):
            _check(f"AttitudeSensor.{n}", getattr(self, n))
        if self.accel_noise_std is not None:
            _check("AttitudeSensor.accel_noise_std", self.accel_noise_std)


@dataclass(frozen=True)
class SensorSuite:
    """The sensors one vehicle carries (``None``: not fitted) and its ESC telemetry."""

    position: PositionFixSensor | None = field(default_factory=PositionFixSensor)
    dvl: DvlSensor | None = field(default_factory=DvlSensor)
    depth: DepthSensor | None = field(default_factory=DepthSensor)
    attitude: AttitudeSensor | None = field(default_factory=AttitudeSensor)
    esc: EscTelemetry = "none"

    def __post_init__(self) -> None:
        if self.esc not in ESC_TELEMETRY:
            raise ValueError(f"SensorSuite.esc = {self.esc!r} is not one of {ESC_TELEMETRY}")
        if self.attitude is None:
            raise ValueError("SensorSuite.attitude is required (no navigation without heading)")

    def to_dict(self) -> dict[str, object]:
        """The suite as plain data (each sensor's fields, None where not fitted; ``esc``),
        for run and benchmark records."""
        return {
            "position_fix": asdict(self.position) if self.position else None,
            "dvl": asdict(self.dvl) if self.dvl else None,
            "depth": asdict(self.depth) if self.depth else None,
            "attitude": asdict(self.attitude) if self.attitude else None,
            "esc": self.esc,
        }


def realistic_suite() -> SensorSuite:
    """The issue's realistic setup: USBL 0.05 m at 1 Hz, DVL 0.01 m/s at 5 Hz, depth 0.01 m,
    compass 0.02 rad (the defaults above), no ESC telemetry."""
    return SensorSuite()


SENSOR_SUITES: dict[str, SensorSuite] = {
    "usbl+dvl": SensorSuite(),
    "ugps 4 Hz 0.1 m + dvl": SensorSuite(position=PositionFixSensor(rate_hz=4.0, noise_std=0.1)),
    "usbl only": SensorSuite(dvl=None),
    "dvl only (dead reckoning)": SensorSuite(position=None),
    "usbl+dvl, lock lost often": SensorSuite(
        dvl=DvlSensor(lock_loss_per_s=1.0 / 20.0, mean_outage_s=5.0)
    ),
}
"""Named sensor setups of the navigation benchmark (``benchmarks/bench_navigation.py``)."""


@dataclass(frozen=True)
class Measurement:
    """One sensor reading.

    Attributes
    ----------
    kind : str
        ``"position"`` (NED north, east, m), ``"dvl"`` (body u, v, w, m/s), ``"depth"`` (NED
        down, m), ``"attitude"`` (roll, pitch, yaw rad; p, q, r rad/s), ``"accel"`` (body
        acceleration over the last control step, m/s^2; ``t_valid`` is the step's start).
    t_valid : float
        When it was measured, s.
    t_arrival : float
        When it reaches the filter, s (``t_valid + latency``).
    value : ndarray
        The reading.
    std : ndarray
        The sensor's stated noise per entry (what a filter is told), same units.
    """

    kind: str
    t_valid: float
    t_arrival: float
    value: NDArray[np.float64]
    std: NDArray[np.float64]


class SensorBank:
    """Runtime state of one vehicle's sensors: sample times, biases, pending (late) readings.

    Parameters
    ----------
    suite : SensorSuite
    rng : numpy.random.Generator
        The only source of randomness (biases drawn here, then noise, dropouts, lock losses).
    t0 : float
        Start time, s; every sensor takes its first sample then.
    """

    def __init__(self, suite: SensorSuite, rng: np.random.Generator, t0: float = 0.0) -> None:
        self.suite = suite
        self.rng = rng
        self._next: dict[str, float] = {}
        self._pending: list[Measurement] = []
        s = suite
        self._pos_bias = rng.normal(0.0, s.position.bias_std, 2) if s.position else np.zeros(2)
        self._dvl_bias = rng.normal(0.0, s.dvl.bias_std, 3) if s.dvl else np.zeros(3)
        self._depth_bias = float(rng.normal(0.0, s.depth.bias_std)) if s.depth else 0.0
        att = s.attitude
        assert att is not None
        self._yaw_bias = float(rng.normal(0.0, att.yaw_bias_std))
        self._gyro_bias = rng.normal(0.0, att.rate_bias_std, 3)
        self._acc_bias = rng.normal(0.0, att.accel_bias_std, 3)
        self._prev_t: float | None = None
        self._prev_nu = np.zeros(3)
        self._dvl_locked = True
        self._dvl_t = t0
        for kind, sensor in self._sensors():
            self._next[kind] = t0
            del sensor
        self.dvl_lock_lost_s = 0.0
        """Total time the DVL spent without bottom lock, s."""

    def _sensors(self) -> list[tuple[str, object]]:
        s = self.suite
        out: list[tuple[str, object]] = []
        for kind, sensor in (("position", s.position), ("dvl", s.dvl), ("depth", s.depth),
                             ("attitude", s.attitude)):
            if sensor is not None:
                out.append((kind, sensor))
        return out

    def sample(
        self, t: float, eta: NDArray[np.float64], nu: NDArray[np.float64]
    ) -> list[Measurement]:
        """Readings that arrive by time ``t`` (s), given the true NED pose ``eta`` (6,) and body
        velocity ``nu`` (6,) at ``t`` (samples due now are taken from this state)."""
        eps = 1e-9
        acc = self._accelerometer(t, nu)
        for kind, sensor in self._sensors():
            if t + eps < self._next[kind]:
                continue
            rate = float(sensor.rate_hz)  # type: ignore[attr-defined]
            self._next[kind] += 1.0 / rate
            if self._next[kind] <= t + eps:  # a long step: skip missed samples, keep the phase
                self._next[kind] = t + 1.0 / rate
            m = self._read(kind, sensor, t, eta, nu)
            if m is not None:
                self._pending.append(m)
        ready = [m for m in self._pending if m.t_arrival <= t + eps]
        if ready:
            self._pending = [m for m in self._pending if m.t_arrival > t + eps]
            ready.sort(key=lambda m: m.t_arrival)
        if acc is not None:
            ready.insert(0, acc)
        return ready

    def _accelerometer(self, t: float, nu: NDArray[np.float64]) -> Measurement | None:
        """Mean body acceleration since the previous call (an ``"accel"`` reading, m/s^2)."""
        att = self.suite.attitude
        assert att is not None
        prev_t, self._prev_t = self._prev_t, t
        prev_nu = self._prev_nu.copy()
        self._prev_nu[:] = nu[:3]
        if att.accel_noise_std is None or prev_t is None or t - prev_t <= 1e-12:
            return None
        a = (nu[:3] - prev_nu) / (t - prev_t)
        v = a + self._acc_bias + self.rng.normal(0.0, att.accel_noise_std, 3)
        return Measurement("accel", prev_t, t, v, np.full(3, max(att.accel_noise_std, 1e-4)))

    def _read(
        self, kind: str, sensor: object, t: float, eta: NDArray[np.float64],
        nu: NDArray[np.float64],
    ) -> Measurement | None:
        rng = self.rng
        if kind == "position":
            s = sensor
            assert isinstance(s, PositionFixSensor)
            noise = rng.normal(0.0, s.noise_std, 2)
            if rng.random() < s.dropout:
                return None
            v = eta[:2] + self._pos_bias + noise
            return Measurement(kind, t, t + s.latency_s, v, np.full(2, max(s.noise_std, 1e-4)))
        if kind == "dvl":
            s = sensor
            assert isinstance(s, DvlSensor)
            self._advance_lock(s, t)
            noise = rng.normal(0.0, s.noise_std, 3)
            if not self._dvl_locked:
                return None
            v = nu[:3] + self._dvl_bias + noise
            return Measurement(kind, t, t + s.latency_s, v, np.full(3, max(s.noise_std, 1e-4)))
        if kind == "depth":
            s = sensor
            assert isinstance(s, DepthSensor)
            v = np.array([eta[2] + self._depth_bias + rng.normal(0.0, s.noise_std)])
            return Measurement(kind, t, t + s.latency_s, v, np.array([max(s.noise_std, 1e-4)]))
        s = sensor
        assert isinstance(s, AttitudeSensor)
        dt = 1.0 / s.rate_hz
        a = math.exp(-dt / s.yaw_bias_time_s)
        self._yaw_bias = a * self._yaw_bias + s.yaw_bias_std * math.sqrt(1 - a * a) * float(
            rng.standard_normal()
        )
        v = np.empty(6)
        v[:2] = eta[3:5] + rng.normal(0.0, s.tilt_noise_std, 2)
        yaw = eta[5] + self._yaw_bias + rng.normal(0.0, s.yaw_noise_std)
        v[2] = (yaw + math.pi) % (2.0 * math.pi) - math.pi
        v[3:] = nu[3:] + self._gyro_bias + rng.normal(0.0, s.rate_noise_std, 3)
        std = np.array([s.tilt_noise_std, s.tilt_noise_std,
                        math.hypot(s.yaw_noise_std, s.yaw_bias_std)] + [s.rate_noise_std] * 3)
        return Measurement("attitude", t, t + s.latency_s, v, np.maximum(std, 1e-4))

    def _advance_lock(self, s: DvlSensor, t: float) -> None:
        """Two-state Markov chain of bottom lock over ``[last sample, t]``."""
        dt = max(t - self._dvl_t, 0.0)
        self._dvl_t = t
        if s.lock_loss_per_s <= 0.0:
            return
        if self._dvl_locked:
            if self.rng.random() < 1.0 - math.exp(-s.lock_loss_per_s * dt):
                self._dvl_locked = False
        else:
            self.dvl_lock_lost_s += dt
            if self.rng.random() < 1.0 - math.exp(-dt / s.mean_outage_s):
                self._dvl_locked = True

    @property
    def dvl_locked(self) -> bool:
        """Whether the DVL has bottom lock now."""
        return self._dvl_locked


def body_to_ned_velocity(eta: NDArray[np.float64], nu: NDArray[np.float64]) -> NDArray[np.float64]:
    """Linear velocity over ground in NED (3,), m/s, of pose ``eta`` and body velocity ``nu``."""
    return rotation_matrix(eta[3], eta[4], eta[5]) @ nu[:3]


def with_position_noise(suite: SensorSuite, noise_std: float, rate_hz: float) -> SensorSuite:
    """``suite`` with another position-fix noise (m) and rate (Hz)."""
    pos = suite.position or PositionFixSensor()
    return replace(suite, position=replace(pos, noise_std=noise_std, rate_hz=rate_hz))
