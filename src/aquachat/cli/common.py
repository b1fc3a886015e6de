"""Pieces every command shares: consoles, the ``error:`` exit, the API-error mapping, options
and the plan printer.

The commands call :mod:`aquachat.api`; an :class:`aquachat.api.AquachatError` becomes
``error: <message>`` on stderr and its ``exit_code`` (2 refused or bad input, 3 internal error),
with the validator's findings first when the error carries them.

Whatever the consoles print passes :func:`aquachat._input.safe_text` first (control characters,
lone surrogates, bidirectional overrides written as escapes), so text from a plan, a scenario
or a model can neither crash the output (``UnicodeEncodeError``) nor drive the terminal; user
text is never read as rich markup. :func:`reads_input` gives a command ``--max-input-mb``.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Annotated, Any, get_type_hints

import typer
from rich.console import Console
from rich.markup import escape
from rich.text import Text

from aquachat._input import InputRejected, input_size_limit, megabytes, safe_text

if TYPE_CHECKING:
    from aquachat.api import AquachatError
    from aquachat.planning.plan import Plan
    from aquachat.planning.validator import ValidationReport

__all__ = [
    "EXIT_INTERNAL",
    "EXIT_REFUSED",
    "OPTION_FLAGS",
    "MaxInputOpt",
    "SafeConsole",
    "ScenarioOpt",
    "api_errors",
    "err",
    "fail",
    "out",
    "print_plan",
    "reads_input",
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
    "memory_limit_mb": "--memory-limit-mb",
}
"""API argument -> the CLI option that spells it, for messages that name the argument."""



class SafeConsole(Console):
    """A rich console that passes every string it renders (arguments, table cells, titles)
    through :func:`~aquachat._input.safe_text` (line breaks kept); emoji codes stay text."""

    def render_str(self, text: str, **kwargs: Any) -> Text:
        """:meth:`rich.console.Console.render_str` of the printable form of ``text``."""
        return super().render_str(safe_text(text, multiline=True), **kwargs)


out = SafeConsole(highlight=False, soft_wrap=True, emoji=False)
err = SafeConsole(stderr=True, highlight=False, soft_wrap=True, emoji=False)

ScenarioOpt = Annotated[
    str | None,
    typer.Option(
        "--scenario",
        "-s",
        help="Built-in scenario id (see `aquachat scenarios`) or a YAML/JSON scenario file. "
        "Default: paper-w0.",
    ),
]


MaxInputOpt = Annotated[
    float | None,
    typer.Option(
        "--max-input-mb",
        help="Largest input file read (scenario, plan, config, run folder, transcript), MiB. "
        "Default 4, or $AQUACHAT_MAX_INPUT_MB.",
    ),
]


def reads_input(command: Callable[..., Any]) -> Callable[..., Any]:
    """The command with a ``--max-input-mb`` option: the files it reads may be that large
    (:func:`aquachat._input.input_size_limit` around the command)."""
    signature = inspect.signature(command, eval_str=True)
    if "max_input_mb" in signature.parameters:
        return command

    @functools.wraps(command)
    def with_limit(*args: Any, max_input_mb: float | None = None, **kwargs: Any) -> Any:
        try:
            limit = None if max_input_mb is None else megabytes(max_input_mb)
        except InputRejected as error:
            raise fail(str(error)) from None
        with input_size_limit(limit):
            return command(*args, **kwargs)

    option = inspect.Parameter("max_input_mb", inspect.Parameter.KEYWORD_ONLY, default=None,
                               annotation=MaxInputOpt)
    with_limit.__signature__ = signature.replace(  # type: ignore[attr-defined]
        parameters=[*signature.parameters.values(), option])
    with_limit.__annotations__ = {**get_type_hints(command, include_extras=True),
                                  "max_input_mb": MaxInputOpt}
    return with_limit


def fail(message: str, code: int = EXIT_REFUSED) -> typer.Exit:
    """Print ``error: message`` on stderr (the message printed as text, never as markup);
    return the :class:`typer.Exit` to raise."""
    err.print(f"[bold red]error:[/] {escape(safe_text(message, multiline=True))}", markup=True)
    return typer.Exit(code)


def refusal(error: AquachatError) -> typer.Exit:
    """Print an API error as the CLI does (findings, then ``error: ...``); the exit to raise."""
    report = getattr(error, "report", None)
    if report is not None:
        err.print(report.to_text(), markup=False)  # safe_text by the console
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
        table = Table(title=Text(safe_text(f"{rov}  battery {rp.battery_status}  "
                                           f"({rp.thruster_status})")))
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
            table.add_row(str(i), a.kind, Text(safe_text(a.target)), Text(safe_text(details)))
        if not rp.actions:
            table.add_row("-", "(no action)", "", "")
        out.print(table)
    out.print(report.to_text(), markup=False)
