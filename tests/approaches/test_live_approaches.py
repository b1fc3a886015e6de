"""The approaches over real HTTP: Gemma 3 270M behind llama-cpp-python's server, through the
``openai`` client (fixture ``llama_server_spec``, tests/conftest.py; one server for the session).

A 270M model plans badly; these tests assert the plumbing and the safety -- every reply is the
schema's JSON or rejected with a finding that is fed back, a reply cut at the token limit is
rejected as such, no invalid plan is ever valid, round limits hold, calls and tokens are counted,
transcript rows are written -- not plan quality. Few calls with small ``max_tokens`` (a plan
needs ~600 tokens, so a plan reply is cut: its rejection is itself the safety check), in an
order that lets the server reuse the planner prompt it already evaluated (CLP, HAP, MAS share
it), so the file takes about a minute on two cores.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from aquachat.approaches import (
    PlanResult,
    SimulatedOperator,
    plan_with_clp,
    plan_with_exact,
    plan_with_hap,
    plan_with_llm_exact,
    plan_with_mas,
)
from aquachat.approaches._llm import ModelSession
from aquachat.approaches.mas import agents_verdicts
from aquachat.bench.cases import get_case
from aquachat.llm import make_client, read_transcript
from aquachat.llm.reply import PlanReply, read_agent_reply, read_intent_reply, read_plan_reply
from aquachat.planning.plan import Plan
from aquachat.planning.validator import validate_plan

CASE = get_case("prompt-1")
PLAN_TOKENS = 48  # a full plan needs ~600: every plan reply here is cut and must be rejected
VERDICT_TOKENS = 64
FORM_TOKENS = 96
CUT = "truncated at the token limit"


def _client(spec: str, transcript: Path | None = None):
    return make_client(spec, transcript=transcript, timeout_s=300.0, max_retries=1)


def _check_cut_rejected(e: dict[str, Any], findings: tuple) -> None:
    """A reply the server cut at ``max_tokens`` that is no JSON object is rejected as cut."""
    assert e["completion_tokens"] <= e["max_tokens"]
    if e["finish_reason"] == "length":
        try:
            json.loads(e["reply"])
        except ValueError:
            assert findings and CUT in findings[0].message


def _check_safety(r: PlanResult) -> None:
    world = CASE.scenario()
    assert r.calls == len(r.exchanges) >= 1
    assert r.prompt_tokens == sum(e["prompt_tokens"] for e in r.exchanges) > 0
    assert r.completion_tokens == sum(e["completion_tokens"] for e in r.exchanges) > 0
    if r.valid:
        assert validate_plan(r.plan, world, r.intent).valid
    if r.plan is not None and r.report is not None and not r.report.valid:
        assert not r.valid
    if not r.valid:
        assert any("no accepted valid plan" in n or "unusable" in n or "no valid plan" in n
                   for n in r.notes)


def _check_plan_replies(r: PlanResult) -> None:
    """Every planner reply is the schema's object, or it was rejected with a finding that
    the next planner message carries."""
    planner = [e for e in r.exchanges if not e["purpose"].startswith("agent:")]
    rovs = set(CASE.scenario().rov_ids)
    for i, e in enumerate(planner):
        assert e["schema_name"] == "inspection_plan" and e["output_mode"] == "schema"
        assert e["max_tokens"] == PLAN_TOKENS
        reply = read_plan_reply(e["reply"], finish_reason=e["finish_reason"])
        _check_cut_rejected(e, reply.findings)
        if reply.ok:
            assert set(json.loads(e["reply"])) == rovs  # the schema: every ROV key, no other
        elif i + 1 < len(planner):
            assert reply.findings[0].message[:40] in planner[i + 1]["messages"][-1]["content"]


def test_clp_live_with_one_repair_round_and_a_transcript(llama_server_spec, tmp_path):
    transcript = tmp_path / "clp.jsonl"
    r = plan_with_clp(CASE.instruction, CASE.scenario(),
                      client=_client(llama_server_spec, transcript),
                      max_tokens=PLAN_TOKENS, repair=1)
    _check_safety(r)
    _check_plan_replies(r)
    assert r.calls == r.rounds == r.repair_rounds + 1 <= 2
    rows = read_transcript(transcript)  # one row per call, as it happened
    assert [row["reply"] for row in rows] == [e["reply"] for e in r.exchanges]
    assert all(row["spec"] == llama_server_spec and row["prompt_tokens"] > 0 for row in rows)


def test_hap_live_with_the_simulated_operator(llama_server_spec):
    r = plan_with_hap(CASE.instruction, CASE.scenario(), client=_client(llama_server_spec),
                      operator=SimulatedOperator(), max_rounds=2, max_tokens=PLAN_TOKENS)
    _check_safety(r)
    _check_plan_replies(r)
    assert r.calls == r.rounds <= 2
    if not r.valid:
        assert r.rounds == 2  # the simulated operator asks again up to the round limit


def test_mas_live_one_round(llama_server_spec):
    r = plan_with_mas(CASE.instruction, CASE.scenario(), client=_client(llama_server_spec),
                      max_rounds=1, max_tokens=PLAN_TOKENS, agent_max_tokens=VERDICT_TOKENS)
    _check_safety(r)
    _check_plan_replies(r)
    assert r.rounds == 1 and r.calls in (1, 3)  # agents are asked only about a readable plan
    assert not r.valid or r.accepted


def test_mas_agent_verdict_live(llama_server_spec):
    """One ROV agent over HTTP on its part of a valid proposal: the verdict schema holds, or
    the reply is rejected (counted as a rejection) with a finding; the ROV left out of the
    proposal is rejected without a call."""
    world = CASE.scenario()
    exact = plan_with_exact(CASE.instruction, world).plan
    first, second = world.rov_ids[:2]
    proposal = PlanReply(Plan({first: exact[first]}), (), "")
    session = ModelSession(_client(llama_server_spec))
    verdicts = agents_verdicts(session, world, proposal, CASE.instruction,
                               max_tokens=VERDICT_TOKENS)
    assert session.calls == 1 and session.exchanges[0]["purpose"] == f"agent:{first}"
    assert session.prompt_tokens > 0 and session.completion_tokens > 0
    e = session.exchanges[0]
    assert e["schema_name"] == "agent_verdict" and e["output_mode"] == "schema"
    read, findings = read_agent_reply(e["reply"], finish_reason=e["finish_reason"])
    _check_cut_rejected(e, findings)
    if read is not None:
        assert verdicts[first] == read and read.decision in ("accept", "reject")
    else:
        assert verdicts[first].decision == "reject"
        assert "no readable verdict" in verdicts[first].reasons[0]
    assert verdicts[second].decision == "reject"
    assert verdicts[second].reasons == [f"the proposal has no entry for {second}"]


def test_llm_exact_live(llama_server_spec):
    world = CASE.scenario()
    r = plan_with_llm_exact(CASE.instruction, world, client=_client(llama_server_spec),
                            repair=0, max_tokens=FORM_TOKENS)
    _check_safety(r)
    (e,) = r.exchanges
    assert r.calls == 1 and e["schema_name"] == "mission_form" and e["output_mode"] == "schema"
    assert e["max_tokens"] == FORM_TOKENS
    read = read_intent_reply(e["reply"], world, CASE.instruction,
                             finish_reason=e["finish_reason"])
    _check_cut_rejected(e, read.findings)
    assert (read.intent is None) == (r.intent is None)
    if r.intent is not None and r.plan is not None:
        assert r.valid and r.exact is not None  # the exact planner planned what it read
    else:
        assert not r.valid and r.plan is None
