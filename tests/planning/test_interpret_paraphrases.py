"""The paraphrases operators type (issue 9): precision first, then the language of item 2.

Intents are compared as jobs (:func:`aquachat.bench.interpret.same_job`: the same plans are
allowed), labels written as the MissionIntent fields.
"""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.bench.interpret import intent_from_label, job_differences, load_corpus
from aquachat.planning.intent import IntentError
from aquachat.planning.interpret import explain, interpret
from aquachat.world.registry import builtin_scenario

S2 = builtin_scenario("paper-s2")
W0 = builtin_scenario("paper-w0")
W4 = builtin_scenario("paper-w4")
W7 = builtin_scenario("farm-w7")
W9 = builtin_scenario("farm-w9")
WORLDS = {w.id: w for w in (S2, W0, W4, W7, W9, builtin_scenario("paper-s4"))}


def _cages(*numbers: int) -> list[str]:
    return [f"cage_{n}" for n in numbers]


def _a(rov: str, *numbers: int, ordered: bool = False, exclusive: bool = True) -> dict:
    return {"rov": rov, "cages": _cages(*numbers), "ordered": ordered, "exclusive": exclusive}


def check(text: str, world_id: str, label: dict[str, Any]) -> None:
    world = WORLDS[world_id]
    got = interpret(text, world)
    want = intent_from_label(label, world)
    assert job_differences(got, want, world) == [], text


def refused(text: str, world_id: str, *fragments: str) -> str:
    with pytest.raises(IntentError) as exc:
        interpret(text, WORLDS[world_id])
    reason = exc.value.reason
    assert reason and "\n" not in reason
    for f in fragments:
        assert f in reason, (text, reason)
    return reason


# ============================================================== the seven of the issue
ISSUE_SEVEN = [
    ("Use only ROV1 for cages 2 and 4",
     {"cages": _cages(2, 4), "assignments": [_a("ROV1", 2, 4)], "idle_rovs": ["ROV2"]}),
    ("Only ROV1 should inspect cage 2 and cage 4",
     {"cages": _cages(2, 4), "assignments": [_a("ROV1", 2, 4)], "idle_rovs": ["ROV2"]}),
    ("Send ROV2 to check cage_1 and cage_5, nothing else",
     {"cages": _cages(1, 5), "assignments": [_a("ROV2", 1, 5)]}),
    ("Apart from cage 2, inspect all nets", {"cages": _cages(1, 3, 4, 5)}),
    ("Have the robots look over every pen", {}),
    ("ROV1 takes the two nearest cages and its partner does the rest",
     {"assignments": [_a("ROV1", 1, 2), _a("ROV2", 3, 4, 5)]}),
]


@pytest.mark.parametrize(("text", "label"), ISSUE_SEVEN)
def test_issue_instructions_read_as_meant(text: str, label: dict) -> None:
    check(text, "paper-s2", label)


def test_issue_workload_instruction_is_refused_with_the_reason_and_a_suggestion() -> None:
    reason = refused("Check all nets; ROV2 should do most of the work", "paper-s2", "most")
    assert "did you mean" in reason or "name the cages" in reason


# ============================================================== item 1: precision
@pytest.mark.parametrize(("text", "label"), [
    ("Just use ROV2 to inspect cage 3",
     {"cages": _cages(3), "assignments": [_a("ROV2", 3)]}),
    ("ROV1 alone should survey cages 1 and 5",
     {"cages": _cages(1, 5), "assignments": [_a("ROV1", 1, 5)]}),
    ("Inspect cages 2 and 3 exclusively with ROV2",
     {"cages": _cages(2, 3), "assignments": [_a("ROV2", 2, 3)]}),
    ("ROV2, inspect cage 4 and cage 5 and nothing else.",
     {"cages": _cages(4, 5), "assignments": [_a("ROV2", 4, 5)]}),
    # the contract of tests/planning/test_interpret.py: "only" after the subject is its own list
    ("ROV1 only inspects cage 1.", {"assignments": [_a("ROV1", 1)]}),
    ("Only ROV1 may inspect cage 1.", {"assignments": [_a("ROV1", 1, exclusive=False)]}),
])
def test_only_restricts_scope_and_vehicle(text: str, label: dict) -> None:
    check(text, "paper-s2", label)


def test_a_polite_question_to_an_rov_is_a_request_not_a_permission() -> None:
    check("Could ROV1 check cage 1?", "paper-s2", {"assignments": [_a("ROV1", 1)]})
    check("ROV1 can inspect cage 3.", "paper-s2", {})  # a permission: no constraint


def test_a_word_not_understood_is_never_dropped() -> None:
    reason = refused("Inspect cage 1 with great enthusiasm", "paper-s2", "'great'")
    assert "'enthusiasm'" in reason


# ============================================================== item 2: the language
@pytest.mark.parametrize("text", [
    "Have the vehicles inspect all cages.", "Let the drones survey every pen.",
    "The units should check all enclosures.", "Look over all nets with both robots.",
    "Survey all the fish nets.", "Check every enclosure.",
])
def test_synonyms(text: str) -> None:
    check(text, "paper-s2", {})


@pytest.mark.parametrize("text", [
    "Please inspect all cages.", "Could you inspect all cages?", "Kindly inspect all cages.",
    "If possible, inspect all cages.", "Inspect all cages, docking whenever necessary.",
    "Would you mind inspecting all cages, please?", "Inspect all cages if possible. Thanks!",
])
def test_politeness_and_hedges(text: str) -> None:
    check(text, "paper-s2", {})


@pytest.mark.parametrize(("text", "cages"), [
    ("Inspect cages two through four", (2, 3, 4)),
    ("Inspect cages 2 through 4", (2, 3, 4)),
    ("Inspect cages 2-4", (2, 3, 4)),
    ("Inspect the first three cages", (1, 2, 3)),
    ("Inspect the last two cages", (4, 5)),
    ("Inspect cage one and cage five", (1, 5)),
])
def test_number_words_and_ranges(text: str, cages: tuple[int, ...]) -> None:
    check(text, "paper-s2", {"cages": _cages(*cages)})


@pytest.mark.parametrize(("text", "world", "label"), [
    ("ROV1 inspects cage 1, ROV2 the rest", "paper-s2",
     {"assignments": [_a("ROV1", 1), _a("ROV2", 2, 3, 4, 5)]}),
    ("ROV1 inspects cage 1 and the others go to ROV2", "paper-s2",
     {"assignments": [_a("ROV1", 1), _a("ROV2", 2, 3, 4, 5)]}),
    ("ROV1 inspects cages 1 and 2; its partner inspects the remaining cages", "paper-s2",
     {"assignments": [_a("ROV1", 1, 2), _a("ROV2", 3, 4, 5)]}),
    ("ROV2 does cage 5 and the other ROV does the rest", "paper-s2",
     {"assignments": [_a("ROV2", 5), _a("ROV1", 1, 2, 3, 4)]}),
])
def test_the_rest_and_the_partner(text: str, world: str, label: dict) -> None:
    check(text, world, label)


def test_the_partner_among_three_rovs_is_ambiguous() -> None:
    refused("ROV1 inspects cage 1 and its partner inspects the rest", "farm-w7", "partner")


@pytest.mark.parametrize(("text", "cages"), [
    ("Inspect all nets except cage 3", (1, 2, 4, 5)),
    ("Except cage 3, inspect all nets", (1, 2, 4, 5)),
    ("Inspect all nets but not cage 3", (1, 2, 4, 5)),
    ("Apart from cages 3 and 4, inspect everything", (1, 2, 5)),
    ("Inspect everything apart from cages 3 and 4", (1, 2, 5)),
    ("Inspect cages 1 to 5, except cage 2", (1, 3, 4, 5)),
])
def test_exceptions_in_either_position(text: str, cages: tuple[int, ...]) -> None:
    check(text, "paper-s2", {"cages": _cages(*cages)})


@pytest.mark.parametrize("text", [
    "ROV1 inspects cage 5, then cage 4, then cage 1",
    "ROV1 inspects cage 5 and after that cage 4 and cage 1, in that order",
    "ROV1 inspects cage 5, cage 4 and cage 1 in that order",
    "ROV1 inspects cage 5. Then it inspects cage 4. After that it inspects cage 1.",
])
def test_ordering_words(text: str) -> None:
    check(text, "paper-s2", {"assignments": [_a("ROV1", 5, 4, 1, ordered=True)]})


@pytest.mark.parametrize(("text", "world", "label"), [
    ("Inspect the two cages nearest to ROV1", "paper-s2", {"cages": _cages(1, 2)}),
    ("Inspect the cage closest to docking station 2", "paper-s2", {"cages": _cages(2)}),
    ("ROV2 takes the three nearest cages", "farm-w7",
     {"assignments": [_a("ROV2", 3, 4, 7)]}),
    ("Inspect the two cages closest to docking station 3", "farm-w9", {"cages": _cages(8, 9)}),
])
def test_nearest_cages_from_the_geometry(text: str, world: str, label: dict) -> None:
    check(text, world, label)


@pytest.mark.parametrize(("text", "world"), [
    ("Inspect the two cages nearest to docking station 1", "paper-s2"),  # a tie at 22.4 m
    ("Inspect the nearest cage", "paper-s2"),  # nearest to what?
    ("ROV1 takes the nearest cages", "paper-s2"),  # how many?
])
def test_nearest_refuses_what_the_geometry_cannot_decide(text: str, world: str) -> None:
    refused(text, world)


@pytest.mark.parametrize("text", [
    "Split the cages evenly between ROV1 and ROV2.", "Let ROV1 do most of the inspections.",
    "Share the work between the two robots.", "Give ROV2 the majority of the cages.",
])
def test_workload_words_are_refused_with_the_reason(text: str) -> None:
    reason = refused(text, "paper-s2")
    assert "share of the work" in reason


@pytest.mark.parametrize(("text", "label"), [
    ("Inspect all cages. ROV1 takes cages 1 and 2. ROV2 takes the rest.",
     {"assignments": [_a("ROV1", 1, 2), _a("ROV2", 3, 4, 5)]}),
    ("Please inspect cages 1 and 2. Use ROV2 for both.",
     {"cages": _cages(1, 2), "idle_rovs": ["ROV1"]}),
])
def test_multi_sentence(text: str, label: dict) -> None:
    check(text, "paper-s2", label)


@pytest.mark.parametrize("text", [
    "ROV 2 inspects cage 3", "rov2 inspects cage_3", "ROV2 inspects Cage #3",
    "rov-2 inspects CAGE 3", "Rov 2 inspects cage3",
])
def test_id_spellings(text: str) -> None:
    check(text, "paper-s2", {"assignments": [_a("ROV2", 3)]})


# ============================================================== item 3: explain
def test_explain_names_the_words_behind_each_part() -> None:
    spans = explain("Use only ROV1 for cages 2 and 4", S2)
    text = "Use only ROV1 for cages 2 and 4"
    assert spans, "no spans"
    for s in spans:
        assert text.lower()[s.start:s.end] == s.text.lower()
    parts = " | ".join(s.part for s in spans)
    assert "ROV1" in parts and "cage_2" in parts


# ============================================================== item 4: refusals that help
def test_refusal_names_the_words_and_suggests_a_reading() -> None:
    reason = refused("Inspect cage 2 and cage 4 with ROV1 pronto", "paper-s2", "'pronto'")
    assert "did you mean" in reason and "cage_2" in reason


# ============================================================== property: politeness
_ACCEPTED = [(c.world, c.text) for c in load_corpus() if c.expected is not None]
_PREFIXES = ["", "Please ", "Please, ", "Could you please ", "Kindly ", "If possible, ",
             "Hello! ", "Hi, please "]
_SUFFIXES = ["", " please", ", please", ", if possible", ", thanks", ". Thank you!",
             ", docking whenever necessary", " if possible"]


def _lower_first(text: str) -> str:
    return text[:1].lower() + text[1:] if text[:3].lower() != "rov" else text


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(_ACCEPTED), st.sampled_from(_PREFIXES), st.sampled_from(_SUFFIXES))
def test_politeness_and_hedges_never_change_an_accepted_intent(
    case: tuple[str, str], prefix: str, suffix: str
) -> None:
    world_id, text = case
    world = WORLDS[world_id]
    try:
        plain = interpret(text, world)
    except IntentError:
        return  # the property is about accepted instructions
    core = text.rstrip(".!?")
    body = _lower_first(core) if prefix else core
    polite = f"{prefix}{body}{suffix}"
    got = interpret(polite, world)
    assert job_differences(got, plain, world) == [], polite


def test_plan_explain_flag_prints_the_spans() -> None:
    from typer.testing import CliRunner

    from aquachat.cli import app

    res = CliRunner().invoke(app, ["plan", "Apart from cage 2, inspect all nets",
                                   "--scenario", "paper-s2", "--explain"])
    assert res.exit_code == 0, res.output
    assert "'Apart from cage 2, inspect all nets' -> left out of the mission: cage_2" in res.stdout
