"""Ruin-and-recreate search of the heuristic mode (issue 14): routes scored by their
refined length, not the lower-bound legs, and final stations by an assignment.

The lower-bound legs let an ROV arrive at one point of an inspection circle and leave from
another; the plan stands at one point, so a route's length after the refinement of its angles
is 0-10 % above its lower-bound length, and not in the same order over routes. This search
therefore scores a cage sequence by :func:`~aquachat.planning.exact.routes.quick_route_length`
of its docking dynamic programme's pattern for every final station (the refinement's
starting angles, with ``sweeps`` local angle sweeps: about 0.3 % above the refined length with
none, 1e-5 with two), and the fleet by

    value = DOCK_PENALTY * dockings + min over final-station assignments of the route lengths

(the stations' capacity, ``rovs_per_station``, kept by a min-cost assignment): fewest
dockings first, then distance, as the plan is judged.

Search (:func:`lns_search`): simulated annealing over ruin-and-recreate steps in the manner of
SISR (Christiaens and Vanden Berghe, *Transportation Science* 54, 2020): remove the cages near
a random seed cage (its nearest cages, strings of consecutive cages of the routes through them,
or random cages), reinsert them one by one in random order at their cheapest place over the
allowed routes (lower-bound or quick length, with a few positions skipped at random, "blinks"),
accept the result when it is better, or worse by less than the temperature allows; keep the
best. All randomness comes from the :class:`numpy.random.Generator` passed in, so the search
is deterministic for a seed unless the clock stops it first (or, with ``elapsed``, sets the
cooling).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from aquachat.planning.exact.objective import ObjectiveModel
from aquachat.planning.exact.patterns import (
    _extend_layer,
    _first_layer,
    _layer_finals,
    docking_dp,
    order_ok,
)
from aquachat.planning.exact.problem import Problem
from aquachat.planning.exact.routes import (
    RouteStop,
    empty_route,
    quick_route_length,
    route_nodes,
)

__all__ = [
    "DOCK_PENALTY_M",
    "BoundInsertion",
    "FleetScore",
    "LnsSettings",
    "MakespanScore",
    "bottleneck_assignment",
    "lns_search",
]

#: Search cost (m) of one intermediate docking (count mode; above any plan's length).
DOCK_PENALTY_M = 1e5
_INFEASIBLE_M = 1e9  # search cost of a route that cannot be flown
_Seqs = list[list[int]]


@dataclass(frozen=True)
class LnsSettings:
    """Parameters of :func:`lns_search`.

    Attributes
    ----------
    iterations : int
        Most ruin-and-recreate steps.
    stall : int
        Stop after this many steps without a new best.
    max_ruin : int
        Most cages removed per step.
    t_start, t_end : float
        Temperature (as a fraction of the mean leg length of the start solution) at the first
        and last step; it falls geometrically.
    blink : float
        Probability of skipping a candidate position during reinsertion.
    positions : int
        Routes longer than this are tried only at the positions next to the reinserted
        cage's nearest cages and at both ends.
    candidates : int
        With lower-bound reinsertion, the positions valued by the docking programme: the
        best by added centre-to-centre travel.
    exchange : float
        Probability that a step exchanges the tails of two routes (2-opt*) instead of a
        ruin and recreate.
    """

    iterations: int = 2000
    stall: int = 400
    max_ruin: int = 8
    t_start: float = 0.3
    t_end: float = 0.01
    blink: float = 0.02
    positions: int = 12
    candidates: int = 8
    exchange: float = 0.1


class FleetScore:
    """Route and fleet values of the search (module docstring), cached per sequence.

    Parameters
    ----------
    P : Problem
    bound_cost : callable
        ``(ROV index, sequence) -> `` lower-bound search cost (m, docking penalty included),
        as :meth:`aquachat.planning.exact.heuristic.Heuristic.cost`.
    sweeps : int
        Local angle sweeps of the quick length (0: starting angles only).
    flips : bool
        Also value the programme's pattern with the helix directions of one charge (or of
        every charge) reversed (rule 4's alternation kept), and keep the shortest: the
        lower-bound legs often tie the two directions that the refined length tells apart.
    """

    def __init__(self, P: Problem, bound_cost: Callable[[int, Sequence[int]], float],
                 sweeps: int = 0, flips: bool = False):
        self.P = P
        self.bound_cost = bound_cost
        self.sweeps = int(sweeps)
        self.flips = bool(flips)
        self.cache: dict[tuple[int, tuple[int, ...]], tuple[float, ...]] = {}
        self.slots = [f for f in range(P.n_stations) for _ in range(P.rovs_per_station)]
        self.evaluations = 0
        self.dock_penalty = DOCK_PENALTY_M  # fleet value of one intermediate docking

    def lengths(self, ri: int, seq: Sequence[int]) -> tuple[float, ...]:
        """Quick length (m) of ROV ``ri``'s route through ``seq`` per final station
        (:data:`_INFEASIBLE_M` where it cannot end there)."""
        key = (ri, tuple(seq))
        got = self.cache.get(key)
        if got is not None:
            return got
        P, rv = self.P, self.P.rovs[ri]
        out: list[float] = []
        if not seq:
            for f in range(P.n_stations):
                rt = empty_route(P, rv, f)
                out.append(_INFEASIBLE_M if rt is None else rt.length)
        else:
            bounds, pats = docking_dp(P, rv, seq)
            for f in range(P.n_stations):
                if not math.isfinite(bounds[f]):
                    out.append(_INFEASIBLE_M)
                    continue
                best = math.inf
                for stops in (_flipped(pats[f]) if self.flips else [pats[f]]):
                    self.evaluations += 1
                    best = min(best, quick_route_length(route_nodes(P, rv, stops, f),
                                                        self.sweeps))
                out.append(best)
        got = tuple(out)
        self.cache[key] = got
        return got

    def dockings(self, ri: int, seq: Sequence[int]) -> int:
        """Intermediate dockings of a route of ``len(seq)`` inspections (count mode)."""
        if not seq or not self.P.min_dockings:
            return 0
        return self.P.rovs[ri].least_dockings(len(seq)) or 0

    def route(self, ri: int, seq: Sequence[int]) -> float:
        """Search cost (m) of one route: docking penalty plus its least quick length."""
        return DOCK_PENALTY_M * self.dockings(ri, seq) + min(self.lengths(ri, seq))

    def fleet(self, seqs: _Seqs) -> float:
        """Search value (m) of a fleet: docking penalties plus the least total quick length
        over the final-station assignments within the stations' capacity."""
        docks = sum(self.dockings(ri, sq) for ri, sq in enumerate(seqs))
        rows = np.array([self.lengths(ri, sq) for ri, sq in enumerate(seqs)])
        cost = rows[:, self.slots]
        r, c = linear_sum_assignment(cost)
        return DOCK_PENALTY_M * docks + float(cost[r, c].sum())


def bottleneck_assignment(values: np.ndarray, lengths: np.ndarray) -> tuple[float, float,
                                                                          np.ndarray]:
    """Rows (ROVs) to columns (final-station slots) minimising the largest ``values`` entry,
    then the sum of ``lengths`` among the assignments with that largest value (bisection
    over the distinct values, each tried by a min-cost assignment).

    Returns
    -------
    (largest value, sum of lengths, column per row)
    """
    cand = np.unique(values[np.isfinite(values)])
    big = 1e18

    def at(limit: float) -> tuple[bool, float, np.ndarray]:
        cost = np.where(values <= limit, lengths, big)
        r, c = linear_sum_assignment(cost)
        total = float(cost[r, c].sum())
        return total < big, total, c

    lo, hi = 0, len(cand) - 1
    if hi < 0 or not at(float(cand[hi]))[0]:
        r, c = linear_sum_assignment(np.where(np.isfinite(values), values, big))
        return big, big, c
    while lo < hi:
        mid = (lo + hi) // 2
        if at(float(cand[mid]))[0]:
            hi = mid
        else:
            lo = mid + 1
    _, total, c = at(float(cand[lo]))
    return float(cand[lo]), total, c


class MakespanScore(FleetScore):
    """The search values of :class:`FleetScore` for the makespan (s): the fleet's value is
    ``dock_penalty * dockings + T + tie * sum of route times`` with ``T`` the least largest
    route time (:meth:`~aquachat.planning.exact.objective.ObjectiveModel.route_value` of the
    quick lengths) over the final-station assignments within capacity
    (:func:`bottleneck_assignment`), so equal makespans prefer the shorter fleet. Route costs
    (:meth:`route`, the reinsertion's) stay the quick lengths of :class:`FleetScore`: where a
    cage goes first is valued by the travel it adds.

    Parameters
    ----------
    model : ObjectiveModel
        The makespan model.
    tie : float
        Weight of the summed route times (default ``1e-4``).
    """

    def __init__(self, P: Problem, bound_cost: Callable[[int, Sequence[int]], float],
                 model: ObjectiveModel, sweeps: int = 0, flips: bool = False,
                 tie: float = 1e-4):
        super().__init__(P, bound_cost, sweeps, flips)
        self.model = model
        self.tie = float(tie)
        self.dock_penalty = 1e9  # above any makespan (s)

    def times(self, ri: int, seq: Sequence[int]) -> np.ndarray:
        """Route time (s) of ROV ``ri`` through ``seq`` per final station (``inf`` where it
        cannot end there)."""
        rv = self.P.rovs[ri]
        lengths = np.asarray(self.lengths(ri, seq), dtype=float)
        if not seq:
            out = np.array([0.0 if rv.capable and rv.at_station == f else
                            self.model.route_value(rv, L, (), 0, 1)
                            for f, L in enumerate(lengths)])
        else:
            m = rv.least_dockings(len(seq)) or 0
            out = np.array([self.model.route_value(rv, L, seq, m, len(seq) + m + 1)
                            for L in lengths])
        return np.where(lengths >= _INFEASIBLE_M, np.inf, out)

    def assignment(self, seqs: _Seqs) -> tuple[float, float, list[int]]:
        """Final stations of a fleet by the bottleneck assignment of the route times:
        ``(least largest time, summed time, final station per ROV)``."""
        values = np.array([self.times(ri, sq) for ri, sq in enumerate(seqs)])[:, self.slots]
        span, total, cols = bottleneck_assignment(
            values, np.where(np.isfinite(values), values, 1e18))
        return span, total, [self.slots[int(c)] for c in cols]

    def fleet(self, seqs: _Seqs) -> float:
        """Search value of a fleet (class docstring)."""
        docks = sum(self.dockings(ri, sq) for ri, sq in enumerate(seqs))
        span, total, _ = self.assignment(seqs)
        return self.dock_penalty * docks + span + self.tie * total


class BoundInsertion:
    """Lower-bound search costs (m, docking penalty included, as
    :meth:`aquachat.planning.exact.heuristic.Heuristic.cost`) of one cage inserted at several
    positions of a route, sharing the docking programme's prefix layers (count mode).

    The values equal those of the full dynamic programme
    (:func:`~aquachat.planning.exact.patterns.docking_dp`) of each new sequence."""

    def __init__(self, P: Problem):
        self.P = P
        self.evaluations = 0

    def values(self, ri: int, base: Sequence[int], c: int,
               positions: Sequence[int]) -> list[float]:
        """Search cost of ``base`` with cage ``c`` inserted at each of ``positions``."""
        P, rv = self.P, self.P.rovs[ri]
        k = len(base) + 1
        m = rv.least_dockings(k)
        if m is None or rv.start_inspections < 0:
            return [_INFEASIBLE_M] * len(positions)
        kc, k0 = min(rv.charge_inspections, k), min(rv.start_inspections, k)
        penalty = DOCK_PENALTY_M * m if P.min_dockings else 0.0
        prefix: list[dict] = []  # layer after base[:t + 1], as far as a position needs
        for t, j in enumerate(base[:max(positions, default=0)]):
            prefix.append(_first_layer(P, rv, j, k0, kc, m) if t == 0
                          else _extend_layer(P, prefix[-1], base[t - 1], j, kc, m))
        out = []
        for q in positions:
            self.evaluations += 1
            layer = (_first_layer(P, rv, c, k0, kc, m) if q == 0
                     else _extend_layer(P, prefix[q - 1], base[q - 1], c, kc, m))
            last = c
            for j in base[q:]:
                if not layer:
                    break
                layer = _extend_layer(P, layer, last, j, kc, m)
                last = j
            finals = _layer_finals(P, layer, last, m) if layer else [math.inf]
            best = min(finals)
            out.append(penalty + (best if math.isfinite(best) else _INFEASIBLE_M))
        return out


def _order_kept(seq: Sequence[int], ordered: Sequence[int]) -> bool:
    """True when the cages of ``ordered`` that ``seq`` holds appear in that order (a route
    being rebuilt may lack some of them)."""
    where = {c: q for q, c in enumerate(seq)}
    pos = [where[c] for c in ordered if c in where]
    return all(a < b for a, b in zip(pos, pos[1:], strict=False))


def _flipped(stops: Sequence[RouteStop]) -> list[list[RouteStop]]:
    """``stops`` and its variants with the directions of one charge segment, or of all,
    reversed (at most 3 segments flipped one by one)."""
    segment, seg = [], 0
    for st in stops:
        if st.cage is None:
            seg += 1
        segment.append(seg)
    n_seg = seg + 1
    variants: list[set[int]] = [set(), set(range(n_seg))]
    if 1 < n_seg <= 3:
        variants += [{k} for k in range(n_seg)]
    out = []
    for flip in variants:
        out.append([RouteStop(st.cage, 1 - st.direction) if st.cage is not None
                    and segment[t] in flip else st for t, st in enumerate(stops)])
    return out


def _insertion_positions(seq: list[int], near: set[int], limit: int) -> list[int]:
    """Positions of ``seq`` to try: all of them, or (longer than ``limit``) the ends and
    both sides of the cages in ``near``."""
    if len(seq) <= limit:
        return list(range(len(seq) + 1))
    out = {0, len(seq)}
    for q, c in enumerate(seq):
        if c in near:
            out.add(q)
            out.add(q + 1)
    return sorted(out)


class _Lns:
    """One run of :func:`lns_search` (state and the ruin and recreate steps)."""

    def __init__(self, P: Problem, score: FleetScore, settings: LnsSettings,
                 rng: np.random.Generator, insert_cost: Callable[[int, Sequence[int]], float],
                 bound: BoundInsertion | None):
        self.P, self.score, self.s, self.rng = P, score, settings, rng
        self.insert_cost, self.bound = insert_cost, bound
        cent = np.array(P.cage_xy, dtype=float).reshape(-1, 2)
        self.dist = np.linalg.norm(cent[:, None, :] - cent[None, :, :], axis=2)
        self.order = np.argsort(self.dist, axis=1, kind="stable")
        self.near = [set(int(j) for j in self.order[c, 1:1 + 6]) for c in range(P.n_cages)]
        self.owner = {c: ri for ri, rv in enumerate(P.rovs) for c in rv.required}
        self.hosts = [[ri for ri, rv in enumerate(P.rovs)
                       if c in rv.allowed and rv.inspects
                       and (c not in self.owner or self.owner[c] == ri)]
                      for c in range(P.n_cages)]
        xy = cent.reshape(-1, 2)
        sxy = np.array(P.station_xy, dtype=float).reshape(-1, 2)
        self.station_dist = np.linalg.norm(xy[:, None, :] - sxy[None, :, :], axis=2).min(axis=1)
        self.start_dist = [np.linalg.norm(xy - np.array(rv.start[:2]), axis=1) for rv in P.rovs]
        self.start_station = [float(np.linalg.norm(sxy - np.array(rv.start[:2]), axis=1).min())
                              for rv in P.rovs]
        self.steps = 0

    # ------------------------------------------------------------------ ruin
    def ruin(self, seqs: _Seqs) -> tuple[_Seqs, list[int]]:
        """``seqs`` without some cages, and those cages."""
        n = self.P.n_cages
        k = int(self.rng.integers(1, min(self.s.max_ruin, n) + 1))
        seed = int(self.rng.integers(n))
        kind = int(self.rng.integers(3))
        if kind == 0:  # the seed and its nearest cages
            removed = [int(j) for j in self.order[seed, :k]]
        elif kind == 1:  # strings of consecutive cages through the routes near the seed
            removed = self._strings(seqs, seed, k)
        else:  # random cages
            removed = [int(j) for j in self.rng.choice(n, size=k, replace=False)]
        gone = set(removed)
        return [[c for c in sq if c not in gone] for sq in seqs], removed

    def _strings(self, seqs: _Seqs, seed: int, k: int) -> list[int]:
        """Up to ``k`` cages: a string of consecutive cages from each route met in the seed's
        neighbourhood order, each at most ``k`` long and containing the met cage."""
        where = {c: (ri, q) for ri, sq in enumerate(seqs) for q, c in enumerate(sq)}
        removed: list[int] = []
        seen: set[int] = set()
        for c in self.order[seed]:
            if len(removed) >= k:
                break
            ri, q = where[int(c)]
            if ri in seen:
                continue
            seen.add(ri)
            sq = seqs[ri]
            length = int(self.rng.integers(1, min(len(sq), k - len(removed)) + 1))
            lo = int(self.rng.integers(max(0, q - length + 1), min(q, len(sq) - length) + 1))
            removed += sq[lo:lo + length]
        return removed

    def exchange(self, seqs: _Seqs) -> _Seqs | None:
        """Two routes exchange their tails after random cut points (2-opt*; whole routes
        when both cuts are at the start); None when a cage may not change hands."""
        ri, rj = (int(x) for x in self.rng.choice(len(seqs), size=2, replace=False))
        a, b = seqs[ri], seqs[rj]
        p = int(self.rng.integers(len(a) + 1))
        q = int(self.rng.integers(len(b) + 1))
        new_a, new_b = a[:p] + b[q:], b[:q] + a[p:]
        pairs = ((ri, new_a), (rj, new_b))
        if any(r not in self.hosts[c] for r, new in pairs for c in new):
            return None
        if not all(order_ok(new, self.P.rovs[r].ordered) for r, new in pairs):
            return None
        out = [list(sq) for sq in seqs]
        out[ri], out[rj] = new_a, new_b
        return out

    # ------------------------------------------------------------------ recreate
    def recreate(self, seqs: _Seqs, removed: list[int]) -> _Seqs | None:
        """Reinsert ``removed`` in random order, each at its cheapest place (None: a cage
        found no place)."""
        out = [list(sq) for sq in seqs]
        cur = {ri: self.insert_cost(ri, sq) for ri, sq in enumerate(out)}
        for c in (removed[int(i)] for i in self.rng.permutation(len(removed))):
            best: tuple[float, int, int] | None = None
            for ri, positions in self._candidates(out, c).items():
                base = out[ri]
                for q, v in zip(positions, self._values(ri, base, c, positions), strict=True):
                    delta = v - cur[ri]
                    if best is None or delta < best[0]:
                        best = (delta, ri, q)
            if best is None:
                return None
            delta, ri, q = best
            out[ri] = out[ri][:q] + [c] + out[ri][q:]
            cur[ri] += delta
        return out

    def _candidates(self, seqs: _Seqs, c: int) -> dict[int, list[int]]:
        """Route -> positions where cage ``c`` is valued: all allowed ones less the blinks;
        in bound mode only the :attr:`LnsSettings.candidates` best by centre distances
        (with the docking penalty of a longer route)."""
        P, s = self.P, self.s
        cands: list[tuple[float, int, int]] = []
        for ri in self.hosts[c]:
            base = seqs[ri]
            ordered = P.rovs[ri].ordered
            positions = _insertion_positions(base, self.near[c], s.positions)
            skip = self.rng.random(len(positions)) < s.blink
            extra = 0.0
            if self.bound is not None and P.min_dockings:
                rv = P.rovs[ri]
                extra = DOCK_PENALTY_M * ((rv.least_dockings(len(base) + 1) or 0)
                                          - (rv.least_dockings(len(base)) or 0))
            for q, blink in zip(positions, skip, strict=True):
                if blink or (ordered and not _order_kept(base[:q] + [c] + base[q:], ordered)):
                    continue
                cheap = extra + (self._cheap_delta(ri, base, q, c)
                                 if self.bound is not None else 0.0)
                cands.append((cheap, ri, q))
        if self.bound is not None:
            cands.sort()
            cands = cands[:s.candidates]
        out: dict[int, list[int]] = {}
        for _, ri, q in sorted(cands, key=lambda t: (t[1], t[2])):
            out.setdefault(ri, []).append(q)
        return out

    def _cheap_delta(self, ri: int, base: list[int], q: int, c: int) -> float:
        """Added centre-to-centre travel (m) of cage ``c`` at position ``q`` of ``base``
        (start, cage centres, the nearest station at the end)."""
        d = self.dist
        a = self.start_dist[ri][c] if q == 0 else d[base[q - 1], c]
        if q < len(base):
            b_new = d[c, base[q]]
            b_old = self.start_dist[ri][base[q]] if q == 0 else d[base[q - 1], base[q]]
        else:
            b_new = self.station_dist[c]
            b_old = (self.station_dist[base[q - 1]] if q > 0
                     else self.start_station[ri])
        return float(a + b_new - b_old)

    def _values(self, ri: int, base: list[int], c: int, positions: list[int]) -> list[float]:
        """Insertion cost of each position: shared prefix layers (bound mode) or one
        evaluation per new sequence."""
        if self.bound is not None:
            return self.bound.values(ri, base, c, positions)
        return [self.insert_cost(ri, base[:q] + [c] + base[q:]) for q in positions]

    # ------------------------------------------------------------------ driver
    def run(self, seqs: _Seqs, stop: Callable[[], bool],
            elapsed: Callable[[], float] | None) -> tuple[_Seqs, bool]:
        """Best fleet found from ``seqs``; True when ``stop`` ended the search."""
        value = self.score.fleet
        cur, cur_v = [list(sq) for sq in seqs], value(seqs)
        best, best_v = cur, cur_v
        legs = sum(len(sq) + 1 for sq in seqs if sq) or 1
        docks = sum(self.score.dockings(ri, sq) for ri, sq in enumerate(seqs))
        mean_leg = max(1e-6, (cur_v - self.score.dock_penalty * docks) / legs)
        t0, t1 = self.s.t_start * mean_leg, self.s.t_end * mean_leg
        iters = max(1, self.s.iterations)
        since_best = 0
        for it in range(iters):
            if stop():
                return best, True
            if since_best >= self.s.stall:
                break
            self.steps += 1
            progress = it / iters if elapsed is None else max(it / iters, min(1.0, elapsed()))
            temp = t0 * (t1 / t0) ** progress
            if len(cur) > 1 and self.rng.random() < self.s.exchange:
                cand = self.exchange(cur)
            else:
                partial, removed = self.ruin(cur)
                cand = self.recreate(partial, removed)
            since_best += 1
            if cand is None:
                continue
            v = value(cand)
            if v < cur_v - 1e-9 or self.rng.random() < math.exp(-(v - cur_v) / temp):
                cur, cur_v = cand, v
                if v < best_v - 1e-9:
                    best, best_v, since_best = cand, v, 0
        return best, False


def lns_search(P: Problem, seqs: _Seqs, score: FleetScore, rng: np.random.Generator,
               stop: Callable[[], bool], settings: LnsSettings | None = None,
               insert_cost: Callable[[int, Sequence[int]], float] | None = None,
               bound: BoundInsertion | None = None,
               elapsed: Callable[[], float] | None = None) -> tuple[_Seqs, int, bool]:
    """Simulated-annealing ruin-and-recreate search from ``seqs`` (module docstring).

    Parameters
    ----------
    P : Problem
    seqs : list of list of int
        Start solution: per ROV its cages in visiting order (every cage once, assignments
        and orders kept).
    score : FleetScore
        The values searched over.
    rng : numpy.random.Generator
        The only source of randomness.
    stop : callable
        Read before every step; True ends the search with the best fleet so far.
    settings : LnsSettings, optional
    insert_cost : callable, optional
        Route cost the reinsertion compares (default ``score.route``; the heuristic passes
        the lower-bound cost on large worlds, where it is cheaper).
    bound : BoundInsertion, optional
        When given, the reinsertion's candidates are valued by it (lower-bound costs with
        shared prefix layers; ``insert_cost`` must then be the same lower-bound cost).
    elapsed : callable, optional
        Share (0..1) of the search's time used; the temperature falls with the larger of it
        and the share of ``settings.iterations`` made, so a search the clock cuts short has
        cooled down by then (None: by the steps only).

    Returns
    -------
    (seqs, steps, stopped)
        The best fleet, the steps made, and whether ``stop`` ended the search.
    """
    if P.n_cages == 0:
        return seqs, 0, False
    run = _Lns(P, score, settings or LnsSettings(), rng, insert_cost or score.route, bound)
    best, stopped = run.run(seqs, stop, elapsed)
    return best, run.steps, stopped
