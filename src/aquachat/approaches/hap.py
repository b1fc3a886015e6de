"""HAP, the paper's Human-in-the-Loop Adaptive Planner.

The model proposes a plan (the paper's prompt, as CLP); the validator's findings and a plan table
(and, through an optional callback, a figure file) are shown to an :class:`Operator`, who approves
or gives feedback; the feedback goes back to the model (``P_final = F_LLM(P_initial, F_user)``),
until the operator approves a *valid* plan or the round limit. An approval of a plan the
validator rejects is not accepted: the loop goes on with the validator's findings as the
feedback. Drawing stays outside the algorithm (the ``figure`` callback).

Operators: :class:`SimulatedOperator` (for benchmarks: answers with the validator's findings,
approves a valid plan) and :class:`TerminalOperator` (reads a person's answer from a stream).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, Protocol, TextIO, runtime_checkable

from aquachat._input import safe_text
from aquachat.approaches._llm import (
    DEFAULT_PLAN_TOKENS,
    ModelSession,
    checking_intent,
    finish,
    require_client,
    require_count,
    require_fallback,
)
from aquachat.approaches.base import ApproachError, PlanResult
from aquachat.llm.client import LLMClient, Message
from aquachat.llm.prompt import build_feedback_message, build_planner_prompt
from aquachat.llm.reply import feedback_text, form_report, judge_plan_reply, plan_document_schema
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import InspectNet, MoveTo, Plan
from aquachat.planning.rollout import rollout
from aquachat.planning.validator import ValidationReport
from aquachat.world.models import Scenario

__all__ = [
    "FigureCallback",
    "Operator",
    "OperatorDecision",
    "PlanReview",
    "SimulatedOperator",
    "TerminalOperator",
    "plan_table",
    "plan_with_hap",
]

OPERATOR_SOURCE = "The operator reviewed it and says:"

#: ``figure(plan, scenario, round) -> path or None``: draws the plan for the operator.
FigureCallback = Callable[[Plan, Scenario, int], "str | None"]


@dataclass(frozen=True)
class PlanReview:
    """What the operator is shown in one round.

    Attributes
    ----------
    round : int
        1-based round.
    plan : Plan or None
        The proposal (None when the reply held no readable plan).
    report : ValidationReport
        The validator's verdict (form findings only when there is no plan).
    table : str
        The plan as a text table (empty without a plan).
    figure : str or None
        Path of a figure of the plan, when a figure callback made one.
    """

    round: int
    plan: Plan | None
    report: ValidationReport
    table: str
    figure: str | None = None


@dataclass(frozen=True)
class OperatorDecision:
    """The operator's answer.

    Attributes
    ----------
    action : {"approve", "revise", "stop"}
    feedback : str
        What to change (for ``"revise"``).
    """

    action: Literal["approve", "revise", "stop"]
    feedback: str = ""


@runtime_checkable
class Operator(Protocol):
    """Whoever reviews HAP's proposals."""

    def review(self, review: PlanReview) -> OperatorDecision: ...


@dataclass(frozen=True)
class SimulatedOperator:
    """A benchmark stand-in for the person: approves a valid plan, else answers with the
    validator's findings (as the paper's operator reads Fig. "ValidationOutput")."""

    def review(self, review: PlanReview) -> OperatorDecision:
        if review.plan is not None and review.report.valid:
            return OperatorDecision("approve")
        return OperatorDecision("revise", feedback_text(review.report.findings))


@dataclass
class TerminalOperator:
    """A person at a terminal: shows the table, the findings and the figure path, reads a line.

    An empty line, ``y`` or ``approve`` approves; ``q`` or ``stop`` (or end of input) stops;
    anything else is feedback for the model.

    Attributes
    ----------
    stdin, stdout : text streams (default the process's)
    """

    stdin: TextIO | None = None
    stdout: TextIO | None = None

    def review(self, review: PlanReview) -> OperatorDecision:
        out = self.stdout or sys.stdout
        inp = self.stdin or sys.stdin
        out.write(f"\n=== HAP round {review.round} ===\n")
        if review.table:  # the model's text, shown printable (safe_text)
            out.write(safe_text(review.table, multiline=True) + "\n")
        out.write(safe_text(review.report.to_text(), multiline=True) + "\n")
        if review.figure:
            out.write(f"figure: {safe_text(review.figure)}\n")
        verdict = "VALID" if review.report.valid and review.plan else "NOT valid"
        out.write(f"The plan is {verdict}. Approve [Enter/y], give feedback, or stop [q]: ")
        out.flush()
        line = inp.readline()
        if not line:
            return OperatorDecision("stop")
        text = line.strip()
        if text.lower() in ("", "y", "yes", "approve", "ok"):
            return OperatorDecision("approve")
        if text.lower() in ("q", "quit", "stop"):
            return OperatorDecision("stop")
        return OperatorDecision("revise", text)


def plan_table(plan: Plan, scenario: Scenario, intent: MissionIntent | None = None) -> str:
    """The plan as a fixed-width text table: per ROV, each action with its point or helix
    direction and the plan-level battery after it (percent)."""
    lines = [f"{'ROV':<6}{'#':>3}  {'action':<12}{'target':<20}{'where':<26}{'battery':>8}"]
    for rov_id, rp in plan.items():
        start = None
        if rov_id in scenario.rov_by_id and intent is not None:
            start = intent.start_battery(scenario, rov_id)
        steps = rollout(scenario, rov_id, rp, start).steps if rov_id in scenario.rov_by_id \
            else ()
        for i, a in enumerate(rp.actions):
            if isinstance(a, MoveTo):
                where = f"({a.x:g}, {a.y:g}, {a.z:g})"
            elif isinstance(a, InspectNet):
                where = a.direction
            else:
                where = "?"
            battery = f"{steps[i].battery_on_arrival:.0f}%" if i < len(steps) else ""
            lines.append(f"{rov_id:<6}{i:>3}  {a.kind:<12}{a.target[:19]:<20}{where[:25]:<26}"
                         f"{battery:>8}")
        if not rp.actions:
            lines.append(f"{rov_id:<6}{'-':>3}  (no actions)")
    return "\n".join(lines)


def plan_with_hap(
    instruction: str,
    scenario: Scenario,
    *,
    client: LLMClient | None = None,
    operator: Operator | None = None,
    max_rounds: int = 5,
    figure: FigureCallback | None = None,
    intent: MissionIntent | None = None,
    fallback: str | None = None,
    structured: bool = True,
    temperature: float = 0.0,
    seed: int | None = None,
    max_tokens: int | None = DEFAULT_PLAN_TOKENS,
    time_limit_s: float = 10.0,
) -> PlanResult:
    """Plan with a person (or a simulated one) in the loop.

    Parameters
    ----------
    instruction, scenario, client, intent, fallback, structured, temperature, seed,
    max_tokens, time_limit_s
        As :func:`aquachat.approaches.clp.plan_with_clp`.
    operator : Operator
        Who reviews each proposal; default :class:`SimulatedOperator`.
    max_rounds : int
        Most proposals (model calls), >= 1.
    figure : callable, optional
        ``figure(plan, scenario, round) -> path``; its path is shown to the operator.

    Returns
    -------
    PlanResult
        Valid only when the operator approved a plan the validator passes; ``rounds`` =
        proposals made; ``wall_time_s`` includes the operator's time.
    """
    t0 = time.perf_counter()
    session = ModelSession(require_client(client, "hap"), temperature, seed, max_tokens)
    max_rounds = require_count("max_rounds", max_rounds, 1)
    fallback = require_fallback(fallback)
    operator = SimulatedOperator() if operator is None else operator
    if not isinstance(operator, Operator):
        raise ApproachError(f"operator: value of type {type(operator).__name__} has no review()")
    check = checking_intent(instruction, scenario, intent)
    schema = plan_document_schema(scenario) if structured else None
    messages: list[Message] = build_planner_prompt(scenario, instruction)
    notes: list[str] = []
    for rnd in range(1, max_rounds + 1):
        completion = session.ask(messages, purpose="plan" if rnd == 1 else "refine",
                                 schema=schema, schema_name="inspection_plan")
        reply, report = judge_plan_reply(completion.text, scenario, check.intent,
                                         finish_reason=completion.finish_reason)
        shown = report if report is not None else form_report(reply.findings, scenario)
        table = plan_table(reply.plan, scenario, check.intent) if reply.plan else ""
        fig = figure(reply.plan, scenario, rnd) if figure and reply.plan else None
        decision = operator.review(PlanReview(rnd, reply.plan, shown, table, fig))
        if decision.action == "approve" and shown.valid and reply.plan is not None:
            notes.append(f"the operator approved the plan of round {rnd}")
            break
        if decision.action == "stop":
            notes.append(f"the operator stopped in round {rnd}")
            break
        feedback = decision.feedback.strip()
        if decision.action == "approve":
            notes.append(f"round {rnd}: the operator approved a plan the validator rejects; "
                         "not accepted, its findings go back to the model")
            feedback = feedback_text(shown.findings)
        messages = [*messages, Message("assistant", completion.text),
                    build_feedback_message(scenario, feedback or feedback_text(shown.findings),
                                           OPERATOR_SOURCE)]
    else:
        notes.append(f"round limit reached ({max_rounds}) without an approved valid plan")
    approved = notes[-1].startswith("the operator approved")
    return finish("hap", session, t0=t0, plan=reply.plan, report=report, check=check,
                  rounds=rnd, notes=notes, fallback=fallback, scenario=scenario,
                  time_limit_s=time_limit_s, reply_notes=[f.message for f in reply.findings],
                  accepted=approved)
