"""Faults recorded (issue 10, item 6): ``faults.json`` in every run folder (schedule, detection,
response), and a fault outside the mission's span warned about and recorded as not reached."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner
from worlds import tiny_world  # tests/mission is on sys.path

from aquachat import api
from aquachat.cli import app
from aquachat.mission.config import MissionConfig, RunConfig
from aquachat.mission.fault_handling import fault_record
from aquachat.mission.faults import FaultSpec, parse_fault
from aquachat.mission.records import RunRecorder, read_run
from aquachat.mission.results import MissionEvent
from aquachat.planning.exact import plan_exact
from aquachat.world import builtin_scenario, dump_scenario

runner = CliRunner()


def _faults(run_dir: Path) -> dict:
    return json.loads((run_dir / "faults.json").read_text(encoding="utf-8"))


# ------------------------------------------------------------------ a detected fault
@pytest.fixture(scope="module")
def detected(tmp_path_factory: pytest.TempPathFactory) -> tuple[object, Path]:
    world = builtin_scenario("paper-final")
    out = tmp_path_factory.mktemp("faults") / "run"
    plan = plan_exact(world).plan
    run = api.simulate(plan, world, faults=["ROV1:T2@20s", "ROV2:T3@40s:0.5"],
                       config=MissionConfig.quick(), seed=2, out=out)
    return run, out


def test_faults_json_holds_the_schedule_detection_and_response(detected) -> None:  # noqa: ANN001
    run, out = detected
    doc = _faults(out)
    assert doc["complete"] is True
    rows = {(r["rov"], r["thruster"]): r for r in doc["schedule"]}
    fail, degrade = rows["ROV1", 2], rows["ROV2", 3]
    assert (fail["at_s"], fail["kind"], fail["health"]) == (20.0, "fail", 0.0)
    assert (degrade["at_s"], degrade["kind"], degrade["health"]) == (40.0, "degrade", 0.5)
    assert fail["status"] == "injected" and fail["injected_at_s"] == pytest.approx(20.0)
    det = fail["detection"]
    assert det["verdict"] == "failed" and det["verdict_correct"] is True
    assert det["health_estimate"] == 0.0 and 0.0 < det["delay_s"] < 5.0
    assert det["detected_at_s"] == pytest.approx(20.0 + det["delay_s"])
    # the events say the same
    (ev,) = run.result.events_of("fault_detected", "ROV1")
    assert ev.t == pytest.approx(det["detected_at_s"])
    assert fail["response"]["kind"] in ("replan", "forced_dock")
    assert fail["response"]["t_s"] == pytest.approx(det["detected_at_s"])
    assert degrade["status"] == "injected"
    if degrade["detection"] is not None:
        assert degrade["detection"]["verdict"] in ("degraded", "failed")
    # the scenario's own faults (known from the start) are listed apart
    declared = {(d["rov"], d["thruster"]) for d in doc["declared"]}
    world = builtin_scenario("paper-final")
    assert declared == {(r.id, t) for r in world.rovs for t in r.faulty_thrusters}
    assert doc["warnings"] == [] and doc["failsafe"] is None


def test_faults_json_is_the_summary_s_faults_and_the_result_s(detected) -> None:  # noqa: ANN001
    run, out = detected
    doc = _faults(out)
    doc.pop("complete")
    summary = read_run(out).summary
    assert summary is not None
    assert json.loads(json.dumps(run.result.fault_record)) == doc == summary["faults"]


def test_the_recorder_writes_a_pending_faults_json_from_the_start(tmp_path: Path) -> None:
    world = tiny_world()
    cfg = RunConfig(seed=1, faults=(parse_fault("ROV1:T2@5s"), parse_fault("ROV2:T4@9s:0.5")))
    rec = RunRecorder(tmp_path / "run", world, plan_exact(world).plan, run_config=cfg.to_dict())
    doc = _faults(tmp_path / "run")
    assert doc["complete"] is False
    assert [(r["rov"], r["thruster"], r["at_s"], r["kind"], r["status"])
            for r in doc["schedule"]] == [("ROV1", 2, 5.0, "fail", "pending"),
                                          ("ROV2", 4, 9.0, "degrade", "pending")]
    rec.abort("killed")
    assert _faults(tmp_path / "run")["complete"] is False  # a killed run keeps the schedule
    plain = RunRecorder(tmp_path / "plain", world, plan_exact(world).plan)
    assert _faults(tmp_path / "plain")["schedule"] == []
    plain.abort()


# ------------------------------------------------------------------ outside the mission's span
def test_a_fault_after_the_time_limit_is_warned_and_recorded_not_reached(tmp_path: Path) -> None:
    world = tmp_path / "world.yaml"
    world.write_text(dump_scenario(tiny_world()), encoding="utf-8")
    out = tmp_path / "run"
    res = runner.invoke(app, ["mission", "Inspect all fish nets", "-s", str(world), "--quick",
                              "--no-figures", "--fault", "ROV1:T2@99999s", "--out", str(out)])
    assert res.exit_code == 0, res.output  # the mission itself succeeds
    assert "warning: fault ROV1:T2@99999s" in res.stderr and "not be reached" in res.stderr
    (row,) = _faults(out)["schedule"]
    assert row["status"] == "not reached" and row["reason"] == "at or after the time limit"
    assert row["detection"] is None and row["response"]["kind"] == "none"
    rec = read_run(out)
    assert rec.summary is not None and rec.summary["warnings"] == _faults(out)["warnings"]
    assert rec.events_of("fault_warning", "ROV1") and not rec.events_of("fault_injected")


def test_a_fault_after_the_plan_s_end_is_warned_in_the_api() -> None:
    world = tiny_world()
    run = api.simulate(plan_exact(world).plan, world, faults=["ROV2:T1@5000s"],
                       config=MissionConfig.quick(), seed=1)
    assert run.success
    (w,) = run.result.warnings
    assert run.warnings == run.result.warnings
    assert "ROV2:T1@5000s" in w and "estimated end" in w
    (row,) = run.result.fault_record["schedule"]  # type: ignore[index]
    assert row["status"] == "not reached" and row["reason"].startswith("after the run ended")


# ------------------------------------------------------------------ the record, pure
def test_fault_record_from_events() -> None:
    sched = [FaultSpec("ROV1", 2, 10.0, 0.0), FaultSpec("ROV2", 4, 12.0, 0.5),
             FaultSpec("ROV2", 1, 900.0, 0.0)]
    ev = [
        MissionEvent(10.0, "ROV1", "fault_injected", {"thruster": 2, "health": 0.0}),
        MissionEvent(12.0, "ROV2", "fault_injected", {"thruster": 4, "health": 0.5}),
        MissionEvent(10.4, "ROV1", "fault_detected",
                     {"thruster": 2, "health_estimate": 0.0, "detection": "failed"}),
        MissionEvent(10.4, "ROV1", "replan", {"plan": {"ROV1": ["move_to:docking_station_1"]},
                                               "incapable": ["ROV1"]}),
        MissionEvent(13.0, "ROV2", "fault_detected",
                     {"thruster": 4, "health_estimate": 0.0, "detection": "failed"}),
        MissionEvent(13.0, "ROV2", "replan_failed", {"error": "no plan"}),
        MissionEvent(13.0, "ROV2", "failsafe", {"reason": "replanning failed"}),
        MissionEvent(20.0, "ROV2", "fault_detected",
                     {"thruster": 6, "health_estimate": 0.0, "detection": "failed"}),
    ]
    doc = fault_record(sched, [], ev, 600.0, 400.0, 300.0, ["w"])
    a, b, c = doc["schedule"]
    assert a["response"] == {"kind": "forced_dock", "t_s": 10.4, "station": "docking_station_1",
                             "detail": a["response"]["detail"]}
    assert a["detection"]["delay_s"] == pytest.approx(0.4)
    assert b["detection"]["verdict"] == "failed" and b["detection"]["verdict_correct"] is False
    assert b["detection"]["estimate_error"] == pytest.approx(0.5)
    assert b["response"]["kind"] == "failsafe"
    assert c["status"] == "not reached" and c["reason"] == "at or after the time limit"
    assert doc["unmatched_detections"] == [{"rov": "ROV2", "thruster": 6, "t_s": 20.0,
                                            "verdict": "failed", "health_estimate": 0.0}]
    assert doc["failsafe"] == {"t_s": 13.0, "reason": "replanning failed"}
    assert doc["warnings"] == ["w"] and doc["plan_end_estimate_s"] == 400.0
    json.dumps(doc, allow_nan=False)


def test_a_docked_rov_s_fault_has_no_response() -> None:
    sched = [FaultSpec("ROV1", 2, 10.0, 0.0)]
    ev = [MissionEvent(10.0, "ROV1", "fault_injected", {"thruster": 2}),
          MissionEvent(10.5, "ROV1", "fault_detected",
                       {"thruster": 2, "health_estimate": 0.0, "detection": "failed"})]
    (row,) = fault_record(sched, [], ev, 600.0, 400.0, 300.0)["schedule"]
    assert row["response"]["kind"] == "none" and "docked" in row["response"]["detail"]
    assert np.isfinite(row["detection"]["delay_s"])
