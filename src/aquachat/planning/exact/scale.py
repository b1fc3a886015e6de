"""Scale mode of the planner: worlds too large for the dense leg tables (more than
:data:`~aquachat.planning.exact.planner.DENSE_MAX_CAGES` cages) or whose tables would not fit
the memory budget.

Every step is ``O(n log n)`` or ``O(n * (#ROVs + #stations))`` in time and ``O(n * (#ROVs +
#stations))`` in memory (``n`` cages); nothing ``n x n`` is allocated (the lazy leg rows of
:class:`~aquachat.planning.exact.problem.Problem` are not read here):

1. :meth:`ScaleHeuristic.construct`: the required cages of each ROV, then the free cages cut
   along a Hilbert curve through the cage centres (:func:`hilbert_keys`) into one contiguous
   piece per ROV, the pieces ordered like the ROVs' starts along the same curve; how many cages
   each ROV takes is chosen one cage at a time by the least extra docking (count mode: the
   fleet's dockings are kept least), ties to the ROV with fewer cages.
2. :meth:`ScaleHeuristic.two_opt`: 2-opt on centre distances inside each route, moves limited
   to each cage's nearest cages (:class:`scipy.spatial.cKDTree`), until no move improves or
   the clock reaches its share.
3. Docking pattern: count mode docks exactly when the charge is used up (so a route of ``k``
   inspections docks ``least_dockings(k)`` times), at the station cheapest to pass through,
   directions alternating along a charge; with ``move_cost_per_m > 0`` the battery-safe pattern
   of :func:`~aquachat.planning.exact.patterns.safe_pattern`. Final stations by a min-cost
   assignment (station capacities kept, rule 6's forced stations).
4. Angles refined per route (:func:`~aquachat.planning.exact.routes.refine_route`) with a
   stop at the clock's share: any angle on the inspection circle is valid, so a route cut short
   is still a valid plan.

The lower bound (:func:`scale_bound`) is the largest of: the sum over cages of the least leg
that can enter each (from the nearest other cage's circle, a station or an ROV start; each
cage is entered by exactly one leg), the same for the legs leaving each cage, and the radial
bound of :func:`~aquachat.planning.exact.bounds.radial_bound` with its slot capacities dropped.
Deterministic apart from the time limit.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial import cKDTree

from aquachat.planning.exact.patterns import order_ok, safe_pattern
from aquachat.planning.exact.problem import InfeasibleMission, Problem, RovSpec
from aquachat.planning.exact.routes import (
    RouteStop,
    SolvedRoute,
    empty_route,
    refine_route,
    route_nodes,
)
from aquachat.planning.exact.search import Clock

__all__ = [
    "SCALE_NEIGHBOURS",
    "ScaleHeuristic",
    "hilbert_keys",
    "scale_bound",
    "scale_bytes",
]

#: Nearest cages a 2-opt move may join a cage to.
SCALE_NEIGHBOURS = 8
_TWO_OPT_SHARE = 0.45  # share of the time limit the 2-opt may use
_REFINE_SHARE = 0.85  # ... and the angle refinement
_BIG = 1e12  # cost of an impossible final station (m)
_HILBERT_BITS = 16

_Seqs = list[list[int]]


def scale_bytes(n_cages: int, n_rovs: int, n_stations: int) -> int:
    """Estimated memory (bytes) the scale mode needs besides the lazy row cache: per cage its
    geometry, the ROVs' start legs, the station tables, the routes, the plan and its rollout,
    ``O(n * (#ROVs + #stations))`` in all. :mod:`tracemalloc` measured a peak of 4.3 kB per
    cage at 1,000 and 4,000 cages with 10 ROVs and 8 stations; this estimate gives 9.4 kB there
    (about twice, for other layouts and Python versions)."""
    n, nr, ns = int(n_cages), int(n_rovs), int(n_stations)
    return n * (6_000 + 180 * nr + 200 * ns) + 2_000_000


def hilbert_keys(xy: np.ndarray, bits: int = _HILBERT_BITS) -> np.ndarray:
    """Position (int64) of each point along a Hilbert curve over the points' bounding square,
    quantised to ``2**bits`` cells per side.

    Parameters
    ----------
    xy : numpy.ndarray
        Points, shape (k, 2), m.
    bits : int
        Bits per coordinate (<= 30).

    Returns
    -------
    numpy.ndarray
        Keys, shape (k,); nearby keys are nearby points.
    """
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    side = 1 << bits
    if len(pts) == 0:
        return np.zeros(0, dtype=np.int64)
    lo = pts.min(axis=0)
    span = float(max(np.ptp(pts[:, 0]), np.ptp(pts[:, 1]), 1e-9))
    q = np.clip(((pts - lo) / span * (side - 1)).round(), 0, side - 1).astype(np.int64)
    x, y = q[:, 0].copy(), q[:, 1].copy()
    d = np.zeros(len(pts), dtype=np.int64)
    s = side >> 1
    while s > 0:
        rx = (x & s) > 0
        ry = (y & s) > 0
        d += s * s * ((3 * rx.astype(np.int64)) ^ ry.astype(np.int64))
        flip = (~ry) & rx
        x = np.where(flip, side - 1 - x, x)
        y = np.where(flip, side - 1 - y, y)
        swap = ~ry
        x, y = np.where(swap, y, x), np.where(swap, x, y)
        s >>= 1
    return d


def _entry_leg(P: Problem, pos: tuple[float, float], z: float, j: int, d: int) -> float:
    """Lower-bound leg (m) from the point ``pos`` at depth ``z`` to the entry of cage ``j``
    flown in direction ``d``."""
    h = abs(math.dist(pos, P.cage_xy[j]) - P.standoff_m)
    return math.hypot(h, z - P.cage_z_entry[j][d])


class ScaleHeuristic:
    """The scale mode's construction, 2-opt, docking patterns and refinement (module
    docstring).

    Attributes
    ----------
    moves : int
        2-opt moves tried plus refinement sweeps.
    stopped_in : str
        The step the clock stopped (``""`` when none was cut short).
    """

    def __init__(self, P: Problem, clock: Clock):
        self.P = P
        self.clock = clock
        self.moves = 0
        self.stopped_in = ""
        cent = np.array(P.cage_xy, dtype=float).reshape(-1, 2)
        self.centres = cent
        self.keys = hilbert_keys(cent)

    # ------------------------------------------------------------------------ construction
    def _marginal_docking(self, rv: RovSpec, k: int) -> float:
        """Extra intermediate dockings (count mode) when ROV ``rv`` takes a ``k + 1``-th cage
        (inf: its battery cannot; 0 outside count mode)."""
        if k + 1 > len(rv.allowed):
            return math.inf
        nxt = rv.least_dockings(k + 1)
        if nxt is None:
            return math.inf
        if not self.P.count_mode:
            return 0.0
        return float(nxt - (rv.least_dockings(k) or 0))

    def _quotas(self, seqs: _Seqs, eligible: list[int], n_free: int) -> list[int]:
        """Free cages per ROV: one at a time to the ROV of least extra docking, then fewest
        cages, then lowest index."""
        P = self.P
        quota = [0] * len(P.rovs)
        heap = [(self._marginal_docking(P.rovs[ri], len(seqs[ri])), len(seqs[ri]), ri)
                for ri in eligible]
        heapq.heapify(heap)
        for _ in range(n_free):
            if not heap:
                break
            extra, k, ri = heapq.heappop(heap)
            if not math.isfinite(extra):
                heapq.heappush(heap, (extra, k, ri))
                break
            quota[ri] += 1
            heapq.heappush(heap, (self._marginal_docking(P.rovs[ri], k + 1), k + 1, ri))
        return quota

    def _fallback_rov(self, c: int, seqs: _Seqs, eligible: list[int]) -> int:
        """The ROV that takes free cage ``c`` when no ROV with quota left may: least extra
        docking, then fewest cages."""
        P = self.P
        best: tuple[float, int, int] | None = None
        for ri in eligible:
            if c not in P.rovs[ri].allowed:
                continue
            cand = (self._marginal_docking(P.rovs[ri], len(seqs[ri])), len(seqs[ri]), ri)
            if best is None or cand < best:
                best = cand
        if best is None or not math.isfinite(best[0]):
            raise InfeasibleMission(
                f"the scale heuristic found no ROV with battery left for {P.cage_ids[c]} "
                f"(inspection cost {P.rules.inspection_cost:g} %, "
                f"{P.rules.inspections_per_charge} inspections per charge)")
        return best[2]

    def _arrange(self, ri: int, cages: list[int]) -> list[int]:
        """ROV ``ri``'s cages in curve order, the end nearer its start first, its ordered
        cages (if any) in their required order at the places they take."""
        P, rv = self.P, self.P.rovs[ri]
        seq = sorted(cages, key=lambda c: (int(self.keys[c]), c))
        if len(seq) > 1:
            start = rv.start[:2]
            if math.dist(start, P.cage_xy[seq[-1]]) < math.dist(start, P.cage_xy[seq[0]]):
                seq.reverse()
        if rv.ordered:
            ordered = set(rv.ordered)
            slots = [k for k, c in enumerate(seq) if c in ordered]
            for k, c in zip(slots, rv.ordered, strict=True):
                seq[k] = c
        return seq

    def construct(self) -> _Seqs:
        """Required cages first, the free cages cut along the Hilbert curve (module
        docstring); every route in curve order."""
        P = self.P
        seqs: _Seqs = [list(rv.ordered) if rv.ordered else sorted(rv.required)
                       for rv in P.rovs]
        taken = {c for sq in seqs for c in sq}
        free = sorted((c for c in range(P.n_cages) if c not in taken),
                      key=lambda c: (int(self.keys[c]), c))
        eligible = [ri for ri, rv in enumerate(P.rovs) if rv.inspects and not rv.exclusive]
        quota = self._quotas(seqs, eligible, len(free))
        if eligible:
            start_xy = np.array([P.rovs[ri].start[:2] for ri in eligible], dtype=float)
            both = hilbert_keys(np.vstack([self.centres, start_xy]))
            rov_key = {ri: int(both[P.n_cages + q]) for q, ri in enumerate(eligible)}
            walk = sorted(eligible, key=lambda ri: (rov_key[ri], ri))
        else:
            walk = []
        pos = 0
        for c in free:
            while pos < len(walk) and quota[walk[pos]] <= 0:
                pos += 1
            ri = walk[pos] if pos < len(walk) else -1
            if ri < 0 or c not in P.rovs[ri].allowed:
                left = [q for q in walk if quota[q] > 0 and c in P.rovs[q].allowed]
                ri = (min(left, key=lambda q: (-quota[q], q)) if left
                      else self._fallback_rov(c, seqs, eligible))
            seqs[ri].append(c)
            quota[ri] = max(0, quota[ri] - 1)
        return [self._arrange(ri, sq) if sq else sq for ri, sq in enumerate(seqs)]

    # ------------------------------------------------------------------------ 2-opt
    def _two_opt_route(self, ri: int, seq: list[int], near: np.ndarray,
                       stop_at: float) -> list[int]:
        """2-opt of one route on centre distances (start fixed, end free), a move joining a
        cage to one of its nearest cages; first improvement, until none or ``stop_at``."""
        P = self.P
        k = len(seq)
        if k < 3 or P.rovs[ri].ordered:
            return seq
        xy = P.cage_xy
        start = P.rovs[ri].start[:2]
        route = list(seq)
        place = {c: p for p, c in enumerate(route)}
        dist = math.dist

        def pt(p: int) -> tuple[float, float]:
            return start if p < 0 else xy[route[p]]

        improved = True
        while improved:
            improved = False
            for a in range(k - 1):
                if a % 64 == 0 and self.clock.now() > stop_at:
                    self.stopped_in = self.stopped_in or "2-opt"
                    return route
                pa, pa1 = pt(a), pt(a + 1)
                d_a = dist(pa, pa1)
                for nb in near[route[a]]:
                    b = place.get(int(nb))
                    if b is None or b <= a + 1:
                        continue
                    self.moves += 1
                    pb = pt(b)
                    if b + 1 < k:
                        pb1 = pt(b + 1)
                        delta = dist(pa, pb) + dist(pa1, pb1) - d_a - dist(pb, pb1)
                    else:  # open end: reverse the tail
                        delta = dist(pa, pb) - d_a
                    if delta < -1e-9:
                        route[a + 1:b + 1] = route[a + 1:b + 1][::-1]
                        for p in range(a + 1, b + 1):
                            place[route[p]] = p
                        improved = True
                        pa1 = pt(a + 1)
                        d_a = dist(pa, pa1)
        return route

    def two_opt(self, seqs: _Seqs, stop_at: float) -> _Seqs:
        """:meth:`_two_opt_route` for every route (nearest cages by a k-d tree)."""
        P = self.P
        if P.n_cages < 3:
            return seqs
        kq = min(SCALE_NEIGHBOURS + 1, P.n_cages)
        _, idx = cKDTree(self.centres).query(self.centres, k=kq)
        near = np.asarray(idx)[:, 1:]
        return [self._two_opt_route(ri, sq, near, stop_at) for ri, sq in enumerate(seqs)]

    # ------------------------------------------------------------------------ patterns
    def _dock_between(self, pos: tuple[float, float], z: float, exit_legs: Sequence[float],
                      j: int) -> tuple[int, int]:
        """``(station, direction)`` of the docking before cage ``j`` that minimises the two
        legs (``exit_legs[s]``: leg from the current point to station ``s``)."""
        P = self.P
        best: tuple[float, int, int] | None = None
        for s in range(P.n_stations):
            row = P.legs.station_cage[s][j]
            for d in (0, 1):
                cand = (exit_legs[s] + row[d], s, d)
                if best is None or cand < best:
                    best = cand
        assert best is not None
        return best[1], best[2]

    def fill_pattern(self, rv: RovSpec, seq: Sequence[int]) -> list[RouteStop]:
        """Count mode: dock exactly when the charge is used up (``least_dockings(k)``
        dockings), at the station cheapest to pass through; directions alternate along a
        charge, the first after a docking (or the start) is the one of the shorter leg."""
        P = self.P
        cap = rv.start_inspections
        stops: list[RouteStop] = []
        pos, z = rv.start[:2], rv.start[2]
        exit_legs: Sequence[float] = rv.leg_start_station
        dprev: int | None = None
        for j in seq:
            if cap <= 0:
                s, d = self._dock_between(pos, z, exit_legs, j)
                stops.append(RouteStop(None, station=s))
                cap = rv.charge_inspections
            elif dprev is None:
                d = min((0, 1), key=lambda dd: (_entry_leg(P, pos, z, j, dd), dd))
            else:
                d = 1 - dprev
            stops.append(RouteStop(j, d))
            cap -= 1
            dprev = d
            pos, z = P.cage_xy[j], P.cage_z_exit[j][d]
            exit_legs = P.legs.cage_station[j][d]
        return stops

    def _final_costs(self, seqs: _Seqs, cols: list[int]) -> np.ndarray:
        """``[ROV, column]``: cost (m) of ending at station ``cols[column]`` (the last cage's
        centre distance plus the standoff; an empty route's length; :data:`_BIG` when not
        allowed)."""
        P = self.P
        cost = np.full((len(P.rovs), len(cols)), _BIG)
        for ri, rv in enumerate(P.rovs):
            for k, f in enumerate(cols):
                if seqs[ri]:
                    cost[ri, k] = math.dist(P.cage_xy[seqs[ri][-1]], P.station_xy[f])
                else:
                    rt = empty_route(P, rv, f)
                    if rt is not None:
                        cost[ri, k] = rt.length
        return cost

    def finals(self, seqs: _Seqs) -> list[int]:
        """Final station per ROV by a min-cost assignment (capacities, forced stations)."""
        P = self.P
        cols = [f for f in range(P.n_stations) for _ in range(P.rovs_per_station)]
        cost = self._final_costs(seqs, cols)
        rows, picked = linear_sum_assignment(cost)
        out = [0] * len(P.rovs)
        for ri, k in zip(rows, picked, strict=True):
            if cost[ri, k] >= _BIG:
                raise InfeasibleMission(
                    f"{P.rovs[ri].id}: no final station it may dock at is left "
                    f"({P.n_stations} stations, at most {P.rovs_per_station} ROVs each)")
            out[ri] = cols[k]
        return out

    def pattern(self, ri: int, seq: list[int], f: int) -> list[RouteStop]:
        """The docking/direction pattern of ROV ``ri``'s route (count mode: the fill-up
        pattern; else the battery-safe one)."""
        P, rv = self.P, self.P.rovs[ri]
        if P.count_mode:
            return self.fill_pattern(rv, seq)
        pat = safe_pattern(P, rv, seq, f)
        if pat is None:
            raise InfeasibleMission(
                f"{rv.id}: the scale heuristic found no battery-safe route for its "
                f"{len(seq)} cages with move_cost_per_m = {P.move_cost_per_m:g}")
        return pat

    # ------------------------------------------------------------------------ refinement
    def refine(self, stops: list[list[RouteStop]], finals: list[int],
               stop_at: float) -> list[SolvedRoute]:
        """Angles refined route by route, each given the clock's time left in proportion to
        its cages; a route cut short keeps the angles reached (still on the circles)."""
        P = self.P
        routes: list[SolvedRoute] = []
        sizes = [sum(1 for st in sp if st.cage is not None) for sp in stops]
        for ri, (sp, f) in enumerate(zip(stops, finals, strict=True)):
            rv = P.rovs[ri]
            if not sp:
                rt = empty_route(P, rv, f)
                assert rt is not None
                routes.append(rt)
                continue
            now = self.clock.now()
            share = sizes[ri] / max(1, sum(sizes[ri:]))
            until = now + max(0.0, stop_at - now) * share

            def over(until: float = until) -> bool:
                t = self.clock.now()
                return t > until or t > stop_at

            nodes = route_nodes(P, rv, sp, f)
            ref = refine_route(nodes, stop=over)
            self.moves += ref.sweeps
            if ref.sweeps == 0 or over():
                self.stopped_in = self.stopped_in or "refine"
            routes.append(SolvedRoute(tuple(sp), f, ref.thetas, ref.length_m,
                                      ref.lower_bound_m))
        return routes

    # ------------------------------------------------------------------------ driver
    def run(self) -> list[SolvedRoute]:
        """The scale mode's routes, one per ROV in world order."""
        seqs = self.construct()
        seqs = self.two_opt(seqs, self.clock.at_share(_TWO_OPT_SHARE))
        for ri, sq in enumerate(seqs):
            assert order_ok(sq, self.P.rovs[ri].ordered)
        finals = self.finals(seqs)
        stops = [self.pattern(ri, sq, finals[ri]) if sq else []
                 for ri, sq in enumerate(seqs)]
        return self.refine(stops, finals, self.clock.at_share(_REFINE_SHARE))


def scale_bound(P: Problem, check: Callable[[], bool] | None = None) -> float:
    """A lower bound (m) on every valid plan's total distance in ``O(n log n)`` (module
    docstring): in-legs, out-legs and the relaxed radial bound; 0 when ``check()`` says the
    time is up before it is computed."""
    n = P.n_cages
    if n == 0 or (check is not None and check()):
        return 0.0
    r = P.standoff_m
    cent = np.array(P.cage_xy, dtype=float).reshape(-1, 2)
    z_in = np.array(P.cage_z_entry, dtype=float).reshape(-1, 2)
    z_out = np.array(P.cage_z_exit, dtype=float).reshape(-1, 2)
    if n > 1:
        dist, _ = cKDTree(cent).query(cent, k=2)
        gap = np.maximum(np.asarray(dist)[:, 1] - 2 * r, 0.0)
    else:
        gap = np.full(1, math.inf)
    st = np.array(P.station_xy, dtype=float).reshape(-1, 2)
    h = np.abs(np.linalg.norm(cent[:, None, :] - st[None, :, :], axis=2) - r)  # (n, ns)
    from_station = np.min(np.hypot(h[:, :, None], z_in[:, None, :]), axis=(1, 2))
    to_station = np.min(np.hypot(h[:, :, None], z_out[:, None, :]), axis=(1, 2))
    from_start = np.full(n, math.inf)
    for rv in P.rovs:
        if rv.inspects:
            legs = np.array([min(rv.leg_start_cage[j]) for j in range(n)])
            from_start = np.minimum(from_start, legs)
    in_legs = float(np.minimum(np.minimum(gap, from_station), from_start).sum())
    out_legs = float(np.minimum(gap, to_station).sum())
    return max(in_legs, out_legs, _radial_relaxed(P, np.minimum(from_station, to_station)))


def _radial_relaxed(P: Problem, d_st: np.ndarray) -> float:
    """The radial bound (:func:`~aquachat.planning.exact.bounds.radial_bound`) with slot
    capacities dropped: each cage takes its cheapest slot type, m."""
    n = P.n_cages
    insp = [rv for rv in P.rovs if rv.inspects]
    if not insp:
        return 0.0
    q = max(min(max(rv.charge_inspections, rv.start_inspections), n) for rv in insp)
    best = 2.0 * d_st / max(q, 1)
    for rv in insp:
        k0 = min(rv.start_inspections, n)
        if k0 >= 1:
            a = np.array([min(rv.leg_start_cage[i]) if i in rv.allowed else math.inf
                          for i in range(n)])
            best = np.minimum(best, (a + d_st) / k0)
    return float(best.sum())
