"""The committed transcripts (one per approach, CASES.md case 1, recorded from the bundled
Gemma 3 270M by record_transcripts.py) replay bit for bit, through the API and through the
documented command, and each plan is judged valid or not exactly as the validator judges it."""

from __future__ import annotations

from importlib import resources
from typing import Any

import pytest
from typer.testing import CliRunner

from aquachat.approaches import PlanResult, SimulatedOperator, plan_instruction
from aquachat.bench.cases import get_case
from aquachat.cli import app
from aquachat.llm import make_client, read_transcript
from aquachat.llm.reply import read_plan_reply
from aquachat.planning.validator import validate_plan

CASE = get_case("prompt-1")
#: approach -> (file, API options, CLI options) of the recording (record_transcripts.py).
REPLAYS: dict[str, tuple[str, dict[str, Any], list[str]]] = {
    "clp": ("prompt-1_clp.jsonl", {}, []),
    "hap": ("prompt-1_hap.jsonl", {"max_rounds": 2}, ["--rounds", "2", "--operator",
                                                      "simulated"]),
    "mas": ("prompt-1_mas.jsonl", {"max_rounds": 1}, ["--rounds", "1"]),
    "llm+exact": ("prompt-1_llm-exact.jsonl", {}, []),
}


def _path(name: str) -> str:
    path = resources.files("aquachat.bench").joinpath("data", "transcripts", name)
    if not path.is_file():
        pytest.skip(f"transcript {name} not recorded yet (tests/approaches/record_transcripts.py)")
    return str(path)


def _replay(approach: str) -> PlanResult:
    name, options, _ = REPLAYS[approach]
    if approach == "hap":
        options = {**options, "operator": SimulatedOperator()}
    return plan_instruction(CASE.instruction, CASE.scenario(), approach,
                            client=make_client(f"replay:{_path(name)}"), **options)


@pytest.mark.parametrize("approach", sorted(REPLAYS))
def test_transcript_replays_and_is_judged_as_the_validator_judges(approach):
    records = read_transcript(_path(REPLAYS[approach][0]))
    assert records and all(r["spec"] == "openai:gemma-3-270m" for r in records)
    r = _replay(approach)
    assert r.calls == len(records)  # every recorded call made again, in order, no other
    assert [e["reply"] for e in r.exchanges] == [rec["reply"] for rec in records]
    world = CASE.scenario()
    if approach == "llm+exact":
        assert r.valid == (r.plan is not None)
        assert r.plan is None or validate_plan(r.plan, world, r.intent).valid
        return
    last = next(e for e in reversed(r.exchanges) if not e["purpose"].startswith("agent:"))
    reply = read_plan_reply(last["reply"], finish_reason=last["finish_reason"])
    validator_says = reply.ok and validate_plan(reply.text, world, r.intent).valid
    assert (r.report is not None and r.report.valid) == validator_says
    assert r.valid == (validator_says and r.accepted)


@pytest.mark.parametrize("approach", sorted(REPLAYS))
def test_documented_replay_command(approach):
    name, _, args = REPLAYS[approach]
    res = CliRunner().invoke(app, ["plan", CASE.instruction, "--scenario", CASE.scenario_id,
                                   "--approach", approach, "--llm", f"replay:{_path(name)}",
                                   *args])
    r = _replay(approach)
    assert res.exit_code == (0 if r.valid else 1), res.output
    assert f"approach {approach}" in res.output and f"{r.calls} call(s)" in res.output
