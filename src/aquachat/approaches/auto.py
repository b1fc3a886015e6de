"""``auto``: the rule-based interpreter first; LLM+exact when it does not know the words.

The deterministic interpreter (:mod:`aquachat.planning.interpret`) reads what it can, offline and
the same way every time. When it refuses *because of words it does not know* ("could not
understand ...") and a model is configured, the model reads the instruction instead
(:func:`~aquachat.approaches.llm_exact.plan_with_llm_exact`). Other refusals -- a cage or ROV the
world lacks, a request to break a rule -- stay refusals: a model is not asked to talk around
them. ``read_by`` says which one read the instruction.
"""

from __future__ import annotations

from dataclasses import replace

from aquachat.approaches.base import PlanResult
from aquachat.approaches.exact import plan_with_exact
from aquachat.approaches.llm_exact import INTENT_TOKENS, plan_with_llm_exact
from aquachat.llm.client import LLMClient
from aquachat.planning.intent import IntentError, MissionIntent
from aquachat.planning.interpret import interpret_with_notes
from aquachat.world.models import Scenario

__all__ = ["UNKNOWN_WORDS_PREFIX", "plan_with_auto"]

#: How the interpreter's refusals for words outside its lexicon begin.
UNKNOWN_WORDS_PREFIX = "could not understand"


def plan_with_auto(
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
) -> PlanResult:
    """Read with the interpreter, or with the model when the interpreter lacks the words.

    Parameters
    ----------
    instruction : str
    scenario : Scenario
    client : LLMClient, optional
        The model for instructions the interpreter cannot read; without one its refusal is
        raised.
    intent : MissionIntent, optional
        Plan this intent (no reading).
    repair, fallback, temperature, seed, max_tokens
        Passed to LLM+exact.
    time_limit_s : float
        Exact planner time limit (s).

    Returns
    -------
    PlanResult
        ``approach="auto"``, ``read_by`` ``"interpreter"``, ``"llm"`` or ``"given"``.

    Raises
    ------
    IntentError
        The interpreter refused and no model is configured, or it refused for another reason
        than unknown words.
    InfeasibleMission
        The interpreter's intent cannot be planned.
    """
    if intent is not None:
        return replace(plan_with_exact(instruction, scenario, intent=intent,
                                       time_limit_s=time_limit_s), approach="auto")
    try:
        read = interpret_with_notes(instruction, scenario)
    except IntentError as err:
        if client is None or not err.reason.startswith(UNKNOWN_WORDS_PREFIX):
            raise
        result = plan_with_llm_exact(instruction, scenario, client=client, repair=repair,
                                     fallback=fallback, temperature=temperature, seed=seed,
                                     max_tokens=max_tokens, time_limit_s=time_limit_s,
                                     approach="auto")
        return replace(result, notes=(f"the rule-based interpreter {err.reason}; the model "
                                      "read the instruction instead",) + result.notes)
    result = plan_with_exact(instruction, scenario, intent=read.intent,
                             time_limit_s=time_limit_s)
    return replace(result, approach="auto", read_by="interpreter", notes=tuple(read.notes))
