"""Command-line interface: ``aquachat``, a thin layer over :mod:`aquachat.api`.

Exit codes: 0 success / valid plan; 1 ``validate``: the plan is invalid, ``plan``/``mission``
with a model approach: no valid plan, ``simulate``/``mission``/``rerun``: the mission failed;
2 refused instruction, infeasible mission, or bad input (unreadable or invalid scenario, plan or
config file); 3 internal error (a planner's plan the validator rejects, or any exception the
commands do not expect: :func:`main` prints its traceback and one ``error: internal error: ...``
line). Errors go to stderr.

Commands by module: :mod:`~aquachat.cli.scenario` (``scenarios``, ``scenario ...``),
:mod:`~aquachat.cli.plan` (``plan``, ``validate``), :mod:`~aquachat.cli.mission` (``simulate``,
``mission``, ``rerun``), :mod:`~aquachat.cli.bench` (``bench ...``); shared pieces in
:mod:`~aquachat.cli.common`. No domain package imports this package or typer.
"""

from __future__ import annotations

import traceback

import typer

from aquachat.cli import bench, console, llm, mission, plan, scenario
from aquachat.cli.common import EXIT_INTERNAL, err, fail

__all__ = ["app", "main"]

app = typer.Typer(
    name="aquachat",
    help="Verified LLM-assisted multi-ROV inspection planning for aquaculture net pens.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
scenario.register(app)
app.add_typer(bench.app, name="bench", help="Reproduce and extend the paper's experiments.")
plan.register(app)
llm.register(app)
mission.register(app)
console.register(app)


def main() -> None:
    """Console-script entry point.

    An exception no command expected (a bug) exits 3, not Python's 1 (which would read as "plan
    invalid" or "mission failed"): its traceback on stderr for the bug report, then
    ``error: internal error: <type>: <message>``.
    """
    try:
        app()
    except Exception as error:  # the last line of defence: a bug is exit 3
        err.print(traceback.format_exc(), markup=False, highlight=False)
        fail(f"internal error: {type(error).__name__}: {error} (a bug in aquachat; the "
             "traceback above says where)", EXIT_INTERNAL)
        raise SystemExit(EXIT_INTERNAL) from None
