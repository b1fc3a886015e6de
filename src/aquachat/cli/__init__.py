"""Command-line interface: ``aquachat``, a thin layer over :mod:`aquachat.api`.

Exit codes: 0 success / valid plan; 1 ``validate``: the plan is invalid, ``plan``/``mission``
with a model approach: no valid plan, ``simulate``/``mission``/``rerun``: the mission failed;
2 refused instruction, infeasible mission, or bad input (unreadable or invalid scenario, plan or
config file); 3 internal error. Errors go to stderr.

Commands by module: :mod:`~aquachat.cli.scenario` (``scenarios``, ``scenario ...``),
:mod:`~aquachat.cli.plan` (``plan``, ``validate``), :mod:`~aquachat.cli.mission` (``simulate``,
``mission``, ``rerun``), :mod:`~aquachat.cli.bench` (``bench ...``); shared pieces in
:mod:`~aquachat.cli.common`. No domain package imports this package or typer.
"""

from __future__ import annotations

import typer

from aquachat.cli import bench, console, llm, mission, plan, scenario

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
    """Console-script entry point."""
    app()
