"""``aquachat bench planner --json``: one record per instance with the issue-14 keys."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from aquachat.cli import app

KEYS = {"id", "rovs", "cages", "stations", "objective", "value", "lower_bound", "gap", "time_s",
        "optimal"}


def test_bench_planner_json_records() -> None:
    got = CliRunner().invoke(app, ["bench", "planner", "--json", "--seeds", "1", "--no-large",
                                   "--objective", "distance", "--objective", "makespan"])
    assert got.exit_code == 0, got.output
    rows = json.loads(got.output)
    assert len(rows) == 2 * (9 + 2)
    for r in rows:
        assert KEYS <= set(r)
        assert r["lower_bound"] <= r["value"] * (1 + 1e-9)
        assert 0.0 <= r["gap"] <= 1.0
    cases = [r for r in rows if not str(r["id"]).startswith("random")]
    assert all(r["optimal"] and r["gap"] == 0.0 for r in cases)
    assert {r["objective"] for r in rows} == {"distance", "makespan"}


def test_bench_planner_refuses_unknown_objective() -> None:
    got = CliRunner().invoke(app, ["bench", "planner", "--objective", "speed", "--seeds", "0",
                                   "--no-large"])
    assert got.exit_code == 2


def test_bench_planner_defaults_to_makespan_and_distance_at_the_nominal_standoff() -> None:
    got = CliRunner().invoke(app, ["bench", "planner", "--json", "--seeds", "0", "--no-large"])
    assert got.exit_code == 0, got.output
    rows = json.loads(got.output)
    assert [r["objective"] for r in rows[:2]] == ["makespan", "distance"]
    assert len(rows) == 2 * 9
    for r in rows:
        assert KEYS <= set(r)
        assert r["optimal"] and r["optimal_at"] == {"standoff_m": 3.0}
        assert r["unit"] == ("s" if r["objective"] == "makespan" else "m")


def test_bench_planner_takes_the_large_worlds_seed() -> None:
    got = CliRunner().invoke(app, ["bench", "planner", "--json", "--seeds", "0",
                                   "--large-seed", "2027", "--objective", "makespan",
                                   "--time-limit", "0.5"])
    assert got.exit_code == 0, got.output
    rows = json.loads(got.output)
    large = [r for r in rows if r["id"] == "random-10x50x4-s2027"]
    assert len(large) == 1 and (large[0]["rovs"], large[0]["cages"]) == (10, 50)
    assert large[0]["lower_bound"] <= large[0]["value"]
