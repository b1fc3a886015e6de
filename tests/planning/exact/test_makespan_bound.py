"""The makespan's count bound (issue 14, item 2: the min-max bound the average misses): below
every proven optimum, and above the average where the least dockings force uneven counts."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_objectives import TIMING, _brute_force

from aquachat.planning.exact import plan_exact
from aquachat.planning.exact.bounds import (
    _least_incoming_legs,
    assignment_bound,
    least_dockings,
    makespan_average_bound,
    makespan_count_bound,
)
from aquachat.planning.exact.colgen import GRIDS, colgen_trip_bound, trip_angle_bounds
from aquachat.planning.exact.instances import random_instance
from aquachat.planning.exact.lns import bottleneck_assignment
from aquachat.planning.exact.objective import objective_model
from aquachat.planning.exact.problem import Problem
from aquachat.planning.exact.trip_bound import trip_pool
from aquachat.planning.intent import MissionIntent
from aquachat.planning.validator import validate_plan
from aquachat.world import Scenario


def _problem(sc: Scenario) -> Problem:
    return Problem(sc, MissionIntent.inspect_all(sc))


def _with_batteries(sc: Scenario, levels: list[float]) -> Scenario:
    rovs = [rv.model_copy(update={"battery": b}) for rv, b in zip(sc.rovs, levels, strict=True)]
    return sc.model_copy(update={"rovs": rovs})


@pytest.mark.parametrize("batteries", [(40.0, 100.0), (40.0, 60.0)])
@pytest.mark.parametrize("seed", range(4))
def test_count_bound_is_below_the_brute_force_optimum(seed: int,
                                                      batteries: tuple[float, float]) -> None:
    """On tiny worlds (every discrete plan enumerated; with low batteries every one needs a
    docking), with and without the trip minima and at the least dockings as the cap: never
    above the least makespan of the least-docking plans (measured: within 0.1-1.5 % of it
    with the trip minima)."""
    rng = np.random.default_rng(seed)
    sc = random_instance(rng, 2, 4, 2, battery_range=batteries)
    P = _problem(sc)
    model = objective_model(P, "makespan", TIMING)
    docks, least = _brute_force(P, "makespan", TIMING)
    trips = colgen_trip_bound(P)
    for with_trips in (None, trips):
        got = makespan_count_bound(P, model, docks, with_trips)
        assert 0.0 < got <= least * (1 + 1e-9), (seed, with_trips is not None, got, least)


def test_trip_minima_bound_every_trip_of_their_class() -> None:
    """The least per class and size is at most every column's best bound there (its cost and
    its finest angle bound, each below the trip's length) and at least the pool's least first
    cost (raising only lifts costs)."""
    sc = random_instance(np.random.default_rng(3), 3, 6, 2, battery_range=(40.0, 60.0))
    P = _problem(sc)
    assert least_dockings(P) > 0
    res = colgen_trip_bound(P)
    pool = trip_pool(P)
    assert pool is not None
    classes = [((pool.group < 0), res.station_trip_min)] + [
        ((pool.group == r), res.start_trip_min[r]) for r in range(len(P.rovs))]
    checked = 0
    for in_class, minima in classes:
        for q, got in enumerate(minima):
            cols = np.flatnonzero(in_class & (pool.size == q))
            if not cols.size:
                assert got == math.inf
                continue
            best = pool.cost[cols]
            if q:
                best = np.maximum(best, trip_angle_bounds(P, pool, cols, GRIDS[-1]))
            assert pool.cost[cols].min() * (1 - 1e-8) - 1e-8 <= got <= best.min() + 1e-9
            checked += 1
    assert checked >= 6


def test_forced_counts_lift_the_bound_above_the_average() -> None:
    """ROV1 can inspect three cages on its charge, ROV2 one: with four cages and no docking
    (the least), ROV1 must take three. The count bound sees the three helices; the average
    (two each) does not. The planner's plan is valid and no shorter than the bound."""
    sc = _with_batteries(random_instance(np.random.default_rng(5), 2, 4, 2), [100.0, 40.0])
    P = _problem(sc)
    assert [rv.start_inspections for rv in P.rovs] == [3, 1] and least_dockings(P) == 0
    model = objective_model(P, "makespan")
    helix = max(model.helix_s)
    count = makespan_count_bound(P, model, 0)
    average = makespan_average_bound(P, model, assignment_bound(P))
    assert count >= 3 * helix > average
    res = plan_exact(sc, objective="makespan")
    assert validate_plan(res.plan, sc).valid and res.optimal
    assert res.makespan_s >= count * (1 - 1e-9)
    # one docking more allowed: ROV2 could take two (1 + a docking) and the bound drops
    assert makespan_count_bound(P, model, 1) < count


def test_without_a_docking_cap_the_counts_are_free() -> None:
    """minimize_dockings=False: the bound may spread the cages evenly (two each)."""
    sc = _with_batteries(random_instance(np.random.default_rng(5), 2, 4, 2), [100.0, 40.0])
    P = Problem(sc, MissionIntent.inspect_all(sc), min_dockings=False)
    model = objective_model(P, "makespan")
    helix = max(model.helix_s)
    assert makespan_count_bound(P, model, 0) < 3 * helix


@given(st.integers(1, 4).flatmap(lambda r: st.tuples(
    st.just(r), st.integers(r, 5),
    st.lists(st.integers(0, 6), min_size=25, max_size=25),
    st.lists(st.integers(0, 9), min_size=25, max_size=25))))
@settings(max_examples=150, deadline=None)
def test_bottleneck_assignment_matches_every_assignment(case) -> None:
    """Least largest value first, then the least sum of lengths among those: the same as
    trying every assignment of rows to distinct columns (ties in values included)."""
    r, c, vals, lens = case
    values = np.array(vals[:r * c], dtype=float).reshape(r, c)
    lengths = np.array(lens[:r * c], dtype=float).reshape(r, c)
    span, total, cols = bottleneck_assignment(values, lengths)
    best = min((max(values[i, p[i]] for i in range(r)), sum(lengths[i, p[i]] for i in range(r)))
               for p in itertools.permutations(range(c), r))
    assert (span, total) == best
    assert len(set(cols.tolist())) == r
    assert max(values[i, cols[i]] for i in range(r)) == span
    assert sum(lengths[i, cols[i]] for i in range(r)) == total


@pytest.mark.parametrize("seed", [25, 7])
def test_heuristic_mode_reaches_the_least_makespan(seed: int,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """3 x 6 x 2 worlds where relocations and exchanges from the distance plan stop 2.9-3.7 %
    above the least makespan (the counts are fixed by the dockings and only a three-way change
    helps): the makespan annealing reaches it."""
    from aquachat.planning.exact import planner

    sc = random_instance(np.random.default_rng(seed), 3, 6, 2)
    least = plan_exact(sc, objective="makespan", makespan_tolerance_s=0.0,
                       time_limit_s=60.0)
    assert least.optimal
    monkeypatch.setattr(planner, "EXACT_MAX_SEQUENCES", 0)
    got = plan_exact(sc, objective="makespan")
    assert got.method == "heuristic" and validate_plan(got.plan, sc).valid
    assert got.objective_lower_bound <= least.objective_value * (1 + 1e-9)
    assert got.objective_value <= least.objective_value * (1 + 1e-6)


@pytest.mark.parametrize("seed", [0, 1])
def test_incoming_legs_from_the_geometry_are_the_tables(seed: int) -> None:
    """The count bound's least incoming legs, computed from the geometry (no n x n table), are
    the dense lower-bound leg tables' least over every cage exit and station."""
    sc = random_instance(np.random.default_rng(seed), 3, 9, 3)
    P = _problem(sc)
    legs = P.legs
    n = P.n_cages
    want = [min([legs.cage_cage[i][di][j][dj] for i in range(n) if i != j
                 for di in (0, 1) for dj in (0, 1)]
                + [legs.station_cage[s][j][d] for s in range(P.n_stations) for d in (0, 1)])
            for j in range(n)]
    np.testing.assert_allclose(_least_incoming_legs(P), want, rtol=1e-12, atol=1e-12)
