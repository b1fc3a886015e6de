"""CLP: one call, one validation; repair rounds only when asked; no invalid plan is valid."""

from __future__ import annotations

import pytest
from scripted_llm import ScriptedClient, valid_w0_plan, w0

from aquachat.approaches import APPROACHES, ApproachError, plan_instruction, plan_with_clp
from aquachat.bench.cases import paper_example_plan_text
from aquachat.llm.client import Completion

INSTR = "Inspect all fish nets."


def test_one_call_one_valid_plan():
    client = ScriptedClient([valid_w0_plan()])
    r = plan_with_clp(INSTR, w0(), client=client)
    assert r.valid and r.approach == "clp" and r.read_by == "llm" and r.llm == "scripted:test"
    assert (r.calls, r.rounds, r.repair_rounds) == (1, 1, 0)
    assert (r.prompt_tokens, r.completion_tokens) == (100, 10)
    assert len(r.exchanges) == 1 and r.exchanges[0]["purpose"] == "plan"
    assert r.exchanges[0]["reply"] == valid_w0_plan()
    assert client.calls[0][1]["schema"]["required"] == ["ROV1", "ROV2"]
    assert client.calls[0][0][-1].content.endswith(INSTR + " Generate the inspection plan now.")


def test_an_invalid_plan_is_returned_invalid_and_says_why():
    r = plan_with_clp(INSTR, w0(), client=ScriptedClient([paper_example_plan_text()]))
    assert not r.valid and r.plan is not None and r.report is not None
    assert "battery" in r.report.broken_rules
    assert r.calls == 1 and not r.fallback
    assert any("no accepted valid plan" in n and "battery" in n for n in r.notes)


def test_repair_feeds_the_findings_back_and_counts_rounds():
    client = ScriptedClient([paper_example_plan_text(), valid_w0_plan()])
    r = plan_with_clp(INSTR, w0(), client=client, repair=3)
    assert r.valid and (r.calls, r.rounds, r.repair_rounds) == (2, 2, 1)
    second = client.calls[1][0]
    assert second[-2].role == "assistant" and second[-2].content == paper_example_plan_text()
    assert "Battery constraint violated" in second[-1].content
    assert '"rule":"battery"' in second[-1].content
    assert r.exchanges[1]["purpose"] == "repair"


def test_repair_stops_at_its_limit():
    bad = paper_example_plan_text()
    r = plan_with_clp(INSTR, w0(), client=ScriptedClient([bad] * 3), repair=2)
    assert not r.valid and (r.calls, r.rounds, r.repair_rounds) == (3, 3, 2)


def _malformed():
    good = valid_w0_plan()
    return {
        "unknown function": (good.replace("inspect_net('cage_2'", "rotate_to('cage_2'"),
                             "unknown action 'rotate_to'"),
        "unknown cage": (good.replace("'cage_2'", "'cage_9'"), "cage_9"),
        "code in a string": (good.replace("move_to('cage_2'", "__import__('os').system('rm')"
                                          " or move_to('cage_2'"), "__import__"),
        "prose around json": ("Sure, here is the plan: " + good + " Let me know!",
                              "text around its JSON"),
        "truncated json": (Completion(text=good[:250], model="m", finish_reason="length"),
                           "truncated at the token limit"),
    }


@pytest.mark.parametrize("name", sorted(_malformed()))
def test_malformed_replies_are_rejected_and_the_finding_fed_back(name):
    reply, needle = _malformed()[name]
    client = ScriptedClient([reply, valid_w0_plan()])
    no_repair = plan_with_clp(INSTR, w0(), client=ScriptedClient([reply]))
    assert not no_repair.valid
    r = plan_with_clp(INSTR, w0(), client=client, repair=1)
    assert r.valid and r.repair_rounds == 1
    assert needle in client.last_user(1)


def test_fallback_only_when_asked_and_marked():
    bad = paper_example_plan_text()
    r = plan_with_clp(INSTR, w0(), client=ScriptedClient([bad]), fallback="exact")
    assert r.fallback and r.valid and r.exact is not None and r.calls == 1
    assert any("FALLBACK" in n for n in r.notes)
    assert not plan_with_clp(INSTR, w0(), client=ScriptedClient([bad])).fallback


def test_plan_checked_against_the_interpreters_reading():
    instr = "ROV1 to inspect cages 1-3 and dock, ROV2 to inspect remaining"
    r = plan_with_clp(instr, w0(), client=ScriptedClient([valid_w0_plan()]))
    assert not r.valid and "task" in r.report.broken_rules  # the W0 plan ignores the split
    assert r.intent is not None and r.intent.assignment_for("ROV1") is not None


def test_options_are_checked():
    with pytest.raises(ApproachError, match="needs a language model"):
        plan_with_clp(INSTR, w0())
    with pytest.raises(ApproachError, match="repair"):
        plan_with_clp(INSTR, w0(), client=ScriptedClient([]), repair=-1)
    with pytest.raises(ApproachError, match="fallback"):
        plan_with_clp(INSTR, w0(), client=ScriptedClient([]), fallback="magic")


def test_registry_names_every_approach():
    assert set(APPROACHES) == {"exact", "auto", "clp", "hap", "mas", "llm+exact"}
    r = plan_instruction(INSTR, w0(), "clp", client=ScriptedClient([valid_w0_plan()]))
    assert r.valid and r.approach == "clp"
