"""``aquachat plan`` and ``aquachat validate``: instruction -> verified plan; plan file -> findings.

Thin layers over :func:`aquachat.api.plan` and :func:`aquachat.api.validate`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from aquachat import api
from aquachat.cli.common import ScenarioOpt, api_errors, out, print_plan, reads_input
from aquachat.cli.llm import (
    ApproachOpt,
    FallbackOpt,
    LLMOpt,
    OperatorOpt,
    RepairOpt,
    RoundsOpt,
    TranscriptOpt,
    approach_options,
    print_approach_summary,
)

__all__ = ["plan_cmd", "register", "validate_cmd"]

TimeLimitOpt = Annotated[
    float, typer.Option("--time-limit", min=0.01, help="Planner time limit (s).")
]


def plan_cmd(
    instruction: Annotated[
        str, typer.Argument(help='Operator instruction, e.g. "Inspect all fish nets".')
    ],
    scenario: ScenarioOpt = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the plan as the paper's JSON document.")
    ] = False,
    out_file: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Also write the paper-JSON plan to this file."),
    ] = None,
    time_limit: TimeLimitOpt = 10.0,
    approach: ApproachOpt = "exact",
    llm: LLMOpt = None,
    transcript: TranscriptOpt = None,
    fallback: FallbackOpt = None,
    repair: RepairOpt = 0,
    rounds: RoundsOpt = None,
    operator: OperatorOpt = "terminal",
    explain_words: Annotated[
        bool, typer.Option("--explain", help="Also print which words produced which part of "
                           "the intent (rule interpreter).")
    ] = False,
) -> None:
    """Turn an instruction into a verified plan (default offline: rule interpreter + exact
    planner; --approach clp|hap|mas|llm+exact|auto with --llm for a language model). Exit 1
    when a model approach ends without a valid plan."""
    from aquachat.planning.interpret import describe_intent

    options = approach_options(approach, llm, transcript, fallback, repair, rounds, operator)
    with api_errors():
        world = api.load_scenario(scenario)
        result = api.plan(instruction, world, time_limit_s=time_limit, **options)
    if not result.valid:
        if result.plan is not None and result.report is not None:
            print_plan(result.plan, result.report)
        print_approach_summary(result)
        raise typer.Exit(1)
    assert result.plan is not None and result.report is not None
    doc = result.plan.to_paper_json()
    if out_file is not None:
        out_file.parent.mkdir(parents=True, exist_ok=True)
        out_file.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    if as_json:
        sys.stdout.write(json.dumps(doc, indent=2) + "\n")
        return
    if result.intent is not None:
        out.print(f"[bold]{world.id}[/] v{world.version}: {describe_intent(result.intent, world)}")
        if explain_words:
            from aquachat.planning.interpret import explain

            for span in explain(instruction, world):
                words = f"'{span.text}'" if span.text else "(the whole instruction)"
                out.print(f"  {words} -> {span.part}", markup=False, highlight=False)
    print_plan(result.plan, result.report)
    exact = result.exact
    if exact is not None:
        gap = "proven optimal" if exact.optimal else f"gap {100 * exact.gap:.2f} %"
        out.print(
            f"total travel {exact.total_distance_m:.2f} m (lower bound "
            f"{exact.lower_bound_m:.2f} m, {gap}), planned in {1000 * exact.wall_time_s:.1f} ms"
        )
    print_approach_summary(result)


def validate_cmd(
    plan_file: Annotated[Path, typer.Argument(help="Plan document (the paper's JSON format).")],
    scenario: ScenarioOpt = None,
    instruction: Annotated[
        str | None,
        typer.Option("--instruction", "-i", help="Check the task rule against this instruction "
                     "(default: inspect all cages)."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Findings as JSON.")] = False,
) -> None:
    """Validate a plan file against a scenario: exit 0 valid, 1 invalid, 2 unreadable input
    (the file must hold exactly one JSON object)."""
    with api_errors():
        world = api.load_scenario(scenario)
        text = api.read_plan_file(plan_file)
        report = api.validate(text, world, instruction=instruction)
    if as_json:
        sys.stdout.write(report.to_json() + "\n")
    else:
        out.print(report.to_text(), markup=False)
    raise typer.Exit(0 if report.valid else 1)


def register(app: typer.Typer) -> None:
    """Add ``plan`` and ``validate`` to the application."""
    app.command("plan")(reads_input(plan_cmd))
    app.command("validate")(reads_input(validate_cmd))
