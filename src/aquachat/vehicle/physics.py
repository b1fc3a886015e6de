"""Physics layer: state of a batch of BlueROV2s, thruster bank, integrator and divergence check.

Like dm_control's ``Physics``: it owns the state ``(eta, nu, T)`` of ``n`` vehicles (NED/body, see
:mod:`aquachat.vehicle.frames` for the one conversion to the scenario frame), the health factors of
their thrusters and one :meth:`Physics.step` that saturates the thrust commands, integrates
rigid body plus thruster lag with RK4 (:func:`aquachat.vehicle.dynamics.rk4_step`) and raises
:class:`SimulationDivergedError` on NaN/Inf or runaway states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aquachat.vehicle.frames import (
    ned_to_scenario_position,
    ned_to_scenario_yaw,
    scenario_to_ned_position,
    scenario_to_ned_yaw,
)
from aquachat.vehicle.kernels import STATUS_NONFINITE, rk4_batch
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.thruster_config import BLUEROV2_K, N_THRUSTERS
from aquachat.vehicle.thrusters import ThrusterParams, saturate

__all__ = ["Physics", "VehicleState", "SimulationDivergedError"]


class SimulationDivergedError(RuntimeError):
    """Raised when a vehicle's state becomes non-finite or exceeds the runaway limits."""


@dataclass(frozen=True)
class VehicleState:
    """Snapshot of one vehicle. ``eta``/``nu`` are NED/body; accessors give the scenario frame.

    Parameters
    ----------
    eta : ndarray (6,)
        NED pose [x_n, y_n, z_n (m, down), roll, pitch, yaw_ned (rad)].
    nu : ndarray (6,)
        Body velocity [u, v, w (m/s), p, q, r (rad/s)].
    thrust : ndarray (6,)
        Actual thrust per thruster, N.
    """

    eta: NDArray[np.float64]
    nu: NDArray[np.float64]
    thrust: NDArray[np.float64]

    @property
    def position(self) -> NDArray[np.float64]:
        """Scenario-frame position (x east, y north, z up), m."""
        return ned_to_scenario_position(self.eta[:3])

    @property
    def depth(self) -> float:
        """Depth below the surface, m (positive down)."""
        return float(self.eta[2])

    @property
    def yaw(self) -> float:
        """Scenario-frame yaw (CCW from east), rad."""
        return float(ned_to_scenario_yaw(self.eta[5]))

    @property
    def roll(self) -> float:
        """Roll angle, rad."""
        return float(self.eta[3])

    @property
    def pitch(self) -> float:
        """Pitch angle, rad."""
        return float(self.eta[4])

    @property
    def body_velocity(self) -> NDArray[np.float64]:
        """[u, v, w], m/s."""
        return self.nu[:3].copy()

    @property
    def speed(self) -> float:
        """|[u, v, w]|, m/s."""
        return float(np.linalg.norm(self.nu[:3]))


class Physics:
    """State and integrator for ``n`` vehicles sharing parameters.

    Parameters
    ----------
    n : int
        Number of vehicles.
    params : BlueROV2Params
    thrusters : ThrusterParams
    K : array_like, shape (6, 6) or (n, 6, 6)
        Thruster configuration matrix (default the paper's BlueROV2 K).
    dt : float
        Step of :meth:`step` (the control period), s.
    substeps : int
        RK4 sub-steps per ``dt`` (default 2, i.e. RK4 at 100 Hz for 50 Hz control).
    max_speed, max_rate : float
        Runaway limits, m/s and rad/s.
    """

    def __init__(
        self,
        n: int = 1,
        params: BlueROV2Params | None = None,
        thrusters: ThrusterParams | None = None,
        K: ArrayLike = BLUEROV2_K,
        dt: float = 0.02,
        substeps: int = 2,
        max_speed: float = 10.0,
        max_rate: float = 20.0,
    ) -> None:
        if int(n) != n or n < 1:
            raise ValueError(f"n = {n!r} must be an integer >= 1")
        if not math.isfinite(dt) or dt <= 0:
            raise ValueError(f"dt = {dt!r} must be finite and > 0")
        if int(substeps) != substeps or substeps < 1:
            raise ValueError(f"substeps = {substeps!r} must be an integer >= 1")
        self.params = params or BlueROV2Params()
        self.thrusters = thrusters or ThrusterParams()
        k = np.asarray(K, dtype=float)
        if k.shape == (6, N_THRUSTERS):
            k = np.broadcast_to(k, (n, 6, N_THRUSTERS))
        if k.shape != (n, 6, N_THRUSTERS) or not np.all(np.isfinite(k)):
            raise ValueError(f"K must be finite with shape (6, 6) or ({n}, 6, 6), got {k.shape}")
        self.K = np.ascontiguousarray(k)
        coeff = self.thrusters.thrust_coefficients
        # what the plant's thrusters deliver: K diag(c) (c = 1: the nominal T200 thrust)
        self._kplant = (
            self.K if np.all(coeff == 1.0) else np.ascontiguousarray(self.K * coeff[None, None, :])
        )
        self.n = int(n)
        self.dt = float(dt)
        self.substeps = int(substeps)
        self.max_speed = float(max_speed)
        self.max_rate = float(max_rate)
        self.time = 0.0
        self.eta = np.zeros((n, 6))
        self.nu = np.zeros((n, 6))
        self.thrust = np.zeros((n, N_THRUSTERS))
        self.health = np.ones((n, N_THRUSTERS))
        self._lo = np.empty((n, N_THRUSTERS))
        self._hi = np.empty((n, N_THRUSTERS))
        for i in range(n):
            self._lo[i], self._hi[i] = self.thrusters.bounds(self.health[i])
        self._tconst = self.thrusters.time_constants
        self._cmd = np.zeros((n, N_THRUSTERS))
        self._tau_d = np.zeros((n, 6))
        self._water = np.zeros((n, 3))
        self._status = np.zeros(n, dtype=np.int64)
        self._pv = self.params.packed

    # ------------------------------------------------------------------ state access
    def set_pose(self, i: int, position: ArrayLike, yaw: float) -> None:
        """Place vehicle ``i`` at rest at a scenario-frame position (m) and yaw (rad)."""
        p = np.asarray(position, dtype=float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(f"position must be 3 finite numbers, got {position!r}")
        self.eta[i, :3] = scenario_to_ned_position(p)
        self.eta[i, 3:5] = 0.0
        self.eta[i, 5] = scenario_to_ned_yaw(yaw)
        self.nu[i] = 0.0
        self.thrust[i] = 0.0

    def state(self, i: int = 0) -> VehicleState:
        """Copy of vehicle ``i``'s state."""
        return VehicleState(self.eta[i].copy(), self.nu[i].copy(), self.thrust[i].copy())

    def bounds(self, i: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Current health-scaled thrust bounds (lo, hi) of vehicle ``i``, N."""
        return self._lo[i].copy(), self._hi[i].copy()

    def set_health(self, i: int, health: ArrayLike) -> None:
        """Set vehicle ``i``'s health factors; thrust beyond the new bounds stops at once."""
        d = np.asarray(health, dtype=float)
        lo, hi = self.thrusters.bounds(d)
        self.health[i] = d
        self._lo[i], self._hi[i] = lo, hi
        self.thrust[i] = saturate(self.thrust[i], lo, hi)

    # ------------------------------------------------------------------ stepping
    def step(
        self,
        thrust_cmd: ArrayLike,
        tau_d: ArrayLike | None = None,
        water_velocity: ArrayLike | None = None,
    ) -> NDArray[np.float64]:
        """Advance all vehicles by ``dt``.

        Parameters
        ----------
        thrust_cmd : array_like, shape (n, 6)
            Desired thrust per thruster, N (saturated here to the health-scaled bounds).
        tau_d : array_like, shape (n, 6), optional
            Disturbance generalised force in the body frame, N / N m.
        water_velocity : array_like, shape (n, 3), optional
            Current (water velocity) in NED at each vehicle, m/s, held over the step; ``None``
            keeps :attr:`water_buffer` as it is (zeros unless written: still water).

        Returns
        -------
        ndarray, shape (n, 6)
            The saturated thrust commands actually applied.

        Raises
        ------
        SimulationDivergedError
            On non-finite or runaway states (names the vehicle, the value and the limit).
        """
        cmd = self._cmd
        if thrust_cmd is not cmd:
            cmd[:] = np.asarray(thrust_cmd, dtype=float).reshape(self.n, N_THRUSTERS)
        if tau_d is None:
            self._tau_d[:] = 0.0
        elif tau_d is not self._tau_d:
            self._tau_d[:] = np.asarray(tau_d, dtype=float).reshape(self.n, 6)
        if water_velocity is not None and water_velocity is not self._water:
            self._water[:] = np.asarray(water_velocity, dtype=float).reshape(self.n, 3)
        status = self._status
        bad = rk4_batch(
            self.eta,
            self.nu,
            self.thrust,
            cmd,
            self._tau_d,
            self._water,
            self._kplant,
            self._tconst,
            self._pv,
            self.dt,
            self.substeps,
            self.max_speed,
            self.max_rate,
            status,
            self._lo,
            self._hi,
        )
        self.time += self.dt
        if bad:
            i = int(np.flatnonzero(status)[0])
            self._raise(i, int(status[i]))
        return cmd

    @property
    def command_buffer(self) -> NDArray[np.float64]:
        """The (n, 6) thrust-command buffer; writing into it and passing it to :meth:`step`
        avoids a copy. After :meth:`step` it holds the saturated commands."""
        return self._cmd

    @property
    def disturbance_buffer(self) -> NDArray[np.float64]:
        """The (n, 6) body-frame disturbance buffer (see :attr:`command_buffer`)."""
        return self._tau_d

    @property
    def water_buffer(self) -> NDArray[np.float64]:
        """The (n, 3) NED water-velocity buffer, m/s (see :attr:`command_buffer`); it keeps its
        value between steps (zeros: still water)."""
        return self._water

    def _raise(self, i: int, code: int) -> None:
        t = self.time
        if code == STATUS_NONFINITE:
            raise SimulationDivergedError(
                f"vehicle {i}: non-finite state at t = {t:.3f} s (eta = {self.eta[i].tolist()}, "
                f"nu = {self.nu[i].tolist()})"
            )
        spd = float(np.linalg.norm(self.nu[i, :3]))
        rate = float(np.linalg.norm(self.nu[i, 3:]))
        pitch = float(self.eta[i, 4])
        if spd > self.max_speed:
            msg = f"speed {spd:.3g} m/s exceeds the limit {self.max_speed} m/s"
        elif rate > self.max_rate:
            msg = f"angular rate {rate:.3g} rad/s exceeds the limit {self.max_rate} rad/s"
        else:
            msg = f"|pitch| {abs(pitch):.3g} rad exceeds the limit 1.4 rad"
        raise SimulationDivergedError(f"vehicle {i}: runaway state at t = {t:.3f} s: {msg}")

    @property
    def positions(self) -> NDArray[np.float64]:
        """Scenario-frame positions (n, 3), m."""
        return ned_to_scenario_position(self.eta[:, :3])

    @property
    def yaws(self) -> NDArray[np.float64]:
        """Scenario-frame yaws (n,), rad."""
        return ned_to_scenario_yaw(self.eta[:, 5])
