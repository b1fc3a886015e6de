"""The control-under-faults benchmark (CASES.md) and its CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from aquachat.bench.control import (
    AXES,
    GOALS,
    PAPER_TABLE,
    control_helix,
    run_condition,
    run_control_bench,
)
from aquachat.cli import app


def test_helix_is_the_cases_md_one():
    h = control_helix()
    assert h.center == (0.0, 0.0) and h.radius == 3.0 and h.pitch == 0.5 and h.speed == 0.25
    assert h.z_top == 0.0 and h.z_bottom == -5.0 and h.direction == "top-to-bottom"


def test_full_length_normal_meets_the_goal():
    row = run_condition("Normal", ())
    assert row.result.duration == pytest.approx(control_helix().duration, abs=0.02)
    for a in AXES:
        assert row.errors[a] <= GOALS[a]
        assert row.errors[a] <= 0.5 * PAPER_TABLE["Normal"][a]


def test_short_bench_faults_and_contract():
    b = run_control_bench(duration=60.0)
    for name in ("Normal", "F2", "F2,5"):
        assert b.rows[name].meets_goal(), (name, b.rows[name].errors)
    f245 = b.rows["F2,4,5"]
    assert f245.errors["yaw"] < 0.75 * PAPER_TABLE["F2,4,5"]["yaw"]
    for name, row in b.rows.items():
        failed = [i - 1 for i in row.failed]
        assert np.all(row.result.thrust[:, failed] == 0.0), name
    # trade-off: more yaw weight -> less yaw error, more position error
    pos = b.rows["F2,4,5 position-priority"].errors
    yaw = b.rows["F2,4,5 yaw-priority"].errors
    assert yaw["yaw"] < pos["yaw"] and yaw["x"] > pos["x"]


def test_robust_rows_use_mismatch_and_current():
    b = run_control_bench(duration=30.0, tradeoff=False, robust=True, conditions={"Normal": ()})
    clean = b.rows["Normal"].errors
    rough = b.rows["Normal +mismatch+current"].errors
    assert rough["x"] > clean["x"] and rough["y"] > clean["y"]
    b2 = run_control_bench(duration=30.0, tradeoff=False, robust=True, conditions={"Normal": ()})
    assert b2.rows["Normal +mismatch+current"].errors == rough  # same seed, same run


def test_cli_json_and_figures(tmp_path):
    res = CliRunner().invoke(
        app,
        ["bench", "control", "--json", "--duration", "10", "--no-tradeoff", "--out", str(tmp_path)],
    )
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    assert set(d["conditions"]) == {"Normal", "F2", "F2,5", "F2,4,5"}
    for cond in d["conditions"].values():
        assert set(AXES) <= set(cond)
    assert d["conditions"]["F2,5"]["paper"] == PAPER_TABLE["F2,5"]
    for f in ("trajectory_comparison.png", "thrust_per_thruster.png", "tracking_errors.png"):
        p = tmp_path / f
        assert p.exists() and p.read_bytes()[:4] == b"\x89PNG"


def test_cli_rejects_bad_weights():
    res = CliRunner().invoke(app, ["bench", "control", "--weights", "1,2,3", "--duration", "1"])
    assert res.exit_code != 0
    assert "6" in res.output


def test_realistic_rows_use_sensors_water_and_model_error():
    from aquachat.bench.control import realistic_plant, run_realistic_bench

    plant, thr = realistic_plant(0)
    assert plant != realistic_plant(1)[0] and thr.time_constants_s is not None
    b = run_realistic_bench(seeds=(0, 1), duration=20.0, conditions={"Normal": ()})
    row = b.rows["Normal"]
    assert [r["seed"] for r in row.per_seed] == [0, 1]
    for r in row.per_seed:
        nav = r["navigation"]
        assert isinstance(nav, dict) and 0.0 < nav["position"] < 0.2  # controlled on estimates
    assert row.median["x"] <= row.worst["x"]
    again = run_realistic_bench(seeds=(0, 1), duration=20.0, conditions={"Normal": ()})
    assert again.rows["Normal"].per_seed == row.per_seed  # seeded
    d = b.as_dict()
    assert set(AXES) <= set(d["conditions"]["Normal"])
    assert d["settings"]["model_error_fraction"] == 0.3


def test_cli_realistic_json_contract():
    res = CliRunner().invoke(
        app,
        ["bench", "control", "--conditions", "realistic", "--json", "--duration", "5",
         "--seeds", "1", "--no-tradeoff"],
    )
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    assert {"Normal", "F2", "F2,5", "F2,4,5"} <= set(d["conditions"])
    assert "max_abs_pitch" in d["conditions"]["F2,4,5"]
    for name in ("Normal", "F2", "F2,5"):
        assert set(AXES) <= set(d["conditions"][name])
    bad = CliRunner().invoke(app, ["bench", "control", "--conditions", "rough"])
    assert bad.exit_code != 0
