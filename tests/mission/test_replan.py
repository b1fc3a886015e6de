"""Event-triggered replanning: mid-mission faults, battery and blocked-path triggers, and that
every replanned plan keeps every hard rule in its current-state world."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from _worlds import three_cage_world  # tests/ is on sys.path (tests/conftest.py)
from aquachat.guidance.rrt import RRTStarParams
from aquachat.mission.executor import MissionConfig, MissionResult, run_mission
from aquachat.mission.faults import parse_fault
from aquachat.mission.replan import ExactReplanner, MissionState, ReplanError
from aquachat.planning.controllability import is_capable
from aquachat.planning.exact import plan_exact
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan
from aquachat.planning.validator import validate_plan
from aquachat.world import Scenario, builtin_scenario


def tiny_world() -> Scenario:
    """The three-cage, two-ROV world of these tests."""
    return three_cage_world(2)


def assert_replans_valid(result: MissionResult) -> None:
    assert result.replans  # every caller expects at least one replan: the loop must not be empty
    for rec in result.replans:
        world = rec.state.current_scenario()
        intent = rec.state.remaining_intent()
        report = validate_plan(rec.plan, world, intent)
        assert report.valid, report.to_text()
        inspected = sorted(c for rp in rec.plan.rovs.values() for c in rp.inspected)
        assert inspected == sorted(rec.state.remaining_cages)


# ---------------------------------------------------------------- S4-like mid-mission fault


@pytest.fixture(scope="module")
def fault_run() -> MissionResult:
    """Paper-final world, exact plan, quick helix: ROV1 loses thruster 2 at 70 s (during its
    first helix; still 4-DOF) and thruster 4 at 100 s (no longer 4-DOF)."""
    world = builtin_scenario("paper-final")
    # the least-distance plan (the paper's): the fault times are chosen for its timeline
    plan = plan_exact(world, objective="distance").plan
    assert plan["ROV1"].inspected  # ROV1 has work when the faults come
    faults = [parse_fault("ROV1:T2@70s"), parse_fault("ROV1:T4@100s")]
    return run_mission(world, plan, faults=faults, rng=np.random.default_rng(11),
                       config=MissionConfig.quick())


def test_faults_are_detected_without_the_truth(fault_run: MissionResult) -> None:
    det = fault_run.events_of("fault_detected", "ROV1")
    assert [e.data["thruster"] for e in det] == [2, 4]
    assert det[0].data["health_estimate"] == 0.0 and det[1].data["health_estimate"] == 0.0
    assert 70.0 < det[0].t < 72.0 and 100.0 < det[1].t < 102.0  # detection delay < 2 s
    assert not fault_run.events_of("fault_detected", "ROV2")  # no false alarm
    est = fault_run.rovs["ROV1"].trace.health_estimate
    t = fault_run.rovs["ROV1"].trace.sim.t
    assert np.all(est[t < 70.0] == 1.0)  # the allocator is not told at the onset...
    assert np.all(est[t > det[1].t + 0.1][:, [1, 3]] == 0.0)  # ...but after the detection


def test_first_fault_keeps_rov1_working(fault_run: MissionResult) -> None:
    first = fault_run.replans[0]
    assert first.reason == "fault" and first.trigger_rov == "ROV1"
    assert first.state.capable("ROV1")
    assert first.state.cages_in_progress.get("ROV1")  # it finishes its helix
    assert first.plan["ROV1"].inspected  # and keeps inspecting
    # allocator adapted: thruster 2 commanded 0 once detected
    tr = fault_run.rovs["ROV1"].trace
    after = tr.sim.t > fault_run.events_of("fault_detected", "ROV1")[0].t + 0.05
    assert np.all(tr.sim.thrust_cmd[after][:, 1] == 0.0)


def test_second_fault_docks_rov1_and_rov2_takes_over(fault_run: MissionResult) -> None:
    r = fault_run
    assert r.success, r.failure
    second = r.replans[1]
    assert not second.state.capable("ROV1")
    acts = second.plan["ROV1"].actions
    assert len(acts) == 1 and isinstance(acts[0], MoveTo) and acts[0].is_docking
    assert r.events_of("aborted", "ROV1")  # the helix in progress was abandoned
    assert r.rovs["ROV1"].docked and r.rovs["ROV1"].cages_inspected == ()
    # every cage inspected, ROV1's remaining ones by ROV2
    assert sorted(r.cages_inspected) == sorted(r.scenario.cage_ids)
    assert set(second.state.remaining_cages) <= set(r.rovs["ROV2"].cages_inspected)
    assert r.min_clearance_m > 0.23
    assert_replans_valid(r)


# ---------------------------------------------------------------------- other triggers


def test_battery_below_plan_triggers_a_valid_replan() -> None:
    world = tiny_world()
    plan = plan_exact(world).plan
    cfg = MissionConfig.quick(battery_capacity_wh=3.0)  # a tiny pack: physics drains fast
    r = run_mission(world, plan, rng=np.random.default_rng(5), config=cfg)
    ev = r.events_of("battery_below_plan")
    assert ev
    assert ev[0].data["battery_pct"] < ev[0].data["plan_battery_pct"] - cfg.battery_margin_pct
    rec = next(x for x in r.replans if x.reason == "battery")
    assert rec.state.batteries[ev[0].rov] == pytest.approx(ev[0].data["battery_pct"])
    assert_replans_valid(r)


def test_blocked_path_replans_then_fails_cleanly() -> None:
    world = tiny_world()
    plan = plan_exact(world).plan
    rrt = RRTStarParams(step_size=0.05, max_iterations=1, goal_bias=0.0,
                        try_straight_line=False)
    r = run_mission(world, plan, rng=np.random.default_rng(1),
                    config=MissionConfig.quick(rrt=rrt))
    assert not r.success
    assert "no path" in (r.failure or "")
    assert r.events_of("blocked_path")
    assert r.replans and all(x.reason == "blocked_path" for x in r.replans)
    assert_replans_valid(r)


def test_executor_refuses_an_invalid_replan() -> None:
    """A plugged-in planner that breaks the rules never reaches a vehicle."""
    world = builtin_scenario("paper-final")
    plan = plan_exact(world).plan
    calls: list[MissionState] = []

    def bad_planner(state: MissionState) -> Plan:
        calls.append(state)
        return Plan({rid: RovPlan(()) for rid in state.scenario.rov_ids})  # no docking

    r = run_mission(world, plan, faults=[parse_fault("ROV1:T2@20s")],
                    rng=np.random.default_rng(2), config=MissionConfig.quick(),
                    replanner=bad_planner)
    assert len(calls) == 1 and calls[0].reason == "fault"
    assert not r.success and "replanning" in (r.failure or "")
    assert r.events_of("replan_failed") and not r.replans


# ------------------------------------------------------------ ExactReplanner properties


def _state(world: Scenario, positions, batteries, failed, done, intent=None) -> MissionState:
    health = {}
    for rid, fs in failed.items():
        h = [1.0] * 6
        for t in fs:
            h[t - 1] = 0.0
        health[rid] = tuple(h)
    return MissionState(
        scenario=world, intent=intent or MissionIntent.inspect_all(world), t_s=10.0,
        reason="fault", trigger_rov="ROV1", positions=positions, batteries=batteries,
        health=health, cages_done=tuple(done),
    )


def _free_point(data: st.DataObject, world: Scenario) -> tuple[float, float, float]:
    x = -8.0 + data.draw(st.floats(0.0, 28.0))
    y = -9.0 + data.draw(st.floats(0.0, 23.0))
    z = -data.draw(st.floats(0.0, 4.0))
    assume(all(math.hypot(x - c.x, y - c.y) > c.radius + 0.4 for c in world.cages))
    return (x, y, z)


def _must_have_a_plan(state: MissionState) -> bool:
    """Whether a valid plan exists, decided without any planner.

    In ``tiny_world`` moving costs no battery (``move_cost_per_m`` = 0, the paper's), so a capable
    ROV can always dock first to recharge to 100 (rule 5: a docking that is not the last action
    recharges) and then inspect every remaining cage, three per charge (100 - 3 x 25 >= 10). An
    incapable ROV only docks (rule 6), and two stations hold two ROVs (rule 7). Hence a plan
    exists iff no cage remains or at least one ROV is capable (rule 6's rank test, applied here to
    the current-state ROVs directly rather than through ``MissionState.capable``).
    """
    world = state.current_scenario()
    assert world.rules.move_cost_per_m == 0.0 and len(world.docking_stations) >= len(world.rovs)
    return not state.remaining_cages or any(is_capable(r.K, r.health_factors) for r in world.rovs)


def _check_replan(state: MissionState, replanner: Callable[[MissionState], Plan]) -> str:
    """Replan ``state``; assert the outcome the rules demand. Returns "replanned" / "infeasible"."""
    feasible = _must_have_a_plan(state)
    try:
        plan = replanner(state)
    except ReplanError as err:
        assert "no valid plan" in str(err), str(err)  # refused for infeasibility, said so
        assert not feasible, f"a valid plan exists but the replanner refused: {err}"
        return "infeasible"
    assert feasible, "no valid plan can exist, yet the replanner returned one"
    report = validate_plan(plan, state.current_scenario(), state.remaining_intent())
    assert report.valid, report.to_text()
    assert sorted(c for rp in plan.rovs.values() for c in rp.inspected) == sorted(
        state.remaining_cages)
    for rid, rp in plan.items():  # an ROV without 4-DOF control only docks
        if not state.capable(rid):
            assert not rp.inspected and len(rp.actions) == 1
    return "replanned"


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_exact_replanner_keeps_every_hard_rule(data: st.DataObject) -> None:
    world = tiny_world()
    positions = {r: _free_point(data, world) for r in world.rov_ids}
    batteries = {r: data.draw(st.floats(10.0, 100.0)) for r in world.rov_ids}
    failed = {r: data.draw(st.sets(st.integers(1, 6), max_size=3)) for r in world.rov_ids}
    done = data.draw(st.lists(st.sampled_from(world.cage_ids), unique=True, max_size=3))
    state = _state(world, positions, batteries, failed, done)
    event(_check_replan(state, ExactReplanner(time_limit_s=2.0)))


#: Faults that leave an ROV without 4-DOF control (rule 6) / with it.
INCAPABLE = {2, 4}
CAPABLE = {2}
START = {"ROV1": (-6.0, 0.0, -1.0), "ROV2": (18.0, 0.0, -1.0)}


@pytest.mark.parametrize(
    ("batteries", "failed", "done", "outcome"),
    [
        # low batteries: both must dock to recharge before any inspection, and still can
        ({"ROV1": 12.0, "ROV2": 20.0}, {"ROV1": set(), "ROV2": set()}, [], "replanned"),
        # one capable ROV inherits every cage of the crippled one
        ({"ROV1": 100.0, "ROV2": 34.0}, {"ROV1": INCAPABLE, "ROV2": CAPABLE}, [], "replanned"),
        # nobody can inspect, but nothing is left: both just dock
        ({"ROV1": 50.0, "ROV2": 50.0}, {"ROV1": INCAPABLE, "ROV2": INCAPABLE},
         ["cage_1", "cage_2", "cage_3"], "replanned"),
        # nobody can inspect and a cage is left: no valid plan, refused with the reason
        ({"ROV1": 100.0, "ROV2": 100.0}, {"ROV1": INCAPABLE, "ROV2": INCAPABLE}, ["cage_1"],
         "infeasible"),
    ],
)
def test_exact_replanner_outcome_on_known_states(batteries, failed, done, outcome) -> None:
    state = _state(tiny_world(), START, batteries, failed, done)
    assert _must_have_a_plan(state) is (outcome == "replanned")
    assert _check_replan(state, ExactReplanner(time_limit_s=5.0)) == outcome


def test_the_replan_check_fails_on_a_broken_replanner() -> None:
    """Mutation check: the assertions above catch a replanner that always refuses, one that
    invents a plan where none exists, and one that drops a cage."""
    world = tiny_world()
    feasible = _state(world, START, {"ROV1": 100.0, "ROV2": 100.0},
                      {"ROV1": set(), "ROV2": set()}, [])
    infeasible = _state(world, START, {"ROV1": 100.0, "ROV2": 100.0},
                        {"ROV1": INCAPABLE, "ROV2": INCAPABLE}, ["cage_1"])

    def refuses(state: MissionState) -> Plan:
        raise ReplanError("no valid plan for the remaining cages: refused")

    def docks_everyone(state: MissionState) -> Plan:
        return ExactReplanner()(replace(state, cages_done=tuple(state.scenario.cage_ids)))

    with pytest.raises(AssertionError, match="refused"):
        _check_replan(feasible, refuses)
    with pytest.raises(AssertionError, match="yet the replanner returned one"):
        _check_replan(infeasible, docks_everyone)
    with pytest.raises(AssertionError):
        _check_replan(feasible, docks_everyone)  # drops every remaining cage


def test_current_scenario_reflects_the_state() -> None:
    world = tiny_world()
    state = _state(world, {"ROV1": (1.0, 5.0, 0.2), "ROV2": (15.0, 1.0, -2.0)},
                   {"ROV1": 42.0, "ROV2": 130.0}, {"ROV1": {2, 4}, "ROV2": set()}, ["cage_2"])
    cur = state.current_scenario()
    r1 = cur.rov_by_id["ROV1"]
    assert r1.position == (1.0, 5.0, 0.0)  # clipped to the surface
    assert r1.battery == 42.0 and cur.rov_by_id["ROV2"].battery == 100.0
    assert r1.failed_thrusters == (2, 4)
    assert not is_capable(r1.K, r1.health_factors)
    assert state.remaining_cages == ("cage_1", "cage_3")


def test_remaining_intent_hands_an_incapable_rovs_cages_to_others() -> None:
    world = tiny_world()
    intent = MissionIntent(cages=world.cage_ids, assignments=(
        Assignment(rov="ROV1", cages=("cage_1", "cage_3")),
        Assignment(rov="ROV2", cages=("cage_2",)),
    ))
    state = _state(world, {"ROV1": (-6.0, 0.0, -1.0), "ROV2": (18.0, 0.0, -1.0)},
                   {"ROV1": 100.0, "ROV2": 100.0}, {"ROV1": {2, 4}, "ROV2": set()},
                   ["cage_2"], intent)
    rest = state.remaining_intent()
    assert rest.cages == ("cage_1", "cage_3")
    assert [a.rov for a in rest.assignments] == ["ROV2"]
    assert rest.assignments[0].cages == ()
    assert not rest.assignments[0].exclusive  # ROV1's cages need another owner
    plan = ExactReplanner()(state)
    assert set(plan["ROV2"].inspected) == {"cage_1", "cage_3"}
    assert not plan["ROV1"].inspected


def test_mission_state_requires_every_rov() -> None:
    world = tiny_world()
    with pytest.raises(ValueError, match="positions"):
        MissionState(scenario=world, intent=MissionIntent.inspect_all(world), t_s=0.0,
                     reason="fault", trigger_rov=None, positions={"ROV1": (0.0, 0.0, 0.0)},
                     batteries={"ROV1": 1.0, "ROV2": 1.0},
                     health={"ROV1": (1.0,) * 6, "ROV2": (1.0,) * 6})


def test_inspect_net_helper_types() -> None:
    # the replanned plans use the plan model's action classes
    assert InspectNet("cage_1", "top-to-bottom").distance == 3.0


def test_exact_replanner_plans_by_its_objective_and_the_runs_timing(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The replanner passes its objective and timing model to the planner: its plan is the
    planner's plan for that objective and timing, and a run's default replanner carries the
    run's own timing model (not the planner's defaults)."""
    import aquachat.mission.executor as executor
    from aquachat.mission.config import MissionConfig
    from aquachat.planning.exact import plan_exact
    from aquachat.planning.exact.objective import TimingModel

    world = tiny_world()
    state = _state(world, {"ROV1": (1.0, 5.0, -1.0), "ROV2": (15.0, 1.0, -2.0)},
                   {"ROV1": 100.0, "ROV2": 100.0}, {"ROV1": set(), "ROV2": set()}, [])
    slow = TimingModel(cruise_speed=0.1, recharge_time_s=5000.0)
    for objective, timing in (("distance", None), ("makespan", None), ("makespan", slow)):
        got = ExactReplanner(time_limit_s=5.0, objective=objective, timing=timing)(state)
        want = plan_exact(state.current_scenario(), state.remaining_intent(), time_limit_s=5.0,
                          objective=objective, timing=timing).plan
        assert got == want, (objective, timing)

    seen: list[object] = []

    class Spy(executor._Executor):
        def __init__(self, *args: object) -> None:
            seen.append(args[6])  # the replanner run_mission chose
            raise RuntimeError("stop")

    monkeypatch.setattr(executor, "_Executor", Spy)
    cfg = MissionConfig(cruise_speed=0.3, recharge_time_s=120.0)
    plan = plan_exact(world, time_limit_s=5.0).plan
    with pytest.raises(RuntimeError, match="stop"):
        executor.run_mission(world, plan, rng=np.random.default_rng(0), config=cfg)
    rp = seen[0]
    assert isinstance(rp, ExactReplanner)
    assert rp.timing == TimingModel.from_settings(cfg)
    assert rp.timing is not None
    assert rp.timing.cruise_speed == 0.3 and rp.timing.recharge_time_s == 120.0


class _Built(Exception):
    """Raised by the recording replanner class to stop run_mission once it is built."""


def test_the_default_replanner_keeps_the_configured_objective(monkeypatch) -> None:  # noqa: ANN001
    """run_mission builds its ExactReplanner with the config's objective and tolerance (the
    CLI sets them to the objective the mission was planned with)."""
    import aquachat.mission.executor as executor

    seen: list[dict] = []

    def record(*args: object, **kwargs: object) -> None:
        seen.append(kwargs)
        raise _Built

    monkeypatch.setattr(executor, "ExactReplanner", record)
    sc = three_cage_world()
    plan = plan_exact(sc, objective="distance").plan
    for objective, tol in (("distance", None), ("makespan", 0.0), ("makespan", 12.5)):
        cfg = MissionConfig(replan_objective=objective, replan_makespan_tolerance_s=tol)
        with pytest.raises(_Built):
            run_mission(sc, plan, rng=np.random.default_rng(0), config=cfg)
        assert seen[-1]["objective"] == objective
        assert seen[-1]["makespan_tolerance_s"] == tol


def test_replan_objective_settings_are_checked() -> None:
    """Accepted at the limits (0 s, the three objectives), refused beyond with the field."""
    assert MissionConfig(replan_makespan_tolerance_s=0.0).replan_makespan_tolerance_s == 0.0
    assert MissionConfig().replan_objective == "makespan"
    for name in ("distance", "energy"):
        assert MissionConfig(replan_objective=name).replan_objective == name
    with pytest.raises(ValueError, match="replan_makespan_tolerance_s"):
        MissionConfig(replan_makespan_tolerance_s=-1e-9)
    with pytest.raises(ValueError, match="replan_makespan_tolerance_s"):
        MissionConfig(replan_makespan_tolerance_s=math.inf)
    with pytest.raises(ValueError, match="makespan objective only"):
        MissionConfig(replan_objective="distance", replan_makespan_tolerance_s=1.0)
    with pytest.raises(ValueError, match="replan_objective"):
        MissionConfig(replan_objective="speed")  # type: ignore[arg-type]
    back = MissionConfig.from_dict(MissionConfig(replan_objective="distance").to_dict())
    assert back.replan_objective == "distance"


def test_exact_replanner_passes_its_tolerance(monkeypatch) -> None:  # noqa: ANN001
    """The replanner hands its objective and (makespan only) tolerance to plan_exact."""
    import aquachat.mission.replan as replan

    calls: list[dict] = []

    def fake(scenario, intent, **kw):  # noqa: ANN001, ANN003, ANN202
        calls.append(kw)
        raise replan.InfeasibleMission("stop here")

    monkeypatch.setattr(replan, "plan_exact", fake)
    sc = three_cage_world()
    state = MissionState.__new__(MissionState)
    monkeypatch.setattr(MissionState, "current_scenario", lambda self: sc)
    monkeypatch.setattr(MissionState, "remaining_intent",
                        lambda self: MissionIntent.inspect_all(sc))
    object.__setattr__(state, "t_s", 0.0)
    for objective, tol, passed in (("makespan", 7.0, 7.0), ("distance", None, None)):
        with pytest.raises(ReplanError):
            ExactReplanner(1.0, objective, None, tol)(state)
        assert calls[-1]["objective"] == objective
        assert calls[-1]["makespan_tolerance_s"] == passed
