"""BlueROV2 thruster configuration: allocation matrix, T200 limits and health-scaled bounds.

Conventions
-----------
Generalised force ``tau = K @ u`` with ``tau = [X, Y, Z, K, M, N]`` (body frame, forces in N,
moments in N·m; rows in that order) and ``u = [T_1, ..., T_6]`` the thrust of each thruster in N.

Sign convention of a thruster (documented assumption, the paper does not state it): column ``i``
of ``K`` is the generalised force produced by **+1 N** of thrust of thruster ``i`` in its own
*positive* direction, and the positive direction is the T200's **forward** (stronger) direction.
Hence thruster ``i`` can produce ``u_i`` in ``[-T200_MAX_REVERSE_N, +T200_MAX_FORWARD_N]``
(``-39.9 N`` to ``+51.4 N`` at 16 V), and a degraded thruster with health factor ``d_i`` in
``[0, 1]`` the interval ``[-39.9 d_i, 51.4 d_i]`` (paper: ``u_min d <= u <= u_max d``).
``d_i = 0`` (a failed thruster) gives ``lo_i = hi_i = 0``.

Thruster numbering is 1-based in user-facing text (``"Faulty Thrusters: 2, 5"``) and 0-based in
arrays (thruster 2 is column 1).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "check_health",
    "BLUEROV2_K",
    "DOF_NAMES",
    "N_THRUSTERS",
    "T200_MAX_FORWARD_N",
    "T200_MAX_REVERSE_N",
    "health_from_faults",
    "thrust_bounds",
]

#: Maximum forward thrust of a Blue Robotics T200 at 16 V, in N (positive direction).
T200_MAX_FORWARD_N: float = 51.4
#: Maximum reverse thrust magnitude of a T200 at 16 V, in N (so ``u_min = -39.9 N``).
T200_MAX_REVERSE_N: float = 39.9
#: Number of thrusters of the (heavy-less) BlueROV2 configuration of the paper.
N_THRUSTERS: int = 6
#: Names of the six generalised-force rows of ``K`` (X, Y, Z, K, M, N).
DOF_NAMES: tuple[str, ...] = ("surge", "sway", "heave", "roll", "pitch", "yaw")


def _readonly(a: NDArray[np.float64]) -> NDArray[np.float64]:
    a.setflags(write=False)
    return a


#: The paper's BlueROV2 thrust allocation matrix (6 x 6, rows X, Y, Z, K, M, N; column i is the
#: wrench per newton of thruster i+1). Thrusters 1-4 are the horizontal vectored ones, 5-6 the
#: vertical ones. Rank 5: ``u = [1, 1, 1, 1, 0, 0]`` lies in its null space. Read-only.
BLUEROV2_K: NDArray[np.float64] = _readonly(
    np.array(
        [
            [0.707, 0.707, -0.707, -0.707, 0.0, 0.0],
            [-0.707, 0.707, -0.707, 0.707, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 1.0, 1.0],
            [0.051, -0.051, 0.051, -0.051, 0.111, -0.111],
            [0.051, 0.051, -0.051, -0.051, 0.002, -0.002],
            [-0.167, 0.167, 0.175, -0.175, 0.0, 0.0],
        ],
        dtype=np.float64,
    )
)


def check_health(health: ArrayLike, n: int | None = None) -> NDArray[np.float64]:
    """Health factors as a float array, validated: 1-D, non-empty (``n`` entries when given),
    finite, each in ``[0, 1]``.

    Raises
    ------
    ValueError
        Naming the entry, its value and the limit.
    """
    d = np.asarray(health, dtype=np.float64)
    if d.ndim != 1 or d.size == 0:
        raise ValueError(f"health must be a non-empty 1-D array, got shape {d.shape}")
    if n is not None and d.shape != (n,):
        raise ValueError(f"health must have one factor per thruster, shape ({n},), got {d.shape}")
    if not np.all(np.isfinite(d)):
        raise ValueError(f"health must be finite, got {d.tolist()}")
    bad = np.flatnonzero((d < 0.0) | (d > 1.0))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"health[{i}] = {float(d[i])!r} is outside the limit [0, 1]")
    return d


def thrust_bounds(
    health: ArrayLike,
    max_forward_n: float = T200_MAX_FORWARD_N,
    max_reverse_n: float = T200_MAX_REVERSE_N,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-thruster thrust bounds scaled by health factors.

    Parameters
    ----------
    health : array_like, shape (m,)
        Health factor ``d_i`` in ``[0, 1]`` of each thruster (1 = healthy, 0 = failed).
    max_forward_n : float
        Maximum thrust in the thruster's positive direction, N (default T200 at 16 V, 51.4 N).
    max_reverse_n : float
        Maximum thrust magnitude in the negative direction, N (default 39.9 N).

    Returns
    -------
    lo, hi : ndarray, shape (m,)
        ``lo = -max_reverse_n * d`` and ``hi = max_forward_n * d`` in N; a failed thruster has
        ``lo = hi = 0`` exactly.

    Raises
    ------
    ValueError
        If ``health`` is not a non-empty 1-D finite array with values in ``[0, 1]``, or a limit is
        not finite and positive.
    """
    d = check_health(health)
    for name, v in (("max_forward_n", max_forward_n), ("max_reverse_n", max_reverse_n)):
        if not (np.isfinite(v) and v > 0.0):
            raise ValueError(f"{name} = {v!r} must be finite and > 0")
    lo = -float(max_reverse_n) * d
    hi = float(max_forward_n) * d
    lo[d == 0.0] = 0.0  # avoid -0.0
    return lo, hi


def health_from_faults(
    faulty: Iterable[int], n_thrusters: int = N_THRUSTERS
) -> NDArray[np.float64]:
    """Health vector with the given (1-based) thrusters failed and the others healthy.

    Parameters
    ----------
    faulty : iterable of int
        1-based thruster numbers that have failed (e.g. ``(2, 5)`` for the paper's F2,5).
    n_thrusters : int
        Number of thrusters.

    Returns
    -------
    ndarray, shape (n_thrusters,)
        1.0 for working thrusters, 0.0 for failed ones.

    Raises
    ------
    ValueError
        If a thruster number is outside ``1..n_thrusters``.
    """
    d = np.ones(n_thrusters, dtype=np.float64)
    for t in faulty:
        ti = int(t)
        if ti != t or not 1 <= ti <= n_thrusters:
            raise ValueError(f"faulty thruster number {t!r} is outside the limit 1..{n_thrusters}")
        d[ti - 1] = 0.0
    return d
