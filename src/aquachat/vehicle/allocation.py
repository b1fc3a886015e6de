"""Adaptive (fault-tolerant) thrust allocation: exact bounded least squares.

The paper's allocation problem (section "Adaptive Thrust Allocation") is

.. math::  \\min_u \\|W^{1/2}(K u - \\tau)\\|_2 \\quad\\text{s.t.}\\quad lo \\le u \\le hi,

with ``lo = u_min * d`` and ``hi = u_max * d`` (``d`` the thruster health factors, see
:mod:`aquachat.vehicle.thruster_config` for the sign convention and the T200 limits) and ``W`` an
optional diagonal matrix of per-DOF priority weights (default identity).

Tie-break (documented, reproducible)
------------------------------------
The paper's BlueROV2 ``K`` has rank 5 (``[1, 1, 1, 1, 0, 0]`` is in its null space), so the
minimiser is in general not unique. All minimisers share the same weighted wrench
``W^{1/2} K u`` (the objective is strictly convex in it), so the set of minimisers is
``(u* + null(W^{1/2} K_live)) ∩ box``. :func:`allocate` returns the **unique minimiser of least
Euclidean norm** ``||u||_2`` (least total thrust effort) within that set. This is exact, not a
ridge approximation: no objective error is introduced by the tie-break.

Algorithm (both stages are finite active-set methods, exact up to floating-point rounding)
------------------------------------------------------------------------------------------
1. Bounded-variable least squares (Stark-Parker style primal active set): the free-variable
   subproblem is solved with the Moore-Penrose pseudo-inverse of the free columns (relative rank
   tolerance ``1e-10``), so rank-deficient subproblems are handled; a variable is released from
   its bound when its KKT multiplier has the wrong sign (beyond a relative tolerance of ``1e-11``).
2. Least-norm projection along the null space: ``min ||u* + N z||`` subject to the box, with
   ``N`` an orthonormal basis of ``null(W^{1/2} K_live)``, by a primal active set on ``z``.
   For the BlueROV2 matrix with positive weights ``dim null <= 1`` and this is the clip of a
   scalar; zero weights (e.g. on roll and pitch) give a larger null space, handled in general.

Both stages fall back to Bland's lowest-index rule after ``3 m`` iterations (anti-cycling); if an
iteration cap is still reached a ``RuntimeError`` is raised (never observed in >10^5 random
problems, including rank-deficient and degenerate ones).

Failed thrusters (``lo_i == hi_i``) are fixed at that value (exactly 0 for ``d_i = 0``) and take
no part in either stage.

:class:`ThrustAllocator` precomputes, for a fixed ``K`` and ``weights``, the pseudo-inverse of
every subset of columns (``2^m`` tables, ``m <= 12``) and, for fixed bounds, the null-space basis,
so that each control-step solve is a few small matrix-vector products in a numba kernel.

Units: ``tau`` in N (forces) and N·m (moments), ``u``, ``lo``, ``hi`` in N, ``K`` in m (moment
arms) or dimensionless (force directions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linprog

from aquachat.vehicle.thruster_config import DOF_NAMES

__all__ = [
    "MAX_TABLE_THRUSTERS",
    "RANK_RTOL",
    "AllocationResult",
    "ThrustAllocator",
    "allocate",
    "allocation_objective",
    "max_wrench_per_dof",
    "pseudo_inverse_clip",
    "restoring_moment_limits",
    "TILT_BISECTION_STEPS",
    "MOMENT_PRIORITIES",
]

#: Relative singular-value cut-off for the pseudo-inverses and the null-space basis.
RANK_RTOL: float = 1e-10
#: Largest number of thrusters for which all 2^m pseudo-inverses are precomputed.
MAX_TABLE_THRUSTERS: int = 12

FloatArray = NDArray[np.float64]


# --------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------
def _as_matrix(K: ArrayLike) -> FloatArray:
    A = np.asarray(K, dtype=np.float64)
    if A.ndim != 2 or A.shape[0] == 0 or A.shape[1] == 0:
        raise ValueError(f"K must be a non-empty 2-D array (n_dof, n_thrusters), got {A.shape}")
    if not np.all(np.isfinite(A)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(A))[0])
        raise ValueError(f"K{list(bad)} = {float(A[bad])!r} is not finite")
    return A


def _as_vector(v: ArrayLike, name: str, size: int) -> FloatArray:
    a = np.asarray(v, dtype=np.float64)
    if a.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {a.shape}")
    if not np.all(np.isfinite(a)):
        i = int(np.flatnonzero(~np.isfinite(a))[0])
        raise ValueError(f"{name}[{i}] = {float(a[i])!r} is not finite")
    return a


def _check_bounds(lo: ArrayLike, hi: ArrayLike, m: int) -> tuple[FloatArray, FloatArray]:
    lo_a = _as_vector(lo, "lo", m).copy()
    hi_a = _as_vector(hi, "hi", m).copy()
    bad = np.flatnonzero(lo_a > hi_a)
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"lo[{i}] = {float(lo_a[i])!r} exceeds hi[{i}] = {float(hi_a[i])!r} (need lo <= hi)"
        )
    return lo_a, hi_a


def _check_weights(weights: ArrayLike | None, n: int) -> FloatArray:
    if weights is None:
        return np.ones(n, dtype=np.float64)
    w = _as_vector(weights, "weights", n).copy()
    bad = np.flatnonzero(w < 0.0)
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"weights[{i}] = {float(w[i])!r} is below the limit 0 (weights must be >= 0)"
        )
    return w


#: Weights below this fraction of the largest weight are treated as 0 (numerically meaningless).
WEIGHT_RATIO_FLOOR = 1e-12


def _normalised_weights(w: FloatArray) -> FloatArray:
    """``w / max(w)`` with ratios below :data:`WEIGHT_RATIO_FLOOR` set to 0.

    Scaling all weights by one positive factor does not change the minimiser, so the solver works
    on weights of order 1 whatever the caller's scale (a weight vector like (7e-63, 0, ...) would
    otherwise fall below every rank tolerance).
    """
    top = float(w.max()) if w.size else 0.0
    if top <= 0.0:
        return w.copy()
    r = w / top
    r[r < WEIGHT_RATIO_FLOOR] = 0.0
    return r


def _null_basis(A: FloatArray, live: NDArray[np.bool_]) -> FloatArray:
    """Orthonormal basis (m x k) of ``null(A[:, live])`` embedded in R^m (zero rows if dead)."""
    n, m = A.shape
    idx = np.flatnonzero(live)
    if idx.size == 0:
        return np.zeros((m, 0))
    sub = A[:, idx]
    _, s, vt = np.linalg.svd(sub, full_matrices=True)
    smax = s[0] if s.size else 0.0
    rank = int(np.sum(s > RANK_RTOL * smax)) if smax > 0.0 else 0
    basis = vt[rank:].T.copy()  # (len(idx), k)
    basis[np.abs(basis) < 1e-12] = 0.0
    if basis.shape[1]:
        q, _ = np.linalg.qr(basis)
        q[np.abs(q) < 1e-12] = 0.0
        basis = q
    out = np.zeros((m, basis.shape[1]))
    out[idx] = basis
    return np.ascontiguousarray(out)


def _pinv_table(A: FloatArray) -> FloatArray:
    """``table[mask]`` = pseudo-inverse of the columns in ``mask`` (bit i = column i), embedded
    as an (m x n) matrix with zero rows for the other columns."""
    n, m = A.shape
    table = np.zeros((1 << m, m, n))
    for mask in range(1, 1 << m):
        idx = [i for i in range(m) if mask >> i & 1]
        table[mask, idx, :] = np.linalg.pinv(A[:, idx], rcond=RANK_RTOL)
    return table


# --------------------------------------------------------------------------------------------
# numba kernel: stage 1 (BVLS) + stage 2 (least-norm tie-break)
# --------------------------------------------------------------------------------------------
@njit(cache=True)
def _kernel(
    A: FloatArray,
    sw: FloatArray,
    tau: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    table: FloatArray,
    N: FloatArray,
    max_iter: int,
) -> tuple[FloatArray, int, int]:  # pragma: no cover - compiled
    """Bounded least squares with the least-norm tie-break (module docstring) of ``A u = sw
    tau`` in ``[lo, hi]``: ``(u (m,), status, iterations)``; status 0 solved, 1 or 2 an
    iteration cap reached (stage 1, 2), 3 ``tau`` not finite (iterations: its index).
    :func:`_kernel_into` with fresh work arrays."""
    n, m = A.shape
    x = np.empty(m)
    status, iters = _kernel_into(A, sw, tau, lo, hi, table, N, max_iter, x, np.empty((2, n)),
                                 np.empty(m), np.empty((3, m), dtype=np.bool_))
    return x, status, iters


@njit(cache=True)
def _kernel_into(
    A: FloatArray,
    sw: FloatArray,
    tau: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    table: FloatArray,
    N: FloatArray,
    max_iter: int,
    x: FloatArray,
    rows: FloatArray,
    p: FloatArray,
    flags: NDArray[np.bool_],
) -> tuple[int, int]:  # pragma: no cover - compiled
    """:func:`_kernel` writing ``u`` into ``x`` (m,), N, with caller-owned work arrays (no
    allocation on the tabled, one-dimensional null-space path of every control step):
    ``rows`` (>= 2, n) float, ``p`` (m,) float, ``flags`` (3, m) bool. Returns ``(status,
    iterations)``."""
    n, m = A.shape
    b = rows[0]
    r = rows[1]
    free = flags[0]
    upper = flags[1]
    live = flags[2]
    for k in range(n):
        if not math.isfinite(tau[k]):
            for i in range(m):
                x[i] = np.nan
            return 3, k  # status 3: tau[k] not finite
        b[k] = sw[k] * tau[k]
    use_table = table.shape[0] > 0
    xmax = 0.0
    for i in range(m):
        free[i] = False
        upper[i] = False
        live[i] = False
        if hi[i] > lo[i]:
            live[i] = True
            free[i] = True
            x[i] = min(max(0.0, lo[i]), hi[i])
        else:
            x[i] = lo[i]
        xmax = max(xmax, abs(lo[i]), abs(hi[i]))
    anorm = 0.0
    for k in range(n):
        for j in range(m):
            anorm += A[k, j] * A[k, j]
    anorm = math.sqrt(anorm)
    bnorm = 0.0
    for k in range(n):
        bnorm += b[k] * b[k]
    bnorm = math.sqrt(bnorm)
    gtol = 1e-11 * anorm * (bnorm + anorm * xmax * math.sqrt(m)) + 1e-300

    status = 1
    iters = 0
    for it in range(max_iter):
        iters = it + 1
        for k in range(n):
            s = b[k]
            for j in range(m):
                s -= A[k, j] * x[j]
            r[k] = s
        # step to the least-squares optimum on the current face (min-norm step)
        for i in range(m):
            p[i] = 0.0
        if use_table:
            mask = 0
            for i in range(m):
                if free[i]:
                    mask |= 1 << i
            for i in range(m):
                if free[i]:
                    s = 0.0
                    for k in range(n):
                        s += table[mask, i, k] * r[k]
                    p[i] = s
        else:
            nf = 0
            for i in range(m):
                if free[i]:
                    nf += 1
            if nf > 0:
                idx = np.empty(nf, dtype=np.int64)
                c = 0
                for i in range(m):
                    if free[i]:
                        idx[c] = i
                        c += 1
                sub = np.empty((n, nf))
                for k in range(n):
                    for c in range(nf):
                        sub[k, c] = A[k, idx[c]]
                P = np.linalg.pinv(sub, RANK_RTOL)
                for c in range(nf):
                    s = 0.0
                    for k in range(n):
                        s += P[c, k] * r[k]
                    p[idx[c]] = s
        # ratio test
        alpha = 1.0
        blk = -1
        for i in range(m):
            if free[i]:
                if p[i] > 0.0:
                    a = (hi[i] - x[i]) / p[i]
                elif p[i] < 0.0:
                    a = (lo[i] - x[i]) / p[i]
                else:
                    continue
                if a < alpha:
                    alpha = max(a, 0.0)
                    blk = i
        for i in range(m):
            if free[i]:
                x[i] += alpha * p[i]
        if blk >= 0:
            free[blk] = False
            if p[blk] > 0.0:
                x[blk] = hi[blk]
                upper[blk] = True
            else:
                x[blk] = lo[blk]
                upper[blk] = False
            continue
        # optimal on the face: KKT multipliers of the variables held at a bound
        for k in range(n):
            s = b[k]
            for j in range(m):
                s -= A[k, j] * x[j]
            r[k] = s
        best = gtol
        jrel = -1
        bland = it >= 3 * m  # anti-cycling fallback: release the lowest violating index
        for i in range(m):
            if live[i] and not free[i]:
                g = 0.0
                for k in range(n):
                    g += A[k, i] * r[k]  # = -d/dx_i (1/2)||Ax-b||^2
                v = -g if upper[i] else g
                if v > best:
                    best = v
                    jrel = i
                    if bland:
                        break
        if jrel < 0:
            status = 0
            break
        free[jrel] = True

    # stage 2: least-norm minimiser along null(A_live)
    kdim = N.shape[1]
    if kdim == 1 and status == 0:
        # one-dimensional null space (the BlueROV2 case): clip the scalar minimiser
        c1 = 0.0
        for i in range(m):
            c1 += N[i, 0] * x[i]
        tlo = -np.inf
        thi = np.inf
        for i in range(m):
            ni = N[i, 0]
            if live[i] and ni != 0.0:
                a1 = (lo[i] - x[i]) / ni
                a2 = (hi[i] - x[i]) / ni
                if ni < 0.0:
                    a1, a2 = a2, a1
                tlo = max(tlo, a1)
                thi = min(thi, a2)
        t1 = min(max(-c1, tlo), thi)
        if tlo > 0.0 or thi < 0.0:  # x is feasible, so 0 is in [tlo, thi] up to rounding
            t1 = 0.0
        for i in range(m):
            if live[i]:
                x[i] += t1 * N[i, 0]
        iters += 1
    elif kdim > 1 and status == 0:
        c2 = np.zeros(kdim)
        for q in range(kdim):
            s = 0.0
            for i in range(m):
                s += N[i, q] * x[i]
            c2[q] = s
        z = np.zeros(kdim)
        w_idx = np.empty(m, dtype=np.int64)
        w_sgn = np.empty(m)
        in_w = np.zeros(m, dtype=np.bool_)
        nw = 0
        y = np.empty(kdim)
        p2 = np.empty(kdim)
        status = 2
        for it2 in range(max_iter):
            iters += 1
            ynorm = 0.0
            for q in range(kdim):
                y[q] = z[q] + c2[q]
                ynorm += y[q] * y[q]
            ptol = 1e-10 * (1.0 + math.sqrt(ynorm))
            dtol = 1e-2 * ptol  # rows of N have norm <= 1
            lam = np.zeros(0)
            if nw > 0:
                AW = np.empty((nw, kdim))
                for a_ in range(nw):
                    for q in range(kdim):
                        AW[a_, q] = w_sgn[a_] * N[w_idx[a_], q]
                M = AW @ AW.T
                lam = np.linalg.solve(M, AW @ y)
                corr = AW.T @ lam
                for q in range(kdim):
                    # a full working set (nw == kdim) fixes z: the step is exactly zero
                    p2[q] = 0.0 if nw == kdim else -(y[q] - corr[q])
            else:
                for q in range(kdim):
                    p2[q] = -y[q]
            pn = 0.0
            for q in range(kdim):
                pn += p2[q] * p2[q]
            pn = math.sqrt(pn)
            if pn <= ptol:
                best = ptol
                jrem = -1
                bland = it2 >= 3 * m  # anti-cycling fallback: drop the lowest thruster index
                for a_ in range(nw):
                    if lam[a_] > best and (
                        jrem < 0 or (w_idx[a_] < w_idx[jrem] if bland else lam[a_] > lam[jrem])
                    ):
                        best = best if bland else lam[a_]
                        jrem = a_
                if jrem < 0:
                    status = 0
                    break
                in_w[w_idx[jrem]] = False
                for a_ in range(jrem, nw - 1):
                    w_idx[a_] = w_idx[a_ + 1]
                    w_sgn[a_] = w_sgn[a_ + 1]
                nw -= 1
                continue
            alpha = 1.0
            blk = -1
            bsg = 0.0
            for i in range(m):
                if not live[i] or in_w[i]:
                    continue
                d = 0.0
                s = x[i]
                for q in range(kdim):
                    d += N[i, q] * p2[q]
                    s += N[i, q] * z[q]
                # rows (numerically) in the span of the working set have d ~ rounding: skip
                if d > dtol:
                    a = (hi[i] - s) / d
                    sg = 1.0
                elif d < -dtol:
                    a = (lo[i] - s) / d
                    sg = -1.0
                else:
                    continue
                if a < alpha:
                    alpha = max(a, 0.0)
                    blk = i
                    bsg = sg
            for q in range(kdim):
                z[q] += alpha * p2[q]
            if blk >= 0:
                w_idx[nw] = blk
                w_sgn[nw] = bsg
                in_w[blk] = True
                nw += 1
        for i in range(m):
            if live[i]:
                s = x[i]
                for q in range(kdim):
                    s += N[i, q] * z[q]
                x[i] = s
    # clean-up at rounding level: clip, and snap values within 1e-12 (relative) of a bound onto it
    snap = 1e-12 * (1.0 + xmax)
    for i in range(m):
        v = min(max(x[i], lo[i]), hi[i])
        if v - lo[i] <= snap:
            v = lo[i]
        elif hi[i] - v <= snap:
            v = hi[i]
        x[i] = v
    return status, iters


_EMPTY_TABLE = np.zeros((0, 1, 1))
_EMPTY_TABLE.setflags(write=False)  # same numba signature as the (read-only) tables

#: Bisection steps of the tilt-safe scaling (the demand scale is found to 2^-14).
TILT_BISECTION_STEPS: int = 14

#: How the tilt-safe allocation cuts a demand that tilts too much (``ThrustAllocator``'s
#: ``moment_priority``): the whole horizontal demand, or only the axis loading the moment.
MOMENT_PRIORITIES: tuple[str, ...] = ("uniform", "axis")


@njit(cache=True)
def _moments_ok(K, x, mlim):  # pragma: no cover - compiled
    """Roll and pitch moments of ``K x`` (rows 3, 4) within ``[-mlim[0], mlim[1]]`` and
    ``[-mlim[2], mlim[3]]`` (N m)."""
    mr = 0.0
    mp = 0.0
    for j in range(x.shape[0]):
        mr += K[3, j] * x[j]
        mp += K[4, j] * x[j]
    tol = 1.0 + 1e-9
    return (
        -mlim[0] * tol <= mr <= mlim[1] * tol and -mlim[2] * tol <= mp <= mlim[3] * tol
    )


@njit(cache=True)
def _tilt_safe_kernel(
    A, sw, tau, lo, hi, table, N, max_iter, K, mlim
):  # pragma: no cover - compiled
    """:func:`_kernel`, then, if the roll or pitch moment of the solution leaves ``mlim``
    (N m; negative and positive roll, negative and positive pitch magnitudes), the largest
    demand scale that keeps both within it: first the horizontal demand
    (X, Y, N, and the K, M rows) is scaled by ``s`` in [0, 1] with the heave demand kept; if even
    ``s = 0`` tilts too much, the heave demand is scaled too. ``tau = 0`` gives ``u = 0`` (the
    least-norm minimiser), so a safe scale always exists. Returns (x, status, iterations,
    horizontal scale, heave scale)."""
    x, status, iters = _kernel(A, sw, tau, lo, hi, table, N, max_iter)
    if status != 0 or _moments_ok(K, x, mlim):
        return x, status, iters, 1.0, 1.0
    t = tau.copy()
    best = np.zeros(x.shape[0])
    # stage 1: horizontal scale with the heave demand kept
    t[0] = 0.0
    t[1] = 0.0
    t[3] = 0.0
    t[4] = 0.0
    t[5] = 0.0
    x0, st0, it0 = _kernel(A, sw, t, lo, hi, table, N, max_iter)
    iters += it0
    zscale = 1.0
    if st0 != 0:
        return x0, st0, iters, 0.0, 1.0
    if _moments_ok(K, x0, mlim):
        lo_s = 0.0
        best[:] = x0
        hi_s = 1.0
        for _ in range(TILT_BISECTION_STEPS):
            mid = 0.5 * (lo_s + hi_s)
            for k in (0, 1, 3, 4, 5):
                t[k] = mid * tau[k]
            xm, stm, itm = _kernel(A, sw, t, lo, hi, table, N, max_iter)
            iters += itm
            if stm == 0 and _moments_ok(K, xm, mlim):
                lo_s = mid
                best[:] = xm
            else:
                hi_s = mid
        return best, 0, iters, lo_s, zscale
    # stage 2: no horizontal demand, heave scaled
    lo_s = 0.0
    hi_s = 1.0
    for _ in range(TILT_BISECTION_STEPS):
        mid = 0.5 * (lo_s + hi_s)
        t[2] = mid * tau[2]
        xm, stm, itm = _kernel(A, sw, t, lo, hi, table, N, max_iter)
        iters += itm
        if stm == 0 and _moments_ok(K, xm, mlim):
            lo_s = mid
            best[:] = xm
        else:
            hi_s = mid
    return best, 0, iters, 0.0, lo_s


@njit(cache=True)
def _moment_violations(K, x, mlim):  # pragma: no cover - compiled
    """(roll outside its limits, pitch outside its limits) of ``K x`` (see :func:`_moments_ok`)."""
    mr = 0.0
    mp = 0.0
    for j in range(x.shape[0]):
        mr += K[3, j] * x[j]
        mp += K[4, j] * x[j]
    tol = 1.0 + 1e-9
    roll_bad = not (-mlim[0] * tol <= mr <= mlim[1] * tol)
    pitch_bad = not (-mlim[2] * tol <= mp <= mlim[3] * tol)
    return roll_bad, pitch_bad


@njit(cache=True)
def _axis_bisection(
    A, sw, tau, t, lo, hi, table, N, max_iter, K, mlim, axes, best
):  # pragma: no cover - compiled
    """Largest ``s`` in [0, 1] with ``t[axes] = s tau[axes]`` (the other entries of ``t`` as
    given) whose solution keeps both moments within ``mlim``; ``t`` is left at that scale and
    ``best`` holds its solution. Returns (s, iterations), ``s = -1`` when even ``s = 0`` tilts
    too much (``t`` then at 0 on ``axes``)."""
    for k in axes:
        t[k] = 0.0
    x0, st0, iters = _kernel(A, sw, t, lo, hi, table, N, max_iter)
    if st0 != 0 or not _moments_ok(K, x0, mlim):
        return -1.0, iters
    best[:] = x0
    lo_s = 0.0
    hi_s = 1.0
    for _ in range(TILT_BISECTION_STEPS):
        mid = 0.5 * (lo_s + hi_s)
        for k in axes:
            t[k] = mid * tau[k]
        xm, stm, itm = _kernel(A, sw, t, lo, hi, table, N, max_iter)
        iters += itm
        if stm == 0 and _moments_ok(K, xm, mlim):
            lo_s = mid
            best[:] = xm
        else:
            hi_s = mid
    for k in axes:
        t[k] = lo_s * tau[k]
    return lo_s, iters


@njit(cache=True)
def _tilt_axis_kernel(
    A, sw, tau, lo, hi, table, N, max_iter, K, mlim
):  # pragma: no cover - compiled
    """Prioritised tilt safety: :func:`_kernel`, then, if the roll or pitch moment leaves
    ``mlim``, only the demand axes that load the offending moment are scaled, each by its own
    factor: surge (X, and the M demand) for pitch, sway (Y, and the K demand) for roll (the
    BlueROV2's horizontal thrusters give ``M = 0.072 X`` and ``K = -0.072 Y``), keeping heave,
    yaw and an axis that does not tilt. The pitch axis is scaled first with the roll axis at
    zero, then the roll axis with the pitch axis at its scale. If even zeroing those axes
    tilts too much, :func:`_tilt_safe_kernel`'s uniform scaling decides. Returns (x, status,
    iterations, smaller axis scale, heave scale)."""
    x, status, iters = _kernel(A, sw, tau, lo, hi, table, N, max_iter)
    if status != 0:
        return x, status, iters, 1.0, 1.0
    roll_bad, pitch_bad = _moment_violations(K, x, mlim)
    if not (roll_bad or pitch_bad):
        return x, status, iters, 1.0, 1.0
    t = tau.copy()
    best = x.copy()
    pitch_axes = np.array([0, 4])
    roll_axes = np.array([1, 3])
    s_pitch = 1.0
    s_roll = 1.0
    if pitch_bad:
        if roll_bad:
            t[1] = 0.0
            t[3] = 0.0
        s_pitch, it1 = _axis_bisection(
            A, sw, tau, t, lo, hi, table, N, max_iter, K, mlim, pitch_axes, best
        )
        iters += it1
        if s_pitch >= 0.0:
            if roll_bad:
                t[1] = tau[1]
                t[3] = tau[3]
            xr, str_, itr = _kernel(A, sw, t, lo, hi, table, N, max_iter)
            iters += itr
            if str_ == 0 and _moments_ok(K, xr, mlim):
                return xr, 0, iters, s_pitch, 1.0
            roll_bad = True
    if roll_bad and s_pitch >= 0.0:
        s_roll, it2 = _axis_bisection(
            A, sw, tau, t, lo, hi, table, N, max_iter, K, mlim, roll_axes, best
        )
        iters += it2
    if s_pitch < 0.0 or s_roll < 0.0:  # even zeroing the axis tilts too much: scale uniformly
        xu, stu, itu, hs, zs = _tilt_safe_kernel(A, sw, tau, lo, hi, table, N, max_iter, K, mlim)
        return xu, stu, iters + itu, hs, zs
    return best, 0, iters, min(s_pitch, s_roll), 1.0


def _run_kernel(
    A: FloatArray,
    sw: FloatArray,
    tau: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    table: FloatArray,
    N: FloatArray,
    tilt: tuple[FloatArray, FloatArray] | None = None,
    priority: str = "uniform",
) -> tuple[FloatArray, int]:
    m = A.shape[1]
    if tilt is None:
        x, status, iters = _kernel(A, sw, tau, lo, hi, table, N, 60 + 10 * m)
    else:
        safe = _tilt_axis_kernel if priority == "axis" else _tilt_safe_kernel
        x, status, iters, _, _ = safe(
            A, sw, tau, lo, hi, table, N, 60 + 10 * m, tilt[0], tilt[1]
        )
    if status == 3:
        raise ValueError(f"tau[{iters}] = {float(tau[iters])!r} is not finite")
    if status != 0:
        stage = "bounded least squares" if status == 1 else "least-norm tie-break"
        raise RuntimeError(
            f"thrust allocation ({stage}) did not converge in {iters} iterations; "
            f"tau={tau.tolist()}, lo={lo.tolist()}, hi={hi.tolist()}"
        )
    return x, iters


# --------------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------------
def allocation_objective(
    u: ArrayLike, tau: ArrayLike, K: ArrayLike, weights: ArrayLike | None = None
) -> float:
    """Weighted allocation error ``||W^{1/2} (K u - tau)||_2``.

    Parameters
    ----------
    u : array_like, shape (m,)
        Thrusts, N.
    tau : array_like, shape (n,)
        Demanded generalised force, N / N·m.
    K : array_like, shape (n, m)
        Thrust allocation matrix.
    weights : array_like, shape (n,), optional
        Per-DOF weights (diagonal of ``W``), default all 1.

    Returns
    -------
    float
        The (weighted) Euclidean norm of the wrench error, N / N·m mixed.
    """
    A = _as_matrix(K)
    n, m = A.shape
    w = _check_weights(weights, n)
    err = A @ _as_vector(u, "u", m) - _as_vector(tau, "tau", n)
    return float(np.linalg.norm(np.sqrt(w) * err))


def allocate(
    tau: ArrayLike,
    K: ArrayLike,
    lo: ArrayLike,
    hi: ArrayLike,
    weights: ArrayLike | None = None,
) -> FloatArray:
    """Exact bounded least-squares thrust allocation with the least-norm tie-break.

    Solves ``min ||W^{1/2}(K u - tau)||_2  s.t.  lo <= u <= hi`` exactly (finite active-set
    method) and, among all minimisers, returns the one with least ``||u||_2``.

    Parameters
    ----------
    tau : array_like, shape (n,)
        Demanded generalised force ``[X, Y, Z, K, M, N]``: N for forces, N·m for moments.
    K : array_like, shape (n, m)
        Thrust allocation matrix (column i: wrench per newton of thruster i).
    lo, hi : array_like, shape (m,)
        Thrust bounds in N, ``lo <= hi``; ``lo_i == hi_i`` fixes thruster i (a failed thruster
        has ``lo_i = hi_i = 0`` and gets exactly 0).
    weights : array_like, shape (n,), optional
        Per-DOF priority weights ``>= 0`` (the diagonal of ``W``); default all 1. A larger
        weight makes the error in that DOF more expensive.

    Returns
    -------
    ndarray, shape (m,)
        Thrust per thruster in N, within ``[lo, hi]``.

    Raises
    ------
    ValueError
        On wrong shapes, non-finite values, ``lo > hi`` or negative weights.
    RuntimeError
        If the active-set iteration fails to converge (not observed; indicates a bug).

    Notes
    -----
    This one-shot function computes pseudo-inverses on the fly; for repeated solves with the
    same ``K`` and ``weights`` use :class:`ThrustAllocator`, which gives the same result.
    """
    return ThrustAllocator(K, lo, hi, weights, precompute=False).solve(tau)


@dataclass(frozen=True)
class AllocationResult:
    """Result of one allocation.

    Attributes
    ----------
    thrust : ndarray, shape (m,)
        Thrust per thruster, N.
    demand : ndarray, shape (n,)
        Demanded generalised force, N / N·m.
    K : ndarray, shape (n, m)
        Allocation matrix used.
    lo, hi : ndarray, shape (m,)
        Bounds used, N.
    weights : ndarray, shape (n,)
        Per-DOF weights used.
    iterations : int
        Active-set iterations (both stages).
    """

    thrust: FloatArray
    demand: FloatArray
    K: FloatArray = field(repr=False)
    lo: FloatArray = field(repr=False)
    hi: FloatArray = field(repr=False)
    weights: FloatArray = field(repr=False)
    iterations: int = 0

    @property
    def achieved(self) -> FloatArray:
        """Generalised force actually produced, ``K @ thrust`` (N / N·m)."""
        return self.K @ self.thrust

    @property
    def residual(self) -> FloatArray:
        """``achieved - demand`` per DOF (N / N·m)."""
        return self.achieved - self.demand

    @property
    def error_norm(self) -> float:
        """The minimised objective ``||W^{1/2}(K u - tau)||_2``."""
        return float(np.linalg.norm(np.sqrt(self.weights) * self.residual))

    @property
    def saturated(self) -> NDArray[np.bool_]:
        """Working thrusters (``lo < hi``) sitting at one of their bounds."""
        live = self.hi > self.lo
        return live & ((self.thrust <= self.lo) | (self.thrust >= self.hi))


class ThrustAllocator:
    """Reusable exact allocator for a fixed ``K``, weights and bounds.

    Parameters
    ----------
    K : array_like, shape (n, m)
        Thrust allocation matrix.
    lo, hi : array_like, shape (m,)
        Thrust bounds in N (see :func:`allocate`).
    weights : array_like, shape (n,), optional
        Per-DOF priority weights ``>= 0``.
    precompute : bool
        Precompute the pseudo-inverse of every column subset (``2^m`` tables, only if
        ``m <= MAX_TABLE_THRUSTERS``); otherwise they are computed during each solve.

    moment_limits : 2 floats or None
        Tilt safety (rows ``[X, Y, Z, K, M, N]`` only): the largest roll and pitch moments (N m)
        a command may produce, e.g. :func:`restoring_moment_limits`. When the bounded
        least-squares solution exceeds one, the demand is scaled down (horizontal first, then
        heave; :func:`_tilt_safe_kernel`) to the largest scale that respects both, so the
        hydrostatic restoring moment can always hold the vehicle. A demand whose solution stays
        within them is solved exactly as without limits.
    moment_priority : {"uniform", "axis"}
        How a demand that tilts too much is cut: ``"uniform"`` (default) scales the whole
        horizontal demand as above; ``"axis"`` (:func:`_tilt_axis_kernel`) scales only the
        axis that loads the offending moment (surge for pitch, sway for roll) and keeps heave,
        yaw and the other horizontal axis, falling back to ``"uniform"`` when that is not
        enough.

    Notes
    -----
    The object is immutable; when faults change the bounds, call :meth:`with_bounds`, which
    reuses the precomputed tables (they depend on ``K`` and ``weights`` only).
    """

    __slots__ = ("_K", "_w", "_A", "_sw", "_lo", "_hi", "_table", "_N", "_tilt", "_priority")

    def __init__(
        self,
        K: ArrayLike,
        lo: ArrayLike,
        hi: ArrayLike,
        weights: ArrayLike | None = None,
        *,
        precompute: bool = True,
        moment_limits: ArrayLike | None = None,
        moment_priority: str = "uniform",
        _table: FloatArray | None = None,
    ) -> None:
        Km = _as_matrix(K).copy()
        n, m = Km.shape
        if moment_priority not in MOMENT_PRIORITIES:
            raise ValueError(
                f"moment_priority = {moment_priority!r} is not one of {MOMENT_PRIORITIES}"
            )
        self._priority = moment_priority
        self._tilt: tuple[FloatArray, FloatArray] | None = None
        if moment_limits is not None:
            lim = _moment_limits4(moment_limits)
            if n != 6:
                raise ValueError(f"moment_limits needs a 6-row K (X, Y, Z, K, M, N), got {n}")
            lim.setflags(write=False)
            self._tilt = (Km, lim)
        w = _check_weights(weights, n)
        lo_a, hi_a = _check_bounds(lo, hi, m)
        sw = np.sqrt(_normalised_weights(w))
        A = np.ascontiguousarray(sw[:, None] * Km)
        for arr in (Km, w, sw, A, lo_a, hi_a):
            arr.setflags(write=False)
        self._K, self._w, self._sw, self._A = Km, w, sw, A
        self._lo, self._hi = lo_a, hi_a
        if _table is not None:
            self._table = _table
        elif precompute and m <= MAX_TABLE_THRUSTERS:
            self._table = _pinv_table(A)
            self._table.setflags(write=False)
        else:
            self._table = _EMPTY_TABLE
        self._N = _null_basis(A, hi_a > lo_a)

    # -- accessors ---------------------------------------------------------------------------
    @property
    def K(self) -> FloatArray:
        """Allocation matrix (read-only)."""
        return self._K

    @property
    def weights(self) -> FloatArray:
        """Per-DOF weights (read-only)."""
        return self._w

    @property
    def lo(self) -> FloatArray:
        """Lower thrust bounds, N (read-only)."""
        return self._lo

    @property
    def hi(self) -> FloatArray:
        """Upper thrust bounds, N (read-only)."""
        return self._hi

    @property
    def n_dof(self) -> int:
        """Number of generalised-force rows of ``K``."""
        return int(self._K.shape[0])

    @property
    def n_thrusters(self) -> int:
        """Number of thrusters (columns of ``K``)."""
        return int(self._K.shape[1])

    @property
    def working(self) -> NDArray[np.bool_]:
        """Thrusters that are not fixed (``lo < hi``)."""
        return self._hi > self._lo

    @property
    def null_space_dim(self) -> int:
        """Dimension of ``null(W^{1/2} K_working)``: the freedom the tie-break resolves."""
        return int(self._N.shape[1])

    def with_bounds(self, lo: ArrayLike, hi: ArrayLike) -> ThrustAllocator:
        """A new allocator with other bounds (e.g. after a fault), sharing the precomputation."""
        return ThrustAllocator(
            self._K, lo, hi, self._w, _table=self._table, moment_limits=self.moment_limits,
            moment_priority=self._priority,
        )

    @property
    def moment_limits(self) -> FloatArray | None:
        """Moment limits (N m) of the tilt-safe mode, or None: magnitudes of negative and
        positive roll, negative and positive pitch (4,)."""
        return None if self._tilt is None else self._tilt[1]

    def solve_within(self, tau: ArrayLike, moment_limits: FloatArray) -> FloatArray:
        """:meth:`solve` with these moment limits (4,), N m (negative/positive roll,
        negative/positive pitch magnitudes, each >= 0) for this solve only, e.g. limits a
        tilt feedback narrows as the vehicle leans (:class:`~aquachat.vehicle.sim.TrackingTask`)."""
        t = np.array(tau, dtype=np.float64)
        if t.shape != (6,) or self._K.shape[0] != 6:
            raise ValueError(f"solve_within needs a 6-row K and tau of shape (6,), got {t.shape}")
        return _run_kernel(
            self._A, self._sw, t, self._lo, self._hi, self._table, self._N, (self._K,
                                                                           moment_limits),
            self._priority,
        )[0]

    # -- solving -----------------------------------------------------------------------------
    def _solve(self, tau: ArrayLike) -> tuple[FloatArray, int]:
        t = np.array(tau, dtype=np.float64)  # fresh C-contiguous copy: one numba signature
        if t.shape != (self._K.shape[0],):
            raise ValueError(f"tau must have shape ({self._K.shape[0]},), got {t.shape}")
        # _run_kernel also rejects a non-finite tau (checked inside the kernel)
        return _run_kernel(
            self._A, self._sw, t, self._lo, self._hi, self._table, self._N, self._tilt,
            self._priority,
        )

    def solve(self, tau: ArrayLike) -> FloatArray:
        """Thrusts (N, shape (m,)) for the demanded generalised force ``tau`` (N / N·m).

        See :func:`allocate` for the problem solved and the tie-break.
        """
        return self._solve(tau)[0]

    def solve_result(self, tau: ArrayLike) -> AllocationResult:
        """Like :meth:`solve` but returns an :class:`AllocationResult`."""
        u, iters = self._solve(tau)
        return AllocationResult(
            thrust=u,
            demand=np.asarray(tau, dtype=np.float64).copy(),
            K=self._K,
            lo=self._lo,
            hi=self._hi,
            weights=self._w,
            iterations=iters,
        )


def _moment_limits4(limits: ArrayLike) -> FloatArray:
    """(roll, pitch) or (-roll, +roll, -pitch, +pitch) magnitudes, N m, as 4 floats >= 0."""
    a = np.asarray(limits, dtype=np.float64)
    if a.shape == (2,):
        a = np.array([a[0], a[0], a[1], a[1]])
    if a.shape != (4,) or not np.all(np.isfinite(a)) or np.any(a < 0.0):
        raise ValueError(
            f"moment_limits must be 2 or 4 finite numbers >= 0 (N m), got {np.asarray(limits)!r}"
        )
    return np.ascontiguousarray(a.copy())


def restoring_moment_limits(
    z_g: float, weight: float, max_tilt_rad: float, margin: float = 1.0
) -> tuple[float, float]:
    """Roll and pitch moments (N m) the hydrostatic restoring moment holds at a tilt.

    A moment ``M`` is held at the pitch ``theta`` with ``z_g W sin(theta) = M`` (Fossen's
    ``g(eta)`` for a CG ``z_g`` below the centre of buoyancy), so commanding at most
    ``margin * z_g W sin(max_tilt)`` keeps the steady tilt below ``max_tilt``.

    Parameters
    ----------
    z_g : float
        CG below the centre of buoyancy, m (> 0).
    weight : float
        W, N.
    max_tilt_rad : float
        Largest steady roll or pitch, rad, in (0, pi/2).
    margin : float
        Factor <= 1 for the model's uncertainty in ``z_g W`` (e.g. 0.7 for +-30 %).
    """
    if not (z_g > 0.0 and weight > 0.0 and 0.0 < max_tilt_rad < math.pi / 2 and margin > 0.0):
        raise ValueError(
            f"need z_g > 0, weight > 0, 0 < max_tilt_rad < pi/2, margin > 0; got {z_g!r}, "
            f"{weight!r}, {max_tilt_rad!r}, {margin!r}"
        )
    m = margin * z_g * weight * math.sin(max_tilt_rad)
    return (m, m)


def pseudo_inverse_clip(
    tau: ArrayLike,
    K: ArrayLike,
    lo: ArrayLike,
    hi: ArrayLike,
    *,
    fault_aware: bool = False,
) -> FloatArray:
    """Baseline allocation: ``clip(pinv(K) @ tau, lo, hi)`` (what UUV Simulator does).

    Parameters
    ----------
    tau : array_like, shape (n,)
        Demanded generalised force, N / N·m.
    K : array_like, shape (n, m)
        Allocation matrix.
    lo, hi : array_like, shape (m,)
        Thrust bounds, N.
    fault_aware : bool
        If True, the columns of fixed thrusters (``lo == hi``) are zeroed before the
        pseudo-inverse (redistributing to the working ones); if False (UUV Simulator), the
        healthy-vehicle pseudo-inverse is used and failed thrusters are simply clipped.

    Returns
    -------
    ndarray, shape (m,)
        Thrusts in N, within the bounds; in general **not** the optimum of the bounded problem.
    """
    A = _as_matrix(K)
    n, m = A.shape
    t = _as_vector(tau, "tau", n)
    lo_a, hi_a = _check_bounds(lo, hi, m)
    if fault_aware:
        A = A * (hi_a > lo_a)[None, :]
    return np.clip(np.linalg.pinv(A, rcond=RANK_RTOL) @ t, lo_a, hi_a)


def max_wrench_per_dof(
    K: ArrayLike,
    lo: ArrayLike,
    hi: ArrayLike,
    dofs: tuple[int, ...] = (0, 1, 2, 5),
) -> dict[str, tuple[float, float]]:
    """Attainable range of each controlled DOF alone, by linear programming.

    For each ``j`` in ``dofs`` this returns ``(min, max)`` of ``(K u)_j`` over all ``u`` with
    ``lo <= u <= hi`` and ``(K u)_i = 0`` for every *other* DOF ``i`` in ``dofs``. The DOFs not
    in ``dofs`` (by default roll and pitch, rows 3 and 4) are left free: they are assumed to be
    passively stabilised (BlueROV2 metacentric restoring) and may take any value. E.g. the
    ``"surge"`` entry is the largest pure-surge force (N) in each direction the vehicle can
    produce while its sway force, heave force and yaw moment stay exactly zero.

    Parameters
    ----------
    K : array_like, shape (n, m)
        Allocation matrix.
    lo, hi : array_like, shape (m,)
        Thrust bounds, N.
    dofs : tuple of int
        Row indices of the controlled DOFs (default surge, sway, heave, yaw).

    Returns
    -------
    dict
        ``{name: (min, max)}`` in N (forces) or N·m (moments), ``min <= 0 <= max`` when
        ``lo <= 0 <= hi``; names from :data:`~aquachat.vehicle.thruster_config.DOF_NAMES` for a
        6-row ``K``, else ``"dof<j>"``. An uncontrollable DOF gives ``(0.0, 0.0)``. If no ``u``
        in the box keeps the other DOFs at zero (only possible when 0 is outside some
        ``[lo_i, hi_i]``) the entry is ``(nan, nan)``.

    Raises
    ------
    ValueError
        On bad shapes, non-finite values, ``lo > hi``, or ``dofs`` out of range / repeated.
    """
    A = _as_matrix(K)
    n, m = A.shape
    lo_a, hi_a = _check_bounds(lo, hi, m)
    dof_list = [int(j) for j in dofs]
    for j in dof_list:
        if not 0 <= j < n:
            raise ValueError(f"dof index {j} is outside the limit 0..{n - 1}")
    if len(set(dof_list)) != len(dof_list):
        raise ValueError(f"dofs must not repeat, got {tuple(dof_list)}")
    names = DOF_NAMES if n == len(DOF_NAMES) else tuple(f"dof{j}" for j in range(n))
    bounds = list(zip(lo_a.tolist(), hi_a.tolist(), strict=True))
    out: dict[str, tuple[float, float]] = {}
    for j in dof_list:
        others = [i for i in dof_list if i != j]
        a_eq = A[others] if others else None
        b_eq = np.zeros(len(others)) if others else None
        ext: list[float] = []
        for sign in (1.0, -1.0):  # minimise then maximise
            res = linprog(sign * A[j], A_eq=a_eq, b_eq=b_eq, bounds=bounds, method="highs")
            ext.append(float(sign * res.fun) if res.status == 0 else float("nan"))
        lo_j, hi_j = ext
        # the LP optimum is exact to solver tolerance; remove -0.0 and 1e-15-scale noise
        scale = 1e-9 * (1.0 + float(np.abs(A).sum() * max(np.abs(lo_a).max(), hi_a.max())))
        lo_j = 0.0 if abs(lo_j) < scale else lo_j
        hi_j = 0.0 if abs(hi_j) < scale else hi_j
        out[names[j]] = (lo_j, hi_j)
    return out
