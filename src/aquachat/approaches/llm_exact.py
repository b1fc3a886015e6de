"""LLM+exact (ours): the model reads the instruction, the exact planner plans.

The model fills a small mission form (:func:`aquachat.llm.reply.intent_form_schema`) whose enums
are the world's real cage and ROV ids, so it cannot name a cage that does not exist; the form
becomes a :class:`~aquachat.planning.intent.MissionIntent`, checked for consistency
(:meth:`MissionIntent.problems`), and :func:`~aquachat.planning.exact.plan_exact` plans it, so
every rule holds by construction and the validator checks it again. What the model read is
echoed in the notes for the person to check. The model never writes a plan: its one job is
reading, where a rule-based interpreter is brittle.
"""

from __future__ import annotations

import time
from dataclasses import replace

from aquachat.approaches._llm import (
    ModelSession,
    require_client,
    require_count,
    require_fallback,
)
from aquachat.approaches.base import PlannerInternalError, PlanResult
from aquachat.approaches.exact import plan_with_exact
from aquachat.llm.client import LLMClient, Message
from aquachat.llm.prompt import build_intent_feedback_message, build_intent_prompt
from aquachat.llm.reply import IntentReply, feedback_text, intent_form_schema, read_intent_reply
from aquachat.planning.exact import InfeasibleMission, plan_exact
from aquachat.planning.intent import IntentError, MissionIntent
from aquachat.planning.interpret import describe_intent
from aquachat.planning.validator import validate_plan
from aquachat.world.models import Scenario

__all__ = ["FORM_SOURCE", "INTENT_TOKENS", "plan_with_llm_exact", "read_intent_with_llm"]

#: Cap on completion tokens of the mission form.
INTENT_TOKENS = 512
FORM_SOURCE = "These problems were found in it:"


def read_intent_with_llm(session: ModelSession, instruction: str, scenario: Scenario,
                         repair: int = 1, max_tokens: int | None = INTENT_TOKENS,
                         ) -> tuple[IntentReply, int]:
    """Ask the model for the mission form; up to ``repair`` more rounds with the findings.

    Each call is capped at ``max_tokens`` completion tokens; a form cut there is rejected with
    a finding that says so (and repaired like any other).

    Returns
    -------
    (IntentReply, int)
        The last reading and the repair rounds used. A refusal (the form names what the world
        lacks) is not repaired.
    """
    messages: list[Message] = build_intent_prompt(scenario, instruction)
    schema = intent_form_schema(scenario)
    repairs = 0
    while True:
        completion = session.ask(messages, purpose="intent" if repairs == 0 else "repair",
                                 schema=schema, schema_name="mission_form",
                                 max_tokens=max_tokens)
        read = read_intent_reply(completion.text, scenario, instruction,
                                 finish_reason=completion.finish_reason)
        if read.ok or read.unknown_names or repairs >= repair:
            return read, repairs
        repairs += 1
        messages = [*messages, Message("assistant", completion.text),
                    build_intent_feedback_message(feedback_text(read.findings), FORM_SOURCE)]


def plan_with_llm_exact(
    instruction: str,
    scenario: Scenario,
    *,
    client: LLMClient | None = None,
    intent: MissionIntent | None = None,
    repair: int = 1,
    fallback: str | None = None,
    temperature: float = 0.0,
    seed: int | None = None,
    max_tokens: int | None = INTENT_TOKENS,
    time_limit_s: float = 10.0,
    approach: str = "llm+exact",
) -> PlanResult:
    """The model reads the instruction into a mission intent; the exact planner plans it.

    Parameters
    ----------
    instruction : str
    scenario : Scenario
    client : LLMClient
        The model (required unless ``intent`` is given).
    intent : MissionIntent, optional
        Skip the reading and plan this intent (no model call).
    repair : int
        Extra rounds feeding the form's findings back to the model.
    fallback : {None, "exact"}
        When the model's form is unusable, read the instruction with the rule-based
        interpreter instead (reported as a fallback).
    temperature, seed
        Sampling settings.
    max_tokens : int or None
        Cap on completion tokens of each form reply.
    time_limit_s : float
        Exact planner time limit (s).
    approach : str
        Name recorded in the result (``"auto"`` when called from it).

    Returns
    -------
    PlanResult
        ``read_by="llm"``; the notes echo the intent the model read. Not valid when the form
        was unusable or the intent infeasible (the notes say why).

    Raises
    ------
    PlannerInternalError
        The exact planner produced a plan the validator rejects (never expected).
    """
    t0 = time.perf_counter()
    if intent is not None:
        given = plan_with_exact(instruction, scenario, intent=intent, time_limit_s=time_limit_s)
        return replace(given, approach=approach)
    session = ModelSession(require_client(client, approach), temperature, seed)
    repair = require_count("repair", repair, 0)
    fallback = require_fallback(fallback)
    read, repairs = read_intent_with_llm(session, instruction, scenario, repair, max_tokens)
    common = dict(approach=approach, read_by="llm", llm=session.client.spec,
                  calls=session.calls, prompt_tokens=session.prompt_tokens,
                  completion_tokens=session.completion_tokens, rounds=repairs + 1,
                  repair_rounds=repairs, exchanges=tuple(session.exchanges))
    if read.intent is None:
        why = ("the model's mission form is unusable: "
               + "; ".join(f.message for f in read.findings))
        if fallback == "exact":
            return _interpreter_fallback(instruction, scenario, why, common, t0, time_limit_s)
        return PlanResult(plan=None, report=None, intent=None, notes=(why,),
                          wall_time_s=time.perf_counter() - t0, **common)
    echo = ("the model read the instruction as: " + describe_intent(read.intent, scenario)
            + " - check that this is what you meant")
    try:
        exact = plan_exact(scenario, read.intent, time_limit_s=time_limit_s)
    except InfeasibleMission as err:
        return PlanResult(plan=None, report=None, intent=read.intent,
                          notes=(echo, f"no valid plan exists for that intent: {err.reason}"),
                          wall_time_s=time.perf_counter() - t0, **common)
    report = validate_plan(exact.plan, scenario, read.intent)
    if not report.valid:
        raise PlannerInternalError(
            "internal error: the planner produced a plan the validator rejects", report)
    return PlanResult(plan=exact.plan, report=report, intent=read.intent, exact=exact,
                      notes=(echo,), wall_time_s=time.perf_counter() - t0, **common)


def _interpreter_fallback(instruction: str, scenario: Scenario, why: str, common: dict,
                          t0: float, time_limit_s: float) -> PlanResult:
    """The rule-based interpreter and the exact planner, reported as a fallback."""
    try:
        exact = plan_with_exact(instruction, scenario, time_limit_s=time_limit_s)
    except (IntentError, InfeasibleMission) as err:
        reason = getattr(err, "reason", str(err))
        return PlanResult(plan=None, report=None, intent=None,
                          notes=(why, f"exact fallback failed: {reason}"),
                          wall_time_s=time.perf_counter() - t0, **common)
    return PlanResult(plan=exact.plan, report=exact.report, intent=exact.intent,
                      exact=exact.exact, fallback=True,
                      notes=(why, "FALLBACK: the plan below is the rule-based interpreter's and "
                             "the exact planner's, not the model's") + exact.notes,
                      wall_time_s=time.perf_counter() - t0, **{**common, "read_by": "interpreter"})
