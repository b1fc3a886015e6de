"""The MAS language-model replanner in a flown mission (``api.simulate(..., replanner="mas")``):
called at a mid-mission fault with the executor's feedback, its calls kept in the run, an
invalid model replan refused by the executor (never flown), the choice in config.yaml, and a
rerun that needs the replies again (a replay transcript)."""

from __future__ import annotations

import json

import pytest
from scripted_llm import ACCEPT, ScriptedClient

from _worlds import tiny_world  # tests/ is on sys.path (tests/conftest.py)
from aquachat import api
from aquachat.llm.transcript import append_record
from aquachat.mission.config import MissionConfig, RunConfig
from aquachat.planning.exact import plan_exact

#: A proposal that parses but breaks the rules: nothing inspected, no ROV docks.
EMPTY_PLAN = json.dumps({"ROV1": {"Plan": []}, "ROV2": {"Plan": []}})


def fly(client: ScriptedClient, out=None) -> api.MissionRun:  # noqa: ANN001
    world = tiny_world()
    return api.simulate(plan_exact(world).plan, world, faults=["ROV1:T2@10s"], seed=3,
                        config=MissionConfig.quick(), replanner="mas", client=client, out=out)


@pytest.fixture(scope="module")
def refused() -> tuple[api.MissionRun, ScriptedClient]:
    client = ScriptedClient([EMPTY_PLAN, ACCEPT, ACCEPT])
    return fly(client), client


def test_the_model_replanner_is_called_with_the_executor_feedback(refused) -> None:  # noqa: ANN001
    run, client = refused
    (det,) = run.result.events_of("fault_detected", "ROV1")
    assert det.data["thruster"] == 2
    assert len(client.calls) == 3  # propose, then each ROV agent once
    assert [c[1]["schema_name"] for c in client.calls][1:] == ["agent_verdict"] * 2
    rov1_agent = "\n".join(m.content for m in client.calls[1][0])
    assert "Execution feedback for ROV1" in rov1_agent and "triggered this replan" in rov1_agent


def test_its_transcript_rows_are_in_the_run(refused) -> None:  # noqa: ANN001
    run, _ = refused
    (result,) = run.replan_results
    assert result.approach == "mas" and result.calls == 3 and not result.valid
    rows = run.replan_transcript
    assert [r["purpose"] for r in rows] == ["propose", "agent:ROV1", "agent:ROV2"]
    assert rows[0]["reply"] == EMPTY_PLAN


def test_an_invalid_model_replan_is_refused_and_never_flown(refused) -> None:  # noqa: ANN001
    run, _ = refused
    r = run.result
    assert not run.success and "replanning" in (run.failure or "")
    (failed,) = r.events_of("replan_failed")
    assert "language-model replanner (mas) found no valid plan" in failed.data["error"]
    assert not r.replans and not r.events_of("replan")
    # the ROVs keep the plan they started with: nothing of the empty proposal was installed
    assert r.final_plan["ROV2"].actions and r.final_plan["ROV1"].actions


def test_the_choice_is_recorded_and_a_rerun_needs_the_replies(tmp_path) -> None:  # noqa: ANN001
    client = ScriptedClient([EMPTY_PLAN, ACCEPT, ACCEPT])
    first = fly(client, out=tmp_path / "run")
    first.save(tmp_path / "run", figures=False)
    cfg = first.run_config.to_dict()
    assert (cfg["replanner"], cfg["replanner_llm"]) == ("mas", "scripted:test")
    assert RunConfig.from_dict(cfg).replanner == "mas"
    with pytest.raises(api.InputError, match="replay:TRANSCRIPT.jsonl"):
        api.rerun(tmp_path / "run")
    transcript = tmp_path / "replan.jsonl"
    for row in first.replan_transcript:
        append_record(transcript, row)
    again = api.rerun(tmp_path / "run", llm=f"replay:{transcript}")
    assert again.run_config.replanner == "mas"
    assert again.replan_transcript[0]["reply"] == EMPTY_PLAN
    assert api.summary_differences(first.summary(), again.summary()) == []


def test_bad_replanner_choices_are_refused() -> None:
    world = tiny_world()
    plan = plan_exact(world).plan
    with pytest.raises(api.InputError, match="'mas' needs a model") as err:
        api.simulate(plan, world, replanner="mas")
    assert err.value.param == "replanner"
    with pytest.raises(api.InputError, match="not one of: exact, mas"):
        api.simulate(plan, world, replanner="hap")
    with pytest.raises(api.InputError, match="'exact' uses no model"):
        api.simulate(plan, world, llm="replay:x.jsonl")


def test_cli_mission_replanner_mas_needs_llm(tmp_path) -> None:  # noqa: ANN001
    from typer.testing import CliRunner

    from aquachat.cli import app

    r = CliRunner().invoke(app, ["mission", "Inspect all fish nets", "--quick", "--replanner",
                                 "mas", "--out", str(tmp_path / "run")])
    assert r.exit_code == 2 and "--replanner mas needs --llm" in r.output
    r = CliRunner().invoke(app, ["mission", "--replanner", "hap", "--out", str(tmp_path / "x")])
    assert r.exit_code == 2 and "--replanner: value 'hap' is not one of: exact, mas" in r.output
    assert not (tmp_path / "run").exists()


def test_cli_mission_replans_with_the_model(tmp_path) -> None:  # noqa: ANN001
    """``aquachat mission --replanner mas --llm replay:T`` flies the exact plan, replans on the
    recorded replies, writes the choice into config.yaml; ``rerun`` without --llm refuses."""
    import yaml
    from typer.testing import CliRunner

    from aquachat.cli import app

    world_file = tmp_path / "tiny.yaml"
    world_file.write_text(yaml.safe_dump(tiny_world().model_dump(mode="json")), encoding="utf-8")
    seed_run = fly(ScriptedClient([EMPTY_PLAN, ACCEPT, ACCEPT]))
    transcript = tmp_path / "replan.jsonl"
    for row in seed_run.replan_transcript:
        append_record(transcript, row)
    run_dir = tmp_path / "run"
    r = CliRunner().invoke(app, ["mission", "Inspect all fish nets", "-s", str(world_file),
                                 "--quick", "--seed", "3", "--fault", "ROV1:T2@10s",
                                 "--replanner", "mas", "--llm", f"replay:{transcript}",
                                 "--no-figures", "--out", str(run_dir)])
    assert r.exit_code == 1, r.output  # the model's replan was refused: the mission failed
    assert "replanning" in r.output and "0 replan(s)" in r.output
    cfg = yaml.safe_load((run_dir / "config.yaml").read_text(encoding="utf-8"))
    assert (cfg["replanner"], cfg["replanner_llm"]) == ("mas", f"replay:{transcript}")
    r = CliRunner().invoke(app, ["rerun", str(run_dir), "--out", str(tmp_path / "again")])
    assert r.exit_code == 2 and "--replanner: the run replanned with the 'mas'" in r.output
