"""Planning approaches: instruction + world -> :class:`PlanResult` (validated plan and its story).

``exact`` (rule-based interpreter + exact planner) needs no model. The language-model approaches
(``clp``, ``hap``, ``mas``, ``llm+exact``, ``auto``) register themselves in :data:`APPROACHES`
from their modules; :func:`plan_instruction` dispatches by name.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from aquachat.approaches.base import ApproachError, PlannerInternalError, PlanResult
from aquachat.approaches.exact import plan_with_exact
from aquachat.world.models import Scenario

__all__ = [
    "APPROACHES",
    "ApproachError",
    "PlanResult",
    "PlannerInternalError",
    "plan_instruction",
    "plan_with_exact",
]

#: Approach name -> ``fn(instruction, scenario, **options) -> PlanResult``. Model-based
#: approaches take ``client=`` (an :class:`aquachat.llm.client.LLMClient`).
APPROACHES: dict[str, Callable[..., PlanResult]] = {
    "exact": plan_with_exact,
}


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
