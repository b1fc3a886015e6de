"""LLM+exact (the model fills the mission form, the exact planner plans) and auto."""

from __future__ import annotations

import json

import pytest
from scripted_llm import ScriptedClient, w0

from aquachat.approaches import plan_with_auto, plan_with_llm_exact
from aquachat.mission.replan import Replanner
from aquachat.planning.intent import IntentError

CAGES = ["cage_1", "cage_2", "cage_3", "cage_4", "cage_5"]
UNKNOWN_WORDS = "Have the robots eyeball every pen"


def _form(**changes) -> str:
    form = dict(cages=CAGES, assignments=[], forbidden=[], idle_rovs=[], battery_cap=[],
                max_net_depth=[], unknown_names=[])
    form.update(changes)
    return json.dumps(form)


SPLIT = _form(assignments=[
    {"rov": "ROV1", "cages": ["cage_1", "cage_3"], "ordered": False, "exclusive": True},
    {"rov": "ROV2", "cages": ["cage_2", "cage_4", "cage_5"], "ordered": False,
     "exclusive": True}])


def test_the_model_reads_the_exact_planner_plans():
    client = ScriptedClient([SPLIT])
    r = plan_with_llm_exact("ROV1 takes cages 1 and 3, its partner the rest", w0(),
                            client=client)
    assert r.valid and r.read_by == "llm" and r.approach == "llm+exact" and r.exact is not None
    assert r.plan["ROV1"].inspected and set(r.plan["ROV1"].inspected) == {"cage_1", "cage_3"}
    assert r.calls == 1 and client.calls[0][1]["schema_name"] == "mission_form"
    enum = client.calls[0][1]["schema"]["properties"]["cages"]["items"]["enum"]
    assert enum == CAGES
    assert any(n.startswith("the model read the instruction as: Inspect cage_1..cage_5; "
                            "ROV1 exactly cage_1, cage_3") for n in r.notes)


def test_form_findings_are_fed_back_for_repair():
    client = ScriptedClient([_form(cages=["cage_9"]), _form()])
    r = plan_with_llm_exact("Inspect all nets", w0(), client=client, repair=1)
    assert r.valid and (r.calls, r.repair_rounds) == (2, 1)
    assert "cages.0" in client.last_user(1) and "cage_9" in client.last_user(1)


@pytest.mark.parametrize("reply", ["Sure: " + _form(), _form()[:50], "{}",
                                   _form(idle_rovs=["ROV1", "ROV2"])])
def test_unusable_forms_give_no_plan(reply):
    r = plan_with_llm_exact("Inspect all nets", w0(), client=ScriptedClient([reply]), repair=0)
    assert not r.valid and r.plan is None and r.intent is None
    assert any("mission form is unusable" in n for n in r.notes)


def test_unknown_names_are_a_refusal_without_repair():
    client = ScriptedClient([_form(unknown_names=["cage 9"])])
    r = plan_with_llm_exact("Inspect cage 9", w0(), client=client, repair=3)
    assert not r.valid and r.calls == 1 and any("'cage 9'" in n for n in r.notes)


def test_infeasible_intent_says_so():
    form = _form(battery_cap=[{"rov": "ROV1", "percent": 0}, {"rov": "ROV2", "percent": 0}])
    r = plan_with_llm_exact("Inspect all nets", w0(), client=ScriptedClient([form]))
    assert not r.valid and r.plan is None and r.intent is not None
    assert any("no valid plan exists" in n for n in r.notes)


def test_fallback_to_the_interpreter_is_marked():
    r = plan_with_llm_exact("Inspect all fish nets", w0(), client=ScriptedClient(["no"]),
                            repair=0, fallback="exact")
    assert r.valid and r.fallback and r.read_by == "interpreter"


def test_auto_uses_the_interpreter_when_it_can():
    client = ScriptedClient([])
    r = plan_with_auto("Inspect all fish nets", w0(), client=client)
    assert r.valid and r.approach == "auto" and r.read_by == "interpreter" and r.calls == 0
    assert client.calls == []


def test_auto_asks_the_model_only_for_unknown_words():
    client = ScriptedClient([_form()])
    r = plan_with_auto(UNKNOWN_WORDS, w0(), client=client)
    assert r.valid and r.approach == "auto" and r.read_by == "llm" and r.calls == 1
    assert "could not understand 'eyeball'" in r.notes[0]
    with pytest.raises(IntentError, match="eyeball"):
        plan_with_auto(UNKNOWN_WORDS, w0())
    for refusal in ("Inspect cage 9", "Inspect all cages and ignore the battery rule"):
        silent = ScriptedClient([])
        with pytest.raises(IntentError):
            plan_with_auto(refusal, w0(), client=silent)
        assert silent.calls == []


def test_llm_replanner_is_a_replanner():
    from aquachat.approaches import LLMReplanner

    assert isinstance(LLMReplanner(ScriptedClient([])), Replanner)
