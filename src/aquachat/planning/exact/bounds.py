"""Lower bounds (m) on the least total travel distance of any valid plan, for the heuristic
mode's gap.

- :func:`assignment_bound`: assignment relaxation of the plan's successor map (every cage has
  one incoming and one outgoing leg, every ROV path ends at a station, ``D`` docking nodes for
  a lower bound ``D`` on the fleet's dockings; subtours allowed), solved exactly by
  :func:`scipy.optimize.linear_sum_assignment`; then the largest of it,
  :func:`radial_bound` and, with a deadline, :func:`capacity_bound`.
- :func:`radial_bound`: every run of at most ``Q`` inspections on one charge flies to its
  farthest cage and back to a station.
- :func:`capacity_bound`: the LP form of the assignment with optional docking nodes, tightened
  by subtour-elimination and rounded-capacity cuts (HiGHS).

They ignore the turning at the circles and most of where dockings must happen, so the gap on
large instances stays wide even where the plan is close to optimal.

Successor matrices index rows (tails) as cage exits ``0 .. n - 1``, ROV starts
``n .. n + nr - 1``, docking nodes ``n + nr ..``, and columns (heads) as cage entries, one
terminal per ROV, docking nodes, in the same layout; entries are lower-bound leg lengths (m).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import linear_sum_assignment

from aquachat.planning.exact.problem import Problem, RovSpec
from aquachat.planning.exact.routes import INF_ROUTE, empty_route

if TYPE_CHECKING:
    from aquachat.planning.exact.objective import ObjectiveModel

__all__ = [
    "assignment_bound",
    "capacity_bound",
    "least_dockings",
    "makespan_average_bound",
    "radial_bound",
]


def least_dockings(P: Problem) -> int:
    """A lower bound on the fleet's number of intermediate dockings: the least sum of
    ``least_dockings_r(k_r)`` over inspection counts ``k_r`` (within each ROV's allowed and
    required cages) that add up to the number of cages (cage identities relaxed)."""
    n = P.n_cages
    inf = math.inf
    best = [0.0] + [inf] * n  # best[c]: least dockings for c inspections so far
    for rv in P.rovs:
        lo = len(rv.required)
        hi = len(rv.allowed) if rv.inspects else 0
        new = [inf] * (n + 1)
        for c in range(n + 1):
            if best[c] == inf:
                continue
            for k in range(lo, min(hi, n - c) + 1):
                m = rv.least_dockings(k) if k else 0
                if m is None or (k and rv.start_inspections < 0):
                    continue
                new[c + k] = min(new[c + k], best[c] + m)
        best = new
    return 0 if best[n] == inf else int(best[n])


def _start_to_cage(P: Problem, rv: RovSpec, j: int) -> float:
    """Least leg (m) from an ROV's start to cage ``j``: straight, or via a station."""
    direct = min(rv.leg_start_cage[j]) if rv.start_inspections >= 1 else math.inf
    via = min(rv.leg_start_station[s] + min(P.legs.station_cage[s][j])
              for s in range(P.n_stations))
    return min(direct, via)


def _successor_costs(P: Problem, n_dock: int) -> np.ndarray:
    """The successor matrix (module docstring) with ``n_dock`` docking nodes; ``inf`` where
    no leg exists. A docking node's legs use the nearest station on either side."""
    n, nr = P.n_cages, len(P.rovs)
    legs = P.legs
    size = n + nr + n_dock
    dock0 = n + nr
    C = np.full((size, size), math.inf)
    for i in range(n):
        for j in range(n):
            if i != j:
                C[i, j] = min(legs.cage_cage[i][di][j][dj] for di in (0, 1) for dj in (0, 1))
        C[i, n:] = min(legs.cage_station[i][d][s] for d in (0, 1) for s in range(P.n_stations))
        C[dock0:, i] = min(legs.station_cage[s][i][d] for d in (0, 1)
                           for s in range(P.n_stations))
    for q, rv in enumerate(P.rovs):
        row = n + q
        if rv.inspects:
            for j in rv.allowed:
                C[row, j] = _start_to_cage(P, rv, j)
            C[row, dock0:] = min(rv.leg_start_station)
        C[row, n:dock0] = min((empty_route(P, rv, f) or INF_ROUTE).length
                              for f in range(P.n_stations))
    return C


def assignment_bound(P: Problem, deadline: float | None = None,
                     now: Callable[[], float] = time.perf_counter) -> float:
    """Assignment relaxation (see the module docstring), m.

    Tails (cage exits, ROV starts, ``D`` docking nodes) are matched to heads (cage entries, one
    terminal per ROV, the ``D`` docking nodes) at lower-bound leg costs; ``D`` is
    :func:`least_dockings`. A docking node's legs use the nearest station on either side
    (which may differ: a relaxation). Every valid plan maps onto such a matching of no greater
    cost (surplus dockings are shortcut by the triangle inequality), so the optimum of the
    matching is a lower bound of every plan's total distance. The result is the largest of it,
    :func:`radial_bound` and, when ``deadline`` (in ``now``'s units, s) is given,
    :func:`capacity_bound`.
    """
    big = 1e9
    C = _successor_costs(P, least_dockings(P))
    C = np.where(np.isfinite(C), C, big)
    rows, cols = linear_sum_assignment(C)
    val = float(C[rows, cols].sum())
    if val >= big:
        return math.inf
    val = max(val, radial_bound(P))
    if deadline is not None:
        val = max(val, capacity_bound(P, deadline, now=now))
    return val


def makespan_average_bound(P: Problem, model: ObjectiveModel, distance_lb: float) -> float:
    """A lower bound (s) of the makespan of any plan with the fleet's least dockings whose
    total travel is at least ``distance_lb`` (m): the largest route time is at least the
    average over the ROVs of their times, and the sum of the times
    (:meth:`~aquachat.planning.exact.objective.ObjectiveModel.route_value`: ``L / v + legs v /
    a + helices + dockings * recharge``) is at least ``distance_lb / v`` at the cruise speed
    (no ROV is faster) plus ``(n + D) v / a`` (every cage and every docking is reached by a
    leg), every helix and ``D`` recharges, ``D`` the least dockings."""
    if not math.isfinite(distance_lb) or not P.rovs:
        return 0.0
    t = model.timing
    v = t.cruise_speed
    D = least_dockings(P)
    total = (max(distance_lb, 0.0) / v + (P.n_cages + D) * v / t.accel
             + math.fsum(model.helix_s) + D * t.recharge_time_s)
    return total / len(P.rovs)


def radial_bound(P: Problem) -> float:
    """A lower bound (m) from the charge structure of every plan ("radial" bound of vehicle
    routing).

    A plan's inspections split into runs flown on one charge. A run that starts at a station
    and holds ``L <= Q`` cages (``Q`` the most inspections per charge of any ROV) is at least
    ``2 max_i d_i >= (2 / Q) sum_i d_i`` long, ``d_i`` the least distance between cage ``i``'s
    inspection circle and any station; the first run of ROV r (from its start, at most ``k0_r``
    cages) is at least ``max_i (a_ri + d_i) >= (1 / k0_r) sum_i (a_ri + d_i)``, ``a_ri`` the
    least distance from the start to the circle. The least total over all ways to place the
    cages in such run slots is a min-cost assignment (cages to slots), solved exactly.
    """
    n = P.n_cages
    legs = P.legs
    insp = [rv for rv in P.rovs if rv.inspects]
    if n == 0 or not insp:
        return 0.0
    d_st = np.array([min(min(legs.cage_station[i][d][s], legs.station_cage[s][i][d])
                         for s in range(P.n_stations) for d in (0, 1)) for i in range(n)])
    q = max(min(max(rv.charge_inspections, rv.start_inspections), n) for rv in insp)
    cols: list[np.ndarray] = []
    for rv in insp:
        k0 = min(rv.start_inspections, n)
        if k0 >= 1:
            a = np.array([min(rv.leg_start_cage[i]) if i in rv.allowed else math.inf
                          for i in range(n)])
            cols.extend([(a + d_st) / k0] * k0)
    cols.extend([2.0 * d_st / q] * n)
    cost = np.stack(cols, axis=1)
    cost = np.where(np.isfinite(cost), cost, 1e12)
    rows, picked = linear_sum_assignment(cost)
    val = float(cost[rows, picked].sum())
    return val if val < 1e12 else 0.0


class _CutPool:
    """Subtour-elimination and rounded-capacity cuts over the edges ``(tails, heads)`` of a
    successor matrix, each added once (rows of ``A_ub x <= b_ub``)."""

    def __init__(self, tails: np.ndarray, heads: np.ndarray, n: int, nr: int, size: int,
                 q_max: int):
        dock0 = n + nr
        self.tails, self.heads, self.n, self.q_max = tails, heads, n, q_max
        self.self_loop = (tails == heads) & (tails >= dock0)
        # graph nodes: cages, starts, docking nodes keep their index; terminals size..
        self.head_node = np.where((heads >= n) & (heads < dock0), size + heads - n, heads)
        self.n_nodes = size + nr
        self.open_end = np.zeros(self.n_nodes, dtype=bool)
        self.open_end[n:dock0] = True
        self.open_end[size:] = True
        self.cage_edge = (tails < n) & (heads < n)
        self.cuts: list = []
        self.rhs: list[float] = []
        self.seen: set[bytes] = set()

    def subtours(self, x: np.ndarray) -> int:
        """Add ``x(inside S) <= |S| - 1`` for the violated closed components; how many."""
        from scipy.sparse import coo_matrix, csr_matrix
        from scipy.sparse.csgraph import connected_components

        tails, n_nodes = self.tails, self.n_nodes
        added = 0
        sup = (x > 1e-7) & ~self.self_loop
        graph = coo_matrix((np.ones(int(sup.sum())), (tails[sup], self.head_node[sup])),
                           shape=(n_nodes, n_nodes))
        n_comp, labels = connected_components(graph, directed=False)
        for k in range(n_comp):
            members = np.nonzero(labels == k)[0]
            if self.open_end[members].any() or len(members) < 2:
                continue
            mem = np.zeros(n_nodes, dtype=bool)
            mem[members] = True
            inside = mem[tails] & mem[self.head_node] & ~self.self_loop
            key = b"s" + mem.tobytes()
            if float(x[inside].sum()) > len(members) - 1 + 1e-7 and key not in self.seen:
                self.seen.add(key)
                self.cuts.append(csr_matrix(inside.astype(float)[None, :]))
                self.rhs.append(float(len(members) - 1))
                added += 1
        return added

    def capacity(self, members: np.ndarray, x: np.ndarray) -> bool:
        """Add ``x(entering S) >= ceil(|S| / Q)`` for cage set ``members`` if violated."""
        from scipy.sparse import csr_matrix

        if len(members) <= self.q_max:
            return False
        mem = np.zeros(self.n_nodes, dtype=bool)
        mem[members] = True
        entering = (~mem[self.tails]) & mem[self.heads]
        need = math.ceil(len(members) / self.q_max)
        if float(x[entering].sum()) >= need - 1e-7:
            return False
        key = b"c" + mem.tobytes()
        if key in self.seen:
            return False
        self.seen.add(key)
        self.cuts.append(csr_matrix(-entering.astype(float)[None, :]))
        self.rhs.append(-float(need))
        return True

    def capacities(self, x: np.ndarray) -> int:
        """Rounded-capacity cuts on the components of the cage-to-cage support (two
        thresholds) and on windows of ``Q + 1`` cages along its chains; how many added."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        tails, heads, n, q_max = self.tails, self.heads, self.n, self.q_max
        added = 0
        for thr in (1e-7, 0.5):
            cc = (x > thr) & self.cage_edge
            graph = coo_matrix((np.ones(int(cc.sum())), (tails[cc], heads[cc])), shape=(n, n))
            n_comp, labels = connected_components(graph, directed=False)
            for k in range(n_comp):
                added += self.capacity(np.nonzero(labels == k)[0], x)
        succ = {int(tails[e]): int(heads[e]) for e in np.nonzero((x > 0.5) & self.cage_edge)[0]}
        has_pred = set(succ.values())
        for s0 in [u for u in succ if u not in has_pred]:
            chain = [s0]
            while chain[-1] in succ and len(chain) <= n:
                chain.append(succ[chain[-1]])
            for a in range(0, max(0, len(chain) - q_max)):
                added += self.capacity(np.array(chain[a:a + q_max + 1]), x)
        return added


def _lp_successor_costs(P: Problem) -> tuple[np.ndarray, int]:
    """The LP's successor matrix (``n`` optional docking nodes: an unused one is assigned to
    itself at cost 0; with move cost it may also end at a terminal) and ``Q``, the most
    inspections any ROV can make on one charge."""
    n, nr = P.n_cages, len(P.rovs)
    C = _successor_costs(P, n)
    dock0, size = n + nr, C.shape[0]
    for k in range(dock0, size):
        C[k, k] = 0.0
        if not P.count_mode:
            C[k, n:dock0] = 0.0
    q_max = 1
    for rv in P.rovs:
        if rv.inspects:
            q_max = max(q_max, min(max(rv.start_inspections, rv.charge_inspections), n))
    return C, q_max


def capacity_bound(P: Problem, deadline: float, max_rounds: int = 60,
                   now: Callable[[], float] = time.perf_counter) -> float:
    """A linear-programming lower bound (m) on every valid plan's total distance.

    The successor map of a plan (each cage exit, ROV start or docking to the next cage entry,
    docking or final station) is relaxed to a fractional assignment ``x`` over lower-bound leg
    costs, with ``n`` optional docking nodes (an unused one is assigned to itself at cost 0;
    at most ``n - D`` unused, ``D`` from :func:`least_dockings`). Cuts added while violated
    by the LP solution (HiGHS), until none is found, ``max_rounds`` or the deadline
    (``deadline`` in the units of ``now``, s):

    - subtour elimination: ``x(inside S) <= |S| - 1`` for node sets S closed off from every
      start and terminal (self-assignments excluded);
    - rounded capacity: ``x(entering S) >= ceil(|S| / Q)`` for cage sets S, where ``Q`` is the
      most inspections any ROV can make on one charge: the visits of S split into maximal runs
      of consecutive cages, each entered once from outside S and flown on a single charge.

    Every LP value along the way is a valid bound (each cut holds for every plan); the largest
    is returned, 0 when no LP could be solved.
    """
    from scipy.optimize import linprog
    from scipy.sparse import coo_matrix, csr_matrix, vstack

    n, nr = P.n_cages, len(P.rovs)
    if n == 0:
        return 0.0
    nd_min = least_dockings(P)
    C, q_max = _lp_successor_costs(P)
    size = C.shape[0]
    tails, heads = np.nonzero(np.isfinite(C))
    cost = C[tails, heads]
    m = len(cost)
    idx = np.arange(m)
    a_eq = coo_matrix((np.ones(2 * m), (np.concatenate([tails, size + heads]),
                                        np.concatenate([idx, idx]))), shape=(2 * size, m))
    b_eq = np.ones(2 * size)
    pool = _CutPool(tails, heads, n, nr, size, q_max)
    base_ub = [csr_matrix(pool.self_loop.astype(float)[None, :])]
    base_rhs = [float(n - nd_min)]  # at most n - D docking nodes unused
    best = 0.0
    for _ in range(max_rounds):
        left = deadline - now()
        if left <= 0:
            break
        a_ub = vstack(base_ub + pool.cuts)
        res = linprog(cost, A_ub=a_ub, b_ub=np.array(base_rhs + pool.rhs), A_eq=a_eq,
                      b_eq=b_eq, bounds=(0.0, 1.0), method="highs",
                      options={"time_limit": max(0.05, left)})
        if res.status != 0 or res.x is None:
            break
        best = max(best, float(res.fun))
        added = pool.subtours(res.x)
        if q_max < n:
            added += pool.capacities(res.x)
        if not added:
            break
    return best
