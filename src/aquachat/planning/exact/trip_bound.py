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
cages' orders and the end stations of the planner's lower-bound legs, each leg at its least
over the helix directions (alternation and the circles' turning relaxed). All columns are
enumerated (``O(n^Q)``; with ``Q <= 3`` about 21,000 cage sets at 50 cages), so the LP
optimum is a valid bound of the integer problem, whose optimum bounds every plan. Solved by
HiGHS (:func:`scipy.optimize.linprog`, dual simplex). Station capacity at the end, rule 4
and the exact battery bookkeeping beyond counts are relaxed.

It applies when every inspecting ROV may inspect every cage, no cage is assigned, and
``Q <= 3``; otherwise :func:`trip_bound` returns ``-inf`` (no bound).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import numpy as np
from scipy.optimize import linprog
from scipy.sparse import csc_matrix

from aquachat.planning.exact.bounds import least_dockings
from aquachat.planning.exact.problem import Problem

__all__ = ["MAX_TRIP_CAGES", "MAX_TRIP_COLUMNS", "trip_bound", "trip_columns"]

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


def _set_costs(first: np.ndarray, cc: np.ndarray, last: np.ndarray,
               k: int) -> tuple[list[tuple[int, ...]], np.ndarray]:
    """Every cage set of size ``k`` and the least trip cost over its orders (m), given the
    least leg into each first cage (``first[j]``) and out of each last cage (``last[i]``)."""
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
        best = np.minimum(best, cost)
    return sets, best


def trip_bound(P: Problem, check: Callable[[], bool] | None = None) -> float:
    """The trip LP's optimum (m, module docstring); ``-inf`` when it does not apply or the
    LP is not solved (or ``check`` returns True before the LP starts: out of time)."""
    n = P.n_cages
    rovs = list(P.rovs)
    inspecting = [rv for rv in rovs if rv.inspects]
    if not P.count_mode or n == 0 or not inspecting:
        return -math.inf
    if any(rv.required or len(rv.allowed) != n for rv in inspecting):
        return -math.inf
    Q = min(rv.charge_inspections for rv in inspecting)
    if Q > MAX_TRIP_CAGES and Q < n:
        return -math.inf
    Q = min(Q, n)
    if trip_columns(n, len(rovs), Q) > MAX_TRIP_COLUMNS:
        return -math.inf
    cc, sc, cs = _direction_free(P)
    to_station = cs.min(axis=1)
    from_station = sc.min(axis=0)
    D = least_dockings(P)
    cols_cages: list[tuple[int, ...]] = []
    cols_rov: list[int] = []  # -1: a station trip
    costs: list[np.ndarray] = []
    if D > 0:
        for k in range(1, Q + 1):
            sets, cost = _set_costs(from_station, cc, to_station, k)
            cols_cages += sets
            cols_rov += [-1] * len(sets)
            costs.append(cost)
    for r, rv in enumerate(rovs):
        if check is not None and check():
            return -math.inf
        stay = 0.0 if rv.capable and rv.at_station is not None else min(rv.leg_start_station)
        cols_cages.append(())
        cols_rov.append(r)
        costs.append(np.array([stay]))
        if not rv.inspects:
            continue
        first = np.array([min(rv.leg_start_cage[j]) for j in range(n)])
        for k in range(1, min(max(rv.start_inspections, 0), n) + 1):
            sets, cost = _set_costs(first, cc, to_station, k)
            cols_cages += sets
            cols_rov += [r] * len(sets)
            costs.append(cost)
    c = np.concatenate(costs)
    rows, cols = [], []
    for col, (cages, r) in enumerate(zip(cols_cages, cols_rov, strict=True)):
        rows.extend(cages)
        cols.extend([col] * len(cages))
        rows.append(n + r if r >= 0 else n + len(rovs))
        cols.append(col)
    A = csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(n + len(rovs) + 1, len(c)))
    b = np.concatenate([np.ones(n + len(rovs)), [float(D)]])
    if check is not None and check():
        return -math.inf
    if P.min_dockings:  # plans with exactly the least dockings
        res = linprog(c, A_eq=A, b_eq=b, bounds=(0, None), method="highs-ds")
    else:  # at least that many station trips
        res = linprog(c, A_eq=A[:-1], b_eq=b[:-1], A_ub=-A[-1:], b_ub=-b[-1:],
                      bounds=(0, None), method="highs-ds")
    if res.status != 0:
        return -math.inf
    return float(res.fun) * (1 - 1e-9) - 1e-9
