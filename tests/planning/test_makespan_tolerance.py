"""The makespan tolerance of the exact planner: among the fewest-docking plans whose makespan is
within ``makespan_tolerance_s`` of the least, the one of least total travel; ``optimal`` means
both are proven. Checked at the limit (a plan exactly at ``T1 + tol`` admitted, one just above
not), against a brute force over every discrete plan of tiny worlds, on ``farm-w7`` (the case
that asked for it), for determinism, and through the API and the CLI (bad values refused by
field, value and limit)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from _brute_force import every_route  # tests/ is on sys.path (tests/conftest.py)
from aquachat import api
from aquachat.cli import app
from aquachat.planning.exact import plan_exact
from aquachat.planning.exact.instances import random_instance
from aquachat.planning.exact.objective import (
    DEFAULT_MAKESPAN_TOLERANCE_S,
    TimingModel,
    makespan_tolerance,
    objective_model,
)
from aquachat.planning.exact.problem import Problem, RovSpec
from aquachat.planning.exact.routes import SolvedRoute, empty_route
from aquachat.planning.exact.search import TIE_RTOL, Clock, ExactSearch, within_cap
from aquachat.planning.intent import MissionIntent
from aquachat.planning.validator import validate_plan
from aquachat.world.registry import builtin_scenario

TIMING = TimingModel(recharge_time_s=120.0)


def _search(sc, tolerance_s: float) -> tuple[ExactSearch, list[SolvedRoute]]:
    """The exact search of ``sc`` under the makespan objective with a tolerance."""
    P = Problem(sc, MissionIntent.inspect_all(sc))
    P.densify(lambda: None)
    search = ExactSearch(P, Clock(600.0), objective_model(P, "makespan"), tolerance_s)
    got = search.run()
    assert got is not None and search.complete
    return search, got[0]


def _makespan(search: ExactSearch, routes: list[SolvedRoute]) -> float:
    return search._makespan_of(tuple(search._split_of(routes)), routes)


def _length(routes: list[SolvedRoute]) -> float:
    return math.fsum(rt.length for rt in routes)


# ---------------------------------------------------------------------------- at the limit
def test_within_cap_admits_the_limit_and_float_noise_only() -> None:
    limit = 3489.747812197811
    assert within_cap(limit, limit)
    assert within_cap(math.nextafter(limit, math.inf), limit)
    assert within_cap(limit * (1 + 0.5 * TIE_RTOL), limit)
    assert not within_cap(limit + 1e-3, limit)
    assert not within_cap(limit * (1 + 2 * TIE_RTOL), limit)


@pytest.fixture(scope="module")
def farm_w7_plans() -> tuple[float, float, float, float]:
    """(T1, its travel, makespan and travel of the least-travel plan within a large
    tolerance) of farm-w7, as the search measures them."""
    search, routes = _search(builtin_scenario("farm-w7"), 60.0)
    assert search.least_value < _makespan(search, routes)
    return (search.least_value, search.capped_distance, _makespan(search, routes),
            _length(routes))


def test_a_plan_exactly_at_the_tolerance_is_admitted_and_just_above_is_not(
        farm_w7_plans: tuple[float, float, float, float]) -> None:
    t1, _, t_short, d_short = farm_w7_plans
    gap = t_short - t1  # 0.23 s on farm-w7
    assert 0.1 < gap < 1.0
    at, at_routes = _search(builtin_scenario("farm-w7"), gap)
    assert at.least_value == t1
    assert _makespan(at, at_routes) == t_short  # exactly at T1 + tol: the shorter plan
    assert _length(at_routes) == pytest.approx(d_short, rel=1e-12)
    below, below_routes = _search(builtin_scenario("farm-w7"), gap - 1e-3)
    assert _makespan(below, below_routes) == t1  # 1 ms short of it: the least makespan's plan
    assert _length(below_routes) > d_short + 20.0
    assert below.capped_distance == pytest.approx(_length(below_routes), rel=1e-12)


def test_the_bound_stays_the_least_makespans_and_both_searches_close() -> None:
    search, routes = _search(builtin_scenario("farm-w7"), DEFAULT_MAKESPAN_TOLERANCE_S)
    assert search.least_lower == pytest.approx(search.least_value, rel=1e-9)
    assert search.capped_distance_lower == pytest.approx(search.capped_distance, rel=1e-9)
    assert search.tolerance_proven(1e-6)
    assert _makespan(search, routes) <= search.least_value + DEFAULT_MAKESPAN_TOLERANCE_S


# ---------------------------------------------------------------------------- farm-w7
def test_farm_w7_now_gets_the_shorter_plan() -> None:
    """The least makespan (3489.52 s) takes 232.46 m; the default tolerance of 5 s gives the
    plan of 210.95 m at 3489.75 s, the least travel of any fewest-docking plan."""
    sc = builtin_scenario("farm-w7")
    default = plan_exact(sc)
    strict = plan_exact(sc, makespan_tolerance_s=0)
    by_distance = plan_exact(sc, objective="distance")
    assert strict.makespan_tolerance_s == 0.0 and math.isnan(strict.least_makespan_s)
    assert strict.makespan_s == pytest.approx(3489.517, abs=1e-3)
    assert strict.total_distance_m == pytest.approx(232.457, abs=1e-3)
    assert default.makespan_tolerance_s == DEFAULT_MAKESPAN_TOLERANCE_S == 5.0
    assert default.optimal and default.method == "exact"
    assert default.least_makespan_s == pytest.approx(strict.makespan_s, abs=1e-5)
    assert default.objective_lower_bound == pytest.approx(strict.makespan_s, abs=1e-5)
    assert default.makespan_s == pytest.approx(3489.748, abs=1e-3)
    assert default.makespan_s <= default.least_makespan_s + 5.0
    assert default.total_distance_m == pytest.approx(by_distance.total_distance_m, rel=1e-9)
    assert default.total_distance_m == pytest.approx(210.953, abs=1e-3)
    assert default.objective_value == pytest.approx(default.makespan_s, rel=1e-12)
    assert "within the makespan tolerance 5 s" in default.explanation
    assert validate_plan(default.plan, sc).valid


def test_same_world_same_plan() -> None:
    for sc in (builtin_scenario("farm-w7"),
               random_instance(np.random.default_rng(7), 2, 4, 2, battery_range=(35.0, 60.0))):
        a, b = plan_exact(sc, makespan_tolerance_s=30.0), plan_exact(sc, makespan_tolerance_s=30.0)
        assert a.plan == b.plan
        assert (a.makespan_s, a.total_distance_m) == (b.makespan_s, b.total_distance_m)


# ---------------------------------------------------------------------------- brute force
def _route_time(P: Problem, rv: RovSpec, length: float, cages: tuple[int, ...], docks: int,
                legs: int, t: TimingModel) -> float:
    """Route duration (s), written out from the timing model's definition."""
    helix = sum(t.helix_s(P.cage_z_entry[c][0] - P.cage_z_entry[c][1], P.standoff_m)
                for c in cages)
    return length / t.cruise_speed + legs * t.cruise_speed / t.accel + helix \
        + docks * t.recharge_time_s


def _every_plan(P: Problem, t: TimingModel) -> list[tuple[int, float, float]]:
    """(fleet dockings, makespan s, total travel m) of every discrete plan (every route of
    every part, not only the shortest)."""
    n, nr = P.n_cages, len(P.rovs)
    part: dict[tuple[int, tuple[int, ...], int], list[tuple[int, float, float]]] = {}
    for ri, rv in enumerate(P.rovs):
        for f in range(P.n_stations):
            rt = empty_route(P, rv, f)
            if rt is not None:
                stays = rt.final is None
                part[(ri, (), f)] = [(0, 0.0 if stays else _route_time(P, rv, rt.length, (), 0,
                                                                       1, t), rt.length)]
            for r in range(1, n + 1):
                for subset in itertools.combinations(range(n), r):
                    part[(ri, subset, f)] = [
                        (m, _route_time(P, rv, rt.length, seq, m, legs, t), rt.length)
                        for seq in itertools.permutations(subset)
                        for rt, m, legs in every_route(P, rv, seq, f)]
    plans = []
    for owner in itertools.product(range(nr), repeat=n):
        subsets = [tuple(c for c in range(n) if owner[c] == ri) for ri in range(nr)]
        for finals in itertools.permutations(range(P.n_stations), nr):
            options = [part.get((ri, subsets[ri], finals[ri]), []) for ri in range(nr)]
            for combo in itertools.product(*options):
                plans.append((sum(c[0] for c in combo), max(c[1] for c in combo),
                              math.fsum(c[2] for c in combo)))
    return plans


@pytest.mark.parametrize("seed,n_cages", [(0, 3), (1, 3), (2, 3), (3, 4)])
def test_plan_exact_matches_the_brute_force_at_every_tolerance(seed: int, n_cages: int) -> None:
    sc = random_instance(np.random.default_rng(seed), 2, n_cages, 2, battery_range=(35.0, 60.0))
    intent = MissionIntent.inspect_all(sc)
    P = Problem(sc, intent)
    plans = _every_plan(P, TIMING)
    docks = min(p[0] for p in plans)
    fewest = [p for p in plans if p[0] == docks]
    least = min(p[1] for p in fewest)
    steps = sorted({round(p[1] - least, 6) for p in fewest})
    # around the first few makespans above the least: just below and just above each
    tolerances = {0.0, 5.0, 1e6, *(s + d for s in steps[1:4] for d in (-1e-3, 1e-3))}
    for tol in sorted(x for x in tolerances if x >= 0):
        admitted = [p for p in fewest if p[1] <= least + tol]
        want = min(p[2] for p in admitted)
        res = plan_exact(sc, intent, timing=TIMING, makespan_tolerance_s=tol, time_limit_s=60.0)
        assert res.optimal, (tol, res.explanation)
        assert validate_plan(res.plan, sc, intent).valid
        assert res.makespan_s <= least * (1 + 1e-8) + tol, tol  # written to 1e-6 m
        assert res.total_distance_m == pytest.approx(want, rel=1e-6), tol
        assert res.objective_lower_bound == pytest.approx(least, rel=1e-6)


# ---------------------------------------------------------------------------- inputs
@pytest.mark.parametrize("bad", [-1.0, math.inf, math.nan, True, "5"])
def test_bad_tolerances_are_refused_by_field_value_and_limit(bad: object) -> None:
    with pytest.raises(ValueError, match=r"makespan_tolerance_s = .*finite number >= 0 s"):
        makespan_tolerance(bad, "makespan")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="makespan_tolerance_s"):
        plan_exact(builtin_scenario("paper-w0"), makespan_tolerance_s=bad)  # type: ignore[arg-type]
    with pytest.raises(api.InputError, match="makespan_tolerance_s: value") as err:
        api.plan("Inspect all fish nets", "paper-w0", makespan_tolerance_s=bad)  # type: ignore[arg-type]
    assert err.value.param == "makespan_tolerance_s"


def test_a_tolerance_applies_to_the_makespan_of_the_exact_approach_only() -> None:
    assert makespan_tolerance(None, "makespan") == DEFAULT_MAKESPAN_TOLERANCE_S
    assert makespan_tolerance(None, "distance") == makespan_tolerance(0, "energy") == 0.0
    with pytest.raises(ValueError, match="makespan objective only, not 'distance'"):
        plan_exact(builtin_scenario("paper-w0"), objective="distance", makespan_tolerance_s=5)
    with pytest.raises(api.InputError, match="makespan objective only"):
        api.plan("Inspect all fish nets", "paper-w0", objective="energy",
                 makespan_tolerance_s=1.0)
    with pytest.raises(api.InputError, match="exact approach only"):
        api.plan("Inspect all fish nets", "paper-w0", approach="clp", makespan_tolerance_s=1.0)
    by_distance = plan_exact(builtin_scenario("paper-w0"), objective="distance",
                             makespan_tolerance_s=0)
    assert by_distance.makespan_tolerance_s == 0.0


def test_api_and_cli_pass_the_tolerance() -> None:
    res = api.plan("Inspect all fish nets", "farm-w7", makespan_tolerance_s=0)
    assert res.exact is not None and res.exact.total_distance_m == pytest.approx(232.457,
                                                                                 abs=1e-3)
    res = api.plan("Inspect all fish nets", "farm-w7")
    assert res.exact is not None and res.exact.total_distance_m == pytest.approx(210.953,
                                                                                 abs=1e-3)
    runner = CliRunner()
    got = runner.invoke(app, ["plan", "Inspect all fish nets", "-s", "farm-w7"])
    assert got.exit_code == 0, got.output
    assert ("makespan 3489.75 s (least 3489.52 s + tolerance 5 s: least travel within it; "
            "lower bound 3489.52 s, proven optimal at the nominal standoff 3.0 m)") in got.output
    got = runner.invoke(app, ["plan", "Inspect all fish nets", "-s", "farm-w7",
                              "--makespan-tolerance", "0"])
    assert got.exit_code == 0, got.output
    assert "makespan 3489.52 s (lower bound 3489.52 s, proven optimal" in got.output
    assert "total travel 232.46 m" in got.output
    got = runner.invoke(app, ["plan", "Inspect all fish nets", "--makespan-tolerance", "-2"])
    assert got.exit_code == 2, got.output
    assert "makespan_tolerance_s: value -2.0: must be a finite number >= 0 s" in got.output


# ---------------------------------------------------------------------------- RULES §4
def _final_station_choices(sc, intent: MissionIntent, tolerance_s: float):
    """The plan's makespan cap and, for every assignment of the final stations to the plan's
    own cage subsets, (makespan s, travel m) of its best routes."""
    P = Problem(sc, intent)
    P.densify(lambda: None)
    search = ExactSearch(P, Clock(600.0), objective_model(P, "makespan"), tolerance_s)
    got = search.run()
    assert got is not None and search.tolerance_proven(1e-6)
    split = search._split_of(got[0])
    out = []
    for finals in itertools.permutations(range(P.n_stations), len(P.rovs)):
        choice = tuple((sub, f) for (sub, _), f in zip(split, finals, strict=True))
        parts = [search.solve_part(ri, sub, f)[0] for ri, (sub, f) in enumerate(choice)]
        if all(p is not None for p in parts):
            out.append((search._makespan_of(choice, parts), _length(parts)))
    return search.least_value + tolerance_s, search.capped_distance, out


@pytest.mark.parametrize("case", ["paper-w4", "paper-w0 ROV1 idle"])
def test_the_final_docking_soft_rule_is_kept_unless_it_costs_more_than_the_tolerance(
        case: str) -> None:
    """RULES section 4's soft rule on the total final-docking distance does not name an
    objective, and the validator judges it as written. Under the makespan the planner keeps it
    whenever the docking-optimal final stations cost no more than the tolerance: any other
    choice of final stations that travels less is over the makespan cap. paper-w4: the
    docking-optimal stations cost 24.76 s (ROV2 finishes last), so the default 5 s keeps the
    warning and 20 s clears it (a plan of 3216.16 s and 184.48 m); paper-w0 with ROV1 idle:
    13.73 s."""
    sc = builtin_scenario(case.split()[0])
    intent = (MissionIntent(cages=sc.cage_ids, idle_rovs=("ROV1",)) if "idle" in case
              else MissionIntent.inspect_all(sc))
    cap, travel, choices = _final_station_choices(sc, intent, DEFAULT_MAKESPAN_TOLERANCE_S)
    assert len(choices) >= 2
    for makespan, length in choices:
        assert length >= travel * (1 - 1e-9) or makespan > cap
    default = plan_exact(sc, intent)
    rules = [f.rule for f in validate_plan(default.plan, sc, intent).findings]
    assert rules == ["docking_distance"]
    wider = plan_exact(sc, intent, makespan_tolerance_s=20.0)
    assert wider.optimal and wider.makespan_s <= wider.least_makespan_s + 20.0
    assert validate_plan(wider.plan, sc, intent).findings == ()
    assert wider.total_distance_m < default.total_distance_m - 10.0


def test_a_time_limit_in_the_second_search_keeps_the_least_makespans_plan() -> None:
    sc = builtin_scenario("farm-w7")
    P = Problem(sc, MissionIntent.inspect_all(sc))
    P.densify(lambda: None)
    now = [0.0]
    search = ExactSearch(P, Clock(100.0, lambda: now[0]), objective_model(P, "makespan"), 5.0)
    search.build_tables()
    combos = search.combos()
    first = search._branch_and_bound(combos, search._objective_part_lower,
                                     search._objective_aggregate, search._objective_score)
    assert first is not None and search.complete
    now[0] = 1000.0  # the deadline passes between the two searches
    routes = search.least_distance_within(combos, first[0], _makespan(search, first[0]) + 5.0)
    assert routes == first[0] and not search.complete and search.timed_out
    assert search.capped_distance == pytest.approx(232.457, abs=1e-3)
    assert search.capped_distance_lower < search.capped_distance  # nothing proven
