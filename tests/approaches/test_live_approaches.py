"""The approaches over real HTTP: Gemma 3 270M behind llama-cpp-python's server, through the
``openai`` client (fixture ``llama_server_spec``, tests/conftest.py).

A 270M model plans badly; these tests assert the plumbing and the safety -- every reply is the
schema's JSON or rejected with a finding that is fed back, no invalid plan is ever valid, round
limits hold, calls and tokens are counted -- not plan quality. Few calls, small ``max_tokens``.
"""

from __future__ import annotations

import json

from aquachat.approaches import (
    PlanResult,
    SimulatedOperator,
    plan_with_clp,
    plan_with_hap,
    plan_with_llm_exact,
    plan_with_mas,
)
from aquachat.bench.cases import get_case
from aquachat.llm import make_client
from aquachat.llm.reply import read_plan_reply
from aquachat.planning.validator import validate_plan

CASE = get_case("prompt-1")
TOKENS = 320  # a full plan needs ~600: most replies are cut and must be rejected as such


def _client(spec: str):
    return make_client(spec, timeout_s=300.0, max_retries=1)


def _check_safety(r: PlanResult) -> None:
    world = CASE.scenario()
    assert r.calls == len(r.exchanges) >= 1
    assert r.prompt_tokens > 0 and r.completion_tokens > 0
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
        reply = read_plan_reply(e["reply"], finish_reason=e["finish_reason"])
        if reply.ok:
            assert set(json.loads(e["reply"])) == rovs  # the schema: every ROV key, no other
        elif i + 1 < len(planner):
            assert reply.findings[0].message[:40] in planner[i + 1]["messages"][-1]["content"]


def test_clp_live(llama_server_spec):
    r = plan_with_clp(CASE.instruction, CASE.scenario(), client=_client(llama_server_spec),
                      max_tokens=TOKENS, repair=1)
    _check_safety(r)
    _check_plan_replies(r)
    assert r.calls == r.rounds == r.repair_rounds + 1 <= 2


def test_hap_live_with_the_simulated_operator(llama_server_spec):
    r = plan_with_hap(CASE.instruction, CASE.scenario(), client=_client(llama_server_spec),
                      operator=SimulatedOperator(), max_rounds=2, max_tokens=TOKENS)
    _check_safety(r)
    _check_plan_replies(r)
    assert r.calls == r.rounds <= 2


def test_mas_live(llama_server_spec):
    r = plan_with_mas(CASE.instruction, CASE.scenario(), client=_client(llama_server_spec),
                      max_rounds=1, max_tokens=TOKENS)
    _check_safety(r)
    _check_plan_replies(r)
    assert r.rounds == 1 and r.calls in (1, 3)
    for e in r.exchanges[1:]:
        assert e["schema_name"] == "agent_verdict"
        verdict = json.loads(e["reply"])  # the verdict schema held
        assert verdict["decision"] in ("accept", "reject")


def test_llm_exact_live(llama_server_spec):
    r = plan_with_llm_exact(CASE.instruction, CASE.scenario(),
                            client=_client(llama_server_spec), repair=0)
    _check_safety(r)
    assert r.calls == 1 and r.exchanges[0]["schema_name"] == "mission_form"
    if r.intent is not None and r.plan is not None:
        assert r.valid and r.exact is not None  # the exact planner planned what it read
