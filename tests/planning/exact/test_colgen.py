"""The column generation bound (issue 14, item 2) is a valid lower bound: each trip's angle
bound is below every placement of the trip's points, the LP bound is never above a proven
optimum of plan_exact, it beats the trip LP, and an early stop still gives a valid bound."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.planning.exact import plan_exact
from aquachat.planning.exact.bounds import makespan_average_bound
from aquachat.planning.exact.colgen import GRIDS, colgen_trip_bound, trip_angle_bounds
from aquachat.planning.exact.instances import random_instance
from aquachat.planning.exact.objective import objective_model
from aquachat.planning.exact.problem import Problem
from aquachat.planning.exact.routes import CageVisit, FixedPoint, refine_route, route_length
from aquachat.planning.exact.trip_bound import trip_bound, trip_pool
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.world.registry import builtin_scenario


def _problem(seed: int, size: tuple[int, int, int], min_dockings: bool = True) -> Problem:
    sc = random_instance(np.random.default_rng(seed), *size)
    return Problem(sc, MissionIntent.inspect_all(sc), min_dockings)


def _trip_nodes(P: Problem, group: int, order: tuple[int, ...], d0: int, start: int,
                end: int) -> list:
    """Nodes of one trip: its start (ROV ``group``'s start, or station ``start``), the
    cages in ``order`` with directions alternating from ``d0``, station ``end``."""
    if group >= 0:
        head = FixedPoint(*P.rovs[group].start)
    else:
        head = FixedPoint(*P.station_xy[start], 0.0)
    visits = [CageVisit(*P.cage_xy[j], P.standoff_m, P.cage_z_entry[j][(d0 + t) % 2],
                        P.cage_z_exit[j][(d0 + t) % 2]) for t, j in enumerate(order)]
    return [head, *visits, FixedPoint(*P.station_xy[end], 0.0)]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), pick=st.integers(0, 10**9), d0=st.integers(0, 1),
       angles=st.lists(st.floats(-math.pi, math.pi), min_size=3, max_size=3),
       grid=st.sampled_from(GRIDS))
def test_angle_bound_below_every_placement(seed: int, pick: int, d0: int,
                                           angles: list[float], grid: int) -> None:
    """Whatever order, directions, stations and points a trip takes, its length is at least
    its angle bound; and at least the bound after refinement of the best placement."""
    P = _problem(seed, (3, 6, 2))
    pool = trip_pool(P)
    assert pool is not None
    with_cages = np.flatnonzero(pool.size > 0)
    col = int(with_cages[pick % len(with_cages)])
    bound = float(trip_angle_bounds(P, pool, np.array([col]), grid)[0])
    k = int(pool.size[col])
    cages = tuple(int(c) for c in pool.cages[col, :k])
    group = int(pool.group[col])
    best = math.inf
    for order in itertools.permutations(cages):
        for start, end in itertools.product(range(P.n_stations), repeat=2):
            nodes = _trip_nodes(P, group, order, d0, start, end)
            th = [math.nan] + angles[:k] + [math.nan]
            assert route_length(nodes, th) >= bound - 1e-9
            best = min(best, refine_route(nodes).length_m)
    assert bound <= best + 1e-9


def test_finer_grid_raises_the_angle_bound_on_average() -> None:
    P = _problem(3, (3, 6, 2))
    pool = trip_pool(P)
    assert pool is not None
    cols = np.flatnonzero(pool.size == 3)[:200]
    coarse = trip_angle_bounds(P, pool, cols, GRIDS[0])
    fine = trip_angle_bounds(P, pool, cols, GRIDS[-1])
    assert fine.mean() > coarse.mean() > pool.cost[cols].mean()


@pytest.mark.parametrize("min_dockings", [True, False])
@pytest.mark.parametrize("seed,size", [(s, (3, 6, 2)) for s in range(6)]
                         + [(s, (2, 7, 2)) for s in range(4)])
def test_colgen_bound_below_the_proven_optimum(seed: int, size: tuple[int, int, int],
                                               min_dockings: bool) -> None:
    P = _problem(seed, size, min_dockings)
    res = plan_exact(P.scenario, P.intent, minimize_dockings=min_dockings,
                     time_limit_s=60.0, objective="distance")
    assert res.optimal
    got = colgen_trip_bound(P)
    assert got.converged
    old = trip_bound(P)
    assert old <= got.bound <= res.total_distance_m + 1e-9
    assert got.bound > old + 1.0  # every one of these worlds: at least a metre higher


@pytest.mark.parametrize("sid", ["paper-w0", "paper-s2", "paper-s4", "paper-final"])
def test_colgen_bound_below_the_paper_optima(sid: str) -> None:
    sc = builtin_scenario(sid)
    res = plan_exact(sc, objective="distance")
    got = colgen_trip_bound(Problem(sc, MissionIntent.inspect_all(sc)))
    assert res.optimal and got.bound <= res.total_distance_m + 1e-9


def test_colgen_does_not_apply_to_assignments() -> None:
    sc = builtin_scenario("paper-w0")
    intent = MissionIntent(cages=sc.cage_ids, assignments=(
        Assignment(rov="ROV1", cages=("cage_1", "cage_2", "cage_3")),))
    assert colgen_trip_bound(Problem(sc, intent)).bound == -math.inf


@pytest.mark.parametrize("rounds", [1, 2])
def test_early_stop_gives_a_valid_lagrangian_bound(rounds: int) -> None:
    """Stopped after a few master LPs, the bound is the best Lagrangian bound: at least the
    trip LP's, at most the converged LP's (and so below the optimum)."""
    P = _problem(0, (2, 7, 2))
    full = colgen_trip_bound(P)
    early = colgen_trip_bound(P, max_rounds=rounds)
    assert full.converged and full.rounds > rounds
    assert not early.converged
    assert full.trip_lp - 1e-9 <= early.bound <= full.bound + 1e-6


def test_a_stop_in_the_last_phase_keeps_the_phase_before() -> None:
    """Each grid's phase ends with a valid LP bound; stopped during the last phase, the
    bound is at least the one before."""
    P = _problem(2, (2, 7, 2))
    full = colgen_trip_bound(P)
    assert full.converged and len(full.phases) == len(GRIDS)
    assert list(full.phases) == sorted(full.phases) and full.bound == full.phases[-1]
    early = colgen_trip_bound(P, max_rounds=full.rounds - 1)
    assert full.phases[-2] - 1e-9 <= early.bound <= full.bound + 1e-6


def test_out_of_time_at_once_gives_no_bound() -> None:
    assert colgen_trip_bound(_problem(0, (2, 7, 2)), check=lambda: True).bound == -math.inf


def test_colgen_raises_the_large_bound() -> None:
    """10 x 50 x 4 (seed 2026): well above the trip LP, and plan_exact reports it."""
    P = _problem(2026, (10, 50, 4))
    got = colgen_trip_bound(P)
    assert got.converged
    assert got.bound > got.trip_lp + 50.0
    res = plan_exact(P.scenario, P.intent, time_limit_s=30.0, objective="distance")
    assert got.bound - 1e-6 <= res.lower_bound_m < res.total_distance_m


@pytest.mark.parametrize("seed,size", [(s, (3, 6, 2)) for s in range(3)]
                         + [(s, (2, 7, 2)) for s in range(2)])
def test_makespan_average_bound_below_the_proven_makespan(seed: int,
                                                          size: tuple[int, int, int]) -> None:
    """With the column generation bound as the travel bound, the fleet's time shared
    evenly stays below the proven least makespan."""
    P = _problem(seed, size)
    res = plan_exact(P.scenario, P.intent, time_limit_s=60.0, objective="makespan")
    assert res.optimal
    model = objective_model(P, "makespan")
    lb = makespan_average_bound(P, model, colgen_trip_bound(P).bound)
    assert 0.0 < lb <= res.objective_value + 1e-6
