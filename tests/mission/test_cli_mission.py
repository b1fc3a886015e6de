"""`aquachat simulate` and `aquachat mission`: exit codes, run folder, summary."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from typer.testing import CliRunner
from worlds import tiny_world  # tests/mission is on sys.path

from aquachat.cli import app
from aquachat.mission.config import load_run_config
from aquachat.mission.records import read_run
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan
from aquachat.world import dump_scenario

runner = CliRunner()


def tiny_plan() -> Plan:
    return Plan({
        "ROV1": RovPlan((MoveTo("cage_1", -3.0, 0.0, 0.0), InspectNet("cage_1", "top-to-bottom"),
                         MoveTo("docking_station_1", 6.0, 7.0, 0.0))),
        "ROV2": RovPlan((MoveTo("cage_2", 15.0, 0.0, 0.0), InspectNet("cage_2", "top-to-bottom"),
                         MoveTo("docking_station_2", 6.0, -7.0, 0.0))),
    })


@pytest.fixture()
def files(tmp_path: Path) -> tuple[Path, Path]:
    world = tmp_path / "world.yaml"
    world.write_text(dump_scenario(tiny_world()), encoding="utf-8")
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(tiny_plan().to_paper_json()), encoding="utf-8")
    return world, plan


def test_simulate_writes_a_complete_run_folder(files: tuple[Path, Path], tmp_path: Path) -> None:
    world, plan = files
    out = tmp_path / "run"
    res = runner.invoke(app, ["simulate", str(plan), "--scenario", str(world), "--quick",
                              "--seed", "3", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert f"run folder: {out}" in res.stdout
    rec = read_run(out)
    assert rec.complete
    assert rec.summary is not None and rec.summary["success"] is True
    assert rec.summary["rovs"]["ROV1"]["cages_inspected"] == ["cage_1"]
    assert rec.summary["rovs"]["ROV2"]["docked_at"] == "docking_station_2"
    assert rec.rov_ids == ("ROV1", "ROV2")
    ts = rec.timeseries("ROV1")
    assert ts["t"][0] == 0.0 and all(b >= a for a, b in zip(ts["t"], ts["t"][1:], strict=False))
    assert set(ts["phase"]) >= {"transit", "inspect", "dock"}
    # the recorded position of the last sample is within the arrival tolerance of the station
    assert math.hypot(ts["x"][-1] - 6.0, ts["y"][-1] - 7.0) < 0.5
    assert [e["kind"] for e in rec.events][-1] == "mission_end"
    paths = rec.events_of("path", "ROV1")
    assert len(paths) == 2 and paths[0]["shortened"][-1] == [-3.0, 0.0, 0.0]
    # figures and report, when the viz modules are installed, land in the run folder
    if "figures skipped" not in res.stdout:
        assert "figures failed" not in res.stdout
        assert any(out.rglob("*.png"))


def test_simulate_same_seed_same_record(files: tuple[Path, Path], tmp_path: Path) -> None:
    world, plan = files
    outs = [tmp_path / "a", tmp_path / "b"]
    for o in outs:
        res = runner.invoke(app, ["simulate", str(plan), "-s", str(world), "--quick",
                                  "--no-figures", "--seed", "9", "--out", str(o)])
        assert res.exit_code == 0, res.output
    a, b = (read_run(o) for o in outs)
    for rov in ("ROV1", "ROV2"):
        ta, tb = a.timeseries(rov), b.timeseries(rov)
        for col in ("t", "x", "y", "z", "yaw", "thrust_1", "battery_pct"):
            assert list(ta[col]) == list(tb[col])


@pytest.mark.parametrize(
    ("fault", "needle"),
    [("ROV1:T9@1s", "T9"), ("ROV7:T1@1s", "ROV7"), ("ROV1-T1", "does not match")],
)
def test_simulate_rejects_bad_faults(files: tuple[Path, Path], tmp_path: Path, fault: str,
                                     needle: str) -> None:
    world, plan = files
    res = runner.invoke(app, ["simulate", str(plan), "-s", str(world), "--quick",
                              "--fault", fault, "--out", str(tmp_path / "r")])
    assert res.exit_code == 2
    assert needle in res.stderr
    assert not (tmp_path / "r").exists()


def test_simulate_refuses_an_invalid_plan(files: tuple[Path, Path], tmp_path: Path) -> None:
    world, _ = files
    doc = tiny_plan().to_paper_json()
    doc["ROV1"]["Plan"] = doc["ROV1"]["Plan"][:-1]  # no docking
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc), encoding="utf-8")
    res = runner.invoke(app, ["simulate", str(bad), "-s", str(world), "--quick",
                              "--out", str(tmp_path / "r")])
    assert res.exit_code == 2
    assert "refused" in res.stderr
    assert not (tmp_path / "r").exists()


def test_mission_plans_and_flies_an_instruction(files: tuple[Path, Path], tmp_path: Path) -> None:
    world, _ = files
    out = tmp_path / "m"
    res = runner.invoke(app, ["mission", "Inspect all fish nets", "-s", str(world), "--quick",
                              "--no-figures", "--out", str(out)])
    assert res.exit_code == 0, res.output
    rec = read_run(out)
    assert rec.complete and rec.summary["success"] is True
    assert sorted(rec.summary["cages_inspected"]) == ["cage_1", "cage_2"]
    assert "mission succeeded" in res.stdout
    assert "objective makespan: " in res.stdout  # the default, planned on the run's timing
    cfg = load_run_config(out / "config.yaml").mission  # a replan keeps the plan's objective
    assert cfg.replan_objective == "makespan" and cfg.replan_makespan_tolerance_s is None


def test_mission_replans_by_the_objective_it_planned_with(files: tuple[Path, Path],
                                                         tmp_path: Path) -> None:
    world, _ = files
    out = tmp_path / "m"
    res = runner.invoke(app, ["mission", "Inspect all fish nets", "-s", str(world), "--quick",
                              "--no-figures", "--out", str(out), "--objective", "distance"])
    assert res.exit_code == 0, res.output
    assert load_run_config(out / "config.yaml").mission.replan_objective == "distance"


def test_mission_refuses_an_unknown_cage(files: tuple[Path, Path], tmp_path: Path) -> None:
    world, _ = files
    res = runner.invoke(app, ["mission", "Inspect cage 9", "-s", str(world), "--quick",
                              "--out", str(tmp_path / "m")])
    assert res.exit_code == 2
    assert "refused" in res.stderr


def test_mission_that_cannot_finish_exits_1(files: tuple[Path, Path], tmp_path: Path) -> None:
    """Both ROVs lose 4-DOF control early: the remaining cages cannot be replanned."""
    world, _ = files
    faults = ["ROV1:T2@5s", "ROV1:T4@5s", "ROV2:T2@5s", "ROV2:T4@5s"]
    args = ["mission", "Inspect all fish nets", "-s", str(world), "--quick", "--no-figures",
            "--out", str(tmp_path / "m")]
    for f in faults:
        args += ["--fault", f]
    res = runner.invoke(app, args)
    assert res.exit_code == 1, res.output
    rec = read_run(tmp_path / "m")
    assert rec.complete and rec.summary["success"] is False
    assert rec.events_of("replan_failed")
