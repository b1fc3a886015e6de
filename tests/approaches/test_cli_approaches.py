"""The CLI's model options, replayed from transcripts (no server): plan, mission, prompt."""

from __future__ import annotations

from pathlib import Path

import pytest
from scripted_llm import ACCEPT, ScriptedClient, valid_w0_plan, w0
from typer.testing import CliRunner

from aquachat import api
from aquachat.approaches import plan_with_clp, plan_with_hap, plan_with_mas
from aquachat.approaches.hap import OperatorDecision
from aquachat.bench.cases import paper_example_plan_text
from aquachat.cli import app
from aquachat.llm import RecordingClient

INSTR = "Inspect all fish nets."
runner = CliRunner()


def _record(tmp_path: Path, replies: list[str], plan_fn=plan_with_clp, **options) -> Path:
    path = tmp_path / "t.jsonl"
    plan_fn(INSTR, w0(), client=RecordingClient(ScriptedClient(replies), path), **options)
    return path


def test_plan_replays_a_clp_transcript(tmp_path):
    path = _record(tmp_path, [valid_w0_plan()])
    res = runner.invoke(app, ["plan", INSTR, "--approach", "clp", "--llm", f"replay:{path}"])
    assert res.exit_code == 0, res.output
    assert "ROV2 plan is VALID." in res.output
    assert "approach clp; read by llm; model replay:" in res.output and "1 call(s)" in res.output


def test_plan_without_a_valid_plan_exits_1_and_says_why(tmp_path):
    path = _record(tmp_path, [paper_example_plan_text()])
    res = runner.invoke(app, ["plan", INSTR, "-a", "clp", "--llm", f"replay:{path}"])
    assert res.exit_code == 1 and "ROV2 plan is NOT valid!" in res.output
    assert "no accepted valid plan" in res.output


def test_plan_fallback_is_reported(tmp_path):
    path = _record(tmp_path, [paper_example_plan_text()])
    res = runner.invoke(app, ["plan", INSTR, "-a", "clp", "--llm", f"replay:{path}",
                              "--fallback", "exact"])
    assert res.exit_code == 0 and "FALLBACK" in res.output


def test_repair_and_mas_rounds_options(tmp_path):
    path = _record(tmp_path, [paper_example_plan_text(), valid_w0_plan()], repair=1)
    res = runner.invoke(app, ["plan", INSTR, "-a", "clp", "--llm", f"replay:{path}",
                              "--repair", "1"])
    assert res.exit_code == 0 and "1 repair round(s)" in res.output
    path = _record(tmp_path / "m", [valid_w0_plan(), ACCEPT, ACCEPT], plan_with_mas)
    res = runner.invoke(app, ["plan", INSTR, "-a", "mas", "--llm", f"replay:{path}",
                              "--rounds", "2"])
    assert res.exit_code == 0 and "3 call(s)" in res.output


def test_hap_with_the_simulated_operator(tmp_path):
    path = _record(tmp_path, [valid_w0_plan()], plan_with_hap)
    res = runner.invoke(app, ["plan", INSTR, "-a", "hap", "--llm", f"replay:{path}",
                              "--operator", "simulated"])
    assert res.exit_code == 0 and "approved the plan of round 1" in res.output


def test_hap_with_the_terminal_operator_reads_stdin(tmp_path):
    path = _record(tmp_path, [valid_w0_plan()], plan_with_hap)
    res = runner.invoke(app, ["plan", INSTR, "-a", "hap", "--llm", f"replay:{path}"],
                        input="q\n")
    assert res.exit_code == 1 and "operator stopped in round 1" in res.output


def test_model_approach_needs_a_model_and_exact_takes_none():
    res = runner.invoke(app, ["plan", INSTR, "-a", "clp"])
    assert res.exit_code == 2 and "needs a language model" in res.output
    res = runner.invoke(app, ["plan", INSTR, "--llm", "replay:x.jsonl"])
    assert res.exit_code == 2 and "uses no model" in res.output


def test_mission_flies_only_a_valid_model_plan(tmp_path):
    path = _record(tmp_path, [paper_example_plan_text()])
    res = runner.invoke(app, ["mission", INSTR, "-a", "clp", "--llm", f"replay:{path}",
                              "--out", str(tmp_path / "run")])
    assert res.exit_code == 1 and not (tmp_path / "run").exists()


def test_api_refuses_to_fly_an_unapproved_plan():
    op = type("Stop", (), {"review": lambda self, r: OperatorDecision("stop")})()
    result = plan_with_hap(INSTR, w0(), client=ScriptedClient([valid_w0_plan()]), operator=op)
    assert result.report.valid and not result.valid
    with pytest.raises(api.InputError, match="did not accept"):
        api.simulate(result, w0())


def test_prompt_command_prints_the_papers_prompt():
    res = runner.invoke(app, ["prompt", "Inspect all fish nets", "--scenario", "paper-w0"])
    assert res.exit_code == 0
    assert res.output.rstrip().endswith("Inspect all fish nets. Generate the inspection plan now.")
    assert "Thruster Configuration Matrix" in res.output
    res = runner.invoke(app, ["prompt", "x", "--kind", "intent", "--roles"])
    assert res.exit_code == 0 and "--- system ---" in res.output and "mission form" in res.output
    assert runner.invoke(app, ["prompt", "x", "--kind", "agent:ROV9"]).exit_code == 2
