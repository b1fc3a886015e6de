"""Registry of built-in, versioned scenarios (CASES.md ids); resolution of ``ID|FILE`` arguments."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path

from aquachat._input import InputRejected, load_yaml_strict
from aquachat.world.io import ScenarioError, load_scenario_file, parse_scenario
from aquachat.world.models import Scenario

__all__ = [
    "BUILTIN_SCENARIO_IDS",
    "DEFAULT_SCENARIO_ID",
    "FARM_SCENARIO_IDS",
    "FLEET_SCENARIO_IDS",
    "KNOWN_SCENARIO_IDS",
    "ScenarioInfo",
    "builtin_scenario",
    "list_scenarios",
    "resolve_scenario",
]

#: Built-in scenario ids, in the order CASES.md introduces them.
BUILTIN_SCENARIO_IDS: tuple[str, ...] = (
    "paper-w0",
    "paper-w4",
    "paper-s1",
    "paper-s2",
    "paper-s3",
    "paper-s4",
    "paper-final",
)

#: Further built-in worlds, beyond the paper's (3-4 ROVs, 7+ cages; the interpreter's paraphrase
#: corpus runs on them). Resolvable like the CASES.md ids, but not listed among them.
FARM_SCENARIO_IDS: tuple[str, ...] = ("farm-w7", "farm-w9")

#: Fleet-scale built-in worlds (issue 14: many ROVs, dozens of cages); not in the corpus.
FLEET_SCENARIO_IDS: tuple[str, ...] = ("farm-6x20",)

#: Every id :func:`builtin_scenario` and :func:`resolve_scenario` accept.
KNOWN_SCENARIO_IDS: tuple[str, ...] = (BUILTIN_SCENARIO_IDS + FARM_SCENARIO_IDS
                                       + FLEET_SCENARIO_IDS)

#: The paper's world, used when no scenario is given.
DEFAULT_SCENARIO_ID = "paper-w0"


@dataclass(frozen=True)
class ScenarioInfo:
    """One registry row."""

    id: str
    version: int
    title: str
    n_cages: int
    n_stations: int
    n_rovs: int


@cache
def _load_builtin(scenario_id: str) -> Scenario:
    source = f"builtin:{scenario_id}"
    text = resources.files("aquachat.world").joinpath("builtin", f"{scenario_id}.yaml").read_text(
        encoding="utf-8"
    )
    try:
        data = load_yaml_strict(text, source=source)
    except InputRejected as err:
        raise ScenarioError(err.source, err.problems) from None
    return parse_scenario(data, source)


def builtin_scenario(scenario_id: str) -> Scenario:
    """A built-in scenario by id (``paper-w0`` ...). Accepts ``id@version`` to pin a version.

    Raises
    ------
    KeyError
        Unknown id or version, with the list of known ids.
    """
    sid, _, ver = scenario_id.partition("@")
    if sid not in KNOWN_SCENARIO_IDS:
        raise KeyError(
            f"unknown scenario id {sid!r}; built-in ids: {', '.join(KNOWN_SCENARIO_IDS)}"
        )
    sc = _load_builtin(sid)
    if ver and ver.lstrip("v") != str(sc.version):
        raise KeyError(f"scenario {sid!r} has version {sc.version}, not {ver!r}")
    return sc


def list_scenarios() -> list[ScenarioInfo]:
    """Rows describing every built-in scenario."""
    rows = []
    for sid in BUILTIN_SCENARIO_IDS:
        s = builtin_scenario(sid)
        rows.append(
            ScenarioInfo(
                s.id, s.version, s.title, len(s.cages), len(s.docking_stations), len(s.rovs)
            )
        )
    return rows


def resolve_scenario(ref: str | None) -> Scenario:
    """Resolve a CLI ``--scenario`` value: a built-in id, or a path to a YAML/JSON file.

    Raises
    ------
    ScenarioError
        The file is missing or invalid, or the id is unknown.
    """
    if ref is None:
        return builtin_scenario(DEFAULT_SCENARIO_ID)
    if ref.partition("@")[0] in KNOWN_SCENARIO_IDS:
        try:
            return builtin_scenario(ref)
        except KeyError as err:
            raise ScenarioError(ref, [str(err.args[0])]) from None
    p = Path(ref)
    if p.suffix.lower() in {".yaml", ".yml", ".json"} or p.exists():
        return load_scenario_file(p)
    raise ScenarioError(
        ref,
        [f"not a built-in scenario id ({', '.join(KNOWN_SCENARIO_IDS)}) nor an existing file"],
    )
