"""Pieces every command shares: consoles, the ``error:`` exit, the API-error mapping, options
and the plan printer.

The commands call :mod:`aquachat.api`; an :class:`aquachat.api.AquachatError` becomes
``error: <message>`` on stderr and its ``exit_code`` (2 refused or bad input, 3 internal error),
with the validator's findings first when the error carries them.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console

if TYPE_CHECKING:
    from aquachat.api import AquachatError
    from aquachat.planning.plan import Plan
    from aquachat.planning.validator import ValidationReport

__all__ = [
    "EXIT_INTERNAL",
    "EXIT_REFUSED",
    "OPTION_FLAGS",
    "ScenarioOpt",
    "api_errors",
    "err",
    "fail",
    "out",
    "print_plan",
    "refusal",
]

EXIT_REFUSED = 2
EXIT_INTERNAL = 3

OPTION_FLAGS: dict[str, str] = {
    "faults": "--fault",
    "out": "--out",
    "config": "--config",
    "seed": "--seed",
    "approach": "--approach",
    "llm": "--llm",
    "replanner": "--replanner",
}
"""API argument -> the CLI option that spells it, for messages that name the argument."""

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


def refusal(error: AquachatError) -> typer.Exit:
    """Print an API error as the CLI does (findings, then ``error: ...``); the exit to raise."""
    report = getattr(error, "report", None)
    if report is not None:
        err.print(report.to_text(), markup=False)
    flag = OPTION_FLAGS.get(error.param or "")
    return fail(f"{flag}: {error.detail}" if flag else str(error), error.exit_code)


@contextmanager
def api_errors() -> Iterator[None]:
    """Turn :class:`aquachat.api.AquachatError` raised in the block into the CLI's exit."""
    from aquachat.api import AquachatError

    try:
        yield
    except AquachatError as error:
        raise refusal(error) from None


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
