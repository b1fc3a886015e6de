"""Tests of the plan grammar and the tolerant plan-document reader."""

from __future__ import annotations

import ast
import builtins
import json
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aquachat.bench.cases import paper_example_plan_text
from aquachat.planning.grammar import (
    ActionSyntaxError,
    PlanRead,
    PlanSyntaxError,
    SyntaxIssue,
    dumps_plan,
    format_battery_status,
    format_thruster_status,
    loads_plan,
    parse_action,
    parse_battery_status,
    parse_call,
    parse_plan,
    parse_thruster_status,
    read_plan,
)
from aquachat.planning.plan import DIRECTIONS, InspectNet, MoveTo, Plan, RovPlan, format_action

FAST = settings(max_examples=120, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])

# The paper's Fig. "full-plan", verbatim (shipped as package data).
PAPER_FULL_PLAN = paper_example_plan_text()

T2B, B2T = "top-to-bottom", "bottom-to-top"
PAPER_EXPECTED = Plan({
    "ROV1": RovPlan((
        MoveTo("cage_1", 3.0, 0.0, 0.0),
        InspectNet("cage_1", T2B, "standard", 3.0),
        MoveTo("docking_station_1", 10.0, 0.0, 0.0),
    ), "15%", "Faulty Thrusters: 1"),
    "ROV2": RovPlan((
        MoveTo("cage_2", 17.0, 20.0, 0.0),
        InspectNet("cage_2", T2B, "standard", 3.0),
        MoveTo("cage_3", 17.0, -20.0, 0.0),
        InspectNet("cage_3", B2T, "standard", 3.0),
        MoveTo("cage_4", -17.0, 20.0, 0.0),
        InspectNet("cage_4", T2B, "standard", 3.0),
        MoveTo("cage_5", -17.0, -20.0, 0.0),
        InspectNet("cage_5", B2T, "standard", 3.0),
        MoveTo("docking_station_2", 25.0, 25.0, 0.0),
    ), "0%", "All Thrusters Functional"),
})


# ------------------------------------------------------------------------------------------
# strategies

finite = (st.floats(allow_nan=False, allow_infinity=False)
          | st.integers(-10**6, 10**6).map(float)
          | st.builds(lambda m, e: float(f"{m}e{e}"), st.integers(-999, 999),
                      st.integers(-300, 300)))
targets = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,15}", fullmatch=True)
# format_action escapes quotes, backslashes and newlines, so those round-trip too.
safe_text = st.text(st.characters(blacklist_categories=("Cs", "Cc"))
                    | st.sampled_from(["'", '"', "\\", "\n"]), max_size=16)
move = st.builds(MoveTo, targets, finite, finite, finite)
inspect = st.builds(InspectNet, targets, st.sampled_from(DIRECTIONS) | safe_text,
                    st.just("standard") | safe_text, finite)
actions = move | inspect
rov_plans = st.builds(RovPlan, st.lists(actions, max_size=6).map(tuple),
                      st.none() | st.text(max_size=10), st.none() | st.text(max_size=10))
plans = st.dictionaries(st.text(max_size=8), rov_plans, max_size=4).map(Plan)
json_values = st.recursive(
    st.none() | st.booleans() | st.floats(allow_nan=False) | st.integers() | st.text(),
    lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=6), c, max_size=4),
    max_leaves=20)


# ------------------------------------------------------------------------------------------
# the paper's document


def test_paper_full_plan_parses_into_the_right_objects() -> None:
    read = read_plan(PAPER_FULL_PLAN)
    assert read.issues == []
    assert read.wrapper == "none"
    assert read.plan == PAPER_EXPECTED
    assert list(read.plan) == ["ROV1", "ROV2"]
    assert read.plan.inspected == {"ROV1": ("cage_1",),
                                   "ROV2": ("cage_2", "cage_3", "cage_4", "cage_5")}
    assert parse_plan(json.loads(PAPER_FULL_PLAN)) == PAPER_EXPECTED
    assert loads_plan(PAPER_FULL_PLAN).plan == PAPER_EXPECTED


def test_paper_statuses_parse() -> None:
    assert parse_battery_status("15%") == 15.0
    assert parse_battery_status("0%") == 0.0
    assert parse_thruster_status("Faulty Thrusters: 1") == (1,)
    assert parse_thruster_status("All Thrusters Functional") == ()


def test_fenced_and_prose_wrapped_documents() -> None:
    fenced = f"Sure! Here is the plan.\n```json\n{PAPER_FULL_PLAN}\n```\nLet me know."
    read = read_plan(fenced)
    assert (read.plan, read.issues, read.wrapper) == (PAPER_EXPECTED, [], "fence")
    prose = f"Plan follows {{as asked}}: {PAPER_FULL_PLAN} -- it keeps {{}} rules."
    read = read_plan(prose)
    assert (read.plan, read.issues, read.wrapper) == (PAPER_EXPECTED, [], "prose")
    assert read_plan(PAPER_FULL_PLAN.encode()).plan == PAPER_EXPECTED


# ------------------------------------------------------------------------------------------
# accepted variants of one action

SAME_MOVE = [
    "move_to('cage_1', {'x': 3.0, 'y': 0.0, 'z': 0.0})",
    'move_to("cage_1", {"x": 3, "y": 0, "z": 0})',
    "  move_to ( 'cage_1' ,\n {'z': -0.0, 'x': +3e0, 'y': 0.,} , )  ",
    "move_to('cage_1', {x: 0.3E+1, y: .0, z: 0e5})",
    "move_to('cage_1', x=3, y=0, z=0)",
    "move_to(target='cage_1', z=0, y=0, x=3,)",
    '{"action": "move_to", "target": "cage_1", "x": 3, "y": 0, "z": 0}',
    "{'z': 0, 'y': 0, 'x': 3.0, 'target': 'cage_1', 'action': 'move_to'}",
]


@pytest.mark.parametrize("text", SAME_MOVE)
def test_accepted_move_variants(text: str) -> None:
    a = parse_call(text)
    assert a == MoveTo("cage_1", 3.0, 0.0, 0.0)
    assert all(type(v) is float for v in a.point)


def test_object_form_decoded_and_inspect_variants() -> None:
    want = InspectNet("cage_2", B2T, "standard", 3.0)
    assert parse_action({"action": "inspect_net", "target": "cage_2", "direction": B2T,
                         "method": "standard", "distance": 3}) == want
    assert parse_call("inspect_net(\"cage_2\", direction='bottom-to-top', method='standard', "
                      "distance=3)") == want
    # values are not judged here: the validator reports them
    odd = parse_call("inspect_net('cage_99', {'direction': 'sideways', 'method': 'x', "
                     "'distance': -1.5e-3})")
    assert odd == InspectNet("cage_99", "sideways", "x", -0.0015)


def test_string_escapes() -> None:
    a = parse_call(r"inspect_net('c\'1', {'direction': 'a\"b\\c\u0041', 'method': 's', "
                   r"'distance': 3})")
    assert a == InspectNet("c'1", 'a"b\\cA', "s", 3.0)


# ------------------------------------------------------------------------------------------
# syntax errors: where and what

ERRORS = [
    # (text, column, words the message must contain)
    ("move_to('cage_1', {'x': 1+2, 'y': 0, 'z': 0})", 26, ["expected ',' or '}'"]),
    ("__import__('os').system('x')", 1, ["unknown action '__import__'", "move_to"]),
    ("fly_to('cage_1', {'x': 1, 'y': 0, 'z': 0})", 1, ["unknown action 'fly_to'"]),
    ("1+2", 1, ["expected an action name"]),
    ("move_to('cage_1', {'x': abs(1), 'y': 0, 'z': 0})", 25, ["nested call"]),
    ("move_to('cage_1', {'x': __import__('os'), 'y': 0, 'z': 0})", 25, ["nested call"]),
    ("move_to('c', {'x': nan, 'y': 0, 'z': 0})", 20, ["non-finite"]),
    ("move_to('c', {'x': -Infinity, 'y': 0, 'z': 0})", 20, ["non-finite"]),
    ("move_to('c', {'x': 1e999, 'y': 0, 'z': 0})", 20, ["not finite"]),
    ("move_to('c', {'x': 1, 'y': 0})", 29, ["missing key 'z'"]),
    ("move_to('c', {'x': 1, 'y': 0, 'z': 0, 'w': 2})", 39, ["unknown key 'w'", "x, y, z"]),
    ("move_to('c', {'x': 'one', 'y': 0, 'z': 0})", 20, ["'x' expects a number", "string"]),
    ("move_to('c', {'x': true, 'y': 0, 'z': 0})", 20, ["expected a string or a number"]),
    ("move_to('c', {'x': [1], 'y': 0, 'z': 0})", 20, ["expected a string or a number"]),
    ("move_to('c', {'x': 1, 'x': 2, 'y': 0, 'z': 0})", 23, ["duplicate key 'x'"]),
    ("move_to('c', {'x': 1, 'y': 0, 'z': 0}) junk", 40, ["expected end of action"]),
    ("move_to('c', {'x': 1, 'y': 0, 'z': 0}); import os", 39, ["expected end of action"]),
    ("move_to('c', {'x': 1, 'y': 0, 'z': 0}", 38, ["expected ',' or ')'"]),
    ("move_to(3, {'x': 1, 'y': 0, 'z': 0})", 9, ["target string"]),
    ("move_to('c', 1, 2, 3)", 14, ["parameter object"]),
    ("move_to('c', {'x': 1_0, 'y': 0, 'z': 0})", 20, ["malformed number"]),
    ("move_to('c', {'x': 0x10, 'y': 0, 'z': 0})", 20, ["malformed number"]),
    ("move_to('c', {'x': \u0663, 'y': 0, 'z': 0})", 20, ["unexpected character"]),
    ("move_to('c, {'x': 1})", 15, ["expected ',' or ')'"]),
    ("move_to('c', {'x': 1, 'y': 0, 'z': 0 * 2})", 38, ["unexpected character '*'"]),
    ("inspect_net('c', {'direction': 1, 'method': 's', 'distance': 3})", 32,
     ["'direction' of inspect_net expects a string"]),
    ("inspect_net('c', {'direction': 'top-to-bottom', 'distance': 3})", 62,
     ["missing key 'method'"]),
    ("{'action': 'move_to', 'target': 'c', 'x': '1', 'y': 0, 'z': 0}", 43,
     ["'x' expects a number"]),
    ("{'action': 'exec', 'target': 'c'}", 12, ["'move_to' or 'inspect_net'"]),
    ("move_to('', x=1, y=2, z=3)", 9, ["non-empty"]),
    ("", 1, ["expected an action name", "end of input"]),
]


@pytest.mark.parametrize(("text", "column", "words"), ERRORS)
def test_syntax_errors_name_column_and_expectation(text: str, column: int,
                                                   words: list[str]) -> None:
    with pytest.raises(ActionSyntaxError) as info:
        parse_call(text)
    e = info.value
    assert e.column == column, str(e)
    assert str(e).startswith(f"column {column}: ")
    for w in words:
        assert w in str(e), str(e)


def test_multiline_error_reports_line_and_column() -> None:
    with pytest.raises(ActionSyntaxError, match=r"^line 2, column 24: "):
        parse_call("move_to('c',\n {'x': 1, 'y': 0, 'z': @})")


def test_object_form_errors_from_decoded_objects() -> None:
    with pytest.raises(ActionSyntaxError, match="missing key 'action'"):
        parse_action({"target": "c", "x": 1, "y": 0, "z": 0})
    with pytest.raises(ActionSyntaxError, match="'y' expects a number, found boolean true"):
        parse_action({"action": "move_to", "target": "c", "x": 1, "y": True, "z": 0})
    with pytest.raises(ActionSyntaxError, match="non-finite"):
        parse_action({"action": "move_to", "target": "c", "x": math.inf, "y": 0, "z": 0})
    with pytest.raises(ActionSyntaxError, match="target of move_to must be a string"):
        parse_action({"action": "move_to", "target": 1, "x": 1, "y": 0, "z": 0})
    with pytest.raises(ActionSyntaxError, match="unknown key 'speed'"):
        parse_action({"action": "move_to", "target": "c", "x": 1, "y": 0, "z": 0, "speed": 1})
    with pytest.raises(ActionSyntaxError, match="call string or an object"):
        parse_action(42)  # type: ignore[arg-type]
    with pytest.raises(ActionSyntaxError, match="out of range"):
        parse_action({"action": "move_to", "target": "c", "x": 10**400, "y": 0, "z": 0})


MALICIOUS = [
    "__import__('os').system('x')",
    "move_to('c', {'x': __import__('os').system('rm -rf /'), 'y': 0, 'z': 0})",
    "exec('print(1)')",
    "eval('1')",
    "move_to(*['c'], **{'x': 1, 'y': 0, 'z': 0})",
    "move_to('c', {'x': (lambda: 1)(), 'y': 0, 'z': 0})",
    "move_to('c', {'x': 1, 'y': 0, 'z': 0}).__class__",
    "move_to('c', {'x': 1, 'y': 0, 'z': 0})\nimport os",
    "[move_to('c', {'x': 1, 'y': 0, 'z': 0})]",
    "move_to('c', {'x': 1 if True else 2, 'y': 0, 'z': 0})",
    "move_to(f'{open(\"/etc/passwd\").read()}', x=1, y=0, z=0)",
    "{'action': 'move_to', 'target': __import__('os'), 'x': 1, 'y': 0, 'z': 0}",
]


@pytest.mark.parametrize("text", MALICIOUS)
def test_malicious_inputs_are_syntax_errors(text: str) -> None:
    with pytest.raises(ActionSyntaxError) as info:
        parse_call(text)
    assert info.value.column is not None and info.value.column >= 1
    assert "expected" in str(info.value) or "not allowed" in str(info.value)


def test_no_eval_exec_compile_or_literal_eval(monkeypatch: pytest.MonkeyPatch) -> None:
    def boom(*args: object, **kwargs: object) -> None:
        raise AssertionError("evaluation primitive used")

    for name in ("eval", "exec", "compile"):
        monkeypatch.setattr(builtins, name, boom)
    monkeypatch.setattr(ast, "literal_eval", boom)
    assert read_plan(PAPER_FULL_PLAN).plan == PAPER_EXPECTED
    assert read_plan(dumps_plan(PAPER_EXPECTED, "structured")).plan == PAPER_EXPECTED
    assert read_plan(f"```json\n{PAPER_FULL_PLAN}\n```").plan == PAPER_EXPECTED
    for text in SAME_MOVE:
        assert parse_call(text) == MoveTo("cage_1", 3.0, 0.0, 0.0)
    for text in MALICIOUS + [e[0] for e in ERRORS]:
        with pytest.raises(ActionSyntaxError):
            parse_call(text)
        assert read_plan({"R": {"Plan": [text]}}).issues
    for junk in ["", "{", "[1, 2", "NaN", '{"R": {"Plan": [1, null, {}]}}', b"\x00\xff"]:
        assert read_plan(junk).issues


# ------------------------------------------------------------------------------------------
# round trips


@FAST
@given(actions)
def test_action_call_string_round_trip(a: MoveTo | InspectNet) -> None:
    assert parse_call(format_action(a)) == a


@FAST
@given(plans, st.sampled_from(["paper", "structured"]))
def test_plan_round_trip_is_identity(plan: Plan, form: str) -> None:
    text = dumps_plan(plan, form)  # type: ignore[arg-type]
    read = read_plan(text)
    assert read.issues == []
    assert read.plan == plan
    assert list(read.plan) == list(plan)
    again = read_plan(json.loads(text))
    assert again.plan == plan and again.wrapper == "object"
    assert dumps_plan(read.plan, form) == text  # type: ignore[arg-type]


@FAST
@given(plans.filter(lambda p: any(len(rp) for _, rp in p.items())), st.data())
def test_one_broken_action_keeps_rov_and_other_actions(plan: Plan, data: st.DataObject) -> None:
    doc = plan.to_paper_json()
    rov = data.draw(st.sampled_from([r for r, rp in plan.items() if len(rp)]))
    j = data.draw(st.integers(0, len(plan[rov]) - 1))
    text = doc[rov]["Plan"][j]
    # any proper prefix of a valid action is invalid (the closing bracket is missing)
    doc[rov]["Plan"][j] = text[: data.draw(st.integers(0, len(text) - 1))]
    read = read_plan(doc)
    assert [(i.rov, i.index) for i in read.issues] == [(rov, j)]
    assert list(read.plan) == list(plan)
    kept = plan[rov].actions[:j] + plan[rov].actions[j + 1:]
    assert read.plan[rov].actions == kept
    for other, rp in plan.items():
        if other != rov:
            assert read.plan[other] == rp
    with pytest.raises(PlanSyntaxError) as info:
        parse_plan(doc)
    assert isinstance(info.value, ValueError)
    assert info.value.issues == read.issues
    assert f"{rov} action {j}: " in str(info.value)


# ------------------------------------------------------------------------------------------
# read_plan never raises


def _assert_wellformed(read: PlanRead) -> None:
    assert isinstance(read, PlanRead)
    assert isinstance(read.plan, Plan)
    for i in read.issues:
        assert isinstance(i, SyntaxIssue) and isinstance(i.message, str) and i.message
        assert i.rov is None or i.rov in read.plan.rovs
    if not read.issues:  # a clean read is stable under write/read
        assert read_plan(dumps_plan(read.plan, "structured")).plan == read.plan


@FAST
@given(st.text())
def test_read_plan_never_raises_on_text(text: str) -> None:
    read = read_plan(text)
    _assert_wellformed(read)
    if "{" not in text:
        assert read.issues and read.plan == Plan({})


@FAST
@given(st.binary())
def test_read_plan_never_raises_on_bytes(data: bytes) -> None:
    _assert_wellformed(read_plan(data))


@FAST
@given(json_values)
def test_read_plan_never_raises_on_json_values(value: object) -> None:
    for doc in (value, json.dumps(value)):
        read = read_plan(doc)
        _assert_wellformed(read)
        if not isinstance(value, dict):
            assert len(read.issues) == 1 and read.issues[0].rov is None
            assert read.plan == Plan({})
        else:
            assert list(read.plan) == list(value)  # every ROV key kept, in order
            for rov, entry in value.items():
                if not isinstance(entry, dict) or "Plan" not in entry:
                    assert any(i.rov == rov for i in read.issues)


plan_like = st.dictionaries(
    st.text(max_size=5),
    st.fixed_dictionaries({"Plan": st.lists(st.text(max_size=40) | json_values, max_size=4)},
                          optional={"BatteryStatus": json_values, "ThrusterStatus": json_values,
                                    "Other": json_values}),
    max_size=3)


@FAST
@given(plan_like)
def test_read_plan_never_raises_on_plan_shaped_junk(doc: dict[str, dict[str, object]]) -> None:
    read = read_plan(doc)
    _assert_wellformed(read)
    assert list(read.plan) == list(doc)
    for rov, entry in doc.items():
        bad = {i.index for i in read.issues if i.rov == rov and i.index is not None}
        n_actions = len(entry["Plan"])  # type: ignore[arg-type]
        assert len(read.plan[rov].actions) + len(bad) == n_actions
        assert ("Other" in entry) == any("unknown key 'Other'" in i.message
                                         for i in read.issues if i.rov == rov)


def test_read_plan_never_raises_on_odd_objects() -> None:
    class Weird:
        def __repr__(self) -> str:
            raise RuntimeError("no repr")

    cyclic: list[object] = []
    cyclic.append(cyclic)
    for doc in [None, 3, 2.5, Weird(), {Weird(): 1}, {"R": Weird()}, {"R": {"Plan": cyclic}},
                {"R": {"Plan": [Weird()]}}, "[" * 100_000, "{" * 10_000, object(),
                "x" * 3_000_000, {"R": {"Plan": [], "BatteryStatus": math.nan}}]:
        read = read_plan(doc)
        assert isinstance(read, PlanRead) and read.issues


# ------------------------------------------------------------------------------------------
# document-level rules


def test_document_issues() -> None:
    doc = """{"ROV1": {"Plan": ["move_to('cage_1', {'x': 3.0, 'y': 0.0, 'z': 0.0})",
                          "fly('x')",
                          {"action": "move_to", "target": "d", "x": 1, "y": 0, "z": NaN},
                          "move_to('d', {'x': 1, 'y': 0, 'z': 0})"],
                 "BatteryStatus": 12.5, "ThrusterStatus": 3, "Notes": "hi"},
              "ROV2": 7, "ROV3": {"BatteryStatus": null}, "ROV4": {"Plan": "move_to"}}"""
    read = read_plan(doc)
    assert list(read.plan) == ["ROV1", "ROV2", "ROV3", "ROV4"]
    assert read.plan["ROV1"] == RovPlan((MoveTo("cage_1", 3.0, 0.0, 0.0), MoveTo("d", 1, 0, 0)),
                                        "12.5%", None)
    got = {(i.rov, i.index): i.message for i in read.issues}
    assert "unknown action 'fly'" in got[("ROV1", 1)]
    assert "non-finite" in got[("ROV1", 2)]
    assert read.issues_for("ROV1")[0].message.startswith("unknown key 'Notes'")
    assert any("'ThrusterStatus' must be a string" in i.message for i in read.issues_for("ROV1"))
    assert "found number 7" in read.issues_for("ROV2")[0].message
    assert {i.message.split(" (")[0] for i in read.issues_for("ROV3")} == {
        "missing key 'Plan'", "'BatteryStatus' must be a string like '15%', found null"}
    assert "'Plan' must be a list" in read.issues_for("ROV4")[0].message
    assert read.plan["ROV2"] == read.plan["ROV4"] == RovPlan()
    assert not read.ok and read.to_text().count("\n") == len(read.issues) - 1


def test_duplicate_rov_keys_are_reported() -> None:
    read = read_plan('{"ROV1": {"Plan": []}, "ROV1": {"Plan": []}}')
    assert [i.message for i in read.issues] == [
        "duplicate key 'ROV1' in a JSON object (the last one is kept)"]


def test_non_object_documents() -> None:
    for doc in ["[1, 2]", "42", '"move_to"', "null", "no json here", ""]:
        read = read_plan(doc)
        assert read.plan == Plan({}) and len(read.issues) == 1
        assert read.issues[0].rov is None
    assert "Expecting" in read_plan("{'ROV1': 1").issues[0].message  # the decoder's own hint


def test_dumps_plan_forms() -> None:
    paper = json.loads(dumps_plan(PAPER_EXPECTED))
    assert paper["ROV1"]["Plan"][0] == "move_to('cage_1', {'x': 3.0, 'y': 0.0, 'z': 0.0})"
    structured = json.loads(dumps_plan(PAPER_EXPECTED, "structured", indent=None))
    assert structured["ROV2"]["Plan"][1] == {"action": "inspect_net", "target": "cage_2",
                                             "direction": T2B, "method": "standard",
                                             "distance": 3.0}
    with pytest.raises(ValueError, match="form must be 'paper' or 'structured', got 'yaml'"):
        dumps_plan(PAPER_EXPECTED, "yaml")  # type: ignore[arg-type]


# ------------------------------------------------------------------------------------------
# status strings


@pytest.mark.parametrize(("text", "value"), [
    ("15%", 15.0), ("15 %", 15.0), ("15.0%", 15.0), ("0%", 0.0), ("12.5%", 12.5),
    ("Final battery: 75.00%", 75.0), ("40 percent", 40.0), ("60", 60.0), (" 7.5 ", 7.5),
    ("full", None), ("100% then 75%", None), ("", None), (None, None), (True, None),
    ("\u0663%", None),
])
def test_parse_battery_status(text: object, value: float | None) -> None:
    assert parse_battery_status(text) == value


@pytest.mark.parametrize(("text", "value"), [
    ("Faulty Thrusters: 1, 2", (1, 2)), ("All Thrusters Functional", ()),
    ("Faulty Thruster: 1", (1,)), ("Thrusters 2 and 5 faulty", (2, 5)),
    ("Thruster 3 failed", (3,)), ("Faulty thrusters: 4-6", (4, 5, 6)),
    ("No faulty thrusters", ()), ("Faulty Thrusters: None", ()), ("all thrusters ok", ()),
    ("All functional except thruster 3", (3,)), ("Faulty Thrusters: 2, 1, 2", (1, 2)),
    ("1, 2", None), ("thrusters", None), ("Faulty thrusters", None), (5, None),
    ("Faulty Thrusters: \u0663", None),  # non-ASCII digits are not thruster numbers
])
def test_parse_thruster_status(text: object, value: tuple[int, ...] | None) -> None:
    assert parse_thruster_status(text) == value


def test_format_statuses() -> None:
    assert format_battery_status(75) == "75%"
    assert format_battery_status(12.5) == "12.5%"
    assert format_battery_status(33.333333) == "33.33%"
    assert format_battery_status(-0.001) == "0%"
    assert format_thruster_status([]) == "All Thrusters Functional"
    assert format_thruster_status((2, 1, 2)) == "Faulty Thrusters: 1, 2"
    with pytest.raises(ValueError, match="battery level .* got nan"):
        format_battery_status(math.nan)
    with pytest.raises(ValueError, match="integer >= 1, got 0"):
        format_thruster_status([0])
    with pytest.raises(ValueError, match="integer >= 1, got 1.5"):
        format_thruster_status([1.5])  # type: ignore[list-item]


@FAST
@given(st.floats(-1e6, 1e6))
def test_battery_status_round_trip(level: float) -> None:
    assert parse_battery_status(format_battery_status(level)) == round(level, 2)


@FAST
@given(st.lists(st.integers(1, 64), max_size=8))
def test_thruster_status_round_trip(failed: list[int]) -> None:
    assert parse_thruster_status(format_thruster_status(failed)) == tuple(sorted(set(failed)))
