"""Pieces shared by the command-line modules (:mod:`aquachat.cli`, :mod:`aquachat.mission.cli`):
consoles, the error exit, and the load / interpret / plan / validate steps with their refusals.

Exit codes: 2 for refused or bad input, 3 for an internal error (a planner emitting a plan the
validator rejects, which must never happen).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console

if TYPE_CHECKING:
    from aquachat.planning.exact import ExactResult
    from aquachat.planning.intent import MissionIntent
    from aquachat.planning.plan import Plan
    from aquachat.planning.validator import ValidationReport
    from aquachat.world import Scenario

__all__ = [
    "EXIT_INTERNAL",
    "EXIT_REFUSED",
    "ScenarioOpt",
    "err",
    "fail",
    "interpret_or_fail",
    "load_scenario",
    "out",
    "plan_or_fail",
    "print_plan",
    "read_text_or_fail",
]

EXIT_REFUSED = 2
EXIT_INTERNAL = 3

out = Console(highlight=False, soft_wrap=True)
err = Console(stderr=True, highlight=False, soft_wrap=True)

ScenarioOpt = Annotated[
    str | None,
    typer.Option(
        "--scenario",
        "-s",
        help="Built-in scenario id (see `aquachat scenarios`) or a YAML/JSON scenario file. "
        "Default: paper-w0.",
    ),
]


def fail(message: str, code: int = EXIT_REFUSED) -> typer.Exit:
    """Print ``error: message`` on stderr; return the :class:`typer.Exit` to raise."""
    err.print(f"[bold red]error:[/] {message}", markup=True)
    return typer.Exit(code)


def load_scenario(ref: str | None) -> Scenario:
    """A built-in id or a scenario file (default ``paper-w0``), or exit 2 naming the problem."""
    from aquachat.world import ScenarioError, resolve_scenario

    try:
        return resolve_scenario(ref)
    except ScenarioError as e:
        raise fail(str(e)) from None


def read_text_or_fail(path: Path, what: str) -> str:
    """The UTF-8 text of a file, or exit 2 saying why it cannot be read."""
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        reason = getattr(e, "strerror", None) or e
        raise fail(f"cannot read {what} {path}: {reason}") from None


def interpret_or_fail(instruction: str, world: Scenario) -> MissionIntent:
    """The instruction's intent (offline interpreter), or exit 2 with the refusal's reason."""
    from aquachat.planning.intent import IntentError
    from aquachat.planning.interpret import interpret

    try:
        return interpret(instruction, world)
    except IntentError as e:
        raise fail(f"instruction refused: {e.reason}") from None


def plan_or_fail(
    world: Scenario, intent: MissionIntent, time_limit_s: float
) -> tuple[ExactResult, ValidationReport]:
    """Exact plan and its validation; exit 2 when infeasible, 3 if the validator rejects it."""
    from aquachat.planning.exact import InfeasibleMission, plan_exact
    from aquachat.planning.validator import validate_plan

    try:
        result = plan_exact(world, intent, time_limit_s=time_limit_s)
    except InfeasibleMission as e:
        raise fail(f"mission infeasible: {e}") from None
    report = validate_plan(result.plan, world, intent)
    if not report.valid:  # the planner must never emit an invalid plan: say so loudly
        err.print(report.to_text(), markup=False)
        raise fail("internal error: the planner produced a plan the validator rejects",
                   EXIT_INTERNAL)
    return result, report


def print_plan(plan: Plan, report: ValidationReport) -> None:
    """One table per ROV (actions, targets, points, helix directions) and the validation text."""
    from rich.table import Table

    from aquachat.planning.plan import InspectNet, MoveTo

    for rov, rp in plan.items():
        table = Table(title=f"{rov}  battery {rp.battery_status}  ({rp.thruster_status})")
        for col, justify in (("#", "right"), ("action", "left"), ("target", "left"),
                             ("details", "left")):
            table.add_column(col, justify=justify)
        for i, a in enumerate(rp.actions):
            if isinstance(a, MoveTo):
                details = f"x={a.x:.2f} y={a.y:.2f} z={a.z:.2f}"
            elif isinstance(a, InspectNet):
                details = f"{a.direction}, {a.method}, distance {a.distance:g} m"
            else:  # pragma: no cover - Action is closed
                details = ""
            table.add_row(str(i), a.kind, a.target, details)
        if not rp.actions:
            table.add_row("-", "(no action)", "", "")
        out.print(table)
    out.print(report.to_text(), markup=False)
