"""Makespan balancing for the heuristic mode (issue 14, item 1): move cages off the ROV that
finishes last while that lowers the makespan.

The heuristic and scale modes build plans by distance; with ``objective="makespan"`` the
heuristic mode then runs :func:`balance_makespan`: repeatedly, for the ROV whose route value
(the makespan model of :mod:`~aquachat.planning.exact.objective`) is the largest, every one of
its cages, and every run of consecutive cages as long as a charge (so that a docking can move
with its cages when every ROV's charges are full), is tried at every position of every other
ROV that may inspect them (each route
keeping its final station, so station capacity holds; docking patterns by the docking dynamic
programme; in count mode valued at the refinement's starting angles, an upper bound of the
refined length, otherwise refined with the battery checked); the move that lowers the larger
of the two routes' values the most is made, its two routes refined, when it lowers the
makespan and does not add a docking. When no relocation helps, exchanges are tried
(:func:`_best_exchange`): the two routes' tails swapped at every pair of cut points (2-opt*)
and every pair of single cages swapped in place. They matter where the fleet's least dockings
fix how many cages each ROV takes (10 x 50 x 4: one ROV must take seven), so no cage can leave
the ROV that finishes last and only a better choice of its cages helps (10 x 50 x 4, seed
2026: 5880 -> 5655 s). It stops when no move helps, after ``max_moves`` moves, or when
``stop()`` returns True. Every route stays a valid route of the planner, so the plan stays
valid.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from aquachat.planning.exact.objective import ObjectiveModel
from aquachat.planning.exact.patterns import docking_dp, order_ok
from aquachat.planning.exact.problem import Problem, RovSpec
from aquachat.planning.exact.routes import (
    RouteStop,
    SolvedRoute,
    empty_route,
    quick_route_length,
    refine_stops,
    route_nodes,
)

__all__ = ["balance_makespan", "route_value"]


def _cages(rt: SolvedRoute | _Estimate) -> list[int]:
    return [st.cage for st in rt.stops if st.cage is not None]


def _docks(rt: SolvedRoute | _Estimate) -> int:
    return sum(1 for st in rt.stops if st.cage is None)


def route_value(model: ObjectiveModel, rv: RovSpec, rt: SolvedRoute | _Estimate) -> float:
    """The objective's value of one route (0 for an ROV that stays): its length, cages,
    intermediate dockings and legs through :meth:`ObjectiveModel.route_value`."""
    if rt.final is None:
        return 0.0
    return model.route_value(rv, rt.length, _cages(rt), _docks(rt), len(rt.stops) + 1)


def _route(P: Problem, rv: RovSpec, seq: Sequence[int], final: int) -> SolvedRoute | None:
    """The planner's route of ``seq`` ending at ``final`` (None: no valid one)."""
    if not seq:
        return empty_route(P, rv, final)
    if rv.ordered and not order_ok(seq, rv.ordered):
        return None
    bounds, patterns = docking_dp(P, rv, seq)
    if not math.isfinite(bounds[final]):
        return None
    return refine_stops(P, rv, patterns[final], final)


class _Estimate:
    """A route valued without its refinement (count mode): the docking programme's pattern
    at the refinement's starting angles after ``sweeps`` local sweeps
    (:func:`~aquachat.planning.exact.routes.quick_route_length`, an upper bound of the
    refined length); ``stops`` and ``final`` as in :class:`SolvedRoute`."""

    __slots__ = ("final", "length", "stops")

    def __init__(self, stops: tuple[RouteStop, ...], final: int | None, length: float):
        self.stops, self.final, self.length = stops, final, length


def _estimate(P: Problem, rv: RovSpec, seq: Sequence[int], final: int,
              sweeps: int) -> SolvedRoute | _Estimate | None:
    """:func:`_route` without the refinement in count mode (the refined route otherwise)."""
    if not P.count_mode or not seq:
        return _route(P, rv, seq, final)
    if rv.ordered and not order_ok(seq, rv.ordered):
        return None
    bounds, patterns = docking_dp(P, rv, seq)
    if not math.isfinite(bounds[final]):
        return None
    stops = tuple(patterns[final])
    return _Estimate(stops, final, quick_route_length(route_nodes(P, rv, stops, final),
                                                          sweeps))


def _final(P: Problem, rv: RovSpec, rt: SolvedRoute) -> int | None:
    """The station a route ends at (its start station when it stays)."""
    return rt.final if rt.final is not None else rv.at_station


def _refined(P: Problem, rv: RovSpec, rt: SolvedRoute | _Estimate) -> SolvedRoute | None:
    """The refined route of an estimate (a solved route as it is)."""
    if isinstance(rt, SolvedRoute):
        return rt
    assert rt.final is not None
    return refine_stops(P, rv, rt.stops, rt.final)


def balance_makespan(P: Problem, routes: list[SolvedRoute], model: ObjectiveModel,
                     stop: Callable[[], bool] | None = None,
                     max_moves: int = 1000) -> list[SolvedRoute]:
    """Routes with a makespan no larger than ``routes``' (module docstring): moves valued at
    the starting angles first (fast), then after two local angle sweeps (within about 1e-5
    of the refined length, so that small gains are seen too)."""
    for sweeps in (0, 2):
        routes = _balance(P, routes, model, stop, max_moves, sweeps)
    return routes


def _balance(P: Problem, routes: list[SolvedRoute], model: ObjectiveModel,
             stop: Callable[[], bool] | None, max_moves: int,
             sweeps: int) -> list[SolvedRoute]:
    """One pass of :func:`balance_makespan` with estimates of ``sweeps`` angle sweeps."""
    routes = list(routes)
    values = [route_value(model, rv, rt) for rv, rt in zip(P.rovs, routes, strict=True)]
    for _ in range(max_moves):
        if stop is not None and stop():
            break
        crit = max(range(len(routes)), key=lambda i: values[i])
        span = values[crit]
        rv_c = P.rovs[crit]
        seq_c = _cages(routes[crit])
        f_c = _final(P, rv_c, routes[crit])
        if not seq_c or f_c is None or rv_c.required:
            break
        best: tuple[float, int, SolvedRoute | _Estimate, SolvedRoute | _Estimate] | None = None
        runs = sorted({1, min(max(rv_c.charge_inspections, 1), len(seq_c))})
        for size, pos in ((b, p) for b in runs for p in range(len(seq_c) - b + 1)):
            block = seq_c[pos:pos + size]
            left = _estimate(P, rv_c, seq_c[:pos] + seq_c[pos + size:], f_c, sweeps)
            if left is None:
                continue
            v_left = route_value(model, rv_c, left)
            for o, rv_o in enumerate(P.rovs):
                f_o = _final(P, rv_o, routes[o])
                if (o == crit or f_o is None or not rv_o.inspects or rv_o.exclusive
                        or not set(block) <= rv_o.allowed):
                    continue
                seq_o = _cages(routes[o])
                docks_before = _docks(routes[crit]) + _docks(routes[o])
                for ins in range(len(seq_o) + 1):
                    if stop is not None and stop():
                        return routes
                    moved = _estimate(P, rv_o, [*seq_o[:ins], *block, *seq_o[ins:]], f_o,
                                      sweeps)
                    if moved is None or _docks(left) + _docks(moved) > docks_before:
                        continue
                    worst = max(v_left, route_value(model, rv_o, moved))
                    if worst < span * (1 - 1e-9) and (best is None or worst < best[0]):
                        best = (worst, o, left, moved)
        if best is None:  # no relocation helps: exchanges (a larger neighbourhood)
            best = _best_exchange(P, routes, values, model, crit, sweeps, stop)
        if best is None:
            break
        _, o, left_e, moved_e = best
        left, moved = _refined(P, rv_c, left_e), _refined(P, P.rovs[o], moved_e)
        if left is None or moved is None:
            break
        v_crit, v_o = route_value(model, rv_c, left), route_value(model, P.rovs[o], moved)
        if max(v_crit, v_o) >= span * (1 - 1e-9):
            break
        routes[crit], routes[o] = left, moved
        values[crit], values[o] = v_crit, v_o
    return routes


def _best_exchange(P: Problem, routes: list[SolvedRoute], values: list[float],
                   model: ObjectiveModel, crit: int, sweeps: int,
                   stop: Callable[[], bool] | None
                   ) -> tuple[float, int, SolvedRoute | _Estimate, SolvedRoute | _Estimate] | None:
    """The best exchange between the critical ROV ``crit`` and another: their route tails
    swapped at every pair of cut points (2-opt* of vehicle routing; this also hands the
    critical ROV's later charges to another ROV) and every pair of single cages swapped in
    place. Both routes keep their final stations and the two dockings in all may not grow;
    returns ``(larger value, other ROV, new critical route, new other route)`` of the move
    that lowers the larger of the two values the most below the makespan, or None."""
    rv_c = P.rovs[crit]
    seq_c = _cages(routes[crit])
    f_c = _final(P, rv_c, routes[crit])
    span = values[crit]
    best: tuple[float, int, SolvedRoute | _Estimate, SolvedRoute | _Estimate] | None = None
    if f_c is None or rv_c.exclusive:
        return None
    for o, rv_o in enumerate(P.rovs):
        f_o = _final(P, rv_o, routes[o])
        if o == crit or f_o is None or not rv_o.inspects or rv_o.exclusive or rv_o.required:
            continue
        seq_o = _cages(routes[o])
        docks_before = _docks(routes[crit]) + _docks(routes[o])
        pairs: list[tuple[list[int], list[int]]] = []
        for i in range(len(seq_c) + 1):
            for j in range(len(seq_o) + 1):
                if (i, j) != (len(seq_c), len(seq_o)) and (i, j) != (0, 0):
                    pairs.append((seq_c[:i] + seq_o[j:], seq_o[:j] + seq_c[i:]))
        for i, a in enumerate(seq_c):
            for j, b in enumerate(seq_o):
                pairs.append((seq_c[:i] + [b] + seq_c[i + 1:], seq_o[:j] + [a] + seq_o[j + 1:]))
        for new_c, new_o in pairs:
            if stop is not None and stop():
                return best
            if not (set(new_c) <= rv_c.allowed and set(new_o) <= rv_o.allowed):
                continue
            left = _estimate(P, rv_c, new_c, f_c, sweeps)
            if left is None:
                continue
            v_left = route_value(model, rv_c, left)
            if v_left >= span * (1 - 1e-9) or (best is not None and v_left >= best[0]):
                continue
            moved = _estimate(P, rv_o, new_o, f_o, sweeps)
            if moved is None or _docks(left) + _docks(moved) > docks_before:
                continue
            worst = max(v_left, route_value(model, rv_o, moved))
            if worst < span * (1 - 1e-9) and (best is None or worst < best[0]):
                best = (worst, o, left, moved)
    return best
