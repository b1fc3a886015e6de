"""Cascaded PID for surge, sway, heave and yaw (position loop -> velocity loop -> generalised
force).

Outer loop (NED world frame, per axis x, y, z and yaw)::

    v_d = v_ref + Kp_pos e + Ki_pos int(e)           e = p_ref - p, e_psi wrapped to [-pi, pi)

Inner loop (body frame): ``v_d`` is rotated into the body (``R^T``), the yaw-rate demand is
mapped to
the body rate ``r_d``, and::

    tau = tau_ff + M_ii (Kp_vel e_v + Ki_vel int(e_v))     e_v = nu_d - nu

with the model feed-forward ``tau_ff = C(nu_d) nu_d + D(nu_d) nu_d + g(eta)`` obtained from the one
dynamics function (``-M nu_dot`` at zero thrust), restricted to X, Y, Z, N. The derivative action of
the position loop is the velocity loop itself (a cascaded P(I)-PI = PID). Roll and pitch are not
actuated here (demand 0): they are left to the hydrostatic restoring moment of ``z_g`` and to the
allocator's roll/pitch rows when its weights ask for them.

Anti-windup: integrators are clamped to documented limits and frozen on an axis while the previous
allocation could not deliver that axis' demand (conditional integration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from aquachat.vehicle.kernels import NO_WATER, pid_kernel
from aquachat.vehicle.params import BlueROV2Params

__all__ = ["PIDGains", "CascadedPID", "pid_step", "N_INTEGRATORS"]

N_INTEGRATORS = 8
"""Integrator state length: 4 position-loop (x, y, z, yaw) + 4 velocity-loop (u, v, w, r)."""

_Vec4 = tuple[float, float, float, float]


@dataclass(frozen=True)
class PIDGains:
    """Gains of the cascaded PID, per axis (x/surge, y/sway, z/heave, yaw).

    Parameters
    ----------
    pos_kp : 4 floats, 1/s
        Position-loop proportional gains (velocity demand per metre / per rad of error).
    pos_ki : 4 floats, 1/s^2
    pos_int_limit : 4 floats, m s (rad s for yaw)
        Clamp of the position-loop integrators.
    vel_kp : 4 floats, 1/s
        Velocity-loop proportional gains; multiplied by the DOF's effective mass M_ii (kg or kg m^2)
        to give N per (m/s) or N m per (rad/s).
    vel_ki : 4 floats, 1/s^2
    vel_int_limit : 4 floats, m (rad for yaw)
        Clamp of the velocity-loop integrators.
    max_speed : float, m/s
        Horizontal speed demand limit.
    max_heave_speed : float, m/s
    max_yaw_rate : float, rad/s
    feedforward : bool
        Add the model feed-forward ``C nu_d + D nu_d + g``.
    """

    pos_kp: _Vec4 = (0.8, 0.8, 0.8, 1.2)
    pos_ki: _Vec4 = (0.0, 0.0, 0.0, 0.0)
    pos_int_limit: _Vec4 = (2.0, 2.0, 2.0, 2.0)
    vel_kp: _Vec4 = (3.0, 3.0, 3.0, 4.0)
    vel_ki: _Vec4 = (1.0, 1.0, 1.0, 1.0)
    vel_int_limit: _Vec4 = (1.0, 1.0, 1.0, 1.0)
    max_speed: float = 1.0
    max_heave_speed: float = 0.5
    max_yaw_rate: float = 0.8
    feedforward: bool = True

    def __post_init__(self) -> None:
        for name in ("pos_kp", "pos_ki", "pos_int_limit", "vel_kp", "vel_ki", "vel_int_limit"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (4,) or not np.all(np.isfinite(v)) or np.any(v < 0):
                raise ValueError(
                    f"PIDGains.{name} must be 4 finite numbers >= 0, got {getattr(self, name)!r}"
                )
        for name in ("max_speed", "max_heave_speed", "max_yaw_rate"):
            v = getattr(self, name)
            if not math.isfinite(v) or v <= 0:
                raise ValueError(f"PIDGains.{name} = {v!r} must be finite and > 0")

    def packed(self, params: BlueROV2Params) -> NDArray[np.float64]:
        """Flat vector for the compiled kernel (gains plus effective masses of u, v, w, r)."""
        meff = params.effective_mass[[0, 1, 2, 5]]
        return np.concatenate(
            [
                self.pos_kp,
                self.pos_ki,
                self.pos_int_limit,
                self.vel_kp,
                self.vel_ki,
                self.vel_int_limit,
                meff,
                [
                    self.max_speed,
                    self.max_heave_speed,
                    self.max_yaw_rate,
                    1.0 if self.feedforward else 0.0,
                ],
            ]
        ).astype(np.float64)


def pid_step(
    eta: NDArray[np.float64],
    nu: NDArray[np.float64],
    ref_ned: NDArray[np.float64],
    integrators: NDArray[np.float64],
    gains_packed: NDArray[np.float64],
    params: BlueROV2Params,
    dt: float,
    saturated: NDArray[np.bool_],
    water_velocity: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """One control step (pure apart from updating ``integrators`` in place).

    Parameters
    ----------
    eta, nu : ndarray (6,)
        NED pose and body velocity.
    ref_ned : ndarray (8,)
        Reference in NED: position (3, m), velocity (3, m/s), yaw (rad), yaw rate (rad/s).
    integrators : ndarray (8,)
        Integrator state (updated in place).
    gains_packed : ndarray
        :meth:`PIDGains.packed` output.
    params : BlueROV2Params
    dt : float
        Control period, s.
    saturated : ndarray of bool (4,)
        Axes (x, y, z, yaw) the previous allocation could not deliver (freezes their integrators).
    water_velocity : ndarray (3,), optional
        Estimated current, NED, m/s, for the feed-forward (default still water).

    Returns
    -------
    ndarray (6,)
        Demanded generalised force [X, Y, Z, 0, 0, N] in the body frame, N and N m.
    """
    tau = np.empty(6)
    vc = NO_WATER if water_velocity is None else np.asarray(water_velocity, dtype=np.float64)
    pid_kernel(
        eta, nu, ref_ned, integrators, gains_packed, params.packed, vc, dt, saturated, tau
    )
    return tau


class CascadedPID:
    """Stateful wrapper around :func:`pid_step` for one vehicle.

    Parameters
    ----------
    params : BlueROV2Params
    gains : PIDGains
    dt : float
        Control period, s (default 0.02 s = 50 Hz).
    """

    def __init__(
        self, params: BlueROV2Params, gains: PIDGains | None = None, dt: float = 0.02
    ) -> None:
        if not math.isfinite(dt) or dt <= 0:
            raise ValueError(f"dt = {dt!r} must be finite and > 0")
        self.params = params
        self.gains = gains or PIDGains()
        self.dt = float(dt)
        self._g = self.gains.packed(params)
        self.integrators = np.zeros(N_INTEGRATORS)
        self.saturated = np.zeros(4, dtype=np.bool_)

    def reset(self) -> None:
        """Zero the integrators."""
        self.integrators[:] = 0.0
        self.saturated[:] = False

    def __call__(
        self, eta: NDArray[np.float64], nu: NDArray[np.float64], ref_ned: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Demanded generalised force (6,) for NED state and reference (see :func:`pid_step`)."""
        return pid_step(
            eta, nu, ref_ned, self.integrators, self._g, self.params, self.dt, self.saturated
        )
