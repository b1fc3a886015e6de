"""A route-based lower bound (m) on the total travel of any plan with the fleet's least number
of dockings: the linear programme of a set partitioning into *trips* (issue 14, item 2).

Every plan of count mode (``move_cost_per_m == 0``) cuts into trips at its fixed points: each
ROV flies one *start trip* from its start through at most ``k0_r`` cages (its start charge) to a
station, and every intermediate docking begins a *station trip* through at most ``Q``
(inspections per charge) cages to a station; the plan's length is the sum of its trips'
lengths and it has as many station trips as intermediate dockings. The LP chooses trips
(columns) so that

- every cage is covered exactly once,
- every ROV makes exactly one start trip (possibly with no cage: straight to a station, or
  staying at its station),
- the number of station trips equals the fleet's least dockings ``D``
  (:func:`~aquachat.planning.exact.bounds.least_dockings`, exact when every ROV may inspect
  every cage; at least ``D`` when dockings are not minimised first),

at the least sum of trip costs, each a lower bound of the trip's length: the least over the
cages' orders of the larger of (a) the planner's lower-bound legs, each at its least over the
helix directions and stations, and (b) the *turning bound* (:class:`_Turning`: one point per
circle must be both where the ROV arrives and where it leaves, which the leg bounds ignore).
All columns are enumerated (``O(n^Q)``; with ``Q <= 3`` about 21,000 cage sets at 50
cages), so the LP optimum is a valid bound of the integer problem, whose optimum bounds
every plan. Solved by HiGHS (:func:`scipy.optimize.linprog`, dual simplex). Station capacity
at the end, rule 4 and the exact battery bookkeeping beyond counts are relaxed.

It applies when every inspecting ROV may inspect every cage, no cage is assigned, and
``Q <= 3``; otherwise :func:`trip_bound` returns ``-inf`` (no bound).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import OptimizeResult, linprog
from scipy.sparse import csc_matrix

from aquachat.planning.exact.bounds import least_dockings
from aquachat.planning.exact.problem import Problem

__all__ = [
    "MAX_TRIP_CAGES",
    "MAX_TRIP_COLUMNS",
    "TripPool",
    "solve_pool_lp",
    "trip_bound",
    "trip_columns",
    "trip_pool",
]

#: Largest charge (inspections per trip) for which the trips are enumerated.
MAX_TRIP_CAGES = 3
#: Most LP columns (trips) enumerated; beyond, :func:`trip_bound` gives no bound.
MAX_TRIP_COLUMNS = 400_000


def trip_columns(n_cages: int, n_rovs: int, charge: int) -> int:
    """Columns the trip LP would have: cage sets of at most ``charge`` cages, once for the
    station trips and once per ROV start (an upper estimate)."""
    sets = sum(math.comb(n_cages, k) for k in range(1, min(charge, n_cages) + 1))
    return sets * (1 + n_rovs) + n_rovs


def _direction_free(P: Problem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``cage_cage[i, j]``, ``station_cage[s, j]``, ``cage_station[i, s]``: lower-bound legs
    (m) at their least over the helix directions."""
    n, ns = P.n_cages, P.n_stations
    legs = P.legs
    cc = np.array([[min(legs.cage_cage[i][di][j][dj] for di in (0, 1) for dj in (0, 1))
                    if i != j else math.inf for j in range(n)] for i in range(n)])
    sc = np.array([[min(legs.station_cage[s][j]) for j in range(n)] for s in range(ns)])
    cs = np.array([[min(legs.cage_station[i][0][s], legs.cage_station[i][1][s])
                    for s in range(ns)] for i in range(n)])
    return cc.reshape(n, n), sc.reshape(ns, n), cs.reshape(n, ns)


@dataclass(frozen=True)
class _Turning:
    """Horizontal *node terms* of the turning bound for one kind of trip start ``X`` (an ROV
    start, or any station) and the end ``Y`` (any station), m.

    A trip's horizontal length through points ``q_t`` on its circles is at least half the sum,
    over its nodes, of the distances from the node's point to the previous and to the next
    node's set (each leg ``|q_t - q_t+1|`` is at least the distance from either end to the
    other end's set); for a circle node that is at least ``h = min_p (d(p, S_prev) + d(p,
    S_next))`` over the points ``p`` of its circle (a 256-point grid, less its Lipschitz
    margin ``r * 2 pi / 256``), for a fixed end the exact point-circle distance.

    Attributes
    ----------
    d_start, d_end : numpy.ndarray
        ``[j]``: distance from ``X`` / ``Y`` to circle ``j``.
    h_start : numpy.ndarray
        ``[j, k]``: ``h`` at circle ``j`` between ``X`` and circle ``k``.
    h_end : numpy.ndarray
        ``[i, j]``: ``h`` at circle ``j`` between circle ``i`` and ``Y``.
    h_single : numpy.ndarray
        ``[j]``: ``h`` at circle ``j`` between ``X`` and ``Y``.
    h_mid : numpy.ndarray
        ``[i, j, k]``: ``h`` at circle ``j`` between circles ``i`` and ``k``.
    """

    d_start: np.ndarray
    d_end: np.ndarray
    h_start: np.ndarray
    h_end: np.ndarray
    h_single: np.ndarray
    h_mid: np.ndarray


_GRID = 256


def _circle_points(P: Problem) -> np.ndarray:
    """``[j, g, 2]``: grid points on the inspection circles (m)."""
    th = np.linspace(-math.pi, math.pi, _GRID, endpoint=False)
    c = np.asarray(P.cage_xy, dtype=float).reshape(P.n_cages, 1, 2)
    ring = np.stack([np.cos(th), np.sin(th)], axis=1).reshape(1, _GRID, 2)
    return c + P.standoff_m * ring


def _turning_tables(P: Problem, pts: np.ndarray, start_xy: np.ndarray | None,
                    h_mid: np.ndarray, d_circ: np.ndarray) -> _Turning:
    """:class:`_Turning` for a start at ``start_xy`` (None: any station)."""
    r = P.standoff_m
    margin = r * 2.0 * math.pi / _GRID
    centres = np.asarray(P.cage_xy, dtype=float)
    stations = np.asarray(P.station_xy, dtype=float).reshape(P.n_stations, 2)
    # [j, g]: distance of each grid point to the end (any station) and to the start
    to_st = np.linalg.norm(pts[:, :, None, :] - stations[None, None, :, :], axis=3).min(axis=2)
    if start_xy is None:
        to_x = to_st
        d_start = np.abs(np.linalg.norm(centres[:, None, :] - stations[None, :, :], axis=2)
                         - r).min(axis=1)
    else:
        to_x = np.linalg.norm(pts - start_xy.reshape(1, 1, 2), axis=2)
        d_start = np.abs(np.linalg.norm(centres - start_xy.reshape(1, 2), axis=1) - r)
    d_end = np.abs(np.linalg.norm(centres[:, None, :] - stations[None, :, :], axis=2)
                   - r).min(axis=1)
    # d_circ[i, j, g]: distance from grid point g of circle j to circle i
    h_start = (to_x[:, None, :] + d_circ.transpose(1, 0, 2)).min(axis=2) - margin
    h_end = (d_circ + to_st[None, :, :]).min(axis=2) - margin
    h_single = (to_x + to_st).min(axis=1) - margin
    return _Turning(d_start, d_end, np.maximum(h_start, 0.0), np.maximum(h_end, 0.0),
                    np.maximum(h_single, 0.0), h_mid)


def _mid_tables(P: Problem, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``h_mid[i, j, k]`` and ``d_circ[i, j, g]`` (:class:`_Turning`)."""
    r = P.standoff_m
    n = P.n_cages
    centres = np.asarray(P.cage_xy, dtype=float)
    d_circ = np.abs(np.linalg.norm(pts[None, :, :, :] - centres[:, None, None, :], axis=3) - r)
    h_mid = np.empty((n, n, n))
    for j in range(n):
        col = d_circ[:, j, :]
        h_mid[:, j, :] = (col[:, None, :] + col[None, :, :]).min(axis=2)
    h_mid -= r * 2.0 * math.pi / _GRID
    return np.maximum(h_mid, 0.0), d_circ


def _set_costs(first: np.ndarray, cc: np.ndarray, last: np.ndarray, k: int,
               turn: _Turning | None = None) -> tuple[list[tuple[int, ...]], np.ndarray]:
    """Every cage set of size ``k`` and the least trip cost over its orders (m), given the
    least leg into each first cage (``first[j]``) and out of each last cage (``last[i]``);
    with ``turn``, each order's cost is the larger of the leg sum and the turning bound."""
    n = len(first)
    sets = list(itertools.combinations(range(n), k))
    if not sets:
        return [], np.zeros(0)
    idx = np.array(sets, dtype=int).reshape(len(sets), k)
    best = np.full(len(sets), math.inf)
    for order in itertools.permutations(range(k)):
        cols = idx[:, list(order)]
        cost = first[cols[:, 0]] + last[cols[:, -1]]
        for t in range(k - 1):
            cost = cost + cc[cols[:, t], cols[:, t + 1]]
        if turn is not None:
            a, z = cols[:, 0], cols[:, -1]
            nodes = turn.d_start[a] + turn.d_end[z]
            if k == 1:
                nodes = nodes + turn.h_single[a]
            else:
                nodes = nodes + turn.h_start[a, cols[:, 1]] + turn.h_end[cols[:, -2], z]
                for t in range(1, k - 1):
                    nodes = nodes + turn.h_mid[cols[:, t - 1], cols[:, t], cols[:, t + 1]]
            cost = np.maximum(cost, 0.5 * nodes)
        best = np.minimum(best, cost)
    return sets, best


@dataclass(frozen=True)
class TripPool:
    """Every trip column of the trip LP (module docstring) with its bound cost.

    Attributes
    ----------
    cages : numpy.ndarray
        ``[m, Q]`` int: the cages of each trip, ``-1`` padded (a start trip may have none).
    size : numpy.ndarray
        ``[m]``: number of cages of each trip.
    group : numpy.ndarray
        ``[m]``: the ROV whose start trip it is, ``-1`` for a station trip.
    cost : numpy.ndarray
        ``[m]``: each trip's lower bound (m): the larger of its leg bounds and its turning.
    A : scipy.sparse.csc_matrix
        Rows: cages ``0 .. n - 1`` (covered once), ROVs ``n .. n + nr - 1`` (one start trip
        each), the station-trip count ``n + nr``.
    b : numpy.ndarray
        Right-hand sides: 1 per cage and ROV, ``D`` for the count.
    dockings : int
        ``D``, the fleet's least dockings.
    exact_count : bool
        True: exactly ``D`` station trips (dockings minimised first); False: at least ``D``.
    n_cages, n_rovs : int
        Sizes (``n``, ``nr``).
    """

    cages: np.ndarray
    size: np.ndarray
    group: np.ndarray
    cost: np.ndarray
    A: csc_matrix
    b: np.ndarray
    dockings: int
    exact_count: bool
    n_cages: int
    n_rovs: int


def _pool_applies(P: Problem) -> int | None:
    """The charge ``Q`` the pool is enumerated to, or None when the trip LP does not apply."""
    n = P.n_cages
    inspecting = [rv for rv in P.rovs if rv.inspects]
    if not P.count_mode or n == 0 or not inspecting:
        return None
    if any(rv.required or len(rv.allowed) != n for rv in inspecting):
        return None
    Q = min(rv.charge_inspections for rv in inspecting)
    if Q > MAX_TRIP_CAGES and Q < n:
        return None
    Q = min(Q, n)
    if trip_columns(n, len(P.rovs), Q) > MAX_TRIP_COLUMNS:
        return None
    return Q


def trip_pool(P: Problem, check: Callable[[], bool] | None = None) -> TripPool | None:
    """All trip columns and their costs (:class:`TripPool`); None when the trip LP does not
    apply (module docstring) or ``check`` returns True while they are built (out of time)."""
    Q = _pool_applies(P)
    if Q is None:
        return None
    n = P.n_cages
    rovs = list(P.rovs)
    cc, sc, cs = _direction_free(P)
    pts = _circle_points(P)
    h_mid, d_circ = _mid_tables(P, pts)
    turn_station = _turning_tables(P, pts, None, h_mid, d_circ)
    to_station = cs.min(axis=1)
    from_station = sc.min(axis=0)
    D = least_dockings(P)
    width = max(Q, 1)
    blocks: list[np.ndarray] = []  # [len, width] cages, -1 padded
    groups: list[np.ndarray] = []  # the ROV of a start trip, -1 for a station trip
    costs: list[np.ndarray] = []

    def add(sets: list[tuple[int, ...]], k: int, cost: np.ndarray, group: int) -> None:
        block = np.full((len(sets), width), -1, dtype=np.int64)
        if k:
            block[:, :k] = np.asarray(sets, dtype=np.int64).reshape(len(sets), k)
        blocks.append(block)
        groups.append(np.full(len(sets), group, dtype=np.int64))
        costs.append(np.asarray(cost, dtype=float))

    if D > 0:
        for k in range(1, Q + 1):
            sets, cost = _set_costs(from_station, cc, to_station, k, turn_station)
            add(sets, k, cost, -1)
    for r, rv in enumerate(rovs):
        if check is not None and check():
            return None
        stay = 0.0 if rv.capable and rv.at_station is not None else min(rv.leg_start_station)
        add([()], 0, np.array([stay]), r)
        if not rv.inspects:
            continue
        first = np.array([min(rv.leg_start_cage[j]) for j in range(n)])
        turn = _turning_tables(P, pts, np.asarray(rv.start[:2], dtype=float), h_mid, d_circ)
        for k in range(1, min(max(rv.start_inspections, 0), n) + 1):
            sets, cost = _set_costs(first, cc, to_station, k, turn)
            add(sets, k, cost, r)
    padded = np.concatenate(blocks)
    group = np.concatenate(groups)
    c = np.concatenate(costs)
    m = len(c)
    cage_col, cage_slot = np.nonzero(padded >= 0)
    rows = np.concatenate([padded[cage_col, cage_slot],
                           np.where(group >= 0, n + group, n + len(rovs))])
    cols = np.concatenate([cage_col, np.arange(m)])
    A = csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(n + len(rovs) + 1, m))
    b = np.concatenate([np.ones(n + len(rovs)), [float(D)]])
    size = (padded >= 0).sum(axis=1).astype(np.int64)
    return TripPool(padded, size, group, c, A, b, D, bool(P.min_dockings), n, len(rovs))


def solve_pool_lp(pool: TripPool, cost: np.ndarray | None = None,
                  columns: np.ndarray | None = None) -> OptimizeResult:
    """HiGHS (dual simplex) on the trip LP of ``pool`` with ``cost`` (default the pool's),
    over all columns or only ``columns``; scipy's result (``fun``, ``x``, marginals)."""
    c = pool.cost if cost is None else cost
    A = pool.A
    if columns is not None:
        c, A = c[columns], A[:, columns]
    opts = {"presolve": False}  # a third faster here: nothing for presolve to remove
    if pool.exact_count:  # plans with exactly the least dockings
        return linprog(c, A_eq=A, b_eq=pool.b, bounds=(0, None), method="highs-ds",
                       options=opts)
    return linprog(c, A_eq=A[:-1], b_eq=pool.b[:-1], A_ub=-A[-1:], b_ub=-pool.b[-1:],
                   bounds=(0, None), method="highs-ds", options=opts)


def trip_bound(P: Problem, check: Callable[[], bool] | None = None) -> float:
    """The trip LP's optimum (m, module docstring); ``-inf`` when it does not apply or the
    LP is not solved (or ``check`` returns True before the LP starts: out of time)."""
    pool = trip_pool(P, check)
    if pool is None or (check is not None and check()):
        return -math.inf
    res = solve_pool_lp(pool)
    if res.status != 0:
        return -math.inf
    return float(res.fun) * (1 - 1e-9) - 1e-9
