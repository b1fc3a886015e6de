"""The offline approach: rule-based interpreter (or a given intent), exact planner, validator."""

from __future__ import annotations

import time

from aquachat.approaches.base import PlannerInternalError, PlanResult
from aquachat.planning.exact import plan_exact
from aquachat.planning.exact.objective import DEFAULT_OBJECTIVE, TimingModel
from aquachat.planning.intent import MissionIntent
from aquachat.planning.interpret import interpret_with_notes
from aquachat.planning.validator import validate_plan
from aquachat.world.models import Scenario

__all__ = ["plan_with_exact"]


def plan_with_exact(
    instruction: str,
    scenario: Scenario,
    *,
    intent: MissionIntent | None = None,
    time_limit_s: float = 10.0,
    memory_limit_mb: float | None = None,
    objective: str = DEFAULT_OBJECTIVE,
    timing: TimingModel | None = None,
    makespan_tolerance_s: float | None = None,
) -> PlanResult:
    """Read the instruction with the rule-based interpreter, plan it exactly, validate it.

    Parameters
    ----------
    instruction : str
        The operator's instruction (ignored for reading when ``intent`` is given).
    scenario : Scenario
    intent : MissionIntent, optional
        Plan this intent instead of interpreting the instruction.
    time_limit_s : float
        Exact planner time limit (s).
    memory_limit_mb : float, optional
        Exact planner memory budget (MiB); None: its default.
    objective : {"makespan", "distance", "energy"}
        What the exact planner minimises after the dockings (default makespan,
        :data:`~aquachat.planning.exact.objective.DEFAULT_OBJECTIVE`; ``"distance"`` is the
        paper's measure).
    timing : TimingModel, optional
        Timing model of the makespan and energy objectives (default: the executor's defaults).
    makespan_tolerance_s : float, optional
        Makespan objective: least travel among the plans within this many seconds of the
        least makespan (None: the planner's default, 5 s; :func:`plan_exact`).

    Returns
    -------
    PlanResult
        Always valid (``read_by`` says who read the instruction).

    Raises
    ------
    IntentError
        The interpreter refuses the instruction (the reason names the words).
    InfeasibleMission
        No valid plan exists for the intent.
    PlannerInternalError
        The planner emitted a plan the validator rejects (never expected).
    """
    t0 = time.perf_counter()
    notes: tuple[str, ...] = ()
    read_by = "given"
    if intent is None:
        read = interpret_with_notes(instruction, scenario)
        intent, notes, read_by = read.intent, tuple(read.notes), "interpreter"
    memory = {} if memory_limit_mb is None else {"memory_limit_mb": memory_limit_mb}
    exact = plan_exact(scenario, intent, time_limit_s=time_limit_s, objective=objective,
                       timing=timing, makespan_tolerance_s=makespan_tolerance_s, **memory)
    report = validate_plan(exact.plan, scenario, intent)
    if not report.valid:
        raise PlannerInternalError(
            "internal error: the planner produced a plan the validator rejects", report)
    return PlanResult(plan=exact.plan, report=report, intent=intent, approach="exact",
                      read_by=read_by, exact=exact, notes=notes,
                      wall_time_s=time.perf_counter() - t0)
