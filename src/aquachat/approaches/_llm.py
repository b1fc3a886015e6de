"""What the language-model approaches share: the call log, the intent a plan is checked against,
and the one way an approach ends (valid plan, plain failure, or an asked-for exact fallback)."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from aquachat.approaches.base import ApproachError, PlanResult
from aquachat.llm.client import Completion, LLMClient, Message
from aquachat.llm.transcript import exchange_dict
from aquachat.planning.exact import InfeasibleMission, plan_exact
from aquachat.planning.intent import IntentError, MissionIntent
from aquachat.planning.interpret import describe_intent, interpret_with_notes
from aquachat.planning.plan import Plan
from aquachat.planning.validator import ValidationReport, validate_plan
from aquachat.world.models import Scenario

__all__ = [
    "DEFAULT_PLAN_TOKENS",
    "FALLBACKS",
    "CheckIntent",
    "ModelSession",
    "checking_intent",
    "finish",
    "require_client",
    "require_count",
    "require_fallback",
]

#: Default cap on completion tokens of a plan reply (a five-cage, two-ROV plan is ~600).
DEFAULT_PLAN_TOKENS = 1536
#: Accepted values of ``fallback``.
FALLBACKS = (None, "exact")


@dataclass
class ModelSession:
    """The model calls of one planning request: sends them, counts them, records them.

    Mutable by design (it accumulates while the approach runs); an approach copies what it
    holds into its frozen :class:`PlanResult` at the end.

    Attributes
    ----------
    client : LLMClient
    temperature : float
    seed : int or None
    max_tokens : int or None
        Default cap on completion tokens per call.
    exchanges : list of dict
        One transcript record per call (:func:`aquachat.llm.transcript.exchange_dict`, plus
        ``"purpose"``: ``"plan"``, ``"repair"``, ``"agent:ROV1"``, ...).
    """

    client: LLMClient
    temperature: float = 0.0
    seed: int | None = None
    max_tokens: int | None = DEFAULT_PLAN_TOKENS
    exchanges: list[dict[str, Any]] = field(default_factory=list)
    prompt_tokens: int = 0
    completion_tokens: int = 0

    @property
    def calls(self) -> int:
        """Calls made so far."""
        return len(self.exchanges)

    def ask(self, messages: Sequence[Message], *, purpose: str,
            schema: Mapping[str, Any] | None = None, schema_name: str = "reply",
            json_mode: bool = True, max_tokens: int | None = None) -> Completion:
        """One call; raises the client's :class:`~aquachat.llm.client.LLMError` unchanged."""
        options: dict[str, Any] = {
            "schema": schema, "schema_name": schema_name, "json_mode": json_mode and not schema,
            "temperature": self.temperature, "seed": self.seed,
            "max_tokens": self.max_tokens if max_tokens is None else max_tokens}
        completion = self.client.complete(list(messages), **options)
        record = exchange_dict(messages, completion, spec=self.client.spec, **options)
        self.exchanges.append({"purpose": purpose, **record})
        self.prompt_tokens += completion.usage.prompt_tokens
        self.completion_tokens += completion.usage.completion_tokens
        return completion


def require_client(client: object, approach: str) -> LLMClient:
    """The client, or :class:`ApproachError` saying that the approach needs one."""
    if client is None:
        raise ApproachError(f"approach {approach!r} needs a language model: give --llm "
                            "openai:MODEL, local[:PATH] or replay:FILE (client=...)")
    if not isinstance(client, LLMClient):
        raise ApproachError(f"client: value of type {type(client).__name__} is not an LLMClient")
    return client


def require_count(name: str, value: object, minimum: int) -> int:
    """An integer option >= ``minimum``, or :class:`ApproachError`."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ApproachError(f"{name}: value {value!r} must be an integer >= {minimum}")
    return value


def require_fallback(value: object) -> str | None:
    """``None`` or ``"exact"``, or :class:`ApproachError`."""
    if value in ("none", ""):
        return None
    if value not in FALLBACKS:
        raise ApproachError(f"fallback: value {value!r} is not one of: none, exact")
    return value  # type: ignore[return-value]


@dataclass(frozen=True)
class CheckIntent:
    """The intent a model's plan is checked against, and where it came from.

    Attributes
    ----------
    intent : MissionIntent
    source : {"given", "interpreter", "default"}
        Passed in; read by the rule-based interpreter; or "inspect all" because the
        interpreter refused (then no exact fallback is offered: the instruction is unread).
    notes : tuple of str
    """

    intent: MissionIntent
    source: str
    notes: tuple[str, ...] = ()


def checking_intent(instruction: str, scenario: Scenario,
                    intent: MissionIntent | None) -> CheckIntent:
    """What rule 8 checks a model's plan against (the model itself reads the instruction)."""
    if intent is not None:
        return CheckIntent(intent, "given")
    try:
        read = interpret_with_notes(instruction, scenario)
    except IntentError as err:
        return CheckIntent(MissionIntent.inspect_all(scenario, instruction), "default", (
            f"the rule-based interpreter could not read the instruction ({err.reason}); the "
            "plan is checked against the default intent, inspect every cage (RULES.md §5)",))
    return CheckIntent(read.intent, "interpreter", (
        "the plan is checked against the rule-based interpreter's reading: "
        + describe_intent(read.intent, scenario),) + tuple(read.notes))


def _why_invalid(report: ValidationReport | None, reply_notes: Sequence[str]) -> str:
    if report is None:
        return "the last reply held no readable plan" + (
            f" ({'; '.join(reply_notes)})" if reply_notes else "")
    return "the last plan breaks " + ", ".join(report.broken_rules)


def finish(
    approach: str,
    session: ModelSession,
    *,
    t0: float,
    plan: Plan | None,
    report: ValidationReport | None,
    check: CheckIntent,
    rounds: int,
    repair_rounds: int = 0,
    notes: Sequence[str] = (),
    fallback: str | None = None,
    scenario: Scenario,
    time_limit_s: float = 10.0,
    reply_notes: Sequence[str] = (),
    accepted: bool = True,
) -> PlanResult:
    """The approach's :class:`PlanResult`: the model's plan when valid; otherwise a plain
    failure, or (only when ``fallback == "exact"``) the exact planner's plan marked
    ``fallback=True``."""
    common: dict[str, Any] = dict(
        approach=approach, read_by="llm", llm=session.client.spec, calls=session.calls,
        prompt_tokens=session.prompt_tokens, completion_tokens=session.completion_tokens,
        rounds=rounds, repair_rounds=repair_rounds, exchanges=tuple(session.exchanges))
    all_notes = tuple(check.notes) + tuple(notes)
    if plan is not None and report is not None and report.valid and accepted:
        return PlanResult(plan=plan, report=report, intent=check.intent, notes=all_notes,
                          wall_time_s=time.perf_counter() - t0, **common)
    why = (f"no accepted valid plan from the model after {rounds} round(s): "
           + ("the approach did not accept its last plan" if report is not None
              and report.valid else _why_invalid(report, reply_notes)))
    common["accepted"] = accepted
    if fallback != "exact":
        return PlanResult(plan=plan, report=report if plan is not None else None,
                          intent=check.intent, notes=all_notes + (why,),
                          wall_time_s=time.perf_counter() - t0, **common)
    if check.source == "default":
        return PlanResult(plan=plan, report=report if plan is not None else None,
                          intent=check.intent, wall_time_s=time.perf_counter() - t0,
                          notes=all_notes + (why, "no exact fallback: the rule-based "
                                             "interpreter could not read the instruction"),
                          **common)
    try:
        exact = plan_exact(scenario, check.intent, time_limit_s=time_limit_s)
    except InfeasibleMission as err:
        return PlanResult(plan=plan, report=report if plan is not None else None,
                          intent=check.intent, wall_time_s=time.perf_counter() - t0,
                          notes=all_notes + (why, f"exact fallback failed: {err.reason}"),
                          **common)
    exact_report = validate_plan(exact.plan, scenario, check.intent)
    common["accepted"] = True
    return PlanResult(plan=exact.plan, report=exact_report, intent=check.intent, exact=exact,
                      fallback=True, wall_time_s=time.perf_counter() - t0,
                      notes=all_notes + (why, "FALLBACK: the plan below is the exact "
                                         "planner's, not the model's"), **common)
