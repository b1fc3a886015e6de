"""The exact mode of the planner: best-first search over work splits with bounds.

For every ROV, every admissible ordered cage sequence is scored per final station by the
docking dynamic programme on lower-bound legs
(:func:`~aquachat.planning.exact.patterns.sequence_bounds`). Work splits (a cage subset and a
final station per ROV, every cage once, station capacities kept) are processed best-first by
the sum of these bounds; for each ROV part the discrete routes are refined in increasing order
of their bound until the bound of the next one reaches the best refined length. The lower
bound returned is the least, over all discrete solutions, of their certified bound (refined)
or their leg bound (pruned or cut off by the time limit).

Makespan tolerance (:data:`~aquachat.planning.exact.objective.DEFAULT_MAKESPAN_TOLERANCE_S`).
With the makespan objective and a tolerance ``tol > 0`` s the search runs twice over the same
tables and solved parts: first the least makespan ``T1`` (with its bound), then the least
total distance among the work splits whose makespan is at most ``T1 + tol`` -- the same
branch-and-bound loop with the cap as a prune (:class:`Cap`): a split whose makespan bound
exceeds the cap holds no admissible plan and is dropped, bound included; a split whose solved
routes exceed it is not a candidate but keeps its distance bound (its certified routes may be
shorter). Per part the least-distance route is also the least-makespan one
(:mod:`~aquachat.planning.exact.objective`), so the cap loses no admissible plan. The least
makespan's plan is the incumbent of the second search, so a time limit there still returns a
plan within the cap.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

from aquachat.planning.exact.objective import ObjectiveModel
from aquachat.planning.exact.patterns import enumerate_patterns, sequence_bounds
from aquachat.planning.exact.problem import Problem
from aquachat.planning.exact.routes import INF_ROUTE, SolvedRoute, empty_route, refine_stops

__all__ = ["CHECK_EVERY", "MAX_SPLITS", "TIE_RTOL", "Cap", "Clock", "ExactSearch", "TooLarge",
           "within_cap"]

#: Most work splits the exact mode enumerates before giving up (:class:`TooLarge`).
MAX_SPLITS = 200_000
#: Relative tolerance within which two totals count as tied (the makespan decides).
TIE_RTOL = 1e-9
#: Sequences scored (or work splits visited) between two deadline checks while the tables and
#: the splits are built.
CHECK_EVERY = 4096

_Split = tuple[tuple[frozenset[int], int], ...]  # per ROV: (cage subset, final station)
#: ``(rov index, subset, final station, certified distance bound m) -> part bound``.
_PartLower = Callable[[int, frozenset[int], int, float], float]
#: ``(split, routes) -> (value, tie-break)``.
_Score = Callable[[_Split, list[SolvedRoute]], tuple[float, float]]


def within_cap(value: float, limit: float) -> bool:
    """True when ``value`` is at most ``limit`` up to :data:`TIE_RTOL` relative (the float
    noise within which two values count as equal): a plan exactly at the limit is admitted,
    one above it by more than the noise is not."""
    return value <= limit + TIE_RTOL * abs(limit)


@dataclass(frozen=True)
class Cap:
    """A constraint on a second measure of a work split: admissible when the measure is at
    most :attr:`limit` (:func:`within_cap`); the makespan tolerance's
    ``makespan <= T1 + tol``.

    Attributes
    ----------
    limit : float
        The cap (the measure's unit; s for the makespan).
    part_lower : callable
        ``(rov index, subset, final station, certified distance bound m) -> bound`` of the
        measure of one part.
    combine : callable
        The split's measure bound from its parts' bounds (max for the makespan).
    value : callable
        ``(split, routes) -> measure`` of a solved split.
    """

    limit: float
    part_lower: _PartLower
    combine: Callable[[list[float]], float]
    value: Callable[[_Split, list[SolvedRoute]], float]


class TooLarge(Exception):
    """The exact mode's enumeration of work splits exceeds :data:`MAX_SPLITS`, or the deadline
    passed while the tables or the splits were built (then :attr:`ExactSearch.timed_out`)."""


class Clock:
    """A time budget: ``limit`` seconds from construction, read through ``now``.

    Parameters
    ----------
    limit : float
        Budget (s).
    now : callable, optional
        Time source (s); default :func:`time.perf_counter`. Tests inject a fake clock to check
        that the time limit is honoured without depending on the machine's speed.
    """

    def __init__(self, limit: float, now: Callable[[], float] = time.perf_counter):
        self.now = now
        self.t0 = now()
        self.deadline = self.t0 + limit

    def left(self) -> float:
        """Seconds left (negative when over)."""
        return self.deadline - self.now()

    def over(self) -> bool:
        """True when the deadline has passed."""
        return self.now() > self.deadline

    def at_share(self, share: float) -> float:
        """The time (clock units, s) when ``share`` of the budget has passed."""
        return self.t0 + share * (self.deadline - self.t0)

    def rest(self) -> Clock:
        """A clock on the same time source and deadline that starts now: its shares are
        shares of the time left (so a stage after another gets its share of what remains)."""
        c = Clock(0.0, self.now)
        c.deadline = self.deadline
        return c


class ExactSearch:
    """Best-first exact search (see the module docstring).

    Attributes
    ----------
    nodes : int
        Sequences scored plus routes refined.
    seqs : list of dict
        Per ROV: cage subset -> list of (ordered sequence, bound per final station, m).
    table : list of dict
        Per ROV: cage subset -> least bound per final station (m) over its sequences.
    complete : bool
        False when the time limit or the split cap cut the search short.
    timed_out : bool
        True when the time limit cut it short.
    objective : ObjectiveModel or None
        What is minimised after the dockings (None: total distance, the original search).
    distance_lower : float
        With another objective: a lower bound (m) of the total travel of any plan with the
        least dockings (the least sum of the parts' leg bounds over the work splits).
    makespan_tolerance_s : float
        Makespan tolerance (s) applied by :meth:`run`: 0 unless the objective is the makespan
        and a tolerance > 0 was given.
    least_value : float
        With a tolerance: ``T1``, the least makespan (s) the first search found (its plan's
        value; inf before :meth:`run` or without a tolerance).
    least_lower : float
        With a tolerance: the first search's lower bound (s) of the least makespan.
    capped_distance : float
        With a tolerance: total distance (m) of the returned plan (the least found among
        plans of makespan <= ``least_value + makespan_tolerance_s``).
    capped_distance_lower : float
        With a tolerance: a lower bound (m) of the total distance of the fewest-docking
        plans whose makespan is at most ``least_value + makespan_tolerance_s``.
    """

    def __init__(self, P: Problem, clock: Clock, objective: ObjectiveModel | None = None,
                 makespan_tolerance_s: float = 0.0):
        self.P = P
        self.clock = clock
        self.objective = (objective if objective is not None and objective.name != "distance"
                          else None)
        uses_tol = self.objective is not None and self.objective.name == "makespan"
        self.makespan_tolerance_s = float(makespan_tolerance_s) if uses_tol else 0.0
        self.distance_lower = math.inf
        self.least_value = math.inf
        self.least_lower = math.inf
        self.capped_distance = math.inf
        self.capped_distance_lower = math.inf
        self.nodes = 0
        self.seqs: list[dict[frozenset[int], list[tuple[tuple[int, ...], list[float]]]]] = []
        self.table: list[dict[frozenset[int], list[float]]] = []
        self.memo: dict[tuple[int, frozenset[int], int], tuple[SolvedRoute | None, float]] = {}
        self.complete = True
        self.timed_out = False
        self._ticks = 0

    def _tick(self) -> None:
        """Every :data:`CHECK_EVERY` calls, read the clock; past the deadline raise
        :class:`TooLarge` with :attr:`timed_out` set."""
        self._ticks += 1
        if self._ticks % CHECK_EVERY == 0 and self.clock.over():
            self.timed_out = True
            raise TooLarge

    def build_tables(self) -> None:
        """Score every admissible sequence of every ROV (:attr:`seqs`, :attr:`table`)."""
        P = self.P
        for rv in P.rovs:
            by_set: dict[frozenset[int], list[tuple[tuple[int, ...], list[float]]]] = {}
            tab: dict[frozenset[int], list[float]] = {}
            tab[frozenset()] = [(empty_route(P, rv, f) or INF_ROUTE).length
                                for f in range(P.n_stations)]
            if rv.inspects:
                for seq, bounds in sequence_bounds(P, rv):
                    self.nodes += 1
                    self._tick()
                    key = frozenset(seq)
                    by_set.setdefault(key, []).append((seq, bounds))
                    old = tab.get(key)
                    tab[key] = bounds if old is None else [min(a, b) for a, b in
                                                           zip(old, bounds, strict=True)]
            self.seqs.append(by_set)
            self.table.append(tab)

    def solve_part(self, ri: int, subset: frozenset[int],
                   f: int) -> tuple[SolvedRoute | None, float]:
        """Best route of ROV ``ri`` over ``subset`` ending at ``f``: (route, certified bound
        in m)."""
        key = (ri, subset, f)
        if key in self.memo:
            return self.memo[key]
        P, rv = self.P, self.P.rovs[ri]
        if not subset:
            rt = empty_route(P, rv, f)
            res = (rt, rt.lower if rt is not None else math.inf)
            self.memo[key] = res
            return res
        cands = sorted(((b[f], seq) for seq, b in self.seqs[ri].get(subset, ())
                        if math.isfinite(b[f])), key=lambda x: x[0])
        best: SolvedRoute | None = None
        lower = math.inf
        for bound, seq in cands:
            ub = best.length if best is not None else math.inf
            if bound >= ub * (1 - 1e-12):
                break
            if self.clock.over():
                self.complete = False
                self.timed_out = True
                lower = min(lower, bound)
                break
            for pbound, stops in enumerate_patterns(P, rv, seq, f, ub):
                ub = best.length if best is not None else math.inf
                if pbound >= ub * (1 - 1e-12):
                    break
                rt = refine_stops(P, rv, stops, f)
                self.nodes += 1
                if rt is None:
                    continue
                lower = min(lower, max(pbound, rt.lower))
                if best is None or rt.length < best.length:
                    best = rt
        if best is not None:
            lower = min(lower, best.length)
        res = (best, lower)
        self.memo[key] = res
        return res

    def _fewest_dockings(self, out: list[tuple[float, _Split]]) -> list[tuple[float, _Split]]:
        """The splits whose fleet docking count (count mode) is the least."""
        P = self.P

        def docks(choice: _Split) -> int:
            return sum(P.rovs[ri].least_dockings(len(sub)) or 0
                       for ri, (sub, _) in enumerate(choice))

        counted = [(docks(ch), b, ch) for b, ch in out]
        least = min(c[0] for c in counted)
        return [(b, ch) for d, b, ch in counted if d == least]

    def combos(self) -> list[tuple[float, _Split]]:
        """Every work split with a finite bound, sorted by the sum of the parts' bounds (m);
        with dockings minimised, only those of the least fleet docking count."""
        P = self.P
        all_cages = frozenset(range(P.n_cages))
        out: list[tuple[float, _Split]] = []
        nr = len(P.rovs)
        # cages some later ROV can still take
        later_sets = [frozenset().union(*(s for q in range(i + 1, nr) for s in self.table[q]))
                      for i in range(nr)]

        def rec(i: int, covered: frozenset[int], used: tuple[int, ...], cost: float,
                choice: _Split) -> None:
            if len(out) > MAX_SPLITS:
                raise TooLarge
            self._tick()
            if i == nr:
                if covered == all_cages:
                    out.append((cost, choice))
                return
            rest = all_cages - covered
            obj = self.objective
            for subset, bounds in self.table[i].items():
                if subset & covered:
                    continue
                if not (rest - subset) <= later_sets[i]:
                    continue
                for f in range(P.n_stations):
                    if used.count(f) >= P.rovs_per_station or not math.isfinite(bounds[f]):
                        continue
                    used2 = (*used, f)
                    if obj is None:
                        part = bounds[f]
                    else:
                        part = obj.part_bound(P, P.rovs[i], sorted(subset), f, bounds[f])
                    rec(i + 1, covered | subset, used2,
                        max(cost, part) if obj is not None and obj.uses_max else cost + part,
                        (*choice, (subset, f)))

        rec(0, frozenset(), (), 0.0, ())
        if P.count_mode and P.min_dockings and out:
            out = self._fewest_dockings(out)
        out.sort(key=lambda x: x[0])
        return out

    def run(self) -> tuple[list[SolvedRoute], float] | None:
        """Best plan's routes (one per ROV) and the lower bound (m; with another
        :attr:`objective`, in its unit); None: no feasible split found (infeasible when
        :attr:`complete`).

        Total distance: the work splits in order of their distance bound, ties in total
        (1e-9 relative) to the smaller longest route. Makespan or energy: the splits in order
        of their objective bound; per part the least-distance route (the least value for its
        shape, :mod:`~aquachat.planning.exact.objective`); ties in value to the smaller total
        distance. Both by :meth:`_branch_and_bound`. With a :attr:`makespan_tolerance_s`
        > 0, then the least total distance among the splits of makespan at most the least
        found plus the tolerance (:meth:`least_distance_within`); the bound returned stays
        the bound of the least makespan."""
        self.build_tables()
        combos = self.combos()
        obj = self.objective
        if obj is None:
            return self._branch_and_bound(combos, _distance_part_lower, _add_up,
                                          _distance_score)
        self.distance_lower = min(
            (self._split_distance_bound(ch) for _, ch in combos), default=math.inf)
        got = self._branch_and_bound(combos, self._objective_part_lower, obj.aggregate,
                                     self._objective_score)
        if got is None or self.makespan_tolerance_s <= 0:
            return got
        routes, lower = got
        self.least_value = self._makespan_of(tuple(self._split_of(routes)), routes)
        self.least_lower = lower
        capped = self.least_distance_within(combos, routes,
                                            self.least_value + self.makespan_tolerance_s)
        return capped, lower

    def tolerance_proven(self, rtol: float) -> bool:
        """With a tolerance, after :meth:`run`: True when both searches closed within ``rtol``
        relative (the least makespan's bound meets ``least_value``, and the capped distance
        bound meets ``capped_distance``) and no limit cut them short."""
        if not (self.complete and math.isfinite(self.least_value)):
            return False
        closed_t = self.least_value - self.least_lower <= rtol * self.least_value
        closed_d = (self.capped_distance - self.capped_distance_lower
                    <= rtol * self.capped_distance)
        return bool(closed_t and closed_d)

    def least_distance_within(self, combos: list[tuple[float, _Split]],
                              incumbent: list[SolvedRoute], limit_s: float
                              ) -> list[SolvedRoute]:
        """Routes of the least total distance (m) among the work splits whose makespan is at
        most ``limit_s`` (:func:`within_cap`), ties to the smaller makespan.

        Parameters
        ----------
        combos : list of (makespan bound s, split)
            The splits of the first search (:meth:`combos`); those whose bound exceeds the
            cap are dropped before solving anything.
        incumbent : list of SolvedRoute
            A plan within the cap (the least makespan's): what is returned when no split
            beats it (or the time limit stops the search first).
        limit_s : float
            The cap (s).

        Returns
        -------
        list of SolvedRoute
            Sets :attr:`capped_distance` and :attr:`capped_distance_lower`.
        """
        candidates = [(self._split_distance_bound(ch), ch) for mk, ch in combos
                      if within_cap(mk, limit_s)]
        candidates.sort(key=lambda x: x[0])
        cap = Cap(limit_s, self._objective_part_lower, self._objective_aggregate,
                  self._makespan_of)
        inc_score = (math.fsum(rt.length for rt in incumbent),
                     self._makespan_of(tuple(self._split_of(incumbent)), incumbent))
        got = self._branch_and_bound(candidates, _distance_part_lower, _add_up,
                                     self._capped_distance_score, cap=cap,
                                     incumbent=(incumbent, inc_score))
        assert got is not None  # the incumbent is within the cap
        routes, lower = got
        self.capped_distance = math.fsum(rt.length for rt in routes)
        self.capped_distance_lower = min(lower, self.capped_distance)
        return routes

    def _split_of(self, routes: list[SolvedRoute]) -> list[tuple[frozenset[int], int]]:
        """Per ROV (cage subset, final station) of solved routes (an ROV that stays: its
        start station, -1 when it has none)."""
        out = []
        for ri, rt in enumerate(routes):
            sub = frozenset(st.cage for st in rt.stops if st.cage is not None)
            f = rt.final if rt.final is not None else self.P.rovs[ri].at_station
            out.append((sub, -1 if f is None else f))
        return out

    def _split_distance_bound(self, choice: _Split) -> float:
        """The split's distance bound (m): the sum of its parts' table bounds."""
        return math.fsum(self.table[ri][sub][f] for ri, (sub, f) in enumerate(choice))

    def _objective_aggregate(self, values: list[float]) -> float:
        assert self.objective is not None
        return self.objective.aggregate(values)

    def _makespan_of(self, choice: _Split, parts: list[SolvedRoute]) -> float:
        """The split's value under :attr:`objective` (s for the makespan)."""
        return self._objective_score(choice, parts)[0]

    def _capped_distance_score(self, choice: _Split,
                               parts: list[SolvedRoute]) -> tuple[float, float]:
        """(total distance m, makespan s) of a feasible split: ties to the sooner plan."""
        return math.fsum(p.length for p in parts), self._makespan_of(choice, parts)

    def _branch_and_bound(self, combos: list[tuple[float, _Split]], part_lower: _PartLower,
                          combine: Callable[[list[float]], float], score: _Score,
                          cap: Cap | None = None,
                          incumbent: tuple[list[SolvedRoute], tuple[float, float]] | None = None
                          ) -> tuple[list[SolvedRoute], float] | None:
        """The one branch-and-bound loop over the sorted work splits ``combos``.

        Parameters
        ----------
        combos : list of (bound, split)
            Work splits sorted by their bound (the unit of the objective).
        part_lower : callable
            ``(rov index, subset, final station, certified distance bound m) -> bound`` of one
            part in the objective's unit.
        combine : callable
            The fleet's bound from the parts' bounds (sum, or max for the makespan).
        score : callable
            ``(split, routes) -> (value, tie-break)`` of a feasible split; the least value
            wins, a tie within 1e-9 relative goes to the smaller tie-break.
        cap : Cap, optional
            A constraint on a second measure: a split whose measure bound exceeds it is
            dropped (its bound too: it holds no admissible plan), a solved split whose routes
            exceed it is no candidate (its bound stays).
        incumbent : (routes, (value, tie-break)), optional
            An admissible plan to start from (returned unless a split beats it).

        Returns
        -------
        (routes, lower bound) or None
            None when no split is feasible; the bound is the least over the splits of their
            certified bound (solved) or their split bound (cut off by the time limit), and no
            more than the best value.
        """
        best: list[SolvedRoute] | None = None
        best_val, best_tie = math.inf, math.inf
        if incumbent is not None:
            best, (best_val, best_tie) = incumbent
        lower = math.inf
        for bound, choice in combos:
            if bound > best_val * (1 + TIE_RTOL) + 1e-12:
                break
            if self.clock.over():
                self.complete = False
                self.timed_out = True
                lower = min(lower, bound)
                break
            parts: list[SolvedRoute] = []
            part_lbs: list[float] = []
            cap_lbs: list[float] = []
            for ri, (subset, f) in enumerate(choice):
                rt, plb = self.solve_part(ri, subset, f)
                part_lbs.append(part_lower(ri, subset, f, plb))
                if cap is not None:
                    cap_lbs.append(cap.part_lower(ri, subset, f, plb))
                if rt is not None:
                    parts.append(rt)
            if cap is not None and not within_cap(cap.combine(cap_lbs), cap.limit):
                continue  # no plan of this split is admissible
            lower = min(lower, combine(part_lbs))
            if len(parts) < len(choice):  # some part has no valid route
                continue
            if cap is not None and not within_cap(cap.value(choice, parts), cap.limit):
                continue
            val, tie = score(choice, parts)
            if val < best_val * (1 - TIE_RTOL) or (val <= best_val * (1 + TIE_RTOL)
                                                    and tie < best_tie):
                best, best_val, best_tie = parts, val, tie
        if best is None:
            return None
        return best, min(lower, best_val)

    def _route_value(self, ri: int, subset: frozenset[int], rt: SolvedRoute) -> float:
        """Value of a solved part under :attr:`objective`."""
        assert self.objective is not None
        if rt.final is None:
            return 0.0
        docks = sum(1 for st in rt.stops if st.cage is None)
        return self.objective.route_value(self.P.rovs[ri], rt.length, sorted(subset), docks,
                                          len(rt.stops) + 1)

    def _objective_part_lower(self, ri: int, subset: frozenset[int], f: int,
                              plb: float) -> float:
        """Bound of one part in :attr:`objective`'s unit from its distance bound ``plb``
        (m)."""
        assert self.objective is not None
        if not math.isfinite(plb):
            return math.inf
        return self.objective.part_bound(self.P, self.P.rovs[ri], sorted(subset), f, plb)

    def _objective_score(self, choice: _Split,
                         parts: list[SolvedRoute]) -> tuple[float, float]:
        """(value under :attr:`objective`, total distance m) of a feasible split."""
        assert self.objective is not None
        val = self.objective.aggregate(self._route_value(ri, sub, rt) for ri, ((sub, _), rt)
                                       in enumerate(zip(choice, parts, strict=True)))
        return val, math.fsum(p.length for p in parts)


def _add_up(values: list[float]) -> float:
    """Sum of ``values`` added left to right (the distance bound's summation)."""
    total = 0.0
    for v in values:
        total += v
    return total


def _distance_part_lower(ri: int, subset: frozenset[int], f: int, plb: float) -> float:
    """A part's distance bound (m) is its certified bound."""
    return plb


def _distance_score(choice: _Split, parts: list[SolvedRoute]) -> tuple[float, float]:
    """(total distance, longest route) of a feasible split (m)."""
    return math.fsum(p.length for p in parts), max(p.length for p in parts)
