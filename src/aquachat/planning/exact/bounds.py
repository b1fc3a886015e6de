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

For the makespan (s): :func:`makespan_average_bound` (the fleet's time shared evenly) and
:func:`makespan_count_bound` (the min-max structure: how many cages each ROV can take within a
time, under the least dockings; with the column generation's trip minima).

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
    from aquachat.planning.exact.colgen import ColgenResult
    from aquachat.planning.exact.objective import ObjectiveModel

__all__ = [
    "assignment_bound",
    "capacity_bound",
    "least_dockings",
    "makespan_average_bound",
    "makespan_count_bound",
    "radial_bound",
]


def least_dockings(P: Problem) -> int:
    """A lower bound on the fleet's number of intermediate dockings: the least sum of
    ``least_dockings_r(k_r)`` over inspection counts ``k_r`` (within each ROV's allowed and
    required cages) that add up to the number of cages (cage identities relaxed)."""
    n = P.n_cages
    best = np.full(n + 1, np.inf)  # best[c]: least dockings for c inspections so far
    best[0] = 0.0
    for rv in P.rovs:
        lo = len(rv.required)
        hi = min(len(rv.allowed) if rv.inspects else 0, n)
        new = np.full(n + 1, np.inf)
        for k in range(lo, hi + 1):  # one shifted minimum per count (numpy over c)
            m = rv.least_dockings(k) if k else 0
            if m is None or (k and rv.start_inspections < 0):
                continue
            np.minimum(new[k:], best[:n + 1 - k] + m, out=new[k:])
        best = new
    return 0 if not math.isfinite(best[n]) else int(best[n])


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


def _least_incoming_legs(P: Problem) -> np.ndarray:
    """Per cage ``j``: the least leg (m) into its inspection circle from any other cage's exit
    or any station, over both directions (the :class:`LowerBoundLegs` formulas, from the
    geometry so that lazy tables are not expanded): ``sqrt(gap^2 + dz^2)`` between circles
    (``gap = max(|c_i - c_j| - 2 r, 0)``) and the station table's legs."""
    n = P.n_cages
    xy = np.asarray(P.cage_xy, dtype=float).reshape(n, 2)
    z_in = np.asarray(P.cage_z_entry, dtype=float).reshape(n, 2)
    z_out = np.asarray(P.cage_z_exit, dtype=float).reshape(n, 2)
    best = np.full(n, math.inf)
    if n > 1:
        for i in range(n):  # one row at a time: O(n) memory at any size
            gap = np.maximum(np.hypot(*(xy - xy[i]).T) - 2.0 * P.standoff_m, 0.0)
            dz = np.min(np.abs(z_out[i][:, None, None] - z_in[None, :, :]), axis=(0, 2))
            row = np.sqrt(gap * gap + dz * dz)
            row[i] = math.inf
            np.minimum(best, row, out=best)
    for s in range(P.n_stations):
        st = np.array([min(P.legs.station_cage[s][j]) for j in range(n)])
        np.minimum(best, st, out=best)
    return best


def _station_trip_sums(station_min: tuple[float, ...], m_max: int, n: int) -> np.ndarray:
    """``S[m, c]``: the least sum (m) of ``m`` station-trip minima of sizes ``1 .. Q`` whose
    sizes add up to ``c`` (``inf`` where none)."""
    S = np.full((m_max + 1, n + 1), math.inf)
    S[0, 0] = 0.0
    for m in range(1, m_max + 1):
        for q in range(1, len(station_min)):
            if math.isfinite(station_min[q]):
                S[m, q:] = np.minimum(S[m, q:], S[m - 1, :n + 1 - q] + station_min[q])
    return S


def _rov_count_times(P: Problem, model: ObjectiveModel, rv: RovSpec, incoming: np.ndarray,
                     to_station: np.ndarray, m_slack: int,
                     trips: tuple[np.ndarray, tuple[float, ...]] | None = None
                     ) -> np.ndarray:
    """``T[k]``: a lower bound (s) of the route time of ``rv`` over any ``k`` cages, ``k = 0 ..
    len(allowed)`` (``inf`` where ``k`` cages are impossible); nondecreasing in ``k``.

    A route over the cage set ``S`` with ``m`` intermediate dockings (``least_dockings(k) <= m
    <= least_dockings(k) + m_slack``, the least over these ``m`` is taken) lasts the helices of
    ``S`` plus its travel at the ROV's cruise speed ``v``, ``(k + m + 1) v / a`` for its legs'
    trapezoids and ``m`` recharges. Its travel is at least the larger of:

    - *legs*: a first leg from the start (at least ``f``, the least start leg to any allowed
      circle or station), one incoming leg per cage of ``S`` (at least ``incoming[j]``, from a
      cage or a station, or the start's leg), a last leg from a cage exit into a station (at
      least ``e``) and, in count mode with the dockings minimised first, one such leg per
      docking but one the first leg may fly to (a least-docking plan never visits two
      stations in a row: the first of the two could be dropped, travel costs no battery).
      The least over ``S`` is bounded by the larger of two sorted sums: the ``k`` least
      ``helix_j + in_j / v`` (``in_j`` counting the start's leg), and ``f / v`` plus the
      ``k`` least helices plus the ``k - 1`` least ``incoming / v``;
    - *trips* (``trips = (S, this ROV's first-trip minima)``, ``S`` of
      :func:`_station_trip_sums` over the station-trip minima, count mode with the
      dockings minimised first): the route is a first trip from the start over ``q0`` cages
      to a station, then ``m`` trips from a station over at least one cage each back to a
      station; each at least the least of its class and size
      (:func:`~aquachat.planning.exact.colgen.trip_minima`).
    """
    allowed = sorted(rv.allowed) if rv.inspects else []
    k_max = len(allowed)
    t = model.timing
    v = model.speed(rv)
    out = np.full(k_max + 1, math.inf)
    out[0] = 0.0 if rv.at_station is not None else (
        min(rv.leg_start_station, default=math.inf) / v + v / t.accel)
    if not k_max:
        return out
    idx = np.array(allowed)
    start = np.array([min(rv.leg_start_cage[j]) for j in allowed])
    helix = np.asarray(model.helix_s, dtype=float)[idx]
    other = incoming[idx]
    first_cage = float(start.min())
    first_station = min(rv.leg_start_station, default=math.inf)
    with_start = np.cumsum(np.sort(helix + np.minimum(other, start) / v))
    helices = np.cumsum(np.sort(helix))
    others = np.concatenate(([0.0], np.cumsum(np.sort(other / v))))
    last = float(to_station[idx].min()) / v  # a cage exit into a station
    dock_in = last if (P.count_mode and P.min_dockings) else 0.0
    for k in range(1, k_max + 1):
        least_m = rv.least_dockings(k)
        if least_m is None:
            break
        best = math.inf
        for m in range(least_m, least_m + m_slack + 1):
            legs = (max(with_start[k - 1], min(first_cage, first_station) / v
                        + helices[k - 1] + others[k - 1])  # the first leg to a cage
                    + m * dock_in)
            if m >= 1:  # or to a station: every cage is entered from a cage or station
                legs = min(legs, first_station / v + helices[k - 1] + others[k]
                           + (m - 1) * dock_in)
            work = legs + last
            if trips is not None:
                S, first_trips = trips
                trip = min((first_trips[q0] + S[m, k - q0]
                            for q0 in range(min(k, len(first_trips) - 1) + 1)
                            if m >= 1 or q0 == k), default=math.inf)
                work = max(work, helices[k - 1] + trip / v)
            best = min(best, work + (k + m + 1) * v / t.accel + m * t.recharge_time_s)
        out[k] = best
    return np.maximum.accumulate(out)


def _covers(P: Problem, times: list[np.ndarray], limit: float, docking_cap: int | None) -> bool:
    """Whether counts ``k_r`` with ``times[r][k_r] <= limit``, at least the ROV's required
    cages, summing to at least the cage count exist (with ``docking_cap``: within that many
    least dockings in all, a knapsack over the dockings)."""
    n = P.n_cages
    kmax = []
    for rv, T in zip(P.rovs, times, strict=True):
        ok = np.nonzero(T <= limit)[0]
        if not ok.size or ok[-1] < len(rv.required):
            return False
        kmax.append(int(ok[-1]))
    if docking_cap is None:
        return sum(kmax) >= n
    cap = int(docking_cap)
    most = np.full(cap + 1, -1)  # most[d]: most cages with d least dockings in all
    most[0] = 0
    for rv, k_hi in zip(P.rovs, kmax, strict=True):
        new = np.full(cap + 1, -1)
        m_hi = min(rv.least_dockings(k_hi) or 0, cap)
        for m in range(m_hi + 1):
            k = min(k_hi, max(rv.start_inspections, 0) + m * rv.charge_inspections)
            if k < len(rv.required):
                continue
            shifted = np.where(most[:cap + 1 - m] >= 0, most[:cap + 1 - m] + k, -1)
            new[m:] = np.maximum(new[m:], shifted)
        most = new
    return int(most.max()) >= n


def makespan_count_bound(P: Problem, model: ObjectiveModel,
                         docking_cap: int | None = None,
                         trips: ColgenResult | None = None) -> float:
    """A lower bound (s) of the makespan of any valid plan, from how many cages each ROV can
    take (the min-max structure the average bound misses).

    Every plan gives ROV ``r`` some ``k_r`` cages, ``sum k_r = n``, and its route lasts at least
    ``T_r(k_r)`` (:func:`_rov_count_times`). The least ``T`` for which counts with
    ``T_r(k_r) <= T`` cover the cages is therefore a bound. When the fleet's dockings are
    minimised first (count mode), plans with the least dockings ``D*`` are compared, and
    ``sum_r least_dockings_r(k_r) <= D* <= docking_cap`` for any valid plan's dockings
    ``docking_cap`` (the heuristic's): the counts must fit that too. This is what makes the
    bound bite: with few inspections per charge, the least dockings force some ROVs to take
    more cages than the average (10 x 50 x 4: seven where the average is five). ``trips``
    (the column generation's result) adds its trip minima to the per-ROV times.
    Monotone in ``T``, so the least ``T`` is found by bisection over the candidate values.
    """
    if P.n_cages == 0 or not P.rovs:
        return 0.0
    incoming = _least_incoming_legs(P)
    to_station = np.array([min(min(P.legs.cage_station[i][d]) for d in (0, 1))
                           for i in range(P.n_cages)])
    cap = docking_cap if (P.count_mode and P.min_dockings) else None
    slack = max(cap - least_dockings(P), 0) if cap is not None else 0
    use_trips = (cap is not None and trips is not None and bool(trips.station_trip_min)
                 and len(trips.start_trip_min) == len(P.rovs))
    S = None  # the station-trip sums, shared by the ROVs
    if use_trips and trips is not None:
        m_max = max((rv.least_dockings(len(rv.allowed)) or 0) for rv in P.rovs) + slack
        S = _station_trip_sums(trips.station_trip_min, m_max, P.n_cages)
    times = [_rov_count_times(P, model, rv, incoming, to_station, slack,
                              (S, trips.start_trip_min[r])
                              if S is not None and trips is not None else None)
             for r, rv in enumerate(P.rovs)]
    cand = np.unique(np.concatenate([T[np.isfinite(T)] for T in times]))
    if not cand.size or not _covers(P, times, float(cand[-1]), cap):
        return 0.0
    lo, hi = 0, cand.size - 1  # cand[hi] covers; find the least that does
    while lo < hi:
        mid = (lo + hi) // 2
        if _covers(P, times, float(cand[mid]), cap):
            hi = mid
        else:
            lo = mid + 1
    return float(cand[lo])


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
