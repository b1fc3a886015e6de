"""The heuristic mode of the planner, for instances too large for the exact search.

Steps (:meth:`Heuristic.run`): cheapest insertion on centre distances
(:meth:`~Heuristic.construct`); local search (:meth:`~Heuristic.improve`: relocation of one
cage next to one of its nearest cages or to either end of any allowed route, best move per cage;
2-opt inside routes); then, in count mode, simulated-annealing ruin and recreate
(:meth:`~Heuristic.anneal`, :mod:`~aquachat.planning.exact.lns`: routes valued by their
refined length, estimated, final stations by an assignment; steps from a
``numpy.random.Generator`` seeded with ``seed``), with move cost the deterministic
large-neighbourhood search (:meth:`~Heuristic.ruin_recreate`) alternating with the local
search; then :meth:`~Heuristic.finish`: final stations by a min-cost assignment on the refined
routes, short routes re-solved exactly (:meth:`~Heuristic.polish`), final stations re-assigned
on the true last positions (:meth:`~Heuristic.retarget_finals`).

Routes are scored by the docking dynamic programme on lower-bound legs plus a large penalty per
docking (so the fleet's dockings are minimised first, count mode); with
``move_cost_per_m > 0`` by the battery-safe pattern
(:func:`~aquachat.planning.exact.patterns.safe_pattern`). All time checks read the
:class:`~aquachat.planning.exact.search.Clock`. Deterministic for a seed unless the time limit
cuts a step short.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from aquachat.planning.exact.balance import route_value
from aquachat.planning.exact.lns import (
    BoundInsertion,
    FleetScore,
    LnsSettings,
    MakespanScore,
    lns_search,
)
from aquachat.planning.exact.objective import ObjectiveModel
from aquachat.planning.exact.patterns import docking_dp, order_ok, pattern_bound, safe_pattern
from aquachat.planning.exact.problem import InfeasibleMission, Problem
from aquachat.planning.exact.routes import INF_ROUTE, SolvedRoute, empty_route, refine_stops
from aquachat.planning.exact.routes import with_final as route_with_final
from aquachat.planning.exact.search import Clock, ExactSearch

__all__ = ["INFEASIBLE_M", "Heuristic"]

#: Search cost (m) of a route that breaks the battery rule.
INFEASIBLE_M = 1e9
_DOCK_PENALTY_M = 1e5  # search cost of one intermediate docking (count mode), m
_NEIGHBOURS = 8  # nearest cages next to which a relocated cage may go
_RUIN = 4  # cages removed per ruin-and-recreate step
_LNS_ROUNDS = 8
_SEARCH_SHARE = 0.7  # share of the time limit the local search may use
_POLISH_SHARE = 0.8  # ... and the exact re-solution of its short routes
_POLISH_MAX = 6  # most cages of a route the polish re-solves exactly
_SMALL_CAGES = 20  # up to this many cages: exact quick lengths, every insertion position valued
_LNS_STEPS_PER_CAGE = 600  # most annealing steps: this many per cage, plus 500
_LNS_STALL_PER_CAGE = 120  # ... stopped after this many per cage (plus 200) without a new best

_Seqs = list[list[int]]  # per ROV: its cages in visiting order


def _centre_distances(P: Problem) -> np.ndarray:
    """``[i, j]``: distance (m) between the centres of cages ``i`` and ``j``."""
    cent = np.array(P.cage_xy, dtype=float).reshape(-1, 2)
    return np.linalg.norm(cent[:, None, :] - cent[None, :, :], axis=2)


class Heuristic:
    """Construction, local search and large-neighbourhood search (see the module docstring).

    Parameters
    ----------
    P : Problem
    clock : Clock
        Read in every step.
    seed : int
        Seed of the annealing's ``numpy.random.Generator`` (count mode).
    search_share : float
        Share of the time limit (from the clock's start) at which the search ends; the
        finish (refinement, polish) follows.
    polish_share : float or None
        Share at which the polish (exact re-solution of short routes) stops; None: no polish
        (the makespan's balancing follows the heuristic and re-shapes the routes anyway).

    Attributes
    ----------
    moves : int
        Moves tried (sequences scored) so far.
    stopped_in : str
        The step the clock cut short (``""`` when none was).
    """

    def __init__(self, P: Problem, clock: Clock, seed: int = 0,
                 search_share: float = _SEARCH_SHARE,
                 polish_share: float | None = _POLISH_SHARE):
        self.P = P
        self.clock = clock
        self.seed = seed
        self.search_share = search_share
        self.polish_share = polish_share
        self.cache: dict[tuple[int, tuple[int, ...]], list[float]] = {}
        self.moves = 0
        self.stopped_in = ""

    def _stopped(self, step: str) -> None:
        """Record that the clock cut ``step`` short (the first such step is kept)."""
        self.stopped_in = self.stopped_in or step

    # ------------------------------------------------------------------------ scoring
    def costs(self, ri: int, seq: Sequence[int]) -> list[float]:
        """Lower-bound length (m) per final station of ROV ri's route through ``seq``."""
        key = (ri, tuple(seq))
        got = self.cache.get(key)
        if got is None:
            P, rv = self.P, self.P.rovs[ri]
            if not seq:
                got = [(empty_route(P, rv, f) or INF_ROUTE).length
                       for f in range(P.n_stations)]
            elif P.count_mode:
                got = docking_dp(P, rv, seq)[0]
            else:  # battery depends on distance: score the always-feasible pattern
                got = []
                for f in range(P.n_stations):
                    pat = safe_pattern(P, rv, seq, f)
                    got.append(math.inf if pat is None else pattern_bound(P, rv, pat, f))
            got = [v if math.isfinite(v) else INFEASIBLE_M for v in got]
            self.cache[key] = got
        return got

    def cost(self, ri: int, seq: Sequence[int]) -> float:
        """Search objective (m): the least bound length, plus a large penalty per docking when
        dockings are minimised first (count mode)."""
        val = min(self.costs(ri, seq))
        if self.P.count_mode and self.P.min_dockings and seq:
            val += _DOCK_PENALTY_M * (self.P.rovs[ri].least_dockings(len(seq)) or 0)
        return val

    # ------------------------------------------------------------------------ construction
    def _cheapest_insertion(self, seqs: _Seqs, free: list[int]) -> tuple[int, int, int] | None:
        """``(cage, ROV, position)`` of the cheapest insertion of a free cage (centre
        distances, m; ties by cage, ROV, position), None when no ROV may take any."""
        P = self.P

        def xy(ri: int, pos: int) -> tuple[float, float]:
            if pos < 0:
                return P.rovs[ri].start[:2]
            return P.cage_xy[seqs[ri][pos]]

        best: tuple[float, int, int, int] | None = None
        for c in free:
            cc = P.cage_xy[c]
            for ri, rv in enumerate(P.rovs):
                if c not in rv.allowed or not rv.inspects:
                    continue
                seq = seqs[ri]
                for pos in range(len(seq) + 1):
                    a = xy(ri, pos - 1)
                    if pos < len(seq):
                        b = xy(ri, pos)
                        delta = math.dist(a, cc) + math.dist(cc, b) - math.dist(a, b)
                    else:
                        delta = math.dist(a, cc)
                    cand = (delta, c, ri, pos)
                    if best is None or cand < best:
                        best = cand
        return None if best is None else best[1:]

    def construct(self) -> _Seqs:
        """Required cages first (in their order), then cheapest insertion of the rest."""
        P = self.P
        seqs: _Seqs = []
        taken: set[int] = set()
        for rv in P.rovs:
            seq = list(rv.ordered) if rv.ordered else sorted(rv.required)
            seqs.append(seq)
            taken.update(seq)
        free = [c for c in range(P.n_cages) if c not in taken]
        while free:
            best = self._cheapest_insertion(seqs, free)
            if best is None:
                raise InfeasibleMission(
                    f"no ROV may inspect {', '.join(P.cage_ids[c] for c in free)}")
            c, ri, pos = best
            seqs[ri].insert(pos, c)
            free.remove(c)
        return seqs

    # ------------------------------------------------------------------------ local search
    def _relocation_targets(self, c: int, ri: int, src: list[int], seqs: _Seqs,
                            where: dict[int, int], near: list[list]) -> set[tuple[int, int]]:
        """``(ROV, position)`` pairs cage ``c`` (now in ROV ``ri``, ``src`` its route without
        ``c``) may move to: either end of any allowed route, or next to a near cage."""
        P = self.P
        cands: set[tuple[int, int]] = set()
        for rj, rv in enumerate(P.rovs):
            if c in rv.allowed and rv.inspects and (rj == ri
                                                     or c not in P.rovs[ri].required):
                base = src if rj == ri else seqs[rj]
                cands.add((rj, 0))
                cands.add((rj, len(base)))
        for nb in near[c]:
            rj = where.get(int(nb))
            if rj is None or c not in P.rovs[rj].allowed:
                continue
            if rj != ri and c in P.rovs[ri].required:
                continue
            base = src if rj == ri else seqs[rj]
            q = base.index(int(nb))
            cands.add((rj, q))
            cands.add((rj, q + 1))
        return cands

    def _relocate(self, c: int, seqs: _Seqs, cur: list[float], where: dict[int, int],
                  near: list[list]) -> bool:
        """Apply the best improving relocation of cage ``c`` (in place); True if one was."""
        P = self.P
        ri = where[c]
        p = seqs[ri].index(c)
        src = seqs[ri][:p] + seqs[ri][p + 1:]
        if not order_ok(src, [o for o in P.rovs[ri].ordered if o != c]):
            return False
        src_cost = self.cost(ri, src)
        best: tuple[float, int, int, list[int]] | None = None
        for rj, q in sorted(self._relocation_targets(c, ri, src, seqs, where, near)):
            base = src if rj == ri else seqs[rj]
            new = base[:q] + [c] + base[q:]
            if rj == ri and new == seqs[ri]:
                continue
            if not order_ok(new, P.rovs[rj].ordered):
                continue
            self.moves += 1
            nc = self.cost(rj, new)
            delta = (nc - cur[ri]) if rj == ri else (nc + src_cost - cur[ri] - cur[rj])
            if delta < -1e-9 and (best is None or delta < best[0]):
                best = (delta, rj, q, new)
        if best is None:
            return False
        _, rj, q, new = best
        if rj == ri:
            seqs[ri], cur[ri] = new, self.cost(ri, new)
        else:
            seqs[ri], cur[ri] = src, src_cost
            seqs[rj], cur[rj] = new, self.cost(rj, new)
            where[c] = rj
        return True

    def _two_opt(self, ri: int, seqs: _Seqs, cur: list[float],
                 timed_out: Callable[[], bool]) -> bool:
        """Best 2-opt reversal inside route ``ri``, repeated (in place); True if any."""
        ordered = self.P.rovs[ri].ordered
        improved = False
        while True:
            if timed_out():
                self._stopped("local search")
                break
            seq = seqs[ri]
            k = len(seq)
            best2: tuple[float, list[int]] | None = None
            for a in range(k - 1):
                for b in range(a + 1, k):
                    new = seq[:a] + seq[a:b + 1][::-1] + seq[b + 1:]
                    if not order_ok(new, ordered):
                        continue
                    self.moves += 1
                    nc = self.cost(ri, new)
                    if nc < cur[ri] - 1e-9 and (best2 is None or nc < best2[0]):
                        best2 = (nc, new)
            if best2 is None:
                break
            cur[ri], seqs[ri] = best2
            improved = True
        return improved

    def improve(self, seqs: _Seqs, stop_at: float) -> _Seqs:
        """Relocation (to positions next to the cage's nearest cages, or the ends of any
        allowed route) and 2-opt, best move per cage, passes until none improves or the clock
        reaches ``stop_at``."""
        P = self.P
        cur = [self.cost(ri, s) for ri, s in enumerate(seqs)]
        dmat = _centre_distances(P)
        near = [list(np.argsort(dmat[c], kind="stable")[1:1 + _NEIGHBOURS])
                for c in range(P.n_cages)]
        where = {c: ri for ri, sq in enumerate(seqs) for c in sq}

        def timed_out() -> bool:
            return self.clock.now() > stop_at

        improved = True
        while improved:
            if timed_out():
                self._stopped("local search")
                break
            improved = False
            for c in range(P.n_cages):
                if timed_out():
                    self._stopped("local search")
                    return seqs
                improved |= self._relocate(c, seqs, cur, where, near)
            for ri in range(len(seqs)):
                improved |= self._two_opt(ri, seqs, cur, timed_out)
        return seqs

    # ------------------------------------------------------------------------ LNS
    def best_insertion(self, seqs: _Seqs, c: int,
                       cur: list[float]) -> tuple[float, int, list[int]] | None:
        """Cheapest place for cage c over every allowed ROV and position (search cost)."""
        P = self.P
        best: tuple[float, int, list[int]] | None = None
        for rj, rv in enumerate(P.rovs):
            if c not in rv.allowed or not rv.inspects:
                continue
            base = seqs[rj]
            for q in range(len(base) + 1):
                new = base[:q] + [c] + base[q:]
                if not order_ok(new, rv.ordered):
                    continue
                self.moves += 1
                delta = self.cost(rj, new) - cur[rj]
                if best is None or delta < best[0] - 1e-12:
                    best = (delta, rj, new)
        return best

    def _ruin_and_reinsert(self, seqs: _Seqs, ruin: list[int],
                           cur: list[float]) -> tuple[_Seqs, list[float]] | None:
        """``seqs`` without the ``ruin`` cages, each reinserted at its cheapest place (routes
        and their search costs); None when some cage finds no place."""
        trial = [[x for x in sq if x not in ruin] for sq in seqs]
        tcur = [self.cost(ri, sq) if sq != seqs[ri] else cur[ri]
                for ri, sq in enumerate(trial)]
        for j in ruin:
            ins = self.best_insertion(trial, j, tcur)
            if ins is None:
                return None
            _, rj, new = ins
            trial[rj] = new
            tcur[rj] = self.cost(rj, new)
        return trial, tcur

    def ruin_recreate(self, seqs: _Seqs, stop_at: float, rounds: int) -> _Seqs:
        """Large-neighbourhood search: for each cage in turn remove it and its nearest cages
        (those not required of their ROV) and reinsert them one by one at their cheapest
        places; keep the result when the search cost drops. Deterministic."""
        P = self.P
        dmat = _centre_distances(P)
        required = set().union(*(rv.required for rv in P.rovs))
        cur = [self.cost(ri, sq) for ri, sq in enumerate(seqs)]
        for _ in range(rounds):
            changed = False
            for c in range(P.n_cages):
                if self.clock.now() > stop_at:
                    self._stopped("large-neighbourhood search")
                    return seqs
                if c in required:
                    continue
                ruin = [int(j) for j in np.argsort(dmat[c], kind="stable")[:_RUIN]
                        if int(j) not in required]
                got = self._ruin_and_reinsert(seqs, ruin, cur)
                if got is not None and math.fsum(got[1]) < math.fsum(cur) - 1e-9:
                    seqs, cur = got
                    changed = True
            if not changed:
                break
        return seqs

    # ------------------------------------------------------------------------ finishing
    def _refined_route(self, ri: int, seq: list[int], f: int) -> SolvedRoute | None:
        """ROV ``ri``'s route through ``seq`` ending at ``f``, angles refined (with move cost,
        the better of the shortest pattern and the battery-safe one)."""
        P, rv = self.P, self.P.rovs[ri]
        if not seq:
            return empty_route(P, rv, f)
        _, pats = docking_dp(P, rv, seq)
        rt = refine_stops(P, rv, pats[f], f)
        if not P.count_mode:
            safe = safe_pattern(P, rv, seq, f)
            alt = refine_stops(P, rv, safe, f) if safe is not None else None
            if alt is not None and (rt is None or alt.length < rt.length):
                rt = alt
        return rt

    def _refined_finals(self, seqs: _Seqs) -> list[list[SolvedRoute | None]]:
        """Count mode: per ROV and final station its refined route (None where it cannot
        end there); otherwise all None (the finish refines the assigned station only)."""
        P = self.P
        out: list[list[SolvedRoute | None]] = []
        for ri, seq in enumerate(seqs):
            bounds = self.costs(ri, seq)
            out.append([self._refined_route(ri, seq, f)
                        if P.count_mode and bounds[f] < INFEASIBLE_M else None
                        for f in range(P.n_stations)])
        return out

    def finish(self, seqs: _Seqs) -> list[SolvedRoute]:
        """Final stations by a min-cost assignment, refined routes, polish, re-targeting."""
        P = self.P
        nr = len(P.rovs)
        cols = [f for f in range(P.n_stations) for _ in range(P.rovs_per_station)]
        refined = self._refined_finals(seqs)
        cost = np.array([[refined[ri][f].length if refined[ri][f] is not None
                          else self.costs(ri, seqs[ri])[f] for f in cols] for ri in range(nr)])
        rows, picked = linear_sum_assignment(cost)
        routes: list[SolvedRoute] = []
        for ri, col in zip(rows, picked, strict=True):
            f = cols[col]
            rv = P.rovs[ri]
            if cost[ri, col] >= INFEASIBLE_M:
                raise InfeasibleMission(
                    f"{rv.id}: no battery-feasible route found for "
                    f"{', '.join(P.cage_ids[c] for c in seqs[ri]) or 'docking'}")
            rt = refined[ri][f] or self._refined_route(ri, seqs[ri], f)
            if rt is None:
                raise InfeasibleMission(
                    f"{rv.id}: the heuristic found no route for "
                    f"{', '.join(P.cage_ids[c] for c in seqs[ri])} that keeps the battery at or "
                    f"above {P.rules.min_battery:g} % with move_cost_per_m = "
                    f"{P.move_cost_per_m:g}")
            routes.append(rt)
        if self.polish_share is not None:
            routes = self.polish(routes, self.clock.at_share(self.polish_share))
        return self.retarget_finals(routes)

    def polish(self, routes: list[SolvedRoute], stop_at: float) -> list[SolvedRoute]:
        """Re-solve each route of 1 to :data:`_POLISH_MAX` cages exactly for its cage set
        and final station (order, dockings, directions, angles; count mode only)."""
        P = self.P
        if not P.count_mode:
            return routes
        out = []
        for ri, rt in enumerate(routes):
            cages = [st.cage for st in rt.stops if st.cage is not None]
            if rt.final is None or not 1 <= len(cages) <= _POLISH_MAX:
                out.append(rt)
                continue
            if self.clock.now() > stop_at:
                self._stopped("polish")
                out.append(rt)
                continue
            rv = P.rovs[ri]
            sub = ExactSearch(P, Clock(max(1e-3, stop_at - self.clock.now()), self.clock.now))
            seqs = [(seq, docking_dp(P, rv, seq)[0]) for seq in itertools.permutations(cages)
                    if order_ok(seq, rv.ordered)]
            self.moves += len(seqs)
            sub.seqs = [{} for _ in P.rovs]
            sub.seqs[ri][frozenset(cages)] = seqs
            best, _ = sub.solve_part(ri, frozenset(cages), rt.final)
            self.moves += sub.nodes
            out.append(best if best is not None and best.length < rt.length else rt)
        return out

    def _retargeted(self, ri: int, rt: SolvedRoute, f: int) -> SolvedRoute:
        """Route ``rt`` of ROV ``ri`` moved to final station ``f`` (the better of the same
        angles and a re-refinement)."""
        P, rv = self.P, self.P.rovs[ri]
        alt = route_with_final(P, rv, rt, f)
        assert alt is not None
        if rt.stops:
            ref = refine_stops(P, rv, rt.stops, f)
            if ref is not None and ref.length < alt.length:
                alt = ref
        return alt

    def retarget_finals(self, routes: list[SolvedRoute]) -> list[SolvedRoute]:
        """Re-choose the final stations for the refined routes (true last positions) by a
        min-cost assignment, re-refining changed routes, until no change lowers the total."""
        P = self.P
        cols = [f for f in range(P.n_stations) for _ in range(P.rovs_per_station)]
        for _ in range(4):
            cost = np.empty((len(routes), len(cols)))
            for ri, rt in enumerate(routes):
                rv = P.rovs[ri]
                for k, f in enumerate(cols):
                    alt = route_with_final(P, rv, rt, f)
                    cost[ri, k] = alt.length if alt is not None else 1e12
            rows, picked = linear_sum_assignment(cost)
            now = math.fsum(rt.length for rt in routes)
            if float(cost[rows, picked].sum()) >= now - 1e-9:
                break
            new_routes = []
            for ri, k in zip(rows, picked, strict=True):
                rt = routes[ri]
                f = cols[k]
                cur_f = rt.final if rt.final is not None else P.rovs[ri].at_station
                new_routes.append(rt if f == cur_f else self._retargeted(ri, rt, f))
            routes = new_routes
        return routes

    # ------------------------------------------------------------------------ annealing
    def anneal(self, seqs: _Seqs, stop_at: float) -> _Seqs:
        """Simulated-annealing ruin and recreate over refined-length estimates
        (:func:`~aquachat.planning.exact.lns.lns_search`, count mode), from ``seqs``; the
        random steps come from ``numpy.random.default_rng(self.seed)``. Up to
        :data:`_SMALL_CAGES` cages the temperature falls with the steps only (the plan does not
        depend on the machine's speed unless the clock stops the search); beyond, also with
        the time used, so a search the clock cuts short has cooled down."""
        small = self.P.n_cages <= _SMALL_CAGES
        best, stopped = self._anneal_with(
            seqs, FleetScore(self.P, self.cost, sweeps=2 if small else 0, flips=small),
            self.seed, stop_at)
        if stopped:
            self._stopped("large-neighbourhood search")
        return best

    def _anneal_with(self, seqs: _Seqs, score: FleetScore, seed: int,
                     stop_at: float) -> tuple[_Seqs, bool]:
        """:func:`~aquachat.planning.exact.lns.lns_search` from ``seqs`` over ``score`` with the
        heuristic's settings (steps and stall per cage; lower-bound reinsertion; beyond
        :data:`_SMALL_CAGES` the cooling also by the time used) and
        ``numpy.random.default_rng(seed)``; the best sequences and whether the clock stopped
        it."""
        P = self.P
        small = P.n_cages <= _SMALL_CAGES
        settings = LnsSettings(iterations=_LNS_STEPS_PER_CAGE * max(1, P.n_cages) + 500,
                               stall=_LNS_STALL_PER_CAGE * max(1, P.n_cages) + 200,
                               candidates=1000 if small else 8)
        t_begin = self.clock.now()
        span = max(stop_at - t_begin, 1e-9)
        best, steps, stopped = lns_search(
            P, seqs, score, np.random.default_rng(seed),
            lambda: self.clock.now() > stop_at, settings,
            insert_cost=self.cost, bound=BoundInsertion(P),
            elapsed=None if small else lambda: (self.clock.now() - t_begin) / span)
        self.moves += score.evaluations + steps
        return best, stopped

    def anneal_makespan(self, routes: list[SolvedRoute], model: ObjectiveModel,
                        stop_at: float) -> list[SolvedRoute]:
        """The same annealing (count mode) with the makespan as the fleet's value
        (:class:`~aquachat.planning.exact.lns.MakespanScore`: fewest dockings, least largest
        route time over the final-station assignments, then the least summed time), from
        ``routes``' sequences; final stations by the bottleneck assignment, routes refined.
        Returns ``routes`` unless the refined result has a smaller makespan. Randomness from
        ``numpy.random.default_rng(self.seed + 1)``."""
        P = self.P
        if not P.count_mode:
            return routes
        seqs = [[st.cage for st in rt.stops if st.cage is not None] for rt in routes]
        small = P.n_cages <= _SMALL_CAGES
        score = MakespanScore(P, self.cost, model, sweeps=2 if small else 0, flips=small)
        best, _ = self._anneal_with(seqs, score, self.seed + 1, stop_at)
        if best == seqs:
            return routes
        _, _, finals = score.assignment(best)
        out: list[SolvedRoute] = []
        for ri, (seq, f) in enumerate(zip(best, finals, strict=True)):
            rt = self._refined_route(ri, seq, f)
            if rt is None:
                return routes
            out.append(rt)

        def makespan(rts: list[SolvedRoute]) -> float:
            return max(route_value(model, rv, rt) for rv, rt in zip(P.rovs, rts, strict=True))

        return out if makespan(out) < makespan(routes) * (1 - 1e-12) else routes

    # ------------------------------------------------------------------------ driver
    def run(self) -> list[SolvedRoute]:
        """The heuristic's routes, one per ROV in world order."""
        seqs = self.construct()
        stop_at = self.clock.at_share(self.search_share)
        seqs = self.improve(seqs, stop_at)
        if self.P.count_mode:
            return self.finish(self.anneal(seqs, stop_at))
        for _ in range(_LNS_ROUNDS):
            before = [list(sq) for sq in seqs]
            seqs = self.ruin_recreate(seqs, stop_at, 1)
            seqs = self.improve(seqs, stop_at)
            if seqs == before:
                break
            if self.clock.now() > stop_at:
                self._stopped("large-neighbourhood search")
                break
        return self.finish(seqs)
