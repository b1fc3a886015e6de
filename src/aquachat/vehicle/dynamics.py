"""Fossen 6-DOF BlueROV2 dynamics: the one dynamics function, kinematics, RK4 integrator.

Equations (Fossen 2011, Handbook of Marine Craft Hydrodynamics and Motion Control)::

    eta_dot = J(eta) nu
    M nu_dot + C(nu) nu + D(nu) nu + g(eta) = tau

with ``eta = [x, y, z, phi, theta, psi]`` in NED, ``nu = [u, v, w, p, q, r]`` in the body frame,
``M = M_RB + M_A`` (see :class:`~aquachat.vehicle.params.BlueROV2Params`).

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

The kernel ``_dyn_row`` is the single implementation; :func:`dynamics` vectorises it over any
leading batch axes and :func:`rk4_step` integrates the plant (rigid body + first-order thruster
lag).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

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

STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_RUNAWAY = 2


@njit(cache=True, inline="always")
def rotation_entries(phi, theta, psi):  # pragma: no cover - compiled
    """ZYX-Euler rotation body -> NED, ``R = Rz(psi) Ry(theta) Rx(phi)`` (Fossen eq. 2.18), as
    the nine entries (r00, r01, r02, r10, ..., r22) for the compiled kernels; the array version
    is :func:`rotation_matrix`."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return (cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,
            sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,
            -st, ct * sf, ct * cf)


@njit(cache=True)
def _dyn_row(eta, nu, tau, pv, eta_dot, nu_dot):  # pragma: no cover - compiled
    """One vehicle: write eta_dot (6) and nu_dot (6) for pose eta, velocity nu, force tau."""
    phi = eta[3]
    th = eta[4]
    psi = eta[5]
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    cth = math.cos(th)
    sth = math.sin(th)
    u = nu[0]
    v = nu[1]
    w = nu[2]
    p = nu[3]
    q = nu[4]
    r = nu[5]
    # kinematics: R = Rz Ry Rx
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation_entries(phi, th, psi)
    eta_dot[0] = r00 * u + r01 * v + r02 * w
    eta_dot[1] = r10 * u + r11 * v + r12 * w
    eta_dot[2] = r20 * u + r21 * v + r22 * w
    tth = sth / cth
    eta_dot[3] = p + sphi * tth * q + cphi * tth * r
    eta_dot[4] = cphi * q - sphi * r
    eta_dot[5] = (sphi * q + cphi * r) / cth
    # a = M11 nu1 + M12 nu2 ; b = M21 nu1 + M22 nu2 (M at pv[36:72], row-major)
    a0 = 0.0
    a1 = 0.0
    a2 = 0.0
    b0 = 0.0
    b1 = 0.0
    b2 = 0.0
    for j in range(6):
        a0 += pv[36 + 0 * 6 + j] * nu[j]
        a1 += pv[36 + 1 * 6 + j] * nu[j]
        a2 += pv[36 + 2 * 6 + j] * nu[j]
        b0 += pv[36 + 3 * 6 + j] * nu[j]
        b1 += pv[36 + 4 * 6 + j] * nu[j]
        b2 += pv[36 + 5 * 6 + j] * nu[j]
    # C nu = [nu2 x a ; nu1 x a + nu2 x b]
    c0 = q * a2 - r * a1
    c1 = r * a0 - p * a2
    c2 = p * a1 - q * a0
    c3 = v * a2 - w * a1 + q * b2 - r * b1
    c4 = w * a0 - u * a2 + r * b0 - p * b2
    c5 = u * a1 - v * a0 + p * b1 - q * b0
    # restoring forces: f_g = R^T [0,0,W], f_b = -R^T [0,0,B]
    wgt = pv[84]
    buo = pv[85]
    ex = r20
    ey = r21
    ez = r22  # third row of R = R^T e_z
    fgx = wgt * ex
    fgy = wgt * ey
    fgz = wgt * ez
    fbx = -buo * ex
    fby = -buo * ey
    fbz = -buo * ez
    xg = pv[86]
    yg = pv[87]
    zg = pv[88]
    xb = pv[89]
    yb = pv[90]
    zb = pv[91]
    g0 = -(fgx + fbx)
    g1 = -(fgy + fby)
    g2 = -(fgz + fbz)
    g3 = -((yg * fgz - zg * fgy) + (yb * fbz - zb * fby))
    g4 = -((zg * fgx - xg * fgz) + (zb * fbx - xb * fbz))
    g5 = -((xg * fgy - yg * fgx) + (xb * fby - yb * fbx))
    rhs0 = tau[0] - c0 + (pv[72] + pv[78] * abs(u)) * u - g0
    rhs1 = tau[1] - c1 + (pv[73] + pv[79] * abs(v)) * v - g1
    rhs2 = tau[2] - c2 + (pv[74] + pv[80] * abs(w)) * w - g2
    rhs3 = tau[3] - c3 + (pv[75] + pv[81] * abs(p)) * p - g3
    rhs4 = tau[4] - c4 + (pv[76] + pv[82] * abs(q)) * q - g4
    rhs5 = tau[5] - c5 + (pv[77] + pv[83] * abs(r)) * r - g5
    for i in range(6):
        nu_dot[i] = (
            pv[i * 6 + 0] * rhs0
            + pv[i * 6 + 1] * rhs1
            + pv[i * 6 + 2] * rhs2
            + pv[i * 6 + 3] * rhs3
            + pv[i * 6 + 4] * rhs4
            + pv[i * 6 + 5] * rhs5
        )


@njit(cache=True)
def _dyn_batch(eta, nu, tau, pv, eta_dot, nu_dot):  # pragma: no cover - compiled
    for i in range(eta.shape[0]):
        _dyn_row(eta[i], nu[i], tau[i], pv, eta_dot[i], nu_dot[i])


@njit(cache=True)
def _plant_deriv(eta, nu, thr, thr_cmd, tau_d, kmat, tconst, pv, d_eta, d_nu, d_thr, tau):
    # pragma: no cover - compiled
    for i in range(6):
        acc = tau_d[i]
        for j in range(6):
            acc += kmat[i, j] * thr[j]
        tau[i] = acc
        d_thr[i] = (thr_cmd[i] - thr[i]) / tconst[i]
    _dyn_row(eta, nu, tau, pv, d_eta, d_nu)


@njit(cache=True)
def _rk4_batch(
    eta, nu, thr, thr_cmd, tau_d, kmat, tconst, pv, dt, nsub, vmax, wmax, status, lo, hi
):
    # pragma: no cover - compiled
    n = eta.shape[0]
    h = dt / nsub
    ws = np.empty((16, 6))  # one allocation: RK4 stages and scratch
    k_eta = ws[0:4]
    k_nu = ws[4:8]
    k_thr = ws[8:12]
    e1 = ws[12]
    n1 = ws[13]
    t1 = ws[14]
    tau = ws[15]
    bad = 0
    for i in range(n):
        status[i] = 0
        for j in range(6):
            thr_cmd[i, j] = min(max(thr_cmd[i, j], lo[i, j]), hi[i, j])
        for _s in range(nsub):
            _plant_deriv(
                eta[i],
                nu[i],
                thr[i],
                thr_cmd[i],
                tau_d[i],
                kmat[i],
                tconst,
                pv,
                k_eta[0],
                k_nu[0],
                k_thr[0],
                tau,
            )
            for stage in range(1, 4):
                c = 0.5 * h if stage < 3 else h
                for j in range(6):
                    e1[j] = eta[i, j] + c * k_eta[stage - 1, j]
                    n1[j] = nu[i, j] + c * k_nu[stage - 1, j]
                    t1[j] = thr[i, j] + c * k_thr[stage - 1, j]
                _plant_deriv(
                    e1,
                    n1,
                    t1,
                    thr_cmd[i],
                    tau_d[i],
                    kmat[i],
                    tconst,
                    pv,
                    k_eta[stage],
                    k_nu[stage],
                    k_thr[stage],
                    tau,
                )
            for j in range(6):
                eta[i, j] += (
                    h / 6.0 * (k_eta[0, j] + 2.0 * k_eta[1, j] + 2.0 * k_eta[2, j] + k_eta[3, j])
                )
                nu[i, j] += (
                    h / 6.0 * (k_nu[0, j] + 2.0 * k_nu[1, j] + 2.0 * k_nu[2, j] + k_nu[3, j])
                )
                thr[i, j] += (
                    h / 6.0 * (k_thr[0, j] + 2.0 * k_thr[1, j] + 2.0 * k_thr[2, j] + k_thr[3, j])
                )
        for j in range(6):  # the lag never leaves the bounds; a failed thruster is exactly 0
            thr[i, j] = min(max(thr[i, j], lo[i, j]), hi[i, j])
        # wrap yaw, check divergence
        eta[i, 5] = (eta[i, 5] + math.pi) % (2.0 * math.pi) - math.pi
        ok = True
        for j in range(6):
            if not (math.isfinite(eta[i, j]) and math.isfinite(nu[i, j])):
                ok = False
        if not ok:
            status[i] = 1
            bad += 1
            continue
        spd = math.sqrt(nu[i, 0] ** 2 + nu[i, 1] ** 2 + nu[i, 2] ** 2)
        rate = math.sqrt(nu[i, 3] ** 2 + nu[i, 4] ** 2 + nu[i, 5] ** 2)
        if spd > vmax or rate > wmax or abs(eta[i, 4]) > 1.4:
            status[i] = 2
            bad += 1
    return bad


def _as_rows(a: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = np.asarray(a, dtype=np.float64)
    if arr.shape[-1:] != (6,):
        raise ValueError(f"{name} must have last axis of length 6, got shape {arr.shape}")
    return np.ascontiguousarray(arr.reshape(-1, 6))


def dynamics(
    eta: ArrayLike, nu: ArrayLike, tau: ArrayLike, params: BlueROV2Params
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
    ed = np.empty_like(e)
    nd = np.empty_like(n)
    _dyn_batch(e, n, t, params.packed, ed, nd)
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
    _rk4_batch(
        eta,
        nu,
        thrust,
        thrust_cmd,
        tau_d,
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
