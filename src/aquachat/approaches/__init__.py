"""Planning approaches: instruction + world -> :class:`PlanResult` (validated plan and its story).

``exact`` (rule-based interpreter + exact planner) needs no model. The language-model approaches
(``clp``, ``hap``, ``mas``, ``llm+exact``, ``auto``) register themselves in :data:`APPROACHES`
from their modules; :func:`plan_instruction` dispatches by name.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from aquachat.approaches.auto import plan_with_auto
from aquachat.approaches.base import ApproachError, PlannerInternalError, PlanResult
from aquachat.approaches.clp import plan_with_clp
from aquachat.approaches.exact import plan_with_exact
from aquachat.approaches.hap import (
    Operator,
    OperatorDecision,
    PlanReview,
    SimulatedOperator,
    TerminalOperator,
    plan_with_hap,
)
from aquachat.approaches.llm_exact import plan_with_llm_exact
from aquachat.approaches.mas import LLMReplanner, plan_with_mas
from aquachat.world.models import Scenario

__all__ = [
    "APPROACHES",
    "MODEL_APPROACHES",
    "ApproachError",
    "LLMReplanner",
    "Operator",
    "OperatorDecision",
    "PlanResult",
    "PlanReview",
    "PlannerInternalError",
    "SimulatedOperator",
    "TerminalOperator",
    "plan_instruction",
    "plan_with_auto",
    "plan_with_clp",
    "plan_with_exact",
    "plan_with_hap",
    "plan_with_llm_exact",
    "plan_with_mas",
]

#: Approach name -> ``fn(instruction, scenario, **options) -> PlanResult``. Model-based
#: approaches take ``client=`` (an :class:`aquachat.llm.client.LLMClient`).
APPROACHES: dict[str, Callable[..., PlanResult]] = {
    "exact": plan_with_exact,
    "auto": plan_with_auto,
    "clp": plan_with_clp,
    "hap": plan_with_hap,
    "mas": plan_with_mas,
    "llm+exact": plan_with_llm_exact,
}

#: Approaches that cannot run without a model (``auto`` uses one only when needed).
MODEL_APPROACHES: tuple[str, ...] = ("clp", "hap", "mas", "llm+exact")


def plan_instruction(
    instruction: str, scenario: Scenario, approach: str = "exact", **options: Any
) -> PlanResult:
    """Plan an instruction with the named approach.

    Parameters
    ----------
    instruction : str
    scenario : Scenario
    approach : str
        A key of :data:`APPROACHES`.
    **options
        Passed to the approach (``time_limit_s``, ``client``, ``repair``, ...).

    Raises
    ------
    ApproachError
        Unknown approach.
    """
    fn = APPROACHES.get(approach)
    if fn is None:
        raise ApproachError(
            f"approach: value {approach!r} is not one of {', '.join(sorted(APPROACHES))}")
    return fn(instruction, scenario, **options)
