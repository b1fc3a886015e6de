"""Thruster fault detection and health estimation from ESC telemetry (issue 4, item 4).

The detector never reads the injected truth (:class:`~aquachat.vehicle.thrusters.ThrusterFault`
or :attr:`Physics.health`). It sees what a BlueROV2 can measure: the allocator's thrust command
and, per thruster, the ESC telemetry (motor current and electrical rpm) that the plant side
generates from the *actual* thrust with a :class:`TelemetryModel`.

Sensor model (plant side, :class:`TelemetryModel`)
-------------------------------------------------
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

Detector (:class:`FaultDetector`)
---------------------------------
Per thruster and step (one compiled kernel, O(1) state, no history):

1. Expected thrust ``e`` = the known first-order lag (time constant ``tau``) of the command
   clipped to the bounds the detector currently believes (exact discretisation
   ``e <- c + (e - c) exp(-dt / tau)``).
2. Measured thrust ``F_hat``: the inverse-variance weighted fusion of the thrust implied by the
   current (bias-corrected; the bias is learnt while the expected thrust is ~0) and by the rpm,
   with variances linearised at ``|e|``.
3. Effectiveness sample ``r = F_hat / e``, used only when ``|e| >= min_command_n`` and its
   predicted noise is at most ``max_ratio_noise``; an exponential filter with time constant
   ``window_s`` gives ``rho``.
4. ``1 - rho > deficit_threshold`` for ``confirm_s`` of judged time declares a fault, with the
   health estimate ``h`` = the mean of ``r`` since the deficit began: ``failed`` when
   ``h < fail_below`` (health 0, latched until :meth:`FaultDetector.reset`), otherwise
   ``degraded`` with health ``h`` (refined by the running mean; a degraded thruster whose ``rho``
   later stays below ``fail_below`` for ``confirm_s`` is re-declared ``failed``).

Motion-based estimator (optional: when ``update`` gets ``nu`` and ``nu_dot_meas``)
--------------------------------------------------------------------------------
A 9-state Kalman filter on ``theta = [d_1 - 1, ..., d_6 - 1, b_X, b_Y, b_Z]`` (random walks) with
the measurement model ``nu_dot_meas = 1/2 (f_k + f_k+1) + M^-1 (K diag(e_bar) (d - 1) + b) + v``,
``f = nu_dot(eta, nu, K e)`` from the one dynamics function
(:func:`aquachat.vehicle.dynamics._dyn_row`, the kernel behind :func:`dynamics`), ``e_bar`` the
mean expected thrust over the step, ``b`` an unknown body force (current, buoyancy error) and
``v`` the acceleration noise. A thruster whose deficit ``1 - d`` exceeds
``motion_deficit_threshold`` and ``motion_z`` standard deviations for ``motion_confirm_s`` is
declared ``degraded`` with health ``max(d, fail_below)`` (never ``failed``: a failed thruster
reads 0 A / 0 rpm and is the telemetry path's call), one at a time, then ``motion_holdoff_s``
without another. It needs a good vehicle
model: the threshold (0.4) is set so that 30 % hydrodynamic mismatch gives no false alarm, so it
finds fouled props with effectiveness below ~0.55 (in a few seconds); milder ones go unnoticed.

The health vector (:attr:`FaultDetector.health`) is what the allocator uses
(``allocator.with_bounds(*thrusters.bounds(detector.health))``).

Call order in a loop (what :func:`evaluate_detection` does): compute the command ``u_k`` at
``t_k``, step the plant over ``[t_k, t_k + dt]``, sample the telemetry at ``t_k + dt``, then
``detector.update(t_k + dt, u_k, telemetry)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from aquachat.guidance.helix import HelixTrajectory
from aquachat.vehicle.kernels import dyn_row as _dyn_row
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.physics import Physics
from aquachat.vehicle.sim import CurrentModel, TrackingTask, VehicleSpec
from aquachat.vehicle.thruster_config import BLUEROV2_K, N_THRUSTERS
from aquachat.vehicle.thrusters import (
    POWER_COEFF_FORWARD,
    POWER_COEFF_REVERSE,
    ThrusterParams,
)

__all__ = [
    "T200_RPM_AT_MAX",
    "Detection",
    "DetectionStats",
    "DetectorParams",
    "FaultDetector",
    "FaultCase",
    "MotionSensorModel",
    "RunOutcome",
    "Telemetry",
    "TelemetryModel",
    "evaluate_detection",
    "run_detection_case",
    "rpm_from_thrust",
    "thrust_from_rpm",
]

T200_RPM_AT_MAX: float = 3500.0
"""Assumed T200 shaft speed at the 16 V maximum thrust (both directions), rpm. Thrust ~ rpm^2."""

_KIND_DEGRADED = 1
_KIND_FAILED = 2
_KIND_NAMES = {_KIND_DEGRADED: "degraded", _KIND_FAILED: "failed"}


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


# ---------------------------------------------------------------------------------- telemetry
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


# ---------------------------------------------------------------------------------- detector
@dataclass(frozen=True)
class DetectorParams:
    """Tuning of :class:`FaultDetector`.

    Parameters
    ----------
    window_s : float
        Time constant of the exponential filter of the effectiveness ratio, s.
    deficit_threshold : float
        Declare when ``1 - ratio`` exceeds this (0 < value < 1).
    min_command_n : float
        Thrusters whose expected thrust is below this (N) are not judged.
    max_ratio_noise : float
        Samples whose effectiveness ratio has a predicted noise (std, from the sensor noise
        linearised at the expected thrust) above this are not judged. With rpm telemetry this
        rarely binds; with current only it sets the smallest judged thrust (~3.1 N at defaults).
    confirm_s : float
        Active time the deficit must persist before a fault is declared, s.
    fail_below : float
        A ratio below this declares ``failed`` (health 0), otherwise ``degraded``.
    bias_window_s : float
        Time constant of the current-bias estimate (learnt while the expected thrust is ~0), s.
    current_noise_a, rpm_noise : float
        Assumed sensor noise (A, rpm), used to weight the current and rpm thrust estimates.
    current_bias_std_a : float
        Assumed spread of the ESC current offsets, A: it does not average out, so the current
        path is weighted (and gated) with ``hypot(current_noise_a, 3 current_bias_std_a)``.
    voltage_v : float
        Bus voltage, V.
    use_motion : bool
        Run the motion-based effectiveness estimator when ``update`` gets ``nu`` and
        ``nu_dot_meas`` (catches a degradation the telemetry does not show).
    accel_noise, angular_accel_noise : float
        Assumed noise (std) of the measured mean acceleration over one step, m/s^2 and rad/s^2.
    effectiveness_drift : float
        Random-walk intensity of each thruster's effectiveness in the estimator, 1/sqrt(s).
    disturbance_drift_n : float
        Random-walk intensity of the unknown horizontal body force (current), N/sqrt(s).
    heave_drift_n : float
        Random-walk intensity of the unknown heave force (buoyancy error), N/sqrt(s).
    motion_deficit_threshold : float
        Deficit ``1 - d`` the motion estimate must exceed (0 < value < 1); higher than the
        telemetry threshold because the motion model's errors (hydrodynamic mismatch) look like
        thrust deficits.
    motion_z : float
        The estimated deficit must exceed ``motion_z`` standard deviations (and
        ``motion_deficit_threshold``) ...
    motion_confirm_s : float
        ... for this long before the motion estimator declares a fault, s.
    motion_holdoff_s : float
        After a motion-based declaration, no other for this long (the estimate re-converges;
        one fault at a time), s.
    """

    window_s: float = 0.2
    deficit_threshold: float = 0.2
    min_command_n: float = 0.5
    max_ratio_noise: float = 0.15
    confirm_s: float = 0.3
    fail_below: float = 0.15
    bias_window_s: float = 5.0
    current_noise_a: float = 0.05
    current_bias_std_a: float = 0.02
    rpm_noise: float = 15.0
    voltage_v: float = 16.0
    use_motion: bool = True
    accel_noise: float = 0.05
    angular_accel_noise: float = 0.1
    effectiveness_drift: float = 0.05
    disturbance_drift_n: float = 0.7
    heave_drift_n: float = 0.05
    motion_deficit_threshold: float = 0.4
    motion_z: float = 5.0
    motion_confirm_s: float = 1.0
    motion_holdoff_s: float = 5.0

    def __post_init__(self) -> None:
        for name in (
            "window_s",
            "min_command_n",
            "max_ratio_noise",
            "bias_window_s",
            "voltage_v",
            "accel_noise",
            "angular_accel_noise",
            "effectiveness_drift",
            "disturbance_drift_n",
            "heave_drift_n",
            "motion_z",
            "motion_confirm_s",
        ):
            _finite_positive("DetectorParams", name, getattr(self, name))
        for name in ("confirm_s", "motion_holdoff_s", "current_bias_std_a"):
            _finite_positive("DetectorParams", name, getattr(self, name), allow_zero=True)
        for name in ("current_noise_a", "rpm_noise"):
            _finite_positive("DetectorParams", name, getattr(self, name))
        if not (math.isfinite(self.deficit_threshold) and 0.0 < self.deficit_threshold < 1.0):
            raise ValueError(
                f"DetectorParams.deficit_threshold = {self.deficit_threshold!r} is outside the "
                "limit (0, 1)"
            )
        if not (
            math.isfinite(self.motion_deficit_threshold)
            and 0.0 < self.motion_deficit_threshold < 1.0
        ):
            raise ValueError(
                f"DetectorParams.motion_deficit_threshold = {self.motion_deficit_threshold!r} is "
                "outside the limit (0, 1)"
            )
        top = 1.0 - self.deficit_threshold
        if not (math.isfinite(self.fail_below) and 0.0 <= self.fail_below < top):
            raise ValueError(
                f"DetectorParams.fail_below = {self.fail_below!r} is outside the limit "
                f"[0, 1 - deficit_threshold = {top:.3g})"
            )


@dataclass(frozen=True)
class Detection:
    """A declared thruster fault.

    Attributes
    ----------
    t : float
        Time of the declaration, s.
    thruster : int
        1-based thruster number, 1..6.
    health_estimate : float
        Estimated health at the declaration (0 = failed), in [0, 1].
    kind : {"failed", "degraded"}
    """

    t: float
    thruster: int
    health_estimate: float
    kind: Literal["failed", "degraded"]

    @property
    def index(self) -> int:
        """0-based thruster column."""
        return self.thruster - 1


@njit(cache=True)
def _detector_kernel(
    cmd, cur, rpm, has_rpm, e, rho, timer, sr, nr, kind, source, health, bias, lo, hi, p, new
):
    # pragma: no cover - compiled
    """One step of every thruster; writes new[i] = 1 for a new declaration; returns their count.

    p = [a_lag, alpha_rho, alpha_bias, min_cmd, deficit_thr, confirm_s, dt, fail_below, V,
         c_fwd, c_rev, k_fwd, k_rev, sig_I, sig_rpm, max_ratio_noise, F_max_fwd, F_max_rev]
    (the bounds ``lo, hi`` follow ``health``; the caller sets them after its own changes).
    """
    a_lag = p[0]
    alpha = p[1]
    alpha_b = p[2]
    min_cmd = p[3]
    thr = p[4]
    confirm = p[5]
    dt = p[6]
    fail_below = p[7]
    volt = p[8]
    sig_i = p[13]
    sig_w = p[14]
    count = 0
    for i in range(e.shape[0]):
        new[i] = 0
        c = min(max(cmd[i], lo[i]), hi[i])
        e[i] = c + (e[i] - c) * a_lag
        ei = e[i]
        mag = abs(ei)
        if kind[i] == 2:
            continue
        if mag < 0.02:  # thruster idle: learn the current offset
            bias[i] += alpha_b * (cur[i] - bias[i])
        if mag < min_cmd:
            continue
        fwd = ei >= 0.0
        cp = p[9] if fwd else p[10]
        kk = p[11] if fwd else p[12]
        # thrust implied by the current (no sign: take the expected one)
        ic = cur[i] - bias[i]
        f_i = 0.0
        if ic > 0.0:
            f_i = (volt * ic / cp) ** (2.0 / 3.0)
        if not fwd:
            f_i = -f_i
        s_i = sig_i * volt / (1.5 * cp * math.sqrt(mag))  # sig_i includes the bias uncertainty
        w_i = 1.0 / (s_i * s_i)
        num = w_i * f_i
        den = w_i
        if has_rpm:
            w = rpm[i]
            kw = p[11] if w >= 0.0 else p[12]
            f_r = kw * w * abs(w)
            s_r = 2.0 * math.sqrt(kk * mag) * sig_w
            w_r = 1.0 / (s_r * s_r)
            num += w_r * f_r
            den += w_r
        if 1.0 / (math.sqrt(den) * mag) > p[15]:  # ratio too noisy at this thrust: skip
            continue
        r = (num / den) / ei
        rho[i] += alpha * (r - rho[i])
        suspicious = 1.0 - rho[i] > thr
        if kind[i] == 1:  # declared degraded: refine (mean since the suspicion began)
            sr[i] += r
            nr[i] += 1.0
            if source[i] != 2:  # (a motion-based declaration is refined by that estimator)
                health[i] = min(max(sr[i] / nr[i], 0.0), 1.0)
                lo[i] = -p[17] * health[i]
                hi[i] = p[16] * health[i]
            if suspicious and rho[i] < fail_below:
                timer[i] += dt
            else:
                timer[i] = 0.0
            if timer[i] >= confirm - 1e-12:
                kind[i] = 2
                health[i] = 0.0
                lo[i] = 0.0
                hi[i] = 0.0
                new[i] = 1
                count += 1
            continue
        if not suspicious:
            timer[i] = 0.0
            continue
        if timer[i] == 0.0:
            sr[i] = 0.0
            nr[i] = 0.0
        timer[i] += dt
        sr[i] += r
        nr[i] += 1.0
        if timer[i] >= confirm - 1e-12:
            est = sr[i] / nr[i]
            new[i] = 1
            count += 1
            if est < fail_below:
                kind[i] = 2
                health[i] = 0.0
            else:
                kind[i] = 1
                source[i] = 1
                health[i] = min(max(est, 0.0), 1.0)
            lo[i] = -p[17] * health[i]
            hi[i] = p[16] * health[i]
    return count


_N_MOTION = N_THRUSTERS + 3  # effectiveness deficits (6) + body force bias X, Y, Z


@njit(cache=True)
def _motion_kernel(
    eta, nu, acc, e, e_prev, f_prev, ws, theta, pmat, kmat, minv_k, pv, q, r, pcap, mst,
    kind, source, health, timer, lo, hi, dp, new
):
    # pragma: no cover - compiled
    """Kalman update of theta = [d_i - 1 (6), b_X, b_Y, b_Z] from one measured acceleration,
    then the declarations; returns their number.

    Model: ``acc = 1/2 (f_k + f_k+1) + M^-1 (K diag(e_bar) (d - 1) + b) + v`` with
    ``f = nu_dot(eta, nu, K e)`` from the one dynamics function, ``e_bar`` the mean expected
    thrust over the step, ``v`` white noise of variance ``r``; random-walk parameters
    (variance ``q`` per step, not grown past ``pcap``).

    mst = [has_prev, holdoff_left_s]; dp = [thr, z, confirm_s, dt, fail_below, holdoff_s,
    F_max_fwd, F_max_rev]. A thruster whose deficit exceeds ``thr`` and ``z`` standard deviations
    for ``confirm_s`` is declared (one at a time: the largest z-score; none for ``holdoff_s``
    after a declaration, while the estimate re-converges).
    """
    n = theta.shape[0]
    tau = ws[0, :6]
    eta_dot = ws[1, :6]
    f_now = ws[2, :6]
    ebar = ws[3, :6]
    h = ws[4]
    ph = ws[5]
    for j in range(6):
        acc_j = 0.0
        for i in range(6):
            acc_j += kmat[j, i] * e[i]
        tau[j] = acc_j
    _dyn_row(eta, nu, tau, pv, eta_dot, f_now)
    if mst[0] == 1.0:
        for i in range(n):
            if pmat[i, i] < pcap[i]:
                pmat[i, i] += q[i]
        for i in range(6):
            ebar[i] = 0.5 * (e[i] + e_prev[i])
        for j in range(6):
            for i in range(6):
                h[i] = minv_k[j, i] * ebar[i]
            for m in range(3):
                h[6 + m] = pv[j * 6 + m]  # M^-1[j, m]: body force bias X, Y, Z
            innov = acc[j] - 0.5 * (f_prev[j] + f_now[j])
            for i in range(n):
                innov -= h[i] * theta[i]
            s = r[j]
            for a in range(n):
                acc_a = 0.0
                for b in range(n):
                    acc_a += pmat[a, b] * h[b]
                ph[a] = acc_a
                s += h[a] * acc_a
            for a in range(n):
                ka = ph[a] / s
                theta[a] += ka * innov
                for b in range(n):
                    pmat[a, b] -= ka * ph[b]
    for i in range(6):
        f_prev[i] = f_now[i]
        e_prev[i] = e[i]
    mst[0] = 1.0
    # declarations
    thr = dp[0]
    z = dp[1]
    confirm = dp[2]
    dt = dp[3]
    fail_below = dp[4]
    best = -1
    best_z = 0.0
    for i in range(kind.shape[0]):
        new[i] = 0
        if kind[i] == 2 or (kind[i] == 1 and source[i] == 1):
            timer[i] = 0.0
            continue  # failed, or degraded by the telemetry path (which refines it)
        d = 1.0 + theta[i]
        sd = math.sqrt(max(pmat[i, i], 1e-30))
        deficit = 1.0 - d
        if kind[i] == 1:  # declared by this estimator: refine
            health[i] = min(max(d, fail_below), 1.0)
            lo[i] = -dp[7] * health[i]
            hi[i] = dp[6] * health[i]
        if deficit > thr and deficit > z * sd:
            timer[i] += dt
        else:
            timer[i] = 0.0
        if timer[i] >= confirm - 1e-12 and kind[i] == 0:
            if deficit / sd > best_z:
                best_z = deficit / sd
                best = i
    if mst[1] > 0.0:
        mst[1] -= dt
        return 0
    if best < 0:
        return 0
    i = best
    kind[i] = 1
    source[i] = 2
    health[i] = min(max(1.0 + theta[i], fail_below), 1.0)
    lo[i] = -dp[7] * health[i]
    hi[i] = dp[6] * health[i]
    new[i] = 1
    mst[1] = dp[5]
    for j in range(kind.shape[0]):
        timer[j] = 0.0
    return 1


class FaultDetector:
    """Thruster fault detector and health estimator (see the module doc).

    Parameters
    ----------
    params : DetectorParams
    dt : float
        Update period, s (the control period; ``update`` is called once per step).
    n_thrusters : int
        Number of thrusters (6 for the BlueROV2).
    thrusters : ThrusterParams or None
        Known thruster model (lag time constant, limits); default T200.
    K : 6x6 array or None
        Known thruster configuration (motion estimator); default the paper's BlueROV2 K.
    model : BlueROV2Params or None
        Known vehicle model (motion estimator); default the nominal BlueROV2.
    """

    def __init__(
        self,
        params: DetectorParams,
        dt: float,
        n_thrusters: int = N_THRUSTERS,
        thrusters: ThrusterParams | None = None,
        *,
        K: ArrayLike | None = None,
        model: BlueROV2Params | None = None,
    ) -> None:
        if not isinstance(params, DetectorParams):
            raise TypeError(f"params must be a DetectorParams, got {params!r}")
        _finite_positive("FaultDetector", "dt", float(dt))
        if int(n_thrusters) != n_thrusters or n_thrusters != N_THRUSTERS:
            raise ValueError(
                f"FaultDetector.n_thrusters = {n_thrusters!r}: only {N_THRUSTERS} is supported"
            )
        self.params = params
        self.dt = float(dt)
        self.n_thrusters = int(n_thrusters)
        self.thrusters = thrusters or ThrusterParams()
        kf, kr = _rpm_coeffs(self.thrusters)
        self._p = np.array(
            [
                math.exp(-self.dt / self.thrusters.time_constant_s),
                1.0 - math.exp(-self.dt / params.window_s),
                1.0 - math.exp(-self.dt / params.bias_window_s),
                params.min_command_n,
                params.deficit_threshold,
                params.confirm_s,
                self.dt,
                params.fail_below,
                params.voltage_v,
                POWER_COEFF_FORWARD,
                POWER_COEFF_REVERSE,
                kf,
                kr,
                math.hypot(params.current_noise_a, 3.0 * params.current_bias_std_a),
                params.rpm_noise,
                params.max_ratio_noise,
                self.thrusters.max_forward_n,
                self.thrusters.max_reverse_n,
            ]
        )
        kmat = np.ascontiguousarray(BLUEROV2_K if K is None else K, dtype=np.float64)
        if kmat.shape != (6, N_THRUSTERS) or not np.all(np.isfinite(kmat)):
            raise ValueError(f"FaultDetector.K must be a finite 6x6 matrix, got {kmat.shape}")
        self._K = kmat
        self.model = model or BlueROV2Params()
        self._pv = self.model.packed
        self._minv_k = np.ascontiguousarray(self.model.mass_matrix_inv @ kmat)
        dof = params.effectiveness_drift**2 * self.dt
        self._q = np.array(
            [dof] * N_THRUSTERS
            + [params.disturbance_drift_n**2 * self.dt] * 2
            + [params.heave_drift_n**2 * self.dt]
        )
        self._r = np.array([params.accel_noise**2] * 3 + [params.angular_accel_noise**2] * 3)
        self._pcap = np.array([0.25] * N_THRUSTERS + [100.0, 100.0, 25.0])
        self._zeros = np.zeros(self.n_thrusters)
        self._new = np.zeros(self.n_thrusters, dtype=np.int64)
        self._new_m = np.zeros(self.n_thrusters, dtype=np.int64)
        self._level = np.zeros(6)
        self._ws = np.zeros((6, _N_MOTION))
        self._dp = np.array(
            [
                params.motion_deficit_threshold,
                params.motion_z,
                params.motion_confirm_s,
                self.dt,
                params.fail_below,
                params.motion_holdoff_s,
                self.thrusters.max_forward_n,
                self.thrusters.max_reverse_n,
            ]
        )
        self.reset()

    def reset(self) -> None:
        """Forget all declarations and filter states (all thrusters healthy)."""
        n = self.n_thrusters
        self._e = np.zeros(n)
        self._rho = np.ones(n)
        self._timer = np.zeros(n)
        self._sum = np.zeros(n)
        self._cnt = np.zeros(n)
        self._kind = np.zeros(n, dtype=np.int64)
        self._source = np.zeros(n, dtype=np.int64)
        self._health = np.ones(n)
        self._bias = np.zeros(n)
        self._lo, self._hi = self.thrusters.bounds(self._health)
        self._detections: list[Detection] = []
        # motion estimator
        self._theta = np.zeros(_N_MOTION)
        self._pmat = np.diag([0.01**2] * n + [5.0**2, 5.0**2, 1.0**2])
        self._f_prev = np.zeros(6)
        self._e_prev = np.zeros(n)
        self._mst = np.zeros(2)
        self._mtimer = np.zeros(n)

    def update(
        self,
        t: float,
        thrust_cmd: NDArray[np.float64],
        telemetry: Telemetry,
        *,
        nu: NDArray[np.float64] | None = None,
        nu_dot_meas: NDArray[np.float64] | None = None,
        eta: NDArray[np.float64] | None = None,
    ) -> list[Detection]:
        """Process one step; returns the detections declared in it (usually none).

        Parameters
        ----------
        t : float
            Time of the measurements, s (end of the step the command was applied over).
        thrust_cmd : ndarray (6,)
            The allocator's command applied during the step, N.
        telemetry : Telemetry
            ESC telemetry sampled at ``t``.
        nu : ndarray (6,), optional
            Measured body velocity at ``t`` [u, v, w, p, q, r] (m/s, rad/s; DVL + gyro).
        nu_dot_meas : ndarray (6,), optional
            Measured mean body acceleration over the step (e.g. the finite difference of the
            measured velocity), m/s^2 and rad/s^2. With ``nu`` it drives the motion estimator.
        eta : ndarray (6,), optional
            NED pose at ``t`` (only roll and pitch matter: restoring forces); default level.
        """
        cmd = np.ascontiguousarray(thrust_cmd, dtype=np.float64)
        cur = np.ascontiguousarray(telemetry.current_a, dtype=np.float64)
        if cmd.shape != (self.n_thrusters,) or cur.shape != (self.n_thrusters,):
            raise ValueError(
                f"thrust_cmd and telemetry.current_a must have shape ({self.n_thrusters},), got "
                f"{cmd.shape} and {cur.shape}"
            )
        has_rpm = telemetry.rpm is not None
        rpm = np.ascontiguousarray(telemetry.rpm, dtype=np.float64) if has_rpm else self._zeros
        count = _detector_kernel(
            cmd,
            cur,
            rpm,
            has_rpm,
            self._e,
            self._rho,
            self._timer,
            self._sum,
            self._cnt,
            self._kind,
            self._source,
            self._health,
            self._bias,
            self._lo,
            self._hi,
            self._p,
            self._new,
        )
        new = self._new
        if self.params.use_motion and nu is not None and nu_dot_meas is not None:
            nu_a = np.ascontiguousarray(nu, dtype=np.float64)
            acc = np.ascontiguousarray(nu_dot_meas, dtype=np.float64)
            eta_a = self._level if eta is None else np.ascontiguousarray(eta, dtype=np.float64)
            if nu_a.shape != (6,) or acc.shape != (6,) or eta_a.shape != (6,):
                raise ValueError(
                    f"nu, nu_dot_meas and eta must have shape (6,), got {nu_a.shape}, "
                    f"{acc.shape} and {eta_a.shape}"
                )
            cm = _motion_kernel(
                eta_a,
                nu_a,
                acc,
                self._e,
                self._e_prev,
                self._f_prev,
                self._ws,
                self._theta,
                self._pmat,
                self._K,
                self._minv_k,
                self._pv,
                self._q,
                self._r,
                self._pcap,
                self._mst,
                self._kind,
                self._source,
                self._health,
                self._mtimer,
                self._lo,
                self._hi,
                self._dp,
                self._new_m,
            )
            if cm:
                new = new | self._new_m
                count += cm
        if count == 0:
            return []
        out = []
        for i in np.flatnonzero(new):
            k = int(self._kind[i])
            out.append(
                Detection(
                    t=float(t),
                    thruster=int(i) + 1,
                    health_estimate=float(self._health[i]),
                    kind=_KIND_NAMES[k],  # type: ignore[arg-type]
                )
            )
        self._detections.extend(out)
        return out

    @property
    def motion_effectiveness(self) -> NDArray[np.float64]:
        """Motion-based effectiveness estimate per thruster (6,) (1 until it has data)."""
        return 1.0 + self._theta[: self.n_thrusters]

    @property
    def motion_effectiveness_std(self) -> NDArray[np.float64]:
        """Standard deviation of :attr:`motion_effectiveness` (6,)."""
        return np.sqrt(np.diag(self._pmat)[: self.n_thrusters])

    @property
    def disturbance_estimate(self) -> NDArray[np.float64]:
        """Estimated unknown body force [X, Y, Z] (3,), N."""
        return self._theta[self.n_thrusters :].copy()

    @property
    def health(self) -> NDArray[np.float64]:
        """Current health estimate (6,): 1 healthy, 0 failed (what the allocator uses)."""
        return self._health.copy()

    @property
    def detections(self) -> tuple[Detection, ...]:
        """All detections since the last :meth:`reset`, in order."""
        return tuple(self._detections)

    @property
    def expected_thrust(self) -> NDArray[np.float64]:
        """The detector's model of the current thrust (6,), N."""
        return self._e.copy()

    @property
    def effectiveness(self) -> NDArray[np.float64]:
        """Filtered delivered / expected thrust ratio per thruster (6,)."""
        return self._rho.copy()

    @property
    def current_bias(self) -> NDArray[np.float64]:
        """Learnt current offset per ESC (6,), A."""
        return self._bias.copy()


# ---------------------------------------------------------------------------------- evaluation
@dataclass(frozen=True)
class FaultCase:
    """An injected fault of an evaluation run (the truth, plant side only).

    Parameters
    ----------
    thruster : int
        1-based thruster, 1..6.
    at_s : float
        Onset, s.
    health : float
        0 = failed (delivers 0 N, reads 0 A / 0 rpm); 0 < h < 1 = degraded (delivers ``h``
        times the command, the effectiveness model).
    """

    thruster: int
    at_s: float
    health: float = 0.0

    def __post_init__(self) -> None:
        if int(self.thruster) != self.thruster or not 1 <= self.thruster <= N_THRUSTERS:
            raise ValueError(
                f"FaultCase.thruster = {self.thruster!r} is outside the limit 1..{N_THRUSTERS}"
            )
        _finite_positive("FaultCase", "at_s", self.at_s, allow_zero=True)
        if not (math.isfinite(self.health) and 0.0 <= self.health < 1.0):
            raise ValueError(f"FaultCase.health = {self.health!r} is outside the limit [0, 1)")

    @property
    def index(self) -> int:
        """0-based thruster column."""
        return int(self.thruster) - 1

    @property
    def kind(self) -> Literal["failed", "degraded"]:
        """``"failed"`` for health 0, else ``"degraded"``."""
        return "failed" if self.health == 0.0 else "degraded"


@dataclass(frozen=True)
class RunOutcome:
    """Result of one evaluation run.

    Attributes
    ----------
    faults : tuple of FaultCase
        Injected faults, by onset (empty: a fault-free run).
    detections : tuple of Detection
    final_health : ndarray (6,)
        The detector's estimate at the end.
    duration_s : float
    t : ndarray (N,)
        Time of each control step, s.
    position_error_m : ndarray (N,)
        Distance to the reference at each step, m.
    excited_at_s : tuple of (float or None)
        Per fault: first time at or after its onset at which the thruster's expected thrust
        reached ``min_command_n`` (before that a fault has no effect and cannot be seen).
    """

    faults: tuple[FaultCase, ...]
    detections: tuple[Detection, ...]
    final_health: NDArray[np.float64] = field(repr=False)
    duration_s: float
    t: NDArray[np.float64] = field(repr=False)
    position_error_m: NDArray[np.float64] = field(repr=False)
    excited_at_s: tuple[float | None, ...] = ()

    @property
    def fault(self) -> FaultCase | None:
        """The first fault (None in a fault-free run); the statistics use this one."""
        return self.faults[0] if self.faults else None

    def detection_of(self, fault: FaultCase) -> Detection | None:
        """First detection of the fault's thruster at or after its onset."""
        for d in self.detections:
            if d.thruster == fault.thruster and d.t >= fault.at_s:
                return d
        return None

    def delay_of(self, fault: FaultCase) -> float | None:
        """Detection delay of a fault from its onset, s (None when not detected)."""
        d = self.detection_of(fault)
        return None if d is None else d.t - fault.at_s

    @property
    def true_detection(self) -> Detection | None:
        """First detection of the (first) faulty thruster at or after the onset."""
        return None if self.fault is None else self.detection_of(self.fault)

    @property
    def delay_s(self) -> float | None:
        """Detection delay of the (first) fault from its onset, s (None: not detected/no fault)."""
        return None if self.fault is None else self.delay_of(self.fault)

    @property
    def delay_after_excitation_s(self) -> float | None:
        """Detection delay of the (first) fault from the first time its thruster was commanded
        (see ``excited_at_s``), s; None when not detected."""
        d = self.true_detection
        if d is None or not self.excited_at_s or self.excited_at_s[0] is None:
            return None
        return d.t - self.excited_at_s[0]

    @property
    def false_alarms(self) -> tuple[Detection, ...]:
        """Detections of a thruster without a fault, or before its fault's onset."""
        onset = {f.thruster: f.at_s for f in reversed(self.faults)}
        return tuple(
            d for d in self.detections if d.thruster not in onset or d.t < onset[d.thruster]
        )

    @property
    def fault_free_time_s(self) -> float:
        """Simulated time without a fault (the whole run, or up to the first onset), s."""
        return self.duration_s if self.fault is None else min(self.fault.at_s, self.duration_s)

    @property
    def health_error(self) -> float | None:
        """|final health estimate - truth| of the (first) faulty thruster when detected."""
        if self.fault is None or self.true_detection is None:
            return None
        return abs(float(self.final_health[self.fault.thruster - 1]) - self.fault.health)

    @property
    def kind_correct(self) -> bool | None:
        """Whether the last declared kind of the (first) faulty thruster matches the truth."""
        if self.fault is None or self.true_detection is None:
            return None
        last = [d for d in self.detections if d.thruster == self.fault.thruster][-1]
        return last.kind == self.fault.kind

    def max_position_error(self, t_from: float = 0.0, t_to: float = math.inf) -> float:
        """Largest distance to the reference with ``t_from <= t <= t_to``, m (0 if none)."""
        m = (self.t >= t_from) & (self.t <= t_to)
        return float(self.position_error_m[m].max()) if np.any(m) else 0.0


@dataclass(frozen=True)
class DetectionStats:
    """Detection performance over a batch of runs (see :func:`evaluate_detection`)."""

    outcomes: tuple[RunOutcome, ...] = field(repr=False)

    def _faulty(self, kind: str | None = None) -> list[RunOutcome]:
        return [
            o
            for o in self.outcomes
            if o.fault is not None and (kind is None or o.fault.kind == kind)
        ]

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        return len(self.outcomes)

    @property
    def n_faulty(self) -> int:
        """Runs with an injected fault."""
        return len(self._faulty())

    def delays(self, kind: str | None = None) -> NDArray[np.float64]:
        """Detection delays (s) of the detected faults (optionally of one kind)."""
        return np.array([o.delay_s for o in self._faulty(kind) if o.delay_s is not None])

    def delays_after_excitation(self, kind: str | None = None) -> NDArray[np.float64]:
        """Delays (s) from the first use of the faulty thruster after the onset."""
        return np.array(
            [
                o.delay_after_excitation_s
                for o in self._faulty(kind)
                if o.delay_after_excitation_s is not None
            ]
        )

    def missed(self, kind: str | None = None) -> int:
        """Faults never detected by the end of their run."""
        return sum(1 for o in self._faulty(kind) if o.delay_s is None)

    def delay_summary(
        self, kind: str | None = None, *, from_excitation: bool = False
    ) -> dict[str, float]:
        """``{"mean", "p95", "max"}`` of the delays (from the onset, or from the first use of
        the thruster after it), s (NaN when none)."""
        d = self.delays_after_excitation(kind) if from_excitation else self.delays(kind)
        if d.size == 0:
            return {"mean": math.nan, "p95": math.nan, "max": math.nan}
        return {
            "mean": float(d.mean()),
            "p95": float(np.percentile(d, 95)),
            "max": float(d.max()),
        }

    @property
    def n_false_alarms(self) -> int:
        """Detections of healthy thrusters (or before an onset), all runs."""
        return sum(len(o.false_alarms) for o in self.outcomes)

    @property
    def fault_free_hours(self) -> float:
        """Simulated fault-free operation, h."""
        return sum(o.fault_free_time_s for o in self.outcomes) / 3600.0

    @property
    def false_alarms_per_hour(self) -> float:
        """False alarms per hour of fault-free operation."""
        h = self.fault_free_hours
        return self.n_false_alarms / h if h > 0 else math.nan

    @property
    def runs_with_false_alarm(self) -> float:
        """Fraction of runs with at least one false alarm."""
        return sum(1 for o in self.outcomes if o.false_alarms) / max(self.n_runs, 1)

    def health_errors(self, kind: str | None = None) -> NDArray[np.float64]:
        """|estimate - truth| of the detected faulty thrusters at the end of their run."""
        return np.array(
            [o.health_error for o in self._faulty(kind) if o.health_error is not None]
        )

    @property
    def misclassified(self) -> int:
        """Detected faults declared with the wrong kind (failed vs degraded)."""
        return sum(1 for o in self._faulty() if o.kind_correct is False)

    def table(self) -> list[tuple[str, str]]:
        """(name, value) rows for printing."""
        rows: list[tuple[str, str]] = [
            ("runs (with fault)", f"{self.n_runs} ({self.n_faulty})"),
        ]
        for kind in ("failed", "degraded"):
            n = len(self._faulty(kind))
            if n == 0:
                continue
            s = self.delay_summary(kind)
            rows.append(
                (
                    f"{kind}: delay mean / p95 / max (s)",
                    f"{s['mean']:.3f} / {s['p95']:.3f} / {s['max']:.3f}",
                )
            )
            s = self.delay_summary(kind, from_excitation=True)
            rows.append(
                (
                    f"{kind}: same, from first use after onset",
                    f"{s['mean']:.3f} / {s['p95']:.3f} / {s['max']:.3f}",
                )
            )
            rows.append((f"{kind}: missed", f"{self.missed(kind)} of {n}"))
            he = self.health_errors(kind)
            if he.size:
                rows.append(
                    (f"{kind}: health error mean / max", f"{he.mean():.3f} / {he.max():.3f}")
                )
        rows += [
            ("misclassified (failed <-> degraded)", str(self.misclassified)),
            ("false alarms (total)", str(self.n_false_alarms)),
            ("fault-free operation (h)", f"{self.fault_free_hours:.3f}"),
            ("false alarms per hour", f"{self.false_alarms_per_hour:.3f}"),
            ("runs with a false alarm", f"{self.runs_with_false_alarm:.3f}"),
        ]
        return rows


def _random_helix(rng: np.random.Generator) -> HelixTrajectory:
    return HelixTrajectory(
        center=(0.0, 0.0),
        radius=3.0,
        z_top=0.0,
        z_bottom=-5.0,
        pitch=0.5,
        speed=0.25,
        theta0=float(rng.uniform(0.0, 2.0 * math.pi)),
        ccw=bool(rng.integers(2)),
    )


def run_detection_case(
    fault: FaultCase | Sequence[FaultCase] | None,
    rng: np.random.Generator,
    *,
    duration_s: float = 40.0,
    params: DetectorParams | None = None,
    telemetry: TelemetryModel | None = None,
    current: CurrentModel | None = None,
    trajectory: object | None = None,
    dt: float = 0.02,
    closed_loop: bool = True,
    motion: bool = True,
    motion_sensor: MotionSensorModel | None = None,
    plant: BlueROV2Params | None = None,
    on_step: Callable[[float, FaultDetector, Physics], None] | None = None,
) -> RunOutcome:
    """Fly one BlueROV2 along a trajectory with an optional fault and run the detector.

    The loop is the executor's: ``TrackingTask`` command at ``t_k``, one :class:`Physics` step,
    telemetry from the actual thrust, ``detector.update(t_k + dt, ...)``; with ``closed_loop``
    the allocator's bounds follow the detector's health estimate
    (``task.allocator = task.allocator.with_bounds(*thrusters.bounds(detector.health))``).
    A failed thruster is injected through :meth:`Physics.set_health`; a degraded one scales the
    command the plant receives by its health (effectiveness model).

    Parameters
    ----------
    fault : FaultCase, sequence of FaultCase, or None
        Injected fault(s) (at most one per thruster).
    rng : numpy.random.Generator
        Only source of randomness (telemetry noise, gusts).
    duration_s : float
        Simulated time, s.
    params : DetectorParams or None
    telemetry : TelemetryModel or None
        Default: biases drawn from ``rng`` (std 0.02 A).
    current : CurrentModel or None
        Disturbance (default none).
    trajectory : Trajectory or None
        Default: the benchmark helix around (0, 0), radius 3 m, starting east.
    dt : float
        Control period, s.
    closed_loop : bool
        Feed the health estimate back to the allocator.
    motion : bool
        Give the detector the motion measurements of ``motion_sensor`` (default
        :class:`MotionSensorModel`).
    plant : BlueROV2Params or None
        The simulated vehicle; the controller and the detector keep the nominal model, so a
        different value models parameter mismatch.
    on_step : callable(t, detector, physics) or None
        Optional observer (plotting, logging) called after each detector update.
    """
    _finite_positive("run_detection_case", "duration_s", duration_s)
    if fault is None:
        faults: tuple[FaultCase, ...] = ()
    elif isinstance(fault, FaultCase):
        faults = (fault,)
    else:
        faults = tuple(sorted(fault, key=lambda f: f.at_s))
    for f in faults:
        if not isinstance(f, FaultCase):
            raise TypeError(f"run_detection_case fault must hold FaultCase, got {f!r}")
    if len({f.thruster for f in faults}) != len(faults):
        raise ValueError("run_detection_case: at most one fault per thruster")
    params = params or DetectorParams()
    thrusters = ThrusterParams()
    bparams = BlueROV2Params()
    tel = telemetry or TelemetryModel.with_random_bias(rng)
    traj = trajectory if trajectory is not None else HelixTrajectory()
    task = TrackingTask(VehicleSpec(traj), bparams, thrusters, dt)  # type: ignore[arg-type]
    phys = Physics(1, plant or bparams, thrusters, dt=dt)
    p0, _, y0, _ = traj.sample(0.0)  # type: ignore[attr-defined]
    phys.set_pose(0, p0, y0)
    det = FaultDetector(params, dt, thrusters=thrusters)

    eff = np.ones(N_THRUSTERS)
    health_true = np.ones(N_THRUSTERS)
    cmd = np.zeros(N_THRUSTERS)
    dem = np.zeros(6)
    ach = np.zeros(6)
    plant_cmd = phys.command_buffer
    tau_d = phys.disturbance_buffer
    gust = np.zeros((1, 2))
    use_current = current is not None and current.active
    n_injected = 0
    msensor = motion_sensor or MotionSensorModel()
    excited: list[float | None] = [None] * len(faults)
    min_cmd = params.min_command_n
    nu_prev = phys.nu[0].copy()
    steps = int(round(duration_s / dt))
    errs = np.empty(steps)
    for k in range(steps):
        t = k * dt
        while n_injected < len(faults) and t >= faults[n_injected].at_s - 1e-12:
            f = faults[n_injected]
            n_injected += 1
            i = f.thruster - 1
            health_true[i] = f.health
            if f.health == 0.0:
                phys.set_health(0, np.where(health_true == 0.0, 0.0, 1.0))
            else:
                eff[i] = f.health
        task.command_into(phys.eta[0], phys.nu[0], t, cmd, dem, ach)
        errs[k] = math.dist(task.ref[:3], phys.eta[0, :3])
        plant_cmd[0] = cmd * eff
        if use_current:
            assert current is not None
            current.disturbance_into(phys.eta, gust, dt, rng, tau_d)
        phys.step(plant_cmd, tau_d)
        meas = tel.measure(phys.thrust[0], cmd, health_true, rng)
        if motion:
            nu_now, acc = msensor.measure(nu_prev, phys.nu[0], dt, rng)
            nu_prev = nu_now
            found = det.update(t + dt, cmd, meas, nu=nu_now, nu_dot_meas=acc, eta=phys.eta[0])
        else:
            found = det.update(t + dt, cmd, meas)
        if found and closed_loop:
            task.allocator = task.allocator.with_bounds(*thrusters.bounds(det.health))
        for j in range(n_injected):
            if excited[j] is None and abs(det.expected_thrust[faults[j].index]) >= min_cmd:
                excited[j] = t + dt
        if on_step is not None:
            on_step(t + dt, det, phys)
    return RunOutcome(
        faults=faults,
        detections=det.detections,
        final_health=det.health,
        duration_s=steps * dt,
        t=np.arange(steps) * dt,
        position_error_m=errs,
        excited_at_s=tuple(excited),
    )


def evaluate_detection(
    n_runs: int,
    rng: np.random.Generator,
    *,
    duration_s: float = 40.0,
    p_no_fault: float = 0.25,
    p_failed: float = 0.5,
    degraded_range: Sequence[float] = (0.3, 0.7),
    params: DetectorParams | None = None,
    max_current_n: float = 5.0,
    gust_std_n: float = 1.0,
    report_rpm: bool = True,
    noise_scale: float = 1.0,
    degraded_reads: Literal["thrust", "command"] = "thrust",
    motion: bool = True,
    plant: BlueROV2Params | None = None,
    dt: float = 0.02,
) -> DetectionStats:
    """A seeded batch of single-ROV helix runs with random faults; detection statistics.

    Each run: helix (radius 3 m, 0 -> -5 m, 0.25 m/s) from a random start angle and turning
    direction, a constant current of random direction and magnitude ``U(0, max_current_n)`` N
    plus gusts, ESC biases ``N(0, 0.02^2)`` A; with probability ``1 - p_no_fault`` one fault on a
    uniformly drawn thruster at an onset ``U(5, duration - 10)`` s: failed with probability
    ``p_failed``, else degraded to ``U(*degraded_range)``.

    Parameters
    ----------
    n_runs : int
        Number of runs (>= 1).
    rng : numpy.random.Generator
        Only source of randomness; the same seed gives the same statistics.
    duration_s : float
        Length of each run, s (>= 20).
    report_rpm : bool
        Whether the ESCs report rpm (else current only).
    noise_scale : float
        Multiplies the default current noise (0.05 A), rpm noise (15 rpm) and bias std
        (0.02 A); the detector keeps assuming the default noise.
    degraded_reads : {"thrust", "command"}
        See :class:`TelemetryModel`.
    motion : bool
        Feed the motion measurements to the detector (see :func:`run_detection_case`).
    plant : BlueROV2Params or None
        Simulated vehicle (model mismatch); controller and detector keep the nominal model.

    Returns
    -------
    DetectionStats
    """
    if int(n_runs) != n_runs or n_runs < 1:
        raise ValueError(f"evaluate_detection n_runs = {n_runs!r} must be an integer >= 1")
    if not (math.isfinite(duration_s) and duration_s >= 20.0):
        raise ValueError(f"evaluate_detection duration_s = {duration_s!r} must be >= 20 s")
    for name, v in (("p_no_fault", p_no_fault), ("p_failed", p_failed)):
        if not (math.isfinite(v) and 0.0 <= v <= 1.0):
            raise ValueError(f"evaluate_detection {name} = {v!r} is outside the limit [0, 1]")
    lo_d, hi_d = (float(x) for x in degraded_range)
    if not 0.0 < lo_d <= hi_d < 1.0:
        raise ValueError(
            f"evaluate_detection degraded_range = {degraded_range!r} must satisfy 0 < lo <= hi < 1"
        )
    _finite_positive("evaluate_detection", "noise_scale", noise_scale)
    outcomes = []
    for _ in range(int(n_runs)):
        run_rng = np.random.default_rng(rng.integers(2**63))
        tel = TelemetryModel.with_random_bias(
            run_rng,
            bias_std_a=0.02 * noise_scale,
            current_noise_a=0.05 * noise_scale,
            rpm_noise=15.0 * noise_scale,
            report_rpm=report_rpm,
            degraded_reads=degraded_reads,
        )
        traj = _random_helix(run_rng)
        ang = run_rng.uniform(0.0, 2.0 * math.pi)
        mag = run_rng.uniform(0.0, max_current_n)
        current = CurrentModel(
            force=(mag * math.cos(ang), mag * math.sin(ang), 0.0), gust_std=gust_std_n
        )
        fault = None
        if run_rng.random() >= p_no_fault:
            thr = int(run_rng.integers(1, N_THRUSTERS + 1))
            at = float(run_rng.uniform(5.0, duration_s - 10.0))
            h = 0.0 if run_rng.random() < p_failed else float(run_rng.uniform(lo_d, hi_d))
            fault = FaultCase(thr, at, h)
        outcomes.append(
            run_detection_case(
                fault,
                run_rng,
                duration_s=duration_s,
                params=params,
                telemetry=tel,
                current=current,
                trajectory=traj,
                dt=dt,
                motion=motion,
                plant=plant,
            )
        )
    return DetectionStats(tuple(outcomes))
