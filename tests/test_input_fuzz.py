"""Fuzz tests (hypothesis) of the scenario and plan readers (issue 10): random bytes, random
nested documents, token soup with anchors, aliases and tags, and mutated valid files. Each
reader either returns its result or raises the package's own error (``ScenarioError``,
``aquachat.api.InputError``); never another exception, never a traceback from the command
line; every example within a deadline, the process's peak memory bounded."""

from __future__ import annotations

import json
import resource
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import aquachat
from aquachat.api import InputError
from aquachat.bench.cases import paper_example_plan_text
from aquachat.cli import app
from aquachat.planning.validator import ValidationReport
from aquachat.world import (
    Scenario,
    ScenarioError,
    builtin_scenario,
    dump_scenario,
    load_scenario_file,
)
from aquachat.world.registry import KNOWN_SCENARIO_IDS

FUZZ = settings(max_examples=120, deadline=3000, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])
"""Deterministic examples (the same on every run and machine); 3 s per example at most. The
memory fixture wraps the whole test on purpose (peak over all its examples)."""

MAX_RSS_GROWTH_MB = 300
"""How much the process's peak resident memory may grow over one fuzz test, MiB."""

runner = CliRunner()
W0 = builtin_scenario("paper-w0")
SCENARIO_TEXTS = [dump_scenario(builtin_scenario(sid)) for sid in KNOWN_SCENARIO_IDS]
SCENARIO_JSON = [dump_scenario(builtin_scenario(sid), "json") for sid in ("paper-w0", "farm-w9")]
PLAN_TEXTS = [paper_example_plan_text(), json.dumps(json.loads(paper_example_plan_text()))]

_YAML_TOKENS = ["&a ", "&b ", "*a", "*b", "[", "]", "{", "}", ": ", "- ", "\n", "  ", "!!str ",
                "!!python/object:os.system ", "!x ", "<<: ", "'", '"', "lol", "1", "-2.5e3",
                "yes", "~", ", ", "# c", "---", "...", "? ", "|", ">", "\t", "%TAG ", "id",
                "cages", "rovs", "battery", "x", "\\ud800", "\x00", "\u202e", "9" * 40]
_JSON_TOKENS = ["{", "}", "[", "]", ":", ",", '"ROV1"', '"Plan"', '"move_to(\'cage_1\')"',
                "1", "-0.5e2", "NaN", "Infinity", "true", "null", " ", "\n", '"\\ud800"', '"',
                "\\", '"BatteryStatus"', '"40%"', "1e999", "9" * 30]

_scalars = (st.none() | st.booleans() | st.integers(-10**6, 10**6)
            | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=12))
_nested = st.recursive(
    _scalars,
    lambda kids: st.lists(kids, max_size=5) | st.dictionaries(st.text(max_size=8), kids,
                                                              max_size=5),
    max_leaves=40,
)
_scenario_like = st.fixed_dictionaries(
    {"id": st.text(max_size=8)},
    optional={"cages": _nested, "rovs": _nested, "docking_stations": _nested,
              "version": _scalars, "title": _scalars, "extra": _nested},
)


def _mutated(texts: list[str], tokens: list[str]) -> st.SearchStrategy[str]:
    """A valid text with up to 6 edits: a token inserted, a span deleted or replaced."""

    @st.composite
    def build(draw: st.DrawFn) -> str:
        text = draw(st.sampled_from(texts))
        for _ in range(draw(st.integers(1, 6))):
            at = draw(st.integers(0, len(text)))
            op = draw(st.sampled_from(("insert", "delete", "replace", "duplicate")))
            span = draw(st.integers(1, 12))
            token = draw(st.sampled_from(tokens) | st.text(max_size=4))
            if op == "insert":
                text = text[:at] + token + text[at:]
            elif op == "delete":
                text = text[:at] + text[at + span:]
            elif op == "replace":
                text = text[:at] + token + text[at + span:]
            else:
                text = text[:at] + text[at:at + 40] * draw(st.integers(2, 20)) + text[at:]
        return text

    return build()


def _soup(tokens: list[str]) -> st.SearchStrategy[str]:
    return st.lists(st.sampled_from(tokens), max_size=80).map("".join)


@pytest.fixture
def bounded_memory():
    """Fails the test if the process's peak resident memory grew by more than
    :data:`MAX_RSS_GROWTH_MB` (ru_maxrss is in KiB on Linux)."""
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    yield
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert grown_mb < MAX_RSS_GROWTH_MB, f"peak memory grew by {grown_mb:.0f} MiB"


def _read_scenario(data: bytes, suffix: str) -> None:
    """The scenario reader on a file's bytes: a Scenario, or ScenarioError; nothing else."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"world{suffix}"
        path.write_bytes(data)
        try:
            assert isinstance(load_scenario_file(path), Scenario)
        except ScenarioError as err:
            assert err.problems and str(err).startswith("invalid scenario")


def _read_plan(data: bytes) -> None:
    """The plan-file reader and the validator: a report, or InputError; nothing else."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "plan.json"
        path.write_bytes(data)
        try:
            assert isinstance(aquachat.validate(path, W0), ValidationReport)
        except InputError as err:
            assert err.exit_code == 2 and "plan file" in str(err)


# ------------------------------------------------------------------------------ scenarios
@FUZZ
@given(data=st.binary(max_size=2048), suffix=st.sampled_from([".yaml", ".json", ".yml"]))
def test_scenario_reader_on_random_bytes(bounded_memory, data: bytes, suffix: str) -> None:
    _read_scenario(data, suffix)


@FUZZ
@given(doc=_scenario_like | _nested, as_json=st.booleans())
def test_scenario_reader_on_random_documents(bounded_memory, doc: object, as_json: bool) -> None:
    text = json.dumps(doc) if as_json else yaml.safe_dump(doc, allow_unicode=True)
    _read_scenario(text.encode("utf-8", "surrogatepass"), ".json" if as_json else ".yaml")


@FUZZ
@given(text=_soup(_YAML_TOKENS) | _mutated(SCENARIO_TEXTS, _YAML_TOKENS))
def test_scenario_reader_on_yaml_soup_and_mutated_worlds(bounded_memory, text: str) -> None:
    _read_scenario(text.encode("utf-8", "surrogatepass"), ".yaml")


@FUZZ
@given(text=_mutated(SCENARIO_JSON, _JSON_TOKENS))
def test_scenario_reader_on_mutated_json_worlds(bounded_memory, text: str) -> None:
    _read_scenario(text.encode("utf-8", "surrogatepass"), ".json")


# ---------------------------------------------------------------------------------- plans
@FUZZ
@given(data=st.binary(max_size=2048))
def test_plan_reader_on_random_bytes(bounded_memory, data: bytes) -> None:
    _read_plan(data)


@FUZZ
@given(doc=st.dictionaries(st.sampled_from(["ROV1", "ROV2", "ROV9", ""]) | st.text(max_size=6),
                           _nested, max_size=3) | _nested)
def test_plan_reader_on_random_documents(bounded_memory, doc: object) -> None:
    _read_plan(json.dumps(doc).encode())


@FUZZ
@given(text=_soup(_JSON_TOKENS) | _mutated(PLAN_TEXTS, _JSON_TOKENS))
def test_plan_reader_on_json_soup_and_mutated_plans(bounded_memory, text: str) -> None:
    _read_plan(text.encode("utf-8", "surrogatepass"))


@settings(FUZZ, max_examples=40)
@given(text=_soup(_JSON_TOKENS) | _mutated(PLAN_TEXTS, _JSON_TOKENS))
def test_validate_command_never_shows_a_traceback(bounded_memory, text: str) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "plan.json"
        path.write_bytes(text.encode("utf-8", "surrogatepass"))
        res = runner.invoke(app, ["validate", str(path), "--scenario", "paper-w0"])
    assert res.exit_code in (0, 1, 2), res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert "Traceback" not in res.output
    if res.exit_code == 2:
        assert res.stderr.count("error:") == 1 and res.stdout == ""
