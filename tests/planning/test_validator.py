"""The validator: every hard rule accepted and rejected at its limit, soft rules, reports."""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping, Sequence

import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

import aquachat.planning.validator as validator_module
from aquachat.bench.cases import paper_example_plan_text
from aquachat.planning.grammar import format_thruster_status
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan
from aquachat.planning.rollout import rollout
from aquachat.planning.validator import (
    HARD_RULES,
    SOFT_RULES,
    Finding,
    ValidationReport,
    registered_checks,
    validate_plan,
)
from aquachat.world.models import Scenario
from aquachat.world.registry import builtin_scenario

W0 = builtin_scenario("paper-w0")
W4 = builtin_scenario("paper-w4")
T2B, B2T = "top-to-bottom", "bottom-to-top"

PAPER_DOC = json.loads(paper_example_plan_text())


# --------------------------------------------------------------------------------------------
# a small plan builder: stops are cage ids (visit + inspect) or station ids (dock)


def rov_plan(sc: Scenario, rov: str, stops: Sequence[str], start: float | None = None,
             first: str = T2B) -> RovPlan:
    acts: list[MoveTo | InspectNet] = []
    d = first
    for s in stops:
        if s in sc.station_by_id:
            st_ = sc.station_by_id[s]
            acts.append(MoveTo(s, st_.x, st_.y, 0.0))
            d = first
        else:
            c = sc.cage_by_id[s]
            z = c.net_top if d == T2B else c.net_bottom
            acts.append(MoveTo(s, c.x + sc.rules.standoff, c.y, z))
            acts.append(InspectNet(s, d, "standard", sc.rules.standoff))
            d = B2T if d == T2B else T2B
    r = sc.rov_by_id[rov]
    level = rollout(sc, rov, acts, r.battery if start is None else start).final_battery
    return RovPlan(tuple(acts), f"{level:g}%", format_thruster_status(r.failed_thrusters))


def make_plan(sc: Scenario, routes: Mapping[str, Sequence[str]],
              intent: MissionIntent | None = None) -> Plan:
    it = intent or MissionIntent.inspect_all(sc)
    return Plan({r: rov_plan(sc, r, stops, it.start_battery(sc, r)) for r, stops in routes.items()})


def replace_action(plan: Plan, rov: str, index: int, action: object) -> Plan:
    rp = plan[rov]
    acts = list(rp.actions)
    acts[index] = action  # type: ignore[call-overload]
    return Plan({**plan.rovs, rov: RovPlan(tuple(acts), rp.battery_status, rp.thruster_status)})


def errors(rep: ValidationReport, rule: str | None = None) -> list[Finding]:
    return [f for f in rep.errors if rule is None or f.rule == rule]


def with_rov(sc: Scenario, rov: str, **changes: object) -> Scenario:
    return sc.with_rov(rov, **changes)


def with_data(sc: Scenario, **top: object) -> Scenario:
    data = sc.model_dump()
    data.update(top)
    return Scenario.model_validate(data)


# --------------------------------------------------------------------------------------------
# the paper's example and the CASES worlds


def test_paper_example_rejected_for_rov2_battery():
    rep = validate_plan(PAPER_DOC, W0)
    assert not rep.valid
    assert rep.per_rov["ROV1"].valid and rep.per_rov["ROV1"].final_battery == 15.0
    assert not rep.per_rov["ROV2"].valid
    assert rep.broken_rules == ("battery",)
    (f,) = rep.errors
    assert f.rov == "ROV2" and f.action_index == 7 and f.measured == 0.0 and f.limit == 10.0
    text = rep.to_text().splitlines()
    assert text[:3] == ["Evaluating ROV1...", "ROV1 plan is VALID.", "Final Battery: 15.00%"]
    assert text[3] == "Evaluating ROV2..."
    assert ("Error: Battery constraint violated! Battery is now 0.00%, too low before reaching "
            "docking station.") in text
    assert "ROV2 plan is NOT valid!" in text
    # the JSON text and the parsed Plan give the same verdict
    assert validate_plan(json.dumps(PAPER_DOC), W0).to_dict() == rep.to_dict()


CLEAN_CASES = {
    "paper-w0": {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4",
                          "docking_station_1"],
                 "ROV2": ["cage_3", "cage_2", "docking_station_2"]},
    "paper-s1": {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4",
                          "docking_station_1"],
                 "ROV2": ["cage_3", "docking_station_2", "cage_2", "docking_station_2"]},
    "paper-s2": {"ROV1": ["cage_1", "cage_5", "cage_4", "docking_station_1"],
                 "ROV2": ["cage_3", "cage_2", "docking_station_2"]},
    "paper-s3": {"ROV1": ["cage_1", "cage_5", "cage_4", "docking_station_1"],
                 "ROV2": ["cage_3", "cage_2", "docking_station_2"]},
    "paper-s4": {"ROV1": ["docking_station_1"],
                 "ROV2": ["cage_4", "cage_5", "cage_1", "docking_station_1", "cage_3", "cage_2",
                          "docking_station_2"]},
    "paper-final": {"ROV1": ["cage_5", "cage_4", "cage_1", "docking_station_1"],
                    "ROV2": ["cage_2", "cage_3", "docking_station_2"]},
}


@pytest.mark.parametrize("sid", sorted(CLEAN_CASES))
def test_hand_built_case_plans_are_valid_without_warnings(sid):
    sc = builtin_scenario(sid)
    rep = validate_plan(make_plan(sc, CLEAN_CASES[sid]), sc)
    assert rep.valid, rep.to_text(details=True)
    assert rep.findings == (), rep.to_text(details=True)
    assert set(rep.checks_run) == set(HARD_RULES + SOFT_RULES) - {"optimality"}
    assert rep.checks_skipped == ("optimality",)


def test_case2_assignment_ordered_exclusive():
    intent = MissionIntent(cages=W0.cage_ids, assignments=(
        Assignment(rov="ROV1", cages=("cage_1", "cage_3"), ordered=True),
        Assignment(rov="ROV2", cages=("cage_2", "cage_4", "cage_5"), ordered=True)))
    good = make_plan(W0, {"ROV1": ["cage_1", "docking_station_1", "cage_3", "docking_station_1"],
                          "ROV2": ["cage_2", "cage_4", "cage_5", "docking_station_2"]}, intent)
    assert validate_plan(good, W0, intent).valid
    swapped = make_plan(W0, {"ROV1": ["cage_3", "docking_station_1", "cage_1",
                                      "docking_station_1"],
                             "ROV2": ["cage_2", "cage_4", "cage_5", "docking_station_2"]}, intent)
    rep = validate_plan(swapped, W0, intent)
    (f,) = errors(rep)
    assert f.rule == "task" and f.rov == "ROV1" and "order cage_3, cage_1" in f.message
    assert f.limit == "cage_1, cage_3"
    # exclusive: ROV2 may not take cage_1; ROV1 then misses its assigned cage
    stolen = make_plan(W0, {"ROV1": ["cage_3", "docking_station_1"],
                            "ROV2": ["cage_1", "cage_2", "cage_4", "docking_station_2", "cage_5",
                                     "docking_station_2"]}, intent)
    rep = validate_plan(stolen, W0, intent)
    msgs = [f.message for f in errors(rep, "task")]
    assert any("cage_1 is assigned to ROV1, not to ROV2" in m for m in msgs)
    assert any("ROV1 does not inspect its assigned cage cage_1" in m for m in msgs)


def test_case5_rov1_exactly_cages_1_to_3():
    intent = MissionIntent(cages=W0.cage_ids, assignments=(
        Assignment(rov="ROV1", cages=("cage_1", "cage_2", "cage_3")),
        Assignment(rov="ROV2", cages=("cage_4", "cage_5"))))
    ok = make_plan(W0, {"ROV1": ["cage_1", "docking_station_1", "cage_2", "cage_3",
                                 "docking_station_1"],
                        "ROV2": ["cage_4", "cage_5", "docking_station_2"]}, intent)
    assert validate_plan(ok, W0, intent).valid
    extra = make_plan(W0, {"ROV1": ["cage_1", "docking_station_1", "cage_2", "cage_3", "cage_4",
                                    "docking_station_1"],
                           "ROV2": ["cage_5", "docking_station_2"]}, intent)
    rep = validate_plan(extra, W0, intent)
    assert {f.rule for f in rep.errors} == {"task"}
    assert any("outside its assignment" in f.message or "assigned to ROV2" in f.message
               for f in rep.errors)


def test_case3_battery_cap():
    intent = MissionIntent(cages=W0.cage_ids, battery_cap={"ROV1": 50, "ROV2": 50})
    ok = make_plan(W0, {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4",
                                 "docking_station_1"],
                        "ROV2": ["cage_3", "docking_station_2", "cage_2", "docking_station_2"]},
                   intent)
    assert validate_plan(ok, W0, intent).valid
    two = make_plan(W0, {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4",
                                  "docking_station_1"],
                         "ROV2": ["cage_3", "cage_2", "docking_station_2"]})
    assert validate_plan(two, W0).valid  # fine from 100 %
    rep = validate_plan(two, W0, intent)  # from 50 %: 50 - 25 - 25 = 0
    (f,) = errors(rep)
    assert f.rule == "battery" and f.rov == "ROV2" and f.measured == 0.0


def test_case4_depth_limit_on_w4():
    intent = MissionIntent(cages=W4.cage_ids, max_net_depth={"ROV2": 5.0})
    ok = make_plan(W4, {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4",
                                 "docking_station_1"],
                        "ROV2": ["cage_3", "cage_2", "docking_station_2"]}, intent)
    assert validate_plan(ok, W4, intent).valid
    deep = make_plan(W4, {"ROV1": ["cage_1", "docking_station_1", "cage_5", "docking_station_1"],
                          "ROV2": ["cage_3", "cage_2", "cage_4", "docking_station_2"]}, intent)
    (f,) = errors(validate_plan(deep, W4, intent))
    assert f.rule == "task" and f.rov == "ROV2" and f.measured == 10.0 and f.limit == 5.0


# --------------------------------------------------------------------------------------------
# rule 1: syntax


def test_syntax_missing_and_unknown_rov_and_targets():
    doc = json.loads(json.dumps(PAPER_DOC))
    del doc["ROV2"]
    doc["ROV3"] = {"Plan": [], "BatteryStatus": "1%", "ThrusterStatus": "ok"}
    rep = validate_plan(doc, W0)
    msgs = [(f.rov, f.message) for f in errors(rep, "syntax")]
    assert any(r == "ROV2" and "missing from the plan" in m for r, m in msgs)
    assert any(r == "ROV3" and "not an ROV of the world" in m for r, m in msgs)
    assert not rep.per_rov["ROV2"].valid
    assert "Evaluating mission..." in rep.to_text()

    doc = json.loads(json.dumps(PAPER_DOC))
    doc["ROV1"]["Plan"][0] = "move_to('cage_9', {'x': 3.0, 'y': 0.0, 'z': 0.0})"
    doc["ROV1"]["Plan"].insert(2, "inspect_net('docking_station_1', {'direction': "
                                  "'top-to-bottom', 'method': 'standard', 'distance': 3})")
    doc["ROV1"]["Plan"].insert(0, "fly_to('cage_1')")
    rep = validate_plan(doc, W0)
    syn = errors(rep, "syntax")
    assert any(f.action_index == 1 and "unknown target 'cage_9'" in f.message for f in syn)
    assert any(f.action_index == 3 and "a docking station, not a cage" in f.message for f in syn)
    assert any(f.rov == "ROV1" and f.action_index == 0 for f in syn)  # fly_to


def test_syntax_non_finite_numbers_in_plan_objects():
    plan = make_plan(W0, CLEAN_CASES["paper-w0"])
    bad = replace_action(plan, "ROV2", 0, MoveTo("cage_3", float("nan"), -20.0, 0.0))
    rep = validate_plan(bad, W0)
    assert any(f.rule == "syntax" and f.action_index == 0 for f in rep.errors)
    json.loads(rep.to_json())  # still JSON-clean


@pytest.mark.parametrize("doc", ["", "not json", "[]", "{}", "null", '{"ROV1": 5}', b"\xff"])
def test_garbage_documents_are_invalid(doc):
    rep = validate_plan(doc, W0)
    assert not rep.valid and errors(rep, "syntax")


def test_non_plan_object():
    rep = validate_plan(12345, W0)
    assert not rep.valid and errors(rep, "syntax")


# --------------------------------------------------------------------------------------------
# rule 2: move targets, at the limits

ONE_CAGE = MissionIntent(cages=("cage_1",))


def _one_cage_plan(sc: Scenario = W0, point: tuple[float, float, float] = (3.0, 0.0, 0.0),
                   direction: str = T2B,
                   dock: tuple[float, float, float] = (10.0, 0.0, 0.0)) -> Plan:
    """ROV1 inspects cage_1 from ``point`` and docks at ``dock``; ROV2 docks at once."""
    r1 = RovPlan((MoveTo("cage_1", *point), InspectNet("cage_1", direction),
                  MoveTo("docking_station_1", *dock)), "15%", "Faulty Thrusters: 1")
    r2 = RovPlan((MoveTo("docking_station_2", 25.0, 25.0, 0.0),), "100%",
                 "All Thrusters Functional")
    return Plan({"ROV1": r1, "ROV2": r2})


@pytest.mark.parametrize(
    ("point", "ok"),
    [
        ((3.1, 0.0, 0.0), True),
        ((3.11, 0.0, 0.0), False),
        ((2.9, 0.0, 0.0), True),
        ((2.89, 0.0, 0.0), False),
        ((0.0, -3.0, 0.0), True),  # any point of the circle
        ((3 * math.cos(2.0), 3 * math.sin(2.0), 0.0), True),
        ((3.0, 0.0, -5.0), True),  # z at the net bottom
        ((3.0, 0.0, -5.01), False),
        ((3.0, 0.0, 0.01), False),  # above the net top (the surface)
    ],
)
def test_cage_standoff_and_depth_limits(point, ok):
    direction = B2T if point[2] < -2.5 else T2B
    rep = validate_plan(_one_cage_plan(point=point, direction=direction), W0, ONE_CAGE)
    assert rep.valid is ok, rep.to_text(details=True)
    if not ok:
        assert {f.rule for f in rep.errors} == {"move_targets"}


@pytest.mark.parametrize(
    ("dock", "ok"),
    [
        ((10.25, 0.0, 0.0), True),
        ((10.26, 0.0, 0.0), False),
        ((10.0, -0.25, 0.0), True),
        ((10.0, 0.0, -0.25), True),
        ((10.0, 0.0, -0.26), False),
    ],
)
def test_station_tolerance_limits(dock, ok):
    rep = validate_plan(_one_cage_plan(dock=dock), W0, ONE_CAGE)
    assert rep.valid is ok, rep.to_text(details=True)
    if not ok:
        (f,) = rep.errors
        assert f.rule == "move_targets" and f.limit == 0.25
        assert f.measured == pytest.approx(0.26)


def _check_standoff(radius: float, angle: float) -> None:
    point = (radius * math.cos(angle), radius * math.sin(angle), 0.0)
    rep = validate_plan(_one_cage_plan(point=point), W0, ONE_CAGE)
    assert rep.valid is (abs(radius - 3.0) <= 0.1)


@settings(max_examples=60, deadline=None)
@given(st.floats(2.5, 3.5), st.floats(0, 2 * math.pi))
@example(2.95, 1.0)  # inside the band
@example(3.2, 4.0)  # outside
def test_standoff_property(radius, angle):
    assume(abs(abs(radius - 3.0) - 0.1) >= 1e-6)  # not the float-noise band right at the limit
    _check_standoff(radius, angle)


def test_standoff_check_fails_on_a_validator_without_the_standoff_rule(monkeypatch):
    """Mutation check: with rule 2's check switched off, the property above fails."""
    checks = {c.name: c for c in registered_checks()}
    monkeypatch.setitem(validator_module._CHECKS, "move_targets",
                        dataclasses.replace(checks["move_targets"], func=lambda ctx: []))
    _check_standoff(2.95, 1.0)  # a valid point stays valid
    with pytest.raises(AssertionError):
        _check_standoff(3.2, 4.0)


# --------------------------------------------------------------------------------------------
# rule 3: inspections


def test_inspection_needs_a_preceding_move_to_that_cage():
    plan = _one_cage_plan()
    r1 = plan["ROV1"]
    first = Plan({**plan.rovs, "ROV1": RovPlan(r1.actions[1:], "15%", "Faulty Thrusters: 1")})
    (f,) = errors(validate_plan(first, W0, ONE_CAGE))
    assert f.rule == "inspections" and f.action_index == 0 and "first action" in f.message
    other = replace_action(plan, "ROV1", 0, MoveTo("cage_3", 23.0, -20.0, 0.0))
    rep = validate_plan(other, W0, MissionIntent(cages=("cage_1",)))
    assert any(f.rule == "inspections" and "follows move_to('cage_3')" in f.message
               for f in rep.errors)


@pytest.mark.parametrize(
    ("action", "fragment"),
    [
        (InspectNet("cage_1", T2B, "fast", 3.0), "method is 'fast'"),
        (InspectNet("cage_1", T2B, "standard", 2.5), "distance is 2.5 m"),
        (InspectNet("cage_1", "sideways", "standard", 3.0), "direction is 'sideways'"),
    ],
)
def test_inspection_parameters(action, fragment):
    rep = validate_plan(replace_action(_one_cage_plan(), "ROV1", 1, action), W0, ONE_CAGE)
    (f,) = errors(rep)
    assert f.rule == "inspections" and fragment in f.message


# --------------------------------------------------------------------------------------------
# rule 4: direction


def test_directions_must_alternate_between_dockings():
    sc = builtin_scenario("paper-s2")
    good = make_plan(sc, CLEAN_CASES["paper-s2"])
    assert validate_plan(good, sc).valid
    acts = list(good["ROV1"].actions)
    # second inspection (action 3) also top-to-bottom (and its move at the top: no other error)
    acts[2] = MoveTo("cage_5", -17.0, -20.0, 0.0)
    acts[3] = InspectNet("cage_5", T2B)
    acts[4] = MoveTo("cage_4", -17.0, 20.0, -5.0)
    acts[5] = InspectNet("cage_4", B2T)
    bad = Plan({**good.rovs, "ROV1": RovPlan(tuple(acts), "25%", "All Thrusters Functional")})
    (f,) = errors(validate_plan(bad, sc))
    assert f.rule == "direction" and f.action_index == 3 and f.limit == B2T
    # a docking in between resets the sequence
    docked = make_plan(W0, {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4",
                                     "docking_station_1"],
                            "ROV2": ["cage_3", "cage_2", "docking_station_2"]})
    assert docked["ROV1"].actions[1].direction == docked["ROV1"].actions[4].direction == T2B
    assert validate_plan(docked, W0).valid


# --------------------------------------------------------------------------------------------
# rule 5: battery


@pytest.mark.parametrize(("start", "ok"), [(35.0, True), (34.9, False)])
def test_battery_exactly_minimum_after_inspection(start, ok):
    sc = with_rov(W0, "ROV1", battery=start)
    rep = validate_plan(_one_cage_plan(sc), sc, ONE_CAGE)
    assert rep.valid is ok
    if not ok:
        (f,) = rep.errors
        assert f.rule == "battery" and f.action_index == 1
        assert f.measured == pytest.approx(9.9) and f.limit == 10.0
        assert "Battery is now 9.90%" in f.message


@pytest.mark.parametrize(("cap", "ok"), [(35.0, True), (34.9, False)])
def test_battery_cap_from_intent(cap, ok):
    intent = MissionIntent(cages=("cage_1",), battery_cap={"ROV1": cap})
    sc = with_rov(W0, "ROV1", battery=100.0)
    assert validate_plan(_one_cage_plan(sc), sc, intent).valid is ok


def test_battery_with_move_cost_and_recharge():
    sc = with_data(W0, rules={"move_cost_per_m": 1.0})
    plan = _one_cage_plan(sc)
    r2 = RovPlan((MoveTo("docking_station_1", 10.0, 0.0, 0.0),
                  MoveTo("docking_station_2", 25.0, 25.0, 0.0)), "70.85%",
                 "All Thrusters Functional")
    plan = Plan({"ROV1": plan["ROV1"], "ROV2": r2})
    rep = validate_plan(plan, sc, ONE_CAGE)
    # ROV1 from 40 %: -4.24 (leg) -25 (inspection) = 10.76 % OK, then -8.60 on the way to the
    # station: 2.16 % on arrival
    (f,) = errors(rep)
    assert f.rule == "battery" and f.rov == "ROV1" and f.action_index == 2
    assert f.measured == pytest.approx(40 - math.sqrt(18) - 25.0 - math.sqrt(74))
    # ROV2 recharges at docking_station_1 (81.86 % on arrival), then flies 29.15 m
    assert rep.per_rov["ROV2"].valid
    assert rep.per_rov["ROV2"].final_battery == pytest.approx(100.0 - math.sqrt(850))


def test_rov_below_minimum_may_still_dock():
    sc = with_rov(W0, "ROV1", battery=5.0)
    plan = Plan({"ROV1": RovPlan((MoveTo("docking_station_1", 10.0, 0.0, 0.0),), "5%",
                                 "Faulty Thrusters: 1"),
                 "ROV2": rov_plan(sc, "ROV2", ["cage_1", "docking_station_2"])})
    assert validate_plan(plan, sc, ONE_CAGE).valid


# --------------------------------------------------------------------------------------------
# rule 6: thrusters


S4 = builtin_scenario("paper-s4")


def test_incapable_rov_docks_at_once_ok_inspecting_not():
    plan = make_plan(S4, CLEAN_CASES["paper-s4"])
    assert validate_plan(plan, S4).valid
    inspecting = make_plan(S4, {"ROV1": ["cage_1", "docking_station_1"],
                                "ROV2": ["cage_4", "cage_5", "docking_station_1", "cage_3",
                                         "cage_2", "docking_station_2"]})
    rep = validate_plan(inspecting, S4)
    (f,) = errors(rep)
    assert f.rule == "thrusters" and f.rov == "ROV1" and f.action_index == 1
    assert f.message == "Thruster 2, 4, 5 failures prevent net inspection!"
    assert "Error: Thruster 2, 4, 5 failures prevent net inspection!" in rep.to_text()


def test_incapable_rov_must_take_nearest_free_station():
    data = S4.model_dump()
    data["docking_stations"] = [*data["docking_stations"],
                                {"id": "docking_station_3", "x": -30.0, "y": 0.0}]
    s4b = Scenario.model_validate(data)
    rov2 = ["cage_4", "cage_5", "cage_1", "docking_station_1", "cage_3", "cage_2"]
    far = make_plan(s4b, {"ROV1": ["docking_station_2"], "ROV2": [*rov2, "docking_station_3"]})
    (f,) = errors(validate_plan(far, s4b))
    assert f.rule == "thrusters" and "nearest free station docking_station_1" in f.message
    assert f.measured == pytest.approx(math.sqrt(23**2 + 21**2 + 1))
    assert f.limit == pytest.approx(9.0)
    near = make_plan(s4b, {"ROV1": ["docking_station_1"], "ROV2": [*rov2, "docking_station_3"]})
    assert validate_plan(near, s4b).valid
    # the crippled ROV chooses first: a healthy ROV ending at docking_station_1 does not push
    # ROV1 to the far station
    swapped = make_plan(S4, {"ROV1": ["docking_station_2"],
                             "ROV2": ["cage_4", "cage_5", "cage_1", "docking_station_2", "cage_3",
                                      "cage_2", "docking_station_1"]})
    (f,) = errors(validate_plan(swapped, S4))
    assert f.rule == "thrusters" and f.rov == "ROV1"
    assert "nearest free station docking_station_1" in f.message
    detour = make_plan(S4, {"ROV1": ["docking_station_2", "docking_station_1"],
                            "ROV2": CLEAN_CASES["paper-s4"]["ROV2"]})
    (f,) = errors(validate_plan(detour, S4))
    assert f.rule == "thrusters" and "single action move_to('docking_station_1')" in f.message


def test_capable_faulty_rov_unrestricted():
    s3 = builtin_scenario("paper-s3")  # ROV1 thrusters 2, 5 faulty but 4-DOF
    assert validate_plan(make_plan(s3, CLEAN_CASES["paper-s3"]), s3).per_rov["ROV1"].capable


# --------------------------------------------------------------------------------------------
# rule 7: docking


def test_final_stations_distinct_vs_shared():
    shared = make_plan(W0, {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4",
                                     "docking_station_1"],
                            "ROV2": ["cage_3", "cage_2", "docking_station_1"]})
    rep = validate_plan(shared, W0)
    dock = errors(rep, "docking")
    assert {f.rov for f in dock} == {"ROV1", "ROV2"} and all(f.limit == 1.0 for f in dock)
    assert "pairwise distinct" in dock[0].message


def test_more_rovs_than_stations_allows_ceil_share():
    data = W0.model_dump()
    data["rovs"] = [*data["rovs"], {"id": "ROV3", "position": [10, 5, -1], "battery": 100}]
    sc3 = Scenario.model_validate(data)
    routes = {"ROV1": ["cage_1", "docking_station_1"], "ROV2": ["cage_2", "docking_station_2"],
              "ROV3": ["cage_3", "cage_4", "cage_5", "docking_station_1"]}
    assert not errors(validate_plan(make_plan(sc3, routes), sc3), "docking")
    routes["ROV2"] = ["cage_2", "docking_station_1"]
    dock = errors(validate_plan(make_plan(sc3, routes), sc3), "docking")
    assert len(dock) == 3 and all(f.measured == 3.0 and f.limit == 2.0 for f in dock)


def test_plan_must_end_at_a_station():
    plan = make_plan(builtin_scenario("paper-s2"), {"ROV1": ["cage_1", "cage_5", "cage_4"],
                                                    "ROV2": ["cage_3", "cage_2",
                                                             "docking_station_2"]})
    rep = validate_plan(plan, builtin_scenario("paper-s2"))
    (f,) = errors(rep)
    assert f.rule == "docking" and f.rov == "ROV1" and f.action_index == 5


def test_empty_plan_only_at_a_station_without_task():
    at = with_rov(W0, "ROV1", position=(10.2, 0.1, -0.2))  # within 0.25 m of docking_station_1
    routes = {"ROV1": [], "ROV2": ["cage_1", "docking_station_2"]}
    assert validate_plan(make_plan(at, routes), at, ONE_CAGE).valid
    away = with_rov(W0, "ROV1", position=(10.3, 0.0, 0.0))
    (f,) = errors(validate_plan(make_plan(away, routes), away, ONE_CAGE))
    assert f.rule == "docking" and f.rov == "ROV1" and f.measured == pytest.approx(0.3)
    tasked = MissionIntent(cages=("cage_1", "cage_2"),
                           assignments=(Assignment(rov="ROV1", cages=("cage_2",)),))
    rep = validate_plan(make_plan(at, {"ROV1": [], "ROV2": ["cage_1", "docking_station_2"]}), at,
                        tasked)
    assert any(f.rule == "docking" and "assigned cages" in f.message for f in rep.errors)


# --------------------------------------------------------------------------------------------
# rule 8: task


def test_task_every_cage_and_nothing_else():
    missing = make_plan(W0, {"ROV1": ["cage_1", "docking_station_1", "cage_5",
                                      "docking_station_1"],
                             "ROV2": ["cage_3", "cage_2", "docking_station_2"]})
    (f,) = errors(validate_plan(missing, W0))
    assert f.rule == "task" and f.rov is None and "cage_4" in f.message
    extra = _one_cage_plan()
    rep = validate_plan(extra, W0, MissionIntent(cages=("cage_2",)))
    msgs = [f.message for f in errors(rep, "task")]
    assert any("does not ask for" in m for m in msgs) and any("cage_2" in m for m in msgs)


def test_task_forbidden_and_idle():
    plan = _one_cage_plan()
    forb = MissionIntent(cages=("cage_1",), forbidden={"ROV1": ("cage_1",)})
    assert any("must not inspect cage_1" in f.message
               for f in errors(validate_plan(plan, W0, forb), "task"))
    idle = MissionIntent(cages=("cage_1",), idle_rovs=("ROV1",))
    assert any("must not be used" in f.message
               for f in errors(validate_plan(plan, W0, idle), "task"))


def test_intent_problems_reported():
    bad = MissionIntent(cages=("cage_9",))
    rep = validate_plan(_one_cage_plan(), W0, bad)
    assert any(f.rule == "task" and "cage_9" in f.message and f.rov is None for f in rep.errors)


# --------------------------------------------------------------------------------------------
# soft rules


def test_soft_rules_only_warn():
    sc = builtin_scenario("paper-s2")
    plan = make_plan(sc, CLEAN_CASES["paper-s2"])
    r2 = plan["ROV2"]
    wrong = Plan({**plan.rovs, "ROV2": RovPlan(r2.actions, "40%", "Faulty Thrusters: 3")})
    rep = validate_plan(wrong, sc)
    assert rep.valid and {f.rule for f in rep.warnings} == {"status_fields"}
    assert len(rep.warnings) == 2
    assert "ROV2 plan is VALID." in rep.to_text() and "Warning: BatteryStatus" in rep.to_text()


def test_helix_start_depth_warning():
    plan = replace_action(_one_cage_plan(), "ROV1", 0, MoveTo("cage_1", 3.0, 0.0, -2.0))
    rep = validate_plan(plan, W0, ONE_CAGE)
    assert rep.valid
    (w,) = [f for f in rep.warnings if f.rule == "helix_start_depth"]
    assert w.action_index == 0 and w.measured == -2.0 and w.limit == 0.0


def test_no_repeat_and_unneeded_docking():
    sc = builtin_scenario("paper-s2")
    twice = make_plan(sc, {"ROV1": ["cage_1", "cage_5", "cage_4", "docking_station_1"],
                           "ROV2": ["cage_3", "cage_2", "cage_1", "docking_station_2"]})
    rep = validate_plan(twice, sc)
    assert rep.valid and any(f.rule == "no_repeat" and "again" in f.message
                             for f in rep.warnings)
    docked = make_plan(sc, {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4",
                                     "docking_station_1"],
                            "ROV2": ["cage_3", "cage_2", "docking_station_2"]})
    rep = validate_plan(docked, sc)
    (w,) = [f for f in rep.warnings if f.rule == "no_repeat"]
    assert w.rov == "ROV1" and w.action_index == 2 and "not needed" in w.message
    # in W0 the same docking is needed (ROV1 starts at 40 %)
    assert not [f for f in validate_plan(make_plan(W0, CLEAN_CASES["paper-w0"]), W0).warnings
                if f.rule == "no_repeat"]


def test_docking_distance_warning():
    sc = builtin_scenario("paper-s2")
    swapped = make_plan(sc, {"ROV1": ["cage_1", "cage_5", "cage_4", "docking_station_2"],
                             "ROV2": ["cage_3", "cage_2", "docking_station_1"]})
    rep = validate_plan(swapped, sc)
    assert rep.valid
    (w,) = [f for f in rep.warnings if f.rule == "docking_distance"]
    assert w.measured > w.limit


def test_optimality_only_with_reference():
    sc = builtin_scenario("paper-s2")
    plan = make_plan(sc, CLEAN_CASES["paper-s2"])
    base = validate_plan(plan, sc)
    total = base.total_distance_m
    assert total == pytest.approx(sum(r.distance_m for r in base.per_rov.values()))
    assert not validate_plan(plan, sc, reference_distance_m=total).warnings
    rep = validate_plan(plan, sc, reference_distance_m=total - 10.0)
    (w,) = rep.warnings
    assert w.rule == "optimality" and w.measured == pytest.approx(total) and rep.valid
    assert "optimality" in rep.checks_run and "optimality" in base.checks_skipped


# --------------------------------------------------------------------------------------------
# reports and robustness


def test_report_structures():
    rep = validate_plan(PAPER_DOC, W0)
    d = json.loads(rep.to_json())
    assert d["valid"] is False and d["broken_rules"] == ["battery"]
    assert d["per_rov"]["ROV1"]["final_battery"] == 15.0
    err = [f for f in d["findings"] if f["severity"] == "error"]
    assert err == [rep.errors[0].to_dict()]
    assert set(err[0]) == {"rule", "severity", "rov", "action_index", "message", "measured",
                           "limit"}
    assert [c.name for c in registered_checks()] == list(HARD_RULES + SOFT_RULES)
    with pytest.raises(ValueError, match="unknown check"):
        validate_plan(PAPER_DOC, W0, checks=["nope"])
    only = validate_plan(PAPER_DOC, W0, checks=["battery"])
    assert only.checks_run == ("battery",) and not only.valid


json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=True) | st.text(max_size=20),
    lambda kids: st.lists(kids, max_size=4)
    | st.dictionaries(st.sampled_from(["ROV1", "ROV2", "Plan", "BatteryStatus", "x", ""])
                      | st.text(max_size=6), kids, max_size=4),
    max_leaves=20,
)


def _no_internal_errors(rep: ValidationReport) -> None:
    assert isinstance(rep, ValidationReport)
    assert not any("internal error" in f.message for f in rep.findings), rep.to_text()
    json.loads(rep.to_json())
    rep.to_text(details=True)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(json_values)
def test_never_raises_on_arbitrary_json(doc):
    rep = validate_plan(doc, W0)
    _no_internal_errors(rep)
    assert not rep.valid


@settings(max_examples=100, deadline=None)
@given(st.text(max_size=200))
def test_never_raises_on_arbitrary_text(text):
    rep = validate_plan(text, W0)
    _no_internal_errors(rep)
    assert not rep.valid


anything = st.none() | st.integers() | st.floats(allow_nan=True) | st.text(max_size=12) | \
    st.lists(st.integers(), max_size=2)
actions = st.one_of(
    st.builds(MoveTo, anything, anything, anything, anything),
    st.builds(InspectNet, anything, anything, anything, anything),
    st.builds(MoveTo, st.sampled_from(W0.cage_ids + W0.station_ids), st.floats(-30, 30),
              st.floats(-30, 30), st.floats(-6, 1)),
    st.builds(InspectNet, st.sampled_from(W0.cage_ids), st.sampled_from([T2B, B2T, "x"])),
    anything,
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(st.sampled_from(["ROV1", "ROV2", "ROV9"]),
                       st.builds(RovPlan, st.lists(actions, max_size=6).map(tuple),
                                 anything, anything), max_size=3))
def test_never_raises_on_arbitrary_plan_objects(rovs):
    rep = validate_plan(Plan(rovs), W0)
    _no_internal_errors(rep)


@pytest.mark.parametrize("z", [1.34e154, -1e300, 1.7e308])
def test_huge_coordinates_are_findings_not_overflow(z):
    """A move to z = 1.34e154 made the rollout's ``** 2`` raise OverflowError (found by the
    property test above); the distance is now inf and the plan is refused with findings."""
    rovs = {"ROV1": RovPlan((MoveTo("docking_station_1", 10.0, 0.0, z),)),
            "ROV2": RovPlan((MoveTo("docking_station_2", 25.0, 25.0, z),))}
    rep = validate_plan(Plan(rovs), W0)
    _no_internal_errors(rep)
    assert not rep.valid and rep.errors


@pytest.mark.parametrize("sid", ["paper-w0", "paper-w4", "paper-s1", "paper-s4", "paper-final"])
def test_exact_planner_plans_pass_with_consistent_distance(sid):
    from aquachat.planning.exact import plan_exact  # a broken planner fails here, never skips

    sc = builtin_scenario(sid)
    # the least-distance plan (the paper's measure, explicit: the planner's default is makespan)
    res = plan_exact(sc, MissionIntent.inspect_all(sc), time_limit_s=5.0, objective="distance")
    rep = validate_plan(res.plan, sc, reference_distance_m=res.total_distance_m)
    assert rep.valid and rep.findings == (), rep.to_text(details=True)
    assert rep.total_distance_m == pytest.approx(res.total_distance_m, rel=1e-9)
    # a plan 1 m longer than the reference gets the optimality warning
    worse = validate_plan(res.plan, sc, reference_distance_m=res.total_distance_m - 1.0)
    assert [f.rule for f in worse.findings] == ["optimality"]


#: Paper worlds whose least-makespan plan breaks the soft rule on the total final-docking
#: distance: the ROV that finishes last takes the station nearest its last cage.
MAKESPAN_DOCKING_WARNING = {"paper-w4"}


@pytest.mark.parametrize("sid", ["paper-w0", "paper-w4", "paper-s1", "paper-s4", "paper-final"])
def test_default_makespan_plans_pass_with_consistent_distance(sid):
    from aquachat.planning.exact import plan_exact

    sc = builtin_scenario(sid)
    res = plan_exact(sc, MissionIntent.inspect_all(sc), time_limit_s=5.0)
    assert res.objective == "makespan"
    rep = validate_plan(res.plan, sc)
    expected = ["docking_distance"] if sid in MAKESPAN_DOCKING_WARNING else []
    assert rep.valid and [f.rule for f in rep.findings] == expected, rep.to_text(details=True)
    assert rep.total_distance_m == pytest.approx(res.total_distance_m, rel=1e-9)
