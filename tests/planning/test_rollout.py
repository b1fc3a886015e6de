"""Plan-level rollout: positions, leg distances, helix ends, battery and recharging."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.planning.plan import InspectNet, MoveTo, RovPlan
from aquachat.planning.rollout import rollout
from aquachat.world.models import Scenario
from aquachat.world.registry import builtin_scenario

W0 = builtin_scenario("paper-w0")
W4 = builtin_scenario("paper-w4")


def _with_rules(sc: Scenario, **rules: float) -> Scenario:
    data = sc.model_dump()
    data["rules"].update(rules)
    return Scenario.model_validate(data)


def test_paper_rov1_plan_distances_and_battery():
    plan = RovPlan((
        MoveTo("cage_1", 3.0, 0.0, 0.0),
        InspectNet("cage_1", "top-to-bottom"),
        MoveTo("docking_station_1", 10.0, 0.0, 0.0),
    ))
    ro = rollout(W0, "ROV1", plan, 40.0)
    # start (2, 4, -1) -> (3, 0, 0); helix ends at (3, 0, -5); -> (10, 0, 0)
    assert ro.steps[0].leg_m == pytest.approx(math.sqrt(1 + 16 + 1))
    assert ro.steps[1].position == (3.0, 0.0, -5.0)
    assert ro.steps[1].leg_m == 0.0  # move_to z is the helix start; helix length excluded
    assert ro.steps[1].helix_start_z == 0.0
    assert ro.steps[2].leg_m == pytest.approx(math.sqrt(49 + 25))
    assert ro.total_distance_m == pytest.approx(math.sqrt(18) + math.sqrt(74))
    assert [s.battery for s in ro.steps] == [40.0, 15.0, 15.0]
    assert ro.final_battery == 15.0 and not ro.steps[2].recharged  # last action: no recharge
    assert ro.final_position == (10.0, 0.0, 0.0)


def test_helix_ends_at_the_other_end_of_the_net_and_repositioning_counts():
    plan = RovPlan((
        MoveTo("cage_4", -17.0, 20.0, 0.0),
        InspectNet("cage_4", "bottom-to-top"),  # deep cage in W4: starts at -10
        MoveTo("cage_5", -17.0, -20.0, 0.0),
        InspectNet("cage_5", "top-to-bottom"),
    ))
    ro = rollout(W4, "ROV1", plan, 100.0)
    assert ro.steps[1].helix_start_z == -10.0
    assert ro.steps[1].leg_m == pytest.approx(10.0)  # descend 10 m to the helix start
    assert ro.steps[1].position == (-17.0, 20.0, 0.0)  # bottom-to-top ends at the net top
    assert ro.steps[2].leg_m == pytest.approx(40.0)
    assert ro.steps[3].position == (-17.0, -20.0, -10.0)  # top-to-bottom ends at the bottom
    assert ro.steps[3].leg_m == 0.0


def test_intermediate_docking_recharges_final_does_not():
    plan = RovPlan((
        MoveTo("cage_1", 3.0, 0.0, 0.0),
        InspectNet("cage_1", "top-to-bottom"),
        MoveTo("docking_station_1", 10.0, 0.0, 0.0),
        MoveTo("cage_3", 20.0, -17.0, 0.0),
        InspectNet("cage_3", "top-to-bottom"),
        MoveTo("docking_station_1", 10.0, 0.0, 0.0),
    ))
    ro = rollout(W0, "ROV1", plan, 40.0)
    assert ro.steps[2].recharged and ro.steps[2].battery_on_arrival == 15.0
    assert ro.steps[2].battery == 100.0
    assert ro.battery_before(3) == 100.0
    assert ro.final_battery == 75.0 and ro.n_recharges == 1
    assert ro.min_battery == 15.0


def test_move_cost_per_metre_and_recharge_level():
    sc = _with_rules(W0, move_cost_per_m=0.5, recharge_level=80.0)
    plan = RovPlan((
        MoveTo("docking_station_1", 10.0, 0.0, 0.0),
        MoveTo("docking_station_2", 25.0, 25.0, 0.0),
    ))
    ro = rollout(sc, "ROV1", plan, 40.0)
    d0 = math.sqrt(64 + 16 + 1)
    assert ro.steps[0].battery_on_arrival == pytest.approx(40.0 - 0.5 * d0)
    assert ro.steps[0].battery == 80.0
    d1 = math.sqrt(15**2 + 25**2)
    assert ro.final_battery == pytest.approx(80.0 - 0.5 * d1)
    # recharging never drains: above recharge_level the level is kept
    high = rollout(sc, "ROV1", plan, 95.0)
    assert high.steps[0].battery == pytest.approx(95.0 - 0.5 * d0)


def test_empty_plan_and_default_start_battery():
    ro = rollout(W0, "ROV2", RovPlan(), None)
    assert ro.final_battery == 100.0 and ro.total_distance_m == 0.0
    assert ro.final_position == (25.0, 10.0, -2.0)
    assert ro.positions.shape == (1, 3)


def test_unknown_cage_or_direction_costs_but_does_not_move():
    plan = [MoveTo("cage_1", 3.0, 0.0, 0.0), InspectNet("cage_9", "top-to-bottom"),
            InspectNet("cage_1", "sideways")]
    ro = rollout(W0, "ROV2", plan, 100.0)
    assert ro.steps[1].position == (3.0, 0.0, 0.0) and ro.steps[2].position == (3.0, 0.0, 0.0)
    assert ro.final_battery == 50.0


def test_bad_arguments():
    with pytest.raises(KeyError, match="ROV7"):
        rollout(W0, "ROV7", RovPlan(), 50.0)
    with pytest.raises(ValueError, match="start_battery"):
        rollout(W0, "ROV1", RovPlan(), float("nan"))
    with pytest.raises(TypeError, match="action 0"):
        rollout(W0, "ROV1", ["move_to('cage_1')"], 50.0)  # type: ignore[list-item]


coord = st.floats(-50, 50, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(coord, coord, st.floats(-10, 0)), max_size=8),
       st.floats(0.0, 2.0))
def test_moves_only_distance_is_polyline_length_and_battery_linear(points, cost):
    sc = _with_rules(W0, move_cost_per_m=cost)
    plan = [MoveTo("cage_1", x, y, z) for x, y, z in points]
    ro = rollout(sc, "ROV1", plan, 100.0)
    pos = ro.positions
    poly = float(np.linalg.norm(np.diff(pos, axis=0), axis=1).sum())
    assert ro.total_distance_m == pytest.approx(poly, abs=1e-9)
    assert ro.total_distance_m + 1e-9 >= float(np.linalg.norm(pos[-1] - pos[0]))
    assert ro.final_battery == pytest.approx(100.0 - cost * poly, abs=1e-9)
