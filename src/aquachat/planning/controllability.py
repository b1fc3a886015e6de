"""Controllability of a (possibly faulty) ROV: RULES.md hard rule 6 and the attainable wrench.

An ROV is *capable* when the rows X, Y, Z, N (surge, sway, heave, yaw) of its thruster
configuration matrix ``K`` (6 x m, rows X, Y, Z, K, M, N, column ``i`` the generalised force of
+1 N of thruster ``i + 1``), restricted to the columns of its *working* thrusters (health
``d_i > 0``), have rank 4. Roll and pitch (rows K, M) are not controlled: the BlueROV2 is
passively stable in both (metacentric restoring moment), so they are left free everywhere here.

Numerical tolerance of the rank test
------------------------------------
The rank is the number of singular values of the restricted 4 x m matrix above
``RANK_RTOL * sigma_max`` with ``RANK_RTOL = 1e-9``. For the paper's BlueROV2 ``K`` the smallest
non-zero singular value of any column subset is 0.238 and the "zero" ones are below 1e-15, so
the verdict is insensitive to the tolerance over twelve orders of magnitude. Columns are used
unscaled: a positive health factor scales a column and cannot change the rank.

Lost DOFs
---------
A controlled DOF ``j`` is *lost* when no combination of working-thruster thrusts produces a
generalised force with a non-zero component ``j`` while the other three controlled components
are exactly zero, i.e. when the unit vector ``e_j`` of the 4-D controlled space is not in the
column space of the restricted matrix (projection residual above ``RANK_RTOL``). Whenever every
working thruster can push both ways (``lo_i < 0 < hi_i``, true for the T200 limits scaled by
``d_i > 0``), this is the same as the attainable range of DOF ``j`` below being ``(0, 0)``.
The verdict does not depend on the thrust limits; the attainable ranges do.

Attainable wrench
-----------------
For each controlled DOF ``j`` the range ``(min, max)`` of ``(K u)_j`` over thrusts ``u`` with
``lo <= u <= hi`` and ``(K u)_i = 0`` for the other controlled DOFs ``i``; roll and pitch are
free. Default limits are the T200's (+51.4 N forward, -39.9 N reverse) scaled by health. The
linear programs are solved by :func:`aquachat.vehicle.allocation.max_wrench_per_dof`
(``scipy.optimize.linprog``, HiGHS), which is imported only when a report is requested.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aquachat.vehicle.thruster_config import (
    DOF_NAMES,
    T200_MAX_FORWARD_N,
    T200_MAX_REVERSE_N,
    check_health,
    thrust_bounds,
)

__all__ = [
    "CONTROLLED_DOFS",
    "CONTROLLED_DOF_NAMES",
    "RANK_RTOL",
    "ControllabilityReport",
    "controllability_report",
    "controlled_rank",
    "is_capable",
    "lost_dofs",
]

#: Row indices of K of the controlled DOFs: surge X, sway Y, heave Z, yaw N.
CONTROLLED_DOFS: tuple[int, ...] = (0, 1, 2, 5)
#: Names of the controlled DOFs, in the order of :data:`CONTROLLED_DOFS`.
CONTROLLED_DOF_NAMES: tuple[str, ...] = tuple(DOF_NAMES[j] for j in CONTROLLED_DOFS)
#: Relative singular-value tolerance of the rank test (see the module docstring).
RANK_RTOL: float = 1e-9

_UNITS = {"surge": "N", "sway": "N", "heave": "N", "roll": "N·m", "pitch": "N·m", "yaw": "N·m"}


def _check_inputs(
    K: ArrayLike, health: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    A = np.asarray(K, dtype=np.float64)
    if A.ndim != 2 or A.shape[0] != 6 or A.shape[1] == 0:
        raise ValueError(f"K must be a 6 x m matrix (rows X, Y, Z, K, M, N), got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError("K must be finite, got a non-finite entry")
    return A, check_health(health, A.shape[1])


def _svd_rank(A: NDArray[np.float64]) -> tuple[int, NDArray[np.float64]]:
    """Rank and the orthonormal basis (columns) of the column space of ``A``."""
    if A.shape[1] == 0:
        return 0, np.zeros((A.shape[0], 0))
    U, s, _ = np.linalg.svd(A, full_matrices=False)
    if s.size == 0 or s[0] == 0.0:
        return 0, np.zeros((A.shape[0], 0))
    r = int(np.count_nonzero(s > RANK_RTOL * s[0]))
    return r, U[:, :r]


@lru_cache(maxsize=256)
def _rank_cached(k_bytes: bytes, m: int, working: tuple[bool, ...]) -> tuple[int, tuple[int, ...]]:
    A = np.frombuffer(k_bytes, dtype=np.float64).reshape(6, m)
    Ac = A[list(CONTROLLED_DOFS)][:, np.array(working, dtype=bool)]
    r, U = _svd_rank(Ac)
    lost: list[int] = []
    for k in range(len(CONTROLLED_DOFS)):
        e = np.zeros(len(CONTROLLED_DOFS))
        e[k] = 1.0
        resid = e - U @ (U.T @ e) if U.shape[1] else e
        if float(np.linalg.norm(resid)) > RANK_RTOL:
            lost.append(k)
    return r, tuple(lost)


def _analyse(K: ArrayLike, health: ArrayLike) -> tuple[int, tuple[int, ...]]:
    A, d = _check_inputs(K, health)
    working = tuple(bool(x > 0.0) for x in d)
    return _rank_cached(np.ascontiguousarray(A).tobytes(), A.shape[1], working)


def controlled_rank(K: ArrayLike, health: ArrayLike) -> int:
    """Rank of rows X, Y, Z, N of ``K`` restricted to thrusters with ``health > 0``.

    Parameters
    ----------
    K : array_like, shape (6, m)
        Thruster configuration matrix, rows X, Y, Z, K, M, N (N or N·m per N of thrust).
    health : array_like, shape (m,)
        Health factors ``d_i`` in ``[0, 1]``; 0 = failed.

    Returns
    -------
    int
        0..4.

    Raises
    ------
    ValueError
        Bad shapes, non-finite values or health outside ``[0, 1]``.
    """
    return _analyse(K, health)[0]


def is_capable(K: ArrayLike, health: ArrayLike) -> bool:
    """Whether surge, sway, heave and yaw are all controllable (RULES.md rule 6).

    ``True`` iff :func:`controlled_rank` is 4 (tolerance :data:`RANK_RTOL`, relative to the
    largest singular value). Parameters and errors as :func:`controlled_rank`.
    """
    return _analyse(K, health)[0] == len(CONTROLLED_DOFS)


def lost_dofs(K: ArrayLike, health: ArrayLike) -> tuple[str, ...]:
    """Names of the controlled DOFs that cannot be produced alone (see the module docstring).

    Parameters and errors as :func:`controlled_rank`. Empty when the ROV is capable.
    """
    return tuple(CONTROLLED_DOF_NAMES[k] for k in _analyse(K, health)[1])


@dataclass(frozen=True)
class ControllabilityReport:
    """What a thruster configuration can still do.

    Attributes
    ----------
    rank : int
        Rank of rows X, Y, Z, N of ``K`` restricted to the working thrusters (0..4).
    rank_all : int
        Rank of all six rows restricted to the working thrusters (the healthy BlueROV2: 5).
    capable : bool
        ``rank == 4``.
    working_thrusters, failed_thrusters : tuple of int
        1-based thruster numbers with health > 0 / health 0.
    lost : tuple of str
        Controlled DOFs that cannot be produced alone (``"surge"``, ``"sway"``, ``"heave"``,
        ``"yaw"``), in that order.
    attainable : dict
        DOF name -> ``(min, max)`` of the pure force (N, surge/sway/heave) or moment (N·m, yaw)
        with the other controlled DOFs held at zero and roll/pitch free, under ``lo <= u <= hi``.
    lo, hi : tuple of float
        The thrust bounds used (N).
    """

    rank: int
    rank_all: int
    capable: bool
    working_thrusters: tuple[int, ...]
    failed_thrusters: tuple[int, ...]
    lost: tuple[str, ...]
    attainable: dict[str, tuple[float, float]]
    lo: tuple[float, ...]
    hi: tuple[float, ...]

    def range_of(self, dof: str) -> tuple[float, float]:
        """``(min, max)`` of one controlled DOF by name; ``KeyError`` naming the known ones."""
        if dof not in self.attainable:
            raise KeyError(f"unknown DOF {dof!r}; known: {', '.join(self.attainable)}")
        return self.attainable[dof]

    def to_text(self, name: str | None = None) -> str:
        """One line for humans, e.g. ``ROV1: capable (rank 4); surge -56.4..+72.7 N, ...``."""
        head = f"{name}: " if name else ""
        if self.capable:
            state = f"capable (rank {self.rank})"
        else:
            lost = ", ".join(self.lost) if self.lost else "none alone"
            state = f"NOT capable (rank {self.rank} < 4; lost {lost})"
        if self.failed_thrusters:
            state += "; failed thrusters " + ", ".join(str(t) for t in self.failed_thrusters)
        parts = []
        for dof, (lo, hi) in self.attainable.items():
            unit = _UNITS.get(dof, "")
            parts.append(f"{dof} {lo:+.1f}..{hi:+.1f} {unit}".rstrip())
        return f"{head}{state}; " + ", ".join(parts)

    def to_dict(self) -> dict[str, object]:
        """Plain-data form (JSON-ready; an infeasible range is written as ``null``)."""

        def num(v: float) -> float | None:
            return float(v) if np.isfinite(v) else None

        return {
            "rank": self.rank,
            "rank_all": self.rank_all,
            "capable": self.capable,
            "working_thrusters": list(self.working_thrusters),
            "failed_thrusters": list(self.failed_thrusters),
            "lost": list(self.lost),
            "attainable": {k: [num(a), num(b)] for k, (a, b) in self.attainable.items()},
        }


def controllability_report(
    K: ArrayLike,
    health: ArrayLike,
    lo: ArrayLike | None = None,
    hi: ArrayLike | None = None,
) -> ControllabilityReport:
    """Rank test, lost DOFs and attainable force/moment per controlled DOF.

    Parameters
    ----------
    K : array_like, shape (6, m)
        Thruster configuration matrix, rows X, Y, Z, K, M, N.
    health : array_like, shape (m,)
        Health factors in ``[0, 1]`` (0 = failed).
    lo, hi : array_like, shape (m,), optional
        Thrust bounds in N. Default: ``-39.9 d_i`` and ``+51.4 d_i`` (T200 at 16 V scaled by
        health). Given bounds are used as they are, except that a failed thruster
        (``d_i = 0``) is always held at 0.

    Returns
    -------
    ControllabilityReport

    Raises
    ------
    ValueError
        Bad shapes, non-finite values, health outside ``[0, 1]``, only one of ``lo``/``hi``
        given, or ``lo > hi``.
    """
    A, d = _check_inputs(K, health)
    m = A.shape[1]
    if (lo is None) != (hi is None):
        raise ValueError("lo and hi must be given together (or neither)")
    if lo is None or hi is None:
        lo_a, hi_a = thrust_bounds(d, T200_MAX_FORWARD_N, T200_MAX_REVERSE_N)
    else:
        lo_a = np.asarray(lo, dtype=np.float64).copy()
        hi_a = np.asarray(hi, dtype=np.float64).copy()
        for nm, v in (("lo", lo_a), ("hi", hi_a)):
            if v.shape != (m,):
                raise ValueError(f"{nm} must have shape ({m},), got {v.shape}")
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{nm} must be finite, got {v.tolist()}")
        bad = np.flatnonzero(lo_a > hi_a)
        if bad.size:
            i = int(bad[0])
            raise ValueError(
                f"lo[{i}] = {float(lo_a[i])!r} exceeds the limit hi[{i}] = {float(hi_a[i])!r}"
            )
        lo_a[d == 0.0] = 0.0
        hi_a[d == 0.0] = 0.0
    rank, lost_idx = _analyse(A, d)
    working = d > 0.0
    _, basis_all = _svd_rank(A[:, working])
    from aquachat.vehicle.allocation import max_wrench_per_dof  # heavy (numba): lazy

    ranges = max_wrench_per_dof(A, lo_a, hi_a, CONTROLLED_DOFS)
    return ControllabilityReport(
        rank=rank,
        rank_all=int(basis_all.shape[1]),
        capable=rank == len(CONTROLLED_DOFS),
        working_thrusters=tuple(int(i) + 1 for i in np.flatnonzero(working)),
        failed_thrusters=tuple(int(i) + 1 for i in np.flatnonzero(~working)),
        lost=tuple(CONTROLLED_DOF_NAMES[k] for k in lost_idx),
        attainable={name: ranges[name] for name in CONTROLLED_DOF_NAMES},
        lo=tuple(float(v) for v in lo_a),
        hi=tuple(float(v) for v in hi_a),
    )
