"""The Python API (`aquachat.plan / validate / simulate / MissionRun.save / rerun`), its errors
(the CLI's messages and exit codes), run folders that rerun bit for bit, and `--config`."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import aquachat
from aquachat.api import (
    VOLATILE_SUMMARY_KEYS,
    InputError,
    InstructionRefused,
    PlanRejected,
    summary_differences,
)
from aquachat.cli import app
from aquachat.mission import DetectorParams
from aquachat.mission.config import ConfigError, MissionConfig, RunConfig
from aquachat.mission.records import read_run, to_json_value

runner = CliRunner()


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[aquachat.MissionRun, Path]:
    """The notebook example of docs/API.md, saved once for the tests below."""
    r = aquachat.plan("Inspect all fish nets", "paper-w0")
    assert r.report.valid
    m = aquachat.simulate(r.plan, "paper-w0", seed=1, config=aquachat.MissionConfig.quick())
    tmp = tmp_path_factory.mktemp("api") / "run"
    saved = m.save(tmp)
    assert saved.folder == tmp and saved.notes == ()
    return m, tmp


def test_notebook_example_writes_the_cli_run_folder(saved_run) -> None:
    m, tmp = saved_run
    assert m.success and m.seed == 1
    for name in ("scenario.yaml", "plan.json", "config.yaml", "events.jsonl", "summary.json",
                 "report.html", "report.md", "figures/index.json", "figures/trajectories_3d.png"):
        assert (tmp / name).is_file(), name
    rec = read_run(tmp)
    assert rec.complete and rec.scenario == m.scenario
    assert rec.plan_object() == m.plan
    summary = rec.summary
    assert summary["seed"] == 1 and summary["success"] is True
    assert summary["sim_time_s"] == m.result.sim_time_s
    assert summary["wall_time_s"] == m.result.wall_time_s
    for rov, outcome in m.result.rovs.items():
        assert summary["rovs"][rov]["cages_inspected"] == list(outcome.cages_inspected)
        assert summary["rovs"][rov]["docked_at"] == outcome.final_station
        ts = rec.timeseries(rov)
        assert np.array_equal(ts["t"], outcome.trace.sim.t)
        assert np.array_equal(ts["battery_pct"], outcome.trace.battery_pct)
    assert [e["kind"] for e in rec.events].count("mission_end") == 1
    expected = to_json_value(m.summary())  # what the result says, as strict JSON
    assert summary_differences({k: summary[k] for k in expected}, expected) == []
    # config.yaml holds every MissionConfig field, the seed and the version, and reads back
    cfg = RunConfig.from_dict(rec.config)
    resolved = dataclasses.replace(m.config, detector_params=DetectorParams())
    assert cfg.mission == resolved and cfg.seed == 1 and cfg.faults == ()
    assert set(rec.config["mission"]) == set(MissionConfig().to_dict())
    assert rec.config["mission"]["rrt"]["step_size"] == m.config.rrt.step_size
    assert rec.config["mission"]["detector_params"]["deficit_threshold"] > 0
    assert rec.config["aquachat_version"] == aquachat.__version__


def test_rerun_reproduces_the_run_bit_for_bit(saved_run, tmp_path: Path) -> None:
    _, first = saved_run
    again = tmp_path / "again"
    res = runner.invoke(app, ["rerun", str(first), "--out", str(again), "--no-figures"])
    assert res.exit_code == 0, res.output
    assert "summary.json identical to the original" in res.stdout
    a, b = read_run(first), read_run(again)
    assert summary_differences(a.summary, b.summary) == []
    assert {k for k in a.summary if a.summary[k] != b.summary[k]} <= VOLATILE_SUMMARY_KEYS
    assert a.events == b.events
    assert a.config == b.config
    assert (first / "plan.json").read_bytes() == (again / "plan.json").read_bytes()
    assert (first / "scenario.yaml").read_bytes() == (again / "scenario.yaml").read_bytes()
    assert a.rov_ids == b.rov_ids
    for rov in a.rov_ids:
        ta, tb = a.timeseries(rov), b.timeseries(rov)
        assert ta.keys() == tb.keys()
        for col in ta:
            assert np.array_equal(ta[col], tb[col]), (rov, col)


def test_rerun_of_a_folder_without_config_is_refused(saved_run, tmp_path: Path) -> None:
    _, first = saved_run
    old = tmp_path / "old"
    old.mkdir()
    for name in ("scenario.yaml", "plan.json"):
        (old / name).write_bytes((first / name).read_bytes())
    res = runner.invoke(app, ["rerun", str(old), "--out", str(tmp_path / "new")])
    assert res.exit_code == 2 and "config.yaml" in res.stderr and "cannot be rerun" in res.stderr
    with pytest.raises(InputError, match="cannot be rerun"):
        aquachat.rerun(old)


# ------------------------------------------------------------------------------------ errors
def _cli_error(args: list[str]) -> tuple[int, str]:
    res = runner.invoke(app, args)
    return res.exit_code, res.stderr


def test_refused_instruction_has_the_cli_message() -> None:
    with pytest.raises(InstructionRefused) as info:
        aquachat.plan("Inspect cage 9", "paper-w0")
    assert str(info.value).startswith("instruction refused: ") and "cage" in info.value.reason
    assert info.value.exit_code == 2
    code, stderr = _cli_error(["plan", "Inspect cage 9"])
    assert code == 2 and f"error: {info.value}" in stderr


def test_bad_scenario_file_has_the_cli_message(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("id: x\ncages: []\ndocking_stations: []\nrovs: []\nbogus: 1\n")
    with pytest.raises(InputError) as info:
        aquachat.load_scenario(bad)
    assert "bogus: unknown key" in str(info.value) and info.value.exit_code == 2
    code, stderr = _cli_error(["plan", "Inspect all fish nets", "--scenario", str(bad)])
    assert code == 2 and "bogus: unknown key" in stderr
    with pytest.raises(InputError, match="not a built-in scenario id"):
        aquachat.load_scenario("no-such-world")


def test_invalid_plan_is_rejected_with_the_findings(tmp_path: Path) -> None:
    r = aquachat.plan("Inspect all fish nets", "paper-w0")
    doc = r.plan.to_paper_json()
    doc["ROV1"]["Plan"] = doc["ROV1"]["Plan"][:-1]  # no docking at the end
    report = aquachat.validate(doc, "paper-w0")
    assert not report.valid
    with pytest.raises(PlanRejected) as info:
        aquachat.simulate(doc, "paper-w0", config=MissionConfig.quick())
    assert str(info.value) == "plan refused by the validator" and not info.value.report.valid
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    assert not aquachat.validate(path, "paper-w0").valid  # a Path is read as a file
    code, stderr = _cli_error(["simulate", str(path), "--quick", "--out", str(tmp_path / "r")])
    assert code == 2 and f"error: {info.value}" in stderr and "NOT valid" in stderr
    with pytest.raises(InputError, match="cannot read plan file"):
        aquachat.validate(tmp_path / "missing.json", "paper-w0")


def test_bad_fault_names_the_argument_and_the_cli_its_option(tmp_path: Path) -> None:
    r = aquachat.plan("Inspect all fish nets", "paper-w0")
    with pytest.raises(InputError) as info:
        aquachat.simulate(r, "paper-w0", faults=["ROV7:T1@1s"])
    assert info.value.param == "faults" and str(info.value) == f"faults: {info.value.detail}"
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(r.plan.to_paper_json()))
    code, stderr = _cli_error(["simulate", str(path), "--fault", "ROV7:T1@1s",
                               "--out", str(tmp_path / "r")])
    assert code == 2 and f"error: --fault: {info.value.detail}" in stderr


def test_unknown_approach_is_bad_input() -> None:
    with pytest.raises(InputError, match="approach: value 'nope'"):
        aquachat.plan("Inspect all fish nets", approach="nope")


# ------------------------------------------------------------------------------------ configs
def test_mission_config_round_trips_and_refuses_bad_values() -> None:
    for cfg in (MissionConfig(), MissionConfig.quick(detection="known", hotel_w=30.0)):
        assert MissionConfig.from_dict(cfg.to_dict()) == cfg
        assert MissionConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    partial = MissionConfig.from_dict({"rrt": {"step_size": 4}, "current": {"gust_std": 2.0}})
    assert partial.rrt.step_size == 4.0 and partial.rrt.margin == MissionConfig().rrt.margin
    assert partial.current is not None and partial.current.gust_std == 2.0
    assert partial.dt == MissionConfig().dt
    on_quick = MissionConfig.from_dict({"dt": 0.01}, base=MissionConfig.quick())
    assert on_quick.helix_pitch == 2.5 and on_quick.dt == 0.01
    cases = [
        ({"bogus": 1}, "MissionConfig: unknown key 'bogus'"),
        ({"rrt": {"nope": 1}}, "MissionConfig.rrt: unknown key 'nope'"),
        ({"dt": -1}, "MissionConfig.dt = -1.0 must be finite and > 0"),
        ({"dt": "fast"}, "MissionConfig.dt = 'fast': must be a number"),
        ({"substeps": 1.5}, "MissionConfig.substeps = 1.5: must be an integer"),
        ({"rrt": {"step_size": -2}}, "MissionConfig.rrt: step_size must be > 0 m, got -2.0"),
        ({"detection": "psychic"}, "MissionConfig.detection = 'psychic': must be one of"),
        ({"current": {"force": [1, 2]}}, "MissionConfig.current.force = [1, 2]"),
        ({"detector_params": {"use_motion": 1}}, "MissionConfig.detector_params.use_motion"),
    ]
    for data, message in cases:
        with pytest.raises(ConfigError) as info:
            MissionConfig.from_dict(data)
        assert message in str(info.value), (data, str(info.value))


def test_run_config_refuses_unknown_keys() -> None:
    with pytest.raises(ConfigError, match="unknown key 'dt'.*go under 'mission:'"):
        RunConfig.from_dict({"dt": 0.01})
    with pytest.raises(ConfigError, match=r"config.seed = -1"):
        RunConfig.from_dict({"seed": -1})
    with pytest.raises(ConfigError, match=r"config.faults\[0\]"):
        RunConfig.from_dict({"faults": ["ROV1-T1"]})
    cfg = RunConfig.from_dict({"faults": ["ROV2:T2@120s", {"rov": "ROV1", "thruster": 4,
                                                           "at_s": 30, "health": 0.5}]})
    assert [f.to_text() for f in cfg.faults] == ["ROV2:T2@120s:0", "ROV1:T4@30s:0.5"]
    assert RunConfig.from_dict(cfg.to_dict()).faults == cfg.faults


def _path_events(run_dir: Path) -> list[dict]:
    return read_run(run_dir).events_of("path")


def test_mission_config_file_is_honoured(tmp_path: Path) -> None:
    base_args = ["mission", "Inspect all fish nets", "--quick", "--no-figures"]
    default = tmp_path / "default"
    res = runner.invoke(app, [*base_args, "--out", str(default)])
    assert res.exit_code == 0, res.output
    config = tmp_path / "rrt.yaml"
    config.write_text("seed: 0\nmission:\n  rrt:\n    try_straight_line: false\n"
                      "    shortcut_iterations: 0\n    tighten_passes: 0\n")
    changed = tmp_path / "changed"
    res = runner.invoke(app, [*base_args, "--config", str(config), "--out", str(changed)])
    assert res.exit_code == 0, res.output
    rec = read_run(changed)
    rrt = rec.config["mission"]["rrt"]
    assert rrt["try_straight_line"] is False and rrt["tighten_passes"] == 0
    assert rec.config["mission"]["helix_pitch"] == 2.5  # --quick under the file
    assert rec.config["instruction"] == "Inspect all fish nets"
    assert rec.config["approach"] == "exact"
    assert rec.config["intent"]["cages"]
    raw = [e["shortened"] for e in _path_events(changed)]
    assert raw != [e["shortened"] for e in _path_events(default)]  # other paths were flown


@pytest.mark.parametrize(
    ("text", "needles"),
    [
        ("mission:\n  rrt:\n    bogus_iterations: 3\n", ["--config:", "bogus_iterations"]),
        ("mission:\n  dt: -0.5\n", ["--config:", "MissionConfig.dt", "-0.5", "> 0"]),
        ("helix_pitch: 1.0\n", ["--config:", "'helix_pitch'", "mission:"]),
    ],
)
def test_mission_config_file_refusals(tmp_path: Path, text: str, needles: list[str]) -> None:
    config = tmp_path / "bad.yaml"
    config.write_text(text)
    code, stderr = _cli_error(["mission", "--quick", "--config", str(config),
                               "--out", str(tmp_path / "r")])
    assert code == 2
    for needle in needles:
        assert needle in stderr
    assert not (tmp_path / "r").exists()
