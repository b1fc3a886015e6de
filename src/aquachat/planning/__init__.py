"""Plan generation: plan format, grammar, intent, interpreter, validator, exact planner."""

from aquachat.planning.controllability import (
    CONTROLLED_DOFS,
    ControllabilityReport,
    controllability_report,
    is_capable,
)
from aquachat.planning.exact import ExactResult, InfeasibleMission, plan_exact
from aquachat.planning.grammar import (
    PlanRead,
    PlanSyntaxError,
    SyntaxIssue,
    dumps_plan,
    loads_plan,
    parse_action,
    parse_call,
    parse_plan,
    read_plan,
)
from aquachat.planning.intent import Assignment, IntentError, MissionIntent
from aquachat.planning.interpret import describe_intent, interpret, interpret_with_notes
from aquachat.planning.plan import Action, InspectNet, MoveTo, Plan, RovPlan, format_action
from aquachat.planning.rollout import Rollout, rollout
from aquachat.planning.validator import Finding, ValidationReport, validate_plan

__all__ = [
    "CONTROLLED_DOFS",
    "Action",
    "Assignment",
    "ControllabilityReport",
    "Finding",
    "InfeasibleMission",
    "InspectNet",
    "IntentError",
    "MissionIntent",
    "MoveTo",
    "Plan",
    "PlanRead",
    "ExactResult",
    "PlanSyntaxError",
    "Rollout",
    "RovPlan",
    "SyntaxIssue",
    "ValidationReport",
    "controllability_report",
    "describe_intent",
    "dumps_plan",
    "format_action",
    "interpret",
    "interpret_with_notes",
    "is_capable",
    "loads_plan",
    "parse_action",
    "parse_call",
    "parse_plan",
    "plan_exact",
    "read_plan",
    "rollout",
    "validate_plan",
]
