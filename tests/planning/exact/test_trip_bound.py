"""The trip LP bound (issue 14, item 2) is a valid lower bound: never above a proven optimum,
and it tightens the heuristic mode's bound at 10 x 50 x 4."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aquachat.planning.exact import plan_exact
from aquachat.planning.exact.bounds import assignment_bound
from aquachat.planning.exact.instances import random_instance
from aquachat.planning.exact.problem import Problem
from aquachat.planning.exact.trip_bound import trip_bound, trip_columns
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.world.registry import builtin_scenario


@pytest.mark.parametrize("min_dockings", [True, False])
@pytest.mark.parametrize("seed,size", [(s, (3, 6, 2)) for s in range(4)]
                         + [(s, (2, 6, 2)) for s in range(2)])
def test_trip_bound_below_the_proven_optimum(seed: int, size: tuple[int, int, int],
                                             min_dockings: bool) -> None:
    sc = random_instance(np.random.default_rng(seed), *size)
    intent = MissionIntent.inspect_all(sc)
    res = plan_exact(sc, intent, minimize_dockings=min_dockings, time_limit_s=60.0)
    assert res.optimal
    lb = trip_bound(Problem(sc, intent, min_dockings))
    assert math.isfinite(lb)
    assert 0.0 < lb <= res.total_distance_m + 1e-9


@pytest.mark.parametrize("sid", ["paper-w0", "paper-s2", "paper-s4", "paper-final"])
def test_trip_bound_below_the_paper_optima(sid: str) -> None:
    sc = builtin_scenario(sid)
    res = plan_exact(sc)
    lb = trip_bound(Problem(sc, MissionIntent.inspect_all(sc)))
    assert res.optimal and lb <= res.total_distance_m + 1e-9


def test_trip_bound_does_not_apply_to_assignments() -> None:
    sc = builtin_scenario("paper-w0")
    intent = MissionIntent(cages=sc.cage_ids, assignments=(
        Assignment(rov="ROV1", cages=("cage_1", "cage_2", "cage_3")),))
    assert trip_bound(Problem(sc, intent)) == -math.inf


def test_trip_bound_tightens_the_large_bound() -> None:
    sc = random_instance(np.random.default_rng(2026), 10, 50, 4)
    P = Problem(sc, MissionIntent.inspect_all(sc))
    assert trip_columns(50, 10, 3) < 400_000
    lb = trip_bound(P)
    old = assignment_bound(P, math.inf)
    assert lb > 1.1 * old
    res = plan_exact(sc, time_limit_s=30.0)
    # the planner reports the column generation bound (test_colgen.py), at least the trip LP
    assert lb - 1e-6 <= res.lower_bound_m < res.total_distance_m
