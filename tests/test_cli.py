"""The `aquachat` command line: exit codes, stdout/stderr contracts, machine-readable output."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from aquachat.bench.cases import paper_example_plan_text
from aquachat.cli import app
from aquachat.planning.validator import validate_plan
from aquachat.world import builtin_scenario

runner = CliRunner()

PAPER_FULL_PLAN = json.loads(paper_example_plan_text())


def test_scenarios_lists_every_builtin_id():
    res = runner.invoke(app, ["scenarios", "--json"])
    assert res.exit_code == 0
    ids = [row["id"] for row in json.loads(res.stdout)]
    assert ids == ["paper-w0", "paper-w4", "paper-s1", "paper-s2", "paper-s3", "paper-s4",
                   "paper-final"]


def test_scenario_show_round_trips(tmp_path):
    res = runner.invoke(app, ["scenario", "show", "paper-s3", "--format", "json"])
    assert res.exit_code == 0
    p = tmp_path / "s3.json"
    p.write_text(res.stdout)
    res2 = runner.invoke(app, ["scenario", "show", str(p)])
    assert res2.exit_code == 0 and "faulty_thrusters" in res2.stdout


def test_scenario_schema_is_json():
    res = runner.invoke(app, ["scenario", "schema"])
    assert res.exit_code == 0
    assert "properties" in json.loads(res.stdout)


@pytest.mark.parametrize("sid", ["paper-w0", "paper-s1", "paper-s4", "paper-w4"])
def test_plan_json_is_a_valid_plan(sid):
    res = runner.invoke(app, ["plan", "Inspect all fish nets", "--scenario", sid, "--json"])
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert set(doc) == {"ROV1", "ROV2"}
    assert validate_plan(doc, builtin_scenario(sid)).valid


def test_plan_table_shows_validation_and_bound(tmp_path):
    out = tmp_path / "plan.json"
    res = runner.invoke(app, ["plan", "ROV1 to inspect cages 1-3 and dock, ROV2 to inspect "
                              "remaining", "--out", str(out)])
    assert res.exit_code == 0, res.stderr
    assert "ROV1 plan is VALID." in res.stdout and "lower bound" in res.stdout
    doc = json.loads(out.read_text())
    res2 = runner.invoke(app, ["validate", str(out)])
    assert res2.exit_code == 0
    assert doc["ROV2"]["Plan"]


def test_plan_refuses_unknown_cage_with_exit_2():
    res = runner.invoke(app, ["plan", "Inspect cage 9"])
    assert res.exit_code == 2
    assert "refused" in res.stderr and "cage" in res.stderr


def test_plan_refuses_bad_scenario_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("id: x\ncages: []\ndocking_stations: []\nrovs: []\nbogus: 1\n")
    res = runner.invoke(app, ["plan", "Inspect all fish nets", "--scenario", str(bad)])
    assert res.exit_code == 2
    assert "bogus: unknown key" in res.stderr


def test_validate_rejects_the_papers_own_example(tmp_path):
    p = tmp_path / "paper.json"
    p.write_text(json.dumps(PAPER_FULL_PLAN))
    res = runner.invoke(app, ["validate", str(p), "--scenario", "paper-w0"])
    assert res.exit_code == 1
    assert "Error: Battery constraint violated!" in res.stdout
    assert "ROV2 plan is NOT valid!" in res.stdout
    res_json = runner.invoke(app, ["validate", str(p), "--json"])
    assert res_json.exit_code == 1
    findings = json.loads(res_json.stdout)["findings"]
    assert any(f["rule"] == "battery" and f["rov"] == "ROV2" for f in findings)


def test_validate_unreadable_plan_exits_2(tmp_path):
    res = runner.invoke(app, ["validate", str(tmp_path / "none.json")])
    assert res.exit_code == 2 and "cannot read plan file" in res.stderr


def test_console_script_runs_offline():
    """The installed entry point, in a real process: exit code and stderr contract."""
    ok = subprocess.run([sys.executable, "-m", "aquachat", "plan", "Inspect all fish nets",
                         "--json"], capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["ROV1"]["Plan"]
    bad = subprocess.run([sys.executable, "-m", "aquachat", "plan", "Use ROV7"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "ROV7" in bad.stderr and bad.stdout == ""


def test_scenario_capability_reports_authority():
    res = runner.invoke(app, ["scenario", "capability", "paper-s4"])
    assert res.exit_code == 0
    assert "ROV1: NOT capable" in res.stdout and "ROV2: capable" in res.stdout
    data = json.loads(runner.invoke(app, ["scenario", "capability", "paper-s4", "--json"]).stdout)
    assert data["ROV1"]["capable"] is False and data["ROV2"]["capable"] is True
