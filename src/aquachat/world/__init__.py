"""World model: farm, cages, docking stations, ROVs, scenario files and built-in scenarios."""

from aquachat.world.io import (
    ScenarioError,
    dump_scenario,
    load_scenario_file,
    parse_scenario,
    scenario_json_schema,
)
from aquachat.world.models import (
    BLUEROV2_K_ROWS,
    ROV,
    Cage,
    DockingStation,
    RuleSettings,
    Scenario,
    Workspace,
)
from aquachat.world.registry import (
    BUILTIN_SCENARIO_IDS,
    DEFAULT_SCENARIO_ID,
    ScenarioInfo,
    builtin_scenario,
    list_scenarios,
    resolve_scenario,
)

__all__ = [
    "BLUEROV2_K_ROWS",
    "BUILTIN_SCENARIO_IDS",
    "DEFAULT_SCENARIO_ID",
    "ROV",
    "Cage",
    "DockingStation",
    "RuleSettings",
    "Scenario",
    "ScenarioError",
    "ScenarioInfo",
    "Workspace",
    "builtin_scenario",
    "dump_scenario",
    "list_scenarios",
    "load_scenario_file",
    "parse_scenario",
    "resolve_scenario",
    "scenario_json_schema",
]
