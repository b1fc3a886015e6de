"""Every discrete route of a cage sequence, for the brute-force checks of the planner's
objectives and makespan tolerance (importable as ``_brute_force`` from any test: tests/ is on
``sys.path``, see ``tests/_worlds.py``)."""

from __future__ import annotations

import itertools
from collections.abc import Iterator

from aquachat.planning.exact.problem import Problem, RovSpec
from aquachat.planning.exact.routes import RouteStop, SolvedRoute, refine_stops

__all__ = ["every_route"]


def every_route(P: Problem, rv: RovSpec, seq: tuple[int, ...],
                final: int) -> Iterator[tuple[SolvedRoute, int, int]]:
    """Every discrete route of ``seq`` ending at ``final`` with the least dockings (count
    mode): docking places, stations and the first helix direction of every charge; yields
    ``(refined route, dockings, legs)``."""
    k = len(seq)
    m = rv.least_dockings(k)
    if m is None:
        return
    for places in itertools.combinations(range(k), m):
        bounds = [0, *places, k]
        caps = [max(rv.start_inspections, 0)] + [rv.charge_inspections] * m
        if any(bounds[i + 1] - bounds[i] > caps[i] for i in range(m + 1)):
            continue
        for stations in itertools.product(range(P.n_stations), repeat=m):
            for dirs in itertools.product((0, 1), repeat=m + 1):
                stops = []
                for seg in range(m + 1):
                    if seg > 0:
                        stops.append(RouteStop(None, station=stations[seg - 1]))
                    for t, c in enumerate(seq[bounds[seg]:bounds[seg + 1]]):
                        stops.append(RouteStop(c, (dirs[seg] + t) % 2))
                rt = refine_stops(P, rv, stops, final)
                if rt is not None:
                    yield rt, m, len(stops) + 1
