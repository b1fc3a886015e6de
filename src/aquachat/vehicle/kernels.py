"""The compiled (numba) kernels the vehicle modules share: dynamics, RK4, rotation, PID.

One module so that every cross-module kernel has a public name, a documented array layout and one
numba cache file: a kernel that calls another is re-compiled when either changes (numba's cache
is keyed by the source file of the function it compiles).

* :func:`rotation_entries` -- ZYX-Euler rotation as nine scalars (inlined into its callers).
* :func:`dyn_row_water` -- the one dynamics function (Fossen 6-DOF in the relative-velocity
  form, :mod:`aquachat.vehicle.dynamics` explains the model); :func:`dyn_row` is it in still
  water, :func:`dyn_batch` maps it over rows.
* :func:`rk4_batch` -- the plant integrator (rigid body + first-order thruster lag) with the
  divergence check (:data:`STATUS_OK`, :data:`STATUS_NONFINITE`, :data:`STATUS_RUNAWAY`).
* :func:`pid_kernel` -- the cascaded PID step (:mod:`aquachat.vehicle.control`).

Frames and units: NED pose ``eta = [x, y, z (m, z down), phi, theta, psi (rad)]``, body velocity
``nu = [u, v, w (m/s), p, q, r (rad/s)]``, generalised forces ``[X, Y, Z (N), K, M, N (N m)]``.
Kernels write into caller-owned buffers and allocate as little as possible; the Python wrappers
(:func:`~aquachat.vehicle.dynamics.dynamics`, :func:`~aquachat.vehicle.dynamics.rk4_step`,
:func:`~aquachat.vehicle.control.pid_step`) check shapes.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "STATUS_NONFINITE",
    "STATUS_OK",
    "STATUS_RUNAWAY",
    "NO_WATER",
    "dyn_batch",
    "dyn_row",
    "dyn_row_water",
    "pid_kernel",
    "rk4_batch",
    "rotation_entries",
]

STATUS_OK = 0
"""Status code of :func:`rk4_batch`: the vehicle's state is finite and within the limits."""
STATUS_NONFINITE = 1
"""Status code of :func:`rk4_batch`: a pose or velocity entry is not finite."""
STATUS_RUNAWAY = 2
"""Status code of :func:`rk4_batch`: speed, rate or pitch beyond the runaway limits."""

NO_WATER = np.zeros(3)
"""Still water: a zero NED current velocity (m/s), read-only, for callers of
:func:`dyn_row_water` and :func:`pid_kernel` without a current."""
NO_WATER.setflags(write=False)


@njit(cache=True, inline="always")
def rotation_entries(phi, theta, psi):  # pragma: no cover - compiled
    """ZYX-Euler rotation body -> NED, ``R = Rz(psi) Ry(theta) Rx(phi)`` (Fossen eq. 2.18).

    Parameters
    ----------
    phi, theta, psi : float
        Roll, pitch and yaw, rad.

    Returns
    -------
    tuple of 9 float
        The entries of ``R`` row by row ``(r00, r01, r02, r10, ..., r22)`` (dimensionless),
        for the compiled kernels (inlined into each caller); the array version is
        :func:`aquachat.vehicle.dynamics.rotation_matrix`.
    """
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return (cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,
            sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,
            -st, ct * sf, ct * cf)


@njit(cache=True, inline="always")
def _added_mass_coriolis(pv, u, v, w, p, q, r):  # pragma: no cover - compiled
    """``C_A(x) x`` for ``x = [u, v, w, p, q, r]`` with ``M_A`` at ``pv[92:128]`` (row-major),
    Fossen's skew-symmetric parametrisation (Thm 3.2); N and N m as a 6-tuple."""
    a0 = pv[92] * u + pv[93] * v + pv[94] * w + pv[95] * p + pv[96] * q + pv[97] * r
    a1 = pv[98] * u + pv[99] * v + pv[100] * w + pv[101] * p + pv[102] * q + pv[103] * r
    a2 = pv[104] * u + pv[105] * v + pv[106] * w + pv[107] * p + pv[108] * q + pv[109] * r
    b0 = pv[110] * u + pv[111] * v + pv[112] * w + pv[113] * p + pv[114] * q + pv[115] * r
    b1 = pv[116] * u + pv[117] * v + pv[118] * w + pv[119] * p + pv[120] * q + pv[121] * r
    b2 = pv[122] * u + pv[123] * v + pv[124] * w + pv[125] * p + pv[126] * q + pv[127] * r
    return (
        q * a2 - r * a1,
        r * a0 - p * a2,
        p * a1 - q * a0,
        v * a2 - w * a1 + q * b2 - r * b1,
        w * a0 - u * a2 + r * b0 - p * b2,
        u * a1 - v * a0 + p * b1 - q * b0,
    )


@njit(cache=True)
def _current_terms(
    pv, vcx, vcy, vcz, u, v, w, p, q, r, r00, r01, r02, r10, r11, r12, r20, r21, r22
):  # pragma: no cover - compiled
    """The moving-water part of :func:`dyn_row_water`: relative linear velocity and the change of
    ``C nu`` (N, N m): ``C_A(nu_r) nu_r - C_A(nu) nu - M_A nu_c_dot`` (M_A at pv[92:128]).

    Returns ``(u_r, v_r, w_r, dc0, ..., dc5)``.
    """
    # body-frame water velocity v_c = R^T V_c
    ucx = r00 * vcx + r10 * vcy + r20 * vcz
    ucy = r01 * vcx + r11 * vcy + r21 * vcz
    ucz = r02 * vcx + r12 * vcy + r22 * vcz
    du = u - ucx
    dv = v - ucy
    dw = w - ucz
    # C nu of the caller used M = M_RB + M_A at nu; replace its added-mass part C_A(nu) nu by
    # C_A(nu_r) nu_r (the angular parts of nu and nu_r are equal: irrotational current)
    ar0, ar1, ar2, ar3, ar4, ar5 = _added_mass_coriolis(pv, du, dv, dw, p, q, r)
    an0, an1, an2, an3, an4, an5 = _added_mass_coriolis(pv, u, v, w, p, q, r)
    # M_A nu_c_dot with nu_c_dot = [-omega x v_c, 0]: enters as + M_A nu_c_dot on the right
    ncx = -(q * ucz - r * ucy)
    ncy = -(r * ucx - p * ucz)
    ncz = -(p * ucy - q * ucx)
    return (
        du,
        dv,
        dw,
        ar0 - an0 - (pv[92] * ncx + pv[93] * ncy + pv[94] * ncz),
        ar1 - an1 - (pv[98] * ncx + pv[99] * ncy + pv[100] * ncz),
        ar2 - an2 - (pv[104] * ncx + pv[105] * ncy + pv[106] * ncz),
        ar3 - an3 - (pv[110] * ncx + pv[111] * ncy + pv[112] * ncz),
        ar4 - an4 - (pv[116] * ncx + pv[117] * ncy + pv[118] * ncz),
        ar5 - an5 - (pv[122] * ncx + pv[123] * ncy + pv[124] * ncz),
    )


@njit(cache=True)
def dyn_row(eta, nu, tau, pv, eta_dot, nu_dot):  # pragma: no cover - compiled
    """:func:`dyn_row_water` in still water (no current).

    Parameters
    ----------
    eta, nu, tau, pv, eta_dot, nu_dot
        As in :func:`dyn_row_water` (pose m/rad, velocity m/s and rad/s, force N and N m; the
        outputs written into the caller's buffers), without the water velocity.
    """
    _dyn_core(eta, nu, tau, pv, 0.0, 0.0, 0.0, eta_dot, nu_dot)


@njit(cache=True)
def dyn_row_water(eta, nu, tau, pv, vc, eta_dot, nu_dot):  # pragma: no cover - compiled
    """The one dynamics function, Fossen's relative-velocity form (Handbook 2011, eq. 10.1)::

        eta_dot = J(eta) nu
        M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau

    with ``nu_r = nu - nu_c``, ``nu_c = [R^T V_c, 0, 0, 0]`` the body-frame velocity of an
    irrotational current ``V_c`` (NED, held constant over the call: the fluid-acceleration force
    of a time-varying current is neglected), and ``nu_c_dot = [-omega x v_c, 0]`` (the body
    frame turning in a constant current). ``nu`` is the velocity over ground (what a DVL in bottom
    lock measures). In still water (``V_c = 0``) the arithmetic is exactly that of
    ``M nu_dot = tau - C(nu) nu - D(nu) nu - g`` with ``C`` from the total mass matrix.

    One vehicle, no allocation: the outputs are written into the caller's buffers.

    Parameters
    ----------
    eta : ndarray, shape (6,)
        NED pose ``[x, y, z (m, z down), phi, theta, psi (rad)]``.
    nu : ndarray, shape (6,)
        Body velocity ``[u, v, w (m/s), p, q, r (rad/s)]``.
    tau : ndarray, shape (6,)
        Total generalised force in the body frame ``[X, Y, Z (N), K, M, N (N m)]``.
    pv : ndarray, shape (128,)
        :attr:`BlueROV2Params.packed`: ``M^-1`` (36, row-major), ``M`` (36), linear damping (6),
        quadratic damping (6), W, B (N), r_g (3, m), r_b (3, m), ``M_A`` (36, row-major).
    vc : ndarray, shape (3,)
        Water (current) velocity in NED at the vehicle, m/s.
    eta_dot : ndarray, shape (6,)
        Output: pose rate, m/s and rad/s.
    nu_dot : ndarray, shape (6,)
        Output: body acceleration, m/s^2 and rad/s^2.
    """
    _dyn_core(eta, nu, tau, pv, vc[0], vc[1], vc[2], eta_dot, nu_dot)


@njit(cache=True, inline="always")
def _dyn_core(eta, nu, tau, pv, vcx, vcy, vcz, eta_dot, nu_dot):  # pragma: no cover - compiled
    """The body of :func:`dyn_row_water` with the water velocity as three scalars (NED, m/s),
    inlined into both wrappers: in :func:`dyn_row` (zeros) the moving-water branch folds away,
    so still water runs the arithmetic and speed of the still-water model. The arithmetic is
    :func:`_dyn_scalars` (the caller's arrays read into scalars, its outputs written back)."""
    ed0, ed1, ed2, ed3, ed4, ed5, nd0, nd1, nd2, nd3, nd4, nd5 = _dyn_scalars_once(
        eta[3], eta[4], eta[5], nu[0], nu[1], nu[2], nu[3], nu[4], nu[5],
        tau[0], tau[1], tau[2], tau[3], tau[4], tau[5], pv, vcx, vcy, vcz)
    eta_dot[0] = ed0
    eta_dot[1] = ed1
    eta_dot[2] = ed2
    eta_dot[3] = ed3
    eta_dot[4] = ed4
    eta_dot[5] = ed5
    nu_dot[0] = nd0
    nu_dot[1] = nd1
    nu_dot[2] = nd2
    nu_dot[3] = nd3
    nu_dot[4] = nd4
    nu_dot[5] = nd5


@njit(cache=True)
def _mass_row(pv, o, u, v, w, p, q, r):  # pragma: no cover - compiled
    """``sum_j pv[o + j] x_j`` for ``x = [u, v, w, p, q, r]``, summed from 0.0 in index order
    (one row of a packed 6 x 6 matrix times a velocity)."""
    return (0.0 + pv[o] * u + pv[o + 1] * v + pv[o + 2] * w + pv[o + 3] * p + pv[o + 4] * q
            + pv[o + 5] * r)


@njit(cache=True, inline="always")
def _dyn_scalars(phi, th, psi, u, v, w, p, q, r, t0, t1, t2, t3, t4, t5, pv, vcx, vcy, vcz):
    # pragma: no cover - compiled
    """The arithmetic of the one dynamics function (:func:`dyn_row_water`) on scalars: roll,
    pitch, yaw (rad), body velocity ``u, v, w`` (m/s), ``p, q, r`` (rad/s), force ``t0 .. t5``
    (N, N m), water velocity ``vcx, vcy, vcz`` (NED, m/s); returns ``(eta_dot (6), nu_dot
    (6))`` as twelve floats (m/s, rad/s, m/s^2, rad/s^2).

    Scalars in and out keep the state of :func:`rk4_batch`'s stages in registers (no array
    views per call); the array wrappers :func:`dyn_row`, :func:`dyn_row_water` run exactly this.
    """
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    cth = math.cos(th)
    sth = math.sin(th)
    # kinematics: R = Rz Ry Rx
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation_entries(phi, th, psi)
    ed0 = r00 * u + r01 * v + r02 * w
    ed1 = r10 * u + r11 * v + r12 * w
    ed2 = r20 * u + r21 * v + r22 * w
    tth = sth / cth
    ed3 = p + sphi * tth * q + cphi * tth * r
    ed4 = cphi * q - sphi * r
    ed5 = (sphi * q + cphi * r) / cth
    # a = M11 nu1 + M12 nu2 ; b = M21 nu1 + M22 nu2 (M at pv[36:72], row-major)
    a0 = _mass_row(pv, 36, u, v, w, p, q, r)
    a1 = _mass_row(pv, 42, u, v, w, p, q, r)
    a2 = _mass_row(pv, 48, u, v, w, p, q, r)
    b0 = _mass_row(pv, 54, u, v, w, p, q, r)
    b1 = _mass_row(pv, 60, u, v, w, p, q, r)
    b2 = _mass_row(pv, 66, u, v, w, p, q, r)
    # C nu = [nu2 x a ; nu1 x a + nu2 x b]
    c0 = q * a2 - r * a1
    c1 = r * a0 - p * a2
    c2 = p * a1 - q * a0
    c3 = v * a2 - w * a1 + q * b2 - r * b1
    c4 = w * a0 - u * a2 + r * b0 - p * b2
    c5 = u * a1 - v * a0 + p * b1 - q * b0
    # damping velocity: nu in still water, nu_r in a current (the same arithmetic when vc = 0)
    du = u
    dv = v
    dw = w
    if vcx != 0.0 or vcy != 0.0 or vcz != 0.0:
        # moving water: its own (not inlined) function keeps the still-water path lean
        du, dv, dw, d0, d1, d2, d3, d4, d5 = _current_terms(
            pv, vcx, vcy, vcz, u, v, w, p, q, r, r00, r01, r02, r10, r11, r12, r20, r21, r22
        )
        c0 += d0
        c1 += d1
        c2 += d2
        c3 += d3
        c4 += d4
        c5 += d5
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
    rhs0 = t0 - c0 + (pv[72] + pv[78] * abs(du)) * du - g0
    rhs1 = t1 - c1 + (pv[73] + pv[79] * abs(dv)) * dv - g1
    rhs2 = t2 - c2 + (pv[74] + pv[80] * abs(dw)) * dw - g2
    rhs3 = t3 - c3 + (pv[75] + pv[81] * abs(p)) * p - g3
    rhs4 = t4 - c4 + (pv[76] + pv[82] * abs(q)) * q - g4
    rhs5 = t5 - c5 + (pv[77] + pv[83] * abs(r)) * r - g5
    # nu_dot = M^-1 rhs (M^-1 at pv[0:36], row-major)
    return (ed0, ed1, ed2, ed3, ed4, ed5,
            _minv_row(pv, 0, rhs0, rhs1, rhs2, rhs3, rhs4, rhs5),
            _minv_row(pv, 6, rhs0, rhs1, rhs2, rhs3, rhs4, rhs5),
            _minv_row(pv, 12, rhs0, rhs1, rhs2, rhs3, rhs4, rhs5),
            _minv_row(pv, 18, rhs0, rhs1, rhs2, rhs3, rhs4, rhs5),
            _minv_row(pv, 24, rhs0, rhs1, rhs2, rhs3, rhs4, rhs5),
            _minv_row(pv, 30, rhs0, rhs1, rhs2, rhs3, rhs4, rhs5))


@njit(cache=True)
def _dyn_scalars_once(phi, th, psi, u, v, w, p, q, r, t0, t1, t2, t3, t4, t5, pv, vcx, vcy, vcz):
    # pragma: no cover - compiled
    """:func:`_dyn_scalars` as one compiled function, not inlined: the callers that run the
    dynamics once per call (:func:`dyn_row`, :func:`dyn_row_water`, :func:`pid_kernel`) share
    its machine code instead of compiling it each (:func:`rk4_batch` inlines it)."""
    return _dyn_scalars(phi, th, psi, u, v, w, p, q, r, t0, t1, t2, t3, t4, t5, pv, vcx, vcy,
                        vcz)


@njit(cache=True)
def _minv_row(pv, o, x0, x1, x2, x3, x4, x5):  # pragma: no cover - compiled
    """``sum_j pv[o + j] x_j`` in index order (no leading 0.0: one row of ``M^-1 rhs``)."""
    return (pv[o] * x0 + pv[o + 1] * x1 + pv[o + 2] * x2 + pv[o + 3] * x3 + pv[o + 4] * x4
            + pv[o + 5] * x5)


@njit(cache=True)
def dyn_batch(eta, nu, tau, pv, vc, eta_dot, nu_dot):  # pragma: no cover - compiled
    """:func:`dyn_row_water` over a batch: row ``i`` of every array is one vehicle.

    ``eta``, ``nu``, ``tau`` (n, 6) as in :func:`dyn_row_water` (m, rad, m/s, rad/s, N, N m);
    ``pv`` (128,) shared by all rows; ``vc`` (n, 3) NED water velocity, m/s; ``eta_dot``,
    ``nu_dot`` (n, 6) outputs.
    """
    for i in range(eta.shape[0]):
        dyn_row_water(eta[i], nu[i], tau[i], pv, vc[i], eta_dot[i], nu_dot[i])


@njit(cache=True, inline="always")
def _plant_deriv(i, x, thr_cmd, tau_d, kmat, tconst, pv, vcx, vcy, vcz, tau, ks, stage):
    # pragma: no cover - compiled
    """Right-hand side of vehicle ``i``'s plant (rigid body + first-order thruster lag) at the
    stage state ``x`` (18,) ``= [eta (m, rad), nu (m/s, rad/s), thrust (N)]``, into row
    ``stage`` of ``ks`` (4, 18).

    ``tau = tau_d + K thr`` (N, N m; written into the scratch ``tau`` (6,)), ``d_thr = (thr_cmd -
    thr) / tconst`` (N/s), and :func:`_dyn_scalars` (the one dynamics function; water velocity
    ``vcx, vcy, vcz``, NED, m/s) for ``d_eta``, ``d_nu``. ``thr_cmd``, ``tau_d`` (n, 6),
    ``kmat`` (n, 6, 6) as in :func:`rk4_batch`.
    """
    for a in range(6):
        acc = tau_d[i, a]
        for j in range(6):
            acc += kmat[i, a, j] * x[12 + j]
        tau[a] = acc
        ks[stage, 12 + a] = (thr_cmd[i, a] - x[12 + a]) / tconst[a]
    ed0, ed1, ed2, ed3, ed4, ed5, nd0, nd1, nd2, nd3, nd4, nd5 = _dyn_scalars(
        x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11],
        tau[0], tau[1], tau[2], tau[3], tau[4], tau[5], pv, vcx, vcy, vcz)
    ks[stage, 0] = ed0
    ks[stage, 1] = ed1
    ks[stage, 2] = ed2
    ks[stage, 3] = ed3
    ks[stage, 4] = ed4
    ks[stage, 5] = ed5
    ks[stage, 6] = nd0
    ks[stage, 7] = nd1
    ks[stage, 8] = nd2
    ks[stage, 9] = nd3
    ks[stage, 10] = nd4
    ks[stage, 11] = nd5


@njit(cache=True)
def rk4_batch(
    eta, nu, thr, thr_cmd, tau_d, vc, kmat, tconst, pv, dt, nsub, vmax, wmax, status, lo, hi
):
    # pragma: no cover - compiled
    """Advance ``n`` plants by ``dt`` with ``nsub`` classic RK4 sub-steps, in place.

    Parameters
    ----------
    eta, nu, thr : ndarray, shape (n, 6)
        NED pose (m, rad), body velocity (m/s, rad/s) and thrust state (N); updated in place,
        yaw wrapped to [-pi, pi), thrust kept in ``[lo, hi]``.
    thr_cmd : ndarray, shape (n, 6)
        Thrust command (N), held over the step; clipped in place to ``[lo, hi]``.
    tau_d : ndarray, shape (n, 6)
        Disturbance generalised force in the body frame, N / N m.
    vc : ndarray, shape (n, 3)
        Water (current) velocity in NED at each vehicle, m/s, held over the step (zeros: still
        water, the arithmetic of the still-water model).
    kmat : ndarray, shape (n, 6, 6)
        Effective thruster configuration matrix per vehicle (N or N m per N of thrust).
    tconst : ndarray, shape (6,)
        Thruster time constants, s.
    pv : ndarray, shape (128,)
        :attr:`BlueROV2Params.packed` (layout in :func:`dyn_row_water`).
    dt : float
        Step, s.
    nsub : int
        RK4 sub-steps per ``dt``.
    vmax, wmax : float
        Runaway limits on |linear velocity| (m/s) and |angular velocity| (rad/s); |pitch| above
        1.4 rad is a runaway too.
    status : ndarray of int64, shape (n,)
        Output: :data:`STATUS_OK`, :data:`STATUS_NONFINITE` or :data:`STATUS_RUNAWAY` per vehicle.
    lo, hi : ndarray, shape (n, 6)
        Thrust bounds, N.

    Returns
    -------
    int
        Number of vehicles whose status is not :data:`STATUS_OK`.
    """
    n = eta.shape[0]
    h = dt / nsub
    ws = np.empty((7, 18))  # one allocation: RK4 stages (4), state, stage state, force
    ks = ws[0:4]
    st = ws[4]
    x = ws[5]
    tau = ws[6]
    bad = 0
    for i in range(n):
        status[i] = STATUS_OK
        for j in range(6):
            thr_cmd[i, j] = min(max(thr_cmd[i, j], lo[i, j]), hi[i, j])
        vcx = vc[i, 0]
        vcy = vc[i, 1]
        vcz = vc[i, 2]
        for j in range(6):  # the state [eta, nu, thr] as one row
            st[j] = eta[i, j]
            st[6 + j] = nu[i, j]
            st[12 + j] = thr[i, j]
        for _s in range(nsub):
            _plant_deriv(i, st, thr_cmd, tau_d, kmat, tconst, pv, vcx, vcy, vcz, tau, ks, 0)
            for stage in range(1, 4):
                c = 0.5 * h if stage < 3 else h
                for j in range(18):
                    x[j] = st[j] + c * ks[stage - 1, j]
                _plant_deriv(i, x, thr_cmd, tau_d, kmat, tconst, pv, vcx, vcy, vcz, tau, ks,
                             stage)
            for j in range(18):
                st[j] += h / 6.0 * (ks[0, j] + 2.0 * ks[1, j] + 2.0 * ks[2, j] + ks[3, j])
        for j in range(6):  # the lag never leaves the bounds; a failed thruster is exactly 0
            eta[i, j] = st[j]
            nu[i, j] = st[6 + j]
            thr[i, j] = min(max(st[12 + j], lo[i, j]), hi[i, j])
        # wrap yaw, check divergence
        eta[i, 5] = (eta[i, 5] + math.pi) % (2.0 * math.pi) - math.pi
        ok = True
        for j in range(6):
            if not (math.isfinite(eta[i, j]) and math.isfinite(nu[i, j])):
                ok = False
        if not ok:
            status[i] = STATUS_NONFINITE
            bad += 1
            continue
        spd = math.sqrt(nu[i, 0] ** 2 + nu[i, 1] ** 2 + nu[i, 2] ** 2)
        rate = math.sqrt(nu[i, 3] ** 2 + nu[i, 4] ** 2 + nu[i, 5] ** 2)
        if spd > vmax or rate > wmax or abs(eta[i, 4]) > 1.4:
            status[i] = STATUS_RUNAWAY
            bad += 1
    return bad


@njit(cache=True)
def _clip(x, lim):  # pragma: no cover - compiled
    return min(max(x, -lim), lim)


@njit(cache=True)
def pid_kernel(eta, nu, ref, integ, g, pv, vc, dt, sat, tau):  # pragma: no cover - compiled
    """One step of the cascaded PID (:mod:`aquachat.vehicle.control`), one vehicle.

    Parameters
    ----------
    eta, nu : ndarray, shape (6,)
        NED pose (m, rad) and body velocity (m/s, rad/s).
    ref : ndarray, shape (8,)
        NED reference ``[x, y, z (m), vx, vy, vz (m/s), psi (rad), psi_dot (rad/s)]``.
    integ : ndarray, shape (8,)
        Integrator state (4 position-loop x, y, z, yaw in m s / rad s, then 4 velocity-loop
        u, v, w, r in m / rad); updated in place.
    g : ndarray, shape (32,)
        :meth:`PIDGains.packed`: pos_kp [0:4], pos_ki [4:8], pos_int_limit [8:12], vel_kp
        [12:16], vel_ki [16:20], vel_int_limit [20:24], effective masses of u, v, w, r
        [24:28] (kg, kg m^2), max_speed [28] (m/s), max_heave_speed [29] (m/s), max_yaw_rate
        [30] (rad/s), feed-forward flag [31] (1.0 = on).
    pv : ndarray, shape (128,)
        :attr:`BlueROV2Params.packed` (layout in :func:`dyn_row_water`), for the model
        feed-forward.
    vc : ndarray, shape (3,)
        The controller's estimate of the water velocity (NED, m/s) for the feed-forward
        (:data:`NO_WATER`: still water).
    dt : float
        Control period, s.
    sat : ndarray of bool, shape (4,)
        Axes (x, y, z, yaw) the previous allocation could not deliver (integrators frozen).
    tau : ndarray, shape (6,)
        Output: demanded generalised force ``[X, Y, Z, 0, 0, N]`` in the body frame, N / N m.
    """
    # ref: [x, y, z, vx, vy, vz, psi, psi_dot] in NED; no arrays allocated (scalars only)
    phi = eta[3]
    th = eta[4]
    psi = eta[5]
    vd0 = _position_axis(0, ref[0] - eta[0], ref[3], integ, g, sat, dt)
    vd1 = _position_axis(1, ref[1] - eta[1], ref[4], integ, g, sat, dt)
    vd2 = _position_axis(2, ref[2] - eta[2], ref[5], integ, g, sat, dt)
    vd3 = _position_axis(3, (ref[6] - psi + math.pi) % (2.0 * math.pi) - math.pi, ref[7], integ,
                         g, sat, dt)
    # speed limits
    hs = math.hypot(vd0, vd1)
    if hs > g[28]:
        vd0 *= g[28] / hs
        vd1 *= g[28] / hs
    vd2 = _clip(vd2, g[29])
    vd3 = _clip(vd3, g[30])
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    cth = math.cos(th)
    # R^T v (R = Rz Ry Rx): the desired body velocity [nud0, nud1, nud2, 0, 0, nud5]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation_entries(phi, th, psi)
    nud0 = r00 * vd0 + r10 * vd1 + r20 * vd2
    nud1 = r01 * vd0 + r11 * vd1 + r21 * vd2
    nud2 = r02 * vd0 + r12 * vd1 + r22 * vd2
    nud5 = (vd3 * cth - sphi * nu[4]) / cphi
    ff0 = 0.0
    ff1 = 0.0
    ff2 = 0.0
    ff5 = 0.0
    if g[31] > 0.5:
        # tau_ff = -M nd (M at pv[36:72]), nd the model's acceleration at nud without force
        _e0, _e1, _e2, _e3, _e4, _e5, nd0, nd1, nd2, nd3, nd4, nd5 = _dyn_scalars_once(
            phi, th, psi, nud0, nud1, nud2, 0.0, 0.0, nud5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, pv,
            vc[0], vc[1], vc[2])
        ff0 = _minus_mass_row(pv, 36, nd0, nd1, nd2, nd3, nd4, nd5)
        ff1 = _minus_mass_row(pv, 42, nd0, nd1, nd2, nd3, nd4, nd5)
        ff2 = _minus_mass_row(pv, 48, nd0, nd1, nd2, nd3, nd4, nd5)
        ff5 = _minus_mass_row(pv, 66, nd0, nd1, nd2, nd3, nd4, nd5)
    tau[0] = ff0 + _velocity_axis(0, nud0 - nu[0], integ, g, sat, dt)
    tau[1] = ff1 + _velocity_axis(1, nud1 - nu[1], integ, g, sat, dt)
    tau[2] = ff2 + _velocity_axis(2, nud2 - nu[2], integ, g, sat, dt)
    tau[3] = 0.0
    tau[4] = 0.0
    tau[5] = ff5 + _velocity_axis(3, nud5 - nu[5], integ, g, sat, dt)


@njit(cache=True)
def _position_axis(k, e, ff, integ, g, sat, dt):  # pragma: no cover - compiled
    """Position loop of axis ``k`` (x, y, z, yaw): error ``e`` (m, rad), feed-forward ``ff``
    (m/s, rad/s); updates ``integ[k]`` unless ``sat[k]``; the desired rate (m/s, rad/s)."""
    if not sat[k]:
        integ[k] = _clip(integ[k] + e * dt, g[8 + k])
    return ff + g[k] * e + g[4 + k] * integ[k]


@njit(cache=True)
def _velocity_axis(a, ev, integ, g, sat, dt):  # pragma: no cover - compiled
    """Velocity loop of axis ``a`` (u, v, w, r): error ``ev`` (m/s, rad/s); updates
    ``integ[4 + a]`` unless ``sat[a]``; the force (N) or moment (N m) it demands."""
    if not sat[a]:
        integ[4 + a] = _clip(integ[4 + a] + ev * dt, g[20 + a])
    return g[24 + a] * (g[12 + a] * ev + g[16 + a] * integ[4 + a])


@njit(cache=True)
def _minus_mass_row(pv, o, x0, x1, x2, x3, x4, x5):  # pragma: no cover - compiled
    """``0.0 - sum_j pv[o + j] x_j``, subtracted term by term in index order (N, N m)."""
    return (0.0 - pv[o] * x0 - pv[o + 1] * x1 - pv[o + 2] * x2 - pv[o + 3] * x3
            - pv[o + 4] * x4 - pv[o + 5] * x5)
