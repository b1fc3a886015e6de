"""Command-line interface: ``aquachat``.

Exit codes: 0 success / valid plan; 1 ``validate``: the plan is invalid, ``simulate``/``mission``:
the mission failed; 2 refused instruction, infeasible mission, or bad input (unreadable or invalid
scenario or plan file); 3 internal error. Errors go to stderr.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from aquachat.cli_support import (
    ScenarioOpt,
    interpret_or_fail,
    plan_or_fail,
    print_plan,
    read_text_or_fail,
)
from aquachat.cli_support import fail as _fail
from aquachat.cli_support import load_scenario as _load_scenario
from aquachat.cli_support import out as _out

__all__ = ["app", "main"]

app = typer.Typer(
    name="aquachat",
    help="Verified LLM-assisted multi-ROV inspection planning for aquaculture net pens.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
scenario_app = typer.Typer(
    no_args_is_help=True, help="Show built-in scenarios and the file schema."
)
app.add_typer(scenario_app, name="scenario")

def _register_subapps() -> None:
    from aquachat.bench.cli import app as bench_app

    app.add_typer(bench_app, name="bench", help="Reproduce and extend the paper's experiments.")


_register_subapps()



# ---------------------------------------------------------------------------------- scenarios
@app.command("scenarios")
def scenarios_cmd(
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable list.")] = False,
) -> None:
    """List the built-in scenarios (the worlds of CASES.md)."""
    from aquachat.world import list_scenarios

    rows = list_scenarios()
    if as_json:
        _out.print_json(data=[r.__dict__ for r in rows])
        return
    table = Table(title="built-in scenarios")
    for col in ("id", "version", "cages", "stations", "ROVs", "title"):
        table.add_column(col)
    for r in rows:
        counts = (r.version, r.n_cages, r.n_stations, r.n_rovs)
        table.add_row(r.id, *map(str, counts), r.title)
    _out.print(table)


@scenario_app.command("show")
def scenario_show(
    ref: Annotated[str, typer.Argument(help="Scenario id or file.")],
    fmt: Annotated[str, typer.Option("--format", "-f", help="yaml or json")] = "yaml",
) -> None:
    """Print a scenario as YAML (default) or JSON."""
    from aquachat.world import dump_scenario

    if fmt not in ("yaml", "json"):
        raise _fail(f"--format: value {fmt!r}: must be 'yaml' or 'json'")
    sys.stdout.write(dump_scenario(_load_scenario(ref), fmt))


@scenario_app.command("schema")
def scenario_schema() -> None:
    """Print the JSON Schema of scenario files."""
    from aquachat.world import scenario_json_schema

    sys.stdout.write(json.dumps(scenario_json_schema(), indent=2) + "\n")


@scenario_app.command("capability")
def scenario_capability(
    ref: Annotated[
        str | None, typer.Argument(help="Scenario id or file (default paper-w0).")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable report.")] = False,
) -> None:
    """How much control authority each ROV's thruster faults leave (rule 6 and force per DOF)."""
    from aquachat.planning.controllability import controllability_report

    world = _load_scenario(ref)
    reports = {r.id: controllability_report(r.K, r.health_factors) for r in world.rovs}
    if as_json:
        _out.print_json(data={k: v.to_dict() for k, v in reports.items()})
        return
    for rov_id, rep in reports.items():
        _out.print(rep.to_text(rov_id), markup=False)


# ---------------------------------------------------------------------------------- plan
@app.command("plan")
def plan_cmd(
    instruction: Annotated[
        str, typer.Argument(help='Operator instruction, e.g. "Inspect all fish nets".')
    ],
    scenario: ScenarioOpt = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the plan as the paper's JSON document.")
    ] = False,
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Also write the paper-JSON plan to this file."),
    ] = None,
    time_limit: Annotated[
        float, typer.Option("--time-limit", min=0.01, help="Planner time limit (s).")
    ] = 10.0,
) -> None:
    """Turn an instruction into a verified plan (offline: rule interpreter + exact planner)."""
    from aquachat.planning.interpret import describe_intent

    world = _load_scenario(scenario)
    intent = interpret_or_fail(instruction, world)
    result, report = plan_or_fail(world, intent, time_limit)
    doc = result.plan.to_paper_json()
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    if as_json:
        sys.stdout.write(json.dumps(doc, indent=2) + "\n")
        return
    _out.print(f"[bold]{world.id}[/] v{world.version}: {describe_intent(intent, world)}")
    print_plan(result.plan, report)
    gap = "proven optimal" if result.optimal else f"gap {100 * result.gap:.2f} %"
    _out.print(
        f"total travel {result.total_distance_m:.2f} m (lower bound "
        f"{result.lower_bound_m:.2f} m, {gap}), planned in {1000 * result.wall_time_s:.1f} ms"
    )


# ---------------------------------------------------------------------------------- validate
@app.command("validate")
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
    """Validate a plan file against a scenario: exit 0 valid, 1 invalid, 2 unreadable input."""
    from aquachat.planning.validator import validate_plan

    world = _load_scenario(scenario)
    text = read_text_or_fail(plan_file, "plan file")
    intent = None if instruction is None else interpret_or_fail(instruction, world)
    report = validate_plan(text, world, intent)
    if as_json:
        sys.stdout.write(report.to_json() + "\n")
    else:
        _out.print(report.to_text(), markup=False)
    raise typer.Exit(0 if report.valid else 1)


# ---------------------------------------------------------------------------------- mission
def _register_mission_commands() -> None:
    from aquachat.mission.cli import mission_cmd, simulate_cmd

    app.command("simulate")(simulate_cmd)
    app.command("mission")(mission_cmd)


_register_mission_commands()


def main() -> None:
    """Console-script entry point."""
    app()
