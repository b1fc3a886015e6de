"""What every planning approach returns and how it fails.

An *approach* turns an operator's instruction and a world into a plan: the exact planner behind
the rule-based interpreter (``exact``), and the language-model strategies of the paper (CLP, HAP,
MAS) and ours (LLM+exact, ``auto``). Each returns one :class:`PlanResult`, so the CLI, the Python
API, the benchmarks and the console judge them alike. A plan reaches a vehicle only when
``result.valid``: the validator passed it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from aquachat.planning.exact import ExactResult
    from aquachat.planning.intent import MissionIntent
    from aquachat.planning.plan import Plan
    from aquachat.planning.validator import ValidationReport

__all__ = ["ApproachError", "PlanResult", "PlannerInternalError"]


class ApproachError(ValueError):
    """An approach cannot run as asked (unknown name, a model-based approach without a model,
    bad options). The message names the option, the value and what is allowed."""


class PlannerInternalError(RuntimeError):
    """A planner that must only emit valid plans produced one the validator rejects (never
    expected; the CLI exits 3). ``report`` holds the validator's findings."""

    def __init__(self, message: str, report: ValidationReport) -> None:
        super().__init__(message)
        self.report = report


@dataclass(frozen=True)
class PlanResult:
    """The outcome of one planning request.

    Attributes
    ----------
    plan : Plan or None
        The last plan the approach proposed (valid or not); None when it produced none that
        could be read at all.
    report : ValidationReport or None
        The validator's verdict on ``plan`` (None when there is no plan).
    intent : MissionIntent or None
        What the instruction was read as (None when the approach plans without an intent, as CLP
        does; its plan is then validated against ``inspect all``, RULES.md §5).
    approach : str
        ``"exact"``, ``"auto"``, ``"clp"``, ``"hap"``, ``"mas"`` or ``"llm+exact"``.
    read_by : str
        Who read the instruction: ``"interpreter"`` (rule-based), ``"llm"``, or ``"given"``
        (an intent was passed in).
    llm : str or None
        Spec of the model client used (``"openai:gpt-4o"``), None for none.
    calls : int
        Model calls made.
    prompt_tokens, completion_tokens : int
        Tokens spent over all calls.
    rounds : int
        Planning rounds (HAP feedback rounds, MAS negotiation rounds, repair rounds; 1 for a
        one-shot approach).
    repair_rounds : int
        Of ``rounds``, those that fed the validator's findings back (``--repair``).
    wall_time_s : float
        Wall-clock time of the whole request (s), model calls and waiting for a person included.
    fallback : bool
        True when the plan comes from the exact planner after the approach failed and a fallback
        was asked for: never counted as the model's success.
    exact : ExactResult or None
        The exact planner's result (bound, gap, timing) when it made the plan.
    exchanges : tuple
        The transcript: one JSON-ready dict per model call (see :mod:`aquachat.llm.transcript`).
    notes : tuple of str
        What the operator should know (the interpreter's notes, why an approach stopped).
    accepted : bool
        The approach's own acceptance was reached (HAP: the operator approved; MAS: every ROV
        agent agreed); True for approaches without one. A result that is not accepted is
        never ``valid``, whatever the validator says of its plan.
    """

    plan: Plan | None
    report: ValidationReport | None
    intent: MissionIntent | None
    approach: str
    read_by: str = "interpreter"
    llm: str | None = None
    calls: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    rounds: int = 1
    repair_rounds: int = 0
    wall_time_s: float = 0.0
    fallback: bool = False
    exact: ExactResult | None = None
    exchanges: tuple[dict[str, Any], ...] = ()
    notes: tuple[str, ...] = field(default_factory=tuple)
    accepted: bool = True

    @property
    def valid(self) -> bool:
        """A plan exists, the validator passed it and the approach accepted it."""
        return (self.accepted and self.plan is not None and self.report is not None
                and self.report.valid)

    @property
    def total_tokens(self) -> int:
        """Prompt plus completion tokens."""
        return self.prompt_tokens + self.completion_tokens
