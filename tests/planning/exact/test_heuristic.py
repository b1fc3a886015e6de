"""The heuristic mode's annealing search (issue 14): near the proven optimum on small worlds,
deterministic for a seed, assignments and orders kept, its fast route values consistent with
the refinement and the docking programme."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aquachat.planning.exact import plan_exact
from aquachat.planning.exact import planner as exact_planner
from aquachat.planning.exact.heuristic import Heuristic
from aquachat.planning.exact.instances import random_instance
from aquachat.planning.exact.lns import BoundInsertion, FleetScore, LnsSettings, lns_search
from aquachat.planning.exact.patterns import docking_dp
from aquachat.planning.exact.problem import Problem
from aquachat.planning.exact.routes import quick_route_length, refine_route, route_nodes
from aquachat.planning.exact.search import Clock
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.planning.plan import InspectNet, MoveTo, Plan
from aquachat.planning.validator import validate_plan


def _docks(plan: Plan) -> int:
    total = 0
    for rp in plan.rovs.values():
        moves = [a for a in rp.actions if isinstance(a, MoveTo)]
        total += sum(1 for a in moves[:-1] if a.is_docking)
    return total


def _forced_heuristic(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(exact_planner, "EXACT_MAX_SEQUENCES", 0)


# worlds where the old heuristic was 10-25 % above the optimum (benchmarks/bench_heuristic.py)
@pytest.mark.parametrize(("size", "seed"), [((3, 6, 2), 5), ((3, 6, 2), 24), ((2, 7, 2), 7),
                                            ((2, 7, 2), 22)])
def test_heuristic_near_the_proven_optimum(size: tuple[int, int, int], seed: int,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    sc = random_instance(np.random.default_rng(seed), *size)
    exact = plan_exact(sc, objective="distance", time_limit_s=60.0)
    assert exact.optimal
    _forced_heuristic(monkeypatch)
    heur = plan_exact(sc, objective="distance", time_limit_s=60.0)
    assert heur.method == "heuristic"
    assert validate_plan(heur.plan, sc).valid
    assert _docks(heur.plan) == _docks(exact.plan)
    assert exact.total_distance_m - 1e-6 <= heur.total_distance_m
    assert heur.total_distance_m <= 1.03 * exact.total_distance_m


def test_heuristic_is_deterministic(monkeypatch: pytest.MonkeyPatch) -> None:
    sc = random_instance(np.random.default_rng(3), 3, 6, 2)
    _forced_heuristic(monkeypatch)
    a = plan_exact(sc, objective="distance", time_limit_s=30.0)
    b = plan_exact(sc, objective="distance", time_limit_s=30.0)
    assert a.method == b.method == "heuristic" and not a.stopped_by
    assert a.plan == b.plan
    assert a.total_distance_m == b.total_distance_m


def test_heuristic_keeps_assignments_and_orders(monkeypatch: pytest.MonkeyPatch) -> None:
    sc = random_instance(np.random.default_rng(4), 3, 8, 2, battery_range=(60.0, 100.0))
    cages = sc.cage_ids
    intent = MissionIntent(cages=cages, assignments=(
        Assignment(rov="ROV1", cages=(cages[5], cages[0], cages[3]), ordered=True),
        Assignment(rov="ROV3", cages=(cages[7],))))
    _forced_heuristic(monkeypatch)
    res = plan_exact(sc, intent, objective="distance", time_limit_s=60.0)
    assert res.method == "heuristic"
    rep = validate_plan(res.plan, sc, intent)
    assert rep.valid, rep.to_text()
    seen = [a.target for a in res.plan["ROV1"].actions if isinstance(a, InspectNet)]
    assert [c for c in seen if c in (cages[5], cages[0], cages[3])] == [cages[5], cages[0],
                                                                         cages[3]]
    assert cages[7] in [a.target for a in res.plan["ROV3"].actions if isinstance(a, InspectNet)]


def test_quick_length_bounds_the_refined_route() -> None:
    """The quick length is the length at angles on the circles (never below the refined
    optimum's certified bound) and close to the refined length; sweeps only shorten it."""
    sc = random_instance(np.random.default_rng(2026), 10, 50, 4)
    P = Problem(sc, MissionIntent.inspect_all(sc), True)
    rng = np.random.default_rng(1)
    for _ in range(40):
        ri = int(rng.integers(len(P.rovs)))
        seq = [int(c) for c in rng.choice(P.n_cages, int(rng.integers(1, 9)), replace=False)]
        bounds, pats = docking_dp(P, P.rovs[ri], seq)
        f = int(np.argmin(bounds))
        nodes = route_nodes(P, P.rovs[ri], pats[f], f)
        ref = refine_route(nodes)
        q0, q2 = quick_route_length(nodes, 0), quick_route_length(nodes, 2)
        assert ref.lower_bound_m - 1e-9 <= q2 <= q0 + 1e-9
        assert q0 <= 1.05 * ref.length_m
        assert q2 <= 1.01 * ref.length_m


def test_bound_insertion_equals_the_docking_programme() -> None:
    sc = random_instance(np.random.default_rng(7), 4, 20, 3)
    P = Problem(sc, MissionIntent.inspect_all(sc), True)
    heur = Heuristic(P, Clock(10.0))
    ins = BoundInsertion(P)
    rng = np.random.default_rng(0)
    for _ in range(30):
        ri = int(rng.integers(len(P.rovs)))
        picked = [int(c) for c in rng.choice(P.n_cages, int(rng.integers(2, 10)), replace=False)]
        c, base = picked[0], picked[1:]
        positions = list(range(len(base) + 1))
        got = ins.values(ri, base, c, positions)
        want = [heur.cost(ri, base[:q] + [c] + base[q:]) for q in positions]
        assert got == pytest.approx(want, rel=1e-12, abs=1e-9)


def test_lns_search_stops_when_told_and_keeps_every_cage() -> None:
    sc = random_instance(np.random.default_rng(2026), 10, 50, 4)
    P = Problem(sc, MissionIntent.inspect_all(sc), True)
    heur = Heuristic(P, Clock(10.0))
    start = heur.construct()
    score = FleetScore(P, heur.cost)
    calls = []

    def stop() -> bool:
        calls.append(1)
        return len(calls) > 25

    best, steps, stopped = lns_search(P, start, score, np.random.default_rng(0), stop,
                                      LnsSettings(), insert_cost=heur.cost,
                                      bound=BoundInsertion(P))
    assert stopped and steps == 25
    assert sorted(c for sq in best for c in sq) == list(range(P.n_cages))
    assert score.fleet(best) <= score.fleet(start) + 1e-9
    assert math.isfinite(score.fleet(best))
