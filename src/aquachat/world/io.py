"""Reading and writing scenario files (YAML or JSON) with errors that name field, value and rule."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from aquachat._input import InputRejected, load_json_strict, load_yaml_strict, read_text_bounded
from aquachat.world.models import Scenario

__all__ = [
    "ScenarioError",
    "dump_scenario",
    "format_validation_error",
    "load_scenario_file",
    "parse_scenario",
    "scenario_json_schema",
]


class ScenarioError(ValueError):
    """A scenario could not be read. ``problems`` lists one line per offending field."""

    def __init__(self, source: str, problems: list[str]):
        self.source = source
        self.problems = problems
        lines = "\n".join(f"  - {p}" for p in problems)
        super().__init__(f"invalid scenario {source}:\n{lines}")


def _loc(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "(top level)"


def format_validation_error(err: ValidationError) -> list[str]:
    """One line per error: ``field.path: value X: rule`` (pydantic's message)."""
    errors = err.errors(include_url=False)
    locs = [tuple(e["loc"]) for e in errors]
    lines = []
    for e in errors:
        loc = tuple(p for p in e["loc"] if not (isinstance(p, str) and p.startswith("function-")))
        n = len(e["loc"])
        if e["type"] == "too_short" and any(
            len(o) > n and o[:n] == tuple(e["loc"]) for o in locs
        ):
            continue  # a container "too short" only because its items failed: noise
        msg = e["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, ") :]
        value = e.get("input")
        shown = json.dumps(value, default=str) if not isinstance(value, Mapping) else "{...}"
        if len(shown) > 60:
            shown = shown[:57] + "..."
        if not loc and isinstance(value, Mapping):
            lines.append(msg)  # a whole-document rule; the message names its field
        elif e["type"] == "extra_forbidden":
            lines.append(f"{_loc(loc)}: unknown key (value {shown}); remove it or fix its spelling")
        elif e["type"] == "missing":
            lines.append(f"{_loc(loc)}: required field is missing")
        else:
            lines.append(f"{_loc(loc)}: value {shown}: {msg}")
    return lines


def parse_scenario(data: Any, source: str = "<data>") -> Scenario:
    """Validate a decoded scenario document (mapping) into a :class:`Scenario`.

    Raises
    ------
    ScenarioError
        With one line per invalid field (path, value, rule).
    """
    if not isinstance(data, Mapping):
        raise ScenarioError(source, [f"(top level): expected a mapping, got {type(data).__name__}"])
    try:
        return Scenario.model_validate(dict(data))
    except ValidationError as err:
        raise ScenarioError(source, format_validation_error(err)) from None


def load_scenario_file(path: str | Path, *, max_bytes: int | None = None) -> Scenario:
    """Read a scenario from a ``.yaml``/``.yml`` or ``.json`` file, boundedly and strictly.

    The file must be a regular file of at most the input size limit (default 4 MiB, see
    :mod:`aquachat._input`), UTF-8; YAML is read without tags, with few aliases, no duplicate
    keys and bounded nesting; JSON as exactly one document without duplicate keys or NaN.

    Parameters
    ----------
    path : str or Path
        The file (``.json`` is read as JSON, anything else as YAML).
    max_bytes : int, optional
        Size limit, bytes (default: the limit in force, :func:`aquachat._input.max_input_bytes`).

    Raises
    ------
    ScenarioError
        The file cannot be read, is too large or not a regular file, is not valid (strict)
        YAML/JSON, or a field is invalid (path, value and rule).
    """
    p = Path(path)
    try:
        text = read_text_bounded(p, what="scenario file", max_bytes=max_bytes)
    except InputRejected as err:
        raise ScenarioError(str(p), [f"cannot read file: {q}" for q in err.problems]) from None
    try:
        if p.suffix.lower() == ".json":
            data = load_json_strict(text, source=str(p), what="scenario file")
        else:
            data = load_yaml_strict(text, source=str(p), what="scenario file")
    except InputRejected as err:
        kind = p.suffix.lstrip(".") or "YAML"
        raise ScenarioError(str(p), [f"not valid {kind}: {q}" for q in err.problems]) from None
    return parse_scenario(data, str(p))


def dump_scenario(scenario: Scenario, fmt: str = "yaml") -> str:
    """Serialise a scenario to YAML or JSON text (round-trips through :func:`parse_scenario`)."""
    data = scenario.model_dump(mode="json", exclude_none=True)
    if fmt == "json":
        return json.dumps(data, indent=2) + "\n"
    if fmt == "yaml":
        return yaml.safe_dump(data, sort_keys=False)
    raise ValueError(f"format {fmt!r} not supported; use 'yaml' or 'json'")


def scenario_json_schema() -> dict[str, Any]:
    """The JSON Schema of scenario files."""
    schema = Scenario.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "aquachat scenario"
    return schema
