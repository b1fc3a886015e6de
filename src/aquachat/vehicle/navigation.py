"""Navigation filter: an extended Kalman filter on the 6-DOF model, fusing the vehicle's sensors.

The controller of a real ROV never sees the true state; it sees this estimate. The true state is
the plant's and the metrics'.

State (14): NED pose ``eta`` (6; m, rad), body velocity over ground ``nu`` (6; m/s, rad/s) and the
horizontal water velocity (2; NED north, east, m/s; kept at zero with zero covariance when the
filter does not estimate the current).

* Prediction: the controller's model (:class:`~aquachat.vehicle.params.BlueROV2Params`, which
  differs from the plant's) driven by the commanded thrust through a first-order lag, through the
  one dynamics function :func:`~aquachat.vehicle.kernels.dyn_row_water` (with the estimated
  current), integrated with ``nsub`` explicit-Euler sub-steps per control step; the transition
  Jacobian ``F`` by central differences of the same function. Process noise (continuous white
  accelerations, documented per field of :class:`NavigationConfig`) covers the model error.
* Updates: every sensor of :mod:`aquachat.vehicle.sensors` measures state entries directly
  (position fix: north, east; DVL: u, v, w; depth: down; IMU + compass: roll, pitch, yaw, p, q,
  r), so ``H`` selects entries; yaw innovations are wrapped; Joseph-form covariance update;
  innovations beyond ``gate_sigma`` standard deviations are rejected (acoustic outliers).
* Latency: a reading valid at ``t - L`` is compared with the estimate stored at that time (a ring
  buffer of past states) and the correction is applied to the present state (the "delayed
  measurement by innovation" approximation; exact for a constant transition over ``L``).

:class:`NavigationLane` is the per-vehicle entry point for a simulation loop: it owns a
:class:`~aquachat.vehicle.sensors.SensorBank` (true state -> readings) and a
:class:`NavigationFilter` (readings -> estimate): ``lane.step(t, eta_true, nu_true, thrust_cmd)``
returns the :class:`NavState` the controller gets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from aquachat.vehicle.kernels import dyn_row_water
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.sensors import Measurement, SensorBank, SensorSuite
from aquachat.vehicle.thruster_config import BLUEROV2_K, N_THRUSTERS

__all__ = [
    "N_STATE",
    "NavState",
    "NavigationConfig",
    "NavigationFilter",
    "NavigationLane",
    "nav_predict_kernel",
    "nav_update_kernel",
]

N_STATE: int = 14
"""Length of the filter state: eta (6), nu (6), water north/east (2)."""

#: state indices each measurement kind observes, in the order of its value vector
_OBSERVED: dict[str, NDArray[np.int64]] = {
    "position": np.array([0, 1]),
    "dvl": np.array([6, 7, 8]),
    "depth": np.array([2]),
    "attitude": np.array([3, 4, 5, 9, 10, 11]),
}


@njit(cache=True)
def _state_rate(x, tau, pv, acc, use_acc, out, ed, nd, vc):  # pragma: no cover - compiled
    """``out = f(x)``: [J(eta) nu, nu_dot (dyn_row_water with the state's current), 0, 0];
    with ``use_acc`` the linear part of ``nu_dot`` is the accelerometer's ``acc`` (m/s^2)."""
    vc[0] = x[12]
    vc[1] = x[13]
    vc[2] = 0.0
    dyn_row_water(x[0:6], x[6:12], tau, pv, vc, ed, nd)
    for i in range(6):
        out[i] = ed[i]
        out[6 + i] = nd[i]
    if use_acc:
        out[6] = acc[0]
        out[7] = acc[1]
        out[8] = acc[2]
    out[12] = 0.0
    out[13] = 0.0


@njit(cache=True)
def nav_predict_kernel(x, P, tau, pv, acc, use_acc, qdiag, dt, nsub):
    # pragma: no cover - compiled
    """EKF time update over ``dt`` (s), in place.

    Parameters
    ----------
    x : ndarray (14,)
        State (see :mod:`aquachat.vehicle.navigation`); yaw wrapped to [-pi, pi).
    P : ndarray (14, 14)
        Covariance, SI units squared.
    tau : ndarray (6,)
        Generalised force the model assumes (thrust through ``K``), N / N m.
    pv : ndarray (128,)
        The filter's model, :attr:`BlueROV2Params.packed`.
    acc : ndarray (3,)
        Measured body acceleration, m/s^2 (used when ``use_acc``: inertial prediction of the
        linear velocity instead of the model's).
    use_acc : bool
    qdiag : ndarray (14,)
        Continuous process-noise spectral densities (units^2 / s).
    dt : float
        Step, s.
    nsub : int
        Euler sub-steps (the roll-rate pole of the model is near -80 1/s).
    """
    n = x.shape[0]
    ed = np.empty(6)
    nd = np.empty(6)
    vc = np.empty(3)
    f0 = np.empty(n)
    fp = np.empty(n)
    fm = np.empty(n)
    xp = x.copy()
    # Jacobian A = df/dx by central differences at the start of the step
    A = np.zeros((n, n))
    for j in range(n):
        hj = 1e-6 * max(1.0, abs(x[j]))
        xp[j] = x[j] + hj
        _state_rate(xp, tau, pv, acc, use_acc, fp, ed, nd, vc)
        xp[j] = x[j] - hj
        _state_rate(xp, tau, pv, acc, use_acc, fm, ed, nd, vc)
        xp[j] = x[j]
        for i in range(n):
            A[i, j] = (fp[i] - fm[i]) / (2.0 * hj)
    h = dt / nsub
    F1 = np.eye(n) + h * A
    for _s in range(nsub):
        _state_rate(x, tau, pv, acc, use_acc, f0, ed, nd, vc)
        for i in range(n):
            x[i] += h * f0[i]
        P[:, :] = F1 @ P @ F1.T
        for i in range(n):
            P[i, i] += qdiag[i] * h
    x[5] = (x[5] + math.pi) % (2.0 * math.pi) - math.pi
    for i in range(n):  # keep P symmetric against rounding
        for j in range(i + 1, n):
            s = 0.5 * (P[i, j] + P[j, i])
            P[i, j] = s
            P[j, i] = s


@njit(cache=True)
def nav_update_kernel(x, P, idx, y, r, gate):  # pragma: no cover - compiled
    """EKF measurement update for readings of state entries ``idx``, in place.

    Parameters
    ----------
    x, P : ndarray (14,), (14, 14)
        State and covariance.
    idx : ndarray of int64 (m,)
        State entries measured.
    y : ndarray (m,)
        Innovation (reading - predicted reading), yaw already wrapped.
    r : ndarray (m,)
        Reading variances.
    gate : float
        Reject when any ``|y_i| > gate sqrt(S_ii)``.

    Returns
    -------
    bool
        True when fused, False when gated out.
    """
    n = x.shape[0]
    m = idx.shape[0]
    S = np.empty((m, m))
    for a in range(m):
        for b in range(m):
            S[a, b] = P[idx[a], idx[b]]
        S[a, a] += r[a]
    for a in range(m):
        if abs(y[a]) > gate * math.sqrt(S[a, a]):
            return False
    PH = np.empty((n, m))
    for i in range(n):
        for a in range(m):
            PH[i, a] = P[i, idx[a]]
    G = np.linalg.solve(S, PH.T).T  # (n, m) Kalman gain
    for i in range(n):
        acc = 0.0
        for a in range(m):
            acc += G[i, a] * y[a]
        x[i] += acc
    x[5] = (x[5] + math.pi) % (2.0 * math.pi) - math.pi
    # Joseph form: (I - G H) P (I - G H)^T + G R G^T
    IKH = np.eye(n)
    for i in range(n):
        for a in range(m):
            IKH[i, idx[a]] -= G[i, a]
    Pn = IKH @ P @ IKH.T
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for a in range(m):
                acc += G[i, a] * r[a] * G[j, a]
            Pn[i, j] += acc
    for i in range(n):
        for j in range(i, n):
            v = 0.5 * (Pn[i, j] + Pn[j, i])
            P[i, j] = v
            P[j, i] = v
    return True


@dataclass(frozen=True)
class NavigationConfig:
    """Tuning of :class:`NavigationFilter`.

    Parameters
    ----------
    q_position : float
        Pose process noise, m^2/s (kinematics are exact; a floor).
    q_attitude : float
        Attitude process noise, rad^2/s.
    q_linear_accel : float
        Linear acceleration noise, (m/s^2)^2 s: what the model's +-30 % error and unmodelled
        gusts leave (0.2 m/s^2 correlated over ~1 s).
    q_angular_accel : float
        Angular acceleration noise, (rad/s^2)^2 s.
    q_current : float
        Random walk of the water velocity, (m/s)^2 / s (a 0.05 m/s gust over 10 s).
    q_accelerometer : float
        Linear acceleration noise when the accelerometer drives the prediction, (m/s^2)^2 s
        (its noise and bias).
    estimate_current : bool
        Estimate the horizontal current (otherwise it is held at 0).
    initial_std : 14 floats or None
        Initial 1-sigma per state (default 0.1 m, 0.02 rad, 0.05 m/s, 0.02 rad/s, 0.2 m/s).
    gate_sigma : float
        Innovation gate, standard deviations (per entry).
    nsub : int
        Euler sub-steps per prediction.
    history_s : float
        Length of the state history for late readings, s.
    """

    q_position: float = 1e-6
    q_attitude: float = 1e-6
    q_linear_accel: float = 0.04
    q_angular_accel: float = 0.2
    q_current: float = 2.5e-4
    q_accelerometer: float = 4e-4
    estimate_current: bool = True
    initial_std: tuple[float, ...] | None = None
    gate_sigma: float = 6.0
    nsub: int = 4
    history_s: float = 2.0

    def __post_init__(self) -> None:
        for name in ("q_position", "q_attitude", "q_linear_accel", "q_angular_accel",
                     "q_current", "q_accelerometer", "gate_sigma", "history_s"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0.0:
                raise ValueError(f"NavigationConfig.{name} = {v!r} must be finite and >= 0")
        if int(self.nsub) != self.nsub or self.nsub < 1:
            raise ValueError(f"NavigationConfig.nsub = {self.nsub!r} must be an integer >= 1")
        if self.initial_std is not None and len(self.initial_std) != N_STATE:
            raise ValueError(f"NavigationConfig.initial_std needs {N_STATE} entries")

    def q_diag(self) -> NDArray[np.float64]:
        """Process-noise spectral densities (14,)."""
        q = np.empty(N_STATE)
        q[0:3] = self.q_position
        q[3:6] = self.q_attitude
        q[6:9] = self.q_linear_accel
        q[9:12] = self.q_angular_accel
        q[12:14] = self.q_current if self.estimate_current else 0.0
        return q

    def p0_diag(self) -> NDArray[np.float64]:
        """Initial variances (14,)."""
        if self.initial_std is not None:
            s = np.asarray(self.initial_std, dtype=float)
        else:
            s = np.array([0.1] * 3 + [0.02] * 3 + [0.05] * 3 + [0.02] * 3 + [0.2] * 2)
        if not self.estimate_current:
            s = s.copy()
            s[12:14] = 0.0
        return s * s


@dataclass(frozen=True)
class NavState:
    """The estimate the controller gets.

    Attributes
    ----------
    t : float
        Time, s.
    eta : ndarray (6,)
        NED pose, m / rad.
    nu : ndarray (6,)
        Body velocity over ground, m/s / rad/s.
    water : ndarray (3,)
        Estimated current, NED, m/s (vertical 0).
    std : ndarray (14,)
        1-sigma of every state entry.
    """

    t: float
    eta: NDArray[np.float64]
    nu: NDArray[np.float64]
    water: NDArray[np.float64]
    std: NDArray[np.float64]


class NavigationFilter:
    """EKF of one vehicle (module docstring).

    Parameters
    ----------
    model : BlueROV2Params
        The filter's (controller's) model of the vehicle.
    eta0, nu0 : array_like (6,)
        Initial estimate (NED pose, body velocity).
    K : array_like (6, 6)
        Thruster configuration matrix (wrench per N of thrust).
    thruster_time_constant : float
        Lag the model assumes between command and thrust, s.
    config : NavigationConfig
    t0 : float
        Time of the initial estimate, s.
    """

    def __init__(
        self,
        model: BlueROV2Params,
        eta0: ArrayLike,
        nu0: ArrayLike | None = None,
        *,
        K: ArrayLike = BLUEROV2_K,
        thruster_time_constant: float = 0.2,
        config: NavigationConfig | None = None,
        t0: float = 0.0,
    ) -> None:
        self.config = config or NavigationConfig()
        self._pv = model.packed
        self.K = np.asarray(K, dtype=float)
        if self.K.shape != (6, N_THRUSTERS):
            raise ValueError(f"K must be 6x{N_THRUSTERS}, got {self.K.shape}")
        if not math.isfinite(thruster_time_constant) or thruster_time_constant <= 0.0:
            raise ValueError(f"thruster_time_constant = {thruster_time_constant!r} must be > 0")
        self._lag = float(thruster_time_constant)
        self.x = np.zeros(N_STATE)
        self.x[0:6] = np.asarray(eta0, dtype=float)
        if nu0 is not None:
            self.x[6:12] = np.asarray(nu0, dtype=float)
        self.P = np.diag(self.config.p0_diag())
        self._q = self.config.q_diag()
        self._q_acc = self._q.copy()
        self._q_acc[6:9] = self.config.q_accelerometer
        self._acc = np.zeros(3)
        self._acc_t: float | None = None
        self.t = float(t0)
        self._thrust = np.zeros(N_THRUSTERS)
        self._tau = np.zeros(6)
        n_hist = max(2, int(math.ceil(self.config.history_s / 0.01)))
        self._hist_t = np.full(n_hist, -np.inf)
        self._hist_x = np.zeros((n_hist, N_STATE))
        self._hist_i = 0
        self._push()
        self.rejected = 0
        """Readings rejected by the innovation gate."""

    def _push(self) -> None:
        self._hist_i = (self._hist_i + 1) % self._hist_t.size
        self._hist_t[self._hist_i] = self.t
        self._hist_x[self._hist_i] = self.x

    def _state_at(self, t: float) -> NDArray[np.float64]:
        """The stored estimate at or just before ``t`` (the oldest stored if ``t`` is older)."""
        n = self._hist_t.size
        i = self._hist_i
        for _ in range(n - 1):
            if self._hist_t[i] <= t + 1e-9:
                return self._hist_x[i]
            j = (i - 1) % n
            if self._hist_t[j] == -np.inf:
                break
            i = j
        return self._hist_x[i]

    def predict(self, dt: float, thrust_cmd: ArrayLike) -> None:
        """Advance the estimate by ``dt`` (s) under the thrust command (6,), N, held over it."""
        a = 1.0 - math.exp(-dt / self._lag)
        self._thrust += a * (np.asarray(thrust_cmd, dtype=float) - self._thrust)
        np.dot(self.K, self._thrust, out=self._tau)
        use_acc = self._acc_t is not None and self.t + dt - self._acc_t < 0.1
        q = self._q_acc if use_acc else self._q
        nav_predict_kernel(self.x, self.P, self._tau, self._pv, self._acc, use_acc, q,
                           float(dt), int(self.config.nsub))
        self.t += dt
        self._push()

    def update(self, m: Measurement) -> bool:
        """Fuse one reading; False when the gate rejected it."""
        if m.kind == "accel":  # an input of the next prediction, not an update
            self._acc[:] = m.value
            self._acc_t = m.t_arrival
            return True
        idx = _OBSERVED.get(m.kind)
        if idx is None:
            raise ValueError(f"unknown measurement kind {m.kind!r}")
        past = self._state_at(m.t_valid)
        y = np.asarray(m.value, dtype=float) - past[idx]
        if m.kind == "attitude":
            y[2] = (y[2] + math.pi) % (2.0 * math.pi) - math.pi  # yaw
        r = np.asarray(m.std, dtype=float) ** 2
        if nav_update_kernel(self.x, self.P, idx, y, r, float(self.config.gate_sigma)):
            return True
        self.rejected += 1
        return False

    def state(self) -> NavState:
        """The present estimate."""
        water = np.array([self.x[12], self.x[13], 0.0])
        return NavState(self.t, self.x[0:6].copy(), self.x[6:12].copy(), water,
                        np.sqrt(np.maximum(np.diag(self.P), 0.0)))

    def step(
        self, t: float, measurements: list[Measurement], thrust_cmd: ArrayLike
    ) -> NavState:
        """Predict to ``t`` (s) under the last thrust command, then fuse ``measurements``
        (accelerometer readings first: they drive the prediction over the step they cover)."""
        for m in measurements:
            if m.kind == "accel":
                self.update(m)
        dt = t - self.t
        if dt > 1e-12:
            self.predict(dt, thrust_cmd)
        for m in measurements:
            if m.kind != "accel":
                self.update(m)
        return self.state()


class NavigationLane:
    """Sensors + filter of one vehicle: the controller's view of it (module docstring).

    Parameters
    ----------
    suite : SensorSuite
    model : BlueROV2Params
        The controller's model (not the plant's).
    eta0 : array_like (6,)
        Initial NED pose the filter starts from (e.g. the launch position), m / rad.
    rng : numpy.random.Generator
        Sensor noise (the lane's only randomness).
    K, thruster_time_constant, config, t0
        As :class:`NavigationFilter`.

    Notes
    -----
    Wiring into a loop, per control step and vehicle: ``est = lane.step(t, eta_true, nu_true,
    last_thrust_cmd)``; give the controller ``est.eta``, ``est.nu`` (and ``est.water`` to
    :attr:`TrackingTask.water_estimate`); keep the true state for the plant and the metrics.
    """

    def __init__(
        self,
        suite: SensorSuite,
        model: BlueROV2Params,
        eta0: ArrayLike,
        rng: np.random.Generator,
        *,
        K: ArrayLike = BLUEROV2_K,
        thruster_time_constant: float = 0.2,
        config: NavigationConfig | None = None,
        t0: float = 0.0,
    ) -> None:
        self.sensors = SensorBank(suite, rng, t0)
        self.filter = NavigationFilter(model, eta0, K=K,
                                       thruster_time_constant=thruster_time_constant,
                                       config=config, t0=t0)
        self._last_cmd = np.zeros(N_THRUSTERS)

    def step(
        self,
        t: float,
        eta_true: NDArray[np.float64],
        nu_true: NDArray[np.float64],
        thrust_cmd: ArrayLike | None = None,
    ) -> NavState:
        """Sample the sensors at ``t`` (s) from the true state and return the estimate.

        ``thrust_cmd`` (6,), N, is the command applied since the previous call (default the one
        given last time).
        """
        if thrust_cmd is not None:
            self._last_cmd[:] = np.asarray(thrust_cmd, dtype=float)
        readings = self.sensors.sample(t, eta_true, nu_true)
        return self.filter.step(t, readings, self._last_cmd)
