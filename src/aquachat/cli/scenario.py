"""``aquachat scenarios`` and ``aquachat scenario show|schema|capability``."""

from __future__ import annotations

import json
import sys
from typing import Annotated

import typer
from rich.table import Table

from aquachat.cli.common import api_errors, fail, out, reads_input

__all__ = ["register", "scenario_app"]

scenario_app = typer.Typer(
    no_args_is_help=True, help="Show built-in scenarios and the file schema."
)


def scenarios_cmd(
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable list.")] = False,
) -> None:
    """List the built-in scenarios (the worlds of CASES.md)."""
    from aquachat.world import list_scenarios

    rows = list_scenarios()
    if as_json:
        out.print_json(data=[r.__dict__ for r in rows])
        return
    table = Table(title="built-in scenarios")
    for col in ("id", "version", "cages", "stations", "ROVs", "title"):
        table.add_column(col)
    for r in rows:
        counts = (r.version, r.n_cages, r.n_stations, r.n_rovs)
        table.add_row(r.id, *map(str, counts), r.title)
    out.print(table)


@scenario_app.command("show")
@reads_input
def scenario_show(
    ref: Annotated[str, typer.Argument(help="Scenario id or file.")],
    fmt: Annotated[str, typer.Option("--format", "-f", help="yaml or json")] = "yaml",
) -> None:
    """Print a scenario as YAML (default) or JSON."""
    from aquachat.api import load_scenario
    from aquachat.world import dump_scenario

    if fmt not in ("yaml", "json"):
        raise fail(f"--format: value {fmt!r}: must be 'yaml' or 'json'")
    with api_errors():
        world = load_scenario(ref)
    sys.stdout.write(dump_scenario(world, fmt))


@scenario_app.command("schema")
def scenario_schema() -> None:
    """Print the JSON Schema of scenario files."""
    from aquachat.world import scenario_json_schema

    sys.stdout.write(json.dumps(scenario_json_schema(), indent=2) + "\n")


@scenario_app.command("capability")
@reads_input
def scenario_capability(
    ref: Annotated[
        str | None, typer.Argument(help="Scenario id or file (default paper-w0).")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable report.")] = False,
) -> None:
    """How much control authority each ROV's thruster faults leave (rule 6 and force per DOF)."""
    from aquachat.api import load_scenario
    from aquachat.planning.controllability import controllability_report

    with api_errors():
        world = load_scenario(ref)
    reports = {r.id: controllability_report(r.K, r.health_factors) for r in world.rovs}
    if as_json:
        out.print_json(data={k: v.to_dict() for k, v in reports.items()})
        return
    for rov_id, rep in reports.items():
        out.print(rep.to_text(rov_id), markup=False)


def register(app: typer.Typer) -> None:
    """Add ``scenarios`` and the ``scenario`` group to the application."""
    app.add_typer(scenario_app, name="scenario")
    app.command("scenarios")(scenarios_cmd)
