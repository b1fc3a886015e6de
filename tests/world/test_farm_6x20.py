"""The built-in ``farm-6x20`` world (issue 14): six ROVs, twenty cages, three stations; it
plans VALID and (quick helices) its mission succeeds with the ROVs kept apart."""

from __future__ import annotations

import numpy as np
import pytest

from aquachat.mission.config import MissionConfig
from aquachat.mission.executor import run_mission
from aquachat.planning.exact import plan_exact
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import InspectNet
from aquachat.planning.validator import validate_plan
from aquachat.world.registry import KNOWN_SCENARIO_IDS, builtin_scenario


def test_farm_6x20_loads_with_its_sizes() -> None:
    assert "farm-6x20" in KNOWN_SCENARIO_IDS
    world = builtin_scenario("farm-6x20")
    assert (len(world.rovs), len(world.cages), len(world.docking_stations)) == (6, 20, 3)


def test_farm_6x20_plans_valid() -> None:
    world = builtin_scenario("farm-6x20")
    intent = MissionIntent.inspect_all(world)
    planned = plan_exact(world, intent, time_limit_s=10.0)
    assert validate_plan(planned.plan, world, intent).valid
    inspected = [a.target for p in planned.plan.rovs.values() for a in p.actions
                 if isinstance(a, InspectNet)]
    assert sorted(inspected) == sorted(c.id for c in world.cages)


@pytest.mark.slow
def test_farm_6x20_quick_mission_succeeds_apart() -> None:
    world = builtin_scenario("farm-6x20")
    intent = MissionIntent.inspect_all(world)
    plan = plan_exact(world, intent, time_limit_s=10.0).plan
    result = run_mission(world, plan, intent=intent, rng=np.random.default_rng(0),
                         config=MissionConfig.quick())
    assert result.success, result.failure
    assert result.separation is not None and result.separation.min_distance_m >= 2.0
    assert sorted(result.cages_inspected) == sorted(c.id for c in world.cages)
