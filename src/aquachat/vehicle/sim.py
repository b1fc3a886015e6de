"""Task and loop layers: track timed trajectories with cascaded PID + allocation, record results.

* :class:`TrackingTask` (one vehicle): trajectory reference (scenario frame) -> NED reference ->
  :func:`~aquachat.vehicle.control.pid_step` -> ``ThrustAllocator``
  (rebuilt with the new bounds when a :class:`~aquachat.vehicle.thrusters.ThrusterFault` starts).
* :func:`simulate` steps a :class:`~aquachat.vehicle.physics.Physics` holding all vehicles (one
  batched RK4 call per control step) and returns one :class:`SimResult` per vehicle.

Control rate: 50 Hz by default (``dt = 0.02 s``), RK4 with 2 sub-steps (100 Hz); the thrust
command is
held over the control period.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from aquachat.vehicle.allocation import ThrustAllocator, restoring_moment_limits
from aquachat.vehicle.control import N_INTEGRATORS, PIDGains
from aquachat.vehicle.current import WaterCurrent
from aquachat.vehicle.dynamics import rotation_matrix
from aquachat.vehicle.frames import (
    ned_to_scenario_position,
    ned_to_scenario_yaw,
    wrap_angle,
)
from aquachat.vehicle.kernels import pid_kernel
from aquachat.vehicle.navigation import NavigationConfig, NavigationLane
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.physics import Physics
from aquachat.vehicle.reference import Trajectory
from aquachat.vehicle.sensors import SensorSuite
from aquachat.vehicle.thruster_config import BLUEROV2_K, N_THRUSTERS
from aquachat.vehicle.thrusters import ThrusterFault, ThrusterParams, health_at, thruster_power

__all__ = [
    "DEFAULT_WEIGHTS",
    "CurrentModel",
    "VehicleSpec",
    "TrackingTask",
    "SimResult",
    "simulate",
]

DEFAULT_WEIGHTS: tuple[float, ...] = (1.0, 1.0, 1.0, 0.01, 0.01, 1.0)
"""Allocator row weights (X, Y, Z, K, M, N) used unless a vehicle gives its own.

Roll and pitch are left to hydrostatics (weight 0.01): the paper's K has rank 5 with left null
vector ~ (-0.072, -0.001, 0, -0.018, 0.997, 0), so a surge force comes with a pitch moment
``M ~= 0.072 X``; demanding ``M = 0`` at full weight would cost surge authority."""

AXES: tuple[str, ...] = ("x", "y", "z", "yaw")

TILT_SOFT_FRACTION: float = 0.6
"""Fraction of :attr:`VehicleSpec.tilt_limit` from which the leaning moment is narrowed."""

GOVERNOR_TIME_CONSTANT_S: float = 1.0
"""Time constant of the reference governor's rate filter, s (:attr:`VehicleSpec.governor`)."""

GOVERNOR_MIN_RATE: float = 0.2
"""Slowest clock rate of the reference governor: a vehicle that cannot keep up at all still
sees its path move on (at a fifth of its speed), so no action waits forever."""


@dataclass(frozen=True)
class CurrentModel:
    """Ocean current as a disturbance force tau_d: constant plus optional random gusts.

    Parameters
    ----------
    force : 3 floats
        Constant force in the scenario frame (x east, y north, z up), N.
    gust_std : float
        Stationary standard deviation of each horizontal gust component, N (0 = no gusts).
    gust_time_constant : float
        Correlation time of the first-order Gauss-Markov gusts, s.
    """

    force: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gust_std: float = 0.0
    gust_time_constant: float = 5.0

    def __post_init__(self) -> None:
        f = np.asarray(self.force, dtype=float)
        if f.shape != (3,) or not np.all(np.isfinite(f)):
            raise ValueError(f"CurrentModel.force must be 3 finite numbers, got {self.force!r}")
        if not math.isfinite(self.gust_std) or self.gust_std < 0:
            raise ValueError(f"CurrentModel.gust_std = {self.gust_std!r} must be >= 0")
        if not math.isfinite(self.gust_time_constant) or self.gust_time_constant <= 0:
            raise ValueError(
                f"CurrentModel.gust_time_constant = {self.gust_time_constant!r} must be > 0"
            )

    @property
    def force_ned(self) -> NDArray[np.float64]:
        """Constant force in NED, N."""
        return ned_to_scenario_position(np.asarray(self.force, dtype=float))

    def next_gust(
        self, gust: NDArray[np.float64], dt: float, rng: np.random.Generator
    ) -> NDArray[np.float64]:
        """Advance a horizontal NED gust state (2,) by ``dt`` (exact Gauss-Markov update)."""
        a = math.exp(-dt / self.gust_time_constant)
        return a * gust + self.gust_std * math.sqrt(1.0 - a * a) * rng.standard_normal(2)

    @property
    def active(self) -> bool:
        """True when the current exerts any force (constant part or gusts)."""
        return bool(np.any(self.force_ned != 0.0) or self.gust_std > 0.0)

    def disturbance_into(
        self,
        eta: NDArray[np.float64],
        gust: NDArray[np.float64],
        dt: float,
        rng: np.random.Generator | None,
        tau_d: NDArray[np.float64],
    ) -> None:
        """One control step of the current for a batch of vehicles.

        Advances each vehicle's gust state ``gust`` (n, 2), NED, in place (vehicle by vehicle,
        in order, from ``rng``) and writes the body-frame force ``R^T f`` into ``tau_d[:, :3]``
        (n, 6), N, for poses ``eta`` (n, 6), NED.
        """
        f = np.repeat(self.force_ned[None, :], eta.shape[0], axis=0)
        if self.gust_std > 0:
            if rng is None:
                raise ValueError("CurrentModel with gusts needs a numpy.random.Generator")
            for i in range(eta.shape[0]):
                gust[i] = self.next_gust(gust[i], dt, rng)
            f[:, :2] += gust
        for i in range(eta.shape[0]):
            rot = rotation_matrix(eta[i, 3], eta[i, 4], eta[i, 5])
            tau_d[i, :3] = rot.T @ f[i]  # world (NED) force -> body frame


@dataclass(frozen=True)
class VehicleSpec:
    """One vehicle of a simulation.

    Parameters
    ----------
    trajectory : Trajectory
        Reference to track (scenario frame).
    faults : sequence of ThrusterFault
        Faults with their onset times.
    weights : 6 floats or None
        Allocator row weights (X, Y, Z, K, M, N); ``None`` = :data:`DEFAULT_WEIGHTS`.
    gains : PIDGains or None
    initial_position : 3 floats or None
        Start position (scenario frame, m); ``None`` = the trajectory's first point.
    initial_yaw : float or None
        Start yaw (scenario frame, rad); ``None`` = the trajectory's first yaw.
    K : 6x6 array or None
        Thruster configuration (default the paper's BlueROV2 K).
    model : BlueROV2Params or None
        Parameters the controller believes (feed-forward, effective masses); ``None`` = the plant's.
        A different value models parameter mismatch.
    sensors : SensorSuite or None
        ``None``: the controller reads the true state (ideal sensing). Otherwise it reads the
        estimate of a :class:`~aquachat.vehicle.navigation.NavigationLane` fed by these sensors.
    navigation : NavigationConfig or None
        Filter tuning with ``sensors`` (default :class:`NavigationConfig`).
    tilt_limit : float or None
        Tilt-safe allocation, rad (``None``: off): no command's roll or pitch moment beyond
        what the controller's model's restoring moment ``z_g W sin(tilt_limit)`` holds, and, as
        the (estimated) roll or pitch passes ``TILT_SOFT_FRACTION * tilt_limit``, the moment that
        would lean the vehicle further is narrowed linearly to 0 at ``tilt_limit`` (feedback
        that covers the plant's ``z_g``, weight and thrust errors; moments that right the vehicle
        keep the full limit).
    tilt_margin : float
        Factor on that moment for the model's uncertainty in ``z_g W``.
    current_feedforward : bool
        With ``sensors``: give the feed-forward the filter's current estimate.
    tilt_priority : {"uniform", "axis"}
        With ``tilt_limit``: how a demand that tilts too much is cut (``ThrustAllocator``'s
        ``moment_priority``): the whole horizontal demand (default) or only the axis that
        loads the moment (surge for pitch, sway for roll).
    roll_stiffness : float
        Active roll righting, N m per rad of (estimated) roll (0: off, roll left to
        hydrostatics as in the paper): the demand's roll moment is
        ``-(roll_stiffness phi + roll_damping p)``, capped at the tilt-safe limit, which the
        vertical thrusters 5 and 6 deliver without touching X, Y, Z or N.
    roll_damping : float
        N m s per rad of roll rate (with ``roll_stiffness``).
    governor : 2 floats or None
        Reference governor, position-error band ``(e0, e1)`` in m (``None``: off): while the
        reference moves, its clock runs at the rate ``s`` in [0, 1] that falls linearly from
        1 at an (estimated) position error ``e0`` to :data:`GOVERNOR_MIN_RATE` at ``e1``
        (filtered, time constant
        :data:`GOVERNOR_TIME_CONSTANT_S`), and its velocity and yaw rate are scaled by ``s``:
        a vehicle that cannot keep up (its force cut by the tilt limit, a current against it)
        makes the path wait instead of being left behind. The delay is
        :attr:`TrackingTask.governor_delay_s`.
    level_frame : bool
        Run the PID on the yaw-only (levelled) frame: the estimate's roll and pitch set to 0
        and its body velocity rotated into that frame, the demand applied as the body's.
        Off (default): the body frame, where a rolled vehicle's horizontal velocity demand
        becomes a heave demand (``w_d = sin(phi) v_d``); with thruster 5 out
        (``K = -0.072 Y - 0.111 Z``) that heave costs the roll budget the sway force needs.
    """

    trajectory: Trajectory
    faults: tuple[ThrusterFault, ...] = ()
    weights: tuple[float, ...] | None = None
    gains: PIDGains | None = None
    initial_position: tuple[float, float, float] | None = None
    initial_yaw: float | None = None
    K: NDArray[np.float64] | None = field(default=None, repr=False, compare=False)
    model: BlueROV2Params | None = None
    sensors: SensorSuite | None = None
    navigation: NavigationConfig | None = None
    tilt_limit: float | None = None
    tilt_margin: float = 1.0
    current_feedforward: bool = True
    tilt_priority: str = "uniform"
    roll_stiffness: float = 0.0
    roll_damping: float = 0.0
    governor: tuple[float, float] | None = None
    level_frame: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.trajectory, Trajectory):
            raise TypeError(
                f"VehicleSpec.trajectory must have duration and sample(t), got {self.trajectory!r}"
            )
        for f in self.faults:
            if not isinstance(f, ThrusterFault):
                raise TypeError(f"VehicleSpec.faults must hold ThrusterFault, got {f!r}")
        _as_weights(self.weights)
        if self.governor is not None:
            e0, e1 = (float(v) for v in self.governor)
            if not (math.isfinite(e0) and math.isfinite(e1) and 0.0 <= e0 < e1):
                raise ValueError(
                    f"VehicleSpec.governor = {self.governor!r} must be (e0, e1) with 0 <= e0 < e1"
                )
        if self.K is not None:
            k = np.asarray(self.K, dtype=float)
            if k.shape != (6, N_THRUSTERS) or not np.all(np.isfinite(k)):
                raise ValueError(f"VehicleSpec.K must be a finite 6x6 matrix, got shape {k.shape}")


@njit(cache=True)
def _achieved(kmat, u, tau, ach, sat):  # pragma: no cover - compiled
    """ach = K u; sat[a] = the allocation misses the demand on axis a (X, Y, Z, N)."""
    for i in range(6):
        acc = 0.0
        for j in range(u.shape[0]):
            acc += kmat[i, j] * u[j]
        ach[i] = acc
    for a in range(4):
        i = a if a < 3 else 5
        sat[a] = abs(ach[i] - tau[i]) > 1e-3 + 1e-3 * abs(tau[i])


@njit(cache=True)
def _ref_to_ned(pos, vel, yaw, yaw_rate, out):  # pragma: no cover - compiled
    """Scenario-frame reference -> NED (same map as :mod:`aquachat.vehicle.frames`)."""
    out[0] = pos[1]
    out[1] = pos[0]
    out[2] = -pos[2]
    out[3] = vel[1]
    out[4] = vel[0]
    out[5] = -vel[2]
    out[6] = (math.pi / 2.0 - yaw + math.pi) % (2.0 * math.pi) - math.pi
    out[7] = -yaw_rate


@njit(cache=True)
def _record(buf, r, eta, nu, thr, health, ref, cmd, dem, ach):  # pragma: no cover - compiled
    """Write one sample of every vehicle into buf[vehicle, r, :] (layout: see simulate)."""
    for i in range(eta.shape[0]):
        for j in range(6):
            buf[i, r, j] = eta[i, j]
            buf[i, r, 6 + j] = nu[i, j]
            buf[i, r, 12 + j] = thr[i, j]
            buf[i, r, 20 + j] = cmd[i, j]
            buf[i, r, 26 + j] = dem[i, j]
            buf[i, r, 32 + j] = ach[i, j]
            buf[i, r, 38 + j] = health[i, j]
        buf[i, r, 18] = ref[i, 6]
        for j in range(3):
            buf[i, r, 44 + j] = ref[i, j]


class TrackingTask:
    """Reference + cascaded PID + thrust allocation for one vehicle (the 'task' layer).

    Parameters
    ----------
    spec : VehicleSpec
    params : BlueROV2Params
    thrusters : ThrusterParams
    dt : float
        Control period, s.
    """

    def __init__(
        self, spec: VehicleSpec, params: BlueROV2Params, thrusters: ThrusterParams, dt: float
    ) -> None:
        self.spec = spec
        self.params = spec.model if spec.model is not None else params
        params = self.params
        self.dt = float(dt)
        self.K = np.asarray(BLUEROV2_K if spec.K is None else spec.K, dtype=float)
        self.weights = np.asarray(DEFAULT_WEIGHTS if spec.weights is None else spec.weights, float)
        self._gains = (spec.gains or PIDGains()).packed(params)
        self._pv = params.packed
        self._thrusters = thrusters
        self.integrators = np.zeros(N_INTEGRATORS)
        self.saturated = np.zeros(4, dtype=np.bool_)
        self._faults = tuple(spec.faults)
        self._fault_times = sorted({f.at_s for f in self._faults})
        self.health = np.ones(N_THRUSTERS)
        lo, hi = thrusters.bounds(self.health)
        self.moment_limits = (
            None
            if spec.tilt_limit is None
            else restoring_moment_limits(
                params.z_g, params.weight, spec.tilt_limit, spec.tilt_margin
            )
        )
        self.allocator = ThrustAllocator(
            self.K, lo, hi, self.weights, moment_limits=self.moment_limits,
            moment_priority=spec.tilt_priority,
        )
        self._tilt_hard = spec.tilt_limit
        self._roll_gains = (float(spec.roll_stiffness), float(spec.roll_damping))
        self._governor = None if spec.governor is None else tuple(map(float, spec.governor))
        self.governor_rate = 1.0
        """The reference governor's clock rate of the last step (1: on time)."""
        self.governor_delay_s = 0.0
        """Total time the reference governor has held the references back, s."""
        self._level = bool(spec.level_frame)
        self._eta_l = np.zeros(6)
        self._nu_l = np.zeros(6)
        self._mlim = np.zeros(4)
        self._next_fault = 0
        self.ref = np.zeros(8)
        self.water_estimate = np.zeros(3)
        """The current (NED, m/s) the feed-forward assumes; a navigation filter's estimate."""
        self._trajectory: Trajectory = spec.trajectory
        self._t_offset = 0.0

    @property
    def trajectory(self) -> Trajectory:
        """The trajectory being tracked (see :meth:`set_trajectory`)."""
        return self._trajectory

    @property
    def trajectory_start(self) -> float:
        """Time (s) at which the current trajectory's own time 0 lies."""
        return self._t_offset

    def set_trajectory(self, trajectory: Trajectory, t0: float) -> None:
        """Track ``trajectory`` from now on, its own time 0 at task time ``t0`` (s).

        The PID integrators are kept (the reference is meant to be continuous at the switch).
        """
        if not isinstance(trajectory, Trajectory):
            raise TypeError(f"trajectory must have duration and sample(t), got {trajectory!r}")
        if not math.isfinite(t0):
            raise ValueError(f"t0 = {t0!r} must be finite")
        self._trajectory = trajectory
        self._t_offset = float(t0)

    def set_health_estimate(self, health: ArrayLike) -> None:
        """Allocate with these health factors (6,) from now on, e.g. a fault detector's estimate
        instead of the scheduled :class:`ThrusterFault` truth (which the plant applies)."""
        d = np.asarray(health, dtype=float)
        if d.shape != (N_THRUSTERS,) or not np.all(np.isfinite(d)):
            raise ValueError(f"health must be {N_THRUSTERS} finite numbers, got {health!r}")
        if np.any(d < 0.0) or np.any(d > 1.0):
            raise ValueError(f"health = {d.tolist()} is outside the limit [0, 1]")
        self.health = d.copy()
        lo, hi = self._thrusters.bounds(self.health)
        self.allocator = self.allocator.with_bounds(lo, hi)

    def update_health(self, t: float) -> bool:
        """Apply faults whose onset is <= t; returns True when the health changed."""
        changed = False
        while (
            self._next_fault < len(self._fault_times)
            and t >= self._fault_times[self._next_fault] - 1e-12
        ):
            self._next_fault += 1
            changed = True
        if changed:
            self.health = health_at(t + 1e-12, self._faults)
            lo, hi = self._thrusters.bounds(self.health)
            self.allocator = self.allocator.with_bounds(lo, hi)
        return changed

    def reference(self, t: float) -> NDArray[np.float64]:
        """NED reference (8,) [x, y, z, vx, vy, vz, psi, psi_dot] at time t."""
        pos, vel, yaw, yaw_rate = self._trajectory.sample(t - self._t_offset)
        _ref_to_ned(pos, vel, float(yaw), float(yaw_rate), self.ref)
        return self.ref

    def command_into(
        self,
        eta: NDArray[np.float64],
        nu: NDArray[np.float64],
        t: float,
        thrust_cmd: NDArray[np.float64],
        demand: NDArray[np.float64],
        achieved: NDArray[np.float64],
    ) -> None:
        """Like :meth:`command`, writing into the given (6,) rows."""
        ref = self.reference(t)
        if self._governor is not None:
            self._govern(eta, ref)
        eta_c, nu_c = (self._levelled(eta, nu) if self._level else (eta, nu))
        pid_kernel(
            eta_c,
            nu_c,
            ref,
            self.integrators,
            self._gains,
            self._pv,
            self.water_estimate,
            self.dt,
            self.saturated,
            demand,
        )
        if self._tilt_hard is None:
            u = self.allocator.solve(demand)
        else:
            limits = self._tilt_limits(eta)
            if self._roll_gains[0] > 0.0 or self._roll_gains[1] > 0.0:
                demand[3] = self._roll_righting(eta, nu, limits)
            u = self.allocator.solve_within(demand, limits)
        thrust_cmd[:] = u
        _achieved(self.K, u, demand, achieved, self.saturated)

    def _tilt_limits(self, eta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Moment limits (4,), N m, of this step: the base limit, narrowed on the side that
        leans the vehicle further as roll / pitch pass the soft tilt (see VehicleSpec)."""
        assert self.moment_limits is not None and self._tilt_hard is not None
        base = self.moment_limits[0]
        hard = self._tilt_hard
        soft = TILT_SOFT_FRACTION * hard
        for axis, angle in ((0, float(eta[3])), (1, float(eta[4]))):
            f = min(max((hard - abs(angle)) / (hard - soft), 0.0), 1.0)
            lean = 2 * axis + (1 if angle > 0.0 else 0)  # positive moment raises the angle
            self._mlim[2 * axis] = base
            self._mlim[2 * axis + 1] = base
            self._mlim[lean] = base * f
        return self._mlim

    def _govern(self, eta: NDArray[np.float64], ref: NDArray[np.float64]) -> None:
        """Reference governor step (see :attr:`VehicleSpec.governor`): scale this step's
        reference velocity and yaw rate (NED, in place) by the filtered rate and hold the
        trajectory's clock back by ``(1 - rate) dt``."""
        assert self._governor is not None
        if not (np.any(ref[3:6] != 0.0) or ref[7] != 0.0):
            self.governor_rate = 1.0  # a hold: nothing to wait for
            return
        e0, e1 = self._governor
        err = math.sqrt(float((ref[0] - eta[0]) ** 2 + (ref[1] - eta[1]) ** 2
                              + (ref[2] - eta[2]) ** 2))
        target = min(max((e1 - err) / (e1 - e0), GOVERNOR_MIN_RATE), 1.0)
        a = min(self.dt / GOVERNOR_TIME_CONSTANT_S, 1.0)
        rate = self.governor_rate + a * (target - self.governor_rate)
        self.governor_rate = rate
        ref[3:6] *= rate
        ref[7] *= rate
        hold = (1.0 - rate) * self.dt
        self._t_offset += hold
        self.governor_delay_s += hold

    def _levelled(
        self, eta: NDArray[np.float64], nu: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Pose and velocity in the yaw-only frame (see :attr:`VehicleSpec.level_frame`):
        roll and pitch 0, linear velocity ``Ry(theta) Rx(phi) v`` (m/s), yaw rate
        ``psi_dot`` (rad/s)."""
        phi, th = float(eta[3]), float(eta[4])
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
        u, v, w = float(nu[0]), float(nu[1]), float(nu[2])
        el, nl = self._eta_l, self._nu_l
        el[:] = eta
        el[3] = 0.0
        el[4] = 0.0
        v_r = cf * v - sf * w  # Rx(phi) [u, v, w]
        w_r = sf * v + cf * w
        nl[0] = ct * u + st * w_r  # Ry(theta)
        nl[1] = v_r
        nl[2] = -st * u + ct * w_r
        nl[3] = 0.0
        nl[4] = 0.0
        nl[5] = (sf * float(nu[4]) + cf * float(nu[5])) / ct
        return el, nl

    def _roll_righting(
        self, eta: NDArray[np.float64], nu: NDArray[np.float64], limits: NDArray[np.float64]
    ) -> float:
        """Roll moment demand, N m: ``-(roll_stiffness phi + roll_damping p)`` within this
        step's roll limits ``limits[0:2]`` (negative, positive magnitudes)."""
        k_phi, k_p = self._roll_gains
        m = -(k_phi * float(eta[3]) + k_p * float(nu[3]))
        return min(max(m, -float(limits[0])), float(limits[1]))

    def command(
        self, eta: NDArray[np.float64], nu: NDArray[np.float64], t: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Thrust command (6,), demanded force (6,) and achievable force ``K u`` (6,) at time t."""
        u, tau, ach = np.empty(6), np.empty(6), np.empty(6)
        self.command_into(eta, nu, t, u, tau, ach)
        return u, tau, ach


@dataclass(frozen=True)
class SimResult:
    """Recorded time series of one vehicle (scenario frame unless stated).

    Attributes
    ----------
    t : (N,) s
    position : (N, 3) m
    yaw, roll, pitch : (N,) rad
    body_velocity : (N, 6) body [u, v, w, p, q, r]
    reference_position : (N, 3) m
    reference_yaw : (N,) rad
    thrust_cmd : (N, 6) N (allocator output before saturation by the plant)
    thrust : (N, 6) N (actual, after the lag)
    tau_demand, tau_achieved : (N, 6) body generalised force demanded / ``K u``, N and N m
    health : (N, 6)
    estimated_position, estimated_yaw, estimated_body_velocity : (N, 3), (N,), (N, 6) or None
        What the controller believed (navigation filter), with sensors; ``None`` when it read
        the true state.
    estimated_water : (N, 3) or None
        The filter's current estimate, NED, m/s.
    """

    t: NDArray[np.float64]
    position: NDArray[np.float64]
    yaw: NDArray[np.float64]
    roll: NDArray[np.float64]
    pitch: NDArray[np.float64]
    body_velocity: NDArray[np.float64]
    reference_position: NDArray[np.float64]
    reference_yaw: NDArray[np.float64]
    thrust_cmd: NDArray[np.float64]
    thrust: NDArray[np.float64]
    tau_demand: NDArray[np.float64]
    tau_achieved: NDArray[np.float64]
    health: NDArray[np.float64]
    estimated_position: NDArray[np.float64] | None = None
    estimated_yaw: NDArray[np.float64] | None = None
    estimated_body_velocity: NDArray[np.float64] | None = None
    estimated_water: NDArray[np.float64] | None = None

    def navigation_errors(self) -> dict[str, float]:
        """RMS of estimate - truth: ``position`` (horizontal, m), ``depth`` (m), ``velocity``
        (body linear, m/s) and ``yaw`` (rad); empty without a navigation filter."""
        if self.estimated_position is None:
            return {}
        assert self.estimated_yaw is not None and self.estimated_body_velocity is not None
        dp = self.estimated_position - self.position
        dv = self.estimated_body_velocity[:, :3] - self.body_velocity[:, :3]
        dy = wrap_angle(self.estimated_yaw - self.yaw)
        return {
            "position": float(np.sqrt(np.mean(np.sum(dp[:, :2] ** 2, axis=1)))),
            "depth": float(np.sqrt(np.mean(dp[:, 2] ** 2))),
            "velocity": float(np.sqrt(np.mean(np.sum(dv**2, axis=1)))),
            "yaw": float(np.sqrt(np.mean(dy**2))),
        }

    @property
    def errors(self) -> NDArray[np.float64]:
        """Tracking errors (N, 4): reference - actual in x, y, z (m) and wrapped yaw (rad)."""
        e = np.empty((self.t.size, 4))
        e[:, :3] = self.reference_position - self.position
        e[:, 3] = wrap_angle(self.reference_yaw - self.yaw)
        return e

    def mean_abs_error(self) -> dict[str, float]:
        """Mean absolute error per axis {'x', 'y', 'z', 'yaw'} over the whole run."""
        m = np.mean(np.abs(self.errors), axis=0)
        return {a: float(v) for a, v in zip(AXES, m, strict=True)}

    @property
    def depth(self) -> NDArray[np.float64]:
        """Depth below the surface (N,), m (positive down)."""
        return -self.position[:, 2]

    @property
    def x(self) -> NDArray[np.float64]:
        """Scenario x (N,), m."""
        return self.position[:, 0]

    @property
    def y(self) -> NDArray[np.float64]:
        """Scenario y (N,), m."""
        return self.position[:, 1]

    @property
    def z(self) -> NDArray[np.float64]:
        """Scenario z (N,), m (up)."""
        return self.position[:, 2]

    @property
    def power(self) -> NDArray[np.float64]:
        """Electrical power per thruster (N, 6), W (T200 fit at 16 V)."""
        return thruster_power(self.thrust)

    @property
    def energy_wh(self) -> float:
        """Electrical energy of all thrusters over the run, Wh (trapezoidal)."""
        p = self.power.sum(axis=1)
        if self.t.size < 2:
            return 0.0
        return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(self.t)) / 3600.0)

    @property
    def duration(self) -> float:
        """Simulated time, s."""
        return float(self.t[-1] - self.t[0]) if self.t.size else 0.0


def simulate(
    vehicles: Sequence[VehicleSpec],
    duration: float | None = None,
    *,
    dt: float = 0.02,
    substeps: int = 2,
    params: BlueROV2Params | None = None,
    thrusters: ThrusterParams | None = None,
    current: CurrentModel | None = None,
    rng: np.random.Generator | None = None,
    record_every: int = 1,
    on_step: Callable[[float, Physics], None] | None = None,
    water: WaterCurrent | None = None,
) -> list[SimResult]:
    """Simulate vehicles tracking their trajectories; one batched plant step per control step.

    Parameters
    ----------
    vehicles : sequence of VehicleSpec
    duration : float or None
        Simulated time, s; ``None`` = the longest trajectory's duration.
    dt : float
        Control period, s (50 Hz default).
    substeps : int
        RK4 sub-steps per control period.
    params, thrusters : parameters (defaults: BlueROV2, T200 with 0.2 s lag)
    current : CurrentModel or None
        Disturbance force; gusts need ``rng``.
    rng : numpy.random.Generator or None
        Only source of randomness: gusts (from ``rng`` itself) and, for vehicles with sensors,
        one child generator each (``rng.spawn``) for their sensor noise.
    water : WaterCurrent or None
        Moving water (relative-velocity dynamics); gusts need ``rng``.
    record_every : int
        Record every k-th control step (the first and last step are always recorded).
    on_step : callable(t, physics) or None
        Optional progress/plotting callback after each step.

    Returns
    -------
    list of SimResult
        One per vehicle, in order.
    """
    if not vehicles:
        raise ValueError("vehicles must contain at least one VehicleSpec")
    if int(record_every) != record_every or record_every < 1:
        raise ValueError(f"record_every = {record_every!r} must be an integer >= 1")
    params = params or BlueROV2Params()
    thrusters = thrusters or ThrusterParams()
    if current is not None and current.gust_std > 0 and rng is None:
        raise ValueError("current.gust_std > 0 needs an explicit numpy.random.Generator rng")
    if water is not None and water.gust_std > 0 and rng is None:
        raise ValueError("water.gust_std > 0 needs an explicit numpy.random.Generator rng")
    if any(v.sensors is not None for v in vehicles) and rng is None:
        raise ValueError("vehicles with sensors need an explicit numpy.random.Generator rng")
    if duration is None:
        duration = max(v.trajectory.duration for v in vehicles)
    if not math.isfinite(duration) or duration < 0:
        raise ValueError(f"duration = {duration!r} must be finite and >= 0")
    n = len(vehicles)
    kmats = np.stack(
        [np.asarray(BLUEROV2_K if v.K is None else v.K, dtype=float) for v in vehicles]
    )
    phys = Physics(n, params, thrusters, kmats, dt=dt, substeps=substeps)
    tasks = [TrackingTask(v, params, thrusters, dt) for v in vehicles]
    for i, v in enumerate(vehicles):
        p0, _, y0, _ = v.trajectory.sample(0.0)
        pos = p0 if v.initial_position is None else np.asarray(v.initial_position, float)
        yaw = y0 if v.initial_yaw is None else float(v.initial_yaw)
        phys.set_pose(i, pos, yaw)
    lanes = _navigation_lanes(vehicles, tasks, phys, thrusters, rng)

    steps = int(round(duration / dt))
    rec_idx = sorted(set(range(0, steps + 1, record_every)) | {steps})
    n_rec = len(rec_idx)
    rec_mask = np.zeros(steps + 1, dtype=bool)
    rec_mask[rec_idx] = True
    t_rec = np.empty(n_rec)
    # per vehicle and sample: eta 0:6, nu 6:12, thrust 12:18, ref yaw 18, cmd 20:26,
    # demand 26:32, achieved 32:38, health 38:44, ref position 44:47 (NED)
    buf = np.zeros((n, n_rec, 47))
    cmd = phys.command_buffer
    dem = np.zeros((n, 6))
    ach = np.zeros((n, 6))
    refs = np.zeros((n, 8))
    tau_d = phys.disturbance_buffer
    gust = np.zeros((n, 2))
    use_current = current is not None and current.active
    use_water = water is not None and water.active
    water_gust = water.start_gusts(n, rng) if use_water and water is not None else None
    # estimates per recorded sample: NED eta 0:6, nu 6:12, water 12:15
    nav_buf = np.zeros((n, n_rec, 15)) if any(lane is not None for lane in lanes) else None
    r_i = 0
    for k in range(steps + 1):
        t = k * dt
        for i, task in enumerate(tasks):
            if task.update_health(t):
                phys.set_health(i, task.health)
            lane = lanes[i]
            if lane is None:
                task.command_into(phys.eta[i], phys.nu[i], t, cmd[i], dem[i], ach[i])
            else:
                est = lane.step(t, phys.eta[i], phys.nu[i], cmd[i])
                if vehicles[i].current_feedforward:
                    task.water_estimate[:] = est.water
                task.command_into(est.eta, est.nu, t, cmd[i], dem[i], ach[i])
                if nav_buf is not None and rec_mask[k]:
                    nav_buf[i, r_i, 0:6] = est.eta
                    nav_buf[i, r_i, 6:12] = est.nu
                    nav_buf[i, r_i, 12:15] = est.water
            refs[i] = task.ref
        if rec_mask[k]:
            t_rec[r_i] = t
            _record(buf, r_i, phys.eta, phys.nu, phys.thrust, phys.health, refs, cmd, dem, ach)
            r_i += 1
        if k == steps:
            break
        if use_current:
            assert current is not None
            current.disturbance_into(phys.eta, gust, dt, rng, tau_d)
        if use_water:
            assert water is not None and water_gust is not None
            water.velocity_into(phys.eta, water_gust, dt, rng, phys.water_buffer)
        phys.step(cmd, tau_d)
        if on_step is not None:
            on_step(phys.time, phys)

    results = []
    for i in range(n):
        b = buf[i]
        results.append(
            SimResult(
                t=t_rec.copy(),
                position=ned_to_scenario_position(b[:, 0:3]),
                yaw=ned_to_scenario_yaw(b[:, 5]),
                roll=b[:, 3].copy(),
                pitch=b[:, 4].copy(),
                body_velocity=b[:, 6:12].copy(),
                reference_position=ned_to_scenario_position(b[:, 44:47]),
                reference_yaw=ned_to_scenario_yaw(b[:, 18]),
                thrust_cmd=b[:, 20:26].copy(),
                thrust=b[:, 12:18].copy(),
                tau_demand=b[:, 26:32].copy(),
                tau_achieved=b[:, 32:38].copy(),
                health=b[:, 38:44].copy(),
                **_estimates(nav_buf, i, lanes[i] is not None),
            )
        )
    return results


def _navigation_lanes(
    vehicles: Sequence[VehicleSpec],
    tasks: Sequence[TrackingTask],
    phys: Physics,
    thrusters: ThrusterParams,
    rng: np.random.Generator | None,
) -> list[NavigationLane | None]:
    """One :class:`NavigationLane` per vehicle with sensors (its own child generator), starting
    from the true initial pose; ``None`` for vehicles that read the true state."""
    with_sensors = [i for i, v in enumerate(vehicles) if v.sensors is not None]
    if not with_sensors:
        return [None] * len(vehicles)
    assert rng is not None
    children = rng.spawn(len(with_sensors))
    lanes: list[NavigationLane | None] = [None] * len(vehicles)
    for child, i in zip(children, with_sensors, strict=True):
        v = vehicles[i]
        assert v.sensors is not None
        lanes[i] = NavigationLane(
            v.sensors,
            tasks[i].params,
            phys.eta[i].copy(),
            child,
            K=tasks[i].K,
            thruster_time_constant=thrusters.time_constant_s,
            config=v.navigation,
        )
    return lanes


def _estimates(
    nav_buf: NDArray[np.float64] | None, i: int, has_lane: bool
) -> dict[str, NDArray[np.float64] | None]:
    """The ``estimated_*`` fields of vehicle ``i``'s :class:`SimResult` (scenario frame)."""
    if nav_buf is None or not has_lane:
        return {}
    b = nav_buf[i]
    return {
        "estimated_position": ned_to_scenario_position(b[:, 0:3]),
        "estimated_yaw": ned_to_scenario_yaw(b[:, 5]),
        "estimated_body_velocity": b[:, 6:12].copy(),
        "estimated_water": b[:, 12:15].copy(),
    }


def _as_weights(w: ArrayLike | None) -> tuple[float, ...] | None:
    if w is None:
        return None
    a = np.asarray(w, dtype=float)
    if a.shape != (6,) or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError(f"VehicleSpec.weights must be 6 finite numbers >= 0, got {w!r}")
    return tuple(float(x) for x in a)
