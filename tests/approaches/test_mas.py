"""MAS: proposal -> per-ROV agent verdicts -> revision, to agreement or the round limit."""

from __future__ import annotations

import json

import pytest
from scripted_llm import ACCEPT, ScriptedClient, reject, valid_w0_plan, w0

from aquachat.approaches import LLMReplanner, plan_with_mas
from aquachat.bench.cases import paper_example_plan_text
from aquachat.mission.replan import MissionState, ReplanError
from aquachat.planning.exact import plan_exact
from aquachat.planning.intent import MissionIntent

INSTR = "Inspect all fish nets."


def test_converges_when_every_agent_accepts():
    client = ScriptedClient([valid_w0_plan(), ACCEPT, ACCEPT])
    r = plan_with_mas(INSTR, w0(), client=client)
    assert r.valid and r.accepted and (r.calls, r.rounds, r.repair_rounds) == (3, 1, 0)
    assert [e["purpose"] for e in r.exchanges] == ["propose", "agent:ROV1", "agent:ROV2"]
    assert client.calls[1][1]["schema_name"] == "agent_verdict"


def test_agents_see_only_their_own_part_and_state():
    client = ScriptedClient([valid_w0_plan(), ACCEPT, ACCEPT])
    plan_with_mas(INSTR, w0(), client=client)
    rov1_prompt = "\n".join(m.content for m in client.calls[1][0])
    assert "Initial Position: (2, 4, -1)" in rov1_prompt and "(25, 10, -2)" not in rov1_prompt
    proposal = json.loads(valid_w0_plan())
    assert json.dumps(proposal["ROV1"]["Plan"][0])[1:-1] in rov1_prompt
    assert "docking_station_2', {'x': 25.0" not in rov1_prompt  # ROV2's last action


def test_rejection_reasons_go_back_to_the_planner():
    client = ScriptedClient([valid_w0_plan(), reject("battery too low at cage_3"), ACCEPT,
                             valid_w0_plan(), ACCEPT, ACCEPT])
    r = plan_with_mas(INSTR, w0(), client=client, max_rounds=3)
    assert r.valid and (r.calls, r.rounds) == (6, 2)
    revise = client.last_user(3)
    assert "ROV1's agent: REJECT: battery too low at cage_3" in revise
    assert "ROV2's agent: ACCEPT" in revise
    assert client.calls[3][0][-2].role == "assistant"


def test_stops_at_the_round_limit_without_agreement():
    client = ScriptedClient([valid_w0_plan(), reject("no"), ACCEPT] * 2)
    r = plan_with_mas(INSTR, w0(), client=client, max_rounds=2)
    assert (r.calls, r.rounds) == (6, 2)
    assert r.report is not None and r.report.valid  # the validator passes it, the agents did not
    assert not r.accepted and not r.valid
    assert any("no agreement within 2 round(s)" in n for n in r.notes)


def test_an_unreadable_proposal_is_rejected_without_asking_agents():
    client = ScriptedClient(["Plan: ROV1 goes first.", valid_w0_plan(), ACCEPT, ACCEPT])
    r = plan_with_mas(INSTR, w0(), client=client)
    assert r.valid and (r.calls, r.rounds) == (4, 2)
    assert "could not read the proposal" in client.last_user(1)


def test_unreadable_agent_verdict_counts_as_a_rejection():
    client = ScriptedClient([valid_w0_plan(), "yes", ACCEPT, valid_w0_plan(), ACCEPT, ACCEPT])
    r = plan_with_mas(INSTR, w0(), client=client)
    assert r.valid and r.rounds == 2
    assert "no readable verdict from ROV1's agent" in client.last_user(3)


def test_agreement_on_an_invalid_plan_and_the_repair_loop():
    bad = paper_example_plan_text()
    stop = plan_with_mas(INSTR, w0(), client=ScriptedClient([bad, ACCEPT, ACCEPT]))
    assert not stop.valid and stop.calls == 3
    assert any("validator rejects" in n for n in stop.notes)
    client = ScriptedClient([bad, ACCEPT, ACCEPT, valid_w0_plan(), ACCEPT, ACCEPT])
    r = plan_with_mas(INSTR, w0(), client=client, repair=1)
    assert r.valid and (r.rounds, r.repair_rounds, r.calls) == (2, 1, 6)
    assert "The plan validator found these problems" in client.last_user(3)
    assert "Battery constraint violated" in client.last_user(3)


def _state() -> MissionState:
    s = w0()
    return MissionState(
        scenario=s, intent=MissionIntent.inspect_all(s), t_s=120.0, reason="fault",
        trigger_rov="ROV2", positions={r.id: r.position for r in s.rovs},
        batteries={r.id: r.battery for r in s.rovs},
        health={r.id: tuple(float(v) for v in r.health_factors) for r in s.rovs},
        cages_done=("cage_1",))


def test_llm_replanner_gives_agents_the_executor_feedback():
    state = _state()
    good = json.dumps(plan_exact(state.current_scenario(), state.remaining_intent())
                      .plan.to_paper_json())
    client = ScriptedClient([good, ACCEPT, ACCEPT])
    replanner = LLMReplanner(client)
    plan = replanner(state)
    assert "cage_1" not in [c for cs in plan.inspected.values() for c in cs]
    assert "Cages already inspected: cage_1" in client.last_user(0)
    rov2_agent = client.calls[2][0][0].content
    assert "Execution feedback for ROV2" in rov2_agent and "triggered this replan" in rov2_agent
    assert len(replanner.results) == 1 and replanner.results[0].valid


def test_llm_replanner_refuses_an_invalid_plan():
    client = ScriptedClient([valid_w0_plan(), ACCEPT, ACCEPT])  # re-inspects cage_1
    with pytest.raises(ReplanError, match="no valid plan"):
        LLMReplanner(client, max_rounds=1)(_state())
