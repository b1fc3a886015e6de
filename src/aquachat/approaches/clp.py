"""CLP, the paper's Central LLM Planner: one call, one plan, one validation.

``P_initial = F_LLM(S_t, I_u, C_b, F_t)``: the paper's prompt (:mod:`aquachat.llm.prompt`) goes
to the model once; its reply is read strictly (:mod:`aquachat.llm.reply`) and validated. Nothing
else happens, so CLP's failures are measured, not hidden. Beyond the paper, ``repair=N`` feeds
the validator's structured findings back to the model for up to N more rounds (counted in
``repair_rounds``).
"""

from __future__ import annotations

import time

from aquachat.approaches._llm import (
    DEFAULT_PLAN_TOKENS,
    ModelSession,
    checking_intent,
    finish,
    require_client,
    require_count,
    require_fallback,
)
from aquachat.approaches.base import PlanResult
from aquachat.llm.client import LLMClient, Message
from aquachat.llm.prompt import build_feedback_message, build_planner_prompt
from aquachat.llm.reply import feedback_text, judge_plan_reply, plan_document_schema
from aquachat.planning.intent import MissionIntent
from aquachat.world.models import Scenario

__all__ = ["VALIDATOR_SOURCE", "plan_with_clp"]

#: How a repair message introduces the validator's findings.
VALIDATOR_SOURCE = "The plan validator found these problems:"


def plan_with_clp(
    instruction: str,
    scenario: Scenario,
    *,
    client: LLMClient | None = None,
    intent: MissionIntent | None = None,
    repair: int = 0,
    fallback: str | None = None,
    structured: bool = True,
    temperature: float = 0.0,
    seed: int | None = None,
    max_tokens: int | None = DEFAULT_PLAN_TOKENS,
    time_limit_s: float = 10.0,
) -> PlanResult:
    """Plan with one model call (plus ``repair`` rounds of validator feedback, if asked).

    Parameters
    ----------
    instruction : str
        The operator's instruction, put verbatim at the end of the paper's prompt.
    scenario : Scenario
    client : LLMClient
        The model (required).
    intent : MissionIntent, optional
        What the plan is checked against; default the rule-based interpreter's reading, or
        "inspect all" when it refuses (a note says so).
    repair : int
        Extra rounds feeding the validator's findings back (0 = the paper's CLP).
    fallback : {None, "exact"}
        Plan with the exact planner when no valid plan came (reported as a fallback).
    structured : bool
        Ask for the plan document's JSON schema (else JSON mode); the reply is read strictly
        either way.
    temperature, seed, max_tokens
        Sampling settings of every call (``max_tokens`` caps completion tokens).
    time_limit_s : float
        Exact planner time limit for a fallback (s).

    Returns
    -------
    PlanResult
        ``rounds`` = model calls; ``valid`` only when the validator passed the last plan.

    Raises
    ------
    ApproachError
        No client, or a bad option.
    LLMError
        The model could not be reached (from the client).
    """
    t0 = time.perf_counter()
    session = ModelSession(require_client(client, "clp"), temperature, seed, max_tokens)
    repair = require_count("repair", repair, 0)
    fallback = require_fallback(fallback)
    check = checking_intent(instruction, scenario, intent)
    schema = plan_document_schema(scenario) if structured else None
    messages: list[Message] = build_planner_prompt(scenario, instruction)
    repairs = 0
    while True:
        completion = session.ask(messages, purpose="plan" if repairs == 0 else "repair",
                                 schema=schema, schema_name="inspection_plan")
        reply, report = judge_plan_reply(completion.text, scenario, check.intent,
                                         finish_reason=completion.finish_reason)
        if (report is not None and report.valid) or repairs >= repair:
            break
        repairs += 1
        findings = report.findings if report is not None else reply.findings
        messages = [*messages, Message("assistant", completion.text),
                    build_feedback_message(scenario, feedback_text(findings), VALIDATOR_SOURCE)]
    return finish("clp", session, t0=t0, plan=reply.plan, report=report, check=check,
                  rounds=repairs + 1, repair_rounds=repairs, fallback=fallback,
                  scenario=scenario, time_limit_s=time_limit_s,
                  reply_notes=[f.message for f in reply.findings])
