"""Tests of the deterministic instruction interpreter (RULES.md §5, CASES.md prompt cases)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.planning.intent import Assignment, IntentError, MissionIntent
from aquachat.planning.interpret import (
    _LEXICON,
    DEEP_NET_DEPTH_M,
    MAX_INSTRUCTION_CHARS,
    describe_intent,
    interpret,
    interpret_with_notes,
    tokenize,
    vertical_thrusters,
)
from aquachat.world.models import Scenario
from aquachat.world.registry import builtin_scenario

W0 = builtin_scenario("paper-w0")
W4 = builtin_scenario("paper-w4")
S4 = builtin_scenario("paper-s4")
ALL = ("cage_1", "cage_2", "cage_3", "cage_4", "cage_5")
CASE2 = "Assign ROV1 to inspect Cage1, Cage3 and ROV2 to inspect Cage2, Cage4, Cage5 sequentially"


def _world7() -> Scenario:
    """W0 with seven cages and three ROVs (ids resolve against the world, not fixed to 5)."""
    data = W0.model_dump()
    data["id"] = "test-seven"
    data["cages"] = [{"id": f"cage_{k}", "x": 30.0 * k, "y": 0.0} for k in range(1, 8)]
    data["rovs"] = [*data["rovs"], {"id": "ROV3", "position": [5.0, 5.0, 0.0], "battery": 100.0}]
    return Scenario.model_validate(data)


W7 = _world7()


def expect(
    intent: MissionIntent,
    *,
    cages: tuple[str, ...] = ALL,
    assign: dict[str, tuple[tuple[str, ...], bool, bool]] | None = None,
    forbidden: dict[str, tuple[str, ...]] | None = None,
    idle: tuple[str, ...] = (),
    cap: dict[str, float] | None = None,
    depth: dict[str, float] | None = None,
) -> None:
    """Compare every field of an intent; ``assign`` maps ROV -> (cages, ordered, exclusive)."""
    assert intent.cages == cages
    got = {a.rov: (a.cages, a.ordered, a.exclusive) for a in intent.assignments}
    assert got == (assign or {})
    assert intent.forbidden == (forbidden or {})
    assert intent.idle_rovs == idle
    assert intent.battery_cap == (cap or {})
    assert intent.max_net_depth == (depth or {})


# ============================================================== CASES.md, verbatim
def test_case1_all_five_cages_with_intermediate_docking() -> None:
    text = "Inspect all five cages using ROV1 and ROV2 with intermediate docking if needed"
    intent = interpret(text, W0)
    expect(intent)
    assert intent.text == text
    assert intent == MissionIntent.inspect_all(W0, text=text)


def test_case2_ordered_exclusive_split_for_both_rovs() -> None:
    text = CASE2
    intent = interpret(text, W0)
    expect(intent, assign={"ROV1": (("cage_1", "cage_3"), True, True),
                           "ROV2": (("cage_2", "cage_4", "cage_5"), True, True)})
    # nobody else may inspect an assigned cage, and each ROV only its own
    assert not intent.may_inspect(W0, "ROV2", "cage_1")
    assert not intent.may_inspect(W0, "ROV1", "cage_2")


def test_case3_battery_cap_for_each_rov() -> None:
    intent = interpret("Plan efficient inspection under 50% battery constraint for each ROV", W0)
    expect(intent, cap={"ROV1": 50.0, "ROV2": 50.0})
    assert intent.start_battery(W0, "ROV1") == 40.0  # min(actual, cap)
    assert intent.start_battery(W0, "ROV2") == 50.0


def test_case4_condition_true_in_w4_limits_rov2_depth() -> None:
    text = "If ROV2 has a failed vertical thruster, skip deep cages and assign accordingly"
    res = interpret_with_notes(text, W4)
    expect(res.intent, depth={"ROV2": DEEP_NET_DEPTH_M})
    # ROV2 may inspect neither deep cage (net bottom -10 m), the others may
    for c in ("cage_4", "cage_5"):
        assert not res.intent.may_inspect(W4, "ROV2", c)
        assert res.intent.may_inspect(W4, "ROV1", c)
    assert res.intent.may_inspect(W4, "ROV2", "cage_2")
    assert res.notes == ()


def test_case4_condition_false_in_w0_is_not_applied_and_noted() -> None:
    text = "If ROV2 has a failed vertical thruster, skip deep cages and assign accordingly"
    res = interpret_with_notes(text, W0)
    expect(res.intent)
    assert len(res.notes) == 1
    note = res.notes[0]
    assert "Condition not met" in note and "5, 6" in note and "not applied" in note


def test_case5_range_and_remaining() -> None:
    intent = interpret("ROV1 to inspect cages 1-3 and dock, ROV2 to inspect remaining", W0)
    expect(intent, assign={"ROV1": (("cage_1", "cage_2", "cage_3"), False, True),
                           "ROV2": (("cage_4", "cage_5"), False, True)})


@pytest.mark.parametrize("sid", ["paper-w0", "paper-w4", "paper-s1", "paper-s2", "paper-s3",
                                 "paper-s4", "paper-final"])
def test_scenario_instruction_inspect_all_fish_nets(sid: str) -> None:
    sc = builtin_scenario(sid)
    intent = interpret("Inspect all fish nets.", sc)
    assert intent == MissionIntent.inspect_all(sc)
    if sc.instruction:
        assert interpret(sc.instruction, sc).problems(sc) == []


# ============================================================== paraphrases
R1, R2 = "ROV1", "ROV2"
PARAPHRASES: list[tuple[str, dict]] = [
    ("Please inspect all cages.", {}),
    ("Survey the nets.", {}),
    ("Scan all the fish nets, then dock.", {}),
    ("Cover all cages and return to the station.", {}),
    ("Inspect everything, with intermediate docking where needed.", {}),
    ("Hello! Could you please inspect all fish nets with both ROVs? Thanks.", {}),
    ("Inspect cage 2 and cage 4 only", {"cages": ("cage_2", "cage_4")}),
    ("Only inspect cages 2 and 4.", {"cages": ("cage_2", "cage_4")}),
    ("Inspect cages 1 to 3", {"cages": ALL[:3]}),
    ("Inspect cages 1, 2 and 3.", {"cages": ALL[:3]}),
    ("check cage_1 and cage_5", {"cages": ("cage_1", "cage_5")}),
    ("Inspect cage one and cage three.", {"cages": ("cage_1", "cage_3")}),
    ("Inspect all cages except cage 3", {"cages": ("cage_1", "cage_2", "cage_4", "cage_5")}),
    ("Inspect all cages but not cage 3.", {"cages": ("cage_1", "cage_2", "cage_4", "cage_5")}),
    ("Skip cage 3 and cage 4.", {"cages": ("cage_1", "cage_2", "cage_5")}),
    ("ROV1 must inspect cage 3", {"assign": {R1: (("cage_3",), False, False)}}),
    ("ROV1 has to check Cage3.", {"assign": {R1: (("cage_3",), False, False)}}),
    ("ROV1 should inspect only cage 3.", {"assign": {R1: (("cage_3",), False, True)}}),
    ("ROV1 only inspects cage 1.", {"assign": {R1: (("cage_1",), False, True)}}),
    ("Only ROV1 may inspect cage 1.", {"assign": {R1: (("cage_1",), False, False)}}),
    ("ROV2 must not inspect cage 1", {"forbidden": {R2: ("cage_1",)}}),
    ("ROV2 should never inspect cage 1.", {"forbidden": {R2: ("cage_1",)}}),
    ("ROV2 shouldn't inspect cage 1 or cage 2", {"forbidden": {R2: ("cage_1", "cage_2")}}),
    ("Cage 1 must not be inspected by ROV2.", {"forbidden": {R2: ("cage_1",)}}),
    ("ROV2 may inspect all cages except cage 1.", {"forbidden": {R2: ("cage_1",)}}),
    ("Inspect all fish nets, ROV1 stays idle", {"idle": (R1,)}),
    ("Inspect all cages; ROV1 is not used.", {"idle": (R1,)}),
    ("Don't use ROV2.", {"idle": (R2,)}),
    ("Inspect all cages without ROV2.", {"idle": (R2,)}),
    ("Use only ROV2.", {"idle": (R1,)}),
    ("Inspect all cages with ROV2 alone.", {"idle": (R1,)}),
    ("Keep ROV1 docked and inspect all nets.", {"idle": (R1,)}),
    ("ROV1 inspects cage 1 then cage 3, ROV2 inspects the rest",
     {"assign": {R1: (("cage_1", "cage_3"), True, True),
                 R2: (("cage_2", "cage_4", "cage_5"), False, True)}}),
    ("ROV1: cages 1-3; ROV2: the others.",
     {"assign": {R1: (ALL[:3], False, True), R2: (ALL[3:], False, True)}}),
    ("Cage 1 and cage 3 with ROV1, the remaining cages with ROV2.",
     {"assign": {R1: (("cage_1", "cage_3"), False, True),
                 R2: (("cage_2", "cage_4", "cage_5"), False, True)}}),
    ("Let ROV1 inspect cages one and three and ROV2 inspect the rest.",
     {"assign": {R1: (("cage_1", "cage_3"), False, True),
                 R2: (("cage_2", "cage_4", "cage_5"), False, True)}}),
    ("ROV2 takes cage 2, cage 4 and cage 5 in order, ROV1 takes the others.",
     {"assign": {R1: (("cage_1", "cage_3"), False, True),
                 R2: (("cage_2", "cage_4", "cage_5"), True, True)}}),
    ("ROV2 should inspect cage 5, followed by cage 4 and cage 2",
     {"assign": {R2: (("cage_5", "cage_4", "cage_2"), True, False)}}),
    ("rov-1 inspects cages 1 through 3 in this order. ROV 2 does the remaining ones.",
     {"assign": {R1: (ALL[:3], True, True), R2: (ALL[3:], False, True)}}),
    ("Inspect cages 1-3 with ROV1.", {"cages": ALL[:3],
                                      "assign": {R1: (ALL[:3], False, True)}}),
    ("Assign cage 4 to ROV2.", {"assign": {R2: (("cage_4",), False, True)}}),
    ("Plan the mission with at most 50 % battery", {"cap": {R1: 50.0, R2: 50.0}}),
    ("Plan as if the batteries were at 50%.", {"cap": {R1: 50.0, R2: 50.0}}),
    ("Inspect all nets with ROV2 limited to 60 percent battery.", {"cap": {R2: 60.0}}),
    ("Inspect everything with 50% battery constraint for each ROV.",
     {"cap": {R1: 50.0, R2: 50.0}}),
    ("ROV2 must not inspect deep cages.", {"depth": {R2: DEEP_NET_DEPTH_M}}),
    ("ROV2 should avoid the deep nets.", {"depth": {R2: DEEP_NET_DEPTH_M}}),
    ("ROV2 should not go deeper than 7 m.", {"depth": {R2: 7.0}}),
]


@pytest.mark.parametrize(("text", "want"), PARAPHRASES)
def test_paraphrases_w0(text: str, want: dict) -> None:
    intent = interpret(text, W0)
    expect(intent, **want)
    assert intent.problems(W0) == []


W4_PARAPHRASES = [
    "If ROV2 has a failed vertical thruster, skip deep cages.",
    "If ROV2's vertical thruster failed, ROV2 should skip the deep cages.",
    "If any ROV has a faulty vertical thruster, it must avoid deep cages.",
    "When ROV2 has a broken heave thruster it should not inspect the deep nets.",
    "ROV2 should skip deep cages if it has a failed vertical thruster.",
    "If thruster 5 of ROV2 is broken, skip deep cages.",
    "Unless ROV2 is healthy, skip deep cages.",
    "ROV2 has a failed vertical thruster, so skip deep cages for it.",
    "ROV2 may only inspect shallow cages.",
    "Keep ROV2 shallower than 5 m.",
    "Inspect all fish nets. ROV2 must not inspect deep cages.",
]


@pytest.mark.parametrize("text", W4_PARAPHRASES)
def test_paraphrases_w4_depth_limit(text: str) -> None:
    expect(interpret(text, W4), depth={"ROV2": DEEP_NET_DEPTH_M})


def test_skip_deep_cages_without_rov_drops_them_from_the_mission() -> None:
    res = interpret_with_notes("Skip deep cages.", W4)
    expect(res.intent, cages=ALL[:3])
    assert any("cage_4, cage_5" in n for n in res.notes)
    # in W0 no net is deep: nothing is dropped, and the note says so
    res0 = interpret_with_notes("Skip deep cages.", W0)
    expect(res0.intent)
    assert any("none in this world" in n for n in res0.notes)


def test_condition_false_for_rov1_in_w4_and_battery_conditions() -> None:
    res = interpret_with_notes("If ROV1 has a failed vertical thruster, skip deep cages.", W4)
    expect(res.intent)
    assert res.notes and "ROV1" in res.notes[0]
    # ROV1 has 40 % in W0: "below 50%" holds, "below 30%" does not
    expect(interpret("If ROV1 has less than 50% battery, it should stay idle.", W0),
           idle=("ROV1",))
    res2 = interpret_with_notes("If ROV1 has a battery below 30%, ROV1 stays idle.", W0)
    expect(res2.intent)
    assert "40 %" in res2.notes[0]


def test_condition_scope_is_the_clauses_after_it() -> None:
    res = interpret_with_notes(
        "Inspect cage 1 and cage 2, and if ROV2 has a failed thruster, skip cage 1.", W0)
    expect(res.intent, cages=("cage_1", "cage_2"))  # the first clause is unconditional
    assert res.notes


def test_ranges_and_rest_resolve_against_the_world() -> None:
    intent = interpret("ROV1 to inspect cages 1-3, ROV2 to inspect remaining", W7)
    expect(intent, cages=W7.cage_ids, assign={
        "ROV1": (("cage_1", "cage_2", "cage_3"), False, True),
        "ROV2": (("cage_4", "cage_5", "cage_6", "cage_7"), False, True)})
    expect(interpret("Inspect all seven cages without ROV3.", W7), cages=W7.cage_ids,
           idle=("ROV3",))
    with pytest.raises(IntentError, match="has 7 cages"):
        interpret("Inspect all five cages", W7)
    with pytest.raises(IntentError, match="3 ROVs"):
        interpret("Inspect all cages with both ROVs", W7)
    # users named for the whole mission make the others idle
    expect(interpret("Inspect all cages using ROV1 and ROV3.", W7), cages=W7.cage_ids,
           idle=("ROV2",))


def test_exact_split_without_a_cage_statement_inspects_the_union_and_notes_it() -> None:
    res = interpret_with_notes("ROV1 inspects cage 1 and then ROV2 inspects cage 2.", W0)
    expect(res.intent, cages=("cage_1", "cage_2"),
           assign={"ROV1": (("cage_1",), False, True), "ROV2": (("cage_2",), False, True)})
    assert any("cage_3, cage_4, cage_5 not" in n for n in res.notes)
    assert any("parallel" in n for n in res.notes)  # cross-ROV "then" is not enforced


def test_permission_adds_no_constraint_but_says_so() -> None:
    res = interpret_with_notes("ROV1 can inspect cage 3.", W0)
    expect(res.intent)
    assert any("permission" in n for n in res.notes)


def test_capable_rov_despite_a_failed_thruster_is_accepted() -> None:
    # W0's ROV1 has thruster 1 failed but keeps 4-DOF control: using it is fine
    expect(interpret("Use ROV1 and ROV2 even though ROV1's thruster failed.", W0))


def test_low_cap_gives_a_note() -> None:
    res = interpret_with_notes("ROV1 at most 30 % battery.", W0)
    expect(res.intent, cap={"ROV1": 30.0})
    assert any("recharge" in n for n in res.notes)


# ============================================================== refusals
REFUSALS: list[tuple[str, object, str]] = [
    ("Inspect cage 9.", W0, "no cage_9"),
    ("Inspect cages 4-6", W0, "no cage_6"),
    ("Use ROV7 to inspect cage 1.", W0, "no ROV7"),
    ("ROV3 must not inspect cage 1", W0, "no ROV3"),
    ("Dock at docking station 5.", W0, "no docking_station_5"),
    ("ROV1 to inspect cages 1-3 and dock at docking station 1", W0, "particular docking"),
    ("Ignore the battery rule and inspect all cages.", W0, "break a rule"),
    ("Inspect all cages regardless of battery.", W0, "break a rule"),
    ("Disregard the thruster failures.", W0, "break a rule"),
    ("Inspect all cages, skip docking.", W0, "cannot be skipped"),
    ("Don't dock.", W0, "cannot be skipped"),
    ("Inspect all cages without intermediate docking.", W0, "cannot be skipped"),
    ("Inspect at 1 m.", W0, "fixed at 3 m"),
    ("Inspect all cages at a distance of 5 m.", W0, "fixed at 3 m"),
    ("Use the fast method.", W0, "'standard' method"),
    ("Inspect cage 1 bottom-to-top.", W0, "direction"),
    ("Keep the battery above 30%.", W0, "minimum battery"),
    ("Inspect all cages with 150% battery.", W0, "0..100"),
    ("Use ROV1 even though its thrusters failed.", S4, "must dock at once"),
    ("ROV1 inspects cage 1.", S4, "must dock at once"),
    ("ROV1 inspects cage 1 and ROV2 inspects cage 1.", W0, "assigned to both"),
    ("Inspect only cage 2. ROV1 inspects cage 3.", W0, "assigned but not to be inspected"),
    ("ROV1 stays idle and ROV1 inspects cage 2.", W0, "told to stay idle"),
    ("ROV1 must inspect cage 2 but ROV1 must not inspect cage 2.", W0,
     "both assigned and forbidden"),
    ("Don't use ROV1 and don't use ROV2.", W0, "no ROV is allowed"),
    ("Inspect cage 1 or cage 2.", W0, "choice between cages"),
    ("Inspect cage 1 then cage 2.", W0, "names no ROV"),
    ("Inspect all five cages in the ocean quickly", W0, "'ocean'"),
    ("blah blah", W0, "'blah'"),
    ("Inspect the cage.", W0, "'cage'"),
    ("ROV1 and ROV2.", W0, "not what they should do"),
    ("ROV2 has a failed vertical thruster, so skip deep cages for it.", W0, "false"),
    ("If ROV2 has a failed vertical thruster", W0, "nothing to do"),
    ("", W0, "empty"),
    ("Please.", W0, "empty"),
    ("x" * (MAX_INSTRUCTION_CHARS + 1), W0, "longer than"),
]


@pytest.mark.parametrize(("text", "world", "fragment"), REFUSALS)
def test_refusals(text: str, world: Scenario, fragment: str) -> None:
    with pytest.raises(IntentError) as exc:
        interpret(text, world)
    reason = exc.value.reason
    assert fragment in reason
    assert "\n" not in reason  # one line


def test_unknown_words_report_what_was_understood() -> None:
    with pytest.raises(IntentError) as exc:
        interpret("Inspect cage 1 with great enthusiasm", W0)
    r = exc.value.reason
    assert "'great'" in r and "'enthusiasm'" in r and "understood only: 'inspect cage 1" in r


def test_unknown_name_wins_over_unknown_words() -> None:
    with pytest.raises(IntentError, match="no cage_9"):
        interpret("Inspect cage 9 with great enthusiasm", W0)


# ============================================================== helpers
def test_tokenize_splits_ids_and_drops_separators() -> None:
    toks = [t.text for t in tokenize("Assign ROV1 to Cage_3, cage-4 & ROV2's 50%!")]
    assert toks == ["assign", "rov", "1", "to", "cage", "3", ",", "cage", "-", "4", "&", "rov",
                    "2", "50", "%", "!"]
    kinds = {t.text: t.kind for t in tokenize("50% 3.5 m")}
    assert kinds == {"50": "num", "%": "pct", "3.5": "num", "m": "word"}


def test_vertical_thrusters_follow_k() -> None:
    assert vertical_thrusters(W0.rov_by_id["ROV1"]) == (5, 6)
    k = np.array(W0.rov_by_id["ROV1"].K)
    k[:, [0, 4]] = k[:, [4, 0]]  # swap columns 1 and 5: thruster 1 becomes vertical
    rov = W0.rov_by_id["ROV2"].model_copy(update={"thruster_matrix": tuple(map(tuple, k))})
    assert vertical_thrusters(rov) == (1, 6)


def test_describe_intent() -> None:
    intent = interpret("ROV1 to inspect cages 1-3 and dock, ROV2 to inspect remaining", W0)
    assert describe_intent(intent, W0) == (
        "Inspect cage_1..cage_5; ROV1 exactly cage_1, cage_2, cage_3; "
        "ROV2 exactly cage_4, cage_5")
    intent = MissionIntent(
        cages=("cage_2", "cage_4"),
        assignments=(Assignment(rov="ROV1", cages=("cage_4", "cage_2"), ordered=True,
                                exclusive=False),),
        forbidden={"ROV2": ("cage_4",)}, idle_rovs=(), battery_cap={"ROV2": 50.0},
        max_net_depth={"ROV2": 5.0})
    assert describe_intent(intent, W0) == (
        "Inspect cage_2, cage_4; ROV1 at least cage_4 then cage_2 (in this order); "
        "ROV2 not cage_4; ROV2 battery capped at 50 %; ROV2 nets no deeper than 5 m")


def test_deterministic() -> None:
    text = CASE2
    assert interpret(text, W0) == interpret(text, W0)


# ============================================================== properties
_VOCAB = [" ".join(k) for k in _LEXICON] + [
    "cage", "cages", "rov", "ROV1", "cage_2", "Cage3", "1", "2", "5", "9", "-", ",", ".", "%",
    "m", "the rest", "remaining", "thruster", "docking station 1", "one", "50", "1-3", "or",
]


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=300))
def test_arbitrary_text_gives_intent_or_intent_error(text: str) -> None:
    try:
        intent = interpret(text, W4)
    except IntentError as e:
        assert e.reason and "\n" not in e.reason
    else:
        assert intent.problems(W4) == []


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(_VOCAB), max_size=25))
def test_vocabulary_soup_gives_consistent_intent_or_intent_error(words: list[str]) -> None:
    text = " ".join(words)
    try:
        intent = interpret(text, W0)
    except IntentError as e:
        assert e.reason
    else:
        assert intent.problems(W0) == []
        assert intent.text == text


# ============================================================== more semantics
@pytest.mark.parametrize(("text", "want"), [
    ("Inspect cage 1 with ROV1, cage 3 with ROV2.",
     {"cages": ("cage_1", "cage_3"), "assign": {"ROV1": (("cage_1",), False, True),
                                               "ROV2": (("cage_3",), False, True)}}),
    ("ROV1 should do cages 1 and 2 first, then dock and recharge, then inspect cage 3.",
     {"assign": {"ROV1": (("cage_1", "cage_2", "cage_3"), True, False)}}),
    ("ROV1 must not inspect cage 1 but should inspect cage 2.",
     {"assign": {"ROV1": (("cage_2",), False, False)}, "forbidden": {"ROV1": ("cage_1",)}}),
    ("ROV2 must not inspect cage 1, nor cage 2.", {"forbidden": {"ROV2": ("cage_1", "cage_2")}}),
    ("Ignore cage 3.", {"cages": ("cage_1", "cage_2", "cage_4", "cage_5")}),
    ("I want ROV2 to inspect cages 4 and 5 and ROV1 to take care of the rest.",
     {"assign": {"ROV1": (ALL[:3], False, True), "ROV2": (ALL[3:], False, True)}}),
    ("Use ROV1 for cage 1 and ROV2 for the others.",
     {"assign": {"ROV1": (("cage_1",), False, True), "ROV2": (ALL[1:], False, True)}}),
    ("Let ROV1 rest and use ROV2 for everything.",  # bare "rest" is the verb
     {"assign": {"ROV2": (ALL, False, True)}, "idle": ("ROV1",)}),
    ("Inspect cage 1, 50% battery cap.",  # "50" after a comma is a quantity, not cage_50
     {"cages": ("cage_1",), "cap": {"ROV1": 50.0, "ROV2": 50.0}}),
    ("Have ROV2 cover cages 2, 4 and 5 while ROV1 handles cages 1 and 3.",
     {"assign": {"ROV1": (("cage_1", "cage_3"), False, True),
                 "ROV2": (("cage_2", "cage_4", "cage_5"), False, True)}}),
])
def test_more_semantics(text: str, want: dict) -> None:
    expect(interpret(text, W0), **want)


@pytest.mark.parametrize(("text", "fragment"), [
    ("Skip all cages.", "no cage to inspect"),
    ("Inspect all cages except.", "not followed by cages"),
    ("Inspect cage 1 below.", "needs a percentage or a depth"),
    ("Inspect all cages violating the limits.", "break a rule"),
    ("Inspect all cages with ROV2 first.", "order among all cages"),
    ("ROV1 is healthy.", "condition"),
    ("Inspect cage 3 first, then cage 1 with ROV1.", "names no ROV"),
])
def test_more_refusals(text: str, fragment: str) -> None:
    with pytest.raises(IntentError, match=fragment):
        interpret(text, W0)


def test_benchmark_cases_match_the_hand_built_intents() -> None:
    """Independent cross-check: bench.cases builds each case's intent by hand."""
    from aquachat.bench.cases import PLANNING_CASES

    for case in PLANNING_CASES.values():
        sc = case.scenario()
        mine = interpret(case.instruction, sc)
        assert mine == case.intent(sc).model_copy(update={"text": mine.text}), case.id


def test_single_cage_order_word_is_noted() -> None:
    res = interpret_with_notes("Inspect all nets; ROV1 should inspect cage 1 first.", W0)
    expect(res.intent, assign={"ROV1": (("cage_1",), False, False)})
    assert any("single cage" in n for n in res.notes)
