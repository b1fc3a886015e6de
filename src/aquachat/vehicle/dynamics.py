"""Fossen 6-DOF BlueROV2 dynamics: the one dynamics function, kinematics, RK4 integrator.

Equations (Fossen 2011, Handbook of Marine Craft Hydrodynamics and Motion Control)::

    eta_dot = J(eta) nu
    M nu_dot + C(nu) nu + D(nu) nu + g(eta) = tau

with ``eta = [x, y, z, phi, theta, psi]`` in NED, ``nu = [u, v, w, p, q, r]`` in the body frame,
``M = M_RB + M_A`` (see :class:`~aquachat.vehicle.params.BlueROV2Params`).

Water as water (Fossen 2011, ch. 10.3, eq. 10.1): in a current ``V_c`` (NED, m/s; irrotational,
held constant over a step) the hydrodynamic terms see the relative velocity
``nu_r = nu - [R^T V_c, 0]``::

    M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau

so a neutrally buoyant vehicle without thrust drifts with the water, and the drag the thrusters
fight is that of the relative velocity. :class:`aquachat.vehicle.current.WaterCurrent` gives
``V_c`` with a depth profile and gusts.

Notes on the paper's appendix
-----------------------------
* ``J``: the paper's printed ``R^n_b`` is a typo; the standard ZYX-Euler rotation
  ``R = Rz(psi) Ry(theta) Rx(phi)`` is used (Fossen eq. 2.18). ``T_theta`` is as printed.
* ``C(nu)``: computed from the total (symmetric) mass matrix with Fossen's skew-symmetric
  parametrisation (Thm 3.2), ``C(nu) nu = [nu2 x a, nu1 x a + nu2 x b]`` with
  ``a = M11 nu1 + M12 nu2``, ``b = M21 nu1 + M22 nu2``. For ``r_g = 0`` this equals the appendix's
  ``C_RB + C_A``; with ``z_g != 0`` it also contains the CG-offset terms the appendix omits.
  ``nu^T C(nu) nu = 0``, so C does no work.
* ``g(eta)``: Fossen eq. 4.6, ``g = -[f_g + f_b; r_g x f_g + r_b x f_b]``. For a z_g-only offset and
  neutral buoyancy its last entry is 0 (the paper's printed ``z_g W cos(theta) sin(phi)`` there is a
  typo).

The compiled kernel :func:`aquachat.vehicle.kernels.dyn_row_water` is the single implementation
(:func:`~aquachat.vehicle.kernels.dyn_row` is it in still water);
:func:`dynamics` vectorises it over any leading batch axes and :func:`rk4_step` integrates the
plant (rigid body + first-order thruster lag) with :func:`aquachat.vehicle.kernels.rk4_batch`.
``rotation_entries`` and the ``STATUS_*`` codes are re-exported from there.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aquachat.vehicle.kernels import (
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_RUNAWAY,
    dyn_batch,
    rk4_batch,
    rotation_entries,
)
from aquachat.vehicle.params import BlueROV2Params

__all__ = [
    "dynamics",
    "rotation_entries",
    "rotation_matrix",
    "kinetic_energy",
    "potential_energy",
    "rk4_step",
    "STATUS_OK",
    "STATUS_NONFINITE",
    "STATUS_RUNAWAY",
]

def _as_rows(a: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = np.asarray(a, dtype=np.float64)
    if arr.shape[-1:] != (6,):
        raise ValueError(f"{name} must have last axis of length 6, got shape {arr.shape}")
    return np.ascontiguousarray(arr.reshape(-1, 6))


def dynamics(
    eta: ArrayLike,
    nu: ArrayLike,
    tau: ArrayLike,
    params: BlueROV2Params,
    water_velocity: ArrayLike | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The 6-DOF equations of motion, vectorised over leading axes.

    Parameters
    ----------
    eta : array_like, shape (..., 6)
        NED pose [x, y, z (m, z down), phi, theta, psi (rad)].
    nu : array_like, shape (..., 6)
        Body velocity [u, v, w (m/s), p, q, r (rad/s)].
    tau : array_like, shape (..., 6)
        Total generalised force in the body frame [X, Y, Z (N), K, M, N (N m)]
        (thrust plus disturbance).
    params : BlueROV2Params
        Vehicle parameters.
    water_velocity : array_like, shape (..., 3) or (3,), optional
        Current (water velocity) in NED at the vehicle, m/s; default still water. ``nu`` is the
        velocity over ground; damping and added-mass Coriolis act on ``nu - nu_c``.

    Returns
    -------
    eta_dot, nu_dot : ndarray, shape (..., 6)
        Pose rate (m/s, rad/s) and body acceleration (m/s^2, rad/s^2).
    """
    e = _as_rows(eta, "eta")
    n = _as_rows(nu, "nu")
    t = _as_rows(tau, "tau")
    if not (e.shape == n.shape == t.shape):
        raise ValueError(f"eta, nu, tau batch shapes differ: {e.shape}, {n.shape}, {t.shape}")
    if water_velocity is None:
        vc = np.zeros((e.shape[0], 3))
    else:
        w = np.asarray(water_velocity, dtype=np.float64)
        if w.shape[-1:] != (3,):
            raise ValueError(f"water_velocity must have last axis 3, got shape {w.shape}")
        vc = np.ascontiguousarray(np.broadcast_to(w.reshape(-1, 3), (e.shape[0], 3)))
    ed = np.empty_like(e)
    nd = np.empty_like(n)
    dyn_batch(e, n, t, params.packed, vc, ed, nd)
    shape = np.broadcast_shapes(np.shape(eta))
    return ed.reshape(shape), nd.reshape(shape)


def rk4_step(
    eta: NDArray[np.float64],
    nu: NDArray[np.float64],
    thrust: NDArray[np.float64],
    thrust_cmd: NDArray[np.float64],
    tau_d: NDArray[np.float64],
    kmat: NDArray[np.float64],
    time_constant: NDArray[np.float64],
    params: BlueROV2Params,
    dt: float,
    substeps: int = 2,
    max_speed: float = 10.0,
    max_rate: float = 20.0,
    lo: NDArray[np.float64] | None = None,
    hi: NDArray[np.float64] | None = None,
    status: NDArray[np.int64] | None = None,
    water_velocity: NDArray[np.float64] | None = None,
) -> NDArray[np.int64]:
    """Advance a batch of plants (rigid body + thruster lag) by ``dt`` with classic RK4, in place.

    The state per vehicle is ``(eta, nu, T)`` with ``tau_i * dT_i/dt + T_i = T_cmd_i``; the thrust
    command and disturbance are held constant over the step (zero-order hold). ``dt`` is split into
    ``substeps`` RK4 steps.

    Parameters
    ----------
    eta, nu, thrust : ndarray, shape (n, 6)
        State, modified in place (yaw wrapped to [-pi, pi)).
    thrust_cmd : ndarray, shape (n, 6)
        Desired thrust per thruster, N; clipped in place to ``[lo, hi]``.
    tau_d : ndarray, shape (n, 6)
        Disturbance generalised force in the body frame, N / N m.
    kmat : ndarray, shape (n, 6, 6)
        Effective thruster configuration matrix per vehicle.
    time_constant : ndarray, shape (6,)
        Thruster time constants, s.
    params : BlueROV2Params
    dt : float
        Step, s.
    substeps : int
        RK4 sub-steps per ``dt``.
    max_speed, max_rate : float
        Runaway limits on |linear velocity| (m/s) and |angular velocity| (rad/s).
    lo, hi : ndarray, shape (n, 6), optional
        Thrust bounds, N (default unbounded); the command and the thrust state are kept inside.
    status : ndarray of int64, shape (n,), optional
        Output buffer for the status codes.
    water_velocity : ndarray, shape (n, 3), optional
        Current (water velocity) in NED at each vehicle, m/s, held over the step; default still
        water.

    Returns
    -------
    ndarray of int, shape (n,)
        Status per vehicle: ``STATUS_OK``, ``STATUS_NONFINITE`` or ``STATUS_RUNAWAY``.
    """
    n = eta.shape[0]
    if status is None:
        status = np.zeros(n, dtype=np.int64)
    if lo is None:
        lo = np.full((n, 6), -np.inf)
    if hi is None:
        hi = np.full((n, 6), np.inf)
    vc = np.zeros((n, 3)) if water_velocity is None else np.ascontiguousarray(water_velocity)
    rk4_batch(
        eta,
        nu,
        thrust,
        thrust_cmd,
        tau_d,
        vc,
        kmat,
        time_constant,
        params.packed,
        float(dt),
        int(substeps),
        float(max_speed),
        float(max_rate),
        status,
        lo,
        hi,
    )
    return status


def rotation_matrix(phi: ArrayLike, theta: ArrayLike, psi: ArrayLike) -> NDArray[np.float64]:
    """ZYX-Euler rotation body -> NED, ``R = Rz(psi) Ry(theta) Rx(phi)``; shape (..., 3, 3)."""
    phi, theta, psi = np.broadcast_arrays(
        np.asarray(phi, float), np.asarray(theta, float), np.asarray(psi, float)
    )
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    r = np.empty(phi.shape + (3, 3))
    r[..., 0, 0] = cp * ct
    r[..., 0, 1] = -sp * cf + cp * st * sf
    r[..., 0, 2] = sp * sf + cp * cf * st
    r[..., 1, 0] = sp * ct
    r[..., 1, 1] = cp * cf + sf * st * sp
    r[..., 1, 2] = -cp * sf + st * sp * cf
    r[..., 2, 0] = -st
    r[..., 2, 1] = ct * sf
    r[..., 2, 2] = ct * cf
    return r


def kinetic_energy(nu: ArrayLike, params: BlueROV2Params) -> NDArray[np.float64]:
    """Kinetic energy including added mass, ``0.5 nu^T M nu`` (J); shape (...)."""
    nu = np.asarray(nu, dtype=float)
    return 0.5 * np.einsum("...i,ij,...j->...", nu, params.mass_matrix, nu)


def potential_energy(eta: ArrayLike, params: BlueROV2Params) -> NDArray[np.float64]:
    """Restoring potential energy (J) relative to upright at the surface, shape (...).

    ``U = (W - B) z + (W r_g - B r_b) . (e_z - R^T e_z)`` in NED (z down), whose gradient is g(eta).
    """
    eta = np.asarray(eta, dtype=float)
    r = rotation_matrix(eta[..., 3], eta[..., 4], eta[..., 5])
    ez_b = r[..., 2, :]  # R^T e_z
    lever = params.weight * np.asarray(params.r_g) - params.buoyancy_force * np.asarray(params.r_b)
    return -(params.weight - params.buoyancy_force) * eta[..., 2] + np.sum(
        lever * (np.array([0.0, 0.0, 1.0]) - ez_b), axis=-1
    )
