"""HAP: proposals shown to an operator until they approve a valid plan or the round limit."""

from __future__ import annotations

import io
from dataclasses import dataclass, field

from scripted_llm import ScriptedClient, valid_w0_plan, w0

from aquachat.approaches import (
    OperatorDecision,
    PlanReview,
    SimulatedOperator,
    TerminalOperator,
    plan_with_hap,
)
from aquachat.bench.cases import paper_example_plan_text

INSTR = "Inspect all fish nets."


@dataclass
class ScriptedOperator:
    decisions: list[OperatorDecision]
    seen: list[PlanReview] = field(default_factory=list)

    def review(self, review: PlanReview) -> OperatorDecision:
        self.seen.append(review)
        return self.decisions[len(self.seen) - 1]


def test_stops_on_approval_of_a_valid_plan():
    r = plan_with_hap(INSTR, w0(), client=ScriptedClient([valid_w0_plan()]))
    assert r.valid and r.accepted and (r.calls, r.rounds) == (1, 1)
    assert any("approved the plan of round 1" in n for n in r.notes)


def test_simulated_operator_answers_with_the_validator_findings():
    client = ScriptedClient([paper_example_plan_text(), valid_w0_plan()])
    r = plan_with_hap(INSTR, w0(), client=client, operator=SimulatedOperator())
    assert r.valid and (r.calls, r.rounds) == (2, 2)
    assert "The operator reviewed it and says" in client.last_user(1)
    assert "Battery constraint violated" in client.last_user(1)
    assert r.exchanges[1]["purpose"] == "refine"


def test_round_limit_is_honoured():
    bad = paper_example_plan_text()
    r = plan_with_hap(INSTR, w0(), client=ScriptedClient([bad] * 3), max_rounds=3)
    assert not r.valid and (r.calls, r.rounds) == (3, 3)
    assert any("round limit reached (3)" in n for n in r.notes)


def test_approving_an_invalid_plan_is_not_accepted():
    op = ScriptedOperator([OperatorDecision("approve"), OperatorDecision("approve")])
    client = ScriptedClient([paper_example_plan_text(), valid_w0_plan()])
    r = plan_with_hap(INSTR, w0(), client=client, operator=op)
    assert r.valid and r.calls == 2
    assert "Battery constraint violated" in client.last_user(1)
    assert any("approved a plan the validator rejects" in n for n in r.notes)


def test_operator_feedback_reaches_the_model_and_stop_is_never_valid():
    op = ScriptedOperator([OperatorDecision("revise", "Use ROV2 for cage_5."),
                           OperatorDecision("stop")])
    client = ScriptedClient([valid_w0_plan(), valid_w0_plan()])
    r = plan_with_hap(INSTR, w0(), client=client, operator=op)
    assert "Use ROV2 for cage_5." in client.last_user(1)
    assert r.report is not None and r.report.valid and not r.accepted and not r.valid
    assert op.seen[0].table.startswith("ROV") and "inspect_net" in op.seen[0].table


def test_unreadable_replies_are_shown_with_their_findings():
    op = ScriptedOperator([OperatorDecision("approve"), OperatorDecision("approve")])
    client = ScriptedClient(["I cannot do that.", valid_w0_plan()])
    r = plan_with_hap(INSTR, w0(), client=client, operator=op)
    assert op.seen[0].plan is None and not op.seen[0].report.valid and op.seen[0].table == ""
    assert r.valid and "not valid JSON" in client.last_user(1)


def test_figure_callback_path_is_shown():
    drawn = []

    def figure(plan, scenario, rnd):
        drawn.append(rnd)
        return f"/tmp/plan_round_{rnd}.png"

    op = ScriptedOperator([OperatorDecision("approve")])
    plan_with_hap(INSTR, w0(), client=ScriptedClient([valid_w0_plan()]), operator=op,
                  figure=figure)
    assert drawn == [1] and op.seen[0].figure == "/tmp/plan_round_1.png"


def test_terminal_operator_reads_feedback_then_approval():
    out = io.StringIO()
    op = TerminalOperator(stdin=io.StringIO("dock ROV1 earlier\n\n"), stdout=out)
    client = ScriptedClient([paper_example_plan_text(), valid_w0_plan()])
    r = plan_with_hap(INSTR, w0(), client=client, operator=op)
    assert r.valid and "dock ROV1 earlier" in client.last_user(1)
    text = out.getvalue()
    assert "HAP round 1" in text and "ROV2 plan is NOT valid!" in text and "Approve" in text
    eof = TerminalOperator(stdin=io.StringIO(""), stdout=io.StringIO())
    r2 = plan_with_hap(INSTR, w0(), client=ScriptedClient([valid_w0_plan()]), operator=eof)
    assert not r2.valid and r2.calls == 1
