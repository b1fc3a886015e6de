"""The exact mode of the planner: best-first search over work splits with bounds.

For every ROV, every admissible ordered cage sequence is scored per final station by the
docking dynamic programme on lower-bound legs
(:func:`~aquachat.planning.exact.patterns.sequence_bounds`). Work splits (a cage subset and a
final station per ROV, every cage once, station capacities kept) are processed best-first by
the sum of these bounds; for each ROV part the discrete routes are refined in increasing order
of their bound until the bound of the next one reaches the best refined length. The lower
bound returned is the least, over all discrete solutions, of their certified bound (refined)
or their leg bound (pruned or cut off by the time limit).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

from aquachat.planning.exact.objective import ObjectiveModel
from aquachat.planning.exact.patterns import enumerate_patterns, sequence_bounds
from aquachat.planning.exact.problem import Problem
from aquachat.planning.exact.routes import INF_ROUTE, SolvedRoute, empty_route, refine_stops

__all__ = ["CHECK_EVERY", "MAX_SPLITS", "TIE_RTOL", "Clock", "ExactSearch", "TooLarge"]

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
    """

    def __init__(self, P: Problem, clock: Clock, objective: ObjectiveModel | None = None):
        self.P = P
        self.clock = clock
        self.objective = (objective if objective is not None and objective.name != "distance"
                          else None)
        self.distance_lower = math.inf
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
        distance. Both by :meth:`_branch_and_bound`."""
        self.build_tables()
        combos = self.combos()
        obj = self.objective
        if obj is None:
            return self._branch_and_bound(combos, _distance_part_lower, _add_up,
                                          _distance_score)
        self.distance_lower = min(
            (math.fsum(self.table[ri][sub][f] for ri, (sub, f) in enumerate(ch))
             for _, ch in combos), default=math.inf)
        return self._branch_and_bound(combos, self._objective_part_lower, obj.aggregate,
                                      self._objective_score)

    def _branch_and_bound(self, combos: list[tuple[float, _Split]], part_lower: _PartLower,
                          combine: Callable[[list[float]], float], score: _Score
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

        Returns
        -------
        (routes, lower bound) or None
            None when no split is feasible; the bound is the least over the splits of their
            certified bound (solved) or their split bound (cut off by the time limit), and no
            more than the best value.
        """
        best: list[SolvedRoute] | None = None
        best_val, best_tie = math.inf, math.inf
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
            for ri, (subset, f) in enumerate(choice):
                rt, plb = self.solve_part(ri, subset, f)
                part_lbs.append(part_lower(ri, subset, f, plb))
                if rt is not None:
                    parts.append(rt)
            lower = min(lower, combine(part_lbs))
            if len(parts) < len(choice):  # some part has no valid route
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
