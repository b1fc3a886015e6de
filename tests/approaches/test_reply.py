"""Model replies are read strictly: one JSON object, parsed by the grammar, never evaluated."""

from __future__ import annotations

import json

import pytest
from scripted_llm import valid_w0_plan, w0

from aquachat.llm.reply import (
    feedback_text,
    intent_form_schema,
    judge_plan_reply,
    read_agent_reply,
    read_intent_reply,
    read_plan_reply,
)

CAGES = ["cage_1", "cage_2", "cage_3", "cage_4", "cage_5"]


def _form(**changes):
    form = dict(cages=CAGES, assignments=[], forbidden=[], idle_rovs=[], battery_cap=[],
                max_net_depth=[], unknown_names=[])
    form.update(changes)
    return json.dumps(form)


def test_a_valid_plan_reply_is_valid():
    reply, report = judge_plan_reply(valid_w0_plan(), w0())
    assert reply.ok and report is not None and report.valid


HALLUCINATIONS = {
    "unknown function": (lambda t: t.replace("inspect_net('cage_2'", "rotate_to('cage_2'"),
                         "syntax", "unknown action 'rotate_to'"),
    "unknown cage": (lambda t: t.replace("'cage_2'", "'cage_9'"), "syntax", "cage_9"),
    "unknown station": (lambda t: t.replace("docking_station_2", "docking_station_7"), "syntax",
                        "docking_station_7"),
    "code in a string": (lambda t: t.replace("move_to('cage_2'", "__import__('os').system('x')"
                                             " or move_to('cage_2'"), "syntax", "__import__"),
    "wrong keys": (lambda t: t.replace('"Plan"', '"Actions"'), "syntax", "Actions"),
    "unknown ROV": (lambda t: t.replace('"ROV2"', '"ROV7"'), "syntax", "ROV7"),
}


@pytest.mark.parametrize("name", sorted(HALLUCINATIONS))
def test_hallucinated_content_is_an_error_finding(name):
    edit, rule, needle = HALLUCINATIONS[name]
    reply, report = judge_plan_reply(edit(valid_w0_plan()), w0())
    assert report is not None and not report.valid
    assert rule in report.broken_rules
    assert any(needle in f.message or needle in str(f.measured) for f in report.errors)
    assert needle in feedback_text(report.findings)


@pytest.mark.parametrize("wrap", ["Here is the plan:\n{}\nHope this helps!",
                                  "```json\n{}\n```"])
def test_prose_or_fence_around_json_is_rejected_but_read(wrap):
    reply, report = judge_plan_reply(wrap.format(valid_w0_plan()), w0())
    assert not reply.ok and reply.plan is not None
    assert report is not None and not report.valid and report.broken_rules == ("reply",)
    assert "as the JSON object only" in reply.findings[0].message


@pytest.mark.parametrize("text, needle", [
    ("", "empty"), ("   ", "empty"), ("[1, 2]", "JSON list"), ("not json at all", "not valid"),
    ('{"ROV1": {"Plan": [NaN]}}', "not valid JSON"), ("x" * 300_000, "more than"),
])
def test_unreadable_replies_hold_no_plan(text, needle):
    reply, report = judge_plan_reply(text, w0())
    assert reply.plan is None and report is None
    assert needle in reply.findings[0].message


def test_truncated_json_is_named_as_truncated():
    text = valid_w0_plan()[:200]
    assert "truncated" in read_plan_reply(text).findings[0].message
    cut = read_plan_reply(text, finish_reason="length").findings[0].message
    assert "truncated at the token limit" in cut


def test_a_reply_cut_at_the_token_limit_is_named_as_cut_not_as_text_around_json():
    # a cut mission form whose inner assignment object is complete (Gemma 3 270M, 96 tokens)
    text = ('{ "cages": ["cage_1", "cage_2"], "assignments": [ {"rov": "ROV1", "cages": '
            '["cage_1"], "ordered": false, "exclusive": true}, {"rov": "ROV2", "cages": ["cage')
    cut = read_plan_reply(text, finish_reason="length").findings[0].message
    assert "truncated at the token limit" in cut and "text around" not in cut


def test_intent_form_enums_are_the_world_ids():
    schema = intent_form_schema(w0())
    assert schema["properties"]["cages"]["items"]["enum"] == CAGES
    assert schema["additionalProperties"] is False


def test_intent_reply_reads_a_form():
    text = _form(assignments=[{"rov": "ROV1", "cages": ["cage_1"], "ordered": False,
                               "exclusive": True}], battery_cap=[{"rov": "ROV2", "percent": 50}])
    read = read_intent_reply(text, w0(), "instr")
    assert read.ok and read.intent is not None and read.intent.text == "instr"
    assert read.intent.assignment_for("ROV1").cages == ("cage_1",)
    assert read.intent.battery_cap == {"ROV2": 50.0}


@pytest.mark.parametrize("text, needle", [
    (_form(cages=["cage_1", "cage_9"]), "cages.1"),
    (_form(extra=1), "extra"),
    (_form(idle_rovs=["ROV1", "ROV2"]), "no ROV is allowed"),
    ("Sure! " + _form(), "text around"),
    (_form()[:40], "truncated"),
])
def test_bad_intent_forms_are_findings(text, needle):
    read = read_intent_reply(text, w0())
    assert read.intent is None and any(needle in f.message for f in read.findings)


def test_intent_reply_with_unknown_names_is_a_refusal():
    read = read_intent_reply(_form(unknown_names=["cage 9"]), w0())
    assert read.intent is None and read.unknown_names == ("cage 9",)


def test_agent_verdicts():
    v, f = read_agent_reply('{"decision": "reject", "reasons": ["battery"]}')
    assert v is not None and v.decision == "reject" and not f
    for bad in ('{"decision": "maybe", "reasons": []}', "I accept", '{"decision": "accept"}'):
        v, f = read_agent_reply(bad)
        assert v is None and f
