"""Planning and flying with holding authority in realistic conditions (issue 11): an ROV that
cannot hold the helix in the declared current gets no inspections (api.holding_intent), the
validator refuses a plan that gives it one, and a vehicle that cannot hold the water on its
side flies its transits nose into the water (the executor)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from test_executor import visit_plan  # tests/mission is on sys.path
from worlds import tiny_world

from aquachat import api
from aquachat.guidance.timing import TrapezoidalPolylineTrajectory
from aquachat.guidance.trajectory import WaterHeadingTrajectory, water_heading
from aquachat.mission.config import MissionConfig
from aquachat.mission.executor import REALISTIC_PATH_MARGIN_M, run_mission
from aquachat.planning.intent import MissionIntent
from aquachat.planning.validator import validate_plan
from aquachat.vehicle.authority import helix_holding, holding_authority
from aquachat.vehicle.conditions import REALISTIC_WATER, RealisticConditions
from aquachat.vehicle.params import NET_BUOYANCY_SCALE, BlueROV2Params
from aquachat.vehicle.thruster_config import BLUEROV2_K, health_from_faults, thrust_bounds
from aquachat.world.models import Scenario

REALISTIC = MissionConfig(conditions="realistic")
DIRECTION = np.array(REALISTIC_WATER.velocity) / REALISTIC_WATER.speed


def _with_speed(speed: float) -> MissionConfig:
    water = replace(REALISTIC_WATER, velocity=tuple(float(v) for v in speed * DIRECTION))
    return replace(REALISTIC, realistic=RealisticConditions(water=water))


def test_ideal_conditions_change_no_intent():
    world = api.load_scenario("paper-final")
    intent = MissionIntent.inspect_all(world)
    assert api.holding_intent(world, MissionConfig(), intent) == (intent, ())
    assert api.holding_intent(world, MissionConfig(), None) == (None, ())


def test_rov2_of_paper_final_gets_no_inspections_in_the_realistic_current():
    world = api.load_scenario("paper-final")
    held, reasons = api.holding_intent(world, REALISTIC, MissionIntent.inspect_all(world))
    assert held is not None and held.forbidden == {"ROV2": world.cage_ids}
    assert held.cages == world.cage_ids  # every cage is still inspected, by ROV1
    (why,) = reasons
    for part in ("ROV2", "T2, T5", "helix", "0.30 m/s", "8.5 N", "20.5 N", "25 deg",
                 "no inspections"):
        assert part in why, why
    entry = api.holding_check(world, REALISTIC)
    assert entry["ROV1"]["helix_holds"] and not entry["ROV2"]["helix_holds"]


def test_the_planner_reassigns_and_the_validator_refuses_the_old_split():
    world = api.load_scenario("paper-final")
    held, _ = api.holding_intent(world, REALISTIC, None)
    planned = api.plan("Inspect all fish nets", world, intent=held, time_limit_s=5.0)
    assert planned.valid and planned.plan is not None
    inspected = {a.target for a in planned.plan.rovs["ROV1"].actions if a.kind == "inspect_net"}
    assert inspected == set(world.cage_ids)
    assert all(a.kind == "move_to" for a in planned.plan.rovs["ROV2"].actions)
    old = api.plan("Inspect all fish nets", world, time_limit_s=5.0)  # ROV2 inspects
    assert old.plan is not None and validate_plan(old.plan, world).valid
    with pytest.raises(api.PlanRejected) as err:
        api.simulate(old.plan, world, config=REALISTIC)
    assert any("ROV2 must not inspect" in f.message for f in err.value.report.findings)


def test_an_assignment_to_the_rov_that_cannot_hold_is_refused_with_the_numbers():
    world = api.load_scenario("paper-final")
    intent = api.interpret_instruction(world.instruction, world)  # ROV2 inspects cage 2, 3
    with pytest.raises(api.MissionInfeasible) as err:
        api.holding_intent(world, REALISTIC, intent)
    text = str(err.value)
    for part in ("ROV2", "8.5 N", "20.5 N", "0.30 m/s", "cage_2, cage_3"):
        assert part in text, text


def _rov2_helix_ratio(speed: float) -> float:
    params = BlueROV2Params()
    health = health_from_faults((2, 5))
    lo, hi = thrust_bounds(health)
    report = holding_authority(BLUEROV2_K, health, lo, hi,
                               restoring_moment_nm=params.z_g * params.weight, tilt_limit_rad=0.45,
                               heave_load_n=0.3 * NET_BUOYANCY_SCALE * params.weight)
    found = helix_holding(report, params, speed * DIRECTION, 0.25, math.radians(25.0), 1.3)
    return found.available_n / found.needed_n


def test_reassignment_at_the_limit_of_the_authority():
    """A current just weak enough for ROV2 to hold the helix: it keeps its inspections; just
    too strong: it is reassigned, and the reason gives the force and the current."""
    lo, hi = 0.0, 0.3
    for _ in range(9):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _rov2_helix_ratio(mid) >= 1.0 else (lo, mid)
    world = api.load_scenario("paper-final")
    intent = MissionIntent.inspect_all(world)
    enough = _with_speed(0.99 * lo)
    assert api.holding_intent(world, enough, intent) == (intent, ())
    short = _with_speed(1.02 * hi)
    held, (why,) = api.holding_intent(world, short, intent)
    assert held is not None and held.forbidden["ROV2"] == world.cage_ids
    entry = api.holding_check(world, short)["ROV2"]["helix"]
    assert entry["available_n"] < entry["needed_n"]
    assert f"{entry['available_n']:.1f} N" in why and f"{entry['needed_n']:.1f} N" in why
    assert f"{1.02 * hi:.2f} m/s" in why


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def test_water_heading_points_into_the_relative_water():
    water = (0.3, 0.0)
    base = TrapezoidalPolylineTrajectory([[0, 0, -1], [10, 0, -1], [10, 10, -1]], 0.25, 0.1)
    leg = WaterHeadingTrajectory(base, water, final_yaw=1.0, blend_s=base.profile.t_accel)
    assert leg.duration == base.duration
    for t in np.linspace(0.0, base.duration, 200):
        np.testing.assert_array_equal(leg.sample(t)[0], base.sample(t)[0])
    assert _wrap(leg.sample(0.0)[2] - math.pi) == pytest.approx(0.0)  # nose into the current
    t_cruise = base.profile.t_accel + 1.0
    _, vel, yaw, rate = leg.sample(t_cruise)
    assert _wrap(yaw - water_heading(vel, water)) == pytest.approx(0.0)
    assert abs(rate) < 1e-9
    t_second = base.duration - base.profile.t_accel - 1.0  # on the northbound segment
    _, vel, yaw, _ = leg.sample(t_second)
    assert _wrap(yaw - math.atan2(0.25, -0.3)) == pytest.approx(0.0)  # crab angle into the water
    assert _wrap(leg.sample(leg.duration)[2] - 1.0) == pytest.approx(0.0)
    rates = [abs(leg.sample(t)[3]) for t in np.linspace(0.0, base.duration, 2000)]
    assert max(rates) < 1.0  # the corner's heading step is not turned into a rate
    assert water_heading((0.3, 0.0), water) is None
    with pytest.raises(ValueError):
        WaterHeadingTrajectory(base, (math.nan, 0.0))


def _faulty_tiny_world() -> Scenario:
    doc = tiny_world().model_dump(mode="json")
    doc["rovs"][1]["faulty_thrusters"] = [2, 5]
    return Scenario.model_validate(doc)


@pytest.fixture(scope="module")
def crab_run():
    world = _faulty_tiny_world()
    plan = visit_plan(world, {"ROV1": (["cage_1"], "docking_station_1"),
                              "ROV2": ([], "docking_station_2")})
    intent = MissionIntent(cages=("cage_1",), forbidden={"ROV2": ("cage_1", "cage_2")})
    cfg = replace(REALISTIC, helix_pitch=2.5)
    return world, run_mission(world, plan, intent=intent, rng=np.random.default_rng(3),
                              config=cfg)


def test_the_vehicle_that_cannot_hold_sideways_crabs_and_docks(crab_run):
    world, result = crab_run
    crabbed = [e for e in result.events if e.kind == "water_heading"]
    assert {e.rov for e in crabbed} == {"ROV2"}  # the healthy ROV1 faces along its path
    assert result.rovs["ROV2"].docked
    sim = result.rovs["ROV2"].trace.sim
    water = np.array(REALISTIC_WATER.velocity[:2])
    into = math.atan2(-water[1], -water[0])
    end_yaw = float(sim.yaw[-1])
    assert abs(_wrap(end_yaw - into)) < 0.3


def test_realistic_paths_keep_the_inspection_standoff_where_they_can(crab_run):
    from aquachat.guidance.geometry import obstacles_from_scenario, point_clearance

    world, result = crab_run
    obstacles = obstacles_from_scenario(world)
    for p in result.paths:
        w = p.shortened
        ends = point_clearance(w[[0, -1]], obstacles)
        margin = min(REALISTIC_PATH_MARGIN_M, float(ends.min()) - 0.01)
        assert np.all(point_clearance(w[1:-1], obstacles) >= margin - 1e-6), p.target



def test_the_rov_that_cannot_hold_sideways_docks_where_the_current_lets_it():
    """paper-final: the makespan plan sends ROV2 18 m upstream to docking_station_1, which it
    holds only at 0.08 m/s over the ground; docking_station_2 (15 m across the current) it
    makes at 0.25 m/s, so the final stations are swapped and the plan stays valid."""
    world = api.load_scenario("paper-final")
    held, _ = api.holding_intent(world, REALISTIC, None)
    planned = api.plan("Inspect all fish nets", world, intent=held, time_limit_s=5.0)
    assert planned.plan is not None
    assert planned.plan.rovs["ROV2"].actions[-1].target == "docking_station_1"
    plan, (why,) = api.holding_stations(world, REALISTIC, planned.plan, held)
    assert plan.rovs["ROV2"].actions[-1].target == "docking_station_2"
    assert plan.rovs["ROV1"].actions[-1].target == "docking_station_1"
    assert plan.rovs["ROV1"].actions[:-1] == planned.plan.rovs["ROV1"].actions[:-1]
    assert validate_plan(plan, world, held).valid
    for part in ("ROV2", "0.30 m/s", "0.38 m/s", "docking_station_2", "0.25 m/s", "0.08 m/s"):
        assert part in why, why
    assert api.holding_stations(world, MissionConfig(), planned.plan, held) == (
        planned.plan, ())


def test_healthy_fleets_keep_their_stations():
    world = tiny_world()
    plan = visit_plan(world, {"ROV1": (["cage_1"], "docking_station_1"),
                              "ROV2": (["cage_2"], "docking_station_2")})
    assert api.holding_stations(world, REALISTIC, plan, None) == (plan, ())
