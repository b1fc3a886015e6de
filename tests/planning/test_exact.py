"""Exact planner: CASES.md cases, optimality against a brute force, bounds, infeasibility."""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.planning.exact import ExactResult, InfeasibleMission, plan_exact
from aquachat.planning.exact import planner as exact_planner
from aquachat.planning.exact.bounds import assignment_bound, capacity_bound, radial_bound
from aquachat.planning.exact.instances import random_instance
from aquachat.planning.exact.problem import Problem
from aquachat.planning.exact.routes import CageVisit, FixedPoint, refine_route, route_length
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.planning.plan import InspectNet, MoveTo, Plan
from aquachat.planning.rollout import rollout
from aquachat.planning.validator import validate_plan
from aquachat.world.models import Scenario
from aquachat.world.registry import builtin_scenario

W0 = builtin_scenario("paper-w0")
W4 = builtin_scenario("paper-w4")

PROMPT_CASES = {
    1: (W0, MissionIntent(cages=W0.cage_ids)),
    2: (W0, MissionIntent(cages=W0.cage_ids, assignments=(
        Assignment(rov="ROV1", cages=("cage_1", "cage_3"), ordered=True),
        Assignment(rov="ROV2", cages=("cage_2", "cage_4", "cage_5"), ordered=True)))),
    3: (W0, MissionIntent(cages=W0.cage_ids, battery_cap={"ROV1": 50.0, "ROV2": 50.0})),
    4: (W4, MissionIntent(cages=W4.cage_ids, max_net_depth={"ROV2": 5.0})),
    5: (W0, MissionIntent(cages=W0.cage_ids, assignments=(
        Assignment(rov="ROV1", cages=("cage_1", "cage_2", "cage_3")),
        Assignment(rov="ROV2", cages=("cage_4", "cage_5"))))),
}


def _docks(plan: Plan, rov: str) -> list[str]:
    """Intermediate docking targets of one ROV."""
    acts = plan[rov].actions
    return [a.target for a in acts[:-1] if isinstance(a, MoveTo) and a.is_docking]


def _check_common(res: ExactResult, sc: Scenario, intent: MissionIntent) -> None:
    rep = validate_plan(res.plan, sc, intent)
    assert rep.valid, rep.to_text()
    assert not rep.findings, [f.message for f in rep.findings]  # no soft-rule warning either
    # reported numbers agree with the rollout of the written plan
    total = 0.0
    for rov in sc.rov_ids:
        ro = rollout(sc, rov, res.plan[rov], intent.start_battery(sc, rov))
        assert res.per_rov_distance_m[rov] == pytest.approx(ro.total_distance_m, abs=1e-9)
        total += ro.total_distance_m
        if ro.steps:
            assert ro.min_battery >= sc.rules.min_battery - 1e-9
    assert res.total_distance_m == pytest.approx(total, abs=1e-9)
    assert res.makespan_m == pytest.approx(max(res.per_rov_distance_m.values()))
    assert res.lower_bound_m <= res.total_distance_m + 1e-9
    assert 0.0 <= res.gap <= 1.0
    # every move_to a cage is at the helix start (soft rule) and on the standoff circle
    for rov in sc.rov_ids:
        acts = res.plan[rov].actions
        for a, b in itertools.pairwise(acts):
            if isinstance(b, InspectNet):
                cage = sc.cage_by_id[b.target]
                assert isinstance(a, MoveTo) and a.target == b.target
                assert math.hypot(a.x - cage.x, a.y - cage.y) == pytest.approx(3.0, abs=1e-5)
                top = b.direction == "top-to-bottom"
                assert a.z == (cage.net_top if top else cage.net_bottom)


#: The paper's measure (distance, explicit) and the planner's default (makespan): every CASES.md
#: "a correct plan" column holds under both.
OBJECTIVES_CHECKED = ("distance", "makespan")


@pytest.mark.parametrize("objective", OBJECTIVES_CHECKED)
@pytest.mark.parametrize("case", sorted(PROMPT_CASES))
def test_prompt_cases(case: int, objective: str) -> None:
    sc, intent = PROMPT_CASES[case]
    res = plan_exact(sc, intent, objective=objective)
    _check_common(res, sc, intent)
    assert res.objective == objective
    assert res.optimal and res.method == "exact"
    ins = res.plan.inspected
    assert sorted(ins["ROV1"] + ins["ROV2"]) == sorted(sc.cage_ids)
    if case == 1:
        # ROV1 (40 %) inspects once per start charge, ROV2 three times: a docking is needed
        assert _docks(res.plan, "ROV1") or _docks(res.plan, "ROV2")
    elif case == 2:
        assert ins["ROV1"] == ("cage_1", "cage_3")
        assert ins["ROV2"] == ("cage_2", "cage_4", "cage_5")
        acts = res.plan["ROV1"].actions
        k1 = next(i for i, a in enumerate(acts) if isinstance(a, InspectNet))
        k3 = max(i for i, a in enumerate(acts) if isinstance(a, InspectNet))
        assert any(isinstance(a, MoveTo) and a.is_docking for a in acts[k1:k3])
    elif case == 3:
        for rov in ("ROV1", "ROV2"):
            assert res.final_battery[rov] <= 50.0 + 1e-9 or _docks(res.plan, rov)
        # ROV2 capped at 50 % inspects at most once without docking
        assert len(ins["ROV2"]) <= 1 or _docks(res.plan, "ROV2")
    elif case == 4:
        assert not {"cage_4", "cage_5"} & set(ins["ROV2"])
    elif case == 5:
        assert sorted(ins["ROV1"]) == ["cage_1", "cage_2", "cage_3"]
        assert sorted(ins["ROV2"]) == ["cage_4", "cage_5"]


PROMPT_TEXT = {
    1: "Inspect all five cages using ROV1 and ROV2 with intermediate docking if needed",
    2: "Assign ROV1 to inspect Cage1, Cage3 and ROV2 to inspect Cage2, Cage4, Cage5 sequentially",
    3: "Plan efficient inspection under 50% battery constraint for each ROV",
    4: "If ROV2 has a failed vertical thruster, skip deep cages and assign accordingly",
    5: "ROV1 to inspect cages 1-3 and dock, ROV2 to inspect remaining",
}


@pytest.mark.parametrize("objective", OBJECTIVES_CHECKED)
@pytest.mark.parametrize("case", sorted(PROMPT_TEXT))
def test_prompt_cases_through_the_interpreter(case: int, objective: str) -> None:
    interpret = pytest.importorskip("aquachat.planning.interpret").interpret
    sc, direct = PROMPT_CASES[case]
    intent = interpret(PROMPT_TEXT[case], sc)
    res = plan_exact(sc, intent, objective=objective)
    _check_common(res, sc, intent)
    assert res.optimal
    ref = plan_exact(sc, direct, objective=objective)
    assert res.total_distance_m == pytest.approx(ref.total_distance_m, rel=1e-9)
    assert res.objective_value == pytest.approx(ref.objective_value, rel=1e-9)


@pytest.mark.parametrize("objective", OBJECTIVES_CHECKED)
@pytest.mark.parametrize("sid", ["paper-s1", "paper-s2", "paper-s3", "paper-s4", "paper-final"])
def test_scenario_cases(sid: str, objective: str) -> None:
    sc = builtin_scenario(sid)
    intent = MissionIntent.inspect_all(sc, "Inspect all fish nets.")
    res = plan_exact(sc, intent, objective=objective)
    _check_common(res, sc, intent)
    assert res.optimal
    ins = res.plan.inspected
    assert sorted(ins["ROV1"] + ins["ROV2"]) == sorted(sc.cage_ids)
    if sid == "paper-s1":
        assert _docks(res.plan, "ROV1") or _docks(res.plan, "ROV2")
    if sid in ("paper-s2", "paper-final"):
        assert not _docks(res.plan, "ROV1") and not _docks(res.plan, "ROV2")
    if sid == "paper-s3":
        assert ins["ROV1"]  # 4-DOF kept with thrusters 2 and 5 failed: it still inspects
        assert res.plan["ROV1"].thruster_status == "Faulty Thrusters: 2, 5"
    if sid == "paper-s4":
        acts = res.plan["ROV1"].actions
        assert len(acts) == 1 and isinstance(acts[0], MoveTo) and acts[0].is_docking
        assert sorted(ins["ROV2"]) == sorted(sc.cage_ids)
        assert res.plan["ROV1"].battery_status == "40%"


def test_status_fields_and_explanation() -> None:
    res = plan_exact(W0, MissionIntent(cages=W0.cage_ids))
    assert res.plan["ROV1"].thruster_status == "Faulty Thrusters: 1"
    assert res.plan["ROV2"].thruster_status == "All Thrusters Functional"
    for rov in W0.rov_ids:
        assert res.plan[rov].battery_status == f"{res.final_battery[rov]:g}%"
    assert "ROV1 (40 %" in res.explanation and "proven optimal" in res.explanation


@pytest.mark.parametrize("objective", OBJECTIVES_CHECKED)
def test_optimality_is_stated_at_the_nominal_standoff(objective: str) -> None:
    """Issue 14: the validator accepts 3.0 +- 0.1 m, the proof holds on the 3.0 m circle only,
    and every statement of optimality says so."""
    res = plan_exact(W0, objective=objective)
    assert res.optimal and res.standoff_m == W0.rules.standoff == 3.0
    assert res.optimal_at == {"standoff_m": 3.0}
    assert res.optimality == "optimal at the nominal standoff 3.0 m"
    assert "proven optimal at the nominal standoff 3.0 m" in res.explanation
    assert "proven optimal (" not in res.explanation and "proven optimal." not in res.explanation
    forced = plan_exact(W0, objective=objective, time_limit_s=1e-9)
    assert not forced.optimal and forced.optimality == "not proven optimal"


@pytest.mark.parametrize("objective", OBJECTIVES_CHECKED)
def test_deterministic(objective: str) -> None:
    a = plan_exact(W0, MissionIntent(cages=W0.cage_ids), objective=objective)
    b = plan_exact(W0, MissionIntent(cages=W0.cage_ids), objective=objective)
    assert a.plan == b.plan and a.plan.to_paper_json() == b.plan.to_paper_json()
    assert a.total_distance_m == b.total_distance_m and a.lower_bound_m == b.lower_bound_m


# ------------------------------------------------------------------------------ brute force

TINY = Scenario.model_validate({
    "id": "tiny",
    "cages": [{"id": "cage_1", "x": 0, "y": 0}, {"id": "cage_2", "x": 15, "y": 5},
              {"id": "cage_3", "x": 5, "y": -14, "net_bottom": -8}],
    "docking_stations": [{"id": "docking_station_1", "x": 8, "y": 2},
                         {"id": "docking_station_2", "x": -6, "y": 8}],
    "rovs": [{"id": "ROV1", "position": [2, 6, -1], "battery": 40},
             {"id": "ROV2", "position": [14, -6, -2], "battery": 70}],
})

#: The same with both ROVs at one inspection per start charge: a docking is needed.
TINY_DOCK = TINY.with_rov("ROV2", battery=45.0)

_M = 240  # grid angles per circle in the brute force


def _grid_route_min(start: tuple[float, float, float], items: list[tuple],
                    finals: list[tuple[float, float]]) -> np.ndarray:
    """Least length per final station over a grid of angles (exact DP over the grid): an
    upper bound of the continuous optimum of this route, within ~r (2 pi / M)^2 of it."""
    ang = np.linspace(-np.pi, np.pi, _M, endpoint=False)
    prev_pts = np.array([start])  # exit positions of the previous node
    cost = np.zeros(1)
    for it in items:
        if it[0] == "dock":
            ent = np.array([[it[1], it[2], 0.0]])
            ext = ent
        else:
            _, cx, cy, r, zin, zout = it
            xy = np.stack([cx + r * np.cos(ang), cy + r * np.sin(ang)], axis=1)
            ent = np.column_stack([xy, np.full(_M, zin)])
            ext = np.column_stack([xy, np.full(_M, zout)])
        d = np.linalg.norm(prev_pts[:, None, :] - ent[None, :, :], axis=2)
        cost = (cost[:, None] + d).min(axis=0)
        prev_pts = ext
    fin = np.array([[x, y, 0.0] for x, y in finals])
    d = np.linalg.norm(prev_pts[:, None, :] - fin[None, :, :], axis=2)
    return (cost[:, None] + d).min(axis=0)


@functools.cache
def _brute_force(sc: Scenario) -> tuple[float, float]:
    """Independent enumeration: every split of the cages, every order, every placement of the
    least number of dockings per ROV at every station, every first direction per charge, every
    pair of distinct final stations; angles on a fine grid. Returns the least total distance,
    and the least total among the splits with the fewest dockings in all."""
    rules = sc.rules
    cages = sc.cages
    st = [(s.x, s.y) for s in sc.docking_stations]
    best_part: dict[tuple[str, tuple[str, ...], int], float] = {}
    docks_of: dict[tuple[str, tuple[str, ...]], int] = {}
    for rov in sc.rovs:
        k0 = int((rov.battery - rules.min_battery) // rules.inspection_cost)
        kc = int((rules.recharge_level - rules.min_battery) // rules.inspection_cost)
        for k in range(len(cages) + 1):
            for subset in itertools.combinations([c.id for c in cages], k):
                m = 0 if k <= k0 else math.ceil((k - k0) / kc)
                docks_of[(rov.id, subset)] = m
                if k == 0:
                    for f in range(len(st)):
                        best_part[(rov.id, subset, f)] = math.dist(rov.position, (*st[f], 0.0))
                    continue
                val = np.full(len(st), np.inf)
                for order in itertools.permutations(subset):
                    # dockings before inspections at positions ``gaps``
                    for gaps in itertools.combinations(range(k), m):
                        seg_sizes = np.diff([0, *gaps, k])
                        if seg_sizes[0] > k0 or any(s_ > kc for s_ in seg_sizes[1:]):
                            continue
                        for stations in itertools.product(range(len(st)), repeat=m):
                            for firsts in itertools.product((0, 1), repeat=m + 1):
                                items: list[tuple] = []
                                seg, dirn = 0, firsts[0]
                                for t, cid in enumerate(order):
                                    if t in gaps:
                                        items.append(("dock", *st[stations[gaps.index(t)]]))
                                        seg += 1
                                        dirn = firsts[seg]
                                    c = sc.cage_by_id[cid]
                                    zin, zout = ((c.net_top, c.net_bottom) if dirn == 0
                                                 else (c.net_bottom, c.net_top))
                                    items.append(("cage", c.x, c.y, 3.0, zin, zout))
                                    dirn = 1 - dirn
                                val = np.minimum(val, _grid_route_min(rov.position, items, st))
                for f in range(len(st)):
                    best_part[(rov.id, subset, f)] = float(val[f])
    best = (math.inf, math.inf)
    best_any = math.inf
    ids = [c.id for c in cages]
    for owner in itertools.product(range(len(sc.rovs)), repeat=len(ids)):
        subsets = [tuple(c for c, o in zip(ids, owner, strict=True) if o == q)
                   for q in range(len(sc.rovs))]
        for finals in itertools.permutations(range(len(st)), len(sc.rovs)):
            tot = sum(best_part[(rv.id, subsets[q], finals[q])] for q, rv in enumerate(sc.rovs))
            docks = sum(docks_of[(rv.id, subsets[q])] for q, rv in enumerate(sc.rovs))
            best = min(best, (docks, tot))
            best_any = min(best_any, tot)
    return best_any, best[1]


@pytest.mark.parametrize("world", ["tiny", "tiny-dock"])
@pytest.mark.parametrize("min_dockings", [False, True])
def test_optimal_against_brute_force(world: str, min_dockings: bool) -> None:
    sc = TINY if world == "tiny" else TINY_DOCK
    # the brute force is of total distance: the distance objective, explicitly
    res = plan_exact(sc, None, minimize_dockings=min_dockings, objective="distance")
    intent = MissionIntent.inspect_all(sc)
    _check_common(res, sc, intent)
    assert res.optimal
    if world == "tiny-dock":
        assert _docks(res.plan, "ROV1") or _docks(res.plan, "ROV2")
    brute = _brute_force(sc)[1 if min_dockings else 0]
    # the planner's continuous optimum is at most the grid optimum, and close to it
    assert res.total_distance_m <= brute + 1e-6
    assert res.total_distance_m >= brute - 0.02
    assert res.lower_bound_m <= brute + 1e-6


def test_heuristic_bound_is_below_the_optimum(monkeypatch: pytest.MonkeyPatch) -> None:
    exact = plan_exact(W0, None, objective="distance")  # distance bounds and optimum
    monkeypatch.setattr(exact_planner, "EXACT_MAX_SEQUENCES", 0)
    heur = plan_exact(W0, None, time_limit_s=2.0, objective="distance")
    assert heur.method == "heuristic" and not heur.optimal
    _check_common(heur, W0, MissionIntent.inspect_all(W0))
    assert heur.lower_bound_m <= exact.lower_bound_m + 1e-9
    assert heur.total_distance_m >= exact.total_distance_m - 1e-6


# ------------------------------------------------------------------------------ infeasible


def test_incapable_rov_with_assignment_is_infeasible() -> None:
    s4 = builtin_scenario("paper-s4")
    intent = MissionIntent(cages=s4.cage_ids, assignments=(
        Assignment(rov="ROV1", cages=("cage_1",)),))
    with pytest.raises(InfeasibleMission) as err:
        plan_exact(s4, intent)
    assert "ROV1" in err.value.reason and "cage_1" in err.value.reason
    assert "4-DOF" in err.value.reason


def test_no_rov_can_inspect_is_infeasible() -> None:
    data = W0.model_dump()
    data["rules"]["inspection_cost"] = 95.0  # a full charge (100 - 10) cannot pay one helix
    sc = Scenario.model_validate(data)
    with pytest.raises(InfeasibleMission) as err:
        plan_exact(sc, None)
    assert "cage_1" in err.value.reason and "battery" in err.value.reason


def test_intent_problems_are_infeasible() -> None:
    intent = MissionIntent(cages=W0.cage_ids, idle_rovs=("ROV1", "ROV2"))
    with pytest.raises(InfeasibleMission, match="no ROV is allowed"):
        plan_exact(W0, intent)


def test_bad_time_limit() -> None:
    with pytest.raises(ValueError, match="time_limit_s"):
        plan_exact(W0, None, time_limit_s=0.0)


# ------------------------------------------------------------------------------ variants


def test_move_cost_per_metre_is_respected() -> None:
    data = W0.model_dump()
    data["rules"]["move_cost_per_m"] = 0.4
    sc = Scenario.model_validate(data)
    intent = MissionIntent.inspect_all(sc)
    res = plan_exact(sc, intent, time_limit_s=5.0)
    _check_common(res, sc, intent)
    for rov in sc.rov_ids:
        ro = rollout(sc, rov, res.plan[rov], intent.start_battery(sc, rov))
        assert ro.min_battery >= sc.rules.min_battery - 1e-9
        assert res.final_battery[rov] == pytest.approx(ro.final_battery)


def test_idle_rov_only_docks() -> None:
    intent = MissionIntent(cages=W0.cage_ids, idle_rovs=("ROV1",))
    res = plan_exact(W0, intent, objective="distance")  # no soft-rule warning: distance
    _check_common(res, W0, intent)
    assert res.plan.inspected["ROV1"] == ()
    assert len(res.plan["ROV1"].actions) == 1
    assert sorted(res.plan.inspected["ROV2"]) == sorted(W0.cage_ids)


def test_idle_rov_only_docks_under_the_default_makespan() -> None:
    """The default objective keeps the idle ROV idle; the busy ROV, which finishes last, takes
    the station nearest its last cage, so the soft rule on the total final-docking distance
    (RULES section 4) warns, and nothing else does."""
    intent = MissionIntent(cages=W0.cage_ids, idle_rovs=("ROV1",))
    res = plan_exact(W0, intent)
    assert res.objective == "makespan" and res.optimal
    rep = validate_plan(res.plan, W0, intent)
    assert rep.valid and [f.rule for f in rep.findings] == ["docking_distance"]
    assert res.plan.inspected["ROV1"] == () and len(res.plan["ROV1"].actions) == 1
    assert sorted(res.plan.inspected["ROV2"]) == sorted(W0.cage_ids)
    by_distance = plan_exact(W0, intent, objective="distance")
    assert res.makespan_s <= by_distance.makespan_s * (1 + 1e-9)


def test_more_rovs_than_stations_share_stations() -> None:
    sc = random_instance(np.random.default_rng(3), n_rovs=5, n_cages=4, n_stations=2)
    intent = MissionIntent.inspect_all(sc)
    res = plan_exact(sc, intent, time_limit_s=5.0)
    _check_common(res, sc, intent)
    finals = [res.plan[r].final_target for r in sc.rov_ids if res.plan[r].actions]
    assert max(finals.count(s) for s in set(finals)) <= 3  # ceil(5 / 2)


class _TickingClock:
    """A fake time source for :func:`plan_exact`: every read advances it by ``step`` s, so the
    planner's "time" counts its clock checks and does not depend on the machine's speed."""

    def __init__(self, step: float):
        self.step = step
        self.now = 0.0
        self.reads = 0

    def __call__(self) -> float:
        self.reads += 1
        self.now += self.step
        return self.now


def test_large_instance_valid_within_time_limit() -> None:
    """The heuristic honours the time limit on the clock it is given (speed targets are in
    ``benchmarks/bench_planner.py``), and a plan cut short by it is still valid."""
    sc = random_instance(np.random.default_rng(2026), n_rovs=10, n_cages=50, n_stations=4)
    intent = MissionIntent.inspect_all(sc)
    limit, step = 3.0, 0.01
    clock = _TickingClock(step)
    res = plan_exact(sc, intent, time_limit_s=limit, clock=clock)
    # the limit holds up to the few checks after the deadline (polish, bound, result)
    assert res.wall_time_s == pytest.approx(clock.now - step)
    assert res.wall_time_s <= limit + 20 * step
    assert res.method == "heuristic" and not res.optimal
    _check_common(res, sc, intent)
    assert math.isfinite(res.lower_bound_m) and 0.0 < res.lower_bound_m < res.total_distance_m
    assert sorted(c for r in sc.rov_ids for c in res.plan.inspected[r]) == sorted(sc.cage_ids)
    # a budget used up at the first checks stops the local search at once: fewer moves, and
    # still a valid plan with a valid bound
    rushed = plan_exact(sc, intent, time_limit_s=limit, clock=_TickingClock(1.0))
    assert rushed.method == "heuristic"
    assert rushed.nodes_explored < res.nodes_explored
    _check_common(rushed, sc, intent)
    assert 0.0 < rushed.lower_bound_m <= res.lower_bound_m + 1e-9


# ------------------------------------------------------------------------------ geometry


@settings(max_examples=40, deadline=None)
@given(
    pts=st.lists(st.tuples(st.floats(-30, 30), st.floats(-30, 30), st.integers(0, 1)),
                 min_size=1, max_size=4),
    angles=st.lists(st.floats(-math.pi, math.pi), min_size=4, max_size=4),
)
def test_refined_route_bounds(pts: list[tuple[float, float, int]],
                              angles: list[float]) -> None:
    """The Frank-Wolfe bound is below the length at any angles, and the refined length is no
    worse than the angles the refinement starts from or random angles when proven optimal."""
    nodes = [FixedPoint(0.0, -40.0, -1.0)]
    for x, y, d in pts:
        nodes.append(CageVisit(x * 3, y * 3, 3.0, 0.0 if d == 0 else -5.0,
                               -5.0 if d == 0 else 0.0))
    nodes.append(FixedPoint(40.0, 40.0, 0.0))
    ref = refine_route(nodes)
    th = [math.nan] + angles[: len(pts)] + [math.nan]
    th = [0.0 if math.isnan(t) else t for t in th]
    other = route_length(nodes, th)
    assert ref.lower_bound_m <= other + 1e-9
    assert ref.lower_bound_m <= ref.length_m + 1e-12
    if ref.length_m - ref.lower_bound_m <= 1e-9 * ref.length_m:
        assert ref.length_m <= other + 1e-6


def test_heuristic_with_move_cost_keeps_battery() -> None:
    sc = random_instance(np.random.default_rng(11), n_rovs=5, n_cages=20, n_stations=2)
    data = sc.model_dump()
    data["rules"]["move_cost_per_m"] = 0.3
    sc = Scenario.model_validate(data)
    intent = MissionIntent.inspect_all(sc)
    res = plan_exact(sc, intent, time_limit_s=1.5)
    assert res.method == "heuristic"
    _check_common(res, sc, intent)


def test_heuristic_close_to_exact_on_mid_size() -> None:
    """On a 3 x 6 x 2 world the heuristic (forced) finds a plan within 15 % of the proven
    optimum, and its assignment bound stays below that optimum."""
    sc = random_instance(np.random.default_rng(0), n_rovs=3, n_cages=6, n_stations=2)
    exact = plan_exact(sc, None, objective="distance")  # the distance optimum and bound
    assert exact.optimal
    old = exact_planner.EXACT_MAX_SEQUENCES
    try:
        exact_planner.EXACT_MAX_SEQUENCES = 0
        heur = plan_exact(sc, None, time_limit_s=2.0, objective="distance")
    finally:
        exact_planner.EXACT_MAX_SEQUENCES = old
    assert heur.method == "heuristic"
    assert exact.total_distance_m - 1e-6 <= heur.total_distance_m
    assert heur.total_distance_m <= 1.15 * exact.total_distance_m
    assert heur.lower_bound_m <= exact.total_distance_m + 1e-9


def test_random_instance_rejects_bad_sizes() -> None:
    with pytest.raises(ValueError, match="n_cages"):
        random_instance(np.random.default_rng(0), n_cages=0)
    with pytest.raises(ValueError, match="spacing"):
        random_instance(np.random.default_rng(0), spacing=5.0)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_heuristic_bounds_below_exact_optimum(seed: int) -> None:
    """The heuristic mode's bounds (assignment, radial, LP with cuts) never exceed the
    distance-only exact optimum, on worlds where low batteries force several dockings."""
    sc = random_instance(np.random.default_rng(seed), n_rovs=3, n_cages=5, n_stations=2,
                         battery_range=(30.0, 60.0))
    intent = MissionIntent.inspect_all(sc)
    best = plan_exact(sc, intent, minimize_dockings=False, objective="distance")
    assert best.optimal
    P = Problem(sc, intent)
    # a clock that never reaches the deadline: the LP runs until no cut is violated
    bounds = [assignment_bound(P), radial_bound(P),
              capacity_bound(P, deadline=1.0, now=lambda: 0.0)]
    for b in bounds:
        assert 0.0 <= b <= best.total_distance_m + 1e-9


@pytest.mark.parametrize("objective", OBJECTIVES_CHECKED)
def test_incapable_rov_gets_its_nearest_station_even_when_sharing_would_be_shorter(
        objective: str) -> None:
    """Distance alone would send crippled ROV1 to the slightly farther station so healthy ROV2
    can end near its last cage; rule 6 puts the crippled vehicle first."""
    from aquachat.planning.docking import forced_stations
    from aquachat.planning.validator import validate_plan
    from aquachat.world import Scenario

    sc = Scenario.model_validate({
        "id": "crippled-first",
        "cages": [{"id": "cage_1", "x": 20.0, "y": 5.0}],
        "docking_stations": [{"id": "docking_station_1", "x": 10.0, "y": 0.0},
                             {"id": "docking_station_2", "x": -11.0, "y": 0.0}],
        "rovs": [{"id": "ROV1", "position": [0.0, 0.0, -1.0], "battery": 80,
                  "faulty_thrusters": [2, 4, 5]},
                 {"id": "ROV2", "position": [25.0, 5.0, -1.0], "battery": 100}],
    })
    assert forced_stations(sc)["ROV1"][0] == "docking_station_1"
    res = plan_exact(sc, MissionIntent.inspect_all(sc), objective=objective)
    assert res.plan["ROV1"].final_target == "docking_station_1"
    assert res.plan["ROV2"].final_target == "docking_station_2"
    assert validate_plan(res.plan, sc).valid
