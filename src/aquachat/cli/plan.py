"""``aquachat plan`` and ``aquachat validate``: instruction -> verified plan; plan file -> findings.

Thin layers over :func:`aquachat.api.plan` and :func:`aquachat.api.validate`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from aquachat import api
from aquachat.cli.common import ScenarioOpt, api_errors, err, out, print_plan, reads_input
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

if TYPE_CHECKING:
    from aquachat.planning.exact import ExactResult
    from aquachat.planning.plan import Plan
    from aquachat.planning.validator import ValidationReport

__all__ = ["TABLE_MAX_ACTIONS", "MakespanToleranceOpt", "ObjectiveOpt", "objective_line",
           "plan_cmd", "register", "validate_cmd"]

#: Most plan actions printed as tables; a larger plan is summarised one line per ROV (the full
#: plan with --json or --out): rich needs about 2 ms per table row.
TABLE_MAX_ACTIONS = 2000

TimeLimitOpt = Annotated[
    float, typer.Option("--time-limit", min=0.01, help="Planner time limit (s): at any size "
                        "the best valid plan found by then (the output says when it stopped).")
]
ObjectiveOpt = Annotated[
    str | None, typer.Option("--objective", help="What the exact planner minimises after the "
                             "fewest dockings: makespan (mission completion time of the "
                             "executor's timing model; the default), distance (total travel, "
                             "the paper's measure) or energy (fleet Wh).", show_default=False)
]
MakespanToleranceOpt = Annotated[
    float | None, typer.Option("--makespan-tolerance", help="Makespan objective (s, >= 0; "
                               "default 5): the exact planner returns the plan of least total "
                               "travel among those within this many seconds of the least "
                               "makespan; 0: the least makespan alone.", show_default=False)
]
MemoryLimitOpt = Annotated[
    float | None, typer.Option("--memory-limit-mb", min=1.0, help="Planner memory budget "
                               "(MiB, exact approach; default 2048): larger worlds are planned "
                               "in its scale mode, or refused (exit 2) when even that won't fit.")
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
    memory_limit_mb: MemoryLimitOpt = None,
    objective: ObjectiveOpt = None,
    makespan_tolerance: MakespanToleranceOpt = None,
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
        result = api.plan(instruction, world, time_limit_s=time_limit,
                          memory_limit_mb=memory_limit_mb, objective=objective,
                          makespan_tolerance_s=makespan_tolerance, **options)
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
        if result.exact is not None and result.exact.stopped_by:
            err.print(f"note: the planner was stopped by the {result.exact.stopped_by} "
                      f"({result.exact.stopped_in}): the best valid plan found so far, not "
                      "proven optimal", markup=False)
        return
    if result.intent is not None:
        out.print(f"[bold]{world.id}[/] v{world.version}: {describe_intent(result.intent, world)}")
        if explain_words:
            from aquachat.planning.interpret import explain

            for span in explain(instruction, world):
                words = f"'{span.text}'" if span.text else "(the whole instruction)"
                out.print(f"  {words} -> {span.part}", markup=False, highlight=False)
    if sum(len(rp.actions) for rp in result.plan.rovs.values()) > TABLE_MAX_ACTIONS:
        _print_plan_summary(result.plan, result.report)
    else:
        print_plan(result.plan, result.report)
    exact = result.exact
    if exact is not None:
        by_distance = exact.objective == "distance"
        if not by_distance:
            travel = f"not minimised; least-travel bound {exact.lower_bound_m:.2f} m"
        else:
            travel = (f"lower bound {exact.lower_bound_m:.2f} m, "
                      + (f"proven {exact.optimality}" if exact.optimal
                         else f"gap {100 * exact.gap:.2f} %"))
        out.print(f"objective {exact.objective} (after the fewest dockings"
                  + (", the default)" if objective is None and approach == "exact" else ")"),
                  markup=False)
        out.print(f"total travel {exact.total_distance_m:.2f} m ({travel}), planned in "
                  f"{1000 * exact.wall_time_s:.1f} ms", markup=False)
        if not by_distance:
            out.print(f"{exact.objective} {objective_line(exact)}", markup=False)
        if exact.stopped_by:
            out.print(f"stopped by the {exact.stopped_by} ({exact.stopped_in}): the best valid "
                      f"plan found so far ({exact.method} mode), not proven optimal")
    print_approach_summary(result)


def objective_line(exact: ExactResult) -> str:
    """``"2429.41 s (lower bound 2429.41 s, proven optimal at the nominal standoff 3.0 m)"``:
    the objective's value, bound and state (gap when not proven); a plan the makespan
    tolerance chose over the least makespan says so: ``"3489.75 s (least 3489.52 s + tolerance
    5 s: least travel within it; lower bound 3489.52 s, proven ...)"``."""
    state = (f"proven {exact.optimality}" if exact.optimal
             else f"gap {100 * exact.objective_gap:.2f} %")
    within = ""
    over = exact.objective_value - exact.objective_lower_bound
    if exact.makespan_tolerance_s > 0 and over > 1e-6 * exact.objective_value:
        within = (f"least {exact.least_makespan_s:.2f} s + tolerance "
                  f"{exact.makespan_tolerance_s:g} s: least travel within it; ")
    return (f"{exact.objective_value:.2f} {exact.objective_unit} ({within}lower bound "
            f"{exact.objective_lower_bound:.2f} {exact.objective_unit}, {state})")


def _print_plan_summary(plan: Plan, report: ValidationReport) -> None:
    """One line per ROV (actions, cages, dockings, final station) and the validation text."""
    from aquachat.planning.plan import MoveTo

    n = sum(len(rp.actions) for rp in plan.rovs.values())
    out.print(f"{n} actions (over {TABLE_MAX_ACTIONS}: one line per ROV; --json or --out for "
              "the whole plan)", markup=False)
    for rov, rp in plan.items():
        docks = sum(1 for a in rp.actions[:-1] if isinstance(a, MoveTo) and a.is_docking)
        out.print(f"{rov}: {len(rp.actions)} actions, {len(rp.inspected)} cages inspected, "
                  f"{docks} intermediate docking(s), ends at {rp.final_target or 'its start'}; "
                  f"battery {rp.battery_status} ({rp.thruster_status})", markup=False)
    out.print(report.to_text(), markup=False)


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
